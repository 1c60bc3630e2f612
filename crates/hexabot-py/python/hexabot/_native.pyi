"""Type stubs of ``hexabot._native``: the library on numpy arrays, SI units.

Shapes: ``n`` joints, ``F`` DH frames (joints and fixed rows), ``N`` configurations of a
batch. Every per-configuration call takes ``q`` of shape (n,) and returns one result, or
(N, n) and returns the results stacked along a first axis of length N (the GIL released).
Inputs: lists, tuples or arrays of real numbers (float64, or an integer dtype). A wrong
shape or dtype, a non-finite value or one beyond the numeric domain (|q| ≤ 1e6 rad)
raises ``hexabot.BadInput`` (a ``ValueError``) naming the joint and, for a batch, the row.
"""

from typing import Any, Dict, List, Optional, Sequence, Tuple, Union

import numpy as np
from numpy.typing import ArrayLike, NDArray

__version__: str

class Leg:
    """A validated leg: a modified (Khalil) DH table with joint kinds, limits, inertias."""

    @staticmethod
    def default() -> "Leg":
        """The report's leg: r0 = 0.020 m, L1 = 0.050 m, L2 = 0.090 m, L3 = 0.140 m, with
        the seed's link masses (docs/conventions.md)."""
    @staticmethod
    def from_toml(path: Union[str, Any]) -> "Leg":
        """A leg from a leg file (TOML, docs/formats/leg-file.md) through the command's
        reader: lengths in the file's ``length_unit``, angles in its ``angle_unit``,
        converted to SI. Raises ``BadInput`` with ``file``, ``field`` and ``value``, or
        ``FileNotFoundError``/``OSError``."""
    @staticmethod
    def from_dh(
        rows: Union[Sequence[Dict[str, Any]], ArrayLike],
        kinds: Optional[Sequence[str]] = None,
        name: str = "leg",
        gravity: Optional[Sequence[float]] = None,
    ) -> "Leg":
        """A leg from DH rows, frame 1 first: a list of dicts with keys ``name``, ``joint``
        (``revolute`` | ``prismatic`` | ``fixed``; default revolute), ``d``, ``alpha``,
        ``r``, ``theta`` (m, rad), optional ``limits`` (lower, upper; rad or m), ``mass``
        (kg), ``com`` (m), ``inertia`` (3×3 about the com, kg·m²), ``armature``,
        ``friction_viscous``, ``friction_coulomb``; or an (F, 4) array of (d, alpha, r,
        theta) with ``kinds``, one word per row. ``gravity`` in frame 0, m/s² (default
        (0, 0, −9.81)). Raises ``BadInput`` naming the frame and field."""
    @property
    def name(self) -> str:
        """The leg's name."""
    @property
    def n(self) -> int:
        """Number of joints."""
    @property
    def names(self) -> List[str]:
        """The joints' frame names, in joint order."""
    @property
    def frame_names(self) -> List[str]:
        """Every DH frame's name in table order (the rows of ``frames``)."""
    @property
    def kinds(self) -> List[str]:
        """Each joint's kind: ``revolute`` or ``prismatic``."""
    @property
    def limits(self) -> List[Optional[Tuple[float, float]]]:
        """Each joint's inclusive (lower, upper) limits, rad or m, or None."""
    @property
    def standing(self) -> List[float]:
        """The standing configuration, rad: (30°, 20°, −110°) when within the limits."""
    @property
    def lengths(self) -> Optional[Tuple[float, float, float, float]]:
        """(r0, L1, L2, L3) in m when the leg has the report's structure, else None."""
    def fk(self, q: ArrayLike) -> NDArray[np.float64]:
        """The foot's pose in frame 0 as a 4×4 homogeneous transform (translation in m):
        (4, 4), or (N, 4, 4)."""
    def frames(self, q: ArrayLike) -> NDArray[np.float64]:
        """Every DH frame's pose in frame 0: (F, 4, 4), or (N, F, 4, 4)."""
    def foot(self, q: ArrayLike) -> NDArray[np.float64]:
        """The foot's position in frame 0, m: (3,), or (N, 3). A batch of a leg with the
        report's structure runs through the library's SIMD batch path (equal to the
        one-configuration call to rounding, ≤ 1e-15 m)."""
    def jacobian(self, q: ArrayLike) -> NDArray[np.float64]:
        """The position Jacobian ∂foot/∂q in frame 0, m/rad (m/m for a prismatic joint):
        (3, n), or (N, 3, n)."""
    def geometric_jacobian(self, q: ArrayLike) -> NDArray[np.float64]:
        """The geometric Jacobian in frame 0, linear rows (m/rad) over angular rows
        (rad/rad): (6, n), or (N, 6, n)."""
    def det_j(self, q: ArrayLike) -> Union[float, NDArray[np.float64]]:
        """det J of the 3×3 position Jacobian, m³ (−L2·L3·sin q3·ρ on the report's leg):
        a float, or (N,). Raises ``BadInput`` unless the leg has three joints."""
    def foot_jacobian(
        self,
        q: ArrayLike,
        out: Optional[Tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]] = None,
    ) -> Tuple[NDArray[np.float64], NDArray[np.float64], Union[float, NDArray[np.float64]]]:
        """Foot (m), position Jacobian (m/rad) and det J (m³) together through the
        library's batch path: (3,), (3, 3), float, or (N, 3), (N, 3, 3), (N,). Needs the
        report's structure (``NoClosedForm`` otherwise). ``out``: for a batch, three
        float64 arrays of shapes (N, 3), (N, 3, 3), (N,), writeable, C-contiguous and
        sharing no memory with ``q`` or each other, written in place and returned (no
        allocation: a loop over batches reuses them); ``BadInput`` before anything is
        written otherwise."""
    def singularity(
        self, q: ArrayLike, knee_angle: Optional[float] = None, coxa_distance: Optional[float] = None
    ) -> Union[Dict[str, Any], List[Dict[str, Any]]]:
        """The classification as the ``singularity`` object of ``hexabot jacobian --json``,
        in SI: ``singular``, ``rank``, ``sigma_min`` (m/rad), ``det`` (m³), ``loci`` (the
        names approached) and ``distances`` (each locus's ``distance`` in rad or m, with
        ``distance_unit``, ``on``, ``near``). Near means within ``knee_angle`` rad
        (default 5°) or ``coxa_distance`` m (default 0.005). A list for a batch."""
    def ik(
        self,
        target: ArrayLike,
        method: str = "analytic",
        seed: Optional[ArrayLike] = None,
        q1_if_free: float = 0.0,
        tolerance: Optional[float] = None,
        max_iterations: Optional[int] = None,
    ) -> Dict[str, Any]:
        """Inverse kinematics of the foot position ``target`` (m, frame 0).

        ``analytic`` without a seed: every closed-form branch; for a target (3,): ``q``
        (k, 3) rad, ``branches`` (k names), ``within_limits`` (k,), ``residual`` (k,) m,
        ``q1_free``; for targets (N, 3): ``q`` (N, 4, 3) in the order of ``branches``
        (front_knee_up, front_knee_down, back_knee_up, back_knee_down), ``valid`` (N, 4)
        (False where a branch does not reach; those entries are 0), ``within_limits``,
        ``residual``. Raises ``Unreachable`` (distance, min_reach, max_reach in m) for one
        target. ``lm``, ``newton``, ``gradient``, or ``analytic`` with a seed: one solution
        from ``seed`` (rad; default ``standing``): ``q`` (n,) or (N, n), ``residual`` (m),
        ``iterations``, ``within_limits``, ``branch``; ``tolerance`` in m (default 1e-9).
        Raises ``NotConverged`` (residual, iterations, tolerance, q) or ``OutsideLimits``."""
    def rnea(self, q: ArrayLike, qd: ArrayLike, qdd: ArrayLike) -> NDArray[np.float64]:
        """Inverse dynamics (recursive Newton–Euler): τ = M q̈ + C q̇ + g − friction, N·m
        (N for prismatic joints), from q (rad), q̇ (rad/s), q̈ (rad/s²) of one shape:
        (n,) or (N, n). Raises ``BadInput`` for a leg without inertia."""
    def aba(self, q: ArrayLike, qd: ArrayLike, tau: ArrayLike) -> NDArray[np.float64]:
        """Forward dynamics (articulated-body algorithm): q̈ (rad/s²) under τ (N·m)."""
    def mass_matrix(self, q: ArrayLike) -> NDArray[np.float64]:
        """The joint-space mass matrix M(q), kg·m²: (n, n), or (N, n, n)."""
    def gravity(self, q: ArrayLike) -> NDArray[np.float64]:
        """The gravity torques g(q), N·m, in M q̈ + C q̇ + g = τ: (n,), or (N, n)."""
    def coriolis(self, q: ArrayLike, qd: ArrayLike) -> NDArray[np.float64]:
        """The Coriolis and centrifugal torques C(q, q̇) q̇, N·m: (n,), or (N, n)."""
    def energies(
        self, q: ArrayLike, qd: ArrayLike
    ) -> Tuple[Union[float, NDArray[np.float64]], Union[float, NDArray[np.float64]]]:
        """(kinetic, potential) energy, J (potential zero at frame 0's origin)."""
    def to_urdf(self, kp: float = 8.0, kv: float = 0.15, torque_limit: float = 1.5) -> str:
        """The leg as URDF text, as ``hexabot export --format urdf`` writes it (servo
        gains kp in N·m/rad, kv in N·m·s/rad, torque_limit in N·m)."""
    def to_mjcf(self, kp: float = 8.0, kv: float = 0.15, torque_limit: float = 1.5) -> str:
        """The leg as MuJoCo MJCF text with position servos, as ``hexabot export
        --format mjcf`` writes it."""

