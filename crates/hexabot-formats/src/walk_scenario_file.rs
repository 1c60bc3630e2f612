//! Walk scenario files (TOML): the gait settings and a list of body-command segments,
//! read by `hexabot walk --scenario` and `hexabot drive --scenario`
//! (`docs/formats/scenario-file.md`, walk part). Values become SI here; messages name the
//! file, the segment and the field.
//!
//! ```toml
//! length_unit = "mm"        # of forward, lateral, step_height
//! angle_unit = "deg"        # of yaw_rate (per second)
//! gait = "tripod"           # optional: tripod | ripple | wave | tetrapod
//! swing = "ellipse"         # optional: ellipse | bezier | cycloid
//! step_height = 30.0        # optional
//! cycle_time = 1.5          # optional, s
//! [[segment]]
//! duration = 4.0            # s
//! forward = 50.0            # length_unit/s, optional (0)
//! lateral = 0.0             # length_unit/s, optional (0)
//! yaw_rate = 0.0            # angle_unit/s, optional (0)
//! body_height = -20.0       # length_unit, optional (0): the body's offset from standing,
//! body_forward = 0.0        #   reached body_ramp s into the segment (default: its
//! body_lateral = 0.0        #   duration) from the previous segment's, then held
//! body_roll = 0.0           # angle_unit, optional (0)
//! body_pitch = 5.0          # angle_unit, optional (0): positive puts the nose down
//! body_yaw = 0.0            # angle_unit, optional (0): relative to the heading
//! body_ramp = 1.0           # s, optional
//! ```

use crate::error::toml_error;
use crate::error::FormatError;
use crate::units::{AngleUnit, LengthUnit};
use crate::Result;
use hexabot::hexapod::body_pose::BodyPose;
use hexabot::hexapod::body_trajectory::{BodyCommand, BodyTarget, Scenario, Segment};
use hexabot::hexapod::gait::{Gait, GaitKind};
use hexabot::hexapod::swing::SwingPath;
use hexabot::hexapod::walk::WalkParams;
use serde::Deserialize;
use std::path::Path;

/// Gait words, in files and on the command line.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum GaitWord {
    /// Two alternating tripods, duty factor 1/2.
    Tripod,
    /// One leg per side, sides half a cycle apart, duty factor 3/4.
    Ripple,
    /// One leg at a time, duty factor 5/6.
    Wave,
    /// Diagonal pairs in turn, duty factor 2/3.
    Tetrapod,
}

impl GaitWord {
    /// Every word, in the order of the documentation.
    pub const ALL: [GaitWord; 4] = [GaitWord::Tripod, GaitWord::Ripple, GaitWord::Wave, GaitWord::Tetrapod];

    /// The library's gait.
    pub fn kind(self) -> GaitKind {
        match self {
            GaitWord::Tripod => GaitKind::Tripod,
            GaitWord::Ripple => GaitKind::Ripple,
            GaitWord::Wave => GaitKind::Wave,
            GaitWord::Tetrapod => GaitKind::Tetrapod,
        }
    }

    /// The word as written.
    pub fn as_str(self) -> &'static str {
        match self {
            GaitWord::Tripod => "tripod",
            GaitWord::Ripple => "ripple",
            GaitWord::Wave => "wave",
            GaitWord::Tetrapod => "tetrapod",
        }
    }
}

/// Swing path words, in files and on the command line.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum SwingWord {
    /// Half an ellipse (the seed report's elliptic step).
    Ellipse,
    /// Cubic Bézier.
    Bezier,
    /// Cycloid.
    Cycloid,
}

impl SwingWord {
    /// Every word, in the order of the documentation.
    pub const ALL: [SwingWord; 3] = [SwingWord::Ellipse, SwingWord::Bezier, SwingWord::Cycloid];

