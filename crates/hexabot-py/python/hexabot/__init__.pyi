from ._native import Leg as Leg, Robot as Robot, __version__ as __version__, simulate_seed as simulate_seed
from .errors import (
    BadInput as BadInput,
    HexabotError as HexabotError,
    Infeasible as Infeasible,
    NoClosedForm as NoClosedForm,
    NotConverged as NotConverged,
    OutsideLimits as OutsideLimits,
    Unreachable as Unreachable,
)
