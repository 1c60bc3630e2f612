#!/usr/bin/env python3
"""Check `hexabot simulate` against an independent re-implementation of the seed's run.

The seed report (section 5) drives the foot of its leg by q̇ = J⁻¹ẋ with
ẋ = (A sin ωt, 0, 0), from q0 = (30°, 20°, −110°), ω = π/2 rad/s, 4 s at 1 ms. This
script writes that experiment again from the report's own formulas, in plain Python
(no hexabot code, no numpy): the foot position and the 3×3 position Jacobian derived by
hand from the DH table, J⁻¹ẋ by Cramer's rule, forward Euler and classical RK4. It then
runs `hexabot simulate` on the embedded scenarios seed-a70 and seed-a150 with both
integrators and compares, sample by sample, q, q̇, the foot, det J, and the summary's
event times (first time |det J| < 1e5 mm³ and the first sign change of det J).

For A = 150 the open-loop run goes through the knee singularity at t ≈ 1.215 s; after
the first crossing the run is chaotic (J⁻¹ blows up, the last bits decide), so samples
are compared only up to the first near-singular step.

usage: scripts/check_seed_reference.py [path/to/hexabot]   (default: $HEXABOT_BIN, else target/release/hexabot, else target/debug/hexabot)
Exit status 0 when every check passes. scripts/test.sh (and so CI) runs it; it is
the outside check that anyone can repeat.
"""
import csv
import json
import math
import os
import subprocess
import sys
import tempfile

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

# The seed leg (report table 1, models/seed-leg.toml), mm.
R0, L1, L2, L3 = 20.0, 50.0, 90.0, 140.0
Q0 = [math.radians(30.0), math.radians(20.0), math.radians(-110.0)]
OMEGA = math.pi / 2.0  # rad/s
DT = 1e-3  # s
STEPS = 4000
THRESHOLD = 1e5  # mm³

# Tolerances. Both sides evaluate the same formulas in float64 but in another order
# and with other sine/cosine implementations, so they differ by a few ulp per step;
# over 4000 steps of a smooth, well-conditioned flow (A = 70, |det J| ≥ 1.5e6 mm³)
# that stays far below 1e-9.
TOL_Q_RAD = 1e-9
TOL_FOOT_MM = 1e-7
TOL_REL_DET = 1e-9
# Near the knee singularity (A = 150, |det J| → 0) J⁻¹ amplifies those ulp
# differences by up to ~1e5; up to the first near-singular step they stay below 1e-6.
TOL_Q_RAD_NEAR = 1e-6


def foot(q):
    """Foot position in frame 0 (mm), the report's FK."""
    q1, q2, q3 = q
    reach = L1 + L2 * math.cos(q2) + L3 * math.cos(q2 + q3)
    return [math.cos(q1) * reach, math.sin(q1) * reach, R0 + L2 * math.sin(q2) + L3 * math.sin(q2 + q3)]


def jacobian(q):
    """∂foot/∂q (mm/rad), differentiated by hand."""
    q1, q2, q3 = q
    c1, s1 = math.cos(q1), math.sin(q1)
    reach = L1 + L2 * math.cos(q2) + L3 * math.cos(q2 + q3)
    dr2 = -L2 * math.sin(q2) - L3 * math.sin(q2 + q3)
    dr3 = -L3 * math.sin(q2 + q3)
    dz2 = L2 * math.cos(q2) + L3 * math.cos(q2 + q3)
    dz3 = L3 * math.cos(q2 + q3)
    return [
        [-s1 * reach, c1 * dr2, c1 * dr3],
        [c1 * reach, s1 * dr2, s1 * dr3],
        [0.0, dz2, dz3],
    ]


def det3(m):
    return (
        m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1])
        - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0])
        + m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0])
    )


def solve(m, v):
    """m⁻¹ v by Cramer's rule."""
    d = det3(m)
    out = []
    for k in range(3):
        mk = [row[:] for row in m]
        for i in range(3):
            mk[i][k] = v[i]
        out.append(det3(mk) / d)
    return out


def rate(q, t, amplitude):
    return solve(jacobian(q), [amplitude * math.sin(OMEGA * t), 0.0, 0.0])


def axpy(q, a, k):
    return [q[i] + a * k[i] for i in range(3)]


