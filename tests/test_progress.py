"""Progress reporting: a bar on a terminal, whole lines in a pipe or a log."""

import io

from railstab import progress


def test_plain_progress_prints_whole_lines_with_a_time_to_go(monkeypatch):
    clock = iter(range(0, 1000, 10))  # 10 s per call of the clock
    monkeypatch.setattr(progress.time, "perf_counter", lambda: next(clock))
    stream = io.StringIO()
    bar = progress.PlainProgress(10, "sweep x", stream=stream)
    for _ in range(10):
        bar.update(1)
    bar.close()
    lines = stream.getvalue().splitlines()
    assert lines[0] == "sweep x: started, 0 of 10 done…"
    assert "\r" not in stream.getvalue()
    assert lines[1].startswith("sweep x: 1 of 10 done (10 %), 10 s elapsed, about 90 s to go")
    assert len(lines) == 10  # the start, then 10 % ... 90 %: the end is the caller's summary


def test_plain_progress_is_used_off_a_terminal_and_nothing_when_disabled(monkeypatch):
    monkeypatch.setattr(progress.sys.stderr, "isatty", lambda: False, raising=False)
    assert isinstance(progress.progress_bar(5, "x", "design"), progress.PlainProgress)
    assert isinstance(progress.progress_bar(5, "x", "design", enabled=False), progress.NoProgress)
