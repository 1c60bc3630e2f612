//! Live walking: a gait engine driven tick by tick by a body velocity command that may
//! change at any tick (a keyboard, a gamepad, a hardware driver). It reads no clock and
//! does no I/O: the caller supplies every time step, and the same commands and steps give
//! the same bits.
//!
//! One tick of Δt seconds ([`LiveEngine::tick`]):
//!
//! 1. **Ramp.** The state follows the command within the [`LiveLimits`]: the planar
//!    velocity changes by at most `accel·Δt` (m/s, as a vector), the yaw rate by at most
//!    `yaw_accel·Δt`, the body height offset by `height_rate·Δt` and roll and pitch by
//!    `tilt_rate·Δt` each.
//! 2. **Gait.** The cycle time follows the walk's rule for the current speed
//!    ([`WalkParams::for_speed`], the fastest of the linear speed and the yaw rate times
//!    [`TURNING_FOOT_RADIUS`]); the cycle phase is integrated, φ += Δt/T, so a change of T
//!    never makes a leg jump. Each leg's stance or swing is the gait's ([`Gait::leg_phase`]).
//! 3. **Feet.** A stance foot stays at its foothold in the world, exactly; a foot that
//!    lifts off plans its landing by the walk's rule ([`landing_point`]: the neutral foot under the body's
//!    pose half a stance after touch-down, the pose predicted by holding the current
//!    velocity) and follows the swing path ([`SwingPath::point`]); at touch-down the
//!    foothold is the landing point itself.
//! 4. **Legs.** The 18 joint angles by the body-pose IK ([`legs_ik`]: closed form, the
//!    branch nearest the previous tick's, checked against the joint limits and the
//!    singularity margin); then the joint rates over the tick against the robot's limits,
//!    and the static margin of the stance feet against `min_margin`.
//! 5. **Refusal.** A tick that fails a check is not returned. The engine tries again
//!    braking (the velocity ramped toward zero at the same limits, the pose offsets held):
//!    the outcome is [`Outcome::Slowed`] with the reason. If braking fails too, nothing
//!    moves ([`Outcome::Halted`]: the previous, checked pose is returned again and the
//!    velocity is set to zero, the one change not bounded by the ramp). So every pose the
//!    engine returns has passed every check.
//!
//! **Gait changes** wait for a safe phase: while a change is pending no foot lifts off,
//! and the new gait starts on the first tick with all six feet down, its legs that are
//! caught mid-swing waiting on the ground for their next stance (the walk's start-up
//! rule). **Standing:** with zero velocity commanded and reached, a foot that is already
//! at its neutral point does not lift off, so the robot comes to stand on six feet after
//! at most two cycles (a foot in mid-swing when the velocity reaches zero lands where its
//! lift-off velocity put its foothold, off its neutral point, and needs one more step).

use crate::hexapod::body_pose::{legs_ik, BodyPose, LegPoseError};
use crate::hexapod::body_trajectory::{BodyCommand, PlanarPose};
use crate::hexapod::foothold::{landing_point, mid_stance_time};
use crate::hexapod::gait::{Gait, GaitKind, LegPhase};
use crate::hexapod::robot::{feet_in_world, HexapodModel, HexapodState, LegId, PerLeg};
use crate::hexapod::stability::support_margin;
use crate::hexapod::support_polygon::SupportPolygon;
use crate::hexapod::swing::SwingPath;
use crate::hexapod::walk::{WalkParams, DEFAULT_STEP_HEIGHT, TURNING_FOOT_RADIUS};
use nalgebra::{Point3, Vector2, Vector3};
use thiserror::Error;

/// Shortest time step a tick accepts, s (a 10 kHz loop).
pub const MIN_STEP: f64 = 1e-4;
/// Longest time step a tick accepts, s (a 20 Hz loop: the shortest swing, a sixth of a
/// half-second cycle, still spans four ticks).
pub const MAX_STEP: f64 = 0.05;
/// A foot whose foothold is this close to its neutral point needs no step to stand, m
/// (far below a servo's resolution; a landing planned at zero velocity is on the point
/// to rounding, ~1e-16 m).
pub const STAND_TOL: f64 = 1e-9;

/// What the operator asks for: a body velocity in the body frame and a body pose offset
/// from standing, with a gait.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LiveCommand {
    /// Forward (body x), lateral (body y, to the left) velocity, m/s, and yaw rate
    /// (counter-clockwise seen from above), rad/s.
    pub velocity: BodyCommand,
    /// Body height above the standing height, m (negative lowers the body).
    pub height: f64,
    /// Body roll about its x axis, rad.
    pub roll: f64,
    /// Body pitch about its y axis, rad (positive lowers the nose).
    pub pitch: f64,
    /// The gait to walk with.
    pub gait: GaitKind,
}

