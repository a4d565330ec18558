"""What a sweep computes for each design: the registry of analyses.

An analysis is either

- *vectorised*: ``batch(config_dict, columns) -> {output: array}`` evaluates a
  whole batch of designs in array operations (the linear closed form); or
- *per design*: ``evaluate(config_dict, design) -> {output: scalar}``, a plain,
  picklable module-level function called once per design (on a Dask worker for
  distributed sweeps).  This is the plug for the nonlinear wheelset and the
  bifurcation analysis: register it with :func:`register_evaluator`, or name it
  on the command line as ``--analysis package.module:function``.

``config_dict`` is :meth:`railstab.params.Config.to_dict` (plain data, cheap to
send); ``design`` maps each varied parameter (wheelset field names, or
``table.field`` for other tables) to its value; :func:`~railstab.analysis.sweep.designs.design_config` merges the
two into a validated :class:`~railstab.params.Config`.  A design the analysis
cannot handle (no critical speed, no contact solution...) gives NaN outputs and a
``status`` that says why; it does not stop the sweep.
"""

from __future__ import annotations

import cmath
import functools
import importlib
import inspect
import math
import re
import time
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Callable

import numpy as np

from railstab.analysis.sweep.designs import design_config
from railstab.errors import RailstabInputError
from railstab.params.fields import did_you_mean

#: Status of a design that was evaluated without trouble.
STATUS_OK = "completed"


@dataclass(frozen=True)
class Evaluator:
    """A named analysis a sweep can run.

    Attributes
    ----------
    name : str
    batch : callable
        ``batch(config_dict, columns) -> {output: ndarray}``.
    seconds_per_design : callable
        ``seconds_per_design(config_dict) -> float``: a cost estimate [s] that sets
        the batch size (deterministically, so resumed sweeps batch the same way).
    vectorised : bool
        True when ``batch`` handles a whole batch in array operations.
    wheelset_only : bool
        True when only ``[wheelset]`` fields may be varied.
    description : str
    check : callable, optional
        ``check(config_dict, design)`` raises :class:`RailstabInputError` for a
        design the analysis will refuse (cheap: run before the sweep starts).
    outputs : tuple of str
        The output columns, when known before the sweep (every part file has them,
        NaN where a design gave none); empty: known from the results only.
    """

    name: str
    batch: Callable
    seconds_per_design: Callable
    vectorised: bool = False
    wheelset_only: bool = False
    description: str = ""
    check: Callable | None = None
    outputs: tuple = ()

    def check_output(self, value: str | None, option: str = "--value") -> None:
        """Raise :class:`RailstabInputError` if ``value`` is not one of the declared numeric outputs."""
        numeric = [name for name in self.outputs if name != "status"]
        if value is not None and numeric and value not in numeric:
            raise RailstabInputError(option, value, f"an output column of {self.name}: {', '.join(numeric)}")


def evaluate_rows(evaluate: Callable, config_dict: dict, columns: dict, outputs: tuple = ()) -> dict:
    """Run a per-design ``evaluate`` over a batch; {output: array} in design order.

    Every row gets every output (the declared ``outputs`` and whatever a design
    returned; NaN / "" where a design did not return it) and a ``status``
    (``"completed"`` unless the design's function said otherwise).  A
    :class:`RailstabInputError` of one design (e.g. no critical speed) gives NaN
    outputs and its message as status.
    """
    size = len(next(iter(columns.values()))) if columns else 1
    rows = []
    for i in range(size):
        design = {name: float(values[i]) for name, values in columns.items()}
        try:
            row = evaluate(config_dict, design)
        except (RailstabInputError, ArithmeticError, np.linalg.LinAlgError) as exc:
            row = {"status": f"{exc.__class__.__name__}: {exc}"}
        if not isinstance(row, Mapping):
            raise RailstabInputError("--analysis", getattr(evaluate, "__qualname__", evaluate),
                                     f"a function returning a dict of outputs (it returned {type(row).__name__})")
        row = {"status": STATUS_OK, **row}
        rows.append(row)
    names = list(dict.fromkeys([*outputs, *(k for row in rows for k in row)]))
    out = {}
    for name in names:
        values = [row.get(name) for row in rows]
        if all(v is None or isinstance(v, (int, float, np.number)) and not isinstance(v, bool) for v in values):
            out[name] = np.array([math.nan if v is None else float(v) for v in values])
        else:
            out[name] = np.array(["" if v is None else str(v) for v in values], dtype=object)
    return out


