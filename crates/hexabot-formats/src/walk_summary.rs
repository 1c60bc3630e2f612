//! The walk's `summary.json` (`hexabot walk`, `walk --json`, and the Python package's
//! `Robot.walk`): one `#[derive(Serialize)]` structure, lengths in the robot file's
//! length unit, angles in rad, times in s (`docs/formats/walk-output.md`); and each
//! violation of an infeasible walk in words and numbers.

use crate::units::LengthUnit;
use hexabot::hexapod::body_trajectory::Scenario;
use hexabot::hexapod::walk::{Violation, ViolationKind, WalkParams, WalkReport};
use hexabot::LegId;
use serde::Serialize;
use std::collections::BTreeMap;

/// What a walk's summary is made of.
pub struct WalkRun<'a> {
    /// The robot's name.
    pub robot_name: &'a str,
    /// Where the robot came from (a path, or the embedded default's name).
    pub robot_source: &'a str,
    /// The length unit of the summary (the robot file's).
    pub length_unit: LengthUnit,
    /// The walk's body command over time.
    pub scenario: &'a Scenario,
    /// The gait, swing and timing.
    pub params: &'a WalkParams,
    /// The gait's name.
    pub gait_name: &'static str,
    /// Where the body command came from (a scenario file, or the flags).
    pub scenario_source: &'a str,
    /// The walk's report.
    pub report: &'a WalkReport,
    /// Samples kept.
    pub samples: usize,
    /// Ticks per second.
    pub control_rate_hz: f64,
    /// Samples kept per second.
    pub output_rate_hz: f64,
    /// The files of the output directory (empty when nothing is written).
    pub files: &'a [&'static str],
}

/// A violation in words: time, leg and what was violated, lengths in `lu`.
pub fn describe(v: &Violation, lu: LengthUnit) -> String {
    let l = lu.as_str();
    let what = match v.kind {
        ViolationKind::OutOfReach { error } => {
            format!("foot {:.3} {l} from its target (out of reach)", lu.si_to_unit(error))
        }
        ViolationKind::JointLimit {
            joint,
            value,
            lower,
            upper,
        } => format!(
            "q{} = {:.2} deg outside its limits [{:.1}, {:.1}] deg",
            joint + 1,
            value.to_degrees(),
            lower.to_degrees(),
            upper.to_degrees()
        ),
        ViolationKind::JointRate { joint, rate, limit } => {
            format!(
                "q{} moves at {rate:.2} rad/s, above its limit {limit:.2} rad/s",
                joint + 1
            )
        }
        ViolationKind::NearSingular {
            locus,
            distance,
            margin,
        } => match locus {
            hexabot::kinematics::singularity::Locus::KneeStraightOrFolded => format!(
                "knee {:.2} deg from straight/folded (margin {:.1} deg)",
                distance.to_degrees(),
                margin.to_degrees()
            ),
            hexabot::kinematics::singularity::Locus::FootOnCoxaAxis => format!(
                "foot {:.2} {l} from the hip axis (margin {:.1} {l})",
                lu.si_to_unit(distance),
                lu.si_to_unit(margin)
            ),
        },
    };
    format!("t = {:.3} s, leg {} ({}): {what}", v.t, v.leg, v.leg.describe())
}

/// A violation in the summary and in the `infeasible` error's details: lengths in the
/// length unit, angles in rad, the kind's own numbers beside the common ones.
#[derive(Debug, Serialize)]
pub struct ViolationOut {
    t: f64,
    leg: &'static str,
    kind: &'static str,
    message: String,
    #[serde(flatten)]
    numbers: ViolationNumbers,
}

/// The numbers of one kind of violation.
#[derive(Debug, Serialize)]
#[serde(untagged)]
enum ViolationNumbers {
    OutOfReach {
        error: f64,
    },
    JointLimit {
        joint: usize,
        value: f64,
        lower: f64,
        upper: f64,
    },
    JointRate {
        joint: usize,
        rate: f64,
        limit: f64,
    },
    NearSingular {
        locus: &'static str,
        distance: f64,
        margin: f64,
        distance_unit: &'static str,
    },
}

impl ViolationOut {
    /// The violation `v`, lengths in `lu`.
    pub fn new(v: &Violation, lu: LengthUnit) -> Self {
        let numbers = match v.kind {
            ViolationKind::OutOfReach { error } => ViolationNumbers::OutOfReach {
                error: lu.si_to_unit(error),
            },
            ViolationKind::JointLimit {
                joint,
                value,
                lower,
                upper,
            } => ViolationNumbers::JointLimit {
                joint: joint + 1,
                value,
                lower,
                upper,
            },
            ViolationKind::JointRate { joint, rate, limit } => ViolationNumbers::JointRate {
                joint: joint + 1,
                rate,
                limit,
            },
            ViolationKind::NearSingular {
                locus,
                distance,
                margin,
            } => {
                let on_axis = matches!(locus, hexabot::kinematics::singularity::Locus::FootOnCoxaAxis);
                let (distance, margin, distance_unit) = if on_axis {
                    (lu.si_to_unit(distance), lu.si_to_unit(margin), lu.as_str())
                } else {
                    (distance, margin, "rad")
                };
                ViolationNumbers::NearSingular {
                    locus: locus.as_str(),
                    distance,
                    margin,
                    distance_unit,
                }
            }
        };
        ViolationOut {
            t: v.t,
            leg: v.leg.short(),
            kind: v.kind.as_str(),
            message: describe(v, lu),
            numbers,
        }
    }
}

