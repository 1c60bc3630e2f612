//! The check of every frame before it is sent: finite angles inside the joint limits,
//! joint rates from the previous frame within the robot's limits, both singularity
//! margins, and pulses inside every servo's range; a frame from the walk also carries
//! the walk's own check of its ticks (reach, limits, rates, margins at the control rate).

use crate::calibration::{Calibration, Joint, PulseError, Pulses};
use hexabot::hexapod::walk::Violation;
use hexabot::kinematics::singularity::{loci_distances, Locus};
use hexabot::{HexapodModel, LegId, PerLeg};
use nalgebra::Vector3;
use thiserror::Error;

/// Relative rounding allowed on a joint rate before it counts as above its limit: a ramp
/// planned exactly at the limit computes its steps with a few roundings.
pub const RATE_ROUNDING: f64 = 1e-9;

/// Why a frame is not sent.
#[derive(Debug, Clone, Copy, PartialEq, Error)]
pub enum Fault {
    /// The walk's check of one of the frame's ticks failed.
    #[error("the walk's check (walk time {t:.3} s), leg {leg}: {kind}", t = .0.t, leg = .0.leg, kind = describe_violation(&.0.kind))]
    Planned(Violation),
    /// A joint angle is NaN or infinite.
    #[error("leg {leg} joint {joint}: the angle is not a finite number", joint = .joint.as_str())]
    NotFinite {
        /// The leg.
        leg: LegId,
        /// The joint.
        joint: Joint,
    },
    /// A joint angle outside its limits.
    #[error("leg {leg} joint {joint}: q = {q:.4} rad ({deg:.2} deg) outside its limits [{lower:.4}, {upper:.4}] rad", joint = .joint.as_str(), deg = .q.to_degrees())]
    JointLimit {
        /// The leg.
        leg: LegId,
        /// The joint.
        joint: Joint,
        /// rad.
        q: f64,
        /// rad.
        lower: f64,
        /// rad.
        upper: f64,
    },
    /// A joint moves faster than its limit from the previous frame.
    #[error("leg {leg} joint {joint}: moves at {rate:.3} rad/s from the previous frame, above its limit {limit:.3} rad/s", joint = .joint.as_str())]
    JointRate {
        /// The leg.
        leg: LegId,
        /// The joint.
        joint: Joint,
        /// |Δq| / Δt, rad/s.
        rate: f64,
        /// rad/s.
        limit: f64,
    },
    /// Inside a singularity margin.
    #[error("leg {leg}: {}", describe_near(*.locus, *.distance, *.margin))]
    NearSingular {
        /// The leg.
        leg: LegId,
        /// Which locus.
        locus: Locus,
        /// rad (knee) or m (coxa axis).
        distance: f64,
        /// The robot's margin, same unit.
        margin: f64,
    },
    /// A pulse outside its servo's range.
    #[error("{0}")]
    Pulse(PulseError),
}

fn describe_violation(kind: &hexabot::hexapod::walk::ViolationKind) -> String {
    use hexabot::hexapod::walk::ViolationKind as K;
    match *kind {
        K::OutOfReach { error } => format!("foot {:.3} mm from its target (out of reach)", error * 1e3),
        K::JointLimit {
            joint,
            value,
            lower,
            upper,
        } => format!(
            "q{} = {value:.4} rad outside its limits [{lower:.4}, {upper:.4}] rad",
            joint + 1
        ),
        K::JointRate { joint, rate, limit } => {
            format!(
                "q{} moves at {rate:.3} rad/s, above its limit {limit:.3} rad/s",
                joint + 1
            )
        }
        K::NearSingular {
            locus,
            distance,
            margin,
        } => describe_near(locus, distance, margin),
    }
}

/// A singularity margin entered, in words: the knee in deg, the hip axis in mm.
fn describe_near(locus: Locus, distance: f64, margin: f64) -> String {
    match locus {
        Locus::KneeStraightOrFolded => format!(
            "the knee (q3) is {:.2} deg from straight or folded, inside the margin {:.1} deg",
            distance.to_degrees(),
            margin.to_degrees()
        ),
        Locus::FootOnCoxaAxis => format!(
            "the foot is {:.2} mm from the hip axis, inside the margin {:.1} mm",
            distance * 1e3,
            margin * 1e3
        ),
    }
}

/// Check a frame of joint angles `q` (rad) that follows `previous` by `dt` seconds
/// (`None` for the first frame: no rate to check) and return its pulses.
pub fn check_frame(
    model: &HexapodModel,
    calibration: &Calibration,
    previous: Option<&PerLeg<Vector3<f64>>>,
    q: &PerLeg<Vector3<f64>>,
    dt: f64,
) -> Result<Pulses, Fault> {
    let limits = model.limits();
    for leg in LegId::ALL {
        let rl = model.leg(leg);
        for joint in Joint::ALL {
            let j = joint.index();
            let v = q[leg][j];
            if !v.is_finite() {
                return Err(Fault::NotFinite { leg, joint });
            }
            if let Some(l) = rl.model.joint(j).limits {
                if !l.contains(v) {
                    return Err(Fault::JointLimit {
                        leg,
                        joint,
                        q: v,
                        lower: l.lower,
                        upper: l.upper,
                    });
                }
            }
            if let Some(p) = previous {
                let rate = (v - p[leg][j]).abs() / dt;
                let limit = limits.joint_rate[j];
                if rate > limit * (1.0 + RATE_ROUNDING) {
                    return Err(Fault::JointRate {
                        leg,
                        joint,
                        rate,
                        limit,
                    });
                }
            }
        }
        let tol = &limits.singularity;
        for d in loci_distances(&rl.geometry, &q[leg], tol) {
            if d.near {
                let margin = match d.locus {
                    Locus::KneeStraightOrFolded => tol.knee_angle,
                    Locus::FootOnCoxaAxis => tol.coxa_distance,
                };
                return Err(Fault::NearSingular {
                    leg,
                    locus: d.locus,
                    distance: d.distance,
                    margin,
                });
            }
        }
    }
    calibration.pulses(q).map_err(Fault::Pulse)
}
