"""A vehicle described as data: rigid bodies, suspension elements and wheelsets.

A vehicle is a list of bodies (wheelsets, bogie frames, car bodies) and a list of
elements that join two bodies, or a body and the track frame.  Linear models are
assembled from this description element by element (:mod:`railstab.linear.vehicle`),
so a single wheelset, a bogie and a whole car are the same code with longer tables.

Frames and conventions
----------------------
The vehicle frame moves along the track at the forward speed V: x forward, y left,
z up from the plane of the rail tops, origin at the vehicle's centre (any point the
user chooses).  Every position (a body's centre of gravity, an element's attachment
point) is given in this frame [m].  Rotations are roll phi about x, pitch theta about
y and yaw psi about z (right-handed).

TOML layout
-----------
::

    [vehicle]
    name = "two-axle bogie"
    dofs = ["y", "psi", "phi"]        # free motions of frames and car bodies

    [vehicle.wheel_rail]              # every wheelset's wheel-rail data (defaults)
    conicity = 0.2                    # any [wheelset] field of a wheelset config

    [[vehicle.bodies]]
    name = "frame"
    kind = "frame"                    # "wheelset", "frame" or "carbody"
    mass = 2600.0
    roll_inertia = 1600.0             # pitch_inertia, yaw_inertia likewise
    x = 0.0
    z = 0.6                           # height of the centre of gravity

    [[vehicle.elements]]
    name = "primary front"
    kind = "spring_damper"            # "spring_damper", "maxwell" or "bump_stop"
    between = ["frame", "front"]      # the second may be "track"
    at = [1.25, 1.0, 0.45]
    mirror = true                     # and its mirror image at y -> -y
    stiffness = [9e6, 4.5e6, 1.2e6]   # along x, y, z [N/m]
    damping = [0.0, 0.0, 1.5e4]       # [N s/m]

A wheelset body moves in y and psi only (its roll follows the contact, its vertical
motion and pitch are held by the rails); its ``mass`` and ``yaw_inertia`` are the
body's, its wheel-rail data (rolling radius, conicity, creep coefficients, normal load,
contact angle...) are the fields of :class:`~railstab.params.WheelsetParams`, taken from
``[vehicle.wheel_rail]`` and overridden per body.  Its own suspension fields of that
class (``lateral_stiffness``, ``yaw_stiffness``) are not used: a vehicle's suspension
is its elements.
"""

from __future__ import annotations

import copy
import dataclasses
import math
from dataclasses import dataclass, field

from railstab.errors import RailstabInputError
from railstab.params.base import ParameterSet
from railstab.params.fields import FieldSpec, check_one_of, resolve_name, shown_value
from railstab.params.wheelset import WHEELSET_FIELDS, WheelsetParams

BODY_KINDS = ("wheelset", "frame", "carbody")
ELEMENT_KINDS = ("spring_damper", "maxwell", "bump_stop")
#: Every motion a frame or car body may have, in this order in the state vector.
ALL_DOFS = ("y", "psi", "phi", "z", "theta")
WHEELSET_DOFS = ("y", "psi")
#: The body name an element uses for the track frame (fixed; moves at V).
TRACK = "track"

# Plausibility limits catch unit slips: a car body of "32" kg (tonnes typed), a
# stiffness of "1200" N/m (kN/m typed), a height of "600" m (mm typed).  They admit
# scaled roller-rig models (a 1:5 wheelset weighs about 10 kg).
_BODY_FIELDS = [
    FieldSpec("mass", "kg", "m", "mass", lower=1.0, upper=2e5),
    FieldSpec("roll_inertia", "kg m^2", "I_x", "moment of inertia about x (roll) at the centre of gravity",
              lower=1e-3, upper=5e6),
    FieldSpec("pitch_inertia", "kg m^2", "I_y", "moment of inertia about y (pitch) at the centre of gravity",
              lower=1e-3, upper=5e7),
    FieldSpec("yaw_inertia", "kg m^2", "I_z", "moment of inertia about z (yaw) at the centre of gravity",
              lower=1e-3, upper=5e7),
    FieldSpec("x", "m", "x", "longitudinal position of the centre of gravity (forward > 0)",
              lower=-100.0, upper=100.0),
    FieldSpec("z", "m", "z", "height of the centre of gravity above the rail tops", lower=0.0, upper=10.0),
]
BODY_FIELDS: dict[str, FieldSpec] = {spec.name: spec for spec in _BODY_FIELDS}

