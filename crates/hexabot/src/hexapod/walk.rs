//! Walking: the gait, the swing paths and the stance legs, tick by tick, with the
//! stability margin and the feasibility checks of every sample.
//!
//! One control tick at time t_k (the [`Walker`] holds the state):
//!
//! 1. **Body.** The scenario gives the heading frame's planar pose at t_k and t_{k+1} (level
//!    at the robot's standing height) and the body's offset from it
//!    ([`Scenario::body_pose_at`]: height, forward and lateral shift, roll, pitch and yaw
//!    relative to the heading, ramped between segments); the feet are planned in the
//!    heading frame, the legs reach them from the offset body.
//! 2. **Gait phase.** Each leg's phase from the gait data ([`Gait::leg_phase`]). A leg
//!    that lifts off records where its foot is and plans its landing: the neutral foot
//!    position under the body's pose half a stance after touch-down, so that the foot
//!    passes under its neutral point in the middle of its next stance (Raibert's rule for
//!    a planned body motion). A leg that touches down keeps that point as its foothold.
//! 3. **Targets.** A stance foot stays at its foothold in the world; a swing foot follows
//!    the swing path ([`SwingPath`]) from lift-off to landing point at the gait's swing
//!    progress s = (p − β)/(1 − β) of the tick ([`Gait::leg_phase`]). Targets are taken
//!    into each leg's base frame through `leg_base_from_body · body_from_world`.
//! 4. **Legs: resolved rate (the seed's section 5).** Every leg is driven by its inverse
//!    Jacobian, not by inverse kinematics, through the one resolved-rate law
//!    ([`joint_rates_with`](crate::control::resolved_rate::joint_rates_with)):
//!    q̇ = J(q_k)⁻¹ · K·(x_target(t_{k+1}) − FK(q_k)) with the gain K = 1/Δt, in the
//!    leg's base frame, and `q_{k+1} = q_k + Δt·q̇`. For a stance leg the target moves
//!    with the body's motion seen from the leg (`ẋ = −v_body − ω × r`), so this is the
//!    seed's `q̇ = J⁻¹ ẋ` over one tick, with the tracking error of the previous tick fed
//!    back. The step leaves an error second order in it (≈ |Δq|²·L: ~0.1 µm in stance,
//!    ~1 µm on a touch-down tick at 1 kHz). **A foot stepping to a foothold** (a stance
//!    foot, or a swing foot landing) is then put on it exactly: the step is Newton's
//!    first iteration onto the foothold, and the iteration goes on with the law's own
//!    solve, `q ← q + J(q)⁻¹·(x − FK(q))`, until every coordinate is within
//!    [`FOOTHOLD_TOL`], the FK evaluated again after every step (a first-order carry,
//!    FK + J·Δq, would leave ~1e-12 m per tick that adds up over a long stance), so a
//!    stance tick costs one more solve and FK: a planted foot does not move in the world
//!    (`tests/walk.rs`, by FK written out, to 1e-9 m). The reported q̇ is the rate over
//!    the tick, iterations included; the FK of the kept joints is kept for the next
//!    tick's sample. **The legs' FK** (foot, J, det J) is taken by angle addition from
//!    the sines and cosines of an anchor, joints within 1/16 rad of the current ones
//!    whose trigonometry was evaluated in full; a leg moves its anchor when it has moved
//!    farther ([`LegGeometry::kinematics_near`](crate::LegGeometry::kinematics_near)).
//!    The sines and cosines are within 8 ε of the full evaluation's
//!    ([`NEAR_TRIG_ABS_TOL`](crate::kinematics::geometry::NEAR_TRIG_ABS_TOL)), the foot
//!    within ~1e-16 m.
//!    The legs' [`RateControl`] is [`leg_control`] unless the walker is given another
//!    ([`Walker::with_leg_control`]): its policy acts per tick (`stop` holds the leg's
//!    joints for the tick), and it is applied once per tick, without the foothold
//!    iteration.
//! 5. **Stability.** The stance feet (from FK of the joint angles) span the support
//!    polygon; the centre of mass is projected on the ground; the margin is its signed
//!    distance to the polygon's boundary ([`SupportPolygon::margin`]).
//! 6. **Feasibility.** Every tick checks the tracking error (reach), the joint limits, the
//!    joint rates over the tick against the robot's limits, and the distance to the
//!    singular loci; each violation is reported with its time and leg.
//!
//! The tick allocates nothing; [`Walker::tick`] returns a [`TickData`] by value. It runs
//! compiled for the processor's widest path ([`crate::kernels::dispatch`]), with the same
//! bits on every path.

