//! The whole robot: six legs mounted on a body ([`HexapodModel`]) and its state.
//!
//! The body frame has x forward, y to the left and z up, its origin at the middle of the
//! body at the height of the hips. Each leg's base frame (its DH frame 0) sits on the body
//! at the pose `body_from_leg_base`: a mount point and a yaw that points the leg's x0 axis
//! outwards (`docs/conventions.md`, "The robot"). Legs are named by [`LegId`]
//! (left/right × front/middle/rear) and stored in a [`PerLeg`] array in `LegId` order.
//!
//! A [`HexapodSpec`] is plain data in SI units; [`HexapodModel::new`] (`build.rs`) checks it once
//! (every leg present once, three revolute joints of the report's structure, finite mount
//! poses, a positive mass, an outline polygon, a standing pose that the legs reach inside
//! their limits and away from singularities) and is immutable afterwards.

use crate::kinematics::geometry::LegGeometry;
use crate::kinematics::singularity::Tolerance;
use crate::math;
use crate::model::LegModel;
use alloc::{format, string::String, vec::Vec};
use core::ops::{Index, IndexMut};
use nalgebra::{IsometryMatrix3, Rotation3, Translation3, Vector2, Vector3};
use thiserror::Error;

/// One of the six legs. Order (and index in [`PerLeg`]): LF, LM, LR, RF, RM, RR.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum LegId {
    /// Left front.
    LeftFront,
    /// Left middle.
    LeftMiddle,
    /// Left rear.
    LeftRear,
    /// Right front.
    RightFront,
    /// Right middle.
    RightMiddle,
    /// Right rear.
    RightRear,
}

impl LegId {
    /// All six legs in index order.
    pub const ALL: [LegId; 6] = [
        LegId::LeftFront,
        LegId::LeftMiddle,
        LegId::LeftRear,
        LegId::RightFront,
        LegId::RightMiddle,
        LegId::RightRear,
    ];

    /// Index 0..6 in [`PerLeg`].
    pub fn index(self) -> usize {
        self as usize
    }

    /// Short name used in files and column headers: `lf lm lr rf rm rr`.
    ///
    /// ```
    /// assert_eq!(hexabot::LegId::RightMiddle.short(), "rm");
    /// ```
    pub fn short(self) -> &'static str {
        ["lf", "lm", "lr", "rf", "rm", "rr"][self.index()]
    }

    /// Words, e.g. `left front`.
    pub fn describe(self) -> &'static str {
        [
            "left front",
            "left middle",
            "left rear",
            "right front",
            "right middle",
            "right rear",
        ][self.index()]
    }

    /// Parse a short name (`lf`, …, `rr`).
    ///
    /// ```
    /// assert_eq!(hexabot::LegId::from_short("lr"), Some(hexabot::LegId::LeftRear));
    /// assert_eq!(hexabot::LegId::from_short("xx"), None);
    /// ```
    pub fn from_short(s: &str) -> Option<LegId> {
        LegId::ALL.into_iter().find(|l| l.short() == s)
    }
}

impl core::fmt::Display for LegId {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.write_str(self.short())
    }
}

/// One value per leg, indexed by [`LegId`].
///
/// ```
/// use hexabot::{LegId, PerLeg};
/// let p = PerLeg::from_fn(|l| l.index() * 10);
/// assert_eq!(p[LegId::LeftRear], 20);
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct PerLeg<T>(pub [T; 6]);

impl<T> PerLeg<T> {
    /// Build from a function of the leg.
    pub fn from_fn(mut f: impl FnMut(LegId) -> T) -> Self {
        PerLeg(core::array::from_fn(|i| f(LegId::ALL[i])))
    }
    /// Apply `f` to every value.
    pub fn map<U>(&self, mut f: impl FnMut(LegId, &T) -> U) -> PerLeg<U> {
        PerLeg(core::array::from_fn(|i| f(LegId::ALL[i], &self.0[i])))
    }
    /// `(leg, value)` pairs in leg order.
    pub fn iter(&self) -> impl Iterator<Item = (LegId, &T)> {
        LegId::ALL.into_iter().zip(self.0.iter())
    }
}

impl<T> Index<LegId> for PerLeg<T> {
    type Output = T;
    fn index(&self, leg: LegId) -> &T {
        &self.0[leg.index()]
    }
}

impl<T> IndexMut<LegId> for PerLeg<T> {
    fn index_mut(&mut self, leg: LegId) -> &mut T {
        &mut self.0[leg.index()]
    }
}