#: Each entry of the vector fields of an element: allowed values (0 = no element in
#: that direction; a non-zero value must be plausible for a rail vehicle).
VECTOR_FIELDS: dict[str, FieldSpec] = {
    spec.name: spec for spec in [
        FieldSpec("at", "m", "r", "attachment point (x, y, z) in the vehicle frame", lower=-100.0, upper=100.0),
        FieldSpec("at_other", "m", "r_b", "attachment point on the second body, if not `at`",
                  lower=-100.0, upper=100.0),
        FieldSpec("stiffness", "N/m", "k", "stiffness along x, y, z", lower=0.0, upper=1e10),
        FieldSpec("damping", "N s/m", "c", "viscous damping along x, y, z", lower=0.0, upper=1e8),
        FieldSpec("rotational_stiffness", "N m/rad", "k_rot", "stiffness about x, y, z (roll, pitch, yaw)",
                  lower=0.0, upper=1e10),
        FieldSpec("rotational_damping", "N m s/rad", "c_rot", "damping about x, y, z", lower=0.0, upper=1e9),
    ]
}
#: Smallest non-zero stiffness and damping that is plausible [N/m, N s/m, N m/rad, N m s/rad]: a
#: kN/m value typed as N/m falls below it; a 1:5 roller-rig model (stiffness ~ 1/125) stays above.
PLAUSIBLE_MIN = {"stiffness": 1e4, "damping": 100.0, "rotational_stiffness": 100.0, "rotational_damping": 10.0}

#: ``[vehicle.wheel_rail.hertz]`` (or ``hertz = {...}`` on a wheelset): the creep coefficients
#: f11, f22, f23, f33 from Hertz's contact and Kalker's coefficients at the wheelset's load.
HERTZ_FIELDS: dict[str, FieldSpec] = {
    spec.name: spec for spec in [
        FieldSpec("wheel_lateral_curvature", "1/m", "k_wy", "curvature of the wheel profile across the rail at "
                  "the contact (0 for a cone, < 0 for a concave tread)", lower=-100.0, upper=1000.0),
        FieldSpec("rail_lateral_curvature", "1/m", "k_ry", "curvature of the rail head across it at the contact "
                  "(1/0.3 m for the 60E1 crown)", lower=-100.0, upper=1000.0),
        FieldSpec("young_modulus", "Pa", "E", "Young's modulus of wheel and rail", lower=1e9, upper=1e13),
        FieldSpec("poisson_ratio", "-", "nu", "Poisson's ratio of wheel and rail", lower=0.0, upper=0.5,
                  upper_open=True),
    ]
}
HERTZ_DEFAULTS = {"young_modulus": 2.1e11, "poisson_ratio": 0.3}
CREEP_FIELDS = ("f11", "f22", "f23", "f33")

_ELEMENT_SCALARS = [
    FieldSpec("series_stiffness", "N/m", "k_s", "Maxwell element: spring in series with the damper "
              "(inf = a plain damper)", lower=1e3, upper=math.inf),
    FieldSpec("line_damping", "N s/m", "c_s", "Maxwell element: damping along its line",
              lower=10.0, upper=1e8),
    FieldSpec("clearance", "m", "g", "bump stop: lateral clearance before contact", lower=0.0, upper=1.0),
    FieldSpec("stop_stiffness", "N/m", "k_stop", "bump stop: stiffness once closed", lower=1e3, upper=1e10),
]
ELEMENT_SCALARS: dict[str, FieldSpec] = {spec.name: spec for spec in _ELEMENT_SCALARS}
#: Which fields each kind of element reads (anything else given is an error).
ELEMENT_FIELDS = {
    "spring_damper": ("at", "at_other", "stiffness", "damping", "rotational_stiffness", "rotational_damping"),
    "maxwell": ("at", "at_other", "series_stiffness", "line_damping"),
    "bump_stop": ("at", "at_other", "clearance", "stop_stiffness"),
}
_ELEMENT_KEYS = ("name", "kind", "between", "mirror") + tuple(VECTOR_FIELDS) + tuple(ELEMENT_SCALARS)


