"""Progress of long work: a tqdm bar on a terminal, plain lines anywhere else.

A bar redraws one line with carriage returns, which a pipe, a CI log or a file
turns into one unreadable line; there the same progress is printed as a few whole
lines (every tenth of the work, and at least every minute), flushed at once, so
that a log shows what is happening as it happens.
"""

from __future__ import annotations

import math
import sys
import time

#: Shortest and longest interval between two plain progress lines [s].
PLAIN_MIN_INTERVAL_S = 5.0
PLAIN_MAX_INTERVAL_S = 60.0


class PlainProgress:
    """The part of tqdm's interface railstab uses (``update``, ``close``), as whole lines."""

    def __init__(self, total: float, desc: str, initial: float = 0.0, stream=None):
        self.total, self.desc = float(total), desc
        self.n = float(initial)
        self.stream = sys.stderr if stream is None else stream
        self._start = self._last = time.perf_counter()
        self._last_fraction = self._fraction()
        self._line(f"{desc}: started, {self.n:g} of {self.total:g} done…")

    def _fraction(self) -> float:
        return self.n / self.total if self.total > 0 else 1.0

    def _line(self, text: str) -> None:
        print(text, file=self.stream, flush=True)

    def update(self, amount: float = 1.0) -> None:
        self.n = min(self.n + amount, self.total)
        now = time.perf_counter()
        fraction = self._fraction()
        next_tenth = math.floor(10 * fraction + 1e-9) > math.floor(10 * self._last_fraction + 1e-9)
        due = (next_tenth and now - self._last >= PLAIN_MIN_INTERVAL_S) or now - self._last >= PLAIN_MAX_INTERVAL_S
        if due and fraction < 1.0:
            elapsed = now - self._start
            remaining = elapsed * (1.0 - fraction) / fraction if fraction > 0 else float("nan")
            self._line(f"{self.desc}: {self.n:g} of {self.total:g} done ({100 * fraction:.0f} %), "
                       f"{elapsed:.0f} s elapsed, about {remaining:.0f} s to go")
            self._last, self._last_fraction = now, fraction

    def close(self) -> None:
        """Nothing to tidy: every line is already whole."""


class NoProgress:
    """A reporter that reports nothing, for callers that always update one."""

    def update(self, amount: float = 1.0) -> None:
        """Nothing to report."""

    def close(self) -> None:
        """Nothing to tidy."""


def progress_bar(total: float, desc: str, unit: str, enabled: bool = True, initial: float = 0.0, **tqdm_options):
    """A progress reporter for ``total`` units of work (:class:`NoProgress` when disabled).

    On a terminal (stderr a tty) a tqdm bar with ETA, with ``tqdm_options``;
    elsewhere a :class:`PlainProgress` printing whole lines.
    """
    if not enabled:
        return NoProgress()
    if not sys.stderr.isatty():
        return PlainProgress(total, desc, initial)
    from tqdm import tqdm

    return tqdm(total=total, initial=initial, unit=unit, desc=desc, file=sys.stderr, **tqdm_options)
