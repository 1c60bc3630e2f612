"""Inverse kinematics: FK∘IK on every branch and solver, the batch's mask, the command's
--json for the same target."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import closed_form_foot
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

import hexabot

# FK of an analytic solution against its target: the closed form loses a few ulps of the
# reach (0.28 m) per step through acos/atan2: 1e-12 m is ~4000 ulps, still sub-nanometre.
ROUND_TRIP_TOL = 1e-12
# The numeric solvers stop at their tolerance (1e-9 m by default): FK∘IK within it.
NUMERIC_TOL = 1e-9
# The command's JSON is in mm: one division by 1000 and a text round trip, ≤ 2 ulps of 3 rad.
CLI_TOL = 1e-15

# Configurations away from the singular loci (sin q3 ≠ 0, the foot off the coxa axis), so
# that each target has well-separated branches and the numeric solvers converge.
reachable = arrays(
    np.float64,
    3,
    elements=st.floats(-1.0, 1.0),
).map(lambda u: np.array([u[0] * 2.5, u[1] * 1.2, -0.4 - 1.5 * (u[2] + 1.0) / 2]))


@given(reachable)
def test_every_analytic_branch_reaches_the_target(q):
    leg = hexabot.Leg.default()
    target = closed_form_foot(q)[0]
    sol = leg.ik(target)
    k = len(sol["branches"])
    assert sol["q"].shape == (k, 3) and 1 <= k <= 4
    assert sol["within_limits"].shape == (k,) and sol["within_limits"].dtype == bool
    np.testing.assert_allclose(closed_form_foot(sol["q"]), np.tile(target, (k, 1)), rtol=0, atol=ROUND_TRIP_TOL)
    assert len(set(sol["branches"])) == k


@given(arrays(np.float64, st.tuples(st.integers(0, 30), st.just(3)), elements=st.floats(-0.3, 0.3)))
@settings(max_examples=40)
def test_batch_ik_is_the_loop_with_a_mask(targets):
    leg = hexabot.Leg.default()
    sol = leg.ik(targets)
    n = targets.shape[0]
    assert sol["q"].shape == (n, 4, 3) and sol["valid"].shape == (n, 4)
    assert np.isfinite(sol["q"]).all()
    for i in range(n):
        try:
            one = leg.ik(targets[i])
        except hexabot.Unreachable:
            assert not sol["valid"][i].any()
            continue
        for k, name in enumerate(sol["branches"]):
            if name in one["branches"]:
                j = one["branches"].index(name)
                assert sol["valid"][i, k]
                np.testing.assert_array_equal(sol["q"][i, k], one["q"][j])
                assert sol["within_limits"][i, k] == one["within_limits"][j]
            else:
                assert not sol["valid"][i, k]


@pytest.mark.parametrize("method", ["lm", "newton", "gradient"])
def test_numeric_solvers_reach_the_target(leg, method):
    q = np.array([0.4, 0.1, -1.5])
    target = closed_form_foot(q)[0]
    tolerance = 1e-6 if method == "gradient" else NUMERIC_TOL  # the seed's gradient descent is slow
    sol = leg.ik(target, method=method, tolerance=tolerance, max_iterations=200000)
    assert sol["method"] == method and sol["residual"] <= tolerance
    np.testing.assert_allclose(closed_form_foot(sol["q"])[0], target, rtol=0, atol=tolerance * 1.001)
    batch = leg.ik(np.tile(target, (3, 1)), method=method, tolerance=tolerance, max_iterations=200000)
    assert batch["q"].shape == (3, 3)
    np.testing.assert_array_equal(batch["q"][0], sol["q"])


def test_analytic_with_a_seed_picks_the_nearest_branch(leg):
    q = np.array([0.5, 0.35, -1.9])
    sol = leg.ik(closed_form_foot(q)[0], seed=q)
    np.testing.assert_allclose(sol["q"], q, rtol=0, atol=ROUND_TRIP_TOL)
    assert sol["branch"] == "front_knee_up"


def test_same_branches_as_the_command(leg, cli):
    target = [0.15, 0.05, -0.08]
    theirs = cli("ik", "--target", ",".join(repr(v * 1000.0) for v in target), "--json")
    mine = leg.ik(target)
    assert mine["branches"] == [s["branch"] for s in theirs["solutions"]]
    for q, s in zip(mine["q"], theirs["solutions"]):
        np.testing.assert_allclose(q, s["q"], rtol=0, atol=CLI_TOL)
