"""The planned walk on MuJoCo's floor (hexabot.physics), with the default robot on flat
ground: what the physics must show (docs/guide/physics.md).

Runs under pytest, or as a script (`python crates/hexabot-py/tests/test_physics.py`,
what scripts/test.sh does). Imports the physics module from the package when it is
installed, else by path from crates/hexabot-py/python. Plans and MJCF come from the
`hexabot` command ($HEXABOT_BIN, else target/debug or target/release).
"""
import importlib.util
import math
import os
import subprocess
import sys
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.abspath(os.path.join(HERE, "..", "..", ".."))
try:
    import hexabot.physics as physics
except ImportError:
    path = os.path.join(HERE, "..", "python", "hexabot", "physics", "__init__.py")
    spec = importlib.util.spec_from_file_location("hexabot_physics", path)
    physics = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(physics)

# The bounds for a walk that goes as planned.
DISTANCE_RTOL = 0.10  # travelled within 10 % of the planned distance
HEADING_TOL = math.radians(5.0)
ATTITUDE_TOL = math.radians(5.0)  # |roll|, |pitch|
# A stance foot's slip in the world, mm: a fifth of the 50 mm step; measured ~10 mm peak
# (tripod) with the default servos, the figure is printed.
SLIP_MAX_MM = 20.0
# A servo "far too weak": 0.05 N·m against the ~0.3 N·m each femur needs standing.
WEAK_TORQUE_NM = 0.05
# "Sags": the body ends this far (mm) below its planned height, or falls.
SAG_MM = 20.0


def binary():
    if os.environ.get("HEXABOT_BIN"):
        return os.environ["HEXABOT_BIN"]
    for build in ("debug", "release"):
        path = os.path.join(ROOT, "target", build, "hexabot")
        if os.path.exists(path):
            return path
    raise RuntimeError("no hexabot binary: set HEXABOT_BIN or run `cargo build -p hexabot-cli`")


_CACHE = {}


def planned(gait, speed, duration=10.0, com_x_mm=None):
    """(MJCF, plan) of the default robot, or of one whose centre of mass is moved forward."""
    key = (gait, speed, duration, com_x_mm)
    if key in _CACHE:
        return _CACHE[key]
    work = tempfile.mkdtemp(prefix="hexabot-physics-")
    robot = []
    if com_x_mm is not None:
        text = open(os.path.join(ROOT, "models", "hexabot.toml")).read()
        old = "com = [0.0, 0.0, 0.0]"
        assert old in text
        path = os.path.join(work, "robot.toml")
        open(path, "w").write(text.replace(old, f"com = [{com_x_mm}, 0.0, 0.0]", 1))
        robot = [path]
    xml = os.path.join(work, "robot.xml")
    subprocess.run([binary(), "export", "--robot", *robot, "--format", "mjcf", "--out", xml], check=True,
                   capture_output=True)
    out = os.path.join(work, "plan")
    subprocess.run([binary(), "walk", *robot, "--gait", gait, "--speed", str(speed), "--duration", str(duration),
                    "--out", out, "--allow-infeasible"], check=True, capture_output=True)
    _CACHE[key] = (open(xml).read(), physics.load_plan(out))
    return _CACHE[key]


def report(name, s):
    print(
        f"  {name}: distance {s['distance']['physics']:.1f}/{s['distance']['plan']:.1f} mm, heading error "
        f"{math.degrees(s['heading']['error']):.2f}°, |roll| {math.degrees(s['roll']['max']):.2f}°, |pitch| "
        f"{math.degrees(s['pitch']['max']):.2f}°, height {s['body_height']['mean']:.1f} mm (plan "
        f"{s['body_height']['plan']:.1f}), slip max {s['slip']['all']['max']:.1f} rms {s['slip']['all']['rms']:.1f} mm, "
        f"tipped {s['tipped']}, fell {s['fell']}, saturated {len(s['saturated_joints'])} joints, "
        f"real-time factor {s['simulation']['real_time_factor']:.1f} (wall)"
    )


def check_walks_as_planned(gait, speed):
    mjcf, plan = planned(gait, speed)
    s = physics.walk(mjcf, plan).summary
    report(f"{gait} {speed} mm/s", s)
    assert abs(s["distance"]["ratio"] - 1.0) < DISTANCE_RTOL, s["distance"]
    assert abs(s["heading"]["error"]) < HEADING_TOL, s["heading"]
    assert s["roll"]["max"] < ATTITUDE_TOL and s["pitch"]["max"] < ATTITUDE_TOL, (s["roll"], s["pitch"])
    assert not s["fell"] and not s["tipped"]
    assert s["slip"]["all"]["max"] < SLIP_MAX_MM, s["slip"]
    assert not s["saturated_joints"], s["saturated_joints"]


def test_tripod_at_50_mm_s_walks_as_planned():
    check_walks_as_planned("tripod", 50)


def test_wave_at_20_mm_s_walks_as_planned():
    check_walks_as_planned("wave", 20)


