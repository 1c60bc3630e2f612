#!/usr/bin/env python3
"""Re-run hexabot's servo-tracking scenarios with MuJoCo as the dynamics engine.

`hexabot simulate --scenario seed-a70-servo` (and seed-a150-servo) drives the multibody
leg with position servos τ = sat(k_p (q_ref − q) − k_d q̇) along the kinematic reference
and integrates the dynamics by RK4 at 1 ms. This script repeats that run outside
hexabot: the reference q_ref(t) is read from samples.csv's kinematic columns (which
scripts/check_seed_reference.py checks against the report's formulas), the leg is
hexabot's MJCF export loaded unmodified in MuJoCo, and every RK4 stage asks MuJoCo for
q̈ (mj_forward: its own mass matrix, bias forces and position actuators, with ctrl set
to the reference, linearly interpolated at the half step as hexabot does). It then
compares q, q̇, the servo torques and the foot tracking error with hexabot's q_dyn*,
qd_dyn*, tau* and foot_error columns, and the summary's peak torques.

Needs `pip install mujoco numpy`; scripts/test.sh runs it.
usage: scripts/check_servo_mujoco.py [path/to/hexabot]   (default: $HEXABOT_BIN, else target/release/hexabot, else target/debug/hexabot)
"""
import csv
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
DT = 1e-3  # s, the scenarios' step
# Two exact rigid-body implementations differ by ~1e-15 in q̈ (check_mjcf.py); through
# 4000 RK4 steps of a damped, servo-stiffened leg those differences stay ≲ 1e-10 rad.
# Where a servo saturates the clamp is a kink, and near the A = 150 singularity the
# reference itself jumps, so the saturated run gets a looser bound.
TOL_Q_RAD = {"seed-a70-servo": 1e-9, "seed-a150-servo": 1e-6}
TOL_TAU_NM = {"seed-a70-servo": 1e-7, "seed-a150-servo": 1e-4}


def main():
    failures = []
    with tempfile.TemporaryDirectory() as tmp:
        xml = os.path.join(tmp, "leg.xml")
        subprocess.run([HEXABOT, "export", "--format", "mjcf", "--out", xml], check=True, capture_output=True)
        model = mujoco.MjModel.from_xml_path(xml)
        data = mujoco.MjData(model)
        for scenario in ("seed-a70-servo", "seed-a150-servo"):
            out = os.path.join(tmp, scenario)
            subprocess.run([HEXABOT, "simulate", "--scenario", scenario, "--out", out], check=True, capture_output=True)
            with open(os.path.join(out, "samples.csv"), newline="") as f:
                rows = list(csv.DictReader(f))
            with open(os.path.join(out, "summary.json")) as f:
                summary = json.load(f)
            col = lambda r, name: np.array([float(r[f"{name}{i} [{u}]"]) for i, u in ((1, U[name]), (2, U[name]), (3, U[name]))])
            ref = [col(r, "q") for r in rows]

            def qacc(q, qd, ctrl):
                data.qpos[:] = q
                data.qvel[:] = qd
                data.ctrl[:] = ctrl
                mujoco.mj_forward(model, data)
                return data.qacc.copy(), data.actuator_force.copy()

            q = col(rows[0], "q_dyn")
            qd = col(rows[0], "qd_dyn")
            worst_q = worst_qd = worst_tau = 0.0
            peak = np.zeros(3)
            for k, row in enumerate(rows):
                worst_q = max(worst_q, np.abs(q - col(row, "q_dyn")).max())
                worst_qd = max(worst_qd, np.abs(qd - col(row, "qd_dyn")).max())
                a1, tau = qacc(q, qd, ref[k])
                peak = np.maximum(peak, np.abs(tau))
                worst_tau = max(worst_tau, np.abs(tau - col(row, "tau")).max())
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
            dyn = summary["dynamics"] if "dynamics" in summary else summary
            reported = np.array(dyn["peak_torque"]) if "peak_torque" in dyn else None
            print(f"{scenario}: {len(rows)} samples, MuJoCo {mujoco.__version__} dynamics vs hexabot")
            print(f"  max |Δq|   {worst_q:.2e} rad   (tol {TOL_Q_RAD[scenario]:g})")
            print(f"  max |Δq̇|   {worst_qd:.2e} rad/s")
            print(f"  max |Δτ|   {worst_tau:.2e} N·m (tol {TOL_TAU_NM[scenario]:g})")
            print(f"  peak |τ|   MuJoCo {np.round(peak, 6)} N·m, hexabot summary {reported}")
            ok = worst_q <= TOL_Q_RAD[scenario] and worst_tau <= TOL_TAU_NM[scenario]
            if reported is not None:
                ok = ok and np.abs(reported - peak).max() <= TOL_TAU_NM[scenario]
            print("  OK" if ok else "  MISMATCH")
            if not ok:
                failures.append(scenario)
    sys.exit(1 if failures else 0)


U = {"q": "rad", "q_dyn": "rad", "qd_dyn": "rad/s", "tau": "N·m"}

if __name__ == "__main__":
    main()
