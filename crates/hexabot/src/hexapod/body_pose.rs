//! Body pose with the feet planted: all 18 joint angles through the legs' closed-form IK.
//!
//! Given the body's pose in the world (`world_from_body`) and the feet's points on the
//! ground (`feet_in_world`), each foot is taken into its leg's base frame,
//! `foot_in_base = leg_base_from_body · body_from_world · foot_in_world`, and solved by
//! [`crate::ik::solve_all`]; the branch nearest a seed (the standing configuration, or
//! the previous one) is kept when it lies within the joint limits. Each leg that cannot
//! take the pose gets its own typed [`LegPoseError`]: out of reach (with the distance and
//! the reach range), outside a joint limit (with the joint, value and bound), within
//! the robot's singularity margin (with the locus and the distance; a foot on the hip
//! axis is near-singular before anything else), or with a link below the ground (with
//! the depth). A body whose outline would be below the ground is refused with its depth.

use crate::hexapod::robot::{HexapodModel, HexapodState, LegId, PerLeg};
use crate::ik::IkError;
use crate::kinematics::singularity::{loci_distances, Locus};
use crate::math;
use alloc::{boxed::Box, format, string::String, vec::Vec};
use nalgebra::{IsometryMatrix3, Point3, Rotation3, Translation3, Vector3};
use thiserror::Error;

/// Why one leg cannot take a body pose.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum LegPoseError {
    /// The closed-form IK found no solution (out of reach, or outside the joint limits).
    #[error("{0}")]
    Ik(IkError),
    /// A link of the leg would be below the ground: its deepest frame origin (the
    /// links are straight segments between the mount and the frame origins, so the
    /// lowest point of the leg is one of them).
    #[error("a link would be below the ground: DH frame {frame}'s origin {depth:.4} m under it")]
    BelowGround {
        /// The DH frame whose origin is deepest: 0 the mount (the leg's base), 1 the coxa
        /// joint, … the last the foot.
        frame: usize,
        /// How far below the ground, m (> 0).
        depth: f64,
    },
    /// The solution lies within the robot's singularity margin.
    #[error("within the singularity margin: {distance:.4} {unit} from the locus '{locus}' (margin {margin:.4} {unit})", locus = .locus.as_str(), unit = .locus.distance_unit())]
    NearSingular {
        /// The locus.
        locus: Locus,
        /// Distance to it (rad for the knee, m for the coxa axis).
        distance: f64,
        /// The robot's margin, same unit.
        margin: f64,
    },
}

/// The body itself below the ground: its deepest outline vertex.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BodyBelowGround {
    /// 0-based index of the outline vertex (`BodySpec::outline_in_body`).
    pub vertex: usize,
    /// How far below the ground, m (> 0).
    pub depth: f64,
}

/// A body pose that the robot cannot take: one entry per leg, `None` for the legs that
/// can, and the body's own depth below the ground when it would be under it.
#[derive(Debug, Clone, PartialEq, Error)]
#[error("{}", self.describe())]
pub struct BodyPoseError {
    /// Per leg: why it fails, or `None` (boxed: six errors with their numbers).
    pub legs: Box<PerLeg<Option<LegPoseError>>>,
    /// The body's outline would be below the ground.
    pub body_below_ground: Option<BodyBelowGround>,
}

impl BodyPoseError {
    /// Number of failing legs.
    pub fn count(&self) -> usize {
        self.legs.0.iter().filter(|e| e.is_some()).count()
    }
    /// `N of 6 legs cannot take the body pose: leg: reason; …`, the body first when it
    /// would be below the ground.
    pub fn describe(&self) -> String {
        let mut parts = Vec::new();
        if let Some(b) = self.body_below_ground {
            parts.push(format!(
                "the body would be below the ground: its outline vertex {} {:.4} m under it",
                b.vertex + 1,
                b.depth
            ));
        }
        if self.count() > 0 {
            let legs: Vec<String> = self
                .legs
                .iter()
                .filter_map(|(id, e)| e.as_ref().map(|e| format!("{id}: {e}")))
                .collect();
            parts.push(format!(
                "{} of 6 legs cannot take the body pose: {}",
                self.count(),
                legs.join("; ")
            ));
        }
        parts.join("; ")
    }
}

/// How far below the ground (m) a point of the robot may lie before a pose is refused:
/// the feet are solved onto the ground to ~1e-15 m; 1e-9 m is far above that rounding
/// and far below anything physical.
pub const GROUND_TOL: f64 = 1e-9;

/// A body pose relative to the standing pose: translation (m) of the body frame from its
/// standing position, then roll, pitch, yaw (rad) about the body's own origin,
/// `R = Rz(yaw)·Ry(pitch)·Rx(roll)`.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct BodyPose {
    /// Translation from the standing position, world frame, m.
    pub translation: Vector3<f64>,
    /// Roll about body x, rad.
    pub roll: f64,
    /// Pitch about body y, rad.
    pub pitch: f64,
    /// Yaw about body z, rad.
    pub yaw: f64,
}

