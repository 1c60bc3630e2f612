"""A tripod walk from Python: the static stability margin and the feet.

    python examples/python/walk.py [OUT_DIR]

Walks the default robot forward at 50 mm/s for 4 s with a tripod gait and draws, as PNG
and SVG in OUT_DIR (default out/python): the stability margin over time, and every
foot seen from above (its footholds while in stance, its swings as lines, the body's
centre in black).
"""

from __future__ import annotations

import pathlib
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

import hexabot  # noqa: E402


def main(out: pathlib.Path) -> None:
    out.mkdir(parents=True, exist_ok=True)
    robot = hexabot.Robot.default()
    walk = robot.walk(gait="tripod", speed=0.05, duration=4.0, keep=5)
    s, summary = walk["samples"], walk["summary"]

    fig, ax = plt.subplots(figsize=(7, 3.5))
    ax.plot(s["t"], s["margin"] * 1000.0)
    ax.axhline(0.0, color="grey", lw=0.8)
    ax.set(xlabel="t [s]", ylabel="static stability margin [mm]",
           title=f"Tripod walk at 50 mm/s: margin (min {summary['min_margin']['value'] * 1000:.1f} mm)")
    for ext in ("png", "svg"):
        fig.savefig(out / f"walk_margin.{ext}", dpi=120)
    plt.close(fig)

    fig, ax = plt.subplots(figsize=(7, 5))
    for leg in robot.legs:
        x, y = s[f"{leg}_foot_x"] * 1000.0, s[f"{leg}_foot_y"] * 1000.0
        stance = s[f"{leg}_contact"]
        ax.plot(x, y, lw=0.8, color="grey")  # the swings
        ax.plot(x[stance], y[stance], "o", ms=6, label=f"{leg} footholds")
    ax.plot(s["body_x"] * 1000.0, s["body_y"] * 1000.0, color="black", label="body")
    ax.set(xlabel="x [mm] (world)", ylabel="y [mm] (world)", title="Tripod walk: footholds (stance) and swings seen from above")
    ax.set_aspect("equal")
    ax.legend(fontsize=7, ncol=4)
    for ext in ("png", "svg"):
        fig.savefig(out / f"walk_feet.{ext}", dpi=120)
    plt.close(fig)
    print(f"walk_margin and walk_feet in {out}; the body went {summary['displacement'][0] * 1000:.1f} mm")


if __name__ == "__main__":
    main(pathlib.Path(sys.argv[1]) if len(sys.argv) > 1 else pathlib.Path("out/python"))
