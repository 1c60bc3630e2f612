"""The file formats from Python: ``Leg.from_toml``, ``Robot.from_toml`` and ``simulate``
read the files through the command's own readers (``hexabot-formats``), so they must
give what the command gives for the same file: the same FK and limits as ``hexabot fk``
and ``hexabot leg show``, the same pose as ``hexabot robot pose``, and the same
``samples.csv`` and ``summary.json`` as ``hexabot simulate``."""

from __future__ import annotations

import copy
import json
import subprocess
import sys

import numpy as np
import pytest
from conftest import ROOT, hexabot_bin, q_text

import hexabot

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover - the test venv's Python is newer
    tomllib = None

# The command prints lengths in the file's unit (mm) with the shortest round-trip digits;
# converting back to m costs one division by 1000: ≤ 1 ulp of the largest foot
# coordinate (0.3 m → 5.6e-17 m), with margin for the conversion of the input q.
FK_TOL = 1e-15  # m
# deg → rad of a limit, once in the reader and once here: one rounding each.
LIMIT_RTOL = 4e-16
# The body translation typed in mm (10 mm) and given here in m (0.01 m) differ by one
# rounding (1e-18 m); the body-pose IK amplifies that by at most 1/σ_min of the leg
# Jacobian (≈ 0.1 m/rad away from the loci), far below this.
POSE_TOL = 1e-12  # rad
# The walk's summary.json prints lengths in mm with the shortest round-trip digits, and
# the same walk's numbers are computed here in m: one division by 1000 apart.
WALK_RTOL = 1e-15

LEG_FILES = sorted(
    p for p in (ROOT / "models").glob("*.toml") if "[[frame]]" in p.read_text() and "[[leg]]" not in p.read_text()
)
SCENARIOS = sorted((ROOT / "scenarios").glob("*.toml"))


def need_cli():
    binary = hexabot_bin()
    if binary is None:
        pytest.skip("no hexabot binary (set HEXABOT_BIN or build target/debug/hexabot)")
    return binary


def run_cli(*args: str) -> str:
    return subprocess.run([str(need_cli()), *args], check=True, capture_output=True, text=True).stdout


def read_csv(path):
    """samples.csv as {name: array}, the header cells split as `NAME [UNIT]`."""
    with open(path) as f:
        header = f.readline().strip().split(",")
    data = np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)
    names = [cell.split(" [")[0] for cell in header]
    units = [cell.split(" [")[1][:-1] if " [" in cell else "" for cell in header]
    return {n: data[:, i] for i, n in enumerate(names)}, dict(zip(names, units))


def assert_same_samples(mine: hexabot.Simulation, csv_path):
    """Every column of the CSV, exactly: the command prints the shortest text that reads
    back to the same double, and flags as 1 or 0."""
    theirs, units = read_csv(csv_path)
    assert list(mine.samples) == list(theirs)
    for name, column in theirs.items():
        ours = mine.samples[name]
        if ours.dtype == bool:
            np.testing.assert_array_equal(ours, column == 1.0, err_msg=name)
        else:
            np.testing.assert_array_equal(ours, column, err_msg=name)
            assert mine.units[name] == units[name], name


def simulate_cli(tmp_path, *args):
    out = tmp_path / "out"
    run_cli("simulate", *args, "--out", str(out))
    return out / "samples.csv", json.loads((out / "summary.json").read_text())


@pytest.mark.parametrize("path", LEG_FILES, ids=lambda p: p.name)
def test_leg_from_toml_has_the_commands_limits_and_fk(path):
    leg = hexabot.Leg.from_toml(path)
    shown = json.loads(run_cli("leg", "show", "--leg", str(path), "--json"))
    to_m = {"mm": 1e-3, "m": 1.0}[shown["length_unit"]]
    joints = [f for f in shown["frames"] if f["joint"] != "fixed"]
    assert leg.n == len(joints) and leg.names == [f["name"] for f in joints]
    q_si, q_cli = [], []
    for frame, limits in zip(joints, leg.limits):
        prismatic = frame["joint"] == "prismatic"
        if frame.get("limits") is None:
            assert limits is None
            lo, hi = (0.0, 0.05) if prismatic else (-0.4, 0.6)  # SI: any values do
        else:
            lo, hi = frame["limits"]
            scale = to_m if prismatic else np.pi / 180.0 if frame["limits_unit"] == "deg" else 1.0
            np.testing.assert_allclose(limits, (lo * scale, hi * scale), rtol=LIMIT_RTOL, atol=0)
            lo, hi = limits
        q = 0.5 * (lo + hi) + 0.1 * (hi - lo)  # inside the limits, off their middle
        q_si.append(q)
        q_cli.append(q / to_m if prismatic else q)
    fk = json.loads(run_cli("fk", "--leg", str(path), "--q", q_text(q_cli), "--json"))
    np.testing.assert_allclose(leg.foot(q_si), np.array(fk["foot"]) * to_m, rtol=0, atol=FK_TOL)


