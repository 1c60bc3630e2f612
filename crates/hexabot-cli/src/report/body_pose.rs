//! The legs that cannot take a body pose, as `robot pose --json` errors and the robot
//! view report them.

use hexabot::hexapod::body_pose::{BodyPoseError, LegPoseError};
use hexabot::ik::IkError;
use serde::Serialize;

/// One leg that cannot take the pose: `{leg, kind, message}`.
#[derive(Debug, Clone, Serialize)]
pub struct PoseErrorLeg {
    /// The leg's short name (`lf`, ...).
    pub leg: &'static str,
    /// `unreachable`, `outside_limits`, `near_singular` or `ik`.
    pub kind: &'static str,
    /// The library's message.
    pub message: String,
}

impl PoseErrorLeg {
    /// Every failing leg of `e`, in `LegId` order.
    pub fn all(e: &BodyPoseError) -> Vec<PoseErrorLeg> {
        e.legs
            .iter()
            .filter_map(|(id, err)| {
                err.as_ref().map(|err| PoseErrorLeg {
                    leg: id.short(),
                    kind: match err {
                        LegPoseError::Ik(IkError::Unreachable { .. }) => "unreachable",
                        LegPoseError::Ik(IkError::OutsideLimits { .. }) => "outside_limits",
                        LegPoseError::NearSingular { .. } => "near_singular",
                        LegPoseError::Ik(_) => "ik",
                    },
                    message: err.to_string(),
                })
            })
            .collect()
    }
}
