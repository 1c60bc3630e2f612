//! Leg files (TOML): a modified-DH table in the report's own terms.
//!
//! ```toml
//! name = "seed-leg"
//! length_unit = "mm"        # "mm" or "m"
//! angle_unit = "deg"        # "deg" or "rad": alpha, theta and revolute limits
//! [[frame]]
//! name = "coxa"
//! joint = "revolute"        # revolute: theta = q + theta; prismatic: r = q + r; fixed
//! d = 0.0
//! alpha = 0.0
//! r = 20.0
//! theta = 0.0
//! limits = [-180.0, 180.0]  # optional, inclusive
//! ```
//!
//! Every key is required except `limits`; unknown keys are errors. Values are converted
//! to SI here and nowhere else. Messages name the file, the frame and the field.

use crate::units::{AngleUnit, LengthUnit};
use anyhow::Result;
use hexabot::{DhFrame, JointKind, JointLimits, LegModel, LegSpec};
use serde::Deserialize;
use std::path::Path;

/// The embedded default leg: `models/seed-leg.toml`, compiled in.
pub const SEED_LEG_TOML: &str = include_str!("../../../models/seed-leg.toml");

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct LegFile {
    name: String,
    length_unit: LengthUnit,
    angle_unit: AngleUnit,
    #[serde(rename = "frame", default)]
    frames: Vec<FrameEntry>,
}

#[derive(Debug, Clone, Copy, Deserialize)]
#[serde(rename_all = "lowercase")]
enum JointWord {
    Revolute,
    Prismatic,
    Fixed,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct FrameEntry {
    name: String,
    joint: JointWord,
    d: f64,
    alpha: f64,
    r: f64,
    theta: f64,
    limits: Option<[f64; 2]>,
}

/// A leg loaded from a file (or the embedded default) with the units it was written in.
#[derive(Debug, Clone)]
pub struct LoadedLeg {
    /// The validated model, SI.
    pub model: LegModel,
    /// Unit of lengths in the file; outputs use it.
    pub length_unit: LengthUnit,
    /// Unit of angles in the file.
    pub angle_unit: AngleUnit,
    /// Where it came from: a path or `embedded default (models/seed-leg.toml)`.
    pub source: String,
}

/// Load `--leg FILE`, or the embedded default leg when `path` is `None`.
pub fn load(path: Option<&Path>) -> Result<LoadedLeg> {
    match path {
        None => parse(SEED_LEG_TOML, "embedded default (models/seed-leg.toml)"),
        Some(p) => {
            let text = std::fs::read_to_string(p).map_err(|e| {
                crate::failure::Failure::bad_input(format!("{}: cannot read leg file: {e}", p.display()))
            })?;
            parse(&text, &p.display().to_string())
        }
    }
}

/// Parse leg-file text; `source` names it in messages.
pub fn parse(text: &str, source: &str) -> Result<LoadedLeg> {
    let file: LegFile = toml::from_str(text)
        .map_err(|e| crate::failure::Failure::bad_input(format!("{source}: {}", e.to_string().trim_end())))?;
    if file.frames.is_empty() {
        crate::bad_input!(
            "{source}: the DH table is empty: add at least one [[frame]] (the last, joint = \"fixed\", is the foot)"
        );
    }
    let lu = file.length_unit;
    let au = file.angle_unit;
    let mut frames = Vec::with_capacity(file.frames.len());
    for (i, f) in file.frames.iter().enumerate() {
        let at = format!("{source}: frame {} ('{}')", i + 1, f.name);
        for (field, v, unit) in [
            ("d", f.d, lu.as_str()),
            ("alpha", f.alpha, au.as_str()),
            ("r", f.r, lu.as_str()),
            ("theta", f.theta, au.as_str()),
        ] {
            if !v.is_finite() {
                crate::bad_input!("{at}: {field} = {v} {unit} is not a finite number");
            }
        }
        let joint = match f.joint {
            JointWord::Revolute => JointKind::Revolute,
            JointWord::Prismatic => JointKind::Prismatic,
            JointWord::Fixed => JointKind::Fixed,
        };
        let limits = match f.limits {
            None => None,
            Some([lo, hi]) => {
                let unit = if joint == JointKind::Prismatic {
                    lu.as_str()
                } else {
                    au.as_str()
                };
                if !lo.is_finite() || !hi.is_finite() {
                    crate::bad_input!("{at}: limits = [{lo}, {hi}] {unit} are not finite numbers");
                }
                if joint == JointKind::Fixed {
                    crate::bad_input!("{at}: limits = [{lo}, {hi}] on a fixed frame, which has no joint");
                }
                if lo > hi {
                    crate::bad_input!("{at}: limits = [{lo}, {hi}] {unit}: lower > upper");
                }
                let to_si = |v| {
                    if joint == JointKind::Prismatic {
                        lu.unit_to_si(v)
                    } else {
                        au.unit_to_si(v)
                    }
                };
                Some(JointLimits {
                    lower: to_si(lo),
                    upper: to_si(hi),
                })
            }
        };
        frames.push(DhFrame {
            name: f.name.clone(),
            joint,
            d: lu.unit_to_si(f.d),
            alpha: au.unit_to_si(f.alpha),
            r: lu.unit_to_si(f.r),
            theta: au.unit_to_si(f.theta),
            limits,
        });
    }
    let model = LegModel::new(LegSpec {
        name: file.name,
        frames,
    })
    .map_err(|e| crate::failure::Failure::bad_input(format!("{source}: {e} (SI units: m, rad)")))?;
    Ok(LoadedLeg {
        model,
        length_unit: lu,
        angle_unit: au,
        source: source.to_string(),
    })
}

impl LoadedLeg {
    /// Unit of joint `j`'s variable in outputs: `rad` (revolute) or the length unit.
    pub fn joint_unit(&self, j: usize) -> &'static str {
        match self.model.joint(j).joint {
            JointKind::Prismatic => self.length_unit.as_str(),
            _ => "rad",
        }
    }

    /// A joint value from SI (rad or m) to output units (rad or the length unit).
    pub fn joint_from_si(&self, j: usize, v: f64) -> f64 {
        match self.model.joint(j).joint {
            JointKind::Prismatic => self.length_unit.si_to_unit(v),
            _ => v,
        }
    }
}
