"""Every error kind and bad shape raises, with the numbers; nothing returns NaN."""

from __future__ import annotations

import math

import numpy as np
import pytest

import hexabot
from hexabot import BadInput, HexabotError, NoClosedForm, NotConverged, OutsideLimits, Unreachable

PER_CONFIGURATION = ["fk", "frames", "foot", "jacobian", "geometric_jacobian", "det_j", "singularity", "mass_matrix", "gravity"]


def test_hierarchy():
    for cls in (BadInput, OutsideLimits, Unreachable, NotConverged, NoClosedForm, hexabot.Infeasible):
        assert issubclass(cls, HexabotError)
    assert issubclass(BadInput, ValueError)
    assert BadInput.kind == "bad_input" and Unreachable.kind == "unreachable"


@pytest.mark.parametrize("method", PER_CONFIGURATION)
@pytest.mark.parametrize(
    "q, shape",
    [([0.1, 0.2], (2,)), ([[0.1, 0.2, 0.3, 0.4]], (1, 4)), (np.zeros((2, 3, 3)), (2, 3, 3)), (0.5, ())],
)
def test_wrong_shape_raises_bad_input_with_the_shape(leg, method, q, shape):
    with pytest.raises(BadInput) as e:
        getattr(leg, method)(q)
    assert e.value.shape == shape and e.value.expected == 3
    assert isinstance(e.value, ValueError)


@pytest.mark.parametrize("method", PER_CONFIGURATION)
def test_non_finite_raises_with_the_joint_and_row(leg, method):
    with pytest.raises(BadInput) as e:
        getattr(leg, method)([0.1, math.inf, 0.3])
    assert e.value.joint == 2 and e.value.value == math.inf
    with pytest.raises(BadInput) as e:
        getattr(leg, method)([[0.1, 0.2, 0.3], [0.1, 0.2, math.nan]])
    assert e.value.row == 1 and e.value.joint == 3 and math.isnan(e.value.value)


def test_beyond_the_numeric_domain(leg):
    with pytest.raises(BadInput) as e:
        leg.foot([1e300, 0.0, 0.0])
    assert e.value.joint == 1 and e.value.bound == 1e6 and e.value.unit == "rad"


@pytest.mark.parametrize("bad", [["a", "b", "c"], [1 + 2j, 0, 0], [[0.1, 0.2, 0.3], [0.1]], None, object()])
def test_unreadable_inputs(leg, bad):
    with pytest.raises(BadInput):
        leg.foot(bad)


def test_dtype_is_named(leg):
    with pytest.raises(BadInput) as e:
        leg.foot(np.zeros(3, dtype=np.complex128))
    assert e.value.dtype == "complex128"


def test_ik_errors_carry_their_numbers(leg):
    with pytest.raises(Unreachable) as e:
        leg.ik([0.4, 0.0, 0.0])
    assert e.value.max_reach == pytest.approx(0.23) and e.value.distance > e.value.max_reach
    with pytest.raises(NotConverged) as e:
        leg.ik([0.4, 0.0, 0.0], method="lm", max_iterations=5)
    assert e.value.iterations <= 5 and e.value.residual > e.value.tolerance and len(e.value.q) == 3
    with pytest.raises(BadInput) as e:
        leg.ik([0.1, math.nan, 0.0])
    assert e.value.axis == "y"
    with pytest.raises(BadInput):
        leg.ik([0.1, 0.0, 0.0], method="bisection")
    with pytest.raises(BadInput) as e:
        leg.ik([0.1, 0.0, 0.0], method="lm", tolerance=-1.0)
    assert e.value.option == "tolerance"


def test_outside_limits_and_no_closed_form():
    lim = (-0.5, 0.5)
    limited = hexabot.Leg.from_dh(
        [
            {"name": "coxa", "r": 0.02, "limits": lim},
            {"name": "femur", "d": 0.05, "alpha": math.pi / 2, "limits": lim},
            {"name": "tibia", "d": 0.09, "limits": lim},
            {"name": "foot", "joint": "fixed", "d": 0.14},
        ]
    )
    # behind the coxa: every branch has q1 = π or a femur/knee angle beyond ±0.5 rad
    all_branches = limited.ik([-0.15, 0.0, -0.05])
    assert not all_branches["within_limits"].any()
    with pytest.raises(OutsideLimits) as e:
        limited.ik([-0.15, 0.0, -0.05], method="analytic", seed=[0.0, 0.0, 0.0])
    assert e.value.joint in (1, 2, 3) and abs(e.value.value) > 0.5 and e.value.bound in lim
    planar = hexabot.Leg.from_dh(np.array([[0, 0, 0, 0], [0.1, 0, 0, 0], [0.1, 0, 0, 0]]), kinds=["revolute", "revolute", "fixed"])
    with pytest.raises(NoClosedForm):
        planar.ik([0.1, 0.1, 0.0])
    with pytest.raises(BadInput) as e:
        planar.det_j([0.1, 0.2])
    assert e.value.dof == 2


def test_bad_tables_raise_with_the_frame():
    with pytest.raises(BadInput) as e:
        hexabot.Leg.from_dh([{"name": "a", "d": math.nan}])
    assert e.value.frame == 1 and e.value.field == "d"
    with pytest.raises(BadInput):
        hexabot.Leg.from_dh([])
    with pytest.raises(BadInput) as e:
        hexabot.Leg.from_dh([{"name": "a", "joint": "spherical"}])
    assert e.value.value == "spherical"
    with pytest.raises(BadInput) as e:
        hexabot.Leg.from_dh([{"name": "a", "length": 1.0}])
    assert e.value.key == "length"
    with pytest.raises(BadInput) as e:
        hexabot.Leg.from_dh([{"name": "a", "limits": (1.0, -1.0)}])
    assert (e.value.lower, e.value.upper) == (1.0, -1.0)


def test_dynamics_shapes_and_overflow(leg):
    with pytest.raises(BadInput) as e:
        leg.rnea([0.1, 0.2, 0.3], [0.0, 0.0, 0.0], [[0.0, 0.0, 0.0]])
    assert e.value.rows == (-1, -1, 1)
    with pytest.raises(BadInput) as e:
        leg.rnea([0.1, 0.2, 0.3], [0.0, 1e300, 0.0], [0.0, 0.0, 0.0])
    assert e.value.quantity == "qd" and e.value.joint == 2
    massless = hexabot.Leg.from_dh(np.array([[0, 0, 0, 0], [0.1, 0, 0, 0]]), kinds=["revolute", "fixed"])
    with pytest.raises(BadInput) as e:
        massless.rnea([0.1], [0.0], [0.0])
    assert e.value.joint == 1
    with pytest.raises(BadInput):
        massless.to_mjcf()


def test_export_gains_are_checked(leg):
    with pytest.raises(BadInput) as e:
        leg.to_urdf(kp=-1.0)
    assert e.value.gain == "kp" and e.value.value == -1.0