use crate::control::command::Target;
use crate::control::resolved_rate::{
    joint_rates_with_floor, pivot_floor, solve, Controller, RateControl, SingularityPolicy, Threshold,
};
use crate::hexapod::body_pose::BodyPose;
use crate::hexapod::body_trajectory::{heading_rotation, PlanarPose, Scenario};
use crate::hexapod::foothold::{landing_point, mid_stance_time};
use crate::hexapod::gait::{Gait, LegPhase};
use crate::hexapod::robot::{HexapodModel, HexapodState, LegId, PerLeg};
use crate::hexapod::stability::support_margin;
use crate::hexapod::support_polygon::SupportPolygon;
use crate::hexapod::swing::SwingPath;
use crate::kernels::dispatch::dispatch_serial;
use crate::kernels::trig::sin_cos;
use crate::kinematics::geometry::{Kinematics, TrigAnchor};
use crate::kinematics::singularity::Locus;
use crate::math;
use alloc::vec::Vec;
use core::f64::consts::{FRAC_PI_2, PI};
use nalgebra::{IsometryMatrix3, Matrix3, Point3, Rotation3, Vector2, Vector3};
use thiserror::Error;

/// Tracking error above which a foot is reported out of reach, m (0.5 mm: far above the
/// resolved-rate step's second-order error, ~1e-7 m at 1 kHz, and below anything a
/// hobby robot's servos resolve).
pub const REACH_TOL: f64 = 5e-4;
/// |det J| below which a leg is treated as singular and holds its joints, m³.
pub const DET_MIN: f64 = 1e-12;
/// How close (each coordinate, m) a leg is brought onto a foothold it steps to: 1e-12 m,
/// a thousandth of the planted-foot requirement (1e-9 m) and a few hundred times the
/// rounding of a foot position (~1e-17 m for 0.2 m).
pub const FOOTHOLD_TOL: f64 = 1e-12;
/// Newton iterations at most per tick onto a foothold: each squares the miss relative to
/// the leg's length (1 µm → 1e-11 m → rounding), so two suffice at any accepted speed.
const FOOTHOLD_ITERATIONS: usize = 4;

/// The legs' resolved-rate control by default for a control tick `tick` (s): closed loop
/// with gain K = 1/`tick` (each tick steers onto the next tick's target), policy `stop`
/// below |det J| = [`DET_MIN`] (the leg holds its joints for that tick), no joint-rate
/// limit (joint rates above the robot's limits are reported, not clipped).
///
/// ```
/// use hexabot::control::resolved_rate::{Controller, SingularityPolicy};
/// let c = hexabot::hexapod::walk::leg_control(1e-3);
/// assert_eq!(c.controller, Controller::ClosedLoop { gain: 1e3 }); // 1/s
/// assert_eq!(c.policy, SingularityPolicy::Stop);
/// ```
pub fn leg_control(tick: f64) -> RateControl {
    RateControl {
        controller: Controller::ClosedLoop { gain: 1.0 / tick },
        policy: SingularityPolicy::Stop,
        threshold: Threshold {
            det: DET_MIN,
            sigma_min: None,
        },
        max_joint_rate: None,
    }
}

/// Parameters of a walk.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WalkParams {
    /// The gait.
    pub gait: Gait,
    /// The swing path's shape.
    pub swing: SwingPath,
    /// Height of the swing above the ground, m.
    pub step_height: f64,
    /// Gait cycle time T, s.
    pub cycle_time: f64,
    /// Control tick Δt, s.
    pub tick: f64,
}

/// Highest swing a walk may lift a foot, m (no hexapod leg is a metre long).
pub const MAX_STEP_HEIGHT: f64 = 1.0;
/// Longest gait cycle, s.
pub const MAX_CYCLE_TIME: f64 = 3600.0;
/// Shortest control tick, s (a 1 MHz control rate).
pub const MIN_TICK: f64 = 1e-6;

/// Why walk parameters are not usable.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum WalkParamError {
    /// A parameter is not positive and finite.
    #[error("{name} = {value} {unit} must be positive and finite")]
    NotPositive {
        /// Parameter name.
        name: &'static str,
        /// The value given.
        value: f64,
        /// Its unit.
        unit: &'static str,
    },
    /// A parameter is beyond the walk's domain ([`MAX_STEP_HEIGHT`], [`MAX_CYCLE_TIME`],
    /// [`MIN_TICK`]).
    #[error("{name} = {value:e} {unit} is outside the walk's domain [{min:e}, {max:e}] {unit}")]
    OutOfDomain {
        /// Parameter name.
        name: &'static str,
        /// The value given.
        value: f64,
        /// Smallest value accepted.
        min: f64,
        /// Largest value accepted.
        max: f64,
        /// Its unit.
        unit: &'static str,
    },
    /// The tick does not resolve the swing.
    #[error("tick {tick} s is too coarse for a swing of {swing} s: at least 10 ticks per swing are needed")]
    TickTooCoarse {
        /// Tick, s.
        tick: f64,
        /// Swing duration (1 − β)·T, s.
        swing: f64,
    },
}

/// Default body speed of a walk, m/s.
pub const DEFAULT_SPEED: f64 = 0.05;
/// Default step length (body travel during one stance), m.
pub const DEFAULT_STEP_LENGTH: f64 = 0.05;
/// Default swing height, m.
pub const DEFAULT_STEP_HEIGHT: f64 = 0.03;
/// Default control tick, s (1 kHz).
pub const DEFAULT_TICK: f64 = 1e-3;
/// Distance from the body's centre of the foot whose speed sets the default cycle time of
/// a walk that only turns ([`WalkParams::for_scenario`]), m.
pub const TURNING_FOOT_RADIUS: f64 = 0.25;
/// Range of the cycle time chosen by [`WalkParams::for_speed`], s.
pub const CYCLE_TIME_RANGE: (f64, f64) = (0.5, 4.0);