def _check_name(value, where: str, taken: set) -> str:
    if not isinstance(value, str) or not value.strip() or len(value) > 64:
        raise RailstabInputError(where, shown_value(value), "a name of 1 to 64 characters")
    if value == TRACK:
        raise RailstabInputError(where, value, f"a name other than {TRACK!r} (that is the track frame)")
    if value in taken:
        raise RailstabInputError(where, value, "a name no other body or element of the vehicle has")
    return value


def _choice(value, where: str, choices: tuple) -> str:
    return check_one_of(where, value, choices)


@dataclass(frozen=True)
class Body(ParameterSet, table="body", fields=BODY_FIELDS, other_fields=("name", "kind", "wheel_rail", "hertz"),
           description="body fields"):
    """One rigid body of a vehicle.

    Attributes
    ----------
    name : str
    kind : {"wheelset", "frame", "carbody"}
    mass : float
        m [kg].
    roll_inertia, pitch_inertia, yaw_inertia : float
        I_x, I_y, I_z at the centre of gravity [kg m^2].
    x : float
        Longitudinal position of the centre of gravity [m], forward > 0.
    z : float
        Height of the centre of gravity above the rail tops [m].
    wheel_rail : WheelsetParams or None
        A wheelset's wheel-rail data (None for other bodies); its ``mass`` and
        ``yaw_inertia`` equal the body's.
    hertz : dict or None
        A wheelset's contact curvatures and elastic constants (:data:`HERTZ_FIELDS`)
        when its creep coefficients come from Hertz and Kalker at its normal load
        (``railstab.linear.vehicle.wheel_rail_of``); None when they are given.
    """

    name: str = "body"
    kind: str = "frame"
    mass: float = 1000.0
    roll_inertia: float = 1000.0
    pitch_inertia: float = 1000.0
    yaw_inertia: float = 1000.0
    x: float = 0.0
    z: float = 0.5
    wheel_rail: WheelsetParams | None = None
    hertz: dict | None = None

    def __post_init__(self):
        self.check_fields()

    @property
    def is_wheelset(self) -> bool:
        return self.kind == "wheelset"


@dataclass(frozen=True)
class Element:
    """A suspension element between two bodies (or a body and the track frame).

    Attributes
    ----------
    name : str
    kind : {"spring_damper", "maxwell", "bump_stop"}
        ``spring_damper``: linear springs and viscous dampers along the vehicle
        axes x, y, z and about them, acting on the relative motion of the
        attachment points; ``maxwell``: a damper in series with a spring along the
        line from ``at`` to ``at_other`` (a yaw damper; one extra state);
        ``bump_stop``: a lateral stop with a clearance (open in a linear model).
    between : tuple of str
        The two bodies; the second may be ``"track"``.  The force on the first is
        k (u_second - u_first) + c (v_second - v_first).
    at, at_other : tuple of float
        Attachment points on the first and the second body [m] (vehicle frame).
    stiffness, damping : tuple of float
        Along x, y, z [N/m], [N s/m].
    rotational_stiffness, rotational_damping : tuple of float
        About x, y, z [N m/rad], [N m s/rad].
    series_stiffness, line_damping : float
        Maxwell element [N/m], [N s/m].
    clearance, stop_stiffness : float
        Bump stop [m], [N/m].
    """

    name: str
    kind: str
    between: tuple
    at: tuple
    at_other: tuple
    stiffness: tuple = (0.0, 0.0, 0.0)
    damping: tuple = (0.0, 0.0, 0.0)
    rotational_stiffness: tuple = (0.0, 0.0, 0.0)
    rotational_damping: tuple = (0.0, 0.0, 0.0)
    series_stiffness: float = math.inf
    line_damping: float = 0.0
    clearance: float = 0.0
    stop_stiffness: float = 0.0

    def mirrored(self) -> Element:
        """The mirror image in the plane y = 0 (the right-hand twin of a left element)."""
        flip = lambda p: (p[0], -p[1], p[2])
        return dataclasses.replace(self, name=f"{self.name} (mirror)", at=flip(self.at),
                                   at_other=flip(self.at_other))

    def to_dict(self) -> dict:
        out = {"name": self.name, "kind": self.kind, "between": list(self.between), "at": list(self.at)}
        if self.at_other != self.at:
            out["at_other"] = list(self.at_other)
        for key in ELEMENT_FIELDS[self.kind]:
            if key in ("at", "at_other"):
                continue
            value = getattr(self, key)
            out[key] = list(value) if isinstance(value, tuple) else value
        return out


