#!/usr/bin/env python3
"""Load hexabot's export of the six-legged robot in MuJoCo, Pinocchio and check_urdf, and
compare with hexabot itself.

MuJoCo reads the MJCF (`hexabot export --robot --format mjcf`), Pinocchio the URDF with a
free-flyer root (`--format urdf`): both must see a floating base and 18 joints (nv = 6 +
18), 18 servos (MuJoCo), the robot file's total mass, and, at random joint angles inside
the limits and a random body pose, the same origin and axes of every frame of every leg
(MuJoCo sites and body frames, Pinocchio's link frames) and the same centre of mass as
`hexabot robot fk --json`. urdfdom's `check_urdf` (Debian's liburdfdom-tools) must parse
the URDF. The standing keyframe must put every foot sphere on the floor.

Needs `pip install mujoco pin numpy`; scripts/test.sh runs it.
usage: scripts/check_robot_export.py [path/to/hexabot] [--robot FILE]
   (default: $HEXABOT_BIN, else target/release/hexabot, else target/debug/hexabot)
"""
import json
import os
import shutil
import subprocess
import sys
import tempfile

import mujoco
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
ROBOT = []
if "--robot" in sys.argv:
    ROBOT = [sys.argv[sys.argv.index("--robot") + 1]]
TRIALS = 20
LEGS = ["lf", "lm", "lr", "rf", "rm", "rr"]
# The bound; both sides compose a handful of rotations of ~0.5 m chains in
# float64 (~1e-15 m), the files print 17 significant digits.
TOL_M = 1e-9
TOL_ROT = 1e-9  # rotation entries, dimensionless
TOL_KG = 1e-12  # a sum of 19 masses of ~0.1 kg


def run(*args):
    out = subprocess.run([HEXABOT, *args], check=True, capture_output=True, text=True).stdout
    return json.loads(out)


def csv(v):
    return ",".join(repr(float(x)) for x in v)


def export(fmt, path):
    subprocess.run([HEXABOT, "export", "--robot", *ROBOT, "--format", fmt, "--out", path], check=True)


tmp = tempfile.mkdtemp()
xml, urdf = os.path.join(tmp, "robot.xml"), os.path.join(tmp, "robot.urdf")
export("mjcf", xml)
export("urdf", urdf)

# check_urdf (urdfdom): the URDF parses as one tree
check_urdf = shutil.which("check_urdf")
if check_urdf is None:
    sys.exit("check_urdf not found: install Debian's liburdfdom-tools (scripts/test.sh does)")
out = subprocess.run([check_urdf, urdf], capture_output=True, text=True)
if out.returncode != 0 or "Successfully Parsed XML" not in out.stdout:
    sys.exit(f"check_urdf refused the URDF:\n{out.stdout}{out.stderr}")
print("check_urdf: parsed, root link:", [l for l in out.stdout.splitlines() if "root Link" in l])

mj = mujoco.MjModel.from_xml_path(xml)
md = mujoco.MjData(mj)
pm = pin.buildModelFromUrdf(urdf, pin.JointModelFreeFlyer())
pd = pm.createData()
assert (mj.nv, mj.nu) == (24, 18), (mj.nv, mj.nu)
assert pm.nv == 24, pm.nv
standing = run("robot", "fk", *ROBOT, "--json")
total = standing["mass"]
assert abs(mj.body_subtreemass[0] - total) < TOL_KG, (mj.body_subtreemass[0], total)
assert abs(pin.computeTotalMass(pm) - total) < TOL_KG, pin.computeTotalMass(pm)

# the standing keyframe: every foot sphere touches the floor (its centre one radius up)
mujoco.mj_resetDataKeyframe(mj, md, mj.key("standing").id)
mujoco.mj_forward(mj, md)
for leg in LEGS:
    g = mj.geom(leg + "_foot").id
    assert abs(md.geom_xpos[g][2] - mj.geom_size[g][0]) < TOL_M, (leg, md.geom_xpos[g])

