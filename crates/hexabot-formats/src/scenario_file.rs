//! Scenario files (TOML) for `hexabot simulate`: the leg, start, duration, time step,
//! integrator, command, controller and singularity policy, in the units the file names.
//!
//! ```toml
//! name = "seed-a70"
//! length_unit = "mm"              # every length (and the outputs) in this unit
//! angle_unit = "deg"              # start configuration, phases, joint-rate limit
//! leg = "../models/seed-leg.toml" # optional, relative to this file; omitted = default leg
//! duration = 4.0                  # s
//! dt = 0.001                      # s
//! integrator = "euler"            # or "rk4"
//! [start]
//! q = [30.0, 20.0, -110.0]
//! [command]
//! type = "velocity"               # or "line", "ellipse"
//! x = { profile = "sine", amplitude = 70.0, omega = 1.5707963267948966, phase = 0.0 }
//! y = { profile = "zero" }
//! z = { profile = "zero" }
//! [controller]
//! type = "open_loop"              # or "closed_loop" (gain), "damped_least_squares" (damping, gain)
//! [singularity]
//! policy = "none"                 # or "stop", "damp" (max_damping), "scale" (approach_time)
//! det_threshold = 1e5             # length_unit³
//! ```
//!
//! Unknown keys, missing keys, non-finite numbers and out-of-range values are errors
//! naming the file, the field and the value. The embedded scenarios are the files under
//! `scenarios/`, compiled in.

use crate::error::toml_error;
use crate::leg_file::{self, LoadedLeg};
use crate::units::{AngleUnit, LengthUnit};
use crate::Result;
use hexabot::control::command::{Command, Plane, TimeScaling, VelocityProfile};
use hexabot::control::experiment::{Mode, Scenario};
use hexabot::control::resolved_rate::{Controller, RateControl, SingularityPolicy, Threshold};
use hexabot::integrate::Integrator;
use nalgebra::Vector3;
use serde::Deserialize;
use std::path::{Path, PathBuf};

/// The embedded scenarios: (name, file text), the files under `scenarios/`.
pub const EMBEDDED: &[(&str, &str)] = &[
    ("seed-a70", include_str!("../../../scenarios/seed-a70.toml")),
    ("seed-a150", include_str!("../../../scenarios/seed-a150.toml")),
    ("a150-damped", include_str!("../../../scenarios/a150-damped.toml")),
    ("a150-scale", include_str!("../../../scenarios/a150-scale.toml")),
    ("ellipse-step", include_str!("../../../scenarios/ellipse-step.toml")),
    ("line", include_str!("../../../scenarios/line.toml")),
    ("seed-a70-servo", include_str!("../../../scenarios/seed-a70-servo.toml")),
    (
        "seed-a150-servo",
        include_str!("../../../scenarios/seed-a150-servo.toml"),
    ),
    (
        "ellipse-step-servo",
        include_str!("../../../scenarios/ellipse-step-servo.toml"),
    ),
];

/// The default scenario of `hexabot simulate`.
pub const DEFAULT_SCENARIO: &str = "seed-a70";

/// Default λ_max of the `damp` policy when the file gives none, m/rad.
pub const DEFAULT_MAX_DAMPING_M: f64 = 0.02;
/// Default τ of the `scale` policy when the file gives none, s.
pub const DEFAULT_APPROACH_TIME_S: f64 = 0.05;
/// Default departure tolerance, m (1 mm).
pub const DEFAULT_DEPARTURE_TOLERANCE_M: f64 = 1e-3;

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct ScenarioFile {
    name: String,
    #[serde(default)]
    description: String,
    length_unit: LengthUnit,
    angle_unit: AngleUnit,
    leg: Option<String>,
    #[serde(default)]
    mode: ModeWord,
    duration: f64,
    dt: f64,
    integrator: IntegratorWord,
    #[serde(default = "one")]
    decimation: i64,
    departure_tolerance: Option<f64>,
    start: StartEntry,
    command: CommandEntry,
    controller: ControllerEntry,
    singularity: SingularityEntry,
    /// Optional multibody run tracking the kinematic reference (`dynamics_table.rs`).
    dynamics: Option<crate::dynamics_table::DynamicsEntry>,
}

