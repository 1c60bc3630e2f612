"""A walk from a walk scenario file (``Robot.walk(scenario=...)``): the same samples and
summary as ``hexabot walk --scenario FILE`` for the same file, a dict of the file's keys
the same walk as the file, and the reader's refusals."""

from __future__ import annotations

import json
import subprocess

import numpy as np
import pytest
from conftest import ROOT, hexabot_bin

import hexabot

SQUARE = ROOT / "walks" / "square.toml"

# samples.csv prints fixed decimals (walk_samples.rs): lengths to 1e-6 of the robot's
# unit (mm here, so 1e-9 m), angles to 1e-9 rad, times and rates to 1e-6. A value read
# back is within half of its last digit of the walk's; the lengths also pass one division
# by 1000 (≤ 1 ulp of a value below 1 m, 2.2e-16 m).
LENGTH_TOL = 0.5e-9 + 2.2e-16  # m
ANGLE_TOL = 0.5e-9  # rad
RATE_TOL = 0.5e-6  # s, rad/s
# summary.json holds full doubles: m·1000 against the command's mm differs by the
# rounding of one conversion (≤ 1 ulp, 2.2e-16 relative); 1e-15 leaves room for two.
SCALE_TOL = 1e-15

# The same file as a dict: walks/square.toml's keys, written out (tomllib is only in
# Python >= 3.11, the package supports 3.9).
SQUARE_DICT = {
    "length_unit": "mm",
    "angle_unit": "deg",
    "gait": "tripod",
    "swing": "ellipse",
    "step_height": 30.0,
    "cycle_time": 1.0,
    "segment": [
        {"duration": 3.0, "forward": 50.0},
        {"duration": 2.0, "yaw_rate": 15.0},
        {"duration": 2.0, "lateral": 30.0},
    ],
}


@pytest.fixture(scope="module")
def robot():
    return hexabot.Robot.default()


@pytest.fixture(scope="module")
def square(robot):
    return robot.walk(scenario=SQUARE)


def read_csv(path):
    with open(path) as f:
        header = f.readline().strip().split(",")
    data = np.loadtxt(path, delimiter=",", skiprows=1)
    return {name.split(" [")[0]: (name, data[:, i]) for i, name in enumerate(header)}


def test_same_samples_and_summary_as_the_command(tmp_path, square):
    binary = hexabot_bin()
    if binary is None:
        pytest.skip("no hexabot binary")
    out = tmp_path / "walk"
    subprocess.run(
        [str(binary), "walk", "--scenario", str(SQUARE), "--out", str(out)], check=True, capture_output=True
    )
    theirs = read_csv(out / "samples.csv")
    s, units = square["samples"], square["units"]
    assert set(s) == set(theirs)
    for column, values in s.items():
        header, expected = theirs[column]
        assert values.shape == expected.shape, column
        if units[column] == "m":
            assert header.endswith("[mm]"), header  # the default robot's length unit
            np.testing.assert_allclose(values, expected / 1000.0, rtol=0, atol=LENGTH_TOL, err_msg=column)
        elif units[column] == "rad":
            np.testing.assert_allclose(values, expected, rtol=0, atol=ANGLE_TOL, err_msg=column)
        elif values.dtype == bool or column == "support_vertices":
            np.testing.assert_array_equal(values, expected.astype(values.dtype), err_msg=column)
        else:
            np.testing.assert_allclose(values, expected, rtol=0, atol=RATE_TOL, err_msg=column)
    mine, summary = square["summary"], json.loads((out / "summary.json").read_text())
    assert mine["length_unit"] == "m" and summary["length_unit"] == "mm"
    for key in ("ticks", "samples", "infeasible", "duration", "final_heading"):
        assert mine[key] == summary[key], key
    for key in ("name", "swing", "cycle_time", "duty_factor", "phase_offsets"):
        assert mine["gait"][key] == summary["gait"][key], key
    assert mine["min_margin"]["t"] == summary["min_margin"]["t"]
    # the summary's lengths in m against the command's in mm: one multiplication apart
    for mm, m in [
        (summary["distance_travelled"], mine["distance_travelled"]),
        (summary["min_margin"]["value"], mine["min_margin"]["value"]),
        (summary["gait"]["step_height"], mine["gait"]["step_height"]),
    ]:
        assert m * 1000.0 == pytest.approx(mm, rel=SCALE_TOL, abs=0)


def test_a_dict_is_the_same_walk_as_the_file(robot, square):
    from_dict = robot.walk(scenario=SQUARE_DICT)
    for column, values in square["samples"].items():
        np.testing.assert_array_equal(from_dict["samples"][column], values, err_msg=column)
    assert from_dict["summary"]["min_margin"] == square["summary"]["min_margin"]


def test_gait_and_swing_override_the_file(robot, square):
    wave = robot.walk(scenario=SQUARE, gait="wave", swing="cycloid")
    assert square["summary"]["gait"]["name"] == "tripod" and square["summary"]["gait"]["swing"] == "ellipse"
    assert wave["summary"]["gait"]["name"] == "wave" and wave["summary"]["gait"]["swing"] == "cycloid"
    assert wave["summary"]["gait"]["cycle_time"] == 1.0  # the file's
    # a wave gait keeps five feet down: more stance than the tripod's three
    stance = lambda w: sum(w["samples"][f"{leg}_contact"].sum() for leg in robot.legs)  # noqa: E731
    assert stance(wave) > stance(square)


def test_refusals_name_the_field(robot, tmp_path):
    with pytest.raises(hexabot.BadInput) as e:
        robot.walk(scenario=SQUARE, speed=0.1)
    assert e.value.input == "speed"
    bad = dict(SQUARE_DICT, segment=[{"duration": -1.0}])
    with pytest.raises(hexabot.BadInput) as e:
        robot.walk(scenario=bad)
    assert e.value.file == "walk scenario dict" and e.value.field == "segment[1].duration"
    assert e.value.value == "-1"
    with pytest.raises(hexabot.BadInput):
        robot.walk(scenario=dict(SQUARE_DICT, gait="gallop"))
    with pytest.raises(FileNotFoundError):
        robot.walk(scenario=tmp_path / "missing.toml")
