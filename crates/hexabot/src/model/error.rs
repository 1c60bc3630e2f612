//! Errors of model construction and of calls that take joint values from outside.
//!
//! Every variant carries the offending numbers (SI units: m, rad) and the name of the
//! frame or the index of the joint, so that a caller can print a message that says what
//! was wrong without guessing.

use alloc::string::String;
use thiserror::Error;

/// Why a leg model could not be built, or why a joint vector does not fit it.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum ModelError {
    /// The DH table has no rows.
    #[error("the DH table is empty: a leg needs at least one [[frame]]")]
    EmptyTable,
    /// A DH parameter is NaN or infinite.
    #[error("frame {frame} ('{name}'): {field} = {value} is not a finite number")]
    NonFiniteParameter {
        /// 1-based row index in the DH table.
        frame: usize,
        /// Frame name.
        name: String,
        /// Parameter name (`d`, `alpha`, `r`, `theta`, `limits`).
        field: &'static str,
        /// The value found.
        value: f64,
    },
    /// A DH parameter is finite but beyond the numeric domain
    /// ([`MAX_LENGTH`](crate::model::domain::MAX_LENGTH) m for `d`, `r`;
    /// [`MAX_ANGLE`](crate::model::domain::MAX_ANGLE) rad for `alpha`, `theta`).
    #[error("frame {frame} ('{name}'): {field} = {value:e} {unit} is beyond the numeric domain |{field}| ≤ {bound:e} {unit}")]
    ParameterOutOfDomain {
        /// 1-based row index in the DH table.
        frame: usize,
        /// Frame name.
        name: String,
        /// Parameter name (`d`, `alpha`, `r`, `theta`).
        field: &'static str,
        /// The value found (m or rad).
        value: f64,
        /// The bound (m or rad).
        bound: f64,
        /// `m` or `rad`.
        unit: &'static str,
    },
    /// More rows or joints than the fixed-size results hold.
    #[error(
        "the DH table has {frames} frames and {joints} joints: a leg model holds at most {max_frames} frames and {max_joints} joints"
    )]
    OverCapacity {
        /// Rows in the table.
        frames: usize,
        /// Joints (revolute and prismatic rows) in the table.
        joints: usize,
        /// [`MAX_FRAMES`](crate::model::domain::MAX_FRAMES).
        max_frames: usize,
        /// [`MAX_JOINTS`](crate::model::domain::MAX_JOINTS).
        max_joints: usize,
    },
    /// Joint limits with lower > upper.
    #[error("frame {frame} ('{name}'): limits [{lower}, {upper}] have lower > upper")]
    InvertedLimits {
        /// 1-based row index.
        frame: usize,
        /// Frame name.
        name: String,
        /// Lower limit (rad or m).
        lower: f64,
        /// Upper limit (rad or m).
        upper: f64,
    },
    /// Limits given on a fixed row, which has no joint variable.
    #[error("frame {frame} ('{name}'): a fixed frame has no joint, so it cannot have limits")]
    LimitsOnFixed {
        /// 1-based row index.
        frame: usize,
        /// Frame name.
        name: String,
    },
    /// Two frames share a name.
    #[error("frame {frame}: the name '{name}' is used by an earlier frame")]
    DuplicateName {
        /// 1-based row index.
        frame: usize,
        /// Repeated name.
        name: String,
    },
    /// A frame name is empty.
    #[error("frame {frame}: the name is empty")]
    EmptyName {
        /// 1-based row index.
        frame: usize,
    },
    /// A joint vector has the wrong length.
    #[error("expected {expected} joint values, got {got}")]
    JointCount {
        /// Number of joints in the model.
        expected: usize,
        /// Number of values given.
        got: usize,
    },
    /// A joint value is NaN or infinite.
    #[error("joint {joint} ('{name}'): value {value} is not a finite number")]
    NonFiniteJoint {
        /// 1-based joint index.
        joint: usize,
        /// Name of the joint's frame.
        name: String,
        /// The value found.
        value: f64,
    },
    /// A joint value is finite but beyond the numeric domain
    /// ([`MAX_ANGLE`](crate::model::domain::MAX_ANGLE) rad for a revolute joint,
    /// [`MAX_LENGTH`](crate::model::domain::MAX_LENGTH) m for a prismatic one).
    #[error("joint {joint} ('{name}'): value {value:e} {unit} is beyond the numeric domain |q| ≤ {bound:e} {unit}")]
    JointOutOfDomain {
        /// 1-based joint index.
        joint: usize,
        /// Name of the joint's frame.
        name: String,
        /// The value found (rad or m).
        value: f64,
        /// The bound (rad or m).
        bound: f64,
        /// `rad` or `m`.
        unit: &'static str,
    },
    /// A joint rate, acceleration or effort is not finite or beyond
    /// [`MAX_JOINT_INPUT`](crate::model::domain::MAX_JOINT_INPUT).
    #[error("{quantity} of joint {joint} ('{name}'): value {value:e} is not a finite number within the numeric domain |{quantity}| ≤ {bound:e} (SI)")]
    JointInputOutOfDomain {
        /// `qd`, `qdd` or `tau`.
        quantity: &'static str,
        /// 1-based joint index.
        joint: usize,
        /// Name of the joint's frame.
        name: String,
        /// The value found (SI).
        value: f64,
        /// The bound (SI).
        bound: f64,
    },
    /// A joint value lies outside its (inclusive) limits.
    #[error("joint {joint} ('{name}'): value {value} is outside the limits [{lower}, {upper}]")]
    OutsideLimits {
        /// 1-based joint index.
        joint: usize,
        /// Name of the joint's frame.
        name: String,
        /// The value found (rad or m).
        value: f64,
        /// Lower limit (rad or m).
        lower: f64,
        /// Upper limit (rad or m).
        upper: f64,
    },
    /// A frame's inertial parameters are not those of a real body.
    #[error("frame {frame} ('{name}'): {problem}")]
    Inertial {
        /// 1-based row index.
        frame: usize,
        /// Frame name.
        name: String,
        /// What is wrong, with the numbers (SI).
        problem: InertialProblem,
    },
    /// Friction or armature is negative or not finite.
    #[error("frame {frame} ('{name}'): {field} = {value} must be a finite number ≥ 0 (SI)")]
    NegativeJointParameter {
        /// 1-based row index.
        frame: usize,
        /// Frame name.
        name: String,
        /// `friction_viscous`, `friction_coulomb` or `armature`.
        field: &'static str,
        /// The value found (SI).
        value: f64,
    },
    /// Friction or armature given on a fixed row, which has no joint.
    #[error("frame {frame} ('{name}'): a fixed frame has no joint, so it cannot have {field}")]
    JointParameterOnFixed {
        /// 1-based row index.
        frame: usize,
        /// Frame name.
        name: String,
        /// `friction_viscous`, `friction_coulomb` or `armature`.
        field: &'static str,
    },
    /// The gravity vector is not finite.
    #[error("gravity = [{:e}, {:e}, {:e}] m/s² is not finite or beyond the numeric domain |g| ≤ {:e} m/s² per axis", gravity[0], gravity[1], gravity[2], crate::model::domain::MAX_GRAVITY)]
    NonFiniteGravity {
        /// The vector found, m/s² in frame 0.
        gravity: [f64; 3],
    },
    /// Dynamics need every joint to move some inertia about its own axis.
    #[error(
        "joint {joint} ('{name}') moves no inertia about its axis (kg·m² or kg = {inertia:e}): give its link a mass and inertia, or the joint an armature"
    )]
    NoInertia {
        /// 1-based joint index.
        joint: usize,
        /// Name of the joint's frame.
        name: String,
        /// The link's own inertia about the joint axis (kg·m²) or mass (kg), plus armature.
        inertia: f64,
    },
    /// A dynamics result overflowed (the state's numbers are too large for f64).
    #[error("{quantity} is not finite for this state (joint speeds or accelerations too large)")]
    NonFiniteResult {
        /// Which result: `tau`, `qdd`, `mass_matrix`, ….
        quantity: &'static str,
    },
    /// A matrix given to a singular-value decomposition has a non-finite entry, or the
    /// decomposition did not converge within its iteration cap.
    #[error("the singular values of the {rows}×{cols} {matrix} cannot be computed: {reason}")]
    SingularValues {
        /// Which matrix, e.g. `Jacobian`.
        matrix: &'static str,
        /// Rows.
        rows: usize,
        /// Columns.
        cols: usize,
        /// `a non-finite entry` or `no convergence in N iterations`.
        reason: &'static str,
    },
    /// The fixed-size dynamics support chains up to a number of joints.
    #[error("dynamics support up to {max} joints; this leg has {dof}")]
    TooManyJoints {
        /// Joints in the leg.
        dof: usize,
        /// Largest supported number.
        max: usize,
    },
}