rng = np.random.default_rng(15)
limits = np.array([[mj.jnt_range[mj.joint(f"{l}_{j}").id] for j in ("coxa", "femur", "tibia")] for l in LEGS])
worst = {"mujoco_pos": 0.0, "mujoco_rot": 0.0, "pin_pos": 0.0, "pin_rot": 0.0, "mujoco_com": 0.0, "pin_com": 0.0}
for trial in range(TRIALS):
    q = rng.uniform(limits[..., 0], limits[..., 1]).reshape(18)
    base = rng.uniform(-1.0, 1.0, 3)  # m
    rpy = rng.uniform(-np.pi, np.pi, 3)
    fk = run("robot", "fk", *ROBOT, "--q", csv(q), "--base", csv(base * 1e3), "--rpy", csv(rpy), "--json")
    assert fk["length_unit"] == "mm"
    rot = pin.rpy.rpyToMatrix(*rpy)  # R = Rz(yaw)·Ry(pitch)·Rx(roll), as hexabot
    quat = pin.Quaternion(rot)
    # MuJoCo: freejoint qpos = (x, y, z, qw, qx, qy, qz), then the 18 hinges in file order
    md.qpos[:3] = base
    md.qpos[3:7] = [quat.w, quat.x, quat.y, quat.z]
    for i, leg in enumerate(LEGS):
        for k, j in enumerate(("coxa", "femur", "tibia")):
            md.qpos[mj.jnt_qposadr[mj.joint(f"{leg}_{j}").id]] = q[3 * i + k]
    mujoco.mj_forward(mj, md)
    # Pinocchio: free flyer (x, y, z, qx, qy, qz, qw), then each joint at its idx_q
    pq = pin.neutral(pm)
    pq[:3] = base
    pq[3:7] = [quat.x, quat.y, quat.z, quat.w]
    for i, leg in enumerate(LEGS):
        for k, j in enumerate(("coxa", "femur", "tibia")):
            pq[pm.joints[pm.getJointId(f"{leg}_{j}_joint")].idx_q] = q[3 * i + k]
    pin.framesForwardKinematics(pm, pd, pq)
    for leg in LEGS:
        for frame in fk["legs"][leg]:
            name = f"{leg}_{frame['name']}"
            want_p = np.array(frame["origin"]) * 1e-3
            want_r = np.array(frame["rotation"])
            site = mj.site(name + "_origin").id
            body = mj.body(name).id
            worst["mujoco_pos"] = max(worst["mujoco_pos"], np.abs(md.site_xpos[site] - want_p).max())
            worst["mujoco_rot"] = max(worst["mujoco_rot"], np.abs(md.xmat[body].reshape(3, 3) - want_r).max())
            placement = pd.oMf[pm.getFrameId(name)]
            worst["pin_pos"] = max(worst["pin_pos"], np.abs(placement.translation - want_p).max())
            worst["pin_rot"] = max(worst["pin_rot"], np.abs(placement.rotation - want_r).max())
    com = np.array(fk["com_in_world"]) * 1e-3
    worst["mujoco_com"] = max(worst["mujoco_com"], np.abs(md.subtree_com[0] - com).max())
    worst["pin_com"] = max(worst["pin_com"], np.abs(pin.centerOfMass(pm, pd, pq) - com).max())

print(
    f"robot export: MuJoCo nv = {mj.nv}, nu = {mj.nu}; Pinocchio nv = {pm.nv}; mass {total} kg; "
    f"{TRIALS} random states, 6 legs × {len(fk['legs']['lf'])} frames; worst differences from hexabot:"
)
for key, value in worst.items():
    print(f"  {key}: {value:.2e}")
tol = {"mujoco_pos": TOL_M, "pin_pos": TOL_M, "mujoco_com": TOL_M, "pin_com": TOL_M, "mujoco_rot": TOL_ROT, "pin_rot": TOL_ROT}
bad = [k for k, v in worst.items() if not v < tol[k]]
if bad:
    sys.exit(f"FAIL: {bad} exceed their tolerances")
print("OK")
