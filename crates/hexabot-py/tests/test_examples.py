"""The Python examples run (matplotlib's Agg backend) and write every figure."""

from __future__ import annotations

import pathlib
import os
import subprocess
import sys

import pytest

EXAMPLES = pathlib.Path(__file__).resolve().parents[3] / "examples" / "python"


@pytest.mark.parametrize(
    "script, figures",
    [
        ("seed_experiment.py", ["fig07_foot_position", "fig08_foot_velocity", "fig10_det_j_a70", "fig11_det_j_a150"]),
        ("walk.py", ["walk_margin", "walk_feet"]),
    ],
)
def test_example_writes_its_figures(tmp_path, script, figures):
    pytest.importorskip("matplotlib")
    subprocess.run([sys.executable, str(EXAMPLES / script), str(tmp_path)], check=True, env={**os.environ, "MPLBACKEND": "Agg"})
    for name in figures:
        for ext in ("png", "svg"):
            assert (tmp_path / f"{name}.{ext}").stat().st_size > 1000
