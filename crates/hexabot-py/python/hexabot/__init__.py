"""hexabot: a hexapod robot's legs and body on numpy arrays, SI units (m, rad, s, kg, N·m).

>>> import hexabot
>>> leg = hexabot.Leg.default()
>>> leg.foot([0.5, 0.3, -1.9])  # m, frame 0
array([ 0.11574643,  0.06323256, -0.09334349])

Every per-configuration call takes one configuration of shape (n,) or a batch (N, n)
and returns one result or the results stacked. Errors are ``hexabot.HexabotError``
subclasses carrying the numbers (``hexabot.errors``).
"""

from ._native import Leg, Robot, __version__, simulate_seed
from .errors import (
    BadInput,
    HexabotError,
    Infeasible,
    NoClosedForm,
    NotConverged,
    OutsideLimits,
    Unreachable,
)

__all__ = [
    "Leg",
    "Robot",
    "simulate_seed",
    "HexabotError",
    "BadInput",
    "OutsideLimits",
    "Unreachable",
    "NotConverged",
    "NoClosedForm",
    "Infeasible",
    "__version__",
]