/// The body as plain data, SI.
#[derive(Debug, Clone, PartialEq)]
pub struct BodySpec {
    /// Outline polygon in the body's x-y plane, m (for drawing; at least 3 vertices).
    pub outline_in_body: Vec<Vector2<f64>>,
    /// Mass of the whole robot, body and legs together, kg. The body's own share is this
    /// minus the legs' links ([`crate::hexapod::mass::body_inertial`]).
    pub mass: f64,
    /// Centre of mass of the whole robot in the body frame at the standing pose, m (the
    /// static margin's point; the body's own centre of mass is derived from it).
    pub com_in_body: Vector3<f64>,
    /// Height of the body's box, m: the box spans the outline's bounding rectangle and
    /// this height, centred on the hip plane (the exports' geometry, the body's inertia).
    pub thickness: f64,
}

/// One leg on the body, as plain data.
#[derive(Debug, Clone, PartialEq)]
pub struct MountedLegSpec {
    /// Which leg.
    pub id: LegId,
    /// A free label (e.g. the leg file's name); the id names the leg in outputs.
    pub name: String,
    /// The leg's kinematic model (three revolute joints, the report's structure).
    pub model: LegModel,
    /// Pose of the leg's base frame (DH frame 0) in the body frame, m.
    pub body_from_leg_base: IsometryMatrix3<f64>,
    /// Neutral standing foot position in the body's x-y plane, m (its z is
    /// `-body_height`: the feet stand on flat ground under a level body).
    pub neutral_foot_xy_in_body: Vector2<f64>,
}

/// Limits that a walk must respect beyond the legs' joint limits.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HexapodLimits {
    /// Largest joint speed of each of the three joints, rad/s.
    pub joint_rate: Vector3<f64>,
    /// Minimum distance from the legs' singular loci (knee angle rad, coxa-axis distance m).
    pub singularity: Tolerance,
}

impl Default for HexapodLimits {
    /// 8 rad/s on every joint (a hobby servo at 6 V: 0.13 s per 60°); 10° and 20 mm from singular loci.
    fn default() -> Self {
        HexapodLimits {
            joint_rate: Vector3::repeat(8.0),
            singularity: Tolerance {
                knee_angle: 10f64.to_radians(),
                coxa_distance: 0.020,
            },
        }
    }
}

/// The robot as plain data, SI units.
#[derive(Debug, Clone, PartialEq)]
pub struct HexapodSpec {
    /// Robot name.
    pub name: String,
    /// The body.
    pub body: BodySpec,
    /// Six legs, each [`LegId`] exactly once, in any order.
    pub legs: Vec<MountedLegSpec>,
    /// Height of the body frame's origin above flat ground when standing, m.
    pub body_height: f64,
    /// Joint-rate limits and singularity margins for walks.
    pub limits: HexapodLimits,
}

/// A leg on the validated robot.
#[derive(Debug, Clone, PartialEq)]
pub struct RobotLeg {
    /// Which leg.
    pub id: LegId,
    /// A free label.
    pub name: String,
    /// The leg's kinematic model.
    pub model: LegModel,
    /// Its closed-form geometry (every robot leg has the report's structure).
    pub geometry: LegGeometry,
    /// Pose of the leg's base frame in the body frame, m.
    pub body_from_leg_base: IsometryMatrix3<f64>,
    /// Inverse of `body_from_leg_base`.
    pub leg_base_from_body: IsometryMatrix3<f64>,
    /// Neutral standing foot position in the body frame, m.
    pub neutral_foot_in_body: Vector3<f64>,
}

impl RobotLeg {
    /// Closed-form IK of one robot leg for a foot target in its base frame (m): the branch
    /// nearest `seed` (rad) that lies within the joint limits.
    ///
    /// ```
    /// let robot = hexabot::HexapodModel::default_robot();
    /// let leg = robot.leg(hexabot::LegId::LeftMiddle);
    /// let q = leg.ik_seeded(&nalgebra::Vector3::new(0.15, 0.0, -0.1),
    ///                                           &nalgebra::Vector3::new(0.0, 0.3, -1.7)).unwrap();
    /// assert!((leg.geometry.foot_position(&q) - nalgebra::Vector3::new(0.15, 0.0, -0.1)).norm() < 1e-12);
    /// ```
    pub fn ik_seeded(
        &self,
        target_in_base: &Vector3<f64>,
        seed: &Vector3<f64>,
    ) -> Result<Vector3<f64>, crate::ik::IkError> {
        let set = crate::ik::solve_all(&self.geometry, &crate::ik::limits3(&self.model), target_in_base, seed.x)?;
        let best = set.nearest(seed);
        match best.binding_limit {
            Some(violation) => Err(crate::ik::IkError::OutsideLimits {
                branch: best.branch,
                violation,
            }),
            None => Ok(best.q),
        }
    }

