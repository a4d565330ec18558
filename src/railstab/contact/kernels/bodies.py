"""Named records the contact kernels pass around: a surface on its moving body, the solver
settings of the local problem, and the local solve's workspace.

numba compiles a ``typing.NamedTuple`` of arrays and numbers into a plain struct:
grouping the arrays that travel together costs nothing at run time and lets every
kernel signature read like the mechanics (``solve_local(a, b, x, options, geom)``,
``contact_step(a, b, x, options, law, history_in, history_out, out)``) instead of
listing a dozen arrays.  The records carry data only; the kernels stay pure functions.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from numba import njit

from railstab.contact.kernels import layout as L


class Body(NamedTuple):
    """A contact surface on its rigid body and the body's motion, world frame.

    Attributes
    ----------
    surface : ndarray
        Surface vector (``surface.data`` of :mod:`railstab.contact.surfaces`).
    position : ndarray (3,)
        Position of the body's reference point (centre of mass) [m].
    rotation : ndarray (3, 3)
        Rotation matrix body -> world [-].
    velocity : ndarray (3,)
        Velocity of the reference point [m/s] (read by the contact laws only).
    angular_velocity : ndarray (3,)
        Angular velocity [rad/s] (read by the contact laws only).
    """

    surface: np.ndarray
    position: np.ndarray
    rotation: np.ndarray
    velocity: np.ndarray
    angular_velocity: np.ndarray


@njit(cache=True)
def at_rest(surface, position, rotation):
    """A :class:`Body` at rest (for the geometry-only kernels: local problem, curvatures)."""
    return Body(surface, position, rotation, np.zeros(3), np.zeros(3))


class Solver(NamedTuple):
    """Settings of the local solve, read once from the options record (layout ``O_*``).

    Attributes
    ----------
    frozen : ndarray (4,) of bool
        Convective coordinates kept fixed (a surface degenerated into curves).
    tol : float
        Convergence when the scaled step is below ``tol`` [m].
    max_iter : int
        Iteration limit of each Newton iteration.
    trust : float
        Largest scaled step [m].
    band : float
        Tolerance band of the parameter ranges [-] (parameter units).
    n_grid : int
        Samples per surface coordinate of the geometric first guess.
    reach : float
        r > 0: the solve ends once a Newton iterate is within r [m] of the known solution
        ``target`` (status ``REACHED``, :func:`~railstab.contact.kernels.local_problem.newton_ws`);
        0 (the default): off.
    target : ndarray (6,)
        That solution's points on A and on B, world [m] (a view of the options record; not
        read while ``reach`` is 0).
    """

    frozen: np.ndarray
    tol: float
    max_iter: int
    trust: float
    band: float
    n_grid: int
    reach: float = 0.0
    target: np.ndarray = np.zeros(6)


@njit(cache=True)
def solver_settings(options):
    """The :class:`Solver` of an options record (layout ``O_*``)."""
    frozen = np.empty(4, dtype=np.bool_)
    for k in range(4):
        frozen[k] = options[L.O_FROZEN + k] != 0.0
    return Solver(frozen, options[L.O_TOL], int(options[L.O_MAX_ITER]), options[L.O_TRUST],
                  options[L.O_BAND], int(options[L.O_NGRID]), options[L.O_REACH],
                  options[L.O_REACH_POINT:L.O_REACH_POINT + 6])


class Workspace(NamedTuple):
    """Scratch arrays of one local solve (allocated once per :func:`solve_local`), in blocks.

    ``rows`` (3, 6, 3): body-frame rows, then the world rows (point, two tangents, three
    second derivatives) of A and of B at the iterate — left at the solution for the
    tangential law; ``mats`` (4, 4, 4): Hessian, scaled Hessian,
    its eigenvectors, a copy for the factorisation; ``vec3`` (7, 3): normals of A and
    B, contact normal, gap vector, three spare rows (the contact law's point velocities
    after the solve); ``vec4`` (9, 4): gradient, scaled gradient, tangent scales,
    eigenvalues, scaled step, last accepted iterate, [6, 0] 1 when the last Newton
    iteration ended on the known solution of ``Solver.reach``, the solve's start, the
    penetrated search's start; ``c`` (6,): scratch of the surface evaluation; ``perm``
    (4,): pivots.  Blocks rather than one field per array: the solver takes its views
    once per call (every field read of a named tuple takes a reference, which costs time
    in a warm solve of ~3 us); the float blocks are views of one array (one allocation).
    """

    rows: np.ndarray
    mats: np.ndarray
    vec3: np.ndarray
    vec4: np.ndarray
    c: np.ndarray
    perm: np.ndarray


@njit(cache=True)
def make_workspace():
    """A fresh :class:`Workspace`."""
    block = np.empty(54 + 64 + 21 + 36 + 6)
    return Workspace(block[0:54].reshape((3, 6, 3)), block[54:118].reshape((4, 4, 4)),
                     block[118:139].reshape((7, 3)), block[139:175].reshape((9, 4)), block[175:181],
                     np.empty(4, dtype=np.int64))