/// Why mass, centre of mass and inertia tensor cannot be a real body (SI units).
#[derive(Debug, Clone, Copy, PartialEq, Error)]
pub enum InertialProblem {
    /// Mass negative or not finite.
    #[error("mass = {mass:e} kg must be a finite number ≥ 0")]
    Mass {
        /// The mass found, kg.
        mass: f64,
    },
    /// The centre of mass is not finite.
    #[error("com = [{}, {}, {}] m is not finite", com[0], com[1], com[2])]
    NonFiniteCom {
        /// The centre of mass found, m.
        com: [f64; 3],
    },
    /// The inertia tensor has a non-finite entry.
    #[error("the inertia tensor has an entry that is not finite or beyond the numeric domain (≤ MAX_MASS·MAX_LENGTH² = 1e18 kg·m²)")]
    NonFiniteInertia,
    /// The inertia tensor has a negative principal moment.
    #[error("the inertia tensor is not positive semi-definite: principal moment {eigenvalue:e} kg·m² < 0")]
    NotPositive {
        /// The most negative eigenvalue, kg·m².
        eigenvalue: f64,
    },
    /// The principal moments break the triangle inequality I_a + I_b ≥ I_c.
    #[error(
        "principal moments {:e}, {:e}, {:e} kg·m² break the triangle inequality ({:e} + {:e} < {:e}): no real body has them",
        moments[0], moments[1], moments[2], moments[0], moments[1], moments[2]
    )]
    Triangle {
        /// Principal moments, ascending, kg·m².
        moments: [f64; 3],
    },
    /// A mass, a centre of mass or box extents beyond the numeric domain
    /// ([`MAX_MASS`](crate::model::domain::MAX_MASS),
    /// [`MAX_LENGTH`](crate::model::domain::MAX_LENGTH)).
    #[error("{what} = {value:e} {unit} is beyond the numeric domain ≤ {bound:e} {unit}")]
    OutOfDomain {
        /// `mass`, `com` or `box`.
        what: &'static str,
        /// The value found (its largest magnitude for a vector).
        value: f64,
        /// The bound.
        bound: f64,
        /// `kg` or `m`.
        unit: &'static str,
    },
    /// Box extents negative or not finite.
    #[error("box = [{}, {}, {}] m must be finite numbers ≥ 0", extents[0], extents[1], extents[2])]
    BoxExtents {
        /// The extents found, m.
        extents: [f64; 3],
    },
}
