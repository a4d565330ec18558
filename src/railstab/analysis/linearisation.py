"""Numerical linearisation of the 3D wheelset about pure rolling.

The compiled time loop is a map x_{k+n} = Phi(x_k) of the state; about the
steady pure rolling of the centred wheelset (settled pose, spin V/r_A with
r_A the rolling radius of the wheel's contact point) its Jacobian, by central
differences in the 10 minimal coordinates

    (y, z, y', z', theta_x, theta_y, theta_z, pi_x, pi_y, pi_z)

(theta a small global rotation applied to Q; pi the spatial angular momentum;
x and x' are prescribed, the spin angle is cyclic), has eigenvalues
mu = exp(s n h): s = ln(mu) / (n h) are the eigenvalues of the linearised
continuous model up to the integrator's O(h) error.  The critical speed is
the root of the hunting mode's real part (Brent), a second method next to the
growth rates of the time simulations (:mod:`railstab.analysis.equivalence`).
"""

from __future__ import annotations

import math

import numpy as np
from scipy.optimize import brentq

from railstab.contact.kernels import layout as L
from railstab.dynamics import events as E
from railstab.dynamics import kernel as K
from railstab.dynamics import outputs as O
from railstab.dynamics.rotation import matrix_from_yaw_roll_spin, rotation_matrix
from railstab.dynamics.simulation import _static_wrench, build_model, make_state, static_equilibrium
from railstab.errors import RailstabInputError

#: Steps per map (n): n h = 2 ms keeps every mode below the map's Nyquist limit.
MAP_STEPS = 20
#: Highest frequency [rad/s] of the mode called hunting (the contact modes are ~400 rad/s).
HUNTING_MAX_FREQUENCY = 2.0 * math.pi * 30.0


def settled_contacts(system, lateral: float):
    """(equilibrium, [(rolling radius [m], contact angle [rad], N [N], contact normal, axle direction)
    for the left and the right tread])."""
    eq = static_equilibrium(system, lateral)
    _, _, pair_out, _ = _static_wrench(system, eq.vertical, eq.roll, lateral, 0.0)
    centre = np.array([0.0, lateral, eq.vertical])
    axle = matrix_from_yaw_roll_spin(0.0, eq.roll, 0.0)[:, 1]
    wheels = []
    for k in (0, 2):  # left tread, right tread
        d = pair_out[k, L.G_PA:L.G_PA + 3] - centre
        n = pair_out[k, L.G_N:L.G_N + 3]
        wheels.append((float(np.linalg.norm(d - (d @ axle) * axle)), math.atan2(abs(n[1]), n[2]),
                       float(pair_out[k, L.F_FN]), n.copy(), axle))
    return eq, wheels


def _rolling_state(system):
    """Settled centred pose, velocity (V, 0, 0), spin V / r_A (pure rolling)."""
    eq, wheels = settled_contacts(system, 0.0)
    speed = system.model[K.M_SPEED]
    return make_state((0.0, 0.0, eq.vertical), 0.0, eq.roll, speed / wheels[0][0], system.model, speed)


def _advance(system, state, n_steps):
    state = state.copy()
    args = (system.pairs, system.track, system.fresh_contact_state(), K.Wrench(np.zeros(3), np.zeros(3)))
    K.total_wrench(state, system.model, *args)
    args[2].history[:] = args[2].trial
    log = K.Log(np.zeros((1, O.N_COLUMNS)), 0, n_steps + 1, np.zeros(E.N_EVENTS), np.full(E.N_EVENTS, -1.0))
    K.run_steps(state, system.model, *args, n_steps, log)
    return state


def _perturbed(state, delta):
    out = state.copy()
    out[K.ST_POS + 1:K.ST_POS + 3] += delta[0:2]
    out[K.ST_VEL + 1:K.ST_VEL + 3] += delta[2:4]
    q = rotation_matrix(delta[4:7]) @ state[K.ST_Q:K.ST_Q + 9].reshape(3, 3)
    out[K.ST_Q:K.ST_Q + 9] = q.reshape(9)
    out[K.ST_PI:K.ST_PI + 3] += delta[7:10]
    return out


