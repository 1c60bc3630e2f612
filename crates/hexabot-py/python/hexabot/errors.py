"""hexabot's errors: one class per kind the command's ``--json`` errors name.

Every error carries the numbers of what went wrong as attributes (SI units: m, rad,
s, kg, N·m), also collected in ``details``; ``kind`` is the command's stable name.
"""

from __future__ import annotations

from typing import Any


class HexabotError(Exception):
    """Base of every hexabot error: ``kind``, ``message`` and the numbers in ``details``."""

    kind = "error"

    def __init__(self, message: str, **details: Any) -> None:
        super().__init__(message)
        self.message = message
        self.details = details
        for key, value in details.items():
            setattr(self, key, value)


class BadInput(HexabotError, ValueError):
    """An input the library cannot use: a shape, count, non-finite value or a value
    beyond the numeric domain (also a ``ValueError``). From a file reader
    (``Leg.from_toml``, ``Robot.from_toml``, ``simulate``): ``file``, ``field`` (a TOML
    path such as ``controller.gain``, empty for the file as a whole) and ``value`` (as
    written)."""

    kind = "bad_input"


class OutsideLimits(HexabotError, ValueError):
    """A joint value, or every closed-form IK solution, lies outside the joint limits."""

    kind = "outside_limits"


class Unreachable(HexabotError):
    """An IK target or a body pose the leg cannot reach (distances in m)."""

    kind = "unreachable"


class NotConverged(HexabotError):
    """A numeric IK solver stopped before its tolerance (residual, tolerance in m)."""

    kind = "not_converged"


class NoClosedForm(HexabotError):
    """The analytic IK needs a leg with the report's structure."""

    kind = "no_closed_form"


class NearSingular(HexabotError):
    """A foot path whose IK reference comes within the |det J| threshold or crosses a
    singular locus (``t`` in s, ``target`` in the scenario's length unit, ``reason``)."""

    kind = "near_singular"


class Infeasible(HexabotError):
    """A walk whose samples violate reach, joint limits, rates or singularity margins."""

    kind = "infeasible"


__all__ = [
    "HexabotError",
    "BadInput",
    "OutsideLimits",
    "Unreachable",
    "NotConverged",
    "NoClosedForm",
    "NearSingular",
    "Infeasible",
]