impl WalkParams {
    /// Defaults for a gait at a body speed (m/s): the cycle time that makes a step of
    /// [`DEFAULT_STEP_LENGTH`], `T = step / (β·v)`, kept within [`CYCLE_TIME_RANGE`]
    /// (the longest for a robot standing still); half-ellipse swings [`DEFAULT_STEP_HEIGHT`]
    /// high; ticks of [`DEFAULT_TICK`].
    ///
    /// ```
    /// use hexabot::hexapod::gait::{Gait, GaitKind};
    /// let p = hexabot::hexapod::walk::WalkParams::for_speed(Gait::of(GaitKind::Tripod), 0.05);
    /// assert!((p.cycle_time - 2.0).abs() < 1e-12); // 0.05 m / (0.5 · 0.05 m/s)
    /// ```
    pub fn for_speed(gait: Gait, speed: f64) -> WalkParams {
        let (lo, hi) = CYCLE_TIME_RANGE;
        let t = if speed > 0.0 {
            DEFAULT_STEP_LENGTH / (gait.duty_factor * speed)
        } else {
            hi
        };
        WalkParams {
            gait,
            swing: SwingPath::Ellipse,
            step_height: DEFAULT_STEP_HEIGHT,
            cycle_time: t.clamp(lo, hi),
            tick: DEFAULT_TICK,
        }
    }

    /// Check the numbers: positive step height, cycle time and tick, ≥ 10 ticks per swing.
    pub fn validate(&self) -> Result<(), WalkParamError> {
        for (name, value, unit) in [
            ("step height", self.step_height, "m"),
            ("cycle time", self.cycle_time, "s"),
            ("tick", self.tick, "s"),
        ] {
            if !(value.is_finite() && value > 0.0) {
                return Err(WalkParamError::NotPositive { name, value, unit });
            }
        }
        for (name, value, min, max, unit) in [
            ("step height", self.step_height, 0.0, MAX_STEP_HEIGHT, "m"),
            ("cycle time", self.cycle_time, 0.0, MAX_CYCLE_TIME, "s"),
            ("tick", self.tick, MIN_TICK, f64::INFINITY, "s"),
        ] {
            if !(min..=max).contains(&value) {
                return Err(WalkParamError::OutOfDomain {
                    name,
                    value,
                    min,
                    max,
                    unit,
                });
            }
        }
        let swing = self.gait.swing_fraction() * self.cycle_time;
        if self.tick * 10.0 > swing {
            return Err(WalkParamError::TickTooCoarse { tick: self.tick, swing });
        }
        Ok(())
    }

    /// Defaults for a gait and a planned body motion: [`WalkParams::for_speed`] at the
    /// scenario's reference speed, the fastest linear speed or, when only turning, the
    /// speed of a foot [`TURNING_FOOT_RADIUS`] from the body's centre.
    ///
    /// ```
    /// use hexabot::hexapod::body_trajectory::{BodyCommand, Scenario};
    /// use hexabot::hexapod::gait::{Gait, GaitKind};
    /// use hexabot::hexapod::walk::WalkParams;
    /// let turn = BodyCommand { forward: 0.0, lateral: 0.0, yaw_rate: 0.2 }; // rad/s
    /// let p = WalkParams::for_scenario(Gait::of(GaitKind::Tripod), &Scenario::constant(turn, 5.0).unwrap());
    /// assert!((p.cycle_time - 2.0).abs() < 1e-12); // 0.05 m / (0.5 · 0.2 rad/s · 0.25 m)
    /// ```
    pub fn for_scenario(gait: Gait, scenario: &Scenario) -> WalkParams {
        let speed = scenario.max_speed().max(scenario.max_yaw_rate() * TURNING_FOOT_RADIUS);
        WalkParams::for_speed(gait, speed)
    }

    /// Step length at a body speed: the distance the body moves during one stance, β·T·v, m.
    pub fn step_length(&self, speed: f64) -> f64 {
        self.gait.duty_factor * self.cycle_time * speed
    }
}

/// What a violation is.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ViolationKind {
    /// The foot is farther than [`REACH_TOL`] from its target.
    OutOfReach {
        /// Distance from the foot to its target, m.
        error: f64,
    },
    /// A joint is outside its limits.
    JointLimit {
        /// 0-based joint index.
        joint: usize,
        /// The value, rad.
        value: f64,
        /// Lower limit, rad.
        lower: f64,
        /// Upper limit, rad.
        upper: f64,
    },
    /// A joint moves faster than the robot's rate limit.
    JointRate {
        /// 0-based joint index.
        joint: usize,
        /// |q̇| over the tick, rad/s.
        rate: f64,
        /// The limit, rad/s.
        limit: f64,
    },
    /// The leg is within the singularity margin of a locus.
    NearSingular {
        /// Which locus.
        locus: Locus,
        /// Distance to it (rad for the knee, m for the coxa axis).
        distance: f64,
        /// The margin (same unit).
        margin: f64,
    },
}

