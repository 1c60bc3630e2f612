"""Shared fixtures: the seed leg, its lengths, and the hexabot command for the
same-input comparisons (``$HEXABOT_BIN``, else the workspace's debug build)."""

from __future__ import annotations

import json
import os
import pathlib
import subprocess

import numpy as np
import pytest

import hexabot
from hypothesis import settings

# No per-example deadline: the suite runs on a debug build on shared machines, where one
# example's time says nothing. Fewer examples than hypothesis's 100 keep the suite fast.
settings.register_profile("hexabot", deadline=None, max_examples=40)
settings.load_profile("hexabot")

ROOT = pathlib.Path(__file__).resolve().parents[3]

# The report's leg (docs/conventions.md): r0, L1, L2, L3 in m.
R0, L1, L2, L3 = 0.020, 0.050, 0.090, 0.140


@pytest.fixture(scope="session")
def leg() -> hexabot.Leg:
    return hexabot.Leg.default()


def hexabot_bin() -> pathlib.Path | None:
    for candidate in (os.environ.get("HEXABOT_BIN"), ROOT / "target" / "debug" / "hexabot"):
        if candidate and pathlib.Path(candidate).is_file():
            return pathlib.Path(candidate)
    return None


@pytest.fixture(scope="session")
def cli():
    """Run ``hexabot ARGS --json`` and return the parsed JSON (skips without a binary,
    which scripts/test.sh always has: it runs after ``cargo test`` built it)."""
    binary = hexabot_bin()
    if binary is None:
        pytest.skip("no hexabot binary (set HEXABOT_BIN or build target/debug/hexabot)")

    def run(*args: str, json_out: bool = True):
        out = subprocess.run([str(binary), *args], check=True, capture_output=True, text=True).stdout
        return json.loads(out) if json_out else out

    return run


def q_text(q) -> str:
    """Joint values for a command-line flag, exactly (repr round-trips a float)."""
    return ",".join(repr(float(v)) for v in q)


def closed_form_foot(q: np.ndarray) -> np.ndarray:
    """The report's foot position (docs/conventions.md, FK), rows of q."""
    q = np.atleast_2d(q)
    q1, q2, q3 = q[:, 0], q[:, 1], q[:, 2]
    rho = L1 + L2 * np.cos(q2) + L3 * np.cos(q2 + q3)  # the foot's distance from the coxa axis
    return np.stack([np.cos(q1) * rho, np.sin(q1) * rho, R0 + L2 * np.sin(q2) + L3 * np.sin(q2 + q3)], axis=1)
