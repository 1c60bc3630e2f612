"""The exports are the command's text, and Pinocchio reads the URDF to the same FK."""

from __future__ import annotations

import numpy as np
import pytest

# Pinocchio's FK of the URDF against ours: the URDF carries each joint's origin as xyz +
# rpy printed with 17 significant digits; the composition loses a few ulps: 1e-12 m.
PEER_TOL = 1e-12


def test_urdf_and_mjcf_are_the_commands(leg, cli):
    assert leg.to_urdf() == cli("export", "--format", "urdf", json_out=False)
    assert leg.to_mjcf() == cli("export", "--format", "mjcf", json_out=False)


def test_pinocchio_reads_the_urdf_to_the_same_foot(leg):
    pin = pytest.importorskip("pinocchio")
    model = pin.buildModelFromXML(leg.to_urdf())
    data = model.createData()
    foot = model.getFrameId("foot")
    for q in ([0.5, 0.3, -1.9], [-1.0, 0.7, 0.4]):
        # a continuous joint's configuration is (cos θ, sin θ) in Pinocchio
        config = np.concatenate([[np.cos(a), np.sin(a)] for a in q])
        assert model.nq == config.size
        pin.framesForwardKinematics(model, data, config)
        np.testing.assert_allclose(data.oMf[foot].translation, leg.foot(q), rtol=0, atol=PEER_TOL)