def run_batch(evaluator: Evaluator, config_dict: dict, columns: dict) -> tuple[dict, float]:
    """Evaluate one batch; returns (outputs, compute seconds).  Runs on a worker."""
    start = time.perf_counter()
    outputs = evaluator.batch(config_dict, columns)
    return outputs, time.perf_counter() - start


def warm_up(evaluator: Evaluator) -> str:
    """Nothing but receiving ``evaluator``: unpickling it imports its modules on a worker."""
    return evaluator.name


# -- the linear analyses -----------------------------------------------------------


def critical_speed_closed_form(config_dict: dict, columns: dict) -> dict:
    """Vectorised closed-form critical speed [m/s] (NaN: none) of a batch of designs."""
    from railstab.linear import critical_speed_batch
    from railstab.params import WheelsetParams

    base = WheelsetParams.from_dict(config_dict.get("wheelset", {}))
    return {"critical_speed_m_s": critical_speed_batch(columns, base=base)}


def critical_speed_brent(config_dict: dict, design: dict) -> dict:
    """Critical speed [m/s] and hunting frequency [Hz] of one design by scan + Brent.

    The scan of ``[analysis]`` (speed_min, speed_max, scan_points) sets the cost:
    about 50 us per scan point on one core.
    """
    from railstab.linear import critical_speed

    config = design_config(config_dict, design)
    s = config.analysis
    result = critical_speed(config.wheelset, method="brent", speed_min=s.speed_min, speed_max=s.speed_max,
                            points=s.scan_points)
    return {"critical_speed_m_s": result.speed, "hunting_frequency_hz": result.frequency}


def critical_speed_vehicle(config_dict: dict, design: dict) -> dict:
    """Critical speed [m/s], hunting frequency [Hz] and unstable mode of one vehicle design.

    As the vehicle study finds it (:func:`railstab.analysis.vehicle_study.vehicle_critical_speed`).
    """
    from railstab.analysis.vehicle_study import vehicle_critical_speed
    from railstab.linear import eigen_analysis
    from railstab.linear.vehicle import system_of

    config = design_config(config_dict, design)
    if config.vehicle is None:
        raise RailstabInputError("--analysis", "critical-speed-vehicle", "a config with a [vehicle] table")
    model = system_of(config)
    result = vehicle_critical_speed(model, config.analysis)
    mode = eigen_analysis(model, result.speed).hunting_mode
    return {"critical_speed_m_s": result.speed, "hunting_frequency_hz": result.frequency,
            "unstable_mode": mode.label if mode else ""}


#: The outputs of the vehicle's linear critical speed, per design or batched.
VEHICLE_OUTPUTS = ("critical_speed_m_s", "hunting_frequency_hz", "unstable_mode", "status")
#: Designs per call of the batched vehicle critical speed (its arrays take ~10 kB per design).
VEHICLE_CHUNK = 2000