def _vector(value, where: str, spec: FieldSpec, key: str) -> tuple:
    if not isinstance(value, list) or len(value) != 3:
        raise RailstabInputError(where, shown_value(value), f"a list of 3 numbers (x, y, z) [{spec.unit}]")
    numbers = []
    for i, v in enumerate(value):
        try:
            numbers.append(spec.check(v))
        except RailstabInputError:
            raise RailstabInputError(f"{where}[{i}]", shown_value(v), spec.allowed()) from None
        low = PLAUSIBLE_MIN.get(key)
        if low is not None and not _plausible(numbers[-1], low):
            raise RailstabInputError(f"{where}[{i}]", v, f"0 or a value >= {low:g} [{spec.unit}] "
                                     "(a smaller one is implausible for a rail vehicle: a unit slip, "
                                     "kN/m typed as N/m?)")
    return tuple(numbers)


def _plausible(value, low: float):
    """True where ``value`` (a float or, elementwise, an array) is 0 or at least ``low``, or negative
    (which the field's range refuses): a suspension entry between 0 and ``low`` is a unit slip."""
    return (value <= 0.0) | (value >= low)


def field_accepts(vehicle: Vehicle, path: str, values):
    """Which of ``values`` (an array) the checks of the field ``path`` (as :meth:`Vehicle.replace_field`
    takes it) accept, each on its own with the rest of ``vehicle`` as it is: the field's range and,
    for a suspension entry, its plausibility limit.  The checks that join fields (an element all of
    whose stiffness and damping entries are zero) are not made: a value of 0 needs the whole check."""
    import numpy as np

    owner, key, position = _split_path(path, "<values>")
    values = np.asarray(values, dtype=float)
    finite = np.isfinite(values)
    if owner == "wheel_rail":
        return finite & WHEELSET_FIELDS[WheelsetParams.field_name(key, "vehicle.wheel_rail.")].within(values)
    row = _source_row(vehicle.source, owner)
    if owner in {b.name for b in vehicle.bodies}:
        spec = BODY_FIELDS.get(key) or WHEELSET_FIELDS[WheelsetParams.field_name(key, f"vehicle.{owner}.")]
        return finite & spec.within(values)
    if position is None or key not in VECTOR_FIELDS:
        if key not in ELEMENT_SCALARS or (key == "series_stiffness" and row.get(key) == math.inf):
            raise RailstabInputError(f"vehicle.{path}", "<values>", "a numeric field of the element")
        return finite & ELEMENT_SCALARS[key].within(values)
    accepted = finite & VECTOR_FIELDS[key].within(values)
    low = PLAUSIBLE_MIN.get(key)
    return accepted & _plausible(values, low) if low is not None else accepted


def element_from_dict(data, where: str, bodies: dict, taken: set) -> list:
    """One element table -> the element (and its mirror image if ``mirror = true``)."""
    if not isinstance(data, dict):
        raise RailstabInputError(where, shown_value(data), "a table of element fields")
    # a misspelt key is named on the element's name where it has one (an index is hard to count)
    label = f"element {data['name']!r}" if isinstance(data.get("name"), str) and data["name"] else where
    for key in data:
        if key not in _ELEMENT_KEYS:
            resolve_name(key, dict.fromkeys(_ELEMENT_KEYS), f"{label}.")
    name = _check_name(data.get("name"), f"{where}.name", taken)
    where = f"element {name!r}"
    kind = _choice(data.get("kind", "spring_damper"), f"{where}.kind", ELEMENT_KINDS)
    for key in data:
        if key in VECTOR_FIELDS or key in ELEMENT_SCALARS:
            if key not in ELEMENT_FIELDS[kind]:
                raise RailstabInputError(f"{where}.{key}", shown_value(data[key]),
                                         f"no {key} on a {kind} element (it takes "
                                         f"{', '.join(ELEMENT_FIELDS[kind])})")
    between = data.get("between")
    if (not isinstance(between, list) or len(between) != 2
            or not all(isinstance(b, str) for b in between)):
        raise RailstabInputError(f"{where}.between", shown_value(between),
                                 f"two body names, e.g. [\"frame\", \"{TRACK}\"]")
    for i, body in enumerate(between):
        if body != TRACK and body not in bodies:
            check_one_of(f"{where}.between[{i}]", body, [*bodies, TRACK])
    if between[0] == between[1]:
        raise RailstabInputError(f"{where}.between", between, "two different bodies (it joins a body to itself)")
    if between[0] == TRACK:
        raise RailstabInputError(f"{where}.between", between, f"a body first and \"{TRACK}\" (if any) second")
    if "at" not in data:
        raise RailstabInputError(f"{where}.at", "<missing>", "the attachment point [x, y, z] [m]")
    values = {key: _vector(data[key], f"{where}.{key}", VECTOR_FIELDS[key], key)
              for key in VECTOR_FIELDS if key in data}
    values.setdefault("at_other", values["at"])
    for key in ELEMENT_SCALARS:
        if key == "series_stiffness" and data.get(key) == math.inf:
            values[key] = math.inf  # a rigid series spring: the element is a plain damper
        elif key in data:
            values[key] = ELEMENT_SCALARS[key].check(data[key], f"{where}.")
    _check_kind_fields(kind, values, where)
    mirror = data.get("mirror", False)
    if not isinstance(mirror, bool):
        raise RailstabInputError(f"{where}.mirror", shown_value(mirror), "true or false")
    element = Element(name=name, kind=kind, between=tuple(between), **values)
    if not mirror:
        return [element]
    if element.at[1] == 0.0 and element.at_other[1] == 0.0:
        raise RailstabInputError(f"{where}.mirror", True, "false for an element on the centre line (y = 0): "
                                 "its mirror image would be itself")
    return [element, element.mirrored()]