def test_the_python_package_plan_walks_on_the_python_package_robot():
    # physics.walk(Robot, Robot.walk(...)): the package's own MJCF and plan (in m), no
    # command involved; the same bounds as the command's plan at the same speed.
    try:
        import hexabot
        robot = hexabot.Robot.default()
    except (ImportError, AttributeError):
        print("   skipped: the hexabot package is not installed")
        return
    plan = robot.walk(gait="tripod", speed=0.05, duration=10.0)
    s = physics.walk(robot, plan).summary
    report("tripod 0.05 m/s (Python package)", s)
    assert abs(s["distance"]["ratio"] - 1.0) < DISTANCE_RTOL, s["distance"]
    assert abs(s["heading"]["error"]) < HEADING_TOL, s["heading"]
    assert s["roll"]["max"] < ATTITUDE_TOL and s["pitch"]["max"] < ATTITUDE_TOL, (s["roll"], s["pitch"])
    assert not s["fell"] and not s["tipped"]


def test_the_static_margin_and_the_physics_agree_on_which_plan_tips():
    # the centre of mass 110 mm forward: the tripod phases' margin is negative (-36 mm);
    # 40 mm forward it stays positive (+25 mm). Both robots weigh the same; only where.
    for com_x, unsafe in ((110.0, True), (40.0, False)):
        mjcf, plan = planned("tripod", 50, com_x_mm=com_x)
        margin = float(min(plan.samples["margin"]))
        assert (margin < 0) == unsafe, margin
        s = physics.walk(mjcf, plan).summary
        report(f"com +{com_x:.0f} mm, min margin {margin:.1f} mm", s)
        assert s["tipped"] == unsafe, (com_x, s["roll"], s["pitch"], s["fell"])


def test_a_far_too_weak_servo_sags_and_the_summary_names_the_saturated_joints():
    mjcf, plan = planned("tripod", 50)
    run = physics.walk(mjcf, plan, torque_limit=WEAK_TORQUE_NM)
    s = run.summary
    report(f"servos limited to {WEAK_TORQUE_NM} N·m", s)
    assert s["fell"] or s["body_height"]["plan"] - s["body_height"]["min"] > SAG_MM, s["body_height"]
    femurs = {f"{leg}_femur" for leg in physics.LEGS}
    assert femurs <= set(s["saturated_joints"]), s["saturated_joints"]
    for name in femurs:
        assert s["torque"][name]["time_saturated"] > 0
        assert abs(s["torque"][name]["max"] - WEAK_TORQUE_NM) < 1e-9  # clamped at the limit


# The femur carries the weight: its torque in MuJoCo within this of hexabot's RNEA with
# the stance feet's shares along the plan (measured 10 % peak, 4 % RMS); the tibia and coxa
# also take the floor's friction, which the plan leaves out (reported, not bounded).
FEMUR_SIZING_RTOL = 0.20


def test_the_femur_servos_need_what_hexabots_dynamics_says():
    mjcf, plan = planned("tripod", 50)
    run = physics.walk(mjcf, plan)
    times, torques = physics.plan_torques(plan, binary())
    assert len(times) > 50
    sizing = physics.compare_sizing(run, torques)
    for j in physics.JOINTS:
        v = sizing[j]
        print(f"  {j}: physics peak {v['physics_peak_torque']:.3f} RMS {v['physics_rms_torque']:.3f} N·m, "
              f"plan peak {v['plan_peak_torque']:.3f} RMS {v['plan_rms_torque']:.3f} N·m")
    assert abs(sizing["femur"]["peak_ratio"] - 1) < FEMUR_SIZING_RTOL, sizing["femur"]
    assert abs(sizing["femur"]["rms_ratio"] - 1) < FEMUR_SIZING_RTOL, sizing["femur"]


def test_the_output_replays_in_the_walks_format():
    mjcf, plan = planned("tripod", 50, duration=2.0)
    run = physics.walk(mjcf, plan)
    out = tempfile.mkdtemp(prefix="hexabot-physics-out-")
    files = physics.write_run(run, out)
    assert {"samples.csv", "summary.json"} <= set(files)
    try:
        import matplotlib  # noqa: F401  (the plots are made only with it)

        for name in ("body_path", "body_height_attitude", "torques"):
            for ext in ("png", "svg"):
                assert os.path.getsize(os.path.join(out, f"{name}.{ext}")) > 1000, (name, ext)
    except ImportError:
        print("  matplotlib not installed: no plots checked")
    samples, units = physics.read_samples(os.path.join(out, "samples.csv"))
    for name in plan.samples:  # every column of the walk, same name and unit
        assert name in samples and units[name] == plan.units[name], name
    assert len(samples["t"]) == len(plan.samples["t"])
    # `hexabot view --robot --replay` accepts it: its replay reader checks the columns
    view = subprocess.run([binary(), "view", "--robot", "--replay", out, "--export", os.path.join(out, "v.html")],
                          capture_output=True, text=True)
    assert view.returncode == 0, view.stderr


if __name__ == "__main__":
    failed = 0
    for name, fn in sorted((n, f) for n, f in globals().items() if n.startswith("test_") and callable(f)):
        print(f"== {name}")
        try:
            fn()
            print("   ok")
        except Exception as e:  # report every test, then fail
            failed += 1
            print(f"   FAILED: {e!r}")
    sys.exit(1 if failed else 0)
