//! The legs that cannot take a body pose, as `robot pose` and the robot view report them
//! (`--json` error details and the message), in the robot file's units.

use crate::robot_file::LoadedRobot;
use crate::units::{AngleUnit, LengthUnit};
use hexabot::hexapod::body_pose::{BodyBelowGround, BodyPoseError, LegPoseError};
use hexabot::ik::IkError;
use hexabot::kinematics::singularity::Locus;
use serde::Serialize;

/// One leg that cannot take the pose: `{leg, kind, message}`.
#[derive(Debug, Clone, Serialize)]
pub struct PoseErrorLeg {
    /// The leg's short name (`lf`, ...), or `body` for the body below the ground.
    pub leg: &'static str,
    /// `unreachable`, `outside_limits`, `near_singular`, `below_ground` or `ik`.
    pub kind: &'static str,
    /// Why, in the robot file's units.
    pub message: String,
}

impl PoseErrorLeg {
    /// Every failing leg of `e`, in `LegId` order.
    pub fn all(robot: &LoadedRobot, e: &BodyPoseError) -> Vec<PoseErrorLeg> {
        let body = e.body_below_ground.map(|b| PoseErrorLeg {
            leg: "body",
            kind: "below_ground",
            message: body_message(robot, &b),
        });
        body.into_iter()
            .chain(e.legs.iter().filter_map(|(id, err)| {
                err.as_ref().map(|err| PoseErrorLeg {
                    leg: id.short(),
                    kind: match err {
                        LegPoseError::Ik(IkError::Unreachable { .. }) => "unreachable",
                        LegPoseError::Ik(IkError::OutsideLimits { .. }) => "outside_limits",
                        LegPoseError::NearSingular { .. } => "near_singular",
                        LegPoseError::BelowGround { .. } => "below_ground",
                        LegPoseError::Ik(_) => "ik",
                    },
                    message: leg_message(robot, err),
                })
            }))
            .collect()
    }
}

/// A length in the robot file's unit with a precision fit for it (0.01 mm, 0.00001 m).
pub fn length_text(lu: LengthUnit, v_m: f64) -> String {
    match lu {
        LengthUnit::Mm => format!("{:.2} mm", lu.si_to_unit(v_m)),
        LengthUnit::M => format!("{:.5} m", lu.si_to_unit(v_m)),
    }
}

fn body_message(robot: &LoadedRobot, b: &BodyBelowGround) -> String {
    format!(
        "the body would be below the ground: its outline vertex {} {} under it",
        b.vertex + 1,
        length_text(robot.length_unit, b.depth)
    )
}

/// `N of 6 legs cannot take the body pose: lf: reason; …`, in the robot file's units.
pub fn pose_error_message(robot: &LoadedRobot, e: &BodyPoseError) -> String {
    let mut parts = Vec::new();
    if let Some(b) = e.body_below_ground {
        parts.push(body_message(robot, &b));
    }
    if e.count() > 0 {
        let reasons: Vec<String> = e
            .legs
            .iter()
            .filter_map(|(id, err)| err.as_ref().map(|err| format!("{id}: {}", leg_message(robot, err))))
            .collect();
        parts.push(format!(
            "{} of 6 legs cannot take the body pose: {}",
            e.count(),
            reasons.join("; ")
        ));
    }
    parts.join("; ")
}

/// Why one leg cannot take the pose, from the error's numbers, lengths and angles in the
/// robot file's units with a precision fit for them (0.01 mm, 0.01 deg).
fn leg_message(robot: &LoadedRobot, err: &LegPoseError) -> String {
    let (lu, au) = (robot.length_unit, robot.angle_unit);
    let length = |v: f64| length_text(lu, v);
    let angle = |v: f64| match au {
        AngleUnit::Deg => format!("{:.2} deg", au.si_to_unit(v)),
        AngleUnit::Rad => format!("{:.4} rad", au.si_to_unit(v)),
    };
    match err {
        LegPoseError::Ik(IkError::Unreachable {
            distance,
            min_reach,
            max_reach,
            coxa,
        }) => format!(
            "out of reach: the foot would be {} from the femur joint ({} coxa branch, the nearest), outside the reach [{}, {}]",
            length(*distance),
            coxa.as_str(),
            length(*min_reach),
            length(*max_reach)
        ),
        LegPoseError::Ik(IkError::OutsideLimits { branch, violation }) => format!(
            "no solution within the joint limits: the nearest branch ({branch}) has q{} = {} beyond its {} limit {}",
            violation.joint + 1,
            angle(violation.value),
            violation.side.as_str(),
            angle(violation.bound)
        ),
        LegPoseError::NearSingular {
            locus,
            distance,
            margin,
        } => {
            let (d, m) = match locus {
                Locus::KneeStraightOrFolded => (angle(*distance), angle(*margin)),
                Locus::FootOnCoxaAxis => (length(*distance), length(*margin)),
            };
            format!(
                "within the singularity margin: {d} from the locus '{}' (margin {m})",
                locus.as_str()
            )
        }
        LegPoseError::BelowGround { frame, depth } => format!(
            "a link would be below the ground: DH frame {frame}'s origin {} under it",
            length(*depth)
        ),
        LegPoseError::Ik(other) => other.to_string(),
    }
}
