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
//! Every key above is required except `limits`; unknown keys are errors. Values are
//! converted to SI here and nowhere else. Messages name the file, the frame and the field.
//!
//! Dynamics (all optional):
//!
//! ```toml
//! mass_unit = "g"              # "kg" (default) or "g": unit of `mass`
//! gravity = [0.0, 0.0, -9.81]  # m/s² in frame 0 (this is the default)
//! [[frame]]
//! # …
//! mass = 80.0                  # mass_unit; needs `com` and one of `inertia`, `box`
//! com = [45.0, 0.0, 0.0]       # length_unit, in this frame
//! inertia = [ixx, iyy, izz, ixy, ixz, iyz]  # about the com, this frame's axes, mass_unit·length_unit²
//! box = [90.0, 20.0, 30.0]     # or: a uniform solid box, extents along x, y, z (length_unit)
//! friction_viscous = 0.0       # N·m·s/rad (N·s/m for prismatic joints), SI
//! friction_coulomb = 0.0       # N·m (N), SI
//! armature = 0.0               # rotor inertia at the joint, kg·m² (kg), SI
//! ```

use crate::units::{inertia_to_si, AngleUnit, LengthUnit, MassUnit};
use anyhow::Result;
use hexabot::{DhFrame, Inertial, JointFriction, JointKind, JointLimits, LegModel, LegSpec};
use nalgebra::{Matrix3, Vector3};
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
    #[serde(default)]
    mass_unit: MassUnit,
    #[serde(default, deserialize_with = "crate::fixed_len::option")]
    gravity: Option<[f64; 3]>,
    #[serde(rename = "frame", default)]
    frames: Vec<FrameEntry>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct FrameEntry {
    name: String,
    joint: JointKind,
    d: f64,
    alpha: f64,
    r: f64,
    theta: f64,
    #[serde(default, deserialize_with = "crate::fixed_len::option")]
    limits: Option<[f64; 2]>,
    mass: Option<f64>,
    #[serde(default, deserialize_with = "crate::fixed_len::option")]
    com: Option<[f64; 3]>,
    #[serde(default, deserialize_with = "crate::fixed_len::option")]
    inertia: Option<[f64; 6]>,
    #[serde(rename = "box", default, deserialize_with = "crate::fixed_len::option")]
    box_extents: Option<[f64; 3]>,
    friction_viscous: Option<f64>,
    friction_coulomb: Option<f64>,
    armature: Option<f64>,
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
    /// Unit of masses in the file (`leg show` prints masses and inertias in it).
    pub mass_unit: MassUnit,
    /// Where it came from: a path or `embedded default (models/seed-leg.toml)`.
    pub source: String,
}

/// Load `--leg FILE`, or the embedded default leg when `path` is `None`.
pub fn load(path: Option<&Path>) -> Result<LoadedLeg> {
    match path {
        None => parse(SEED_LEG_TOML, "embedded default (models/seed-leg.toml)"),
        Some(p) => {
            let text = crate::input::read_text(p, "leg file", crate::input::MAX_TOML_BYTES)?;
            parse(&text, &p.display().to_string())
        }
    }
}