def critical_speed_vehicle_batch(config_dict: dict, columns: dict) -> dict:
    """:func:`critical_speed_vehicle` of a batch of designs at once, where the varied fields allow it.

    Where every varied field is a vehicle field that enters the equations linearly
    (suspension stiffness and damping, masses, inertias, one wheel-rail field: what
    :class:`railstab.linear.vehicle_batch.VehicleBatch` accepts), the designs are solved
    together by :func:`railstab.linear.vehicle_batch.critical_speed_batch_vehicle` (each
    speed a Hopf point at which the design is shown stable just below, by a certificate or
    its eigenvalues; an unstable window lower down, closed again before that speed, is not
    looked for, while the design alone finds one where its scan steps into it), and each unstable mode is
    named from its eigenvector at the crossing (:func:`railstab.linear.vehicle_batch.crossing_shapes`,
    :func:`railstab.linear.vehicle_modes.mode_label`).  Every other case goes design by
    design through :func:`critical_speed_vehicle`: other fields, a wheel-rail field of a config
    whose ``[profiles]`` replace it, a design the field checks refuse or one with no
    critical speed in ``[analysis]`` (so its status says why, word for word).
    """
    from railstab.linear.stability import Mode
    from railstab.linear.vehicle_batch import critical_speed_batch_vehicle, crossing_shapes
    from railstab.linear.vehicle_modes import mode_label

    names = list(columns)
    size = len(columns[names[0]]) if names else 1
    config = design_config(config_dict, {})
    batch = _vehicle_batch(config, names)
    if batch is None:
        return evaluate_rows(critical_speed_vehicle, config_dict, columns, outputs=VEHICLE_OUTPUTS)
    model = batch.model
    names_of_shape = tuple(model.names)
    values = np.column_stack([np.asarray(columns[name], dtype=float) for name in names])
    speeds = np.full(size, np.nan)
    frequencies = np.full(size, np.nan)
    labels = np.full(size, "", dtype=object)
    good = _valid_vehicle_designs(config_dict, config.vehicle, names, values)
    for start in range(0, size, VEHICLE_CHUNK):
        index = start + np.flatnonzero(good[start:start + VEHICLE_CHUNK])
        if index.size:
            try:
                speeds[index], frequencies[index], _ = critical_speed_batch_vehicle(
                    batch, values[index], speed_min=config.analysis.speed_min, speed_max=config.analysis.speed_max)
            except RailstabInputError:  # (the base has no critical speed in range) design by design, below
                pass
    found = np.flatnonzero(np.isfinite(speeds))
    for start in range(0, found.size, VEHICLE_CHUNK):
        index = found[start:start + VEHICLE_CHUNK]
        omegas = 2 * np.pi * frequencies[index]
        shapes = crossing_shapes(batch.designs(values[index]), speeds[index], omegas)
        for i, omega, shape in zip(index, omegas.tolist(), shapes.tolist()):  # Python numbers: 20 % faster
            if all(map(cmath.isfinite, shape)):
                labels[i] = mode_label(Mode(1j * omega, omega / (2 * np.pi), 0.0, shape, names_of_shape), model)
            else:  # no eigenvector from the bordered solve: the design alone names its mode
                speeds[i] = np.nan
    out = {"critical_speed_m_s": speeds, "hunting_frequency_hz": frequencies, "unstable_mode": labels,
           "status": np.full(size, STATUS_OK, dtype=object)}
    rest = np.flatnonzero(~np.isfinite(speeds))
    if rest.size:  # refused, or no critical speed: the design alone says why
        alone = evaluate_rows(critical_speed_vehicle, config_dict, {n: np.asarray(columns[n])[rest] for n in names},
                              outputs=VEHICLE_OUTPUTS)
        for key in VEHICLE_OUTPUTS:
            if out[key].dtype == object:  # a text column ("" where no design of ``rest`` gave one)
                out[key][rest] = ["" if isinstance(v, float) else v for v in alone[key]]
            else:
                out[key][rest] = alone[key]
    return out


def _vehicle_batch(config, names: list):
    """The :class:`~railstab.linear.vehicle_batch.VehicleBatch` of a vehicle config's varied ``names``,
    or None where they cannot be batched (see :func:`critical_speed_vehicle_batch`)."""
    from railstab.linear.vehicle import system_of
    from railstab.linear.vehicle_batch import VehicleBatch

    if config.vehicle is None:
        raise RailstabInputError("--analysis", "critical-speed-vehicle", "a config with a [vehicle] table")
    fields = [name.removeprefix("vehicle.") for name in names]
    if not names or not all(name.startswith("vehicle.") for name in names) or (
            "profiles" in config.extra and any(f.startswith("wheel_rail.") for f in fields)):
        return None
    try:
        return VehicleBatch(system_of(config), fields)
    except (RailstabInputError, ValueError, TypeError):
        # a field that does not enter the equations linearly, or is no number (the design checks say so)
        return None


