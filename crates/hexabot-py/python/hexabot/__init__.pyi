import os
from typing import Any, Dict, Mapping, Tuple, Union

import numpy as np
from numpy.typing import NDArray

from ._native import Leg as Leg, Robot as Robot, __version__ as __version__
from .errors import (
    BadInput as BadInput,
    HexabotError as HexabotError,
    Infeasible as Infeasible,
    NearSingular as NearSingular,
    NoClosedForm as NoClosedForm,
    NotConverged as NotConverged,
    OutsideLimits as OutsideLimits,
    Unreachable as Unreachable,
)

EMBEDDED_SCENARIOS: Tuple[str, ...]

class Simulation:
    """A finished leg experiment: ``samples`` (one array per samples.csv column, keyed
    by its name without the unit, in the scenario's length unit, rad, s; flags boolean),
    ``units`` (each column's unit), ``summary`` (summary.json as a dict), ``name``."""

    samples: Dict[str, NDArray[Any]]
    units: Dict[str, str]
    summary: Dict[str, Any]
    name: str
    def __getitem__(self, key: str) -> Any: ...

def simulate(
    scenario: Union[str, os.PathLike, Mapping[str, Any]],
    *,
    base: Union[str, os.PathLike, None] = None,
) -> Simulation:
    """Run a leg experiment as ``hexabot simulate`` does: ``scenario`` an embedded name
    (``"seed-a70"``), a scenario file's path (its leg path relative to the file), or a
    dict with the file's keys (its leg path relative to ``base``, else the current
    directory). Raises ``BadInput`` (``file``, ``field``, ``value``),
    ``FileNotFoundError``/``OSError``, or ``Unreachable``/``NearSingular``/
    ``OutsideLimits`` for a ``[dynamics]`` IK reference that cannot follow the path."""

def simulate_seed(amplitude: float = 0.07, integrator: str = "euler") -> Simulation:
    """The report's experiment in SI (lengths in m): ``simulate`` of the seed-a70
    scenario written in m with v_x = ``amplitude``·sin(πt/2) m/s, 4 s at 1 ms, open-loop
    from (30°, 20°, −110°), |det J| < 1e-4 m³; ``integrator`` ``euler`` or ``rk4``."""
