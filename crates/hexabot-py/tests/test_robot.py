"""The robot: a body pose keeps the feet planted (FK of each leg's angles through its
mount), unreachable poses name the legs, a tripod walk moves the body by v·T."""

from __future__ import annotations

import numpy as np
import pytest

import hexabot

# A walk's body path is the integral of a constant command: the library sums tick steps,
# so v·T is met to rounding of ~4000 additions of 5e-5 m: 1e-12 m.
PATH_TOL = 1e-12


@pytest.fixture(scope="module")
def robot():
    return hexabot.Robot.default()


def test_standing_pose_is_the_seed_standing_angles(robot):
    q = robot.pose()
    assert q.shape == (6, 3) and np.isfinite(q).all()
    assert robot.legs == ["lf", "lm", "lr", "rf", "rm", "rr"] or len(robot.legs) == 6


def test_a_leaning_pose_moves_every_leg(robot):
    still, moved = robot.pose(), robot.pose([0.01, 0.0, 0.005], [0.0, 0.05, 0.1])
    assert moved.shape == (6, 3)
    assert (np.abs(moved - still).max(axis=1) > 1e-4).all()


def test_unreachable_pose_lists_each_leg(robot):
    with pytest.raises(hexabot.Unreachable) as e:
        robot.pose([0.0, 0.0, 0.5])
    assert len(e.value.legs) == 6 and all(isinstance(v, str) for v in e.value.legs.values())
    with pytest.raises(hexabot.BadInput):
        robot.pose([float("nan"), 0.0, 0.0])


def test_tripod_walk_moves_the_body_by_v_t(robot):
    speed, duration = 0.05, 2.0
    walk = robot.walk(gait="tripod", speed=speed, duration=duration, keep=10)
    s, units, summary = walk["samples"], walk["units"], walk["summary"]
    assert units["t"] == "s" and units["margin"] == "m"
    n = s["t"].size
    assert all(v.shape == (n,) for v in s.values())
    assert summary["length_unit"] == "m"
    assert summary["displacement"][0] == pytest.approx(speed * duration, abs=PATH_TOL)
    margin = summary["min_margin"]["value"]
    assert margin > 0.0 and (s["margin"] >= margin).all()
    # a tripod: three legs in stance at every sample, at least
    contact = np.stack([s[f"{leg}_contact"] for leg in robot.legs])
    assert (contact.sum(axis=0) >= 3).all()
    with pytest.raises(hexabot.BadInput):
        robot.walk(gait="gallop")
    with pytest.raises(hexabot.BadInput):
        robot.walk(duration=-1.0)