def _check_kind_fields(kind: str, values: dict, where: str) -> None:
    if kind == "maxwell":
        for key in ("series_stiffness", "line_damping"):
            if key not in values:
                raise RailstabInputError(f"{where}.{key}", "<missing>", ELEMENT_SCALARS[key].allowed())
        length = math.dist(values["at"], values["at_other"])
        if length < 1e-3:
            raise RailstabInputError(f"{where}.at_other", list(values["at_other"]),
                                     "a point at least 1 mm from `at`: the element acts along the line "
                                     "between its two points")
    elif kind == "bump_stop":
        for key in ("clearance", "stop_stiffness"):
            if key not in values:
                raise RailstabInputError(f"{where}.{key}", "<missing>", ELEMENT_SCALARS[key].allowed())
    elif not any(any(values.get(key, ())) for key in ELEMENT_FIELDS["spring_damper"][2:]):
        raise RailstabInputError(f"{where}.stiffness", "<all zero>",
                                 "at least one non-zero stiffness or damping (an element that does nothing "
                                 "is a typo)")


@dataclass(frozen=True)
class Vehicle:
    """A vehicle: bodies, suspension elements and the free motions of its bodies.

    Attributes
    ----------
    name : str
    dofs : tuple of str
        Motions of frames and car bodies, a subset of ``("y", "psi", "phi", "z",
        "theta")`` that contains y and psi; wheelsets always have (y, psi).
    bodies : tuple of Body
    elements : tuple of Element
        After mirroring (each mirrored element appears twice).
    wheel_rail : WheelsetParams
        The wheel-rail data every wheelset starts from.
    """

    name: str
    dofs: tuple
    bodies: tuple
    elements: tuple
    wheel_rail: WheelsetParams = field(default_factory=WheelsetParams)
    source: dict = field(default_factory=dict, compare=False, repr=False)

    @property
    def wheelsets(self) -> list:
        return [b for b in self.bodies if b.is_wheelset]

    def per_wheelset(self, value, name: str) -> list:
        """``value`` repeated for every wheelset, or ``value`` itself when it is a list/tuple
        of one per wheelset (in the order of :attr:`wheelsets`); ``name`` names it in the error."""
        count = len(self.wheelsets)
        if not isinstance(value, (list, tuple)):
            return [value] * count
        if len(value) != count:
            raise RailstabInputError(name, f"{len(value)} entries", f"one per wheelset ({count})")
        return list(value)

    def body(self, name: str) -> Body:
        for b in self.bodies:
            if b.name == name:
                return b
        raise RailstabInputError("body", name, f"one of {', '.join(b.name for b in self.bodies)}")

    def to_dict(self) -> dict:
        """The TOML table ``[vehicle]`` this vehicle was read from (with any overrides applied)."""
        return dict(self.source)

    def replace_field(self, path: str, value) -> Vehicle:
        """A copy with one field changed: ``wheel_rail.conicity``, ``<body>.mass``, ``<element>.stiffness``.

        ``<element>.stiffness[1]`` changes one entry of a vector field.  The changed
        description is validated as a whole, as a config file is.
        """
        return self.replace_fields({path: value})

    def replace_fields(self, values: dict) -> Vehicle:
        """A copy with every ``{path: value}`` changed (paths as :meth:`replace_field`), validated once."""
        source = copy.deepcopy(self.source)
        for path, value in values.items():
            owner, key, position = _split_path(path, value)
            if owner == "wheel_rail":
                source["wheel_rail"] = {**source.get("wheel_rail", {}), key: value}
                continue
            row = _source_row(source, owner)
            row[key] = value if position is None else _entry_replaced(row, key, position, value, path)
        return vehicle_from_dict(source)

    def field_value(self, path: str):
        """The value a path (as :meth:`replace_field` takes it) has in this vehicle's description."""
        owner, key, position = _split_path(path, "<read>")
        if owner == "wheel_rail":
            return getattr(self.wheel_rail, WheelsetParams.field_name(key, "vehicle.wheel_rail."))
        row = _source_row(self.source, owner)
        if key not in row:
            raise RailstabInputError(f"vehicle.{path}", "<not set>", f"a field that {owner!r} sets in the config")
        return row[key] if position is None else row[key][_entry_index(row, key, position, path, "<read>")]