impl ViolationKind {
    /// Stable name: `out_of_reach`, `joint_limit`, `joint_rate`, `near_singular`.
    pub fn as_str(&self) -> &'static str {
        match self {
            ViolationKind::OutOfReach { .. } => "out_of_reach",
            ViolationKind::JointLimit { .. } => "joint_limit",
            ViolationKind::JointRate { .. } => "joint_rate",
            ViolationKind::NearSingular { .. } => "near_singular",
        }
    }
}

/// One violation: when, which leg, what.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Violation {
    /// Time of the sample, s.
    pub t: f64,
    /// Which leg.
    pub leg: LegId,
    /// What.
    pub kind: ViolationKind,
}

/// At most this many violations are kept per tick (one per check and leg would be 6·8).
pub const MAX_TICK_VIOLATIONS: usize = 8;

/// Everything a tick computes for the sample at time `t` (SI units, world frame).
///
/// `contact` is the foot's actual state: the gait's stance, and during the start-up
/// transient also the legs that wait on the ground for their first stance.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TickData {
    /// Time, s.
    pub t: f64,
    /// The heading frame's pose in the ground plane (the planned motion; the body itself
    /// is offset from it by `body_offset`).
    pub body: PlanarPose,
    /// Height of the body frame's origin above the ground, m (the standing height plus
    /// the offset's z).
    pub body_height: f64,
    /// The body's offset from the heading frame (the planar pose at the standing height):
    /// translation in the heading frame, m, and roll, pitch, yaw relative to the heading.
    pub body_offset: BodyPose,
    /// The body's pose in the world, `world_from_body` (m).
    pub world_from_body: IsometryMatrix3<f64>,
    /// Joint angles, rad.
    pub q: PerLeg<Vector3<f64>>,
    /// Joint rates over [t, t + Δt], rad/s.
    pub qd: PerLeg<Vector3<f64>>,
    /// Feet in the world (FK of `q` through the body pose, by angle addition: within
    /// ~1e-16 m of the full evaluation; module documentation, step 4), m.
    pub feet_in_world: PerLeg<Vector3<f64>>,
    /// Foot targets in the world, m.
    pub targets_in_world: PerLeg<Vector3<f64>>,
    /// Foot on the ground (stance)?
    pub contact: PerLeg<bool>,
    /// Centre of mass projected on the ground, world x-y, m.
    pub com_xy: Vector2<f64>,
    /// The support polygon of the stance feet.
    pub support: SupportPolygon,
    /// Static stability margin, m (negative outside the support polygon; `f64::MIN` with
    /// no foot on the ground).
    pub margin: f64,
    /// Violations found in this sample (the first [`MAX_TICK_VIOLATIONS`]).
    pub violations: [Option<Violation>; MAX_TICK_VIOLATIONS],
    /// Number of violations found (may exceed the stored ones).
    pub violation_count: usize,
}

impl TickData {
    /// The stored violations.
    pub fn violations(&self) -> impl Iterator<Item = &Violation> {
        self.violations.iter().flatten()
    }
}

/// The walk's running state: robot state, footholds, swing plans.
#[derive(Debug, Clone)]
pub struct Walker<'a> {
    model: &'a HexapodModel,
    params: WalkParams,
    scenario: &'a Scenario,
    state: HexapodState,
    k: u64,
    was_stance: PerLeg<bool>,
    foothold: PerLeg<Vector3<f64>>,
    swing_start: PerLeg<Vector3<f64>>,
    swing_end: PerLeg<Vector3<f64>>,
    /// Legs caught mid-swing at t = 0: they stay planted until their next stance begins
    /// (the start-up transient; afterwards every leg follows the gait).
    held: PerLeg<bool>,
    /// Joint limits (lower, upper) of the three joints of every leg, rad.
    limits: PerLeg<[(f64, f64); 3]>,
    /// sin of the knee's singularity margin (the margin is below π/2).
    sin_knee_margin: f64,
    /// The body's planar pose at the next sample's time.
    body: PlanarPose,
    /// The body's offset from the heading frame at the next sample's time.
    body_offset: BodyPose,
    /// Every leg's target at the next sample's time, as computed by the last tick.
    next_target: PerLeg<Vector3<f64>>,
    /// Foot, J and det J of every leg at the current joint angles (computed by the last
    /// tick, which evaluated them to hold the stance feet).
    kin: PerLeg<Kinematics>,
    /// Each leg's anchor: the full trigonometry of joints within 1/16 rad of its current
    /// ones, from which its kinematics are evaluated by angle addition.
    anchor: PerLeg<TrigAnchor>,
    /// The legs' resolved-rate control.
    leg_control: RateControl,
    /// The control is [`leg_control`]: a leg whose next target is a foothold is brought onto
    /// it exactly (Newton's iteration of the same law).
    exact_footholds: bool,
    /// `body` and `body_offset` as a world ↔ body map (the last tick's `next`).
    level: Level,
    /// Each leg's pivot floor of the resolved-rate solve ([`pivot_floor`]), worked out once.
    pivot_floor: PerLeg<f64>,
}

