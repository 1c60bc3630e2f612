#!/usr/bin/env python3
"""Load hexabot's URDF export in Pinocchio and compare with hexabot itself.

Checks, at random states of the leg: the pose of every frame (Pinocchio's body frames vs
`hexabot fk`'s transforms), the foot's position Jacobian (Pinocchio's frame Jacobian in
the base-aligned frame vs `hexabot jacobian`), the mass matrix (Pinocchio's CRBA vs
`hexabot dynamics`), the bias forces at zero and non-zero speed (Pinocchio's RNEA with
q̈ = 0 and its generalized gravity vs hexabot's gravity + Coriolis) and forward dynamics
(Pinocchio's ABA vs `hexabot dynamics --tau`). Pinocchio reads only the URDF: the two
sides share no code and no numbers but the exported file.

Needs `pip install pin numpy` (Pinocchio's PyPI name is `pin`); scripts/test.sh runs it.
usage: scripts/check_urdf.py [path/to/hexabot] [--leg FILE]
   (default: $HEXABOT_BIN, else target/release/hexabot, else target/debug/hexabot)
"""
import json
import os
import subprocess
import sys
import tempfile

import numpy as np
import pinocchio as pin


def hexabot_binary():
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
TRIALS = 20
# Both sides compose a few rotations of links of ~0.3 m in float64: rounding is ~1e-16 m
# per operation; the URDF prints every number with 17 significant digits (round trip).
TOL_POS_M = 1e-12
TOL_ROT = 1e-12  # rotation entries, dimensionless
# Two exact rigid-body algorithms in float64 (CRBA, RNEA, ABA on both sides): relative
# differences of ~1e-15 expected; 1e-9 leaves room for the URDF's decimal inertias.
TOL_REL = 1e-9


def run(*args):
    out = subprocess.run([HEXABOT, *args, *LEG], check=True, capture_output=True, text=True).stdout
    return json.loads(out)


def csv(v):
    return ",".join(repr(float(x)) for x in v)


with tempfile.NamedTemporaryFile(suffix=".urdf") as f:
    subprocess.run([HEXABOT, "export", "--format", "urdf", "--out", f.name, *LEG], check=True)
    model = pin.buildModelFromUrdf(f.name)
data = model.createData()
model.gravity.linear = np.array([0.0, 0.0, -9.81])  # the export's comment: base frame, m/s²
rng = np.random.default_rng(7)
worst = {"pose_pos": 0.0, "pose_rot": 0.0, "jac": 0.0, "M": 0.0, "g": 0.0, "bias": 0.0, "qdd": 0.0}
frames_seen = set()
for trial in range(TRIALS):
    # joint angles (hexabot's q) and Pinocchio's configuration: a continuous joint is
    # stored as (cos θ, sin θ), a revolute one with limits as θ
    theta = np.zeros(model.nv)
    q = pin.neutral(model)
    for joint in model.joints[1:]:
        lo, hi = model.lowerPositionLimit[joint.idx_q], model.upperPositionLimit[joint.idx_q]
        bounded = joint.nq == 1 and np.isfinite(lo) and np.isfinite(hi) and hi - lo < 2 * np.pi
        angle = rng.uniform(lo, hi) if bounded else rng.uniform(-np.pi, np.pi)
        theta[joint.idx_v] = angle
        q[joint.idx_q : joint.idx_q + joint.nq] = [np.cos(angle), np.sin(angle)] if joint.nq == 2 else [angle]
    qd = rng.uniform(-3, 3, model.nv)
    tau = rng.uniform(-0.5, 0.5, model.nv)
    pin.forwardKinematics(model, data, q)
    pin.updateFramePlacements(model, data)

    # every frame's pose, base frame, in hexabot's length unit converted to m
    fk = run("fk", "--q", csv(theta), "--json")
    scale = 1e-3 if fk["length_unit"] == "mm" else 1.0
    for frame in fk["frames"]:
        fid = model.getFrameId(frame["name"], pin.BODY)
        if fid >= model.nframes:
            sys.exit(f"frame {frame['name']} of `hexabot fk` is not a link of the URDF")
        frames_seen.add(frame["name"])
        t = np.array(frame["transform"])
        placement = data.oMf[fid]
        worst["pose_pos"] = max(worst["pose_pos"], np.abs(t[:3, 3] * scale - placement.translation).max())
        worst["pose_rot"] = max(worst["pose_rot"], np.abs(t[:3, :3] - placement.rotation).max())

    # the foot's position Jacobian, base-aligned (m/rad)
    jac = run("jacobian", "--q", csv(theta), "--json")
    foot = model.getFrameId("foot", pin.BODY)
    j6 = pin.computeFrameJacobian(model, data, q, foot, pin.LOCAL_WORLD_ALIGNED)
    jh = np.array(jac["jacobian"]) * (1e-3 if jac["length_unit"] == "mm" else 1.0)
    worst["jac"] = max(worst["jac"], np.abs(jh - j6[:3, :]).max() / np.abs(j6[:3, :]).max())

    dyn = run("dynamics", "--q", csv(theta), "--qd", csv(qd), "--tau", csv(tau), "--json")
    m = pin.crba(model, data, q)
    m = np.triu(m) + np.triu(m, 1).T  # crba fills the upper triangle
    hm = np.array(dyn["mass_matrix"])
    worst["M"] = max(worst["M"], np.abs(hm - m).max() / np.abs(m).max())
    g = pin.computeGeneralizedGravity(model, data, q)
    hg = np.array(dyn["gravity"])
    worst["g"] = max(worst["g"], np.abs(hg - g).max() / (1e-3 + np.abs(g).max()))
    bias = pin.rnea(model, data, q, qd, np.zeros(model.nv))
    hb = hg + np.array(dyn["coriolis"])
    worst["bias"] = max(worst["bias"], np.abs(hb - bias).max() / (1e-3 + np.abs(bias).max()))
    qdd = pin.aba(model, data, q, qd, tau)
    worst["qdd"] = max(worst["qdd"], np.abs(np.array(dyn["qdd"]) - qdd).max() / (1.0 + np.abs(qdd).max()))

print(f"Pinocchio {pin.__version__} loaded the URDF export unmodified: {model.nv} dofs, frames {sorted(frames_seen)}")
print(f"largest differences over {TRIALS} random states:")
print(f"  frame positions    {worst['pose_pos']:.2e} m")
print(f"  frame rotations    {worst['pose_rot']:.2e}")
print(f"  foot Jacobian      {worst['jac']:.2e} (relative)")
print(f"  mass matrix        {worst['M']:.2e} (relative)")
print(f"  gravity g(q)       {worst['g']:.2e} (relative)")
print(f"  bias g + C·q̇       {worst['bias']:.2e} (relative)")
print(f"  q̈ = ABA(τ)         {worst['qdd']:.2e} (relative)")
ok = (
    worst["pose_pos"] < TOL_POS_M
    and worst["pose_rot"] < TOL_ROT
    and worst["jac"] < TOL_REL
    and worst["M"] < TOL_REL
    and worst["g"] < TOL_REL
    and worst["bias"] < TOL_REL
    and worst["qdd"] < TOL_REL
    and len(frames_seen) == 4
)
print("OK" if ok else "MISMATCH")
sys.exit(0 if ok else 1)