def _split_path(path: str, value) -> tuple:
    """``"<owner>.<field>[i]"`` -> (owner, field, "i" or None)."""
    owner, dot, key = path.rpartition(".")
    key, bracket, index = key.partition("[")
    if not dot or not key:
        raise RailstabInputError(f"vehicle.{path}", value,
                                 "vehicle.<body or element name>.<field>, or vehicle.wheel_rail.<field>")
    return owner, key, index.rstrip("]") if bracket else None


def _source_row(source: dict, owner: str) -> dict:
    """The body or element table named ``owner`` in a [vehicle] source (an error with a suggestion if none)."""
    for table in ("bodies", "elements"):
        for row in source.get(table, []):
            if row.get("name") == owner:
                return row
    names = [row.get("name") for t in ("bodies", "elements") for row in source.get(t, [])]
    resolve_name(owner, dict.fromkeys([*names, "wheel_rail"]), "vehicle.")  # raises: owner is unknown
    raise AssertionError(owner)


def _entry_index(row: dict, key: str, position: str, path: str, value) -> int:
    """Entry ``position`` (the text between the brackets) of row ``key``'s vector, checked."""
    vector = row.get(key, [0.0, 0.0, 0.0])
    if not isinstance(vector, list) or not position.isdigit() or int(position) >= len(vector):
        size = len(vector) if isinstance(vector, list) else 3
        raise RailstabInputError(f"vehicle.{path}", value, f"an index 0..{size - 1} of {key} (x, y, z)")
    return int(position)


def _entry_replaced(row: dict, key: str, position: str, value, path: str) -> list:
    """Row ``key``'s vector with entry ``position`` set to ``value``."""
    vector = list(row.get(key, [0.0, 0.0, 0.0]))
    vector[_entry_index(row, key, position, path, value)] = value
    return vector


def _wheel_rail(data, where: str) -> tuple[WheelsetParams, dict | None]:
    """The ``[vehicle.wheel_rail]`` table: wheelset fields and an optional ``hertz`` table."""
    if data is None:
        return WheelsetParams(), None
    if not isinstance(data, dict):
        raise RailstabInputError(where, shown_value(data), "a table of wheelset fields")
    data = dict(data)
    hertz = _hertz(data.pop("hertz", None), data, f"{where}.hertz")
    return WheelsetParams.from_dict(data, base=WheelsetParams(), where=f"{where}."), hertz


def _hertz(table, fields: dict, where: str) -> dict | None:
    """A validated ``hertz`` table (None if absent); refused beside given creep coefficients."""
    if table is None:
        return None
    if not isinstance(table, dict):
        raise RailstabInputError(where, shown_value(table), "a table of " + ", ".join(HERTZ_FIELDS))
    given = [k for k in CREEP_FIELDS if k in fields]
    if given:
        raise RailstabInputError(f"{where.rpartition('.')[0]}.{given[0]}", fields[given[0]],
                                 "no creep coefficient beside a hertz table (they are computed from it)")
    out = dict(HERTZ_DEFAULTS)
    for key, value in table.items():
        out[resolve_name(key, HERTZ_FIELDS, f"{where}.")] = HERTZ_FIELDS[key].check(value, f"{where}.")
    for key in HERTZ_FIELDS:
        if key not in out:
            raise RailstabInputError(f"{where}.{key}", "<missing>", HERTZ_FIELDS[key].allowed())
    return out