def for_designs(evaluator: Evaluator, config, names: list) -> Evaluator:
    """The evaluator a sweep of ``names`` on ``config`` runs for ``evaluator``: the vehicle's linear
    critical speed batched where its fields allow (:func:`critical_speed_vehicle_batch`) and the base
    design has a critical speed in ``[analysis]`` (the batch starts from its crossing; without one
    every design goes alone, on Dask), else as it is."""
    from railstab.linear.stability import NoCriticalSpeed, critical_speed

    if evaluator.name != "critical-speed-vehicle" or evaluator.vectorised or config.vehicle is None:
        return evaluator
    batch = _vehicle_batch(config, names)
    if batch is None:
        return evaluator
    try:
        critical_speed(batch.model, method="newton", speed_min=config.analysis.speed_min,
                       speed_max=config.analysis.speed_max, points=40)
    except NoCriticalSpeed:
        return evaluator
    return VEHICLE_BATCHED


def _valid_vehicle_designs(config_dict: dict, vehicle, names: list, values: np.ndarray) -> np.ndarray:
    """Which designs (rows of ``values``) pass the config's field checks, as
    :func:`~railstab.analysis.sweep.designs.design_config` makes them (``vehicle``: the config's).

    Each value through its field's own checks, in array operations
    (:func:`railstab.params.vehicle.field_accepts`); a design with a value of 0 as well through
    the whole check (2 ms), for the one check that joins fields (an element with every
    stiffness and damping entry zero).
    """
    from railstab.params.vehicle import field_accepts

    good = np.ones(len(values), dtype=bool)
    for j, name in enumerate(names):
        good &= field_accepts(vehicle, name.removeprefix("vehicle."), values[:, j])
    for i in np.flatnonzero(good & np.any(values == 0.0, axis=1)):
        try:
            design_config(config_dict, dict(zip(names, values[i].tolist())))
        except RailstabInputError:
            good[i] = False
    return good


def _brent_seconds(config_dict: dict) -> float:
    points = config_dict.get("analysis", {}).get("scan_points", 300)
    return 5e-5 * max(float(points), 50.0)


def _constant(seconds: float) -> Callable:
    return functools.partial(_return, seconds)


def _return(value, _config_dict):
    return value


def per_design(evaluate: Callable, name: str, seconds: "float | Callable" = 1.0,
               description: str = "", check: Callable | None = None, outputs: tuple = ()) -> Evaluator:
    """An :class:`Evaluator` from a per-design ``evaluate(config_dict, design)``."""
    cost = seconds if callable(seconds) else _constant(float(seconds))
    outputs = tuple(dict.fromkeys([*outputs, "status"])) if outputs else ()
    return Evaluator(name=name, batch=functools.partial(evaluate_rows, evaluate, outputs=outputs),
                     seconds_per_design=cost,
                     description=description or (evaluate.__doc__ or "").strip().split("\n")[0],
                     check=check or design_config, outputs=outputs)


_REGISTRY: dict[str, Evaluator] = {}

#: Analyses on the nonlinear models: name -> description.  Their modules (``evaluate``,
#: ``seconds_per_design``, ``check``) are imported when first used, so that a linear
#: sweep does not load the compiled kernels.
PLUGINS = {
    "nonlinear": "a time simulation of the nonlinear wheelset per design (railstab.dynamics)",
    "bifurcation": "the nonlinear critical speed per design (bifurcation diagram by continuation)",
    "nonlinear-vehicle": "a vehicle's nonlinear critical speed per design (ramp-down of its multibody model); "
                         "nonlinear and bifurcation run it on a vehicle config",
}