    /// The standing configuration's seed: the hip pointing at the target, femur a little up,
    /// the knee bent down (front coxa branch, knee above the femur–foot line).
    pub fn standing_seed(target_in_base: &Vector3<f64>) -> Vector3<f64> {
        Vector3::new(math::atan2(target_in_base.y, target_in_base.x), 0.3, -1.7)
    }

    /// [`RobotLeg::ik_seeded`] with the standing seed.
    pub fn ik(&self, target_in_base: &Vector3<f64>) -> Result<Vector3<f64>, crate::ik::IkError> {
        self.ik_seeded(target_in_base, &Self::standing_seed(target_in_base))
    }
}

/// A validated robot. Build with [`HexapodModel::new`] or [`HexapodModel::default_robot`].
#[derive(Debug, Clone, PartialEq)]
pub struct HexapodModel {
    pub(super) name: String,
    pub(super) body: BodySpec,
    pub(super) legs: PerLeg<RobotLeg>,
    pub(super) body_height: f64,
    pub(super) limits: HexapodLimits,
}

/// What changes while the robot moves: the body's pose in the world and 18 joint angles.
///
/// The world frame has z up and the flat ground at z = 0.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HexapodState {
    /// Pose of the body frame in the world, m.
    pub world_from_body: IsometryMatrix3<f64>,
    /// Joint angles (q1, q2, q3) of every leg, rad.
    pub q: PerLeg<Vector3<f64>>,
}

/// Why a robot spec is not a valid robot.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum RobotError {
    /// A leg id is missing.
    #[error("leg {0} ({desc}) is missing: a hexapod needs all six legs", desc = .0.describe())]
    MissingLeg(LegId),
    /// A leg id appears twice.
    #[error("leg {0} ({desc}) is given twice", desc = .0.describe())]
    DuplicateLeg(LegId),
    /// A leg does not have the report's three-revolute structure.
    #[error("leg {leg}: the leg model '{model}' does not have the report's structure (revolute hip about z0, femur and tibia in a vertical plane, fixed foot); the robot's closed-form kinematics need it")]
    NotReportStructure {
        /// Which leg.
        leg: LegId,
        /// The leg model's name.
        model: String,
    },
    /// A number is NaN or infinite.
    #[error("{what} = {value:e} is not a finite number inside the numeric domain ±1e6 (SI)")]
    NonFinite {
        /// Which quantity (with unit).
        what: String,
        /// The value found.
        value: f64,
    },
    /// The mass is not positive.
    #[error("body mass = {0} kg must be positive")]
    NonPositiveMass(f64),
    /// The legs' links weigh as much as the whole robot or more: no mass is left for the body.
    #[error("body mass = {total} kg is the whole robot's, but the six legs' links alone weigh {legs} kg: the body's own share must be positive")]
    LegsOutweighRobot {
        /// The whole robot's mass (the file's), kg.
        total: f64,
        /// The sum of the legs' link masses, kg.
        legs: f64,
    },
    /// The body's thickness is not positive.
    #[error("body thickness = {0} m must be positive")]
    NonPositiveThickness(f64),
    /// The body height is not positive.
    #[error("body height = {0} m must be positive")]
    NonPositiveHeight(f64),
    /// A joint-rate limit is not positive.
    #[error("joint-rate limit of joint {joint} = {value} rad/s must be positive")]
    NonPositiveRate {
        /// 1-based joint index.
        joint: usize,
        /// The value found, rad/s.
        value: f64,
    },
    /// A singularity margin is outside its range: the knee-angle margin in [0, π/2) rad (no
    /// configuration is farther than π/2 from sin a3 = 0), the coxa distance ≥ 0 m.
    #[error("{what} = {value} {unit} is outside its range [{min}, {max}) {unit}")]
    SingularityMargin {
        /// Which margin.
        what: &'static str,
        /// The value found, in `unit`.
        value: f64,
        /// Smallest allowed value.
        min: f64,
        /// Bound the value must stay below.
        max: f64,
        /// `rad` or `m`.
        unit: &'static str,
    },
    /// The outline has fewer than three vertices or no area.
    #[error(
        "the body outline needs at least 3 vertices enclosing an area; got {vertices} vertices, area {area_m2} m²"
    )]
    DegenerateOutline {
        /// Number of vertices.
        vertices: usize,
        /// Enclosed area, m².
        area_m2: f64,
    },
    /// The neutral standing foot of a leg cannot be reached inside limits and margins.
    #[error("leg {leg}: the neutral standing foot ({x_m:.4}, {y_m:.4}, {z_m:.4}) m in the body frame is not a good standing pose: {reason}")]
    BadStandingPose {
        /// Which leg.
        leg: LegId,
        /// Foot in the body frame, m.
        x_m: f64,
        /// Foot in the body frame, m.
        y_m: f64,
        /// Foot in the body frame, m.
        z_m: f64,
        /// What is wrong (reach, limits, singularity), with numbers.
        reason: String,
    },
    /// A joint value of a state is outside its joint's limits.
    #[error("leg {leg} ({desc}) joint {joint} = {value} rad is outside its limits [{lower}, {upper}] rad", desc = .leg.describe())]
    JointOutsideLimits {
        /// Which leg.
        leg: LegId,
        /// 1-based joint index.
        joint: usize,
        /// The value given, rad.
        value: f64,
        /// Lower limit, rad.
        lower: f64,
        /// Upper limit, rad.
        upper: f64,
    },
}