/// Parse leg-file text; `source` names it in messages.
pub fn parse(text: &str, source: &str) -> Result<LoadedLeg> {
    let file: LegFile = toml::from_str(text).map_err(|e| {
        crate::failure::Failure::bad_input(format!("{source}: {}", crate::input::quote_message(&e.to_string())))
    })?;
    if file.frames.is_empty() {
        crate::bad_input!(
            "{source}: the DH table is empty: add at least one [[frame]] (the last, joint = \"fixed\", is the foot)"
        );
    }
    crate::input::check_name(&format!("{source}: name"), &file.name)?;
    for (i, f) in file.frames.iter().enumerate() {
        crate::input::check_name(&format!("{source}: frame {}: name", i + 1), &f.name)?;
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
        let joint = f.joint;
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
        let inertial = inertial_of(f, &at, lu, file.mass_unit)?;
        let joint_param = |field: &str, v: Option<f64>, unit: &str| -> Result<f64> {
            let Some(v) = v else { return Ok(0.0) };
            if !v.is_finite() || v < 0.0 {
                crate::bad_input!("{at}: {field} = {v} {unit} must be a finite number ≥ 0");
            }
            if joint == JointKind::Fixed && v != 0.0 {
                crate::bad_input!("{at}: {field} = {v} {unit} on a fixed frame, which has no joint");
            }
            Ok(v)
        };
        let prismatic = joint == JointKind::Prismatic;
        let friction = JointFriction {
            viscous: joint_param(
                "friction_viscous",
                f.friction_viscous,
                if prismatic { "N·s/m" } else { "N·m·s/rad" },
            )?,
            coulomb: joint_param(
                "friction_coulomb",
                f.friction_coulomb,
                if prismatic { "N" } else { "N·m" },
            )?,
        };
        let armature = joint_param("armature", f.armature, if prismatic { "kg" } else { "kg·m²" })?;
        frames.push(DhFrame {
            name: f.name.clone(),
            joint,
            d: lu.unit_to_si(f.d),
            alpha: au.unit_to_si(f.alpha),
            r: lu.unit_to_si(f.r),
            theta: au.unit_to_si(f.theta),
            limits,
            inertial,
            friction,
            armature,
        });
    }
    let gravity = match file.gravity {
        None => hexabot::STANDARD_GRAVITY,
        Some(g) => {
            if g.iter().any(|v| !v.is_finite()) {
                crate::bad_input!("{source}: gravity = [{}, {}, {}] m/s² is not finite", g[0], g[1], g[2]);
            }
            Vector3::from(g)
        }
    };
    let model = LegModel::new(LegSpec {
        name: file.name,
        frames,
        gravity,
    })
    .map_err(|e| crate::failure::Failure::bad_input(format!("{source}: {e} (SI units: m, rad)")))?;
    Ok(LoadedLeg {
        model,
        length_unit: lu,
        angle_unit: au,
        mass_unit: file.mass_unit,
        source: source.to_string(),
    })
}

/// The frame's `mass`, `com`, `inertia` / `box` → an SI inertial, or `None` when absent.
fn inertial_of(f: &FrameEntry, at: &str, lu: LengthUnit, mu: MassUnit) -> Result<Option<Inertial>> {
    let (l, m) = (lu.as_str(), mu.as_str());
    let Some(mass) = f.mass else {
        for (key, given) in [
            ("com", f.com.is_some()),
            ("inertia", f.inertia.is_some()),
            ("box", f.box_extents.is_some()),
        ] {
            if given {
                crate::bad_input!("{at}: {key} is given without mass: add mass = … ({m})");
            }
        }
        return Ok(None);
    };
    if !mass.is_finite() || mass < 0.0 {
        crate::bad_input!("{at}: mass = {mass} {m} must be a finite number ≥ 0");
    }
    let Some(com) = f.com else {
        crate::bad_input!("{at}: mass = {mass} {m} needs com = [x, y, z] ({l}, in this frame)");
    };
    if com.iter().any(|v| !v.is_finite()) {
        crate::bad_input!("{at}: com = [{}, {}, {}] {l} is not finite", com[0], com[1], com[2]);
    }
    let com_si = Vector3::from(com.map(|v| lu.unit_to_si(v)));
    let mass_si = mu.unit_to_si(mass);
    let result = match (f.inertia, f.box_extents) {
        (Some(_), Some(_)) => crate::bad_input!("{at}: give either inertia or box, not both"),
        (None, None) => crate::bad_input!(
            "{at}: mass = {mass} {m} needs inertia = [ixx, iyy, izz, ixy, ixz, iyz] ({m}·{l}², about the com) or box = [lx, ly, lz] ({l})"
        ),
        (Some(i), None) => {
            if i.iter().any(|v| !v.is_finite()) {
                crate::bad_input!("{at}: inertia = {i:?} {m}·{l}² has a non-finite entry");
            }
            let s = i.map(|v| inertia_to_si(v, mu, lu));
            #[rustfmt::skip]
            let tensor = Matrix3::new(
                s[0], s[3], s[4],
                s[3], s[1], s[5],
                s[4], s[5], s[2],
            );
            Inertial::new(mass_si, com_si, tensor)
                .map_err(|e| crate::failure::Failure::bad_input(format!("{at}: inertia = {i:?} {m}·{l}²: {e} (SI)")))?
        }
        (None, Some(b)) => {
            if b.iter().any(|v| !v.is_finite() || *v < 0.0) {
                crate::bad_input!("{at}: box = [{}, {}, {}] {l} must be finite numbers ≥ 0", b[0], b[1], b[2]);
            }
            let ext = Vector3::from(b.map(|v| lu.unit_to_si(v)));
            Inertial::solid_box(mass_si, ext, com_si)
                .map_err(|e| crate::failure::Failure::bad_input(format!("{at}: box: {e} (SI)")))?
        }
    };
    Ok(Some(result))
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
