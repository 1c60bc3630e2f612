#!/usr/bin/env python3
"""Load hexabot's MJCF export in MuJoCo and compare with hexabot itself.

Checks, at random states of the leg: frame origins (MuJoCo sites vs `hexabot fk`), the
mass matrix (mj_fullM vs `hexabot dynamics`), the bias forces at zero and non-zero speed
(qfrc_bias vs gravity + Coriolis), and forward dynamics under the exported position
servos (MuJoCo's qacc with actuator forces vs `hexabot dynamics --tau` with the same
torque). Needs `pip install mujoco numpy`; scripts/test.sh runs it.

usage: scripts/check_mjcf.py [path/to/hexabot] [--leg FILE]
   (default: $HEXABOT_BIN, else target/release/hexabot, else target/debug/hexabot)
"""
import json
import os
import subprocess
import sys
import tempfile

import mujoco
import numpy as np

def hexabot_binary():
    """The binary under test: the first argument, else $HEXABOT_BIN, else target/release, else target/debug."""
    if len(sys.argv) > 1 and not sys.argv[1].startswith("--"):
        return sys.argv[1]
    if os.environ.get("HEXABOT_BIN"):
        return os.environ["HEXABOT_BIN"]
    for path in ("target/release/hexabot", "target/debug/hexabot"):
        if os.path.exists(path):
            return path
    sys.exit("no hexabot binary: set HEXABOT_BIN or run `cargo build -p hexabot-cli`")


HEXABOT = hexabot_binary()
LEG = []
if "--leg" in sys.argv:
    LEG = ["--leg", sys.argv[sys.argv.index("--leg") + 1]]
TOL_POS_M = 1e-12  # both are products of a few rotations of ~0.3 m
TOL_REL = 1e-9  # two exact algorithms, float64 rounding


def run(*args):
    out = subprocess.run([HEXABOT, *args, *LEG], check=True, capture_output=True, text=True).stdout
    return json.loads(out)


def csv(v):
    return ",".join(repr(float(x)) for x in v)


with tempfile.NamedTemporaryFile(suffix=".xml") as f:
    subprocess.run([HEXABOT, "export", "--format", "mjcf", "--out", f.name, *LEG], check=True)
    model = mujoco.MjModel.from_xml_path(f.name)
data = mujoco.MjData(model)
rng = np.random.default_rng(5)
worst = {"fk": 0.0, "M": 0.0, "bias": 0.0, "qacc": 0.0}
for trial in range(20):
    q = rng.uniform(-np.pi, np.pi, model.nq)
    for j in range(model.njnt):
        if model.jnt_limited[j]:
            lo, hi = model.jnt_range[j]
            q[model.jnt_qposadr[j]] = rng.uniform(lo, hi)
    qd = rng.uniform(-3, 3, model.nv)
    data.qpos[:] = q
    data.qvel[:] = qd
    data.ctrl[:] = q + rng.uniform(-0.3, 0.3, model.nu)
    mujoco.mj_forward(model, data)
    fk = run("fk", "--q", csv(q), "--json")
    scale = 1e-3 if fk["length_unit"] == "mm" else 1.0
    for frame in fk["frames"]:
        site = model.site(frame["name"] + "_origin").id
        err = np.abs(np.array(frame["origin"]) * scale - data.site_xpos[site]).max()
        worst["fk"] = max(worst["fk"], err)
    m = np.zeros((model.nv, model.nv))
    try:
        mujoco.mj_fullM(model, data, m)  # MuJoCo ≥ 4
    except TypeError:
        mujoco.mj_fullM(model, m, data.qM)  # MuJoCo 2.x–3.x
    # MuJoCo's actuator force for the position servo: kp(ctrl − q) − kv q̇, clamped
    tau = data.actuator_force.copy()
    # … which must be hexabot's PositionServo law with the exported numbers
    # (MuJoCo clamps ctrl to ctrlrange, which the export sets to the joint limits)
    ctrl = data.ctrl.copy()
    for a in range(model.nu):
        if model.actuator_ctrllimited[a]:
            ctrl[a] = np.clip(ctrl[a], *model.actuator_ctrlrange[a])
    law = np.clip(8.0 * (ctrl - q) - 0.15 * qd, -1.5, 1.5)
    worst["servo"] = max(worst.get("servo", 0.0), np.abs(law - tau).max())
    dyn = run("dynamics", "--q", csv(q), "--qd", csv(qd), "--tau", csv(tau), "--json")
    hm = np.array(dyn["mass_matrix"])
    worst["M"] = max(worst["M"], np.abs(hm - m).max() / np.abs(m).max())
    bias = np.array(dyn["gravity"]) + np.array(dyn["coriolis"])
    worst["bias"] = max(worst["bias"], np.abs(bias - data.qfrc_bias).max() / (1e-3 + np.abs(bias).max()))
    worst["qacc"] = max(worst["qacc"], np.abs(np.array(dyn["qdd"]) - data.qacc).max() / (1.0 + np.abs(data.qacc).max()))
print("MuJoCo", mujoco.__version__, "loaded the export unmodified:", model.nbody - 1, "bodies,", model.nv, "dofs,", model.nu, "servos")
print("largest differences over 20 random states:")
print(f"  frame origins      {worst['fk']:.2e} m")
print(f"  mass matrix        {worst['M']:.2e} (relative)")
print(f"  bias g + C·q̇       {worst['bias']:.2e} (relative)")
print(f"  q̈ under servos     {worst['qacc']:.2e} (relative)")
print(f"  servo torque law   {worst['servo']:.2e} N·m (kp = 8, kv = 0.15, |τ| ≤ 1.5)")
ok = worst["servo"] < 1e-12 and worst["fk"] < TOL_POS_M and worst["M"] < TOL_REL and worst["bias"] < TOL_REL and worst["qacc"] < TOL_REL
print("OK" if ok else "MISMATCH")
sys.exit(0 if ok else 1)