def test_robot_from_toml_poses_as_the_command():
    path = ROOT / "models" / "hexabot.toml"
    robot = hexabot.Robot.from_toml(path)
    theirs = json.loads(run_cli("robot", "pose", str(path), "--translate", "0,5,10", "--rpy", "0.05,-0.02,0.1", "--json"))
    assert theirs["length_unit"] == "mm" and theirs["angle_unit"] == "rad"
    ours = robot.pose(translate=[0.0, 0.005, 0.010], rpy=[0.05, -0.02, 0.1])
    for i, leg in enumerate(robot.legs):
        np.testing.assert_allclose(ours[i], theirs["q"][leg], rtol=0, atol=POSE_TOL, err_msg=leg)


def test_embedded_scenario_gives_the_commands_files(tmp_path):
    csv_path, summary = simulate_cli(tmp_path, "--scenario", "seed-a70")
    mine = hexabot.simulate("seed-a70")
    assert_same_samples(mine, csv_path)
    assert mine.summary == summary


def test_scenario_file_with_dynamics_gives_the_commands_files(tmp_path):
    path = ROOT / "scenarios" / "seed-a70-servo.toml"
    assert "[dynamics]" in path.read_text()
    csv_path, summary = simulate_cli(tmp_path, str(path))
    mine = hexabot.simulate(str(path))
    assert "tau1" in mine.samples and mine.units["tau1"] == "N·m"
    assert_same_samples(mine, csv_path)
    assert mine.summary == summary
    assert "dynamics" in mine.summary


@pytest.mark.skipif(tomllib is None, reason="tomllib needs Python 3.11")
def test_dict_gives_what_its_file_gives(tmp_path):
    path = ROOT / "scenarios" / "ellipse-step.toml"
    table = tomllib.loads(path.read_text())
    csv_path, summary = simulate_cli(tmp_path, str(path))
    mine = hexabot.simulate(table, base=path.parent)
    assert_same_samples(mine, csv_path)
    # everything but where it came from
    assert mine.summary["source"] == "scenario dict"
    assert {k: v for k, v in mine.summary.items() if k != "source"} == {
        k: v for k, v in summary.items() if k != "source"
    }


@pytest.mark.skipif(tomllib is None, reason="tomllib needs Python 3.11")
def test_a_dicts_leg_path_is_relative_to_base(tmp_path):
    table = tomllib.loads((ROOT / "scenarios" / "seed-a70.toml").read_text())
    table["leg"] = "models/seed-leg.toml"
    table["duration"] = 0.1
    run = hexabot.simulate(table, base=ROOT)
    assert run.summary["leg"]["source"] == str(ROOT / "models" / "seed-leg.toml")
    with pytest.raises(FileNotFoundError):
        hexabot.simulate(table, base=tmp_path)


@pytest.mark.parametrize("path", SCENARIOS, ids=lambda p: p.name)
def test_every_scenario_file_runs(path):
    run = hexabot.simulate(path)
    assert run.summary["scenario"] == path.stem
    assert len(run.samples["t"]) == run.summary["samples_recorded"]
    assert all(np.isfinite(v).all() for v in run.samples.values())