/// The body's pose at one tick: the heading frame (planar pose at the standing height) as
/// sine and cosine of the heading, the body offset's translation folded into the origin,
/// and its attitude relative to the heading when it has one (level: `None`, the common
/// case, no matrix product). world ↔ body for points.
#[derive(Debug, Clone, Copy)]
struct Level {
    origin: Vector3<f64>,
    s: f64,
    c: f64,
    /// `heading_from_body`'s rotation, R = Rz(yaw)·Ry(pitch)·Rx(roll) of the offset.
    attitude: Option<Matrix3<f64>>,
}

impl Level {
    #[inline(always)]
    fn new(p: &PlanarPose, height: f64, offset: &BodyPose) -> Self {
        let (s, c) = sin_cos(p.yaw);
        let t = offset.translation; // in the heading frame
        let attitude = (offset.roll != 0.0 || offset.pitch != 0.0 || offset.yaw != 0.0)
            .then(|| *Rotation3::from_euler_angles(offset.roll, offset.pitch, offset.yaw).matrix());
        Level {
            origin: Vector3::new(p.x + (c * t.x - s * t.y), p.y + (s * t.x + c * t.y), height + t.z),
            s,
            c,
            attitude,
        }
    }
    /// `world_from_body`.
    #[inline(always)]
    fn isometry(&self) -> IsometryMatrix3<f64> {
        let heading = heading_rotation(self.s, self.c);
        let r = match self.attitude {
            Some(a) => heading * a,
            None => heading,
        };
        IsometryMatrix3::from_parts(
            nalgebra::Translation3::from(self.origin),
            Rotation3::from_matrix_unchecked(r),
        )
    }
    /// `world_from_body * point`.
    #[inline(always)]
    fn world_point(&self, v: &Vector3<f64>) -> Vector3<f64> {
        let v = match self.attitude {
            Some(a) => a * v,
            None => *v,
        };
        self.origin + Vector3::new(self.c * v.x - self.s * v.y, self.s * v.x + self.c * v.y, v.z)
    }
    /// `body_from_world * point`.
    #[inline(always)]
    fn body_point(&self, v: &Vector3<f64>) -> Vector3<f64> {
        let d = v - self.origin;
        let h = Vector3::new(self.c * d.x + self.s * d.y, -self.s * d.x + self.c * d.y, d.z);
        match self.attitude {
            Some(a) => a.tr_mul(&h),
            None => h,
        }
    }
}

#[inline(always)]
fn angle_from_zero_or_pi(a: f64) -> f64 {
    let m = math::rem_euclid(a, PI);
    m.min(PI - m)
}

impl<'a> Walker<'a> {
    /// Start a walk from the robot's standing state at the scenario's origin.
    pub fn new(model: &'a HexapodModel, params: WalkParams, scenario: &'a Scenario) -> Result<Self, WalkParamError> {
        params.validate()?;
        let mut state = model.standing_state();
        state.world_from_body = scenario.pose_at(0.0).world_from_body(model.body_height());
        let feet = crate::hexapod::robot::feet_in_world(model, &state);
        let foothold = feet.map(|_, f| Vector3::new(f.x, f.y, 0.0));
        let limits = model.legs().map(|_, leg| {
            core::array::from_fn(|j| {
                leg.model
                    .joint(j)
                    .limits
                    .map(|l| (l.lower, l.upper))
                    .unwrap_or((f64::NEG_INFINITY, f64::INFINITY))
            })
        });
        // Feet start planted. A leg whose phase at t = 0 is the very start of a swing
        // lifts off at once; one caught later in its swing waits for its next stance.
        let was_stance = PerLeg([true; 6]);
        let held = PerLeg::from_fn(|leg| match params.gait.leg_phase(leg, 0.0) {
            LegPhase::Swing(s) => s > 1e-6,
            LegPhase::Stance(_) => false,
        });
        let kin_and_anchor = PerLeg::from_fn(|leg| model.leg(leg).geometry.kinematics_anchored(&state.q[leg]));
        Ok(Walker {
            model,
            params,
            scenario,
            state,
            k: 0,
            was_stance,
            foothold,
            swing_start: foothold,
            swing_end: foothold,
            held,
            limits,
            sin_knee_margin: math::sin(model.limits().singularity.knee_angle.min(FRAC_PI_2)),
            body: scenario.pose_at(0.0),
            body_offset: scenario.body_pose_at(0.0),
            next_target: foothold,
            kin: PerLeg::from_fn(|leg| kin_and_anchor[leg].0),
            anchor: PerLeg::from_fn(|leg| kin_and_anchor[leg].1),
            leg_control: leg_control(params.tick),
            exact_footholds: true,
            level: Level::new(&scenario.pose_at(0.0), model.body_height(), &scenario.body_pose_at(0.0)),
            pivot_floor: model.legs().map(|_, leg| pivot_floor(&leg.geometry)),
        })
    }