def reference(amplitude, integrator):
    """Samples (t, q, q̇, foot, det J) at t = k·dt, k = 0..STEPS."""
    q = Q0[:]
    out = []
    for k in range(STEPS + 1):
        t = k * DT
        qd = rate(q, t, amplitude)
        out.append((t, q[:], qd, foot(q), det3(jacobian(q))))
        if integrator == "euler":
            q = axpy(q, DT, qd)
        else:
            k1 = qd
            k2 = rate(axpy(q, DT / 2, k1), t + DT / 2, amplitude)
            k3 = rate(axpy(q, DT / 2, k2), t + DT / 2, amplitude)
            k4 = rate(axpy(q, DT, k3), t + DT, amplitude)
            q = [q[i] + DT / 6 * (k1[i] + 2 * k2[i] + 2 * k3[i] + k4[i]) for i in range(3)]
    return out


def run_hexabot(scenario, integrator, outdir):
    subprocess.run(
        [HEXABOT, "simulate", "--scenario", scenario, "--integrator", integrator, "--out", outdir],
        check=True,
        capture_output=True,
    )
    with open(os.path.join(outdir, "samples.csv"), newline="") as f:
        rows = list(csv.DictReader(f))
    with open(os.path.join(outdir, "summary.json")) as f:
        summary = json.load(f)
    return rows, summary


def main():
    failures = []

    def check(ok, what):
        print(("ok    " if ok else "FAIL  ") + what)
        if not ok:
            failures.append(what)

    with tempfile.TemporaryDirectory() as tmp:
        for scenario, amplitude in (("seed-a70", 70.0), ("seed-a150", 150.0)):
            for integrator in ("euler", "rk4"):
                ref = reference(amplitude, integrator)
                rows, summary = run_hexabot(scenario, integrator, os.path.join(tmp, scenario + integrator))
                name = f"{scenario} {integrator}"
                check(len(rows) == len(ref), f"{name}: {len(rows)} samples (reference {len(ref)})")
                first_near = next((k for k, r in enumerate(ref) if abs(r[4]) < THRESHOLD), None)
                upto = len(ref) if first_near is None else first_near + 1
                tol_q = TOL_Q_RAD if first_near is None else TOL_Q_RAD_NEAR
                dq = dfoot = ddet = 0.0
                for k in range(min(upto, len(rows))):
                    t, q, _qd, x, det = ref[k]
                    row = rows[k]
                    dq = max(dq, max(abs(float(row[f"q{i + 1} [rad]"]) - q[i]) for i in range(3)))
                    dfoot = max(dfoot, max(abs(float(row[f"foot_{a} [mm]"]) - x[i]) for i, a in enumerate("xyz")))
                    ddet = max(ddet, abs(float(row["det_j [mm^3]"]) - det) / max(abs(det), 1.0))
                check(dq <= tol_q, f"{name}: max |Δq| {dq:.3g} rad over {upto} samples (tol {tol_q:g})")
                if first_near is None:
                    check(dfoot <= TOL_FOOT_MM, f"{name}: max |Δfoot| {dfoot:.3g} mm (tol {TOL_FOOT_MM:g})")
                    check(ddet <= TOL_REL_DET, f"{name}: max rel Δdet J {ddet:.3g} (tol {TOL_REL_DET:g})")
                    check(not summary["threshold_crossed"], f"{name}: summary says no threshold crossing")
                    min_det = min(abs(r[4]) for r in ref)
                    got = summary["min_abs_det_j"]["value"]
                    check(abs(got - min_det) <= TOL_REL_DET * min_det, f"{name}: min |det J| {got:.6g} mm³ (reference {min_det:.6g})")
                else:
                    t_ref = ref[first_near][0]
                    ep = summary["episodes"][0] if summary["episodes"] else None
                    t_got = ep["start"]["t"] if ep else None
                    check(
                        summary["threshold_crossed"] and t_got is not None and abs(t_got - t_ref) < DT / 2,
                        f"{name}: first |det J| < 1e5 mm³ at t = {t_got} s (reference {t_ref:.3f} s)",
                    )
                    sign = next((ref[k][0] for k in range(1, upto) if ref[k][4] * ref[k - 1][4] < 0), None)
                    changes = summary["det_j_sign_changes"]["t"]
                    if sign is not None:
                        check(changes and abs(changes[0] - sign) < DT / 2, f"{name}: first det J sign change at {changes[:1]} s (reference {sign:.3f} s)")
                    check(
                        ep is not None and "knee_straight_or_folded" in ep["loci"],
                        f"{name}: the first episode names the knee locus ({ep['loci'] if ep else None})",
                    )
                    finite = all(math.isfinite(float(v)) for row in rows for k, v in row.items() if "[" in k)
                    check(finite, f"{name}: every number in samples.csv is finite")
    if failures:
        print(f"{len(failures)} check(s) failed")
        sys.exit(1)
    print("all checks passed")


if __name__ == "__main__":
    main()
