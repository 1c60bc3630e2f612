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

use crate::error::{toml_error, FormatError};
use crate::units::{inertia_to_si, AngleUnit, LengthUnit, MassUnit};
use crate::Result;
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

/// How the embedded default leg is named in messages and outputs.
pub const SEED_LEG_SOURCE: &str = "embedded default (models/seed-leg.toml)";

/// Load the leg file at `path`, or the embedded default leg when `path` is `None`.
pub fn load(path: Option<&Path>) -> Result<LoadedLeg> {
    match path {
        None => parse(SEED_LEG_TOML, SEED_LEG_SOURCE),
        Some(p) => {
            let text = crate::input::read_text(p, "leg file", crate::input::MAX_TOML_BYTES)?;
            parse(&text, &p.display().to_string())
        }
    }
}

/// Parse leg-file text; `source` names it in messages.
pub fn parse(text: &str, source: &str) -> Result<LoadedLeg> {
    let file: LegFile = toml::from_str(text).map_err(|e| toml_error(source, text, &e))?;
    if file.frames.is_empty() {
        crate::bad!(
            source,
            "frame",
            "",
            "{source}: the DH table is empty: add at least one [[frame]] (the last, joint = \"fixed\", is the foot)"
        );
    }
    crate::input::check_name(source, "name", &format!("{source}: name"), &file.name)?;
    for (i, f) in file.frames.iter().enumerate() {
        let field = format!("frame[{}].name", i + 1);
        crate::input::check_name(source, &field, &format!("{source}: frame {}: name", i + 1), &f.name)?;
    }
    let lu = file.length_unit;
    let au = file.angle_unit;
    let mut frames = Vec::with_capacity(file.frames.len());
    for (i, f) in file.frames.iter().enumerate() {
        let at = format!("{source}: frame {} ('{}')", i + 1, f.name);
        let key = |field: &str| format!("frame[{}].{field}", i + 1);
        for (field, v, unit) in [
            ("d", f.d, lu.as_str()),
            ("alpha", f.alpha, au.as_str()),
            ("r", f.r, lu.as_str()),
            ("theta", f.theta, au.as_str()),
        ] {
            if !v.is_finite() {
                crate::bad!(
                    source,
                    key(field),
                    v,
                    "{at}: {field} = {v} {unit} is not a finite number"
                );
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
                let value = format!("[{lo}, {hi}]");
                if !lo.is_finite() || !hi.is_finite() {
                    crate::bad!(
                        source,
                        key("limits"),
                        value,
                        "{at}: limits = [{lo}, {hi}] {unit} are not finite numbers"
                    );
                }
                if joint == JointKind::Fixed {
                    crate::bad!(
                        source,
                        key("limits"),
                        value,
                        "{at}: limits = [{lo}, {hi}] on a fixed frame, which has no joint"
                    );
                }
                if lo > hi {
                    crate::bad!(
                        source,
                        key("limits"),
                        value,
                        "{at}: limits = [{lo}, {hi}] {unit}: lower > upper"
                    );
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
        let inertial = inertial_of(f, source, i + 1, &at, lu, file.mass_unit)?;
        let joint_param = |field: &str, v: Option<f64>, unit: &str| -> Result<f64> {
            let Some(v) = v else { return Ok(0.0) };
            if !v.is_finite() || v < 0.0 {
                crate::bad!(
                    source,
                    key(field),
                    v,
                    "{at}: {field} = {v} {unit} must be a finite number ≥ 0"
                );
            }
            if joint == JointKind::Fixed && v != 0.0 {
                crate::bad!(
                    source,
                    key(field),
                    v,
                    "{at}: {field} = {v} {unit} on a fixed frame, which has no joint"
                );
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
                let value = format!("[{}, {}, {}]", g[0], g[1], g[2]);
                crate::bad!(
                    source,
                    "gravity",
                    value,
                    "{source}: gravity = {value} m/s² is not finite"
                );
            }
            Vector3::from(g)
        }
    };
    let model = LegModel::new(LegSpec {
        name: file.name,
        frames,
        gravity,
    })
    .map_err(|e| FormatError::bad(source, "frame", "", format!("{source}: {e} (SI units: m, rad)")))?;
    Ok(LoadedLeg {
        model,
        length_unit: lu,
        angle_unit: au,
        mass_unit: file.mass_unit,
        source: source.to_string(),
    })
}

/// The frame's `mass`, `com`, `inertia` / `box` → an SI inertial, or `None` when absent.
fn inertial_of(
    f: &FrameEntry,
    source: &str,
    frame: usize,
    at: &str,
    lu: LengthUnit,
    mu: MassUnit,
) -> Result<Option<Inertial>> {
    let (l, m) = (lu.as_str(), mu.as_str());
    let key = |field: &str| format!("frame[{frame}].{field}");
    let Some(mass) = f.mass else {
        for (field, given) in [
            ("com", f.com.is_some()),
            ("inertia", f.inertia.is_some()),
            ("box", f.box_extents.is_some()),
        ] {
            if given {
                crate::bad!(
                    source,
                    key("mass"),
                    "",
                    "{at}: {field} is given without mass: add mass = … ({m})"
                );
            }
        }
        return Ok(None);
    };
    if !mass.is_finite() || mass < 0.0 {
        crate::bad!(
            source,
            key("mass"),
            mass,
            "{at}: mass = {mass} {m} must be a finite number ≥ 0"
        );
    }
    let Some(com) = f.com else {
        crate::bad!(
            source,
            key("com"),
            "",
            "{at}: mass = {mass} {m} needs com = [x, y, z] ({l}, in this frame)"
        );
    };
    if com.iter().any(|v| !v.is_finite()) {
        let value = format!("[{}, {}, {}]", com[0], com[1], com[2]);
        crate::bad!(source, key("com"), value, "{at}: com = {value} {l} is not finite");
    }
    let com_si = Vector3::from(com.map(|v| lu.unit_to_si(v)));
    let mass_si = mu.unit_to_si(mass);
    let result = match (f.inertia, f.box_extents) {
        (Some(_), Some(_)) => crate::bad!(source, key("box"), "", "{at}: give either inertia or box, not both"),
        (None, None) => crate::bad!(
            source,
            key("inertia"),
            "",
            "{at}: mass = {mass} {m} needs inertia = [ixx, iyy, izz, ixy, ixz, iyz] ({m}·{l}², about the com) or box = [lx, ly, lz] ({l})"
        ),
        (Some(i), None) => {
            if i.iter().any(|v| !v.is_finite()) {
                crate::bad!(source, key("inertia"), format!("{i:?}"), "{at}: inertia = {i:?} {m}·{l}² has a non-finite entry");
            }
            let s = i.map(|v| inertia_to_si(v, mu, lu));
            #[rustfmt::skip]
            let tensor = Matrix3::new(
                s[0], s[3], s[4],
                s[3], s[1], s[5],
                s[4], s[5], s[2],
            );
            Inertial::new(mass_si, com_si, tensor)
                .map_err(|e| {
                    FormatError::bad(source, &key("inertia"), format!("{i:?}"), format!("{at}: inertia = {i:?} {m}·{l}²: {e} (SI)"))
                })?
        }
        (None, Some(b)) => {
            if b.iter().any(|v| !v.is_finite() || *v < 0.0) {
                let value = format!("[{}, {}, {}]", b[0], b[1], b[2]);
                crate::bad!(source, key("box"), value, "{at}: box = {value} {l} must be finite numbers ≥ 0");
            }
            let ext = Vector3::from(b.map(|v| lu.unit_to_si(v)));
            Inertial::solid_box(mass_si, ext, com_si)
                .map_err(|e| {
                    let value = format!("[{}, {}, {}]", b[0], b[1], b[2]);
                    FormatError::bad(source, &key("box"), value, format!("{at}: box: {e} (SI)"))
                })?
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

#[cfg(test)]
mod tests {
    use super::*;

    /// The seed leg's text with `from` replaced by `to`.
    fn seed_with(from: &str, to: &str) -> String {
        assert!(SEED_LEG_TOML.contains(from), "{from}");
        SEED_LEG_TOML.replacen(from, to, 1)
    }

    #[test]
    fn the_embedded_leg_is_the_librarys_seed_leg() {
        let leg = load(None).unwrap();
        assert_eq!(leg.model, LegModel::seed_default());
        assert_eq!(leg.source, SEED_LEG_SOURCE);
        assert_eq!((leg.length_unit, leg.angle_unit), (LengthUnit::Mm, AngleUnit::Deg));
    }

    #[test]
    fn a_bad_value_names_the_file_frame_field_and_value() {
        let text = seed_with("r = 20.0", "r = nan");
        let e = parse(&text, "leg.toml").unwrap_err();
        assert_eq!((e.file(), e.field(), e.value()), ("leg.toml", "frame[1].r", "NaN"));
        assert_eq!(
            e.to_string(),
            "leg.toml: frame 1 ('coxa'): r = NaN mm is not a finite number"
        );
    }

    #[test]
    fn a_bad_unit_word_is_the_parsers_message_with_the_field() {
        let e = parse(&seed_with("length_unit = \"mm\"", "length_unit = \"inch\""), "leg.toml").unwrap_err();
        assert_eq!((e.field(), e.value()), ("length_unit", "\"inch\""));
        assert!(e.to_string().starts_with("leg.toml: TOML parse error"), "{e}");
        assert!(e.to_string().contains("unknown variant `inch`"), "{e}");
    }

    #[test]
    fn a_missing_file_keeps_the_operating_systems_error() {
        let e = load(Some(Path::new("/nonexistent/leg.toml"))).unwrap_err();
        match &e {
            FormatError::Read { source, .. } => assert_eq!(source.kind(), std::io::ErrorKind::NotFound),
            other => panic!("{other:?}"),
        }
        assert!(
            e.to_string()
                .starts_with("/nonexistent/leg.toml: cannot read leg file: "),
            "{e}"
        );
    }
}
