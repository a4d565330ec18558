"""Force–creepage curves of several laws side by side (data for plots and CSV)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from railstab.creep.validation import check_choice, check_number
from railstab.errors import RailstabInputError

DIRECTIONS = ("longitudinal", "lateral", "spin")


@dataclass(frozen=True)
class CreepCurves:
    """Creep force of each law against one creepage.

    Attributes
    ----------
    direction : str
        Which creepage varies: longitudinal (xi_x), lateral (xi_y) or spin [1/m].
    creepage : ndarray
        The creepage values.
    forces : dict[str, ndarray]
        Law name -> the force along the varied direction, on the wheel [N]
        (F_x for longitudinal, F_y for lateral and spin).
    saturation_force : float
        mu N [N] (the friction and load of the first law).
    """

    direction: str
    creepage: np.ndarray
    forces: dict
    saturation_force: float

    def to_csv_text(self) -> str:
        """CSV: creepage column, then one force column per law [N]."""
        names = list(self.forces)
        header = ",".join([f"{self.direction}_creepage"] + [f"{n}_force_N" for n in names])
        rows = np.column_stack([self.creepage] + [self.forces[n] for n in names]) + 0.0  # no -0
        lines = [header] + [",".join(f"{v:.10g}" for v in row) for row in rows]
        return "\n".join(lines) + "\n"


def creep_curves(laws: dict, direction="longitudinal", max_creepage=0.01, points=201) -> CreepCurves:
    """Evaluate creep laws along one creepage from 0 to ``max_creepage``.

    Parameters
    ----------
    laws : dict[str, CreepLaw]
        Label -> law (all at the same load and friction for a fair comparison).
    direction : str
        longitudinal, lateral or spin.
    max_creepage : float
        Largest creepage (> 0) [-] ([1/m] for spin).
    points : int
        Number of creepage values (>= 2).
    """
    from railstab.creep.laws import CreepLaw  # numba: not needed to list the directions

    direction = check_choice("direction", direction, DIRECTIONS)
    top = check_number("max_creepage", max_creepage, lower=0.0, lower_open=True)
    if isinstance(points, bool) or not isinstance(points, (int, np.integer)) or points < 2:
        raise RailstabInputError("points", points, "an integer >= 2")
    if not laws or not all(isinstance(v, CreepLaw) for v in laws.values()):
        raise RailstabInputError("laws", laws, "a non-empty mapping of names to CreepLaw")
    creepage = np.linspace(0.0, top, int(points))
    zeros = np.zeros_like(creepage)
    args = {"longitudinal": (creepage, zeros, zeros), "lateral": (zeros, creepage, zeros),
            "spin": (zeros, zeros, creepage)}[direction]
    forces = {}
    for label, law in laws.items():
        result = law.forces(*args)
        forces[label] = result.force_x if direction == "longitudinal" else result.force_y
    first = next(iter(laws.values()))
    return CreepCurves(direction, creepage, forces, first.friction * first.normal_force)