/// A number of the robot file: finite and inside the numeric domain (|x| ≤ 1e6 in SI:
/// [`MAX_LENGTH`](crate::model::domain::MAX_LENGTH), `MAX_MASS`, `MAX_JOINT_INPUT`).
pub(super) fn finite(what: impl Fn() -> String, value: f64) -> Result<(), RobotError> {
    if value.is_finite() && value.abs() <= crate::model::domain::MAX_LENGTH {
        Ok(())
    } else {
        Err(RobotError::NonFinite { what: what(), value })
    }
}

/// Signed area of a polygon (positive counter-clockwise), m².
pub(crate) fn polygon_area(points: &[Vector2<f64>]) -> f64 {
    let n = points.len();
    (0..n)
        .map(|i| {
            let (a, b) = (points[i], points[(i + 1) % n]);
            a.x * b.y - b.x * a.y
        })
        .sum::<f64>()
        / 2.0
}

/// A mount pose from a point (m) and roll, pitch, yaw (rad, `Rotation3::from_euler_angles`
/// order: R = Rz(yaw)·Ry(pitch)·Rx(roll)).
///
/// ```
/// let m = hexabot::hexapod::robot::mount_pose([0.1, 0.05, 0.0], [0.0, 0.0, std::f64::consts::FRAC_PI_2]);
/// let p = m * nalgebra::Point3::new(1.0, 0.0, 0.0);
/// assert!((p.y - 1.05).abs() < 1e-12);
/// ```
pub fn mount_pose(xyz: [f64; 3], rpy: [f64; 3]) -> IsometryMatrix3<f64> {
    IsometryMatrix3::from_parts(
        Translation3::new(xyz[0], xyz[1], xyz[2]),
        Rotation3::from_euler_angles(rpy[0], rpy[1], rpy[2]),
    )
}

/// The neutral standing foot of a leg mounted at `body_from_leg_base` (m), `reach` m from
/// its hip axis along its x0 axis, on the ground `body_height` m under the body: the point
/// `foot_in_base = (reach, 0, z)` (the leg's x0–z0 half-plane, so q1 = 0 and rho = `reach`)
/// whose z puts it at `-body_height` in the body frame. For a level mount this is `reach`
/// out from the mount along its yaw; for a tilted one the hip axis is tilted too and the
/// foot is `reach` from it, not from the mount point horizontally. Its (x, y) in the body
/// frame, or `None` when the hip axis is horizontal (within 1e-9 of it: no such point).
///
/// ```
/// use hexabot::hexapod::robot::{mount_pose, neutral_foot_at_reach};
/// let mount = mount_pose([0.1, 0.05, 0.0], [0.0, 0.0, std::f64::consts::FRAC_PI_2]);
/// let foot = neutral_foot_at_reach(&mount, 0.15, 0.1).unwrap();
/// assert!((foot - nalgebra::Vector2::new(0.1, 0.2)).norm() < 1e-15);
/// ```
pub fn neutral_foot_at_reach(
    body_from_leg_base: &IsometryMatrix3<f64>,
    reach: f64,
    body_height: f64,
) -> Option<Vector2<f64>> {
    let r = body_from_leg_base.rotation.matrix();
    let m = body_from_leg_base.translation.vector;
    if r[(2, 2)].abs() < 1e-9 {
        return None;
    }
    // m_z + R_20·reach + R_22·z = −body_height: the foot on the ground.
    let z = (-body_height - m.z - r[(2, 0)] * reach) / r[(2, 2)];
    let foot_in_body = body_from_leg_base * nalgebra::Point3::new(reach, 0.0, z);
    Some(foot_in_body.coords.xy())
}

