"""``railstab presets``: each preset's description is a whole sentence, wrapped, never cut."""

from __future__ import annotations

import re

import pytest

from railstab.cli import main
from railstab.params import list_presets, preset_summary, preset_text


@pytest.mark.parametrize("name", list_presets())
def test_the_summary_is_the_first_whole_sentence(name):
    summary = preset_summary(name)
    assert summary.endswith((".", ")", "?", "!")) and "  " not in summary
    comment = " ".join(line.lstrip("# ").strip() for line in preset_text(name).splitlines()
                       if line.startswith("#"))
    assert comment.startswith(summary)
    assert not re.search(r"\bissue \d", summary)


def test_presets_prints_every_word(capsys, monkeypatch):
    monkeypatch.setenv("COLUMNS", "80")
    assert main(["presets"]) == 0
    printed = " ".join(capsys.readouterr().out.split())
    for name in list_presets():
        assert f"{name} {' '.join(preset_summary(name).split())}" in printed
