"""hexabot: a hexapod robot's legs and body on numpy arrays, SI units (m, rad, s, kg, N·m).

>>> import hexabot
>>> leg = hexabot.Leg.default()
>>> leg.foot([0.5, 0.3, -1.9])  # m, frame 0
array([ 0.11574643,  0.06323256, -0.09334349])

Every per-configuration call takes one configuration of shape (n,) or a batch (N, n)
and returns one result or the results stacked. Errors are ``hexabot.HexabotError``
subclasses carrying the numbers (``hexabot.errors``).
"""

from __future__ import annotations

import math
import os
from typing import Any, Mapping, Union

from . import _native
from ._native import Leg, Robot, __version__
from .errors import (
    BadInput,
    HexabotError,
    Infeasible,
    NearSingular,
    NoClosedForm,
    NotConverged,
    OutsideLimits,
    Unreachable,
)

#: The embedded scenarios ``simulate`` takes by name (the files under ``scenarios/``).
EMBEDDED_SCENARIOS = (
    "seed-a70",
    "seed-a150",
    "a150-damped",
    "a150-scale",
    "ellipse-step",
    "line",
    "seed-a70-servo",
    "seed-a150-servo",
    "ellipse-step-servo",
)


class Simulation:
    """A finished leg experiment, as ``hexabot simulate`` writes it.

    ``samples``: one numpy array per ``samples.csv`` column, keyed by the column's name
    without its unit (``t``, ``q1`` … ``rate_limited``, and with ``[dynamics]`` ``q_dyn1``
    … ``saturated3``), in the units the file states (the scenario's ``length_unit``);
    flags are boolean arrays. ``units``: each column's unit (a flag's says what True
    means). ``summary``: the ``summary.json`` content (plain dicts, lists and numbers).
    ``name``: the scenario's name. ``run["samples"]`` works as ``run.samples``.
    """

    __slots__ = ("samples", "units", "summary", "name")

    def __init__(self, raw: Mapping[str, Any]) -> None:
        self.samples = raw["samples"]
        self.units = raw["units"]
        self.summary = raw["summary"]
        self.name = raw["name"]

    def __getitem__(self, key: str) -> Any:
        if key not in self.__slots__:
            raise KeyError(key)
        return getattr(self, key)

    def __repr__(self) -> str:
        n = len(self.samples["t"]) if "t" in self.samples else 0
        return f"Simulation(name={self.name!r}, samples={n} rows)"


def simulate(
    scenario: Union[str, os.PathLike, Mapping[str, Any]],
    *,
    base: Union[str, os.PathLike, None] = None,
) -> Simulation:
    """Run a leg experiment as ``hexabot simulate`` does, through the command's reader.

    ``scenario`` is an embedded scenario's name (``"seed-a70"``, see
    ``EMBEDDED_SCENARIOS``), a scenario file's path (its ``leg`` path relative to the
    file), or a dict with the scenario file's keys (converted to the TOML table the file
    would give, so every check and message is the file reader's; its ``leg`` path relative
    to ``base``, else to the current directory). Lengths in the result are in the
    scenario's ``length_unit``, angles in rad, times in s.

    Raises ``BadInput`` (``file``, ``field``, ``value``) for a scenario the reader
    refuses, ``FileNotFoundError``/``OSError`` for a file it cannot read, and
    ``Unreachable``/``NearSingular``/``OutsideLimits`` when a ``[dynamics]`` IK
    reference cannot follow the foot path.
    """
    if isinstance(scenario, Mapping) and not isinstance(scenario, dict):
        scenario = dict(scenario)
    return Simulation(_native.simulate(scenario, base=base))


def simulate_seed(amplitude: float = 0.07, integrator: str = "euler") -> Simulation:
    """The report's experiment on the default leg, in SI: ``simulate`` of the seed-a70
    scenario written in m, with v_x = ``amplitude``·sin(πt/2) (m/s), v_y = v_z = 0, for
    4 s at 1 ms, open-loop resolved rate from (30°, 20°, −110°), |det J| < 1e-4 m³ near
    singular; ``integrator`` is ``"euler"`` or ``"rk4"``. Lengths in m (``simulate
    ("seed-a70")`` gives the same run in mm)."""
    return simulate(
        {
            "name": "seed",
            "description": "the seed report's experiment, SI",
            "length_unit": "m",
            "angle_unit": "deg",
            "duration": 4.0,
            "dt": 0.001,
            "integrator": integrator,
            "start": {"q": [30.0, 20.0, -110.0]},
            "command": {
                "type": "velocity",
                "x": {"profile": "sine", "amplitude": amplitude, "omega": math.pi / 2, "phase": 0.0},
                "y": {"profile": "zero"},
                "z": {"profile": "zero"},
            },
            "controller": {"type": "open_loop"},
            "singularity": {"policy": "none", "det_threshold": 1e-4},
        }
    )


__all__ = [
    "Leg",
    "Robot",
    "simulate",
    "simulate_seed",
    "Simulation",
    "EMBEDDED_SCENARIOS",
    "HexabotError",
    "BadInput",
    "OutsideLimits",
    "Unreachable",
    "NotConverged",
    "NoClosedForm",
    "NearSingular",
    "Infeasible",
    "__version__",
]