def body_from_dict(data, where: str, wheel_rail: WheelsetParams, taken: set, hertz: dict | None = None) -> Body:
    """One body table -> a :class:`Body` (a wheelset with its wheel-rail data)."""
    if not isinstance(data, dict):
        raise RailstabInputError(where, shown_value(data), "a table of body fields")
    name = _check_name(data.get("name"), f"{where}.name", taken)
    where = f"body {name!r}"
    kind = _choice(data.get("kind", "frame"), f"{where}.kind", BODY_KINDS)
    own = {k: v for k, v in data.items() if k not in ("name", "kind")}
    body_keys = {k: None for k in BODY_FIELDS}
    if kind != "wheelset":
        for key in own:
            resolve_name(key, body_keys, f"{where}.")
        for key in BODY_FIELDS:
            if key not in own:
                raise RailstabInputError(f"{where}.{key}", "<missing>", BODY_FIELDS[key].allowed())
        return Body(name=name, kind=kind, **{k: _body_value(k, v, where) for k, v in own.items()})
    wheel_keys = {k: v for k, v in own.items() if k not in BODY_FIELDS and k != "hertz"}
    own_hertz = _hertz(own.pop("hertz", None), wheel_keys, f"{where}.hertz")
    if own_hertz is None and hertz is not None and any(k in wheel_keys for k in CREEP_FIELDS):
        hertz = None  # this wheelset's own creep coefficients replace the computed ones
    hertz = own_hertz or hertz
    for key in wheel_keys:
        resolve_name(key, {**body_keys, **WHEELSET_FIELDS}, f"{where}.")
    for key in ("lateral_stiffness", "yaw_stiffness"):
        if key in wheel_keys:
            raise RailstabInputError(f"{where}.{key}", wheel_keys[key],
                                     "no suspension field on a vehicle's wheelset: give it as an element")
    for key in ("mass", "yaw_inertia", "x"):
        if key not in own:
            raise RailstabInputError(f"{where}.{key}", "<missing>", BODY_FIELDS[key].allowed())
    body_values = {k: _body_value(k, v, where) for k, v in own.items() if k in BODY_FIELDS}
    wheel = WheelsetParams.from_dict(wheel_keys, base=wheel_rail, where=f"{where}.").replace(
        name=name, mass=body_values["mass"], yaw_inertia=body_values["yaw_inertia"],
        roll_inertia=body_values.get("roll_inertia", wheel_rail.roll_inertia),
        lateral_stiffness=0.0, yaw_stiffness=0.0)
    body_values.setdefault("roll_inertia", wheel.roll_inertia)
    body_values.setdefault("pitch_inertia", wheel.spin_inertia)
    body_values.setdefault("z", wheel.rolling_radius)
    return Body(name=name, kind=kind, wheel_rail=wheel, hertz=hertz, **body_values)


def _body_value(key: str, value, where: str) -> float:
    return BODY_FIELDS[key].check(value, f"{where}.")