/// The gait of the summary: lengths in the length unit.
#[derive(Debug, Serialize)]
struct GaitOut {
    name: &'static str,
    duty_factor: f64,
    /// Each leg's phase offset, by its short name.
    phase_offsets: BTreeMap<String, f64>,
    cycle_time: f64,
    swing: &'static str,
    step_height: f64,
    step_length_at_max_speed: f64,
}

/// One segment of the scenario: speeds in the length unit per second.
#[derive(Debug, Serialize)]
struct SegmentOut {
    duration: f64,
    forward: f64,
    lateral: f64,
    yaw_rate: f64,
}

/// The worst stability margin and when it occurs.
#[derive(Debug, Serialize)]
struct MinMargin {
    value: f64,
    t: f64,
}

/// The infeasible samples and the first violations.
#[derive(Debug, Serialize)]
struct Infeasible {
    samples: u64,
    violations: u64,
    first: Vec<ViolationOut>,
}

/// The walk's summary: `summary.json`, the `--json` output, and the text lines.
#[derive(Debug, Serialize)]
pub struct WalkSummary {
    robot: String,
    robot_source: String,
    scenario_source: String,
    length_unit: &'static str,
    angle_unit: &'static str,
    time_unit: &'static str,
    speed_unit: String,
    yaw_rate_unit: &'static str,
    gait: GaitOut,
    control_rate_hz: f64,
    output_rate_hz: f64,
    duration: f64,
    ticks: u64,
    samples: usize,
    segments: Vec<SegmentOut>,
    distance_travelled: f64,
    /// Final body position (x, y), length unit.
    displacement: [f64; 2],
    /// Final heading, rad.
    final_heading: f64,
    min_margin: MinMargin,
    infeasible: Infeasible,
    files: Vec<&'static str>,
}

impl WalkSummary {
    /// The summary of the walk `w`.
    pub fn new(w: &WalkRun) -> Self {
        let lu = w.length_unit;
        let s = |v: f64| lu.si_to_unit(v);
        let (p, report) = (w.params, w.report);
        let segments = w
            .scenario
            .segments()
            .iter()
            .map(|g| SegmentOut {
                duration: g.duration,
                forward: s(g.command.forward),
                lateral: s(g.command.lateral),
                yaw_rate: g.command.yaw_rate,
            })
            .collect();
        let phase_offsets = LegId::ALL
            .iter()
            .map(|&id| (id.short().to_string(), p.gait.phase_offsets[id]))
            .collect();
        WalkSummary {
            robot: w.robot_name.to_string(),
            robot_source: w.robot_source.to_string(),
            scenario_source: w.scenario_source.to_string(),
            length_unit: lu.as_str(),
            angle_unit: "rad",
            time_unit: "s",
            speed_unit: format!("{}/s", lu.as_str()),
            yaw_rate_unit: "rad/s",
            gait: GaitOut {
                name: w.gait_name,
                duty_factor: p.gait.duty_factor,
                phase_offsets,
                cycle_time: p.cycle_time,
                swing: p.swing.as_str(),
                step_height: s(p.step_height),
                step_length_at_max_speed: s(p.step_length(w.scenario.max_speed())),
            },
            control_rate_hz: w.control_rate_hz,
            output_rate_hz: w.output_rate_hz,
            duration: w.scenario.duration(),
            ticks: report.ticks,
            samples: w.samples,
            segments,
            distance_travelled: s(report.path_length),
            displacement: [s(report.final_body.x), s(report.final_body.y)],
            final_heading: report.final_body.yaw,
            min_margin: MinMargin {
                value: s(report.min_margin.0),
                t: report.min_margin.1,
            },
            infeasible: Infeasible {
                samples: report.infeasible_samples,
                violations: report.violation_count,
                first: report
                    .violations
                    .iter()
                    .take(100)
                    .map(|v| ViolationOut::new(v, lu))
                    .collect(),
            },
            files: w.files.to_vec(),
        }
    }

    /// The summary for people, naming the directory written.
    pub fn text(&self, out: &str) -> String {
        let l = self.length_unit;
        format!(
            "walk: {} gait, {} swing, cycle {:.3} s, {:.1} s at {} Hz ({} samples written at {} Hz)\n\
             body travelled {:.1} {l}, ended at ({:.1}, {:.1}) {l} heading {:.2} deg\n\
             minimum stability margin {:.1} {l} at t = {:.3} s; infeasible samples: {}\n\
             wrote {}\n",
            self.gait.name,
            self.gait.swing,
            self.gait.cycle_time,
            self.duration,
            self.control_rate_hz,
            self.samples,
            self.output_rate_hz,
            self.distance_travelled,
            self.displacement[0],
            self.displacement[1],
            self.final_heading.to_degrees(),
            self.min_margin.value,
            self.min_margin.t,
            self.infeasible.samples,
            out
        )
    }
}
