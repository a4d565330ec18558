"""The one range syntax of the command line: ``a:b:n`` counts points, a step is written out.

``a:b:n`` is n points from a to b, both ends included (``a:b:n:log``: spaced
geometrically); ``a:b:step=s`` is a, a + s, a + 2 s, ... up to b.  The third
number is therefore always a count, so ``40:90:1`` cannot be read as a step of
1: it is one point, which is an error unless a = b.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from railstab.errors import RailstabInputError

#: The forms of a range, in words, for help texts and error messages.
RANGE_FORMS = "a:b:n (n points from a to b), a:b:n:log (spaced geometrically) or a:b:step=s (steps of s from a)"


@dataclass(frozen=True)
class Range:
    """Evenly spaced values from ``start`` towards ``stop``.

    Attributes
    ----------
    start, stop : float
        The ends, in the unit of the option; ``stop`` is reached exactly by a
        count and at most by a step.
    count : int
        Number of values.
    step : float or None
        The step when it was written (``a:b:step=s``); None for a count.
    log : bool
        Geometric spacing (counts only).
    """

    start: float
    stop: float
    count: int
    step: float | None = None
    log: bool = False

    @property
    def spacing(self) -> float:
        """The step between two values: the written step, or (b - a) / (n - 1) of a count (0 for one value)."""
        if self.step is not None:
            return self.step
        return (self.stop - self.start) / (self.count - 1) if self.count > 1 else 0.0

    def values(self) -> np.ndarray:
        """The values, as floats."""
        if self.step is not None:
            return self.start + self.step * np.arange(self.count)
        if self.count == 1:
            return np.array([self.start])
        space = np.geomspace if self.log else np.linspace
        return space(self.start, self.stop, self.count)


def finite_number(text: str, where: str, forms: str = RANGE_FORMS) -> float:
    """``text`` as a finite float, or an input error naming ``where`` and the ``forms`` it may take."""
    try:
        value = float(text)
    except ValueError:
        raise RailstabInputError(where, text, f"a number in {forms}") from None
    if not math.isfinite(value):
        raise RailstabInputError(where, text, "a finite number")
    return value


def parse_range(text: str, where: str, number: Callable[[str, str], float] = finite_number) -> Range:
    """A :class:`Range` from ``a:b:n``, ``a:b:n:log`` or ``a:b:step=s``.

    Parameters
    ----------
    text : str
        The range as written.
    where : str
        The option, named by the errors (``--speeds``).
    number : callable, optional
        ``number(text, where)`` reads one number or raises an input error.

    Raises
    ------
    RailstabInputError
        Not one of the forms, b < a, a count that is not an integer >= 1, one
        point with b != a, a step <= 0, or a log range with a <= 0.
    """
    parts = [part.strip() for part in text.strip().split(":")]
    log = len(parts) == 4 and parts[3] == "log"
    if len(parts) not in (3, 4) or (len(parts) == 4 and not log):
        raise RailstabInputError(where, text, f"{RANGE_FORMS}, e.g. 0.5e6:5e6:50")
    start, stop = number(parts[0], where), number(parts[1], where)
    if stop < start:
        raise RailstabInputError(where, text, f"a:b:n with b >= a (here b = {stop:g} < a = {start:g})")
    if parts[2].startswith("step="):
        step = number(parts[2].removeprefix("step="), where)
        if log or step <= 0:
            raise RailstabInputError(where, text, "a:b:step=s with a step s > 0 (no :log)")
        steps = (stop - start) / step
        if not math.isfinite(steps):
            raise RailstabInputError(where, text, "a:b:step=s with a step s that gives a finite number of points")
        return Range(start, stop, int(math.floor(steps + 1e-9)) + 1, step)
    count = number(parts[2], where)
    if count < 1 or count != int(count):
        raise RailstabInputError(where, text, "a:b:n with an integer number of points n >= 1 "
                                              "(a step is written a:b:step=s)")
    if int(count) == 1 and stop != start:
        raise RailstabInputError(where, text, "a:b:n with n >= 2 when b != a (or a single value)")
    if log and start <= 0:
        raise RailstabInputError(where, text, "a:b:n:log with a > 0")
    return Range(start, stop, int(count), log=log)