@pytest.mark.skipif(tomllib is None, reason="tomllib needs Python 3.11")
def test_bad_dicts_raise_bad_input_naming_field_and_value():
    seed = tomllib.loads((ROOT / "scenarios" / "seed-a70.toml").read_text())

    wrong_key = copy.deepcopy(seed)
    wrong_key["controller"]["gian"] = 1.0
    with pytest.raises(hexabot.BadInput) as e:
        hexabot.simulate(wrong_key)
    assert (e.value.file, e.value.field) == ("scenario dict", "controller.gian")
    assert "unknown field `gian`" in str(e.value)

    bad_value = copy.deepcopy(seed)
    bad_value["dt"] = -0.001
    with pytest.raises(hexabot.BadInput) as e:
        hexabot.simulate(bad_value)
    assert (e.value.field, e.value.value) == ("dt", "-0.001")
    assert "dt = -0.001 s must be > 0" in str(e.value)

    bad_word = copy.deepcopy(seed)
    bad_word["integrator"] = "midpoint"
    with pytest.raises(hexabot.BadInput) as e:
        hexabot.simulate(bad_word)
    assert e.value.field == "integrator" and "midpoint" in e.value.value

    short = copy.deepcopy(seed)
    short["start"]["q"] = [30.0, 20.0]
    with pytest.raises(hexabot.BadInput) as e:
        hexabot.simulate(short)
    assert e.value.field == "start.q" and e.value.value == "[30.0, 20.0]"

    with pytest.raises(hexabot.BadInput) as e:
        hexabot.simulate({**seed, "duration": float("nan")})
    assert e.value.field == "duration"

    with pytest.raises(hexabot.BadInput):
        hexabot.simulate({**seed, "dt": object()})


def test_bad_files_raise_bad_input_or_os_errors(tmp_path):
    bad_leg = tmp_path / "leg.toml"
    text = (ROOT / "models" / "seed-leg.toml").read_text().replace("length_unit = \"mm\"", "length_unit = \"inch\"")
    bad_leg.write_text(text)
    with pytest.raises(hexabot.BadInput) as e:
        hexabot.Leg.from_toml(bad_leg)
    assert (e.value.file, e.value.field) == (str(bad_leg), "length_unit")
    assert "inch" in e.value.value
    with pytest.raises(FileNotFoundError):
        hexabot.Leg.from_toml(tmp_path / "missing.toml")
    with pytest.raises(FileNotFoundError):
        hexabot.Robot.from_toml(tmp_path / "missing.toml")
    with pytest.raises(FileNotFoundError):
        hexabot.simulate(str(tmp_path / "missing.toml"))
    with pytest.raises(hexabot.BadInput):
        hexabot.simulate(42)


def test_simulate_seed_is_the_seed_scenario_in_metres():
    si = hexabot.simulate_seed(0.07)
    mm = hexabot.simulate("seed-a70")
    assert si.units["foot_x"] == "m" and mm.units["foot_x"] == "mm"
    np.testing.assert_array_equal(si.samples["q1"], mm.samples["q1"])
    np.testing.assert_allclose(si.samples["foot_x"], mm.samples["foot_x"] / 1000.0, rtol=0, atol=FK_TOL)


def test_robot_walk_has_the_commands_columns_and_summary(tmp_path):
    out = tmp_path / "walk"
    run_cli("walk", "--gait", "tripod", "--speed", "50", "--duration", "2", "--out", str(out))
    theirs, units = read_csv(out / "samples.csv")
    summary = json.loads((out / "summary.json").read_text())
    mine = hexabot.Robot.default().walk(gait="tripod", speed=0.05, duration=2.0)
    assert list(mine["samples"]) == list(theirs)
    lengths = {name for name, unit in units.items() if unit == "mm"}
    assert all(mine["units"][n] == "m" for n in lengths)
    assert all(mine["units"][n] == u for n, u in units.items() if n not in lengths and u)
    assert set(mine["summary"]) == set(summary)
    assert mine["summary"]["gait"]["phase_offsets"] == summary["gait"]["phase_offsets"]
    assert mine["summary"]["gait"]["cycle_time"] == summary["gait"]["cycle_time"]
    assert mine["summary"]["robot_source"] == summary["robot_source"]
    # the same walk: the body travels the same distance, here in m, there in mm
    assert mine["summary"]["distance_travelled"] == pytest.approx(summary["distance_travelled"] / 1000.0, rel=WALK_RTOL)
