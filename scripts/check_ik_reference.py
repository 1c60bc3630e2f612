#!/usr/bin/env python3
"""Check `simulate --scenario ellipse-step-servo` (reference = "ik") from outside hexabot.

1. The joint reference: the ellipse x_d(t) = c + a cos(2πt/T) x + b sin(2πt/T) z is
   written here from the scenario's numbers (start foot by the report's FK of
   q0 = (30°, 20°, −110°), c = start − a·x), and inverted with the report's leg by the law
   of cosines in plain Python, on the start's branch (hip toward the foot, sin q3 < 0).
   hexabot's q_ref is q_dyn + e_q from samples.csv (e_q = q_ref − q); they must agree.
2. The servo run: with MuJoCo installed, the leg is hexabot's MJCF export loaded
   unmodified, driven by its position actuators with ctrl = this script's q_ref (linearly
   interpolated at the half step, as hexabot does) and integrated by RK4 at 1 ms with
   MuJoCo's q̈ (mj_forward); q, τ and the foot's distance from the ellipse are compared
   with hexabot's q_dyn*, tau* and foot_error columns.

Needs numpy (and mujoco for part 2: `pip install mujoco numpy`); scripts/test.sh runs it.
usage: scripts/check_ik_reference.py [path/to/hexabot]   (default: $HEXABOT_BIN, else target/release/hexabot, else target/debug/hexabot)
"""
import csv
import math
import os
import subprocess
import sys
import tempfile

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
R0, L1, L2, L3 = 0.020, 0.050, 0.090, 0.140  # m, the seed leg (report, table 1)
Q0 = np.radians([30.0, 20.0, -110.0])
A, B, PERIOD, DT = 0.040, 0.020, 2.0, 1e-3  # m, m, s, s (scenarios/ellipse-step-servo.toml)
# q_ref: two closed forms of the same IK in double precision, through CSV digits that
# read back exactly and one subtraction (q_dyn + e_q): ~1e-15 rad; 1e-12 leaves margin.
TOL_QREF_RAD = 1e-12
# MuJoCo vs hexabot dynamics: two exact rigid-body implementations differ by ~1e-15 in q̈
# (check_mjcf.py); through 4000 RK4 steps of the servo-stiffened leg ≲ 1e-10 rad.
TOL_Q_RAD = 1e-9
TOL_TAU_NM = 1e-7
TOL_FOOT_MM = 1e-6


def fk(q):
    """Foot in frame 0, m (report, section 4)."""
    c1, s1 = math.cos(q[0]), math.sin(q[0])
    rho = L1 + L2 * math.cos(q[1]) + L3 * math.cos(q[1] + q[2])
    return np.array([c1 * rho, s1 * rho, R0 + L2 * math.sin(q[1]) + L3 * math.sin(q[1] + q[2])])


def jacobian(q):
    """∂foot/∂q, m/rad (report, section 4)."""
    c1, s1 = math.cos(q[0]), math.sin(q[0])
    rho = L1 + L2 * math.cos(q[1]) + L3 * math.cos(q[1] + q[2])
    h = L2 * math.sin(q[1]) + L3 * math.sin(q[1] + q[2])
    l3s, l3c = L3 * math.sin(q[1] + q[2]), L3 * math.cos(q[1] + q[2])
    return np.array([[-s1 * rho, -c1 * h, -c1 * l3s], [c1 * rho, -s1 * h, -s1 * l3s],
                     [0.0, L2 * math.cos(q[1]) + l3c, l3c]])


def ik(p):
    """Front coxa, sin q3 < 0 (the start's branch): law of cosines in the leg plane."""
    q1 = math.atan2(p[1], p[0])
    u = math.hypot(p[0], p[1]) - L1
    h = p[2] - R0
    c3 = (u * u + h * h - L2 * L2 - L3 * L3) / (2 * L2 * L3)
    s3 = -math.sqrt(1 - c3 * c3)
    k1, k2 = L2 + L3 * c3, L3 * s3
    q2 = math.atan2(k1 * h - k2 * u, k1 * u + k2 * h)
    return np.array([q1, q2, math.atan2(s3, c3)])


