"""The planned walk on a real floor: MuJoCo drives the robot's 18 position servos with a
plan's joint angles and measures what the body, the feet and the servos did.

Pure Python on numpy and mujoco (the package's optional ``physics`` dependency).

>>> plan = load_plan("walk-out")                      # a `hexabot walk --out walk-out` run
>>> mjcf = open("robot.xml").read()                   # `hexabot export --robot --format mjcf`
>>> run = walk(mjcf, plan)                            # or walk(robot, plan): robot.to_mjcf()
>>> write_run(run, "physics-out")                     # samples.csv, summary.json, plots

What ``walk`` does, in order (docs/guide/physics.md has the numbers and their sources):

1. builds the MJCF (``robot.to_mjcf()`` or the text given) and sets the time step;
2. puts the body at the plan's first pose, ``DROP_M`` above its standing keyframe, the
   joints at the plan's first angles, and lets it fall onto the floor and settle for
   ``settle`` seconds with the servos holding those angles;
3. drives the servos with the plan's joint angles, interpolated linearly between the
   plan's samples, stepping MuJoCo every ``dt`` (1 ms or finer);
4. records, at the plan's sample times, the body pose, joint angles, rates and servo
   torques, the feet, contact flags from MuJoCo's contacts, saturation flags.

Lengths inside are m; the samples written back are in the plan's length unit, so that
``hexabot view --robot --replay DIR`` replays the physical run. Heights are measured from
the plane the foot *points* stand on, one foot-sphere radius above MuJoCo's floor, which is
the plan's ground.
"""
import csv
import json
import math
import os
import time

import numpy as np

LEGS = ("lf", "lm", "lr", "rf", "rm", "rr")
JOINTS = ("coxa", "femur", "tibia")
# How far above its standing pose the robot is released, m: enough to be clear of the
# floor whatever the first angles, small enough to land without bouncing.
DROP_M = 0.005
# A servo's force is "saturated" when it is within this fraction of its limit: MuJoCo
# clamps exactly, so any value this close is the clamp.
SATURATION_FRACTION = 1.0 - 1e-9
# The robot "tipped" when its body rolls or pitches beyond this (rad): the bound
# for a walk that goes as planned, 5°.
TIP_ANGLE = math.radians(5.0)
# The body "touches the floor" (fell) when MuJoCo reports a contact of its box with the floor.
LENGTH_SCALE = {"mm": 1e-3, "m": 1.0}


class Plan:
    """A planned walk: ``samples`` (dict of numpy arrays keyed exactly like the columns
    of ``hexabot walk``'s samples.csv, without the ``[unit]``), ``summary`` (dict, its
    summary.json) and ``units`` (column → unit as the header says)."""

    def __init__(self, samples, summary, units=None):
        self.samples = samples
        self.summary = summary
        self.units = units or {}

    @property
    def length_unit(self):
        return self.summary.get("length_unit", "mm")


def read_samples(path):
    """A samples.csv with ``NAME [UNIT]`` headers → (dict name → float array, dict name → unit)."""
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    header, body = rows[0], rows[1:]
    names, units = [], {}
    for h in header:
        name, _, unit = h.partition(" [")
        names.append(name)
        units[name] = unit.rstrip("]") if unit else ""
    data = np.array([[float(v) for v in r] for r in body if r], dtype=float)
    return {n: data[:, i] for i, n in enumerate(names)}, units


def load_plan(directory):
    """A ``hexabot walk --out DIR`` folder (samples.csv, summary.json) as a :class:`Plan`."""
    samples, units = read_samples(os.path.join(directory, "samples.csv"))
    with open(os.path.join(directory, "summary.json")) as f:
        summary = json.load(f)
    return Plan(samples, summary, units)


def _mjcf_of(robot):
    if isinstance(robot, str):
        if robot.lstrip().startswith("<"):
            return robot
        with open(robot) as f:  # a path
            return f.read()
    return robot.to_mjcf()


def _quat_of_yaw(yaw):
    return [math.cos(yaw / 2), 0.0, 0.0, math.sin(yaw / 2)]


