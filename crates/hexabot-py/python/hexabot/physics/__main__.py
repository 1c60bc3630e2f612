"""python -m hexabot.physics walk --gait tripod --speed 50 --duration 10 --out DIR

Plans the walk with hexabot, runs it on MuJoCo's floor, and writes DIR: samples.csv (the
walk's columns, so `hexabot view --robot --replay DIR` replays it, plus the physics
columns), summary.json and, with matplotlib installed, PNG + SVG plots.

The plan, the robot's MJCF and the sizing torques come from the `hexabot` command (it
reads robot files, which the Python package does not yet): $HEXABOT_BIN, else `hexabot`
on PATH, else target/release or target/debug of this checkout. --plan DIR takes an
existing `hexabot walk --out DIR` folder instead of planning. From Python,
`hexabot.physics.walk(robot, robot.walk(...))` needs no command.
"""
import argparse
import os
import shutil
import subprocess
import sys
import tempfile

from . import compare_sizing, load_plan, plan_torques, walk, write_run


def _binary():
    if os.environ.get("HEXABOT_BIN"):
        return os.environ["HEXABOT_BIN"]
    found = shutil.which("hexabot")
    if found:
        return found
    here = os.path.dirname(os.path.abspath(__file__))
    root = os.path.abspath(os.path.join(here, *[os.pardir] * 5))
    for build in ("release", "debug"):
        path = os.path.join(root, "target", build, "hexabot")
        if os.path.exists(path):
            return path
    sys.exit("hexabot.physics: no hexabot command: set HEXABOT_BIN, put hexabot on PATH, or build it")


def plan_and_export(args, work):
    """(MJCF text, plan) from the `hexabot` command."""
    exe = _binary()
    robot = [args.robot] if args.robot else []
    xml = os.path.join(work, "robot.xml")
    servo = []
    for flag, value in (("--stiffness", args.stiffness), ("--damping", args.damping)):
        if value is not None:
            servo += [flag, str(value)]
    subprocess.run([exe, "export", "--robot", *robot, "--format", "mjcf", *servo, "--out", xml], check=True)
    if args.plan:
        plan_dir = args.plan
    else:
        plan_dir = os.path.join(work, "plan")
        cmd = [exe, "walk", *robot, "--gait", args.gait, "--speed", str(args.speed), "--duration", str(args.duration),
               "--out", plan_dir, "--allow-infeasible"]
        subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL)
    with open(xml) as f:
        return f.read(), load_plan(plan_dir)


def main(argv=None):
    parser = argparse.ArgumentParser(prog="python -m hexabot.physics", description=__doc__.splitlines()[0])
    sub = parser.add_subparsers(dest="command", required=True)
    w = sub.add_parser("walk", help="plan a walk with hexabot and run it on MuJoCo's floor")
    w.add_argument("--robot", help="robot file (TOML); the embedded default robot when omitted")
    w.add_argument("--gait", default="tripod", help="tripod | ripple | wave | tetrapod")
    w.add_argument("--speed", type=float, default=50.0, help="forward speed, mm/s")
    w.add_argument("--duration", type=float, default=10.0, help="s")
    w.add_argument("--plan", help="an existing `hexabot walk --out DIR` folder instead of planning")
    w.add_argument("--dt", type=float, default=0.001, help="MuJoCo time step, s (≤ 0.001)")
    w.add_argument("--settle", type=float, default=1.0, help="s on the floor before the plan starts")
    w.add_argument("--stiffness", type=float, help="servo kp, N·m/rad (default: the robot file's)")
    w.add_argument("--damping", type=float, help="servo kv, N·m·s/rad (default: the robot file's)")
    w.add_argument("--torque-limit", type=float, help="servo torque limit, N·m (default: the robot file's)")
    w.add_argument("--out", default="physics-out", help="output folder")
    args = parser.parse_args(argv)
    with tempfile.TemporaryDirectory() as work:
        mjcf, plan = plan_and_export(args, work)
    # (the plan's arrays are in memory; the folder may go)

    def progress(fraction):
        print(f"\rhexabot.physics: {fraction:6.1%} simulated", end="", file=sys.stderr, flush=True)

    try:
        run = walk(mjcf, plan, dt=args.dt, settle=args.settle, torque_limit=args.torque_limit, progress=progress)
    except ValueError as e:
        print(f"\nhexabot.physics: {e}", file=sys.stderr)
        return 2
    print(file=sys.stderr)
    # the servo sizing against hexabot's own dynamics along the plan
    times, torques = plan_torques(plan, _binary(), args.robot)
    if len(times):
        run.summary["sizing_against_plan"] = compare_sizing(run, torques)
    files = write_run(run, args.out)
    s = run.summary
    print(
        f"travelled {s['distance']['physics']:.1f} {s['length_unit']} of {s['distance']['plan']:.1f} planned "
        f"(heading error {s['heading']['error']:.4f} rad); body height {s['body_height']['mean']:.1f} "
        f"(plan {s['body_height']['plan']:.1f}); |roll| ≤ {s['roll']['max']:.4f}, |pitch| ≤ {s['pitch']['max']:.4f} rad; "
        f"tipped: {s['tipped']}, fell: {s['fell']}; saturated: {', '.join(s['saturated_joints']) or 'none'}; "
        f"real-time factor {s['simulation']['real_time_factor']:.1f}"
    )
    print(f"wrote {args.out}: {', '.join(files)}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
