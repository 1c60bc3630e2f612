"""The seed report's experiment from Python: figures 7, 8, 10 and 11.

    python examples/python/seed_experiment.py [OUT_DIR]

Runs the report's resolved-rate experiment (v_x = A·sin(πt/2), A = 70 and 150 mm/s) with
``hexabot.simulate_seed`` and draws, as PNG and SVG in OUT_DIR (default out/python):
fig. 7 the foot position and fig. 8 the foot velocity at A = 70 mm/s, figs. 10 and 11
det J over time at A = 70 and 150 mm/s with the singular episodes shaded.
"""

from __future__ import annotations

import pathlib
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

import hexabot  # noqa: E402


def save(fig, out: pathlib.Path, name: str) -> None:
    for ext in ("png", "svg"):
        fig.savefig(out / f"{name}.{ext}", dpi=120)
    plt.close(fig)


def main(out: pathlib.Path) -> None:
    out.mkdir(parents=True, exist_ok=True)
    runs = {a: hexabot.simulate_seed(a / 1000.0) for a in (70, 150)}  # mm/s → m/s

    s = runs[70]["samples"]
    fig, ax = plt.subplots(figsize=(7, 4))
    for axis in "xyz":
        ax.plot(s["t"], s[f"foot_{axis}"] * 1000.0, label=f"foot {axis}")
    ax.set(xlabel="t [s]", ylabel="foot position in frame 0 [mm]",
           title="Fig. 7: foot position, v_x = 70 sin(πt/2) mm/s (y and z stay put)")
    ax.legend()
    save(fig, out, "fig07_foot_position")

    fig, ax = plt.subplots(figsize=(7, 4))
    for axis in "xyz":
        ax.plot(s["t"], s[f"foot_v{axis}"] * 1000.0, label=f"foot v{axis}")
    ax.set(xlabel="t [s]", ylabel="foot velocity in frame 0 [mm/s]", title="Fig. 8: foot velocity, A = 70 mm/s")
    ax.legend()
    save(fig, out, "fig08_foot_velocity")

    for fig_no, a in ((10, 70), (11, 150)):
        run = runs[a]
        s = run["samples"]
        fig, ax = plt.subplots(figsize=(7, 4))
        ax.plot(s["t"], s["det_j"] * 1e9, label="det J")
        threshold = s["det_threshold"][0] * 1e9
        ax.axhline(threshold, color="grey", lw=0.8, ls="--", label=f"|det J| = {threshold:.0e} mm³")
        ax.axhline(-threshold, color="grey", lw=0.8, ls="--")
        for e in run["summary"]["episodes"]:
            ax.axvspan(e["start"]["t"], e["end"]["t"], color="tab:red", alpha=0.2)
        count = len(run["summary"]["episodes"])
        ax.set(xlabel="t [s]", ylabel="det J [mm³]",
               title=f"Fig. {fig_no}: singularity check, A = {a} mm/s ({count} singular episodes shaded)")
        ax.legend()
        save(fig, out, f"fig{fig_no}_det_j_a{a}")
    print(f"figures 7, 8, 10, 11 in {out}")


if __name__ == "__main__":
    main(pathlib.Path(sys.argv[1]) if len(sys.argv) > 1 else pathlib.Path("out/python"))
