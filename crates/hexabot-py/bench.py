"""Time hexabot from Python against Pinocchio and Robotics Toolbox in the same run.

    python crates/hexabot-py/bench.py [--quick]

Each figure is the best of several repeats of many calls, timed with
``time.perf_counter``; Pinocchio (``pin``) loads the leg's URDF from ``leg.to_urdf()``;
Robotics Toolbox (``roboticstoolbox-python``) gets the same modified-DH table. A peer that
is not installed is skipped. Build the package in release for meaningful numbers
(``pip install ./crates/hexabot-py``).
"""

from __future__ import annotations

import os
import platform
import sys
import time

import numpy as np

import hexabot

QUICK = "--quick" in sys.argv
REPEATS = 3 if QUICK else 7


def best_per_call(fn, calls: int) -> float:
    """The best, over REPEATS, of the mean time of one call in a loop of `calls`, s."""
    best = float("inf")
    for _ in range(REPEATS):
        start = time.perf_counter()
        for _ in range(calls):
            fn()
        best = min(best, (time.perf_counter() - start) / calls)
    return best


def best_once(fn) -> float:
    """The best of REPEATS single runs of `fn`, s."""
    best = float("inf")
    for _ in range(REPEATS):
        start = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - start)
    return best


def fmt(seconds: float | None) -> str:
    if seconds is None:
        return "–"
    for unit, scale in (("ns", 1e-9), ("µs", 1e-6), ("ms", 1e-3)):
        if seconds < 1000 * scale:
            return f"{seconds / scale:.3g} {unit}"
    return f"{seconds:.3g} s"


def main() -> None:
    leg = hexabot.Leg.default()
    rng = np.random.default_rng(1)
    q = np.array([0.5, 0.3, -1.9])
    qd = np.array([1.0, -0.5, 2.0])
    qdd = np.array([3.0, 1.0, -2.0])
    calls = 20_000 if QUICK else 200_000
    n_batch = 100_000 if QUICK else 1_000_000
    batch = rng.uniform(-np.pi, np.pi, (n_batch, 3))
    targets = leg.foot(rng.uniform(-1.0, 1.0, (n_batch, 3)) * [1.0, 0.8, 0.5] + [0.0, 0.3, -1.6])

    rows = []  # (what, hexabot, peer name, peer time)

    pin_model = pin_data = None
    try:
        import pinocchio as pin

        pin_model = pin.buildModelFromXML(leg.to_urdf())
        pin_data = pin_model.createData()
        foot_id = pin_model.getFrameId("foot")
        q_pin = np.concatenate([[np.cos(a), np.sin(a)] for a in q])  # continuous joints
        pin_fk = best_per_call(lambda: pin.forwardKinematics(pin_model, pin_data, q_pin), calls)
        pin_jac = best_per_call(
            lambda: pin.computeFrameJacobian(pin_model, pin_data, q_pin, foot_id, pin.LOCAL_WORLD_ALIGNED), calls
        )
        pin_rnea = best_per_call(lambda: pin.rnea(pin_model, pin_data, q_pin, qd, qdd), calls)
    except ImportError:
        pin_fk = pin_jac = pin_rnea = None

    rtb_loop = None
    try:
        import roboticstoolbox as rtb
        from spatialmath import SE3

        r0, l1, l2, l3 = leg.lengths
        robot = rtb.DHRobot(
            [
                rtb.RevoluteMDH(a=0.0, alpha=0.0, d=r0),
                rtb.RevoluteMDH(a=l1, alpha=np.pi / 2, d=0.0),
                rtb.RevoluteMDH(a=l2, alpha=0.0, d=0.0),
            ],
            tool=SE3.Tx(l3),
        )
        sample = batch[:2000]

        def rtb_fk_j() -> None:
            for row in sample:
                robot.fkine(row)
                robot.jacob0(row)

        rtb_loop = best_once(rtb_fk_j) / len(sample)
    except ImportError:
        pass

    rows.append(("`leg.foot(q)`, one call", best_per_call(lambda: leg.foot(q), calls), "Pinocchio `forwardKinematics`", pin_fk))
    rows.append(("`leg.jacobian(q)`, one call", best_per_call(lambda: leg.jacobian(q), calls), "Pinocchio `computeFrameJacobian`", pin_jac))
    rows.append(("`leg.rnea(q, qd, qdd)`, one call", best_per_call(lambda: leg.rnea(q, qd, qdd), calls), "Pinocchio `rnea`", pin_rnea))
    fk_j = best_once(lambda: leg.foot_jacobian(batch))
    rows.append(
        (
            f"batch FK + J + det J, {n_batch:,} configurations",
            fk_j,
            "RTB `fkine` + `jacob0` Python loop, same count",
            None if rtb_loop is None else rtb_loop * n_batch,
        )
    )
    rows.append((f"analytic IK, all branches, {n_batch:,} targets", best_once(lambda: leg.ik(targets)), "", None))
    rows.append(('`simulate("seed-a70")` into numpy and dicts', best_once(lambda: hexabot.simulate("seed-a70")), "", None))

    cpu = platform.processor() or platform.machine()
    try:
        with open("/proc/cpuinfo") as f:
            cpu = next(line.split(":", 1)[1].strip() for line in f if line.startswith("model name"))
    except (OSError, StopIteration):
        pass
    load = os.getloadavg()[0] if hasattr(os, "getloadavg") else float("nan")
    print(f"CPU: {cpu}, {os.cpu_count()} cores; load average {load:.1f}; Python {platform.python_version()}; "
          f"best of {REPEATS} repeats")
    print()
    print("| what | hexabot | peer in the same run | peer | ratio |")
    print("|---|---|---|---|---|")
    for what, mine, peer_name, peer in rows:
        if peer is None:
            ratio = "–"
        else:
            ratio = f"{peer / mine:.3g}× faster" if peer >= mine else f"{mine / peer:.3g}× slower"
        print(f"| {what} | {fmt(mine)} | {peer_name or '–'} | {fmt(peer)} | {ratio} |")


if __name__ == "__main__":
    main()