fn one() -> i64 {
    1
}

#[derive(Debug, Default, Clone, Copy, Deserialize)]
#[serde(rename_all = "snake_case")]
enum ModeWord {
    #[default]
    Kinematic,
}

/// `euler` or `rk4`, as in files and `--integrator`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum IntegratorWord {
    /// Explicit forward Euler.
    Euler,
    /// Classical fourth-order Runge–Kutta.
    Rk4,
}

impl IntegratorWord {
    /// Every word, in the order of the documentation.
    pub const ALL: [IntegratorWord; 2] = [IntegratorWord::Euler, IntegratorWord::Rk4];

    /// The word as written.
    pub fn as_str(self) -> &'static str {
        match self {
            IntegratorWord::Euler => "euler",
            IntegratorWord::Rk4 => "rk4",
        }
    }
}

impl From<IntegratorWord> for Integrator {
    fn from(w: IntegratorWord) -> Self {
        match w {
            IntegratorWord::Euler => Integrator::Euler,
            IntegratorWord::Rk4 => Integrator::Rk4,
        }
    }
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct StartEntry {
    q: Vec<f64>,
}

#[derive(Debug, Deserialize)]
#[serde(tag = "type", rename_all = "snake_case", deny_unknown_fields)]
enum CommandEntry {
    Velocity {
        x: ProfileEntry,
        y: ProfileEntry,
        z: ProfileEntry,
    },
    Line {
        #[serde(deserialize_with = "crate::fixed_len::array")]
        to: [f64; 3],
        duration: f64,
        #[serde(default)]
        time_scaling: TimeScaling,
    },
    Ellipse {
        #[serde(default, deserialize_with = "crate::fixed_len::option")]
        centre: Option<[f64; 3]>,
        #[serde(deserialize_with = "crate::fixed_len::array")]
        radii: [f64; 2],
        plane: Plane,
        period: f64,
    },
}

#[derive(Debug, Clone, Copy, Deserialize)]
#[serde(tag = "profile", rename_all = "snake_case", deny_unknown_fields)]
enum ProfileEntry {
    Zero {},
    Constant {
        velocity: f64,
    },
    Sine {
        amplitude: f64,
        omega: f64,
        #[serde(default)]
        phase: f64,
    },
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct ControllerEntry {
    #[serde(rename = "type")]
    kind: ControllerWord,
    gain: Option<f64>,
    damping: Option<f64>,
    max_joint_rate: Option<f64>,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
enum ControllerWord {
    OpenLoop,
    ClosedLoop,
    DampedLeastSquares,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct SingularityEntry {
    policy: PolicyWord,
    det_threshold: f64,
    sigma_min_threshold: Option<f64>,
    max_damping: Option<f64>,
    approach_time: Option<f64>,
}

/// `none`, `stop`, `damp` or `scale`, as in files and `--policy`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum PolicyWord {
    /// Detect and report only (the seed's behaviour).
    None,
    /// Halt the leg at the first near-singular sample.
    Stop,
    /// Damped least squares inside the threshold.
    Damp,
    /// Slow the command down while approaching the singularity.
    Scale,
}

impl PolicyWord {
    /// Every word, in the order of the documentation.
    pub const ALL: [PolicyWord; 4] = [PolicyWord::None, PolicyWord::Stop, PolicyWord::Damp, PolicyWord::Scale];

    /// The word as written.
    pub fn as_str(self) -> &'static str {
        match self {
            PolicyWord::None => "none",
            PolicyWord::Stop => "stop",
            PolicyWord::Damp => "damp",
            PolicyWord::Scale => "scale",
        }
    }
}

/// A scenario ready to run, with what the outputs need to state units and sources.
#[derive(Debug, Clone)]
pub struct LoadedScenario {
    /// Scenario name.
    pub name: String,
    /// One-line description.
    pub description: String,
    /// Where it came from: a path or `embedded scenario NAME (scenarios/NAME.toml)`.
    pub source: String,
    /// The scenario file's text (copied to the output directory).
    pub text: String,
    /// The leg it runs on.
    pub leg: LoadedLeg,
    /// The leg file's path when not the embedded default.
    pub leg_path: Option<PathBuf>,
    /// Length unit of the file and of the outputs.
    pub length_unit: LengthUnit,
    /// The library scenario, SI.
    pub scenario: Scenario,
    /// Parameters for a `--policy` override: λ_max (m/rad) and τ (s).
    pub max_damping: f64,
    /// τ of the `scale` policy, s.
    pub approach_time: f64,
    /// The multibody run on top of the kinematic reference, when the file has `[dynamics]`.
    pub dynamics: Option<hexabot::control::servo_tracking::TrackingSettings>,
}

/// Load a scenario file, or an embedded scenario by name (the default one when neither
/// is given).
pub fn load(file: Option<&Path>, name: Option<&str>) -> Result<LoadedScenario> {
    match (file, name) {
        (Some(p), _) => load_file(p),
        (None, name) => embedded(name.unwrap_or(DEFAULT_SCENARIO), "--scenario "),
    }
}

/// Load the scenario file at `path`; its leg path is relative to its directory.
pub fn load_file(path: &Path) -> Result<LoadedScenario> {
    let text = crate::input::read_text(path, "scenario file", crate::input::MAX_TOML_BYTES)?;
    let base = path.parent().map(Path::to_path_buf).unwrap_or_default();
    parse(&text, &path.display().to_string(), Some(&base))
}

/// The embedded scenario `name`; `asked` says how it was asked for in the message of
/// an unknown name (`--scenario `, or empty).
pub fn embedded(name: &str, asked: &str) -> Result<LoadedScenario> {
    let Some((n, text)) = EMBEDDED.iter().find(|(n, _)| *n == name) else {
        let names: Vec<&str> = EMBEDDED.iter().map(|(n, _)| *n).collect();
        crate::bad!(
            format!("{asked}{name}"),
            "",
            name,
            "{asked}{name}: no embedded scenario of that name; the embedded ones are {}",
            names.join(", ")
        );
    };
    parse(text, &format!("embedded scenario {n} (scenarios/{n}.toml)"), None)
}

/// Parse scenario text; `source` names it in messages; `base` is the directory leg paths
/// are relative to (`None` for embedded scenarios, which use the embedded default leg).
pub fn parse(text: &str, source: &str, base: Option<&Path>) -> Result<LoadedScenario> {
    let f: ScenarioFile = toml::from_str(text).map_err(|e| toml_error(source, text, &e))?;
    let lu = f.length_unit;
    let au = f.angle_unit;
    let (l, a) = (lu.as_str(), au.as_str());
    let finite = |field: &str, v: f64, unit: &str| -> Result<f64> {
        if v.is_finite() {
            Ok(v)
        } else {
            crate::bad!(
                source,
                field,
                v,
                "{source}: {field} = {v} {unit} is not a finite number"
            )
        }
    };
    let positive = |field: &str, v: f64, unit: &str| -> Result<f64> {
        finite(field, v, unit)?;
        if v > 0.0 {
            Ok(v)
        } else {
            crate::bad!(source, field, v, "{source}: {field} = {v} {unit} must be > 0")
        }
    };
    let non_negative = |field: &str, v: f64, unit: &str| -> Result<f64> {
        finite(field, v, unit)?;
        if v >= 0.0 {
            Ok(v)
        } else {
            crate::bad!(source, field, v, "{source}: {field} = {v} {unit} must be >= 0")
        }
    };
    // The leg.
    let (leg, leg_path) = match &f.leg {
        None => (leg_file::load(None)?, None),
        Some(p) => {
            let path = base.map(|b| b.join(p)).unwrap_or_else(|| PathBuf::from(p));
            let leg = leg_file::load(Some(&path)).map_err(|e| e.within(&format!("{source}: leg = \"{p}\": ")))?;
            (leg, Some(path))
        }
    };
    if leg.model.geometry().is_none() {
        crate::bad!(
            source,
            "leg",
            f.leg.as_deref().unwrap_or(""),
            "{source}: leg '{}' ({}) does not have the report's structure (three revolute joints: hip about z0, \
             femur and tibia in the vertical plane, a fixed foot); simulate needs its closed forms",
            leg.model.name(),
            leg.source
        );
    }
    // Times.
    let dt = positive("dt", f.dt, "s")?;
    let duration = non_negative("duration", f.duration, "s")?;
    if duration / dt > hexabot::control::experiment::MAX_STEPS as f64 {
        crate::bad!(
            source,
            "duration",
            duration,
            "{source}: duration / dt = {duration} s / {dt} s = {:.3e} steps is more than {}",
            duration / dt,
            hexabot::control::experiment::MAX_STEPS
        );
    }
    if f.decimation < 1 {
        crate::bad!(
            source,
            "decimation",
            f.decimation,
            "{source}: decimation = {} must be an integer >= 1",
            f.decimation
        );
    }
    // Start.
    if f.start.q.len() != 3 {
        crate::bad!(
            source,
            "start.q",
            format!("{:?}", f.start.q),
            "{source}: start.q has {} values; the leg has 3 joints (q1, q2, q3 in {a})",
            f.start.q.len()
        );
    }
    let mut q0 = Vector3::zeros();
    for (i, &v) in f.start.q.iter().enumerate() {
        q0[i] = au.unit_to_si(finite(&format!("start.q[{}]", i + 1), v, a)?);
    }
    if let Err(e) = leg.model.check_joints(q0.as_slice(), true) {
        let value = format!("{:?}", f.start.q);
        crate::bad!(
            source,
            "start.q",
            value,
            "{source}: start.q = {value} {a}: {e} (SI units: rad)"
        );
    }
    let g = *leg.model.geometry().expect("checked above");
    let start_foot = g.foot_position(&q0);
    // Command.
    let vel = format!("{l}/s");
    let profile = |axis: &str, p: ProfileEntry| -> Result<VelocityProfile> {
        Ok(match p {
            ProfileEntry::Zero {} => VelocityProfile::Zero,
            ProfileEntry::Constant { velocity } => VelocityProfile::Constant {
                velocity: lu.unit_to_si(finite(&format!("command.{axis}.velocity"), velocity, &vel)?),
            },
            ProfileEntry::Sine {
                amplitude,
                omega,
                phase,
            } => VelocityProfile::Sine {
                amplitude: lu.unit_to_si(finite(&format!("command.{axis}.amplitude"), amplitude, &vel)?),
                omega: finite(&format!("command.{axis}.omega"), omega, "rad/s")?,
                phase: au.unit_to_si(finite(&format!("command.{axis}.phase"), phase, a)?),
            },
        })
    };
    let point = |field: &str, p: [f64; 3]| -> Result<Vector3<f64>> {
        let mut v = Vector3::zeros();
        for i in 0..3 {
            v[i] = lu.unit_to_si(finite(&format!("{field}[{}]", i + 1), p[i], l)?);
        }
        Ok(v)
    };
    let command = match f.command {
        CommandEntry::Velocity { x, y, z } => Command::Velocity([profile("x", x)?, profile("y", y)?, profile("z", z)?]),
        CommandEntry::Line {
            to,
            duration,
            time_scaling,
        } => Command::Line {
            to: point("command.to", to)?,
            duration: positive("command.duration", duration, "s")?,
            scaling: time_scaling,
        },
        CommandEntry::Ellipse {
            centre,
            radii,
            plane,
            period,
        } => {
            let ra = lu.unit_to_si(positive("command.radii[1]", radii[0], l)?);
            let rb = lu.unit_to_si(positive("command.radii[2]", radii[1], l)?);
            let centre = match centre {
                Some(c) => point("command.centre", c)?,
                None => start_foot - plane.axes().0 * ra,
            };
            Command::Ellipse {
                centre,
                radii: [ra, rb],
                plane,
                period: positive("command.period", period, "s")?,
            }
        }
    };
    // Controller.
    let c = &f.controller;
    let gain = |c: &ControllerEntry| -> Result<f64> {
        match c.gain {
            Some(g) => non_negative("controller.gain", g, "1/s"),
            None => crate::bad!(
                source,
                "controller.gain",
                "",
                "{source}: controller.gain (1/s) is required for type = \"{}\"",
                if c.kind == ControllerWord::ClosedLoop {
                    "closed_loop"
                } else {
                    "damped_least_squares"
                }
            ),
        }
    };
    let controller = match c.kind {
        ControllerWord::OpenLoop => {
            if c.gain.is_some() || c.damping.is_some() {
                let field = if c.gain.is_some() {
                    "controller.gain"
                } else {
                    "controller.damping"
                };
                let value = c.gain.or(c.damping).unwrap_or_default();
                crate::bad!(
                    source,
                    field,
                    value,
                    "{source}: controller.gain and controller.damping do not apply to type = \"open_loop\""
                );
            }
            Controller::OpenLoop
        }
        ControllerWord::ClosedLoop => {
            if c.damping.is_some() {
                crate::bad!(
                    source,
                    "controller.damping",
                    c.damping.unwrap_or_default(),
                    "{source}: controller.damping applies to type = \"damped_least_squares\", not \"closed_loop\""
                );
            }
            Controller::ClosedLoop { gain: gain(c)? }
        }
        ControllerWord::DampedLeastSquares => Controller::DampedLeastSquares {
            damping: match c.damping {
                Some(d) => lu.unit_to_si(non_negative("controller.damping", d, &format!("{l}/rad"))?),
                None => crate::bad!(
                    source,
                    "controller.damping",
                    "",
                    "{source}: controller.damping ({l}/rad) is required for type = \"damped_least_squares\""
                ),
            },
            gain: gain(c)?,
        },
    };
    let max_joint_rate = match c.max_joint_rate {
        Some(v) => Some(au.unit_to_si(positive("controller.max_joint_rate", v, &format!("{a}/s"))?)),
        None => None,
    };
    // Singularity policy.
    let s = &f.singularity;
    let det = non_negative("singularity.det_threshold", s.det_threshold, &format!("{l}^3"))? * lu.metres().powi(3);
    let sigma_min = match s.sigma_min_threshold {
        Some(v) => Some(lu.unit_to_si(non_negative("singularity.sigma_min_threshold", v, &format!("{l}/rad"))?)),
        None => None,
    };
    if s.max_damping.is_some() && s.policy != PolicyWord::Damp {
        crate::bad!(
            source,
            "singularity.max_damping",
            s.max_damping.unwrap_or_default(),
            "{source}: singularity.max_damping applies to policy = \"damp\" only"
        );
    }
    if s.approach_time.is_some() && s.policy != PolicyWord::Scale {
        crate::bad!(
            source,
            "singularity.approach_time",
            s.approach_time.unwrap_or_default(),
            "{source}: singularity.approach_time applies to policy = \"scale\" only"
        );
    }
    let max_damping = match s.max_damping {
        Some(v) => lu.unit_to_si(positive("singularity.max_damping", v, &format!("{l}/rad"))?),
        None => DEFAULT_MAX_DAMPING_M,
    };
    let approach_time = match s.approach_time {
        Some(v) => positive("singularity.approach_time", v, "s")?,
        None => DEFAULT_APPROACH_TIME_S,
    };
    let departure_tolerance = match f.departure_tolerance {
        Some(v) => lu.unit_to_si(positive("departure_tolerance", v, l)?),
        None => DEFAULT_DEPARTURE_TOLERANCE_M,
    };
    let scenario = Scenario {
        mode: match f.mode {
            ModeWord::Kinematic => Mode::Kinematic,
        },
        q0,
        duration,
        dt,
        integrator: f.integrator.into(),
        command,
        control: RateControl {
            controller,
            policy: policy_of(s.policy, max_damping, approach_time),
            threshold: Threshold { det, sigma_min },
            max_joint_rate,
        },
        decimation: f.decimation as usize,
        departure_tolerance,
        loci_tolerance: Default::default(),
    };
    if let Err(e) = scenario.validate() {
        crate::bad!(source, "", "", "{source}: {e} (SI units)");
    }
    let dynamics = match &f.dynamics {
        Some(d) => Some(d.setup(source, &scenario.command)?),
        None => None,
    };
    Ok(LoadedScenario {
        dynamics,
        name: f.name,
        description: f.description,
        source: source.to_string(),
        text: text.to_string(),
        leg,
        leg_path,
        length_unit: lu,
        scenario,
        max_damping,
        approach_time,
    })
}

/// The library policy for a policy word with its parameters (λ_max in m/rad, τ in s).
pub fn policy_of(word: PolicyWord, max_damping: f64, approach_time: f64) -> SingularityPolicy {
    match word {
        PolicyWord::None => SingularityPolicy::None,
        PolicyWord::Stop => SingularityPolicy::Stop,
        PolicyWord::Damp => SingularityPolicy::Damp { max_damping },
        PolicyWord::Scale => SingularityPolicy::Scale { approach_time },
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn seed_with(from: &str, to: &str) -> Result<LoadedScenario> {
        let text = EMBEDDED[0].1;
        assert!(text.contains(from), "{from}");
        parse(&text.replacen(from, to, 1), "s.toml", None)
    }

    #[test]
    fn every_embedded_scenario_loads() {
        for (name, _) in EMBEDDED {
            let sc = embedded(name, "").unwrap();
            assert_eq!(sc.name, *name);
        }
    }

    #[test]
    fn out_of_range_values_name_field_and_value() {
        let e = seed_with("dt = 0.001", "dt = -0.001").unwrap_err();
        assert_eq!((e.file(), e.field(), e.value()), ("s.toml", "dt", "-0.001"));
        assert_eq!(e.to_string(), "s.toml: dt = -0.001 s must be > 0");
        let e = seed_with("q = [30.0, 20.0, -110.0]", "q = [30.0, 20.0]").unwrap_err();
        assert_eq!((e.field(), e.value()), ("start.q", "[30.0, 20.0]"));
        assert_eq!(
            e.to_string(),
            "s.toml: start.q has 2 values; the leg has 3 joints (q1, q2, q3 in deg)"
        );
        let e = seed_with("type = \"open_loop\"", "type = \"closed_loop\"").unwrap_err();
        assert_eq!((e.field(), e.value()), ("controller.gain", ""));
        assert_eq!(
            e.to_string(),
            "s.toml: controller.gain (1/s) is required for type = \"closed_loop\""
        );
    }

    #[test]
    fn unknown_keys_and_embedded_names_are_named() {
        let e = seed_with("[controller]", "[controller]\ngian = 1.0").unwrap_err();
        assert_eq!(e.field(), "controller.gian");
        assert!(e.to_string().contains("unknown field `gian`"), "{e}");
        let e = embedded("seed-a71", "--scenario ").unwrap_err();
        assert_eq!((e.file(), e.value()), ("--scenario seed-a71", "seed-a71"));
        assert!(
            e.to_string().starts_with(
                "--scenario seed-a71: no embedded scenario of that name; the embedded ones are seed-a70, "
            ),
            "{e}"
        );
    }

    #[test]
    fn a_dynamics_table_with_a_parameter_its_actuator_does_not_use_is_refused() {
        let text = EMBEDDED.iter().find(|(n, _)| *n == "seed-a70-servo").unwrap().1;
        let text = text.replacen(
            "actuator = \"position_servo\"",
            "actuator = \"position_servo\"\ngain = 1.0",
            1,
        );
        let e = parse(&text, "s.toml", None).unwrap_err();
        assert_eq!((e.field(), e.value()), ("dynamics.gain", "1"));
        assert_eq!(
            e.to_string(),
            "s.toml: dynamics.gain does not apply to actuator = \"position_servo\""
        );
    }
}