#: What a wheelset analysis runs on a config with a ``[vehicle]`` table.
VEHICLE_ANALYSES = {"critical-speed": "critical-speed-vehicle", "nonlinear": "nonlinear-vehicle",
                    "bifurcation": "nonlinear-vehicle"}


def _plugin_module(name: str):
    if name == "nonlinear":
        from railstab.analysis.sweep import nonlinear as module
    elif name == "nonlinear-vehicle":
        from railstab.analysis.sweep import nonlinear_vehicle as module
    else:
        from railstab.analysis.sweep import bifurcation as module
    return module


def register_evaluator(evaluator: Evaluator) -> Evaluator:
    """Make ``evaluator`` available to sweeps under its name."""
    _REGISTRY[evaluator.name] = evaluator
    return evaluator


register_evaluator(Evaluator(
    name="critical-speed", batch=critical_speed_closed_form, seconds_per_design=_constant(1e-7),
    vectorised=True, wheelset_only=True,
    description="Carter's linear critical speed, closed-form Routh-Hurwitz, vectorised",
    outputs=("critical_speed_m_s",)))
register_evaluator(per_design(
    critical_speed_brent, "critical-speed-brent", _brent_seconds,
    "Carter's linear critical speed by eigenvalue scan + Brent, one design at a time",
    outputs=("critical_speed_m_s", "hunting_frequency_hz")))


register_evaluator(per_design(
    critical_speed_vehicle, "critical-speed-vehicle", 0.05,
    "a vehicle's linear critical speed (scan + Newton on the crossing eigenvalue) and its unstable mode; "
    "batched where the fields varied enter the equations linearly",
    outputs=VEHICLE_OUTPUTS))
#: The same analysis when its designs can be batched (:func:`for_designs`).
VEHICLE_BATCHED = Evaluator(
    name="critical-speed-vehicle", batch=critical_speed_vehicle_batch, seconds_per_design=_constant(2e-4),
    vectorised=True, check=design_config, outputs=VEHICLE_OUTPUTS,
    description="a vehicle's linear critical speed and its unstable mode, by the batched Hopf Newton")


def available_analyses() -> list[str]:
    return sorted(set(_REGISTRY) | set(PLUGINS))


def get_evaluator(name: str) -> Evaluator:
    """The registered analysis ``name``, a plug-in, or ``package.module:function``."""
    if name in _REGISTRY:
        return _REGISTRY[name]
    if name in PLUGINS:
        module = _plugin_module(name)
        return register_evaluator(per_design(module.evaluate, name, module.seconds_per_design, PLUGINS[name],
                                             module.check, getattr(module, "OUTPUTS", ())))
    allowed = (f"one of {', '.join(available_analyses())}, or package.module:function for your own "
               "evaluate(config_dict, design) -> dict")
    if not _IMPORT_PATH.fullmatch(str(name)):
        raise RailstabInputError("--analysis", name, allowed + did_you_mean(name, available_analyses()))
    function = _import_function(name, name)
    try:
        inspect.signature(function).bind({}, {})
    except TypeError:
        raise RailstabInputError("--analysis", name, "a function evaluate(config_dict, design) -> dict "
                                 "(it does not take those two arguments)") from None
    except ValueError:  # no signature to inspect (a built-in): the first design will tell
        pass
    return per_design(function, name)


#: ``package.module:function`` of a user's own analysis.
_IMPORT_PATH = re.compile(r"[A-Za-z_]\w*(\.[A-Za-z_]\w*)*:[A-Za-z_]\w*")


def _import_function(target: str, name: str) -> Callable:
    module_name, _, attr = target.partition(":")
    try:
        function = getattr(importlib.import_module(module_name), attr)
    except (ImportError, AttributeError) as exc:
        raise RailstabInputError(
            "--analysis", name, f"an available analysis: {target} (evaluate(config_dict, design) -> dict) "
            f"is not installed or cannot be imported ({exc.__class__.__name__}: {exc})") from None
    if not callable(function):
        raise RailstabInputError("--analysis", name, f"{target} to be a function")
    return function