impl Default for LiveCommand {
    /// Stand still, level, at the standing height, tripod gait.
    fn default() -> Self {
        LiveCommand {
            velocity: BodyCommand::default(),
            height: 0.0,
            roll: 0.0,
            pitch: 0.0,
            gait: GaitKind::Tripod,
        }
    }
}

/// How far and how fast a command may take the robot.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LiveLimits {
    /// Largest planar speed commanded, m/s.
    pub max_speed: f64,
    /// Largest yaw rate commanded, rad/s.
    pub max_yaw_rate: f64,
    /// Largest body height offset either way, m.
    pub max_height: f64,
    /// Largest roll or pitch either way, rad.
    pub max_tilt: f64,
    /// Planar acceleration limit, m/s².
    pub accel: f64,
    /// Yaw acceleration limit, rad/s².
    pub yaw_accel: f64,
    /// Rate limit of the body height offset, m/s.
    pub height_rate: f64,
    /// Rate limit of roll and pitch, rad/s.
    pub tilt_rate: f64,
    /// Smallest static margin accepted, m.
    pub min_margin: f64,
    /// Swing path shape.
    pub swing: SwingPath,
    /// Swing height above the ground, m.
    pub step_height: f64,
}

impl Default for LiveLimits {
    /// For the default robot: 0.1 m/s and 0.5 rad/s, reached in half a second (0.2 m/s²,
    /// 1 rad/s²); ±30 mm of height at 50 mm/s; ±0.2 rad of tilt at 0.4 rad/s; 5 mm of
    /// static margin; half-ellipse swings [`DEFAULT_STEP_HEIGHT`] high.
    fn default() -> Self {
        LiveLimits {
            max_speed: 0.1,
            max_yaw_rate: 0.5,
            max_height: 0.03,
            max_tilt: 0.2,
            accel: 0.2,
            yaw_accel: 1.0,
            height_rate: 0.05,
            tilt_rate: 0.4,
            min_margin: 0.005,
            swing: SwingPath::Ellipse,
            step_height: DEFAULT_STEP_HEIGHT,
        }
    }
}

/// A command or step the engine refuses before doing anything.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum LiveInputError {
    /// A number outside its range (or not finite).
    #[error("{name} = {value} {unit} is outside [{min}, {max}] {unit}")]
    OutOfRange {
        /// What.
        name: &'static str,
        /// The value given.
        value: f64,
        /// Smallest accepted.
        min: f64,
        /// Largest accepted.
        max: f64,
        /// Its unit.
        unit: &'static str,
    },
}

fn in_range(name: &'static str, value: f64, min: f64, max: f64, unit: &'static str) -> Result<(), LiveInputError> {
    if value.is_finite() && (min..=max).contains(&value) {
        Ok(())
    } else {
        Err(LiveInputError::OutOfRange {
            name,
            value,
            min,
            max,
            unit,
        })
    }
}

/// Why a tick's pose was not taken.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum Refusal {
    /// A leg cannot take the pose (reach, joint limit, singularity margin).
    #[error("leg {leg}: {error}")]
    Leg {
        /// Which leg.
        leg: LegId,
        /// Why.
        error: LegPoseError,
    },
    /// A joint would move faster than the robot's limit.
    #[error("leg {leg} joint {joint}: {rate:.3} rad/s over the limit {limit:.3} rad/s")]
    JointRate {
        /// Which leg.
        leg: LegId,
        /// 0-based joint index.
        joint: usize,
        /// |q̇| over the tick, rad/s.
        rate: f64,
        /// The limit, rad/s.
        limit: f64,
    },
    /// The centre of mass would come too close to the support polygon's edge.
    #[error("static margin {margin:.4} m below the minimum {min:.4} m")]
    Margin {
        /// The margin, m (`f64::MIN` with no foot down).
        margin: f64,
        /// The minimum, m.
        min: f64,
    },
}

impl Refusal {
    /// Stable name: `leg_pose`, `joint_rate`, `margin`.
    pub fn as_str(&self) -> &'static str {
        match self {
            Refusal::Leg { .. } => "leg_pose",
            Refusal::JointRate { .. } => "joint_rate",
            Refusal::Margin { .. } => "margin",
        }
    }
}

