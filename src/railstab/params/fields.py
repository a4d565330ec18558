"""Field specifications: name, unit, paper symbol, description and allowed range.

One table drives validation, TOML I/O, ``--set`` overrides and the nomenclature
table of the docs, so a field is described exactly once.
"""

from __future__ import annotations

import difflib
import math
from dataclasses import dataclass

from railstab.errors import RailstabInputError


@dataclass(frozen=True)
class FieldSpec:
    """How one numeric parameter is named, measured and bounded.

    ``lower``/``upper`` are the allowed bounds; ``lower_open``/``upper_open`` say
    whether the bound itself is excluded.
    """

    name: str
    unit: str
    symbol: str
    description: str
    lower: float = -math.inf
    upper: float = math.inf
    lower_open: bool = False
    upper_open: bool = False

    def allowed(self) -> str:
        """The allowed range in words, for error messages."""
        parts = []
        if self.lower > -math.inf:
            parts.append(f"{'>' if self.lower_open else '>='} {self.lower:g}")
        if self.upper < math.inf:
            parts.append(f"{'<' if self.upper_open else '<='} {self.upper:g}")
        rng = " and ".join(parts)
        unit = f" [{self.unit}]" if self.unit else ""
        return f"a finite number{' ' + rng if rng else ''}{unit}"

    def check(self, value: object, where: str = "") -> float:
        """Return ``value`` as a float, or raise :class:`RailstabInputError`."""
        label = f"{where}{self.name}"
        if isinstance(value, bool) or not isinstance(value, (int, float, str)):
            raise RailstabInputError(label, shown_value(value), self.allowed())
        try:
            value_f = float(value)  # strings from --set; an int of 400 digits overflows
        except (ValueError, OverflowError):
            raise RailstabInputError(label, shown_value(value), self.allowed()) from None
        if not math.isfinite(value_f) or not self.within(value_f):
            raise RailstabInputError(label, shown_value(value), self.allowed())
        return value_f

    def within(self, value):
        """True where ``value`` (a float, or elementwise an array) lies in the allowed range (NaN: False)."""
        above = value > self.lower if self.lower_open else value >= self.lower
        below = value < self.upper if self.upper_open else value <= self.upper
        return above & below


def shown_value(value: object, width: int = 40) -> object:
    """``value`` for an error message: a huge integer, string or list cut to about ``width`` characters."""
    if isinstance(value, int) and not isinstance(value, bool) and value.bit_length() > 128:
        return f"<an integer of about {int(value.bit_length() * math.log10(2)) + 1} digits>"
    text = str(value)
    if len(text) <= width:
        return value
    return f"{text[:width // 2]}...{text[-8:]} ({len(text)} characters)"


def did_you_mean(value: object, choices) -> str:
    """``"; did you mean 'x'?"`` with the closest of ``choices`` to ``value`` (difflib), or ``""``."""
    close = difflib.get_close_matches(str(value), [str(c) for c in choices], n=1, cutoff=0.5)
    return f"; did you mean {close[0]!r}?" if close else ""


def resolve_name(name: str, specs: dict[str, FieldSpec], where: str = "") -> str:
    """Map a field name or its symbol alias to the field name.

    Unknown names raise :class:`RailstabInputError` suggesting the closest match.
    """
    if name in specs:
        return name
    by_symbol = {spec.symbol: key for key, spec in specs.items() if isinstance(spec, FieldSpec)}
    if name in by_symbol:
        return by_symbol[name]
    raise RailstabInputError(
        f"{where}{name}", name, f"one of the known fields ({', '.join(specs)}){did_you_mean(name, [*specs, *by_symbol])}"
    )


def check_one_of(field: str, value: object, choices) -> object:
    """``value`` if it is one of ``choices``; otherwise an input error naming ``field``, the
    choices and the closest of them ("did you mean ...")."""
    if isinstance(value, str) and value in choices:
        return value
    raise RailstabInputError(field, shown_value(value),
                             f"one of {', '.join(map(str, choices))}{did_you_mean(value, choices)}")


def validate_fields(instance, specs: dict[str, FieldSpec], where: str) -> None:
    """Check (and convert to float) every field of a frozen dataclass named in ``specs``.

    Call from ``__post_init__``; errors name the field as ``<where><name>``.
    """
    for key, spec in specs.items():
        object.__setattr__(instance, key, spec.check(getattr(instance, key), where))