    /// The same walker with the legs driven by `control` instead of [`leg_control`]: its
    /// policy acts per tick (`stop` holds a near-singular leg for the tick; `damp` and
    /// `scale` as in the leg experiment). The gain of a closed loop is 1/s; a gain other
    /// than 1/Δt leaves part of each tick's tracking error for the next ticks.
    ///
    /// ```
    /// use hexabot::control::resolved_rate::RateControl;
    /// use hexabot::hexapod::body_trajectory::{BodyCommand, Scenario};
    /// use hexabot::hexapod::gait::{Gait, GaitKind};
    /// use hexabot::hexapod::walk::{leg_control, WalkParams, Walker};
    /// let robot = hexabot::HexapodModel::default_robot();
    /// let scenario = Scenario::constant(BodyCommand { forward: 0.05, ..Default::default() }, 1.0).unwrap();
    /// let params = WalkParams::for_speed(Gait::of(GaitKind::Tripod), 0.05);
    /// const LIMIT: f64 = 0.2; // rad/s, below the swing legs' joint rates
    /// const ROUNDING: f64 = 1e-12; // relative: q̇ scaled by LIMIT / max|q̇_i|
    /// let control = RateControl { max_joint_rate: Some(LIMIT), ..leg_control(params.tick) };
    /// let mut walker = Walker::new(&robot, params, &scenario).unwrap().with_leg_control(control);
    /// let mut at_the_limit = 0;
    /// for _ in 0..1000 {
    ///     for qd in walker.tick().qd.0 {
    ///         assert!(qd.amax() <= LIMIT * (1.0 + ROUNDING));
    ///         at_the_limit += usize::from(qd.amax() >= LIMIT * (1.0 - ROUNDING));
    ///     }
    /// }
    /// assert!(at_the_limit > 0); // the limit acted
    /// ```
    pub fn with_leg_control(mut self, control: RateControl) -> Self {
        self.exact_footholds = control == leg_control(self.params.tick);
        self.leg_control = control;
        self
    }

    /// The current state (joint angles and body pose at the next tick's time).
    pub fn state(&self) -> &HexapodState {
        &self.state
    }

    /// Time of the next sample, s.
    pub fn time(&self) -> f64 {
        self.k as f64 * self.params.tick
    }

    /// Landing point of a swing that ends at `t_touchdown` ([`landing_point`] under the
    /// scenario's pose half a stance later).
    #[inline]
    fn landing(&self, leg: LegId, t_touchdown: f64) -> Vector3<f64> {
        let p = &self.params;
        let t_mid = mid_stance_time(t_touchdown, p.gait.duty_factor, p.cycle_time);
        landing_point(self.model, leg, &self.scenario.pose_at(t_mid))
    }

    /// Target of `leg` at time `t` for phase `phase` (updates lift-off and touch-down plans).
    #[inline]
    /// `cached`: this target as [`Walker::peek_target`] computed it on the previous tick
    /// (the same numbers), which spares evaluating the swing path again.
    fn target(&mut self, leg: LegId, t: f64, phase: LegPhase, cached: Option<Vector3<f64>>) -> Vector3<f64> {
        let p = self.params;
        match phase {
            LegPhase::Stance(_) => {
                if !self.was_stance[leg] {
                    self.foothold[leg] = self.swing_end[leg]; // touch-down
                    self.was_stance[leg] = true;
                }
                self.foothold[leg]
            }
            LegPhase::Swing(s) => {
                let swing_time = p.gait.swing_fraction() * p.cycle_time;
                if self.was_stance[leg] {
                    // Lift-off: plan the swing from here to the landing point.
                    self.swing_start[leg] = self.foothold[leg];
                    self.swing_end[leg] = self.landing(leg, t + (1.0 - s) * swing_time);
                    self.was_stance[leg] = false;
                }
                if let Some(point) = cached {
                    return point;
                }
                p.swing
                    .point(&self.swing_start[leg], &self.swing_end[leg], p.step_height, s)
                    .0
            }
        }
    }

    /// One control tick: compute the sample at the current time and advance the joints
    /// to the next tick by resolved rate (module documentation).
    #[inline]
    pub fn tick(&mut self) -> TickData {
        // the whole tick compiled for the processor's path (the same bits on every path),
        // the legs' kinematics inlined into it
        dispatch_serial!(self.tick_inline())
    }