class PhysicsRun:
    """What :func:`walk` measured: ``samples`` (dict of arrays, the walk's columns in the
    plan's units plus the physics columns), ``summary`` (dict), ``plan``."""

    def __init__(self, samples, units, summary, plan):
        self.samples = samples
        self.units = units
        self.summary = summary
        self.plan = plan


def walk(robot, plan, *, dt=0.001, settle=1.0, torque_limit=None, progress=None):
    """Run ``plan`` on ``robot`` in MuJoCo; returns a :class:`PhysicsRun`.

    robot: something with ``to_mjcf()``, MJCF text, or a path to an MJCF file (the
    export of ``hexabot export --robot --format mjcf``; ``hexabot.Robot`` has ``to_mjcf``).
    plan: a :class:`Plan` (or any object with ``samples`` and ``summary``), or the dict
    that ``hexabot.Robot.walk`` returns (lengths in m, as its ``units`` say). dt: MuJoCo's time step, s (≤ 1 ms).
    settle: s on the floor before the plan starts. torque_limit: N·m, replaces every
    servo's force range (to test weak servos). progress: called with the fraction done.
    """
    import mujoco

    if isinstance(plan, dict):  # what hexabot.Robot.walk returns: SI, units by column
        units = plan.get("units", {})
        summary = dict(plan.get("summary", {}))
        summary.setdefault("length_unit", units.get("body_x", "m"))
        plan = Plan(plan["samples"], summary, units)
    if not 0 < dt <= 0.001:
        raise ValueError(f"dt = {dt} s: the physics steps at 1 ms or finer (0 < dt ≤ 0.001 s)")
    model = mujoco.MjModel.from_xml_string(_mjcf_of(robot))
    model.opt.timestep = dt
    if torque_limit is not None:
        if not torque_limit > 0:
            raise ValueError(f"torque_limit = {torque_limit} N·m must be positive")
        model.actuator_forcerange[:] = [-torque_limit, torque_limit]
    data = mujoco.MjData(model)
    s = plan.samples
    unit = getattr(plan, "length_unit", None) or plan.summary.get("length_unit", "mm")
    scale = LENGTH_SCALE[unit]
    t_plan = np.asarray(s["t"], dtype=float)
    q_plan = np.stack([s[f"{leg}_q{k}"] for leg in LEGS for k in (1, 2, 3)], axis=1)

    # model addresses
    joint_ids = [model.joint(f"{leg}_{j}").id for leg in LEGS for j in JOINTS]
    qadr = np.array([model.jnt_qposadr[j] for j in joint_ids])
    vadr = np.array([model.jnt_dofadr[j] for j in joint_ids])
    act = np.array([model.actuator(f"{leg}_{j}_servo").id for leg in LEGS for j in JOINTS])
    limit = model.actuator_forcerange[act, 1].copy()
    floor = model.geom("floor").id
    body_geom = model.geom("body").id
    feet = np.array([model.geom(f"{leg}_foot").id for leg in LEGS])
    radius = model.geom_size[feet, 0].copy()
    key = model.key("standing").id

    # 1. standing keyframe, the plan's first pose, released DROP_M above
    mujoco.mj_resetDataKeyframe(model, data, key)
    lift = float(model.key_qpos[key][2]) - float(s["body_z"][0]) * scale  # the foot radius
    data.qpos[0] = float(s["body_x"][0]) * scale
    data.qpos[1] = float(s["body_y"][0]) * scale
    data.qpos[2] = float(model.key_qpos[key][2]) + DROP_M
    data.qpos[3:7] = _quat_of_yaw(float(s["body_yaw"][0]))
    data.qpos[qadr] = q_plan[0]
    data.ctrl[act] = q_plan[0]
    mujoco.mj_forward(model, data)
    n_settle = int(round(settle / dt))
    for _ in range(n_settle):
        mujoco.mj_step(model, data)

    # 2. the plan at its rate, the servos' references interpolated between samples
    n = len(t_plan)
    out = {k: np.zeros(n) for k in ("t", "body_x", "body_y", "body_z", "body_roll", "body_pitch", "body_yaw")}
    q_out = np.zeros((n, 18))
    qd_out = np.zeros((n, 18))
    tau_out = np.zeros((n, 18))
    sat_out = np.zeros((n, 18), dtype=bool)
    foot_out = np.zeros((n, 6, 3))
    contact_out = np.zeros((n, 6), dtype=bool)
    body_contact = np.zeros(n, dtype=bool)
    t0 = t_plan[0]
    wall = time.perf_counter()
    cpu = time.process_time()
    steps = 0

    qpos_log = np.zeros((n, model.nq))
    qvel_log = np.zeros((n, model.nv))
    force_log = np.zeros((n, model.nu))
    feet_log = np.zeros((n, 6, 3))
    xmat_log = np.zeros((n, 9))
    feet_list = feet.tolist()

    def record(i):
        # copies only; converted after the run
        qpos_log[i] = data.qpos
        qvel_log[i] = data.qvel
        force_log[i] = data.actuator_force
        feet_log[i] = data.geom_xpos[feet]
        xmat_log[i] = data.xmat[1]
        # MuJoCo's active contacts: every pair has the floor in it (the MJCF's only pairs)
        touching = set(data.contact.geom[: data.ncon].ravel().tolist())
        body_contact[i] = body_geom in touching
        contact_out[i] = [f in touching for f in feet_list]

    # every step's servo references, the plan's angles interpolated linearly between its
    # samples (computed once: the loop below only copies a row and steps)
    sample_step = np.rint((t_plan - t0) / dt).astype(int)
    t_step = t0 + dt * np.arange(1, sample_step[-1] + 1)
    ctrl = np.tile(data.ctrl, (len(t_step), 1))
    for c in range(18):
        ctrl[:, act[c]] = np.interp(t_step, t_plan, q_plan[:, c])
    record(0)
    for i in range(1, n):
        for k in range(sample_step[i - 1], sample_step[i]):
            data.ctrl[:] = ctrl[k]
            mujoco.mj_step(model, data)
        steps = max(steps, int(sample_step[i]))
        record(i)
        if progress is not None and i % max(1, n // 100) == 0:
            progress(i / (n - 1))
    wall = time.perf_counter() - wall
    cpu = time.process_time() - cpu
    out["t"][:] = t_plan
    out["body_x"][:], out["body_y"][:] = qpos_log[:, 0] / scale, qpos_log[:, 1] / scale
    out["body_z"][:] = (qpos_log[:, 2] - lift) / scale
    r = xmat_log.reshape(n, 3, 3)
    out["body_roll"][:] = np.arctan2(r[:, 2, 1], r[:, 2, 2])
    out["body_pitch"][:] = np.arctan2(-r[:, 2, 0], np.hypot(r[:, 0, 0], r[:, 1, 0]))
    out["body_yaw"][:] = np.arctan2(r[:, 1, 0], r[:, 0, 0])
    q_out[:] = qpos_log[:, qadr]
    qd_out[:] = qvel_log[:, vadr]
    tau_out[:] = force_log[:, act]
    sat_out[:] = np.abs(tau_out) >= SATURATION_FRACTION * limit
    foot_out[:] = feet_log
    foot_out[:, :, 2] -= lift
    simulated = steps * dt

    samples, units = _samples(plan, unit, out, q_out, qd_out, foot_out / scale, contact_out, tau_out, sat_out)
    summary = _summary(plan, unit, samples, q_out, qd_out, tau_out, sat_out, contact_out, body_contact, limit, dt)
    summary["simulation"] = {
        "dt": dt,
        "settle": settle,
        "steps": int(steps),
        "simulated_time": float(simulated),
        "wall_time": wall,
        "real_time_factor": float(simulated / wall) if wall > 0 else None,
        "cpu_time": cpu,
        "real_time_factor_cpu": float(simulated / cpu) if cpu > 0 else None,
        "mujoco_version": mujoco.__version__,
        "foot_radius": float(radius.max()) / scale,
        "torque_limit": float(limit.max()),
    }
    return PhysicsRun(samples, units, summary, plan)


def _samples(plan, unit, out, q, qd, feet, contact, tau, sat):
    """The walk's columns from physics, then the physics columns, in the plan's units."""
    s, units = {}, {}
    add = lambda name, values, u: (s.__setitem__(name, np.asarray(values)), units.__setitem__(name, u))
    add("t", out["t"], "s")
    for k in ("body_x", "body_y", "body_z"):
        add(k, out[k], unit)
    for k in ("body_roll", "body_pitch", "body_yaw"):
        add(k, out[k], "rad")
    for i, leg in enumerate(LEGS):
        for k in range(3):
            add(f"{leg}_q{k + 1}", q[:, 3 * i + k], "rad")
    for i, leg in enumerate(LEGS):
        for k in range(3):
            add(f"{leg}_qd{k + 1}", qd[:, 3 * i + k], "rad/s")
    for i, leg in enumerate(LEGS):
        for a, axis in enumerate("xyz"):
            add(f"{leg}_foot_{axis}", feet[:, i, a], unit)
    for i, leg in enumerate(LEGS):
        add(f"{leg}_contact", contact[:, i].astype(int), "")
    # the walk's remaining columns, from the plan (they are the plan's, not measured)
    for k in ("com_x", "com_y", "support_vertices", "margin"):
        if k in plan.samples:
            values = np.asarray(plan.samples[k])
            if k == "support_vertices":
                values = np.rint(values).astype(int)
            add(k, values, getattr(plan, "units", {}).get(k, unit if k != "support_vertices" else ""))
    # physics columns
    for k in ("body_x", "body_y", "body_z", "body_roll", "body_pitch", "body_yaw"):
        add(f"plan_{k}", plan.samples[k], unit if k[-1] in "xyz" and len(k) == 6 else "rad")
    for i, leg in enumerate(LEGS):
        add(f"plan_{leg}_contact", (np.asarray(plan.samples[f"{leg}_contact"]) > 0.5).astype(int), "")
    for i, leg in enumerate(LEGS):
        for k in range(3):
            add(f"{leg}_tau{k + 1}", tau[:, 3 * i + k], "N·m")
    for i, leg in enumerate(LEGS):
        for k in range(3):
            add(f"{leg}_sat{k + 1}", sat[:, 3 * i + k].astype(int), "")
    return s, units


def _stats(x):
    x = np.asarray(x, dtype=float)
    if x.size == 0:
        return {"max": 0.0, "rms": 0.0}
    return {"max": float(np.max(np.abs(x))), "rms": float(np.sqrt(np.mean(x * x)))}


def _summary(plan, unit, s, q, qd, tau, sat, contact, body_contact, limit, dt):
    p = plan.samples
    t = s["t"]
    step = float(np.median(np.diff(t))) if len(t) > 1 else 0.0
    planned = np.stack([p[f"{leg}_contact"] > 0.5 for leg in LEGS], axis=1)
    dx, dy = s["body_x"][-1] - s["body_x"][0], s["body_y"][-1] - s["body_y"][0]
    pdx, pdy = p["body_x"][-1] - p["body_x"][0], p["body_y"][-1] - p["body_y"][0]
    distance, planned_distance = math.hypot(dx, dy), math.hypot(pdx, pdy)
    heading = float(np.unwrap(s["body_yaw"])[-1] - s["body_yaw"][0])
    planned_heading = float(np.unwrap(p["body_yaw"])[-1] - p["body_yaw"][0])
    height_error = s["body_z"] - p["body_z"]
    # slip: each foot's horizontal travel in the world while planned in stance and touching,
    # measured from where it stood at the start of that stance
    slip = {}
    all_slip = []
    for i, leg in enumerate(LEGS):
        fx, fy = s[f"{leg}_foot_x"], s[f"{leg}_foot_y"]
        values = []
        anchor = None
        for k in range(len(t)):
            if planned[k, i] and contact[k, i]:
                if anchor is None:
                    anchor = (fx[k], fy[k])
                values.append(math.hypot(fx[k] - anchor[0], fy[k] - anchor[1]))
            else:
                anchor = None
        slip[leg] = _stats(values)
        all_slip += values
    torque = {}
    for i, leg in enumerate(LEGS):
        for k, j in enumerate(JOINTS):
            c = 3 * i + k
            torque[f"{leg}_{j}"] = {
                **_stats(tau[:, c]),
                "limit": float(limit[c]),
                "time_saturated": float(np.sum(sat[:, c]) * step),
            }
    saturated = sorted(name for name, v in torque.items() if v["time_saturated"] > 0)
    sizing = {}
    for k, j in enumerate(JOINTS):
        cols = [3 * i + k for i in range(6)]
        sizing[j] = {
            "peak_torque": float(np.max(np.abs(tau[:, cols]))),
            "rms_torque": float(np.sqrt(np.mean(tau[:, cols] ** 2))),
            "peak_speed": float(np.max(np.abs(qd[:, cols]))),
        }
    touches = np.nonzero(body_contact)[0]
    mismatch = {
        leg: {
            "planned_down_not_touching": float(np.sum(planned[:, i] & ~contact[:, i]) * step),
            "touching_planned_up": float(np.sum(~planned[:, i] & contact[:, i]) * step),
        }
        for i, leg in enumerate(LEGS)
    }
    return {
        "length_unit": unit,
        "angle_unit": "rad",
        "time_unit": "s",
        "torque_unit": "N·m",
        "speed_unit": "rad/s",
        "duration": float(t[-1] - t[0]),
        "samples": int(len(t)),
        "distance": {"physics": distance, "plan": planned_distance,
                     "ratio": distance / planned_distance if planned_distance > 0 else None},
        "displacement": {"physics": [dx, dy], "plan": [pdx, pdy]},
        "heading": {"physics": heading, "plan": planned_heading, "error": heading - planned_heading},
        "body_height": {"mean": float(np.mean(s["body_z"])), "min": float(np.min(s["body_z"])),
                        "plan": float(np.mean(p["body_z"])), "error": _stats(height_error)},
        "roll": _stats(s["body_roll"]),
        "pitch": _stats(s["body_pitch"]),
        "slip": {"per_foot": slip, "all": _stats(all_slip)},
        "torque": torque,
        "saturated_joints": saturated,
        "sizing": sizing,
        "tipped": bool(max(_stats(s["body_roll"])["max"], _stats(s["body_pitch"])["max"]) > TIP_ANGLE
                       or touches.size),
        "tip_angle": TIP_ANGLE,
        "fell": bool(touches.size),
        "first_body_contact": float(t[touches[0]]) if touches.size else None,
        "contact_mismatch": mismatch,
    }


def write_run(run, directory):
    """samples.csv (the walk's format plus physics columns), summary.json and, when
    matplotlib is installed, PNG + SVG plots into ``directory`` (each file written whole
    to a temporary name, then renamed)."""
    os.makedirs(directory, exist_ok=True)
    names = list(run.samples)
    header = [f"{n} [{run.units[n]}]" if run.units[n] else n for n in names]
    cols = [run.samples[n] for n in names]
    lines = [",".join(header)]
    text = [c.astype(str) if np.issubdtype(c.dtype, np.integer) else np.char.mod("%.9g", c) for c in cols]
    for k in range(len(cols[0])):
        lines.append(",".join(c[k] for c in text))
    _atomic(os.path.join(directory, "samples.csv"), "\n".join(lines) + "\n")
    files = ["samples.csv", "summary.json"]
    files += _plots(run, directory)
    run.summary["files"] = files
    _atomic(os.path.join(directory, "summary.json"), json.dumps(run.summary, indent=2, sort_keys=True) + "\n")
    return files


def _atomic(path, text):
    tmp = f"{path}.{os.getpid()}.tmp"
    with open(tmp, "w") as f:
        f.write(text)
    os.replace(tmp, path)


def _plots(run, directory):
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        return []
    s, u = run.samples, run.summary["length_unit"]
    t = s["t"]
    made = []

    def save(fig, name):
        for ext in ("png", "svg"):
            path = os.path.join(directory, f"{name}.{ext}")
            fig.savefig(f"{path}.tmp.{ext}", dpi=120)
            os.replace(f"{path}.tmp.{ext}", path)
            made.append(f"{name}.{ext}")
        plt.close(fig)

    fig, ax = plt.subplots(figsize=(7, 4))
    ax.plot(s["plan_body_x"], s["plan_body_y"], "--", label="plan")
    ax.plot(s["body_x"], s["body_y"], label="MuJoCo")
    ax.set(xlabel=f"x [{u}]", ylabel=f"y [{u}]", title="Body path in the world: plan against physics")
    ax.axis("equal")
    ax.legend()
    save(fig, "body_path")
    fig, axes = plt.subplots(2, 1, figsize=(7, 5), sharex=True)
    axes[0].plot(t, s["plan_body_z"], "--", label="plan")
    axes[0].plot(t, s["body_z"], label="MuJoCo")
    axes[0].set(ylabel=f"height [{u}]", title="Body height, roll and pitch: plan against physics")
    axes[0].legend()
    axes[1].plot(t, np.degrees(s["body_roll"]), label="roll")
    axes[1].plot(t, np.degrees(s["body_pitch"]), label="pitch")
    axes[1].set(xlabel="t [s]", ylabel="angle [deg]")
    axes[1].legend()
    save(fig, "body_height_attitude")
    fig, axes = plt.subplots(3, 1, figsize=(7, 7), sharex=True)
    for k, j in enumerate(JOINTS):
        for leg in LEGS:
            axes[k].plot(t, s[f"{leg}_tau{k + 1}"], label=leg, lw=0.8)
        lim = run.summary["simulation"]["torque_limit"]
        axes[k].axhline(lim, color="k", ls=":", lw=0.8)
        axes[k].axhline(-lim, color="k", ls=":", lw=0.8)
        axes[k].set(ylabel=f"{j} τ [N·m]")
    axes[0].set_title("Servo torques in MuJoCo (dotted: the servo limit)")
    axes[0].legend(ncol=6, fontsize=7)
    axes[-1].set(xlabel="t [s]")
    save(fig, "torques")
    return made


def plan_torques(plan, hexabot="hexabot", robot=None, every=10):
    """hexabot's own torques for the plan: at every ``every``-th sample, ``hexabot robot fk
    --stance`` (each leg's RNEA at the planned q, q̇, q̈ less its stance foot's share of
    the weight through Jᵀ; `hexapod::statics`). q̈ from central differences of the plan's
    q̇. Samples with fewer than three stance feet are skipped. Returns (times s, torques
    N·m of shape (m, 18) in leg order lf…rr, q1 q2 q3 each)."""
    import subprocess

    s = plan.samples
    t = np.asarray(s["t"], dtype=float)
    qd = np.stack([s[f"{leg}_qd{k}"] for leg in LEGS for k in (1, 2, 3)], axis=1)
    qdd = np.gradient(qd, t, axis=0)
    robot_arg = [robot] if robot else []
    times, torques = [], []
    fmt = lambda v: ",".join(repr(float(x)) for x in v)
    for i in range(0, len(t), every):
        stance = [leg for leg in LEGS if s[f"{leg}_contact"][i] > 0.5]
        if len(stance) < 3:
            continue
        q = [s[f"{leg}_q{k}"][i] for leg in LEGS for k in (1, 2, 3)]
        args = [hexabot, "robot", "fk", *robot_arg, "--json", "--q", fmt(q), "--qd", fmt(qd[i]), "--qdd", fmt(qdd[i]),
                "--base", fmt([s["body_x"][i], s["body_y"][i], s["body_z"][i]]),
                "--rpy", fmt([s["body_roll"][i], s["body_pitch"][i], s["body_yaw"][i]]), "--stance", ",".join(stance)]
        out = json.loads(subprocess.run(args, check=True, capture_output=True, text=True).stdout)
        times.append(t[i])
        torques.append([v for leg in LEGS for v in out["torque"][leg]])
    return np.array(times), np.array(torques)


def compare_sizing(run, torques):
    """Per joint type, the plan's peak and RMS torque (hexabot's, :func:`plan_torques`)
    against the physics' (``run.summary['sizing']``), and their ratio physics / plan."""
    out = {}
    for k, j in enumerate(JOINTS):
        cols = [3 * i + k for i in range(6)]
        plan_peak = float(np.max(np.abs(torques[:, cols])))
        plan_rms = float(np.sqrt(np.mean(torques[:, cols] ** 2)))
        phys = run.summary["sizing"][j]
        out[j] = {
            "plan_peak_torque": plan_peak,
            "plan_rms_torque": plan_rms,
            "physics_peak_torque": phys["peak_torque"],
            "physics_rms_torque": phys["rms_torque"],
            "peak_ratio": phys["peak_torque"] / plan_peak if plan_peak > 0 else None,
            "rms_ratio": phys["rms_torque"] / plan_rms if plan_rms > 0 else None,
        }
    return out
