"""Time hexabot from Python against Pinocchio and Robotics Toolbox in the same run.

    python crates/hexabot-py/bench.py [--quick]

Each figure is the best of several repeats of many calls, timed with
``time.perf_counter``; a one-call figure and its peer's alternate repeat by repeat.
Pinocchio (``pin``) loads the leg's URDF from ``leg.to_urdf()``; Robotics Toolbox (``roboticstoolbox-python``) gets the same modified-DH table. A peer that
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


def best_per_call_pair(mine, peer, calls: int) -> tuple[float, float | None]:
    """The best, over REPEATS, of the mean time of one call of `mine` in a loop of
    `calls`, and the same of `peer` (None: no peer), s; their repeats alternate so that
    both see the same load on a shared machine."""
    best = [float("inf"), float("inf")]
    for _ in range(REPEATS):
        for k, fn in enumerate((mine, peer)):
            if fn is None:
                continue
            start = time.perf_counter()
            for _ in range(calls):
                fn()
            best[k] = min(best[k], (time.perf_counter() - start) / calls)
    return best[0], (None if peer is None else best[1])


def best_once(fn) -> float:
    """The best of REPEATS single runs of `fn`, s."""
    return best_once_pair(fn, None)[0]


def best_once_pair(mine, peer) -> tuple[float, float | None]:
    """`best_once` of `mine` and of `peer` (None: no peer), their runs alternating."""
    best = [float("inf"), float("inf")]
    for _ in range(REPEATS):
        for k, fn in enumerate((mine, peer)):
            if fn is None:
                continue
            start = time.perf_counter()
            fn()
            best[k] = min(best[k], time.perf_counter() - start)
    return best[0], (None if peer is None else best[1])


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

    peer_fk = peer_jac = peer_rnea = None  # Pinocchio's calls, when it is installed
    try:
        import pinocchio as pin

        pin_model = pin.buildModelFromXML(leg.to_urdf())
        pin_data = pin_model.createData()
        foot_id = pin_model.getFrameId("foot")
        q_pin = np.concatenate([[np.cos(a), np.sin(a)] for a in q])  # continuous joints

        def peer_fk() -> None:
            pin.forwardKinematics(pin_model, pin_data, q_pin)

        def peer_jac() -> None:
            pin.computeFrameJacobian(pin_model, pin_data, q_pin, foot_id, pin.LOCAL_WORLD_ALIGNED)

        def peer_rnea() -> None:
            pin.rnea(pin_model, pin_data, q_pin, qd, qdd)

    except ImportError:
        pass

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

    for what, mine, peer_name, peer in [
        ("`leg.foot(q)`, one call", lambda: leg.foot(q), "Pinocchio `forwardKinematics`", peer_fk),
        ("`leg.jacobian(q)`, one call", lambda: leg.jacobian(q), "Pinocchio `computeFrameJacobian`", peer_jac),
        ("`leg.rnea(q, qd, qdd)`, one call", lambda: leg.rnea(q, qd, qdd), "Pinocchio `rnea`", peer_rnea),
    ]:
        mine_time, peer_time = best_per_call_pair(mine, peer, calls)
        rows.append((what, mine_time, peer_name, peer_time))
    def fill_fresh_results() -> None:
        """numpy's own allocation and one write of the batch's results: the floor."""
        foot, jac, det = np.empty((n_batch, 3)), np.empty((n_batch, 3, 3)), np.empty(n_batch)
        for a in (foot, jac, det):
            a.fill(1.0)

    fk_j, floor = best_once_pair(lambda: leg.foot_jacobian(batch), fill_fresh_results)
    rows.append(
        (
            f"batch FK + J + det J, {n_batch:,} configurations",
            fk_j,
            "RTB `fkine` + `jacob0` Python loop, same count",
            None if rtb_loop is None else rtb_loop * n_batch,
        )
    )
    result_mb = n_batch * 13 * 8 / 1e6
    rows.append(
        ("the same batch", fk_j, f"numpy `empty` + `fill` of its {result_mb:.0f} MB of results (the floor)", floor)
    )
    # into arrays the caller keeps (a loop over batches): no fresh pages to zero
    out = (np.empty((n_batch, 3)), np.empty((n_batch, 3, 3)), np.empty(n_batch))

    def fill_kept_results() -> None:
        """numpy's write of the same results into arrays already touched: that floor."""
        for a in out:
            a.fill(1.0)

    fill_kept_results()
    fk_j_out, floor_out = best_once_pair(lambda: leg.foot_jacobian(batch, out=out), fill_kept_results)
    rows.append(("the same batch into arrays kept (`out=`)", fk_j_out, "numpy `fill` of the same arrays", floor_out))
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