    #[inline(always)]
    fn tick_inline(&mut self) -> TickData {
        let p = self.params;
        let model = self.model;
        let h = model.body_height();
        let t = self.time();
        let t_next = t + p.tick;
        let body = self.body;
        let body_next = self.scenario.pose_at(t_next);
        let offset = self.body_offset;
        let offset_next = self.scenario.body_pose_at(t_next);
        let now = self.level;
        let next = Level::new(&body_next, h, &offset_next);
        let cycle = t / p.cycle_time;
        let cycle_next = t_next / p.cycle_time;

        let mut data = TickData {
            t,
            body,
            body_height: now.origin.z,
            body_offset: offset,
            world_from_body: now.isometry(),
            q: self.state.q,
            qd: PerLeg([Vector3::zeros(); 6]),
            feet_in_world: PerLeg([Vector3::zeros(); 6]),
            targets_in_world: PerLeg([Vector3::zeros(); 6]),
            contact: PerLeg([false; 6]),
            com_xy: Vector2::zeros(),
            support: SupportPolygon::hull(&[]),
            margin: 0.0,
            violations: [None; MAX_TICK_VIOLATIONS],
            violation_count: 0,
        };
        let push = |data: &mut TickData, leg: LegId, kind: ViolationKind| {
            if data.violation_count < MAX_TICK_VIOLATIONS {
                data.violations[data.violation_count] = Some(Violation { t, leg, kind });
            }
            data.violation_count += 1;
        };
        let limits = model.limits();
        for leg in LegId::ALL {
            let rl = model.leg(leg);
            let g = &rl.geometry;
            let q = self.state.q[leg];
            // 2–3. Phase and target now (for the record) and at the next tick (to steer to).
            let mut phase = p.gait.leg_phase(leg, cycle);
            if self.held[leg] {
                if phase.is_stance() {
                    self.held[leg] = false;
                } else {
                    phase = LegPhase::Stance(0.0);
                }
            }
            let cached = (self.k > 0).then_some(self.next_target[leg]);
            let target_now = self.target(leg, t, phase, cached);
            let mut phase_next = p.gait.leg_phase(leg, cycle_next);
            if self.held[leg] && !phase_next.is_stance() {
                phase_next = LegPhase::Stance(0.0);
            }
            let target_next = self.peek_target(leg, t_next, phase_next);
            self.next_target[leg] = target_next;
            // FK, J and det J of the current joints (evaluated by the last tick).
            let kin = self.kin[leg];
            let foot_in_base = kin.foot;
            let foot_in_world = now.world_point(&(rl.body_from_leg_base * Point3::from(foot_in_base)).coords);
            data.feet_in_world[leg] = foot_in_world;
            data.targets_in_world[leg] = target_now;
            data.contact[leg] = phase.is_stance();
            // 6. Feasibility of this sample.
            let err = (target_now - foot_in_world).norm(); // a rigid motion keeps distances
            if err > REACH_TOL {
                push(&mut data, leg, ViolationKind::OutOfReach { error: err });
            }
            for j in 0..3 {
                let (lower, upper) = self.limits[leg][j];
                if q[j] < lower || q[j] > upper {
                    push(
                        &mut data,
                        leg,
                        ViolationKind::JointLimit {
                            joint: j,
                            value: q[j],
                            lower,
                            upper,
                        },
                    );
                }
            }
            // det J = −L2·L3·sin a3·rho, and |rho| = hypot(foot x, foot y) since the foot is
            // (c1 rho, s1 rho, ·): |sin a3| without more trigonometry.
            let rho = math::sqrt(foot_in_base.x * foot_in_base.x + foot_in_base.y * foot_in_base.y);
            let det = kin.det;
            let sin_knee = if rho > 0.0 {
                det.abs() / (g.l2 * g.l3 * rho)
            } else {
                1.0
            };
            if sin_knee <= self.sin_knee_margin {
                push(
                    &mut data,
                    leg,
                    ViolationKind::NearSingular {
                        locus: Locus::KneeStraightOrFolded,
                        distance: angle_from_zero_or_pi(q.z + g.offsets[2]),
                        margin: limits.singularity.knee_angle,
                    },
                );
            }
            if rho <= limits.singularity.coxa_distance {
                push(
                    &mut data,
                    leg,
                    ViolationKind::NearSingular {
                        locus: Locus::FootOnCoxaAxis,
                        distance: rho,
                        margin: limits.singularity.coxa_distance,
                    },
                );
            }
            // 4. Resolved rate to the next tick's target: q̇ = J⁻¹ (Δx/Δt), q += Δt q̇.
            let target_next_in_base = (rl.leg_base_from_body * Point3::from(next.body_point(&target_next))).coords;
            let target = Target {
                position: target_next_in_base,
                velocity: Vector3::zeros(),
            };
            let rates = joint_rates_with_floor(g, &q, &kin, &target, &self.leg_control, self.pivot_floor[leg]);
            let stopped = self.leg_control.policy == SingularityPolicy::Stop && rates.near;
            // The legs' kinematics by angle addition from the leg's anchor, evaluated in
            // full once per 1/16 rad of its motion (within 8 ε of the full evaluation).
            let mut anchor = self.anchor[leg];
            let (mut qd, mut q_next, mut kin_next) = if stopped {
                (Vector3::zeros(), q, kin) // singular: hold (reported above as near-singular)
            } else {
                let q_next = q + rates.qd * p.tick;
                (
                    rates.qd,
                    q_next,
                    g.kinematics_near_reanchored_inline(&q_next, &mut anchor),
                )
            };
            // A foothold is held exactly: the step's second-order miss (|Δq|²·L, ~0.1 µm in
            // stance, ~1 µm on touch-down) is removed by Newton's iteration at the new
            // joints, q ← q + J(q)⁻¹·(x_target − FK(q)), by the law's own solve, with the
            // FK evaluated again after each step (the kept foot is FK of the kept joints); a
            // step that brings the foot no closer (near a singular locus) is not taken.
            if self.exact_footholds && !stopped && phase_next.is_stance() {
                for _ in 0..FOOTHOLD_ITERATIONS {
                    let miss = target_next_in_base - kin_next.foot;
                    let worst = miss.amax();
                    if worst <= FOOTHOLD_TOL {
                        break;
                    }
                    let (dq, _) = solve(&kin_next.jacobian, kin_next.det, &miss);
                    let mut anchor_try = anchor;
                    let kin_try = g.kinematics_near_reanchored_inline(&(q_next + dq), &mut anchor_try);
                    if (target_next_in_base - kin_try.foot).amax() >= worst {
                        break; // no closer (near a singular locus): keep the better joints
                    }
                    q_next += dq;
                    qd += dq / p.tick;
                    kin_next = kin_try;
                    anchor = anchor_try;
                }
            }
            for j in 0..3 {
                if qd[j].abs() > limits.joint_rate[j] {
                    push(
                        &mut data,
                        leg,
                        ViolationKind::JointRate {
                            joint: j,
                            rate: qd[j].abs(),
                            limit: limits.joint_rate[j],
                        },
                    );
                }
            }
            data.qd[leg] = qd;
            self.state.q[leg] = q_next;
            self.kin[leg] = kin_next;
            self.anchor[leg] = anchor;
        }
        // 5. Support polygon and margin.
        let com = now.world_point(&model.body().com_in_body);
        let stability = support_margin(&data.feet_in_world, &data.contact, &com);
        data.com_xy = stability.com_xy;
        data.support = stability.support;
        data.margin = stability.margin.unwrap_or(f64::MIN);
        self.state.world_from_body = next.isometry();
        self.body = body_next;
        self.body_offset = offset_next;
        self.level = next;
        self.k += 1;
        data
    }

