"""Forward kinematics, Jacobians, det J and the singular loci of the seed leg against
closed forms written here, finite differences, and the command's --json."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import L1, L2, L3, R0, closed_form_foot, q_text
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

import hexabot

# Closed forms against the library's: both are a few flops from the same sines, so they
# agree to a few ulps of the largest term (0.28 m): 1e-15 m would be 4 ulps, 1e-14 leaves
# room for the different association of the sums.
CLOSED_FORM_TOL = 1e-14
# Central differences with step 1e-6 rad: truncation ~h²·|f'''| ≈ 1e-13, rounding
# ~eps·0.28/h ≈ 6e-11; 1e-8 m/rad is far above both and far below any entry (~1e-2).
FD_STEP = 1e-6
FD_TOL = 1e-8
# The command prints its JSON in mm (the leg file's unit): converting back costs one
# rounding of a division by 1000, ≤ 1 ulp of the value (≤ 0.28 m): 1e-16 m; 1e-15 m allows
# for the text round trip of the printed digits.
CLI_TOL = 1e-15
# The library's SIMD batch path and its scalar closed form use different but equivalent
# formulas (angle sums vs sin(q2 + q3) directly): they agree to rounding, a few ulps
# of the largest term (0.28 m, 0.28 m/rad, 2e-3 m³).
BATCH_TOL = 1e-15

angles = st.floats(-np.pi, np.pi, allow_nan=False)
configs = arrays(np.float64, 3, elements=angles)
batches = arrays(np.float64, st.tuples(st.integers(0, 40), st.just(3)), elements=angles)


def closed_form_rotation(q: np.ndarray) -> np.ndarray:
    """R_4^0 of the report (its T_4^0 with the erratum at (1, 1): −sin q1·sin(q2+q3))."""
    q1, q2, q3 = q
    c1, s1, c23, s23 = np.cos(q1), np.sin(q1), np.cos(q2 + q3), np.sin(q2 + q3)
    return np.array([[c1 * c23, -c1 * s23, s1], [s1 * c23, -s1 * s23, -c1], [s23, c23, 0.0]])


def closed_form_det(q: np.ndarray) -> np.ndarray:
    q = np.atleast_2d(q)
    q2, q3 = q[:, 1], q[:, 2]
    return -L2 * L3 * np.sin(q3) * (L1 + L2 * np.cos(q2) + L3 * np.cos(q2 + q3))


def test_model_attributes(leg):
    assert leg.n == 3
    assert leg.names == ["coxa", "femur", "tibia"]
    assert leg.kinds == ["revolute"] * 3
    assert len(leg.limits) == 3
    assert leg.lengths == pytest.approx((R0, L1, L2, L3), abs=0.0)
    assert leg.frame_names[-1] == "foot"


def test_first_use_from_the_readme(leg):
    foot = leg.foot([0.5, 0.3, -1.9])
    assert foot.shape == (3,) and foot.dtype == np.float64
    np.testing.assert_allclose(foot, closed_form_foot(np.array([0.5, 0.3, -1.9]))[0], rtol=0, atol=CLOSED_FORM_TOL)


@given(configs)
def test_fk_is_the_reports_closed_form(q):
    leg = hexabot.Leg.default()
    t = leg.fk(q)
    assert t.shape == (4, 4)
    np.testing.assert_allclose(t[:3, :3], closed_form_rotation(q), rtol=0, atol=CLOSED_FORM_TOL)
    np.testing.assert_allclose(t[:3, 3], closed_form_foot(q)[0], rtol=0, atol=CLOSED_FORM_TOL)
    np.testing.assert_array_equal(t[3], [0.0, 0.0, 0.0, 1.0])
    # an isometry: R orthonormal with det +1
    np.testing.assert_allclose(t[:3, :3] @ t[:3, :3].T, np.eye(3), rtol=0, atol=CLOSED_FORM_TOL)


@given(configs)
def test_frames_end_at_the_foot_and_start_at_the_coxa(q):
    leg = hexabot.Leg.default()
    frames = leg.frames(q)
    assert frames.shape == (len(leg.frame_names), 4, 4)
    # the product of the DH transforms against the closed form
    np.testing.assert_allclose(frames[-1], leg.fk(q), rtol=0, atol=CLOSED_FORM_TOL)
    # frame 1 = RotZ(q1) raised by r0 (the report's T_1^0)
    c1, s1 = np.cos(q[0]), np.sin(q[0])
    expected = np.array([[c1, -s1, 0, 0], [s1, c1, 0, 0], [0, 0, 1, R0], [0, 0, 0, 1]])
    np.testing.assert_allclose(frames[0], expected, rtol=0, atol=CLOSED_FORM_TOL)


@given(configs)
@settings(max_examples=30)
def test_jacobian_matches_central_differences(q):
    leg = hexabot.Leg.default()
    jac = leg.jacobian(q)
    assert jac.shape == (3, 3)
    fd = np.empty((3, 3))
    for j in range(3):
        step = np.zeros(3)
        step[j] = FD_STEP
        fd[:, j] = (closed_form_foot(q + step)[0] - closed_form_foot(q - step)[0]) / (2 * FD_STEP)
    np.testing.assert_allclose(jac, fd, rtol=0, atol=FD_TOL)
    # the geometric Jacobian's linear rows are the same J; its angular rows the joint axes
    gj = leg.geometric_jacobian(q)
    assert gj.shape == (6, 3)
    np.testing.assert_allclose(gj[:3], jac, rtol=0, atol=CLOSED_FORM_TOL)
    frames = leg.frames(q)
    np.testing.assert_allclose(gj[3:, 0], [0.0, 0.0, 1.0], rtol=0, atol=CLOSED_FORM_TOL)
    np.testing.assert_allclose(gj[3:, 1], frames[1][:3, 2], rtol=0, atol=CLOSED_FORM_TOL)


@given(configs)
def test_det_j_is_the_factorized_closed_form(q):
    leg = hexabot.Leg.default()
    det = leg.det_j(q)
    assert isinstance(det, float)
    assert det == pytest.approx(closed_form_det(q)[0], abs=CLOSED_FORM_TOL)
    assert det == pytest.approx(np.linalg.det(leg.jacobian(q)), abs=CLOSED_FORM_TOL)


@given(batches)
@settings(max_examples=30)
def test_batch_equals_the_loop(q):
    leg = hexabot.Leg.default()
    n = q.shape[0]
    # the generic calls: one library function per row, the same bits
    for name, shape in [("fk", (4, 4)), ("frames", (4, 4, 4)), ("geometric_jacobian", (6, 3))]:
        batch = getattr(leg, name)(q)
        assert batch.shape == (n, *shape)
        for i in range(n):
            np.testing.assert_array_equal(batch[i], getattr(leg, name)(q[i]))
    # foot, J and det J of a batch go through the SIMD batch path
    foot, jac, det = leg.foot(q), leg.jacobian(q), leg.det_j(q)
    assert foot.shape == (n, 3) and jac.shape == (n, 3, 3) and det.shape == (n,)
    f2, j2, d2 = leg.foot_jacobian(q)
    np.testing.assert_array_equal(f2, foot)
    np.testing.assert_array_equal(j2, jac)
    np.testing.assert_array_equal(d2, det)
    for i in range(n):
        np.testing.assert_allclose(foot[i], leg.foot(q[i]), rtol=0, atol=BATCH_TOL)
        np.testing.assert_allclose(jac[i], leg.jacobian(q[i]), rtol=0, atol=BATCH_TOL)
        assert det[i] == pytest.approx(leg.det_j(q[i]), abs=BATCH_TOL)
    np.testing.assert_allclose(foot.reshape(-1, 3), closed_form_foot(q).reshape(-1, 3), rtol=0, atol=CLOSED_FORM_TOL)


def test_batch_accepts_lists_ints_and_non_contiguous_arrays(leg):
    q = np.array([[0.5, 0.3, -1.9, 9.0], [0.1, 0.2, -1.0, 9.0]])[:, :3]  # a strided view
    assert not q.flags["C_CONTIGUOUS"]
    np.testing.assert_array_equal(leg.fk(q), leg.fk(q.tolist()))
    np.testing.assert_array_equal(leg.foot([0, 0, 0]), leg.foot(np.zeros(3, dtype=np.int32)))
    np.testing.assert_allclose(leg.foot([0, 0, 0]), [L1 + L2 + L3, 0.0, R0], rtol=0, atol=CLOSED_FORM_TOL)
    assert leg.foot(np.zeros((0, 3))).shape == (0, 3)


def test_singularity_names_the_loci(leg):
    # knee stretched: sin q3 = 0
    s = leg.singularity([0.2, 0.4, 0.0])
    assert s["singular"] and "knee_straight_or_folded" in s["loci"]
    knee = next(d for d in s["distances"] if d["locus"] == "knee_straight_or_folded")
    assert knee["on"] and knee["distance"] == 0.0 and knee["distance_unit"] == "rad"
    # foot on the coxa axis: rho = 0 ⇔ L2 cos q2 + L3 cos(q2+q3) = −L1; q2 = π/2 gives
    # cos(π/2 + q3) = −sin q3 = −L1/L3
    q3 = np.arcsin(L1 / L3)
    s = leg.singularity([0.3, np.pi / 2, q3])
    coxa = next(d for d in s["distances"] if d["locus"] == "foot_on_coxa_axis")
    assert coxa["distance"] < 1e-12 and coxa["on"] and "foot_on_coxa_axis" in s["loci"]
    batch = leg.singularity([[0.2, 0.4, 0.0], [0.5, 0.3, -1.9]])
    assert [b["singular"] for b in batch] == [True, False]


@pytest.mark.parametrize("q", [[0.5, 0.3, -1.9], [-0.4, 1.1, 0.7], [0.0, 0.0, 0.0]])
def test_same_numbers_as_the_command(leg, cli, q):
    fk = cli("fk", "--q", q_text(q), "--json")
    assert fk["length_unit"] == "mm"
    np.testing.assert_allclose(leg.foot(q), np.array(fk["foot"]) / 1000.0, rtol=0, atol=CLI_TOL)
    t = leg.fk(q)
    np.testing.assert_allclose(t[:3, :3], np.array(fk["transform"])[:3, :3], rtol=0, atol=CLI_TOL)
    frames = leg.frames(q)
    for f, frame in zip(fk["frames"], frames):
        np.testing.assert_allclose(frame[:3, 3], np.array(f["origin"]) / 1000.0, rtol=0, atol=CLI_TOL)
    jac = cli("jacobian", "--q", q_text(q), "--json")
    np.testing.assert_allclose(leg.jacobian(q), np.array(jac["jacobian"]) / 1000.0, rtol=0, atol=CLI_TOL)
    gj = np.array(jac["geometric_jacobian"])
    np.testing.assert_allclose(leg.geometric_jacobian(q)[:3], gj[:3] / 1000.0, rtol=0, atol=CLI_TOL)
    np.testing.assert_array_equal(leg.geometric_jacobian(q)[3:], gj[3:])
    assert leg.det_j(q) == pytest.approx(jac["det"] * 1e-9, abs=CLI_TOL)
    s, js = leg.singularity(q), jac["singularity"]
    assert (s["singular"], s["rank"], s["loci"]) == (js["singular"], js["rank"], js["loci"])
    assert s["sigma_min"] == pytest.approx(js["sigma_min"] / 1000.0, abs=CLI_TOL)
    for mine, theirs in zip(s["distances"], js["distances"]):
        scale = 1000.0 if theirs["distance_unit"] == "mm" else 1.0
        assert mine["locus"] == theirs["locus"] and (mine["on"], mine["near"]) == (theirs["on"], theirs["near"])
        assert mine["distance"] == pytest.approx(theirs["distance"] / scale, abs=CLI_TOL)


def test_from_dh_builds_the_reports_table():
    rows = [
        {"name": "coxa", "joint": "revolute", "r": R0},
        {"name": "femur", "joint": "revolute", "d": L1, "alpha": np.pi / 2},
        {"name": "tibia", "joint": "revolute", "d": L2},
        {"name": "foot", "joint": "fixed", "d": L3},
    ]
    mine = hexabot.Leg.from_dh(rows, name="table")
    assert mine.name == "table" and mine.n == 3 and mine.lengths == pytest.approx((R0, L1, L2, L3))
    q = [0.5, 0.3, -1.9]
    np.testing.assert_allclose(mine.fk(q), hexabot.Leg.default().fk(q), rtol=0, atol=CLOSED_FORM_TOL)
    table = np.array([[0, 0, R0, 0], [L1, np.pi / 2, 0, 0], [L2, 0, 0, 0], [L3, 0, 0, 0]])
    same = hexabot.Leg.from_dh(table, kinds=["revolute", "revolute", "revolute", "fixed"])
    np.testing.assert_array_equal(same.fk(q), mine.fk(q))