/// How a tick followed the command.
#[derive(Debug, Clone, PartialEq)]
pub enum Outcome {
    /// The ramped command, every check passed.
    Followed,
    /// The ramped command was refused for the reason; the robot braked instead.
    Slowed(Refusal),
    /// Braking was refused too: nothing moved, the velocity is zero.
    Halted(Refusal),
}

impl Outcome {
    /// Stable name: `followed`, `slowed`, `halted`.
    pub fn as_str(&self) -> &'static str {
        match self {
            Outcome::Followed => "followed",
            Outcome::Slowed(_) => "slowed",
            Outcome::Halted(_) => "halted",
        }
    }
    /// The reason of a slowed or halted tick.
    pub fn refusal(&self) -> Option<&Refusal> {
        match self {
            Outcome::Followed => None,
            Outcome::Slowed(r) | Outcome::Halted(r) => Some(r),
        }
    }
}

/// Where one leg is in the engine's walk.
#[derive(Debug, Clone, Copy, PartialEq)]
struct LegPlan {
    /// On the ground (stance, or held down)?
    down: bool,
    /// Held down while its phase says swing (a pending gait change, standing, or the
    /// start of a gait): released when its phase next enters stance.
    held: bool,
    /// Where the foot is planted (stance) or will land (swing), world, m.
    foothold: Vector3<f64>,
    /// Where the swing began, world, m.
    swing_start: Vector3<f64>,
    /// Swing progress at lift-off.
    swing_s0: f64,
}

/// The engine's state: everything a tick changes, a small `Copy` value.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LiveState {
    /// Time, s (the sum of the steps taken).
    pub t: f64,
    /// The ramped command: velocity, height, roll, pitch (the gait is `gait`).
    pub ramped: LiveCommand,
    /// The body's planar pose in the world.
    pub planar: PlanarPose,
    /// The gait walked now.
    pub gait: GaitKind,
    /// Cycle phase φ in [0, 1).
    pub phase: f64,
    /// The robot: body pose in the world and 18 joint angles.
    pub robot: HexapodState,
    legs: PerLeg<LegPlan>,
}

/// What a tick returns (SI units, world frame).
#[derive(Debug, Clone, PartialEq)]
pub struct LiveTick {
    /// The state after the tick.
    pub state: LiveState,
    /// The command being followed (after range checks).
    pub command: LiveCommand,
    /// A gait change waiting for all feet to be down.
    pub pending_gait: Option<GaitKind>,
    /// Feet by FK of the joints, world, m.
    pub feet_in_world: PerLeg<Vector3<f64>>,
    /// Foot on the ground?
    pub contact: PerLeg<bool>,
    /// Support polygon of the feet down.
    pub support: SupportPolygon,
    /// Centre of mass on the ground, world x-y, m.
    pub com_xy: Vector2<f64>,
    /// Static margin, m.
    pub margin: f64,
    /// Gait cycle time now, s.
    pub cycle_time: f64,
    /// How the command was followed.
    pub outcome: Outcome,
}

/// A checked candidate tick.
struct Candidate {
    state: LiveState,
    feet: PerLeg<Vector3<f64>>,
    contact: PerLeg<bool>,
    support: SupportPolygon,
    com_xy: Vector2<f64>,
    margin: f64,
    cycle_time: f64,
    switched: bool,
}

/// The live gait engine: a robot model, limits, the operator's command and the state.
#[derive(Debug, Clone)]
pub struct LiveEngine<'a> {
    model: &'a HexapodModel,
    limits: LiveLimits,
    command: LiveCommand,
    pending_gait: Option<GaitKind>,
    state: LiveState,
}