    /// The target of `leg` at `t` without changing the plans (for the next tick's step).
    #[inline]
    fn peek_target(&self, leg: LegId, t: f64, phase: LegPhase) -> Vector3<f64> {
        let p = &self.params;
        match phase {
            LegPhase::Stance(_) => {
                if self.was_stance[leg] {
                    self.foothold[leg]
                } else {
                    self.swing_end[leg]
                }
            }
            LegPhase::Swing(s) => {
                let (start, end) = if self.was_stance[leg] {
                    let swing_time = p.gait.swing_fraction() * p.cycle_time;
                    (self.foothold[leg], self.landing(leg, t + (1.0 - s) * swing_time))
                } else {
                    (self.swing_start[leg], self.swing_end[leg])
                };
                p.swing.point(&start, &end, p.step_height, s).0
            }
        }
    }
}

/// What a whole walk comes to.
#[derive(Debug, Clone, PartialEq)]
pub struct WalkReport {
    /// Number of ticks run.
    pub ticks: u64,
    /// Smallest stability margin (m) and its time (s).
    pub min_margin: (f64, f64),
    /// Number of samples with at least one violation.
    pub infeasible_samples: u64,
    /// Total number of violations.
    pub violation_count: u64,
    /// The first violations (up to the `keep` asked for).
    pub violations: Vec<Violation>,
    /// Body pose at the end.
    pub final_body: PlanarPose,
    /// Length of the body's path in the ground plane, m.
    pub path_length: f64,
}

/// Run a walk for the scenario's duration (inclusive of t = 0 and the end), calling
/// `sink` with every tick's data; keep the first `keep` violations.
///
/// ```
/// use hexabot::hexapod::body_trajectory::{BodyCommand, Scenario};
/// use hexabot::hexapod::gait::{Gait, GaitKind};
/// use hexabot::hexapod::swing::SwingPath;
/// use hexabot::hexapod::walk::{run, WalkParams};
/// let robot = hexabot::HexapodModel::default_robot();
/// let scenario = Scenario::constant(BodyCommand { forward: 0.05, ..Default::default() }, 2.0).unwrap();
/// let params = WalkParams { gait: Gait::of(GaitKind::Tripod), swing: SwingPath::Ellipse,
///                           step_height: 0.03, cycle_time: 1.0, tick: 1e-3 };
/// let report = run(&robot, params, &scenario, 10, |_| {}).unwrap();
/// assert_eq!(report.violation_count, 0);
/// assert!((report.final_body.x - 0.1).abs() < 1e-12);
/// assert!(report.min_margin.0 > 0.0);
/// ```
pub fn run(
    model: &HexapodModel,
    params: WalkParams,
    scenario: &Scenario,
    keep: usize,
    mut sink: impl FnMut(&TickData),
) -> Result<WalkReport, WalkParamError> {
    let mut walker = Walker::new(model, params, scenario)?;
    let n = math::round(scenario.duration() / params.tick) as u64 + 1;
    let mut report = WalkReport {
        ticks: n,
        min_margin: (f64::INFINITY, 0.0),
        infeasible_samples: 0,
        violation_count: 0,
        violations: Vec::new(),
        final_body: PlanarPose::default(),
        path_length: 0.0,
    };
    let mut last: Option<PlanarPose> = None;
    for _ in 0..n {
        let d = walker.tick();
        if d.margin < report.min_margin.0 {
            report.min_margin = (d.margin, d.t);
        }
        if d.violation_count > 0 {
            report.infeasible_samples += 1;
            report.violation_count += d.violation_count as u64;
            for v in d.violations() {
                if report.violations.len() < keep {
                    report.violations.push(*v);
                }
            }
        }
        if let Some(l) = last {
            report.path_length += math::hypot(d.body.x - l.x, d.body.y - l.y);
        }
        last = Some(d.body);
        report.final_body = d.body;
        sink(&d);
    }
    Ok(report)
}
