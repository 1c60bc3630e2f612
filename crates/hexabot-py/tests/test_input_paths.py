"""Every way of passing the same numbers gives the same bits, and every bad input the
same error: the fast paths (a float64 array read through its strides, a borrowed
C-contiguous batch, a list or tuple read item by item) against the general path
(``numpy.asarray``), and a batch split over threads against the same rows in pieces
small enough for one thread."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

import hexabot
from hexabot import BadInput

ONE_INPUT = ["fk", "foot", "jacobian", "geometric_jacobian", "det_j", "mass_matrix", "gravity"]

# Rows above which a batch is split over threads (leg.rs: MIN_BATCH_ROWS_PER_THREAD for
# foot, J, det J; MIN_ROWS_PER_THREAD for the per-row calls and the IK), with room.
SPLIT_KINEMATICS = 2 * 32 * 1024 + 1001
SPLIT_PER_ROW = 2 * 4096 + 101

angles = st.floats(-4.0, 4.0, allow_nan=False)


def forms(q: np.ndarray):
    """The same values as every kind of input a user may pass."""
    q = np.asarray(q, dtype=np.float64)
    wide = np.zeros(q.shape[:-1] + (2 * q.shape[-1],))
    wide[..., ::2] = q
    strided = wide[..., ::2]  # the same values, every other element of a buffer
    assert q.size <= 3 or not strided.flags["C_CONTIGUOUS"]
    reversed_view = q[..., ::-1].copy()[..., ::-1]  # negative strides
    big_endian = q.astype(">f8")
    fortran = np.asfortranarray(q)
    readonly = q.copy()
    readonly.flags.writeable = False
    return {
        "list": q.tolist(),
        "tuple": tuple(map(tuple, q)) if q.ndim == 2 else tuple(q.tolist()),
        "strided": strided,
        "reversed": reversed_view,
        "big_endian": big_endian,
        "fortran": fortran,
        "readonly": readonly,
        "float_subclass": [np.float64(v) for v in q] if q.ndim == 1 else q,
    }


def same_bits(a, b):
    if isinstance(a, tuple):
        assert len(a) == len(b)
        for x, y in zip(a, b):
            same_bits(x, y)
    else:
        assert type(a) is type(b)
        a, b = np.atleast_1d(a), np.atleast_1d(b)
        assert a.shape == b.shape and a.dtype == b.dtype
        np.testing.assert_array_equal(a.view(np.uint8), b.view(np.uint8))


@given(arrays(np.float64, 3, elements=angles))
@settings(max_examples=20)
def test_every_form_of_one_configuration_gives_the_same_bits(q):
    leg = hexabot.Leg.default()
    for method in ONE_INPUT + ["foot_jacobian"]:
        expected = getattr(leg, method)(q)
        for name, form in forms(q).items():
            same_bits(getattr(leg, method)(form), expected)
    qd, qdd = np.array([1.0, -0.5, 2.0]), np.array([3.0, 1.0, -2.0])
    expected = leg.rnea(q, qd, qdd)
    for name, form in forms(q).items():
        same_bits(leg.rnea(form, list(qd), tuple(qdd)), expected)
        same_bits(leg.aba(form, qd, qdd), leg.aba(q, qd, qdd))


@given(arrays(np.float64, st.tuples(st.integers(0, 12), st.just(3)), elements=angles))
@settings(max_examples=20)
def test_every_form_of_a_batch_gives_the_same_bits(q):
    leg = hexabot.Leg.default()
    for method in ONE_INPUT + ["foot_jacobian"]:
        expected = getattr(leg, method)(q)
        for name, form in forms(q).items():
            if name in ("list", "tuple") and q.shape[0] == 0:
                continue  # [] is a 1-D input of length 0
            same_bits(getattr(leg, method)(form), expected)


def test_integer_and_bool_inputs_are_their_float_values(leg):
    q = np.array([1, 0, -2])
    for form in (q.astype(np.int32), q.astype(np.int64), q.astype(np.uint8) * 0, [1, 0, -2], (1, 0, -2)):
        same_bits(leg.foot(form), leg.foot(np.asarray(form, dtype=np.float64)))
    same_bits(leg.foot(np.array([True, False, True])), leg.foot([1.0, 0.0, 1.0]))
    same_bits(leg.foot(np.float32([0.5, 0.25, -1.5])), leg.foot([0.5, 0.25, -1.5]))  # exact in float32


@pytest.mark.parametrize("method", ONE_INPUT)
@pytest.mark.parametrize("bad", [[0.1, 0.2], (0.1, 0.2, 0.3, 0.4), np.zeros(2), np.zeros(6)[::3], np.zeros((2, 4)), np.zeros((1, 3, 1))])
def test_wrong_lengths_raise_the_same_error_in_every_form(leg, method, bad):
    with pytest.raises(BadInput) as e:
        getattr(leg, method)(bad)
    assert e.value.shape == np.shape(bad) and e.value.expected == 3 and e.value.input == "q"


@pytest.mark.parametrize("bad", [np.zeros(3, dtype=np.complex128), np.array(["a", "b", "c"]), np.array([0.1, None, 0.3])])
def test_wrong_dtypes_are_named(leg, bad):
    for form in (bad, bad[::-1], bad.reshape(1, 3)):
        with pytest.raises(BadInput) as e:
            leg.foot(form)
        assert e.value.dtype == bad.dtype.name


@pytest.mark.parametrize("value", [math.nan, math.inf, -math.inf, 1e300])
def test_non_finite_values_raise_the_same_error_in_every_form(leg, value):
    q = np.array([0.1, value, 0.3])
    for method in ["foot", "jacobian", "rnea"]:
        args = (lambda x: (x, [0.0] * 3, [0.0] * 3)) if method == "rnea" else (lambda x: (x,))
        errors = []
        for form in forms(q).values():
            with pytest.raises(BadInput) as e:
                getattr(leg, method)(*args(form))
            errors.append((e.value.joint, repr(e.value.value), str(e.value)))
        assert len(set(errors)) == 1 and errors[0][0] == 2


def test_a_misaligned_array_is_read_by_value(leg):
    q = np.random.default_rng(5).uniform(-3, 3, (20, 3))
    buffer = bytearray(q.nbytes + 1)
    misaligned = np.frombuffer(buffer, dtype=np.float64, offset=1, count=q.size).reshape(q.shape)
    misaligned[:] = q
    assert not misaligned.flags["ALIGNED"] and misaligned.flags["C_CONTIGUOUS"]
    same_bits(leg.foot(misaligned), leg.foot(q))
    same_bits(leg.foot(misaligned[0]), leg.foot(q[0]))
    same_bits(leg.fk(misaligned), leg.fk(q))


def test_a_borrowed_batch_is_not_kept(leg):
    q = np.random.default_rng(3).uniform(-3, 3, (50, 3))
    foot = leg.foot(q)
    before = foot.copy()
    q[:] = 0.0  # the result is its own array, not a view of the input
    same_bits(foot, before)
    assert foot.base is None or foot.base is not q


def test_a_batch_split_over_threads_gives_the_bits_of_its_pieces(leg):
    rng = np.random.default_rng(7)
    q = rng.uniform(-np.pi, np.pi, (SPLIT_KINEMATICS, 3))
    f, j, d = leg.foot_jacobian(q)
    cut = [0, 1000, 33000, 50000, SPLIT_KINEMATICS]  # pieces below one thread's minimum
    for lo, hi in zip(cut, cut[1:]):
        fp, jp, dp = leg.foot_jacobian(q[lo:hi])
        same_bits((f[lo:hi], j[lo:hi], d[lo:hi]), (fp, jp, dp))
        same_bits(leg.foot(q[lo:hi]), fp)
    same_bits(leg.foot(q), f)
    same_bits(leg.jacobian(q), j)
    same_bits(leg.det_j(q), d)
    # a per-row call and the IK, split likewise
    q = q[:SPLIT_PER_ROW]
    fk = leg.fk(q)
    ik = leg.ik(leg.foot(q))
    for lo, hi in [(0, 4000), (4000, SPLIT_PER_ROW)]:
        same_bits(fk[lo:hi], leg.fk(q[lo:hi]))
        piece = leg.ik(leg.foot(q[lo:hi]))
        for key in ("q", "valid", "within_limits", "residual"):
            same_bits(ik[key][lo:hi], piece[key])


@pytest.mark.parametrize("rows", [[40000, 60000], [60000], [5, 60000]])
def test_the_first_bad_row_of_a_split_batch_is_named(leg, rows):
    q = np.zeros((SPLIT_KINEMATICS, 3))
    for r in rows:
        q[r, 2] = math.nan
    for method in ["foot", "foot_jacobian", "fk"]:
        with pytest.raises(BadInput) as e:
            getattr(leg, method)(q)
        assert e.value.row == rows[0] and e.value.joint == 3


def test_foot_jacobian_into_the_callers_arrays_gives_the_bits_of_fresh_ones(leg):
    rng = np.random.default_rng(11)
    q = rng.uniform(-np.pi, np.pi, (SPLIT_KINEMATICS, 3))  # split over threads too
    fresh = leg.foot_jacobian(q)
    out = (np.full((len(q), 3), np.nan), np.full((len(q), 3, 3), np.nan), np.full(len(q), np.nan))
    back = leg.foot_jacobian(q, out=out)
    assert all(b is o for b, o in zip(back, out))  # the caller's arrays, returned
    same_bits(back, fresh)
    # reused: every value written again, none left from the last call
    leg.foot_jacobian(q[::-1].copy(), out=out)
    same_bits(out, tuple(np.ascontiguousarray(a[::-1]) for a in fresh))


def test_foot_jacobian_out_arrays_that_cannot_take_the_batch_are_refused(leg):
    q = np.zeros((10, 3))
    good = lambda: [np.empty((10, 3)), np.empty((10, 3, 3)), np.empty(10)]  # noqa: E731
    readonly = good()
    readonly[2].flags.writeable = False
    shared = np.empty((10, 13))
    cases = {
        "two arrays": (good()[0], good()[1]),
        "not a tuple of arrays": (1.0, 2.0, 3.0),
        "float32": (np.empty((10, 3), np.float32), *good()[1:]),
        "wrong shape": (np.empty((10, 4)), *good()[1:]),
        "wrong row count": (np.empty((9, 3)), *good()[1:]),
        "not C-contiguous": (np.empty((3, 10)).T, *good()[1:]),
        "read-only": tuple(readonly),
        "the input itself": (q, *good()[1:]),
        "one buffer twice": (shared[:, :3], shared[:, 3:12].reshape(10, 3, 3), shared[:, 0]),
    }
    for what, out in cases.items():
        before = [a.copy() for a in out if isinstance(a, np.ndarray)]
        with pytest.raises(BadInput):
            leg.foot_jacobian(q, out=out)
        after = [a for a in out if isinstance(a, np.ndarray)]
        for b, a in zip(before, after):
            assert np.array_equal(b, a, equal_nan=True) or what == "one buffer twice", f"{what}: written"
    with pytest.raises(BadInput):
        leg.foot_jacobian(q[0], out=good())  # one configuration: no out=