impl<'a> LiveEngine<'a> {
    /// An engine with the robot standing at the world's origin, tripod gait, stopped.
    ///
    /// ```
    /// use hexabot::hexapod::live::{LiveCommand, LiveEngine, LiveLimits, Outcome};
    /// use hexabot::hexapod::body_trajectory::BodyCommand;
    /// let robot = hexabot::HexapodModel::default_robot();
    /// let mut engine = LiveEngine::new(&robot, LiveLimits::default()).unwrap();
    /// let forward = BodyCommand { forward: 0.05, ..Default::default() }; // m/s
    /// engine.set_command(LiveCommand { velocity: forward, ..Default::default() }).unwrap();
    /// for _ in 0..300 {
    ///     assert_eq!(engine.tick(0.01).unwrap().outcome, Outcome::Followed); // 100 Hz
    /// }
    /// let s = engine.state();
    /// assert_eq!(s.ramped.velocity.forward, 0.05); // reached after 0.25 s at 0.2 m/s²
    /// assert!(s.planar.x > 0.1 && s.planar.y.abs() < 1e-12);
    /// ```
    pub fn new(model: &'a HexapodModel, limits: LiveLimits) -> Result<Self, LiveInputError> {
        for (name, value, unit) in [
            ("max speed", limits.max_speed, "m/s"),
            ("max yaw rate", limits.max_yaw_rate, "rad/s"),
            ("max height", limits.max_height, "m"),
            ("max tilt", limits.max_tilt, "rad"),
            ("acceleration", limits.accel, "m/s^2"),
            ("yaw acceleration", limits.yaw_accel, "rad/s^2"),
            ("height rate", limits.height_rate, "m/s"),
            ("tilt rate", limits.tilt_rate, "rad/s"),
            ("step height", limits.step_height, "m"),
        ] {
            in_range(name, value, 0.0, 1e3, unit)?;
        }
        in_range("min margin", limits.min_margin, -1.0, 1.0, "m")?;
        in_range("max tilt", limits.max_tilt, 0.0, 1.0, "rad")?;
        in_range("max height", limits.max_height, 0.0, model.body_height(), "m")?;
        let robot = model.standing_state();
        let feet = feet_in_world(model, &robot);
        let legs = feet.map(|_, f| LegPlan {
            down: true,
            held: false,
            foothold: Vector3::new(f.x, f.y, 0.0),
            swing_start: Vector3::new(f.x, f.y, 0.0),
            swing_s0: 0.0,
        });
        let gait = GaitKind::Tripod;
        let mut state = LiveState {
            t: 0.0,
            ramped: LiveCommand::default(),
            planar: PlanarPose::default(),
            gait,
            phase: 0.0,
            robot,
            legs,
        };
        state.legs = start_gait(Gait::of(gait), 0.0, state.legs);
        Ok(LiveEngine {
            model,
            limits,
            command: LiveCommand::default(),
            pending_gait: None,
            state,
        })
    }

    /// Set the command followed from the next tick on, refused (and the old one kept) if
    /// a number is outside the limits. A new gait becomes pending until the feet are down.
    pub fn set_command(&mut self, command: LiveCommand) -> Result<(), LiveInputError> {
        let l = &self.limits;
        in_range(
            "forward speed",
            command.velocity.forward,
            -l.max_speed,
            l.max_speed,
            "m/s",
        )?;
        in_range(
            "lateral speed",
            command.velocity.lateral,
            -l.max_speed,
            l.max_speed,
            "m/s",
        )?;
        in_range("speed", command.velocity.speed(), 0.0, l.max_speed, "m/s")?;
        in_range(
            "yaw rate",
            command.velocity.yaw_rate,
            -l.max_yaw_rate,
            l.max_yaw_rate,
            "rad/s",
        )?;
        in_range("height", command.height, -l.max_height, l.max_height, "m")?;
        in_range("roll", command.roll, -l.max_tilt, l.max_tilt, "rad")?;
        in_range("pitch", command.pitch, -l.max_tilt, l.max_tilt, "rad")?;
        self.command = command;
        self.pending_gait = (command.gait != self.state.gait).then_some(command.gait);
        Ok(())
    }

    /// Stop: zero velocity, ramped down at the acceleration limits (height, tilt and gait
    /// kept). A speed v reaches zero in v / `accel` seconds.
    pub fn stop(&mut self) {
        self.command.velocity = BodyCommand::default();
    }

    /// The command being followed.
    pub fn command(&self) -> &LiveCommand {
        &self.command
    }

    /// The limits.
    pub fn limits(&self) -> &LiveLimits {
        &self.limits
    }

    /// The state (after the last tick).
    pub fn state(&self) -> &LiveState {
        &self.state
    }

    /// One tick of `dt` seconds (module documentation): the checked pose, or the reason
    /// the command was slowed or halted. `dt` outside [[`MIN_STEP`], [`MAX_STEP`]] s is
    /// refused and nothing moves.
    pub fn tick(&mut self, dt: f64) -> Result<LiveTick, LiveInputError> {
        in_range("time step", dt, MIN_STEP, MAX_STEP, "s")?;
        let l = self.limits;
        let now = self.state.ramped;
        // 1. Ramp toward the command; the braking alternative ramps toward zero velocity.
        let mut ramped = ramp(&now, &self.command, &l, dt);
        ramped.gait = self.state.gait;
        let braking = LiveCommand {
            velocity: ramp_velocity(&now.velocity, &BodyCommand::default(), &l, dt),
            ..now
        };
        let stand = self.command.velocity == BodyCommand::default();
        let tick = match self.advance(&ramped, dt, stand) {
            Ok(c) => self.accept(c, Outcome::Followed),
            Err(why) => match self.advance(&braking, dt, stand) {
                Ok(c) => self.accept(c, Outcome::Slowed(why)),
                Err(_) => {
                    self.state.ramped.velocity = BodyCommand::default();
                    self.held_tick(Outcome::Halted(why))
                }
            },
        };
        Ok(tick)
    }