class Robot:
    """The six-legged robot: six legs mounted on a body."""

    @staticmethod
    def default() -> "Robot":
        """The embedded default robot (models/hexabot.toml): six seed legs."""
    @staticmethod
    def from_toml(path: Union[str, Any]) -> "Robot":
        """A robot from a robot file (TOML, docs/formats/robot-file.md; its leg files
        relative to it) through the command's reader, converted to SI. Raises
        ``BadInput`` with ``file``, ``field`` and ``value``, or
        ``FileNotFoundError``/``OSError``."""
    @property
    def name(self) -> str:
        """The robot's name."""
    @property
    def legs(self) -> List[str]:
        """The legs' short names, the order of every (6, …) result."""
    def pose(
        self, translate: Sequence[float] = (0.0, 0.0, 0.0), rpy: Sequence[float] = (0.0, 0.0, 0.0)
    ) -> NDArray[np.float64]:
        """The joint angles (rad), (6, 3), that keep the feet where they stand while the
        body moves by ``translate`` (m) and turns by roll, pitch, yaw (rad). Raises
        ``Unreachable`` whose ``legs`` maps each failing leg to its reason."""
    def to_urdf(
        self, kp: float = 8.0, kv: float = 0.15, torque_limit: float = 1.5, friction: float = 1.0, link_contacts: bool = False
    ) -> str:
        """The robot as URDF text (as ``hexabot export --robot --format urdf``); servo
        ``kp`` N·m/rad, ``kv`` N·m·s/rad, ``torque_limit`` N·m."""
    def to_mjcf(
        self, kp: float = 8.0, kv: float = 0.15, torque_limit: float = 1.5, friction: float = 1.0, link_contacts: bool = False
    ) -> str:
        """The robot as MuJoCo MJCF text (as ``hexabot export --robot --format mjcf``):
        floating base, 18 position servos (``kp`` N·m/rad, ``kv`` N·m·s/rad,
        ``torque_limit`` N·m), a floor with friction μ = ``friction``, feet–floor contacts
        (every link with ``link_contacts``), a ``standing`` keyframe."""
    def walk(
        self,
        gait: Optional[str] = None,
        swing: Optional[str] = None,
        speed: Optional[float] = None,
        lateral: Optional[float] = None,
        yaw_rate: Optional[float] = None,
        duration: Optional[float] = None,
        keep: int = 10,
        *,
        scenario: Union[str, Any, Dict[str, Any], None] = None,
    ) -> Dict[str, Any]:
        """Walk at ``speed`` m/s forward (default 0.05), ``lateral`` m/s, ``yaw_rate``
        rad/s for ``duration`` s (default 4.0), or as the walk scenario ``scenario``
        says (a walk scenario file's path, ``walks/*.toml``, or a dict of its keys, read
        by the command's reader: its segments, units, gait, swing, step height and cycle
        time, as ``hexabot walk --scenario FILE``; ``speed``, ``lateral``, ``yaw_rate``
        and ``duration`` are then refused, ``gait`` and ``swing`` override the file's).
        Gait ``tripod`` (default) | ``ripple`` | ``wave`` | ``tetrapod``, swing
        ``ellipse`` (default) | ``bezier`` | ``cycloid``; at 1 kHz, sampling every
        ``keep``-th tick. Returns
        ``samples`` (arrays keyed by the walk's samples.csv column names without units,
        the command's columns with lengths in m: ``t`` (s), ``body_x``, ``body_y``,
        ``body_z`` (m), ``body_roll``, ``body_pitch``, ``body_yaw`` (rad),
        ``<leg>_q<j>`` (rad), ``<leg>_qd<j>`` (rad/s), ``<leg>_foot_x`` … (m),
        ``<leg>_contact`` (bool), ``com_x``, ``com_y`` (m), ``support_vertices``,
        ``margin`` (m)), ``units`` and ``summary`` (the walk's summary.json structure,
        lengths in m: ``gait``, ``ticks``, ``distance_travelled``, ``displacement``,
        ``final_heading`` rad, ``min_margin`` {``value`` m, ``t`` s}, ``infeasible``, …).
        Raises ``BadInput`` (a file's with ``file``, ``field``, ``value``),
        ``FileNotFoundError``, or ``Infeasible``
        when samples violate reach, limits, rates or the singularity margins."""

def simulate(scenario: Union[str, Any, Dict[str, Any]], *, base: Optional[Any] = None) -> Dict[str, Any]:
    """The leg experiment of ``hexabot simulate`` (see ``hexabot.simulate``, which wraps
    this dict in a ``Simulation``): ``samples``, ``units``, ``summary``, ``name``."""