impl BodyPose {
    /// `world_from_body` for this pose over standing height `height` m.
    pub fn world_from_body(&self, height: f64) -> IsometryMatrix3<f64> {
        IsometryMatrix3::from_parts(
            Translation3::from(self.translation + Vector3::new(0.0, 0.0, height)),
            Rotation3::from_euler_angles(self.roll, self.pitch, self.yaw),
        )
    }
}

/// Joint angles of every leg for the body at `world_from_body` with the feet at
/// `feet_in_world` (m), each leg's solution nearest `seed` and checked against the joint
/// limits and the robot's singularity margin. One result per leg.
pub fn legs_ik(
    model: &HexapodModel,
    world_from_body: &IsometryMatrix3<f64>,
    feet_in_world: &PerLeg<Vector3<f64>>,
    seed: &PerLeg<Vector3<f64>>,
) -> PerLeg<Result<Vector3<f64>, LegPoseError>> {
    let body_from_world = world_from_body.inverse();
    PerLeg::from_fn(|id: LegId| {
        let leg = model.leg(id);
        let target = (leg.leg_base_from_body * body_from_world * Point3::from(feet_in_world[id])).coords;
        let tol = &model.limits().singularity;
        // On (or within the margin of) the hip axis q1 is free: near-singular, whatever
        // the IK would make of it.
        let rho = math::hypot(target.x, target.y);
        if rho <= tol.coxa_distance {
            return Err(LegPoseError::NearSingular {
                locus: Locus::FootOnCoxaAxis,
                distance: rho,
                margin: tol.coxa_distance,
            });
        }
        let q = leg.ik_seeded(&target, &seed[id]).map_err(LegPoseError::Ik)?;
        for l in loci_distances(&leg.geometry, &q, tol) {
            if l.near {
                let margin = match l.locus {
                    Locus::KneeStraightOrFolded => tol.knee_angle,
                    Locus::FootOnCoxaAxis => tol.coxa_distance,
                };
                return Err(LegPoseError::NearSingular {
                    locus: l.locus,
                    distance: l.distance,
                    margin,
                });
            }
        }
        // Every link above the ground: the frame origins in the world (the foot's is on it).
        let world_from_base = world_from_body * leg.body_from_leg_base;
        let frames = crate::kinematics::fk::frame_poses_unchecked(&leg.model, q.as_slice());
        let deepest = core::iter::once(world_from_base.translation.vector.z)
            .chain(
                frames
                    .as_slice()
                    .iter()
                    .map(|base_from_frame| (world_from_base * base_from_frame).translation.vector.z),
            )
            .map(|z| -z)
            .enumerate()
            .fold((0, f64::NEG_INFINITY), |a, b| if b.1 > a.1 { b } else { a });
        if deepest.1 > GROUND_TOL {
            return Err(LegPoseError::BelowGround {
                frame: deepest.0,
                depth: deepest.1,
            });
        }
        Ok(q)
    })
}

/// The body's deepest outline vertex below the ground for `world_from_body`, if any lies
/// deeper than [`GROUND_TOL`].
pub fn body_below_ground(model: &HexapodModel, world_from_body: &IsometryMatrix3<f64>) -> Option<BodyBelowGround> {
    model
        .body()
        .outline_in_body
        .iter()
        .enumerate()
        .map(|(vertex, v)| BodyBelowGround {
            vertex,
            depth: -(world_from_body * Point3::new(v.x, v.y, 0.0)).z,
        })
        .filter(|b| b.depth > GROUND_TOL)
        .fold(None, |a: Option<BodyBelowGround>, b| match a {
            Some(a) if a.depth >= b.depth => Some(a),
            _ => Some(b),
        })
}

/// The robot's state for a body pose relative to standing, with every foot planted at
/// its standing point: all 18 joint angles, or the legs that cannot take the pose.
///
/// ```
/// use hexabot::hexapod::body_pose::{solve_body_pose, BodyPose};
/// let robot = hexabot::HexapodModel::default_robot();
/// let pose = BodyPose { translation: nalgebra::Vector3::new(0.01, 0.0, 0.01), roll: 0.05, pitch: -0.05, yaw: 0.1 };
/// let state = solve_body_pose(&robot, &pose).unwrap();
/// let standing = hexabot::hexapod::robot::feet_in_world(&robot, &robot.standing_state());
/// let feet = hexabot::hexapod::robot::feet_in_world(&robot, &state);
/// for (id, f) in feet.iter() { assert!((f - standing[id]).norm() < 1e-9); } // planted
/// ```
pub fn solve_body_pose(model: &HexapodModel, pose: &BodyPose) -> Result<HexapodState, BodyPoseError> {
    let standing = model.standing_state();
    let feet = crate::hexapod::robot::feet_in_world(model, &standing);
    let world_from_body = pose.world_from_body(model.body_height());
    let results = legs_ik(model, &world_from_body, &feet, &standing.q);
    let body = body_below_ground(model, &world_from_body);
    if results.0.iter().any(|r| r.is_err()) || body.is_some() {
        return Err(BodyPoseError {
            legs: Box::new(results.map(|_, r| r.clone().err())),
            body_below_ground: body,
        });
    }
    Ok(HexapodState {
        world_from_body,
        q: results.map(|_, r| r.clone().unwrap_or_default()),
    })
}