    /// The library's swing path.
    pub fn path(self) -> SwingPath {
        match self {
            SwingWord::Ellipse => SwingPath::Ellipse,
            SwingWord::Bezier => SwingPath::Bezier,
            SwingWord::Cycloid => SwingPath::Cycloid,
        }
    }

    /// The word as written.
    pub fn as_str(self) -> &'static str {
        match self {
            SwingWord::Ellipse => "ellipse",
            SwingWord::Bezier => "bezier",
            SwingWord::Cycloid => "cycloid",
        }
    }
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct ScenarioFile {
    length_unit: LengthUnit,
    angle_unit: AngleUnit,
    gait: Option<GaitWord>,
    swing: Option<SwingWord>,
    step_height: Option<f64>,
    cycle_time: Option<f64>,
    #[serde(rename = "segment", default)]
    segments: Vec<SegmentEntry>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct SegmentEntry {
    duration: f64,
    #[serde(default)]
    forward: f64,
    #[serde(default)]
    lateral: f64,
    #[serde(default)]
    yaw_rate: f64,
    #[serde(default)]
    body_height: f64,
    #[serde(default)]
    body_forward: f64,
    #[serde(default)]
    body_lateral: f64,
    #[serde(default)]
    body_roll: f64,
    #[serde(default)]
    body_pitch: f64,
    #[serde(default)]
    body_yaw: f64,
    body_ramp: Option<f64>,
}

/// A body offset as typed (lengths in `lu`, angles in `au`) → the library's target.
pub struct TypedBody {
    /// Forward shift, length unit.
    pub forward: f64,
    /// Lateral shift, length unit.
    pub lateral: f64,
    /// Height offset from standing, length unit.
    pub height: f64,
    /// Roll, angle unit.
    pub roll: f64,
    /// Pitch, angle unit (positive: nose down).
    pub pitch: f64,
    /// Yaw relative to the heading, angle unit.
    pub yaw: f64,
    /// Ramp time, s (default: the segment's duration).
    pub ramp: Option<f64>,
}

impl TypedBody {
    /// Checked finite (naming `at` and the key or flag of each number, `names` in the
    /// order forward, lateral, height, roll, pitch, yaw, ramp) and converted to SI.
    pub fn target(
        &self,
        at: &str,
        names: [&str; 7],
        lu: LengthUnit,
        au: AngleUnit,
        duration: f64,
    ) -> Result<BodyTarget> {
        let (l, a) = (lu.as_str(), au.as_str());
        let len = |v: f64, name: &str| finite(v, &format!("{at}{name}"), l).map(|v| lu.unit_to_si(v));
        let ang = |v: f64, name: &str| finite(v, &format!("{at}{name}"), a).map(|v| au.unit_to_si(v));
        let ramp = match self.ramp {
            Some(r) => positive(r, &format!("{at}{}", names[6]), "s")?,
            None => duration,
        };
        Ok(BodyTarget {
            pose: BodyPose {
                translation: nalgebra::Vector3::new(
                    len(self.forward, names[0])?,
                    len(self.lateral, names[1])?,
                    len(self.height, names[2])?,
                ),
                roll: ang(self.roll, names[3])?,
                pitch: ang(self.pitch, names[4])?,
                yaw: ang(self.yaw, names[5])?,
            },
            ramp,
        })
    }
}

/// The scenario file's body keys, in [`TypedBody::target`]'s order.
const BODY_KEYS: [&str; 7] = [
    "body_forward",
    "body_lateral",
    "body_height",
    "body_roll",
    "body_pitch",
    "body_yaw",
    "body_ramp",
];

/// A walk scenario file, in SI.
#[derive(Debug, Clone)]
pub struct WalkScenarioFile {
    /// The command segments (speeds m/s, yaw rates rad/s).
    pub segments: Vec<Segment>,
    /// The body's offset and attitude each segment ramps to (one per segment, SI).
    pub body: Vec<BodyTarget>,
    /// The gait, if the file gives one.
    pub gait: Option<GaitWord>,
    /// The swing path, if given.
    pub swing: Option<SwingWord>,
    /// The swing height, m, if given.
    pub step_height: Option<f64>,
    /// The gait cycle, s, if given.
    pub cycle_time: Option<f64>,
    /// The file's path, for messages.
    pub source: String,
}

/// `value` if positive and finite; else refused, naming `what` (where it is: a flag, or
/// `FILE: segment N: FIELD`) and `unit`.
pub fn positive(value: f64, what: &str, unit: &str) -> Result<f64> {
    if !(value.is_finite() && value > 0.0) {
        let (file, field) = split_what(what);
        crate::bad!(
            file,
            field,
            value,
            "{what} = {value} {unit} must be a positive finite number"
        );
    }
    Ok(value)
}

/// `value` if finite; else refused, naming `what` and `unit` (as [`positive`]).
pub fn finite(value: f64, what: &str, unit: &str) -> Result<f64> {
    if !value.is_finite() {
        let (file, field) = split_what(what);
        crate::bad!(file, field, value, "{what} = {value} {unit} is not a finite number");
    }
    Ok(value)
}

/// `FILE: segment N: FIELD` → (`FILE`, `segment[N].FIELD`); `FILE: FIELD` → (`FILE`,
/// `FIELD`); a flag → (the flag, empty).
fn split_what(what: &str) -> (String, String) {
    let parts: Vec<&str> = what.rsplitn(3, ": ").collect();
    match parts.as_slice() {
        [field, segment, file] if segment.starts_with("segment ") => (
            file.to_string(),
            format!("segment[{}].{field}", segment.trim_start_matches("segment ")),
        ),
        [field, rest @ ..] if !rest.is_empty() => (
            rest.iter().rev().copied().collect::<Vec<_>>().join(": "),
            field.to_string(),
        ),
        _ => (what.to_string(), String::new()),
    }
}

/// Read the walk scenario at `path`.
pub fn read(path: &Path) -> Result<WalkScenarioFile> {
    let text = crate::input::read_text(path, "scenario file", crate::input::MAX_TOML_BYTES)?;
    parse(&text, &path.display().to_string())
}

/// A walk scenario from its TOML `text`; `at` names it in messages (a path, or where the
/// text came from).
pub fn parse(text: &str, at: &str) -> Result<WalkScenarioFile> {
    let at = at.to_string();
    let f: ScenarioFile = toml::from_str(text).map_err(|e| toml_error(&at, text, &e))?;
    if f.segments.is_empty() {
        crate::bad!(
            at,
            "segment",
            "",
            "{at}: no [[segment]]: a scenario needs at least one command segment"
        );
    }
    let (lu, au) = (f.length_unit, f.angle_unit);
    let mut segments = Vec::new();
    let mut body = Vec::new();
    for (i, s) in f.segments.iter().enumerate() {
        let seg = format!("{at}: segment {}", i + 1);
        positive(s.duration, &format!("{seg}: duration"), "s")?;
        let typed = TypedBody {
            forward: s.body_forward,
            lateral: s.body_lateral,
            height: s.body_height,
            roll: s.body_roll,
            pitch: s.body_pitch,
            yaw: s.body_yaw,
            ramp: s.body_ramp,
        };
        body.push(typed.target(&format!("{seg}: "), BODY_KEYS, lu, au, s.duration)?);
        let v = format!("{}/s", lu.as_str());
        let w = format!("{}/s", au.as_str());
        segments.push(Segment {
            duration: s.duration,
            command: BodyCommand {
                forward: lu.unit_to_si(finite(s.forward, &format!("{seg}: forward"), &v)?),
                lateral: lu.unit_to_si(finite(s.lateral, &format!("{seg}: lateral"), &v)?),
                yaw_rate: au.unit_to_si(finite(s.yaw_rate, &format!("{seg}: yaw_rate"), &w)?),
            },
        });
    }
    let height = match f.step_height {
        Some(h) => Some(lu.unit_to_si(positive(h, &format!("{at}: step_height"), lu.as_str())?)),
        None => None,
    };
    let cycle = match f.cycle_time {
        Some(c) => Some(positive(c, &format!("{at}: cycle_time"), "s")?),
        None => None,
    };
    Ok(WalkScenarioFile {
        segments,
        body,
        gait: f.gait,
        swing: f.swing,
        step_height: height,
        cycle_time: cycle,
        source: at,
    })
}

/// The library's scenario of the command `segments` and the `body` targets (one per
/// segment), as `hexabot walk` plans it: without body targets when every one is level at
/// standing height. `source` names the input in messages.
pub fn body_scenario(segments: Vec<Segment>, body: Vec<BodyTarget>, source: &str) -> Result<Scenario> {
    let scenario =
        Scenario::new(segments).map_err(|e| FormatError::bad(source, "segment", "", format!("{source}: {e}")))?;
    if body.iter().all(|b| b.pose == BodyPose::default()) {
        return Ok(scenario); // level at standing height: no body targets
    }
    scenario
        .with_body(body)
        .map_err(|e| FormatError::bad(source, "segment", "", format!("{source}: {e}")))
}

/// The walker's parameters for `scenario` with `gait` and `swing`, the swing height (m)
/// and the cycle time (s) when given (else the library's choice for the scenario), at the
/// control tick `tick` (s), as `hexabot walk` sets them; not yet validated
/// ([`WalkParams::validate`]).
pub fn walk_params(
    scenario: &Scenario,
    gait: GaitWord,
    swing: SwingWord,
    step_height: Option<f64>,
    cycle_time: Option<f64>,
    tick: f64,
) -> WalkParams {
    let mut params = WalkParams::for_scenario(Gait::of(gait.kind()), scenario);
    params.swing = swing.path();
    if let Some(h) = step_height {
        params.step_height = h;
    }
    if let Some(c) = cycle_time {
        params.cycle_time = c;
    }
    params.tick = tick;
    params
}

impl WalkScenarioFile {
    /// The walk this file describes, as `hexabot walk --scenario FILE` plans it without
    /// flags: its [`body_scenario`], and its [`walk_params`] with its gait (tripod when
    /// not given) and swing path (ellipse) at the control tick `tick` (s), validated.
    pub fn plan(&self, tick: f64) -> Result<(Scenario, WalkParams, GaitWord)> {
        let scenario = body_scenario(self.segments.clone(), self.body.clone(), &self.source)?;
        let gait = self.gait.unwrap_or(GaitWord::Tripod);
        let swing = self.swing.unwrap_or(SwingWord::Ellipse);
        let params = walk_params(&scenario, gait, swing, self.step_height, self.cycle_time, tick);
        params.validate().map_err(|e| {
            let source = &self.source;
            FormatError::bad(source, "", "", format!("walk parameters ({source}): {e}"))
        })?;
        Ok((scenario, params, gait))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn where_a_value_is_becomes_file_and_field() {
        assert_eq!(
            split_what("walks/a.toml: segment 2: body_pitch"),
            ("walks/a.toml".to_string(), "segment[2].body_pitch".to_string())
        );
        assert_eq!(
            split_what("walks/a.toml: step_height"),
            ("walks/a.toml".to_string(), "step_height".to_string())
        );
        assert_eq!(split_what("--speed"), ("--speed".to_string(), String::new()));
    }

    #[test]
    fn a_non_positive_duration_names_its_segment() {
        let e = positive(-1.0, "w.toml: segment 3: duration", "s").unwrap_err();
        assert_eq!(
            (e.file(), e.field(), e.value()),
            ("w.toml", "segment[3].duration", "-1")
        );
        assert_eq!(
            e.to_string(),
            "w.toml: segment 3: duration = -1 s must be a positive finite number"
        );
    }
}