    fn accept(&mut self, c: Candidate, outcome: Outcome) -> LiveTick {
        if c.switched {
            self.pending_gait = None;
        }
        self.state = c.state;
        LiveTick {
            state: c.state,
            command: self.command,
            pending_gait: self.pending_gait,
            feet_in_world: c.feet,
            contact: c.contact,
            support: c.support,
            com_xy: c.com_xy,
            margin: c.margin,
            cycle_time: c.cycle_time,
            outcome,
        }
    }

    /// The data of the current state, unchanged (a halt: this pose passed its checks
    /// when it was taken, or is the standing pose).
    fn held_tick(&self, outcome: Outcome) -> LiveTick {
        let s = &self.state;
        let feet = feet_in_world(self.model, &s.robot);
        let contact = s.legs.map(|_, p| p.down);
        let com = (s.robot.world_from_body * Point3::from(self.model.body().com_in_body)).coords;
        let st = support_margin(&feet, &contact, &com);
        LiveTick {
            state: *s,
            command: self.command,
            pending_gait: self.pending_gait,
            feet_in_world: feet,
            contact,
            support: st.support,
            com_xy: st.com_xy,
            margin: st.margin.unwrap_or(f64::MIN),
            cycle_time: cycle_time(s.gait, &s.ramped.velocity),
            outcome,
        }
    }

    /// The state after `dt` at the ramped command `r`, checked (module documentation,
    /// steps 2–4); the engine is not changed.
    fn advance(&self, r: &LiveCommand, dt: f64, stand: bool) -> Result<Candidate, Refusal> {
        let model = self.model;
        let l = &self.limits;
        let mut s = self.state;
        let mut gait = Gait::of(s.gait);
        // 2. Cycle time and phase.
        let cycle = cycle_time(s.gait, &r.velocity);
        s.phase += dt / cycle;
        if s.phase >= 1.0 {
            s.phase -= 1.0;
        }
        s.t += dt;
        s.planar = s.planar.advanced(&r.velocity, dt);
        s.ramped = *r;
        let world_from_body = BodyPose {
            translation: Vector3::new(s.planar.x, s.planar.y, r.height),
            roll: r.roll,
            pitch: r.pitch,
            yaw: s.planar.yaw,
        }
        .world_from_body(model.body_height());
        // A pending gait starts once every foot is down.
        let mut switched = false;
        if let Some(next) = self.pending_gait {
            if s.legs.0.iter().all(|p| p.down) {
                s.gait = next;
                s.ramped.gait = next;
                gait = Gait::of(next);
                s.legs = start_gait(gait, s.phase, s.legs);
                switched = true;
            }
        }
        let standing_still = stand && r.velocity == BodyCommand::default();
        // 3. Feet: stance at the foothold, swing along its path.
        let mut targets = PerLeg([Vector3::zeros(); 6]);
        for leg in LegId::ALL {
            let plan = &mut s.legs[leg];
            match gait.leg_phase(leg, s.phase) {
                LegPhase::Stance(_) => {
                    plan.held = false;
                    plan.down = true; // a swing ending: foothold is its landing point
                }
                LegPhase::Swing(sw) => {
                    if plan.down && !plan.held {
                        let neutral = landing_point(model, leg, &s.planar);
                        let at_neutral = (plan.foothold - neutral).norm() <= STAND_TOL;
                        if (self.pending_gait.is_some() && !switched) || (standing_still && at_neutral) {
                            plan.held = true;
                        } else {
                            // Lift-off: land half a stance after touch-down under the
                            // predicted pose.
                            let to_touchdown = (1.0 - sw) * gait.swing_fraction() * cycle;
                            let to_mid_stance = mid_stance_time(to_touchdown, gait.duty_factor, cycle);
                            plan.swing_start = plan.foothold;
                            plan.foothold = landing_point(model, leg, &s.planar.advanced(&r.velocity, to_mid_stance));
                            plan.swing_s0 = sw;
                            plan.down = false;
                        }
                    }
                    if !plan.down {
                        let progress = if plan.swing_s0 >= 1.0 {
                            1.0
                        } else {
                            ((sw - plan.swing_s0) / (1.0 - plan.swing_s0)).clamp(0.0, 1.0)
                        };
                        targets[leg] = l
                            .swing
                            .point(&plan.swing_start, &plan.foothold, l.step_height, progress)
                            .0;
                        continue;
                    }
                }
            }
            targets[leg] = plan.foothold;
        }
        // 4. Legs by the body-pose IK, then rates and margin.
        let solved = legs_ik(model, &world_from_body, &targets, &s.robot.q);
        let mut q = PerLeg([Vector3::zeros(); 6]);
        for (leg, r) in solved.iter() {
            q[leg] = r.clone().map_err(|error| Refusal::Leg { leg, error })?;
            let rate = (q[leg] - s.robot.q[leg]) / dt;
            for j in 0..3 {
                let limit = model.limits().joint_rate[j];
                if rate[j].is_nan() || rate[j].abs() > limit {
                    return Err(Refusal::JointRate {
                        leg,
                        joint: j,
                        rate: rate[j].abs(),
                        limit,
                    });
                }
            }
        }
        s.robot = HexapodState { world_from_body, q };
        let feet = feet_in_world(model, &s.robot);
        let contact = s.legs.map(|_, p| p.down);
        let com = (world_from_body * Point3::from(model.body().com_in_body)).coords;
        let st = support_margin(&feet, &contact, &com);
        let margin = st.margin.unwrap_or(f64::MIN);
        if margin.is_nan() || margin < l.min_margin {
            return Err(Refusal::Margin {
                margin,
                min: l.min_margin,
            });
        }
        Ok(Candidate {
            state: s,
            feet,
            contact,
            support: st.support,
            com_xy: st.com_xy,
            margin,
            cycle_time: cycle,
            switched,
        })
    }
}