def main():
    start = fk(Q0)
    centre = start - np.array([A, 0.0, 0.0])

    def x_d(t):
        w = 2 * math.pi * t / PERIOD
        return centre + np.array([A * math.cos(w), 0.0, B * math.sin(w)])

    failures = []
    with tempfile.TemporaryDirectory() as tmp:
        out = os.path.join(tmp, "ess")
        subprocess.run([HEXABOT, "simulate", "--scenario", "ellipse-step-servo", "--out", out], check=True,
                       capture_output=True)
        with open(os.path.join(out, "samples.csv"), newline="") as f:
            rows = list(csv.DictReader(f))
        col = lambda r, name, unit: np.array([float(r[f"{name}{i} [{unit}]"]) for i in (1, 2, 3)])
        t = [float(r["t [s]"]) for r in rows]
        ref = [ik(x_d(tk)) for tk in t]
        worst_ref = max(np.abs(col(r, "q_dyn", "rad") + col(r, "e_q", "rad") - q).max() for r, q in zip(rows, ref))
        worst_fk = max(np.linalg.norm(fk(q) - x_d(tk)) for q, tk in zip(ref, t))
        print(f"ellipse-step-servo: {len(rows)} samples")
        print(f"  this script's IK lands on the ellipse to {worst_fk:.1e} m")
        print(f"  max |q_ref(hexabot) − q_ref(script)| {worst_ref:.2e} rad (tol {TOL_QREF_RAD:g})")
        if worst_ref > TOL_QREF_RAD:
            failures.append("q_ref")
        try:
            import mujoco
        except ImportError:
            print("  (mujoco not installed: the servo run is not re-checked)")
            sys.exit(1 if failures else 0)
        xml = os.path.join(tmp, "leg.xml")
        subprocess.run([HEXABOT, "export", "--format", "mjcf", "--out", xml], check=True, capture_output=True)
        model = mujoco.MjModel.from_xml_path(xml)
        data = mujoco.MjData(model)

        def qacc(q, qd, ctrl):
            data.qpos[:] = q
            data.qvel[:] = qd
            data.ctrl[:] = ctrl
            mujoco.mj_forward(model, data)
            return data.qacc.copy(), data.actuator_force.copy()

        q = Q0.copy()
        # the leg starts at (q0, q̇_ref(0)), q̇_ref(0) = J⁻¹ẋ_d(0), ẋ_d(0) = (0, 0, 2πb/T)
        qd = np.linalg.solve(jacobian(Q0), np.array([0.0, 0.0, 2 * math.pi * B / PERIOD]))
        worst_q = worst_tau = worst_foot = 0.0
        for k, row in enumerate(rows):
            worst_q = max(worst_q, np.abs(q - col(row, "q_dyn", "rad")).max())
            a1, tau = qacc(q, qd, ref[k])
            worst_tau = max(worst_tau, np.abs(tau - col(row, "tau", "N·m")).max())
            foot_error_mm = np.linalg.norm(fk(q) - x_d(t[k])) * 1e3
            worst_foot = max(worst_foot, abs(foot_error_mm - float(row["foot_error [mm]"])))
            if k + 1 == len(rows):
                break
            rm = 0.5 * (ref[k] + ref[k + 1])
            h = 0.5 * DT
            q2, qd2 = q + qd * h, qd + a1 * h
            a2, _ = qacc(q2, qd2, rm)
            q3, qd3 = q + qd2 * h, qd + a2 * h
            a3, _ = qacc(q3, qd3, rm)
            q4, qd4 = q + qd3 * DT, qd + a3 * DT
            a4, _ = qacc(q4, qd4, ref[k + 1])
            q = q + (qd + 2 * qd2 + 2 * qd3 + qd4) * (DT / 6)
            qd = qd + (a1 + 2 * a2 + 2 * a3 + a4) * (DT / 6)
        print(f"  MuJoCo {mujoco.__version__} servo run on this script's q_ref vs hexabot:")
        print(f"  max |Δq| {worst_q:.2e} rad (tol {TOL_Q_RAD:g}), max |Δτ| {worst_tau:.2e} N·m (tol {TOL_TAU_NM:g}),")
        print(f"  max |Δ foot_error| {worst_foot:.2e} mm (tol {TOL_FOOT_MM:g})")
        if worst_q > TOL_Q_RAD or worst_tau > TOL_TAU_NM or worst_foot > TOL_FOOT_MM:
            failures.append("servo run")
    print("OK" if not failures else f"MISMATCH: {', '.join(failures)}")
    sys.exit(1 if failures else 0)


if __name__ == "__main__":
    main()