def _difference(state, ref):
    q, q_ref = state[K.ST_Q:K.ST_Q + 9].reshape(3, 3), ref[K.ST_Q:K.ST_Q + 9].reshape(3, 3)
    r = q @ q_ref.T
    theta = 0.5 * np.array([r[2, 1] - r[1, 2], r[0, 2] - r[2, 0], r[1, 0] - r[0, 1]])
    return np.concatenate([state[K.ST_POS + 1:K.ST_POS + 3] - ref[K.ST_POS + 1:K.ST_POS + 3],
                           state[K.ST_VEL + 1:K.ST_VEL + 3] - ref[K.ST_VEL + 1:K.ST_VEL + 3], theta,
                           state[K.ST_PI:K.ST_PI + 3] - ref[K.ST_PI:K.ST_PI + 3]])


def linear_eigenvalues(system, speed: float, n_steps: int = MAP_STEPS) -> np.ndarray:
    """Eigenvalues s [1/s] of the 3D model linearised about pure rolling at ``speed`` [m/s].

    Parameters
    ----------
    system : WheelsetOnRails
        From :func:`railstab.dynamics.build_model` (its speed slot is set here).
    speed : float
        V [m/s].
    n_steps : int
        Time steps per map.
    """
    system.model[K.M_SPEED] = speed
    base = _rolling_state(system)
    inertia = system.model[K.M_INERTIA:K.M_INERTIA + 3]
    scale = np.array([1e-7, 1e-7, 1e-5, 1e-5, 1e-7, 1e-7, 1e-7, *(1e-5 * inertia)])
    jac = np.empty((10, 10))
    for i in range(10):
        delta = np.zeros(10)
        delta[i] = scale[i]
        plus = _advance(system, _perturbed(base, delta), n_steps)
        minus = _advance(system, _perturbed(base, -delta), n_steps)
        jac[:, i] = _difference(plus, minus) / (2.0 * scale[i])
    mu = np.linalg.eigvals(jac)
    return np.log(mu.astype(complex)) / (n_steps * system.model[K.M_DT])


def hunting_eigenvalue(system, speed: float) -> complex:
    """The least-damped oscillatory eigenvalue below :data:`HUNTING_MAX_FREQUENCY`."""
    s = linear_eigenvalues(system, speed)
    modes = s[(s.imag > 1.0) & (s.imag < HUNTING_MAX_FREQUENCY)]
    return complex(modes[np.argmax(modes.real)])


def linearised_critical_speed(wheelset, nonlinear, low: float, high: float, xtol: float = 1e-3):
    """(V_c [m/s], frequency [Hz]): root of the hunting mode's real part in [low, high]."""
    system = build_model(wheelset, nonlinear)
    ends = [hunting_eigenvalue(system, v).real for v in (low, high)]
    if not ends[0] < 0.0 < ends[1]:
        raise RailstabInputError("critical-speed bracket", (low, high),
                                 f"speeds with decay and growth (hunting real parts {ends[0]:.4g}, "
                                 f"{ends[1]:.4g} 1/s)")
    speed = brentq(lambda v: hunting_eigenvalue(system, v).real, low, high, xtol=xtol)
    return speed, hunting_eigenvalue(system, speed).imag / (2.0 * math.pi)


def extrapolated_critical_speed(wheelset, nonlinear, low: float, high: float) -> dict:
    """V_c at the model's dt and dt/2 and its Richardson extrapolation (4 V(dt/2) - V(dt)) / 3 [m/s].

    The integrator is second order, also in the velocity-dependent creep forces
    (they see the predicted step-end velocity, :func:`railstab.dynamics.kernel.run_steps`);
    measured on the ws-creep model: V_c 80.1418, 80.1391, 80.1385 m/s at
    dt = 2e-4, 1e-4, 5e-5 s (differences in ratio 3.9).  With the half-step
    velocity it was 80.40, 80.27, 80.20 m/s at 1e-4, 5e-5, 2.5e-5 s (first order).
    """
    dt = nonlinear.time_step
    coarse = linearised_critical_speed(wheelset, nonlinear, low, high)
    fine = linearised_critical_speed(wheelset, nonlinear.replace(time_step=dt / 2, output_step=max(
        nonlinear.output_step, dt / 2)), low, high)
    return {"time_steps_s": [dt, dt / 2], "speeds_m_s": [coarse[0], fine[0]],
            "frequencies_hz": [coarse[1], fine[1]], "speed_m_s": (4.0 * fine[0] - coarse[0]) / 3.0,
            "frequency_hz": (4.0 * fine[1] - coarse[1]) / 3.0}