def vehicle_from_dict(data) -> Vehicle:
    """Validate a ``[vehicle]`` table (see the module docstring) into a :class:`Vehicle`.

    Raises
    ------
    RailstabInputError
        The first bad field, named by its body or element (``element 'primary
        front'.stiffness[1]``), with what is allowed.
    """
    if not isinstance(data, dict):
        raise RailstabInputError("vehicle", shown_value(data), "a table [vehicle] with bodies and elements")
    known = ("name", "dofs", "wheel_rail", "bodies", "elements")
    for key in data:
        resolve_name(key, dict.fromkeys(known), "vehicle.")
    name = data.get("name", "vehicle")
    if not isinstance(name, str) or len(name) > 200:
        raise RailstabInputError("vehicle.name", shown_value(name), "a string of at most 200 characters")
    dofs = data.get("dofs", ["y", "psi", "phi"])
    if (not isinstance(dofs, list) or any(d not in ALL_DOFS for d in dofs) or len(set(dofs)) != len(dofs)
            or "y" not in dofs or "psi" not in dofs):
        raise RailstabInputError("vehicle.dofs", shown_value(dofs),
                                 f"a list of distinct motions from {', '.join(ALL_DOFS)} with y and psi")
    wheel_rail, hertz = _wheel_rail(data.get("wheel_rail"), "vehicle.wheel_rail")
    rows = data.get("bodies")
    if not isinstance(rows, list) or not rows:
        raise RailstabInputError("vehicle.bodies", shown_value(rows), "a list of bodies ([[vehicle.bodies]])")
    taken: set = set()
    bodies = []
    for i, row in enumerate(rows):
        body = body_from_dict(row, f"vehicle.bodies[{i}]", wheel_rail, taken, hertz)
        taken.add(body.name)
        bodies.append(body)
    if not any(b.is_wheelset for b in bodies):
        raise RailstabInputError("vehicle.bodies", [b.name for b in bodies],
                                 "at least one body of kind \"wheelset\" (a vehicle runs on wheelsets)")
    by_name = {b.name: b for b in bodies}
    elements = []
    rows = data.get("elements", [])
    if not isinstance(rows, list):
        raise RailstabInputError("vehicle.elements", shown_value(rows), "a list of elements ([[vehicle.elements]])")
    for i, row in enumerate(rows):
        for element in element_from_dict(row, f"vehicle.elements[{i}]", by_name, taken):
            taken.add(element.name)
            elements.append(element)
    vehicle = Vehicle(name=name, dofs=tuple(d for d in ALL_DOFS if d in dofs), bodies=tuple(bodies),
                      elements=tuple(elements), wheel_rail=wheel_rail, source=dict(data))
    _check_connected(vehicle)
    return vehicle


def _check_connected(vehicle: Vehicle) -> None:
    """Every body must be held, through elements or its wheels, to the track (else it floats)."""
    held = {b.name for b in vehicle.bodies if b.is_wheelset} | {TRACK}
    changed = True
    while changed:
        changed = False
        for e in vehicle.elements:
            a, b = e.between
            if (a in held) != (b in held) and e.kind != "bump_stop":
                held |= {a, b}
                changed = True
    loose = [b.name for b in vehicle.bodies if b.name not in held]
    if loose:
        raise RailstabInputError(f"body {loose[0]!r}", "<not connected>",
                                 "a body joined by an element to a wheelset, the track or a joined body")


def single_wheelset_vehicle(wheelset: WheelsetParams) -> Vehicle:
    """Carter's wheelset (``[wheelset]`` config) as a one-body vehicle.

    Its suspension to the track (``lateral_stiffness``, ``yaw_stiffness``) becomes
    one spring element at the wheelset's centre, so the assembled equations are
    eqs. (14)-(15) of the paper exactly.  Built directly (not through the TOML
    validation): every value is already a checked wheelset field.
    """
    name = wheelset.name or "wheelset"
    wheel = wheelset.replace(lateral_stiffness=0.0, yaw_stiffness=0.0)
    body = Body(name=name, kind="wheelset", mass=wheelset.mass, roll_inertia=wheelset.roll_inertia,
                pitch_inertia=wheelset.spin_inertia, yaw_inertia=wheelset.yaw_inertia, x=0.0,
                z=wheelset.rolling_radius, wheel_rail=wheel)
    centre = (0.0, 0.0, wheelset.rolling_radius)
    elements = ()
    if wheelset.lateral_stiffness or wheelset.yaw_stiffness:
        elements = (Element(name="suspension", kind="spring_damper", between=(name, TRACK), at=centre,
                            at_other=centre, stiffness=(0.0, wheelset.lateral_stiffness, 0.0),
                            rotational_stiffness=(0.0, 0.0, wheelset.yaw_stiffness)),)
    source = {"name": name, "dofs": ["y", "psi", "phi"],
              "wheel_rail": {k: v for k, v in wheel.to_dict().items() if k != "name"},
              "bodies": [{"name": name, "kind": "wheelset", "x": 0.0, "mass": wheelset.mass,
                          "yaw_inertia": wheelset.yaw_inertia}],
              "elements": [e.to_dict() for e in elements]}
    return Vehicle(name=name, dofs=("y", "psi", "phi"), bodies=(body,), elements=elements,
                   wheel_rail=wheel, source=source)