/// The walk's cycle time for a gait at a velocity ([`WalkParams::for_speed`] at the
/// fastest of the planar speed and the speed of a foot [`TURNING_FOOT_RADIUS`] out), s.
fn cycle_time(gait: GaitKind, v: &BodyCommand) -> f64 {
    let speed = v.speed().max(v.yaw_rate.abs() * TURNING_FOOT_RADIUS);
    WalkParams::for_speed(Gait::of(gait), speed).cycle_time
}

/// Legs at the start of a gait at phase `phase`: those caught mid-swing wait on the
/// ground for their next stance (a leg at the very start of its swing lifts at once).
fn start_gait(gait: Gait, phase: f64, legs: PerLeg<LegPlan>) -> PerLeg<LegPlan> {
    legs.map(|leg, p| LegPlan {
        held: matches!(gait.leg_phase(leg, phase), LegPhase::Swing(s) if s > 1e-6),
        ..*p
    })
}

/// One step of at most the limits from `now` toward `target` (the gait is not ramped).
fn ramp(now: &LiveCommand, target: &LiveCommand, l: &LiveLimits, dt: f64) -> LiveCommand {
    LiveCommand {
        velocity: ramp_velocity(&now.velocity, &target.velocity, l, dt),
        height: toward(now.height, target.height, l.height_rate * dt),
        roll: toward(now.roll, target.roll, l.tilt_rate * dt),
        pitch: toward(now.pitch, target.pitch, l.tilt_rate * dt),
        gait: now.gait,
    }
}

/// The planar velocity moves toward the target by at most `accel·dt` as a vector; the yaw
/// rate by at most `yaw_accel·dt`.
fn ramp_velocity(now: &BodyCommand, target: &BodyCommand, l: &LiveLimits, dt: f64) -> BodyCommand {
    let d = Vector2::new(target.forward - now.forward, target.lateral - now.lateral);
    let step = l.accel * dt;
    let norm = d.norm();
    let (forward, lateral) = if norm <= step {
        (target.forward, target.lateral)
    } else {
        let k = step / norm;
        (now.forward + d.x * k, now.lateral + d.y * k)
    };
    BodyCommand {
        forward,
        lateral,
        yaw_rate: toward(now.yaw_rate, target.yaw_rate, l.yaw_accel * dt),
    }
}

/// `now` moved toward `target` by at most `step`.
fn toward(now: f64, target: f64, step: f64) -> f64 {
    if (target - now).abs() <= step {
        target
    } else {
        now + step.copysign(target - now)
    }
}
