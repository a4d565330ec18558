"""The kernel records: offsets follow the declarations, packing by name."""

import numpy as np
import pytest

from railstab.dynamics import kernel as K
from railstab.dynamics.records import Field, Layout
from railstab.dynamics.simulation import build_model
from railstab.analysis.studies import ws_model


def test_layout_offsets_follow_the_field_sizes():
    layout = Layout("r", (Field("a", 1, "m", ""), Field("b", 3, "m", ""), Field("c", 2, "s", "")))
    assert (layout["a"], layout["b"], layout["c"], layout.size) == (0, 1, 4, 6)
    assert layout.span("b") == slice(1, 4) and layout.width("c") == 2


def test_a_field_declared_twice_is_refused():
    with pytest.raises(ValueError, match="twice"):
        Layout("r", (Field("a", 1, "m", ""), Field("a", 1, "m", "")))


def test_pack_and_unpack_round_trip_and_refuse_unknown_names():
    record = K.STATE.pack(time=1.5, position=(1.0, 2.0, 3.0), spin=0.25)
    assert record.size == K.STATE.size
    assert record[K.ST_T] == 1.5 and record[K.ST_POS + 2] == 3.0 and record[K.ST_SPIN] == 0.25
    values = K.STATE.unpack(record)
    assert values["time"] == 1.5 and np.array_equal(values["position"], [1.0, 2.0, 3.0])
    assert not values["momentum"].any()
    with pytest.raises(KeyError, match="speed"):
        K.STATE.pack(speed=1.0)


@pytest.mark.parametrize("layout", [K.STATE, K.MODEL, K.PAIR])
def test_kernel_layouts_cover_every_slot_once(layout):
    covered = np.zeros(layout.size, dtype=int)
    for field in layout.fields:
        covered[layout.span(field.name)] += 1
    assert np.all(covered == 1)


def test_the_widths_the_kernels_read_are_the_declared_ones():
    """The kernels read these fields slot by slot (M_CREEP_F + 3, M_INERTIA + 2, a 3x3 rotation...);
    a change of width in a declaration must fail here, not shift what the kernels read."""
    widths = {"creep_options": 4, "semi_axes": 2, "creep_coefficients": 4, "inertia": 3}
    assert {name: K.MODEL.width(name) for name in widths} == widths
    assert {name: K.STATE.width(name) for name in ("position", "velocity", "rotation", "momentum")} == \
        {"position": 3, "velocity": 3, "rotation": 9, "momentum": 3}


def test_the_model_record_holds_the_parameters_by_name():
    wheelset, nonlinear = ws_model("WS02")
    model = K.MODEL.unpack(build_model(wheelset, nonlinear).model)
    assert model["mass"] == wheelset.mass and model["speed"] == nonlinear.speed
    assert np.array_equal(model["inertia"], [wheelset.roll_inertia, wheelset.spin_inertia, wheelset.yaw_inertia])
    assert model["lateral_stiffness"] == wheelset.lateral_stiffness and model["time_step"] == nonlinear.time_step