impl HexapodModel {
    /// The embedded default robot: six seed legs (r0 20, L1 50, L2 90, L3 140 mm) with
    /// joint limits (coxa ±60°, femur −60°…+90°, tibia −160°…−20°) on a hexagonal body
    /// 200 × 120 mm of 1.5 kg; hips at the six corners, front and rear legs at ±45° from
    /// the sides, middle legs straight out; standing 100 mm high with each foot 150 mm
    /// out from its hip axis. Same as `models/hexabot.toml`.
    ///
    /// ```
    /// let robot = hexabot::HexapodModel::default_robot();
    /// assert_eq!(robot.legs().0.len(), 6);
    /// assert!((robot.body_height() - 0.100).abs() < 1e-12);
    /// ```
    pub fn default_robot() -> Self {
        Self::new(default_spec()).expect("the embedded default robot is valid")
    }

    /// Robot name.
    pub fn name(&self) -> &str {
        &self.name
    }
    /// The body.
    pub fn body(&self) -> &BodySpec {
        &self.body
    }
    /// The six legs in [`LegId`] order.
    pub fn legs(&self) -> &PerLeg<RobotLeg> {
        &self.legs
    }
    /// One leg.
    pub fn leg(&self, id: LegId) -> &RobotLeg {
        &self.legs[id]
    }
    /// Standing height of the body frame above the ground, m.
    pub fn body_height(&self) -> f64 {
        self.body_height
    }
    /// Joint-rate limits and singularity margins.
    pub fn limits(&self) -> &HexapodLimits {
        &self.limits
    }

    /// The standing state: body level at `body_height` above the world origin, feet at
    /// their neutral positions (joint angles from the leg IK, checked at construction).
    pub fn standing_state(&self) -> HexapodState {
        let world_from_body = IsometryMatrix3::translation(0.0, 0.0, self.body_height);
        let q = self.legs.map(|_, leg| {
            let target = (leg.leg_base_from_body * nalgebra::Point3::from(leg.neutral_foot_in_body)).coords;
            leg.ik(&target).expect("checked at construction")
        });
        HexapodState { world_from_body, q }
    }
}

impl HexapodState {
    /// A state from 18 joint values (rad, [`LegId`] order, q1 q2 q3 per leg) with the body
    /// at `world_from_body`; every value must be finite and inside its joint's limits.
    ///
    /// ```
    /// use hexabot::{HexapodModel, HexapodState};
    /// let robot = HexapodModel::default_robot();
    /// let standing = robot.standing_state();
    /// let q: Vec<f64> = standing.q.0.iter().flat_map(|v| v.iter().copied()).collect();
    /// let s = HexapodState::from_joints(&robot, standing.world_from_body, &q.try_into().unwrap()).unwrap();
    /// assert_eq!(s, standing);
    /// ```
    pub fn from_joints(
        model: &HexapodModel,
        world_from_body: IsometryMatrix3<f64>,
        q: &[f64; 18],
    ) -> Result<HexapodState, RobotError> {
        for id in LegId::ALL {
            for j in 0..3 {
                let value = q[3 * id.index() + j];
                finite(|| format!("leg {id} joint {} angle (rad)", j + 1), value)?;
                if let Some(l) = model.leg(id).model.joint(j).limits {
                    if !l.contains(value) {
                        return Err(RobotError::JointOutsideLimits {
                            leg: id,
                            joint: j + 1,
                            value,
                            lower: l.lower,
                            upper: l.upper,
                        });
                    }
                }
            }
        }
        let q = PerLeg::from_fn(|id| {
            let k = 3 * id.index();
            Vector3::new(q[k], q[k + 1], q[k + 2])
        });
        Ok(HexapodState { world_from_body, q })
    }
}

