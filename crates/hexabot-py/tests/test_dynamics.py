"""Dynamics of the seed leg: ID∘FD, M symmetric positive definite, the equation of
motion's terms, energy by hand, the command's --json."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import q_text
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

import hexabot

# ID∘FD: one solve of a 3×3 system with condition ≤ ~1e2 on the seed leg: relative error
# ~1e-14 of |q̈| ≤ 1e3 rad/s²; 1e-9 leaves room for the worst conditioning sampled.
ROUND_TRIP_TOL = 1e-9
# Identities between terms computed by different paths (RNEA vs M, g, C): sums of a few
# products of O(1e-1) N·m: 1e-12 N·m is far above rounding, far below any term.
IDENTITY_TOL = 1e-12
# The command prints SI JSON with the shortest round-trip digits: the same doubles.
CLI_TOL = 0.0
# Central differences of the potential energy, step 1e-6 rad: ~1e-12 J/rad error.
FD_STEP = 1e-6
FD_TOL = 1e-9

state = arrays(np.float64, 3, elements=st.floats(-3.0, 3.0))
rates = arrays(np.float64, 3, elements=st.floats(-5.0, 5.0))


@given(state, rates, rates)
@settings(max_examples=30)
def test_inverse_then_forward_dynamics_round_trip(q, qd, qdd):
    leg = hexabot.Leg.default()
    tau = leg.rnea(q, qd, qdd)
    np.testing.assert_allclose(leg.aba(q, qd, tau), qdd, rtol=0, atol=ROUND_TRIP_TOL)


@given(state, rates, rates)
@settings(max_examples=30)
def test_equation_of_motion(q, qd, qdd):
    leg = hexabot.Leg.default()
    m = leg.mass_matrix(q)
    np.testing.assert_array_equal(m, m.T)
    assert np.linalg.eigvalsh(m).min() > 0.0
    # M q̈ + C q̇ + g = τ (the seed leg has no friction)
    lhs = m @ qdd + leg.coriolis(q, qd) + leg.gravity(q)
    np.testing.assert_allclose(lhs, leg.rnea(q, qd, qdd), rtol=0, atol=IDENTITY_TOL)
    # kinetic energy ½ q̇ᵀ M q̇; g = ∂V/∂q by central differences
    kinetic, potential = leg.energies(q, qd)
    assert kinetic == pytest.approx(0.5 * qd @ m @ qd, abs=IDENTITY_TOL)
    grad = [
        (leg.energies(q + h, qd)[1] - leg.energies(q - h, qd)[1]) / (2 * FD_STEP) for h in np.eye(3) * FD_STEP
    ]
    np.testing.assert_allclose(grad, leg.gravity(q), rtol=0, atol=FD_TOL)


@given(arrays(np.float64, st.tuples(st.integers(0, 20), st.just(3)), elements=st.floats(-3.0, 3.0)))
@settings(max_examples=30)
def test_dynamics_batch_equals_the_loop(q):
    leg = hexabot.Leg.default()
    qd = np.roll(q, 1, axis=1)
    qdd = -q
    tau = leg.rnea(q, qd, qdd)
    assert tau.shape == q.shape
    m, g, c = leg.mass_matrix(q), leg.gravity(q), leg.coriolis(q, qd)
    acc = leg.aba(q, qd, tau)
    kinetic, potential = leg.energies(q, qd)
    for i in range(q.shape[0]):
        np.testing.assert_array_equal(tau[i], leg.rnea(q[i], qd[i], qdd[i]))
        np.testing.assert_array_equal(acc[i], leg.aba(q[i], qd[i], tau[i]))
        np.testing.assert_array_equal(m[i], leg.mass_matrix(q[i]))
        np.testing.assert_array_equal(g[i], leg.gravity(q[i]))
        np.testing.assert_array_equal(c[i], leg.coriolis(q[i], qd[i]))
        assert (kinetic[i], potential[i]) == leg.energies(q[i], qd[i])


def test_same_numbers_as_the_command(leg, cli):
    q, qd, qdd = [0.5, 0.3, -1.9], [1.0, -0.5, 2.0], [3.0, 1.0, -2.0]
    theirs = cli("dynamics", "--q", q_text(q), "--qd", q_text(qd), "--qdd", q_text(qdd), "--json")
    np.testing.assert_allclose(leg.rnea(q, qd, qdd), theirs["tau"], rtol=0, atol=CLI_TOL)
    np.testing.assert_allclose(leg.mass_matrix(q), theirs["mass_matrix"], rtol=0, atol=CLI_TOL)
    np.testing.assert_allclose(leg.gravity(q), theirs["gravity"], rtol=0, atol=CLI_TOL)
    np.testing.assert_allclose(leg.coriolis(q, qd), theirs["coriolis"], rtol=0, atol=CLI_TOL)
    assert leg.energies(q, qd) == (theirs["kinetic_energy"], theirs["potential_energy"])
