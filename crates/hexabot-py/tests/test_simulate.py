"""The seed's experiment: the same samples as `hexabot simulate`, and the report's claim
that the foot moves along x only (y, z held) while it stays off the singular loci."""

from __future__ import annotations

import json

import numpy as np
import pytest
from conftest import hexabot_bin

import hexabot

# The command writes samples.csv in mm with the shortest round-trip digits: converting
# back costs one division by 1000 (≤ 1 ulp of 0.28 m) on top of the printed value.
CLI_TOL = 1e-15
# Open-loop Euler at 1 ms drifts from the commanded line by O(dt) per unit of motion: the
# seed's run stays within 0.1 mm of y0 and z0 (its summary's departure tolerance is 1 mm).
LINE_TOL = 1e-4


@pytest.fixture(scope="module")
def seed_a70():
    return hexabot.simulate_seed(0.07)


def read_csv(path):
    with open(path) as f:
        header = f.readline().strip().split(",")
    data = np.loadtxt(path, delimiter=",", skiprows=1)
    return {name.split(" [")[0]: data[:, i] for i, name in enumerate(header)}


def test_columns_and_units(seed_a70):
    s, units = seed_a70["samples"], seed_a70["units"]
    assert s["t"].shape == (4001,) and set(s) == set(units)
    assert units["foot_x"] == "m" and units["det_j"] == "m^3"
    assert all(np.isfinite(v).all() for v in s.values())


def test_the_foot_moves_along_x_only(seed_a70):
    s = seed_a70["samples"]
    assert np.abs(s["foot_y"] - s["foot_y"][0]).max() < LINE_TOL
    assert np.abs(s["foot_z"] - s["foot_z"][0]).max() < LINE_TOL
    # ∫ 0.07 sin(πt/2) dt over the first 2 s = 0.07·4/π ≈ 89 mm
    at_2s = np.searchsorted(s["t"], 2.0)
    assert s["foot_x"][at_2s] - s["foot_x"][0] == pytest.approx(0.07 * 4 / np.pi, abs=LINE_TOL)
    assert seed_a70["summary"]["episodes"] == []


@pytest.mark.parametrize("name, amplitude", [("seed-a70", 0.07), ("seed-a150", 0.15)])
def test_same_samples_as_the_command(tmp_path, name, amplitude):
    binary = hexabot_bin()
    if binary is None:
        pytest.skip("no hexabot binary")
    import subprocess

    out = tmp_path / name
    subprocess.run([str(binary), "simulate", "--scenario", name, "--out", str(out)], check=True, capture_output=True)
    theirs = read_csv(out / "samples.csv")
    mine = hexabot.simulate_seed(amplitude)
    s = mine["samples"]
    for column in ("t", "q1", "q2", "q3", "qd1", "qd2", "qd3"):
        np.testing.assert_array_equal(s[column], theirs[column])
    for column in ("foot_x", "foot_y", "foot_z", "cmd_x", "foot_vx"):
        np.testing.assert_allclose(s[column], theirs[column] / 1000.0, rtol=0, atol=CLI_TOL)
    summary = json.loads((out / "summary.json").read_text())
    assert len(mine["summary"]["episodes"]) == len(summary["episodes"])
    for e, f in zip(mine["summary"]["episodes"], summary["episodes"]):
        assert e["start"]["t"] == f["start"]["t"] and e["closest_locus"] == f["closest_locus"]


def test_bad_arguments():
    with pytest.raises(hexabot.BadInput):
        hexabot.simulate_seed(0.07, integrator="midpoint")
    with pytest.raises(hexabot.BadInput):
        hexabot.simulate_seed(float("nan"))