/// Every leg's frames in the world for a state: its base (DH frame 0) first, then its DH
/// frames 1..N (`world_from_body · body_from_leg_base · base_from_frame_i`), m.
///
/// ```
/// let robot = hexabot::HexapodModel::default_robot();
/// let state = robot.standing_state();
/// let frames = hexabot::hexapod::robot::leg_frames_in_world(&robot, &state).unwrap();
/// let feet = hexabot::hexapod::robot::feet_in_world(&robot, &state);
/// for (id, f) in frames.iter() {
///     let foot = f.last().unwrap().translation.vector; // the foot frame
///     assert!((foot - feet[id]).norm() < 1e-12);
/// }
/// ```
pub fn leg_frames_in_world(
    model: &HexapodModel,
    state: &HexapodState,
) -> Result<PerLeg<Vec<IsometryMatrix3<f64>>>, crate::model::ModelError> {
    let mut out: PerLeg<Vec<IsometryMatrix3<f64>>> = PerLeg::default();
    for (id, leg) in model.legs.iter() {
        let world_from_base = state.world_from_body * leg.body_from_leg_base;
        let frames = crate::kinematics::fk::frame_poses(&leg.model, state.q[id].as_slice())?;
        out[id] = core::iter::once(world_from_base)
            .chain(frames.iter().map(|base_from_frame| world_from_base * base_from_frame))
            .collect();
    }
    Ok(out)
}

/// Foot of every leg in the world for a state (closed-form FK through the mount poses), m.
///
/// ```
/// let robot = hexabot::HexapodModel::default_robot();
/// let feet = hexabot::hexapod::robot::feet_in_world(&robot, &robot.standing_state());
/// for (_, f) in feet.iter() { assert!(f.z.abs() < 1e-9); } // standing on the ground
/// ```
pub fn feet_in_world(model: &HexapodModel, state: &HexapodState) -> PerLeg<Vector3<f64>> {
    model.legs.map(|id, leg| {
        let foot_in_base = leg.geometry.foot_position(&state.q[id]);
        (state.world_from_body * leg.body_from_leg_base * nalgebra::Point3::from(foot_in_base)).coords
    })
}

/// The spec of [`HexapodModel::default_robot`] (SI units).
pub fn default_spec() -> HexapodSpec {
    use crate::model::{seed_lengths::*, seed_spec, JointLimits};
    let deg = f64::to_radians;
    let mut leg_spec = seed_spec(R0, L1, L2, L3);
    leg_spec.name = "hexabot-leg".into();
    for (frame, (lo, hi)) in leg_spec
        .frames
        .iter_mut()
        .zip([(-60.0, 60.0), (-60.0, 90.0), (-160.0, -20.0)])
    {
        frame.limits = Some(JointLimits {
            lower: deg(lo),
            upper: deg(hi),
        });
    }
    let leg_model = LegModel::new(leg_spec).expect("the default robot leg is valid");
    // Hips at the corners of the hexagonal body, mount yaw pointing each leg outwards.
    let mounts: [(LegId, [f64; 2], f64); 6] = [
        (LegId::LeftFront, [0.100, 0.050], 45.0),
        (LegId::LeftMiddle, [0.000, 0.060], 90.0),
        (LegId::LeftRear, [-0.100, 0.050], 135.0),
        (LegId::RightFront, [0.100, -0.050], -45.0),
        (LegId::RightMiddle, [0.000, -0.060], -90.0),
        (LegId::RightRear, [-0.100, -0.050], -135.0),
    ];
    const REACH: f64 = 0.150; // neutral foot distance from the hip axis, m
    let legs = mounts
        .iter()
        .map(|&(id, [x, y], yaw)| {
            let yaw = deg(yaw);
            MountedLegSpec {
                id,
                name: "hexabot-leg".into(),
                model: leg_model.clone(),
                body_from_leg_base: mount_pose([x, y, 0.0], [0.0, 0.0, yaw]),
                neutral_foot_xy_in_body: Vector2::new(x + REACH * math::cos(yaw), y + REACH * math::sin(yaw)),
            }
        })
        .collect();
    HexapodSpec {
        name: "hexabot-default".into(),
        body: BodySpec {
            // Counter-clockwise seen from above: RF, LF, LM, LR, RR, RM corners.
            outline_in_body: [
                [0.100, -0.050],
                [0.100, 0.050],
                [0.0, 0.060],
                [-0.100, 0.050],
                [-0.100, -0.050],
                [0.0, -0.060],
            ]
            .iter()
            .map(|p| Vector2::new(p[0], p[1]))
            .collect(),
            mass: 1.5,
            com_in_body: Vector3::zeros(),
            thickness: 0.040,
        },
        legs,
        body_height: 0.100,
        limits: HexapodLimits::default(),
    }
}
