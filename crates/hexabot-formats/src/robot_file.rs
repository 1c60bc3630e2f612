//! Robot files (TOML): a body, six legs with their mount poses, a standing pose, limits.
//!
//! The format is documented in `models/hexabot.toml` (also the embedded default robot)
//! and `docs/conventions.md`, "Robot files". Every key is required; unknown keys are
//! errors. Lengths are in the file's `length_unit`, angles in its `angle_unit` (joint
//! rates in `angle_unit` per second). A leg's model is one of:
//!
//! * `model = "NAME"`: a `[leg_model.NAME]` table of the same file, written as a leg file
//!   (its own `name`, `length_unit`, `angle_unit` and `[[frame]]` rows);
//! * `model = "default"`: the embedded seed leg (`models/seed-leg.toml`, no limits);
//! * `file = "PATH"`: a leg file, relative to the robot file.
//!
//! Values become SI here (through `units.rs` and `leg_file`); messages name the file,
//! the leg and the field.

use crate::error::{toml_error, FormatError};
use crate::leg_file;
use crate::units::{AngleUnit, LengthUnit};
use crate::Result;
use hexabot::export::{ExportError, ServoGains};
use hexabot::hexapod::robot::{mount_pose, neutral_foot_at_reach, BodySpec, HexapodLimits, MountedLegSpec};
use hexabot::kinematics::singularity::Tolerance;
use hexabot::{HexapodModel, HexapodSpec, LegId};
use nalgebra::{Vector2, Vector3};
use serde::Deserialize;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// The embedded default robot: `models/hexabot.toml`, compiled in.
pub const DEFAULT_ROBOT_TOML: &str = include_str!("../../../models/hexabot.toml");
/// How the embedded default robot is named in messages and outputs.
pub const DEFAULT_ROBOT_SOURCE: &str = "embedded default (models/hexabot.toml)";

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RobotFile {
    name: String,
    length_unit: LengthUnit,
    angle_unit: AngleUnit,
    body: BodyEntry,
    standing: StandingEntry,
    limits: LimitsEntry,
    servo: Option<ServoEntry>,
    #[serde(default)]
    leg_model: BTreeMap<String, toml::Table>,
    #[serde(rename = "leg", default)]
    legs: Vec<LegEntry>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct BodyEntry {
    mass_kg: f64,
    #[serde(deserialize_with = "crate::fixed_len::array")]
    com: [f64; 3],
    #[serde(deserialize_with = "crate::fixed_len::list")]
    outline: Vec<[f64; 2]>,
    thickness: Option<f64>,
}

/// The 18 position servos of the exports (SI, named in the keys).
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct ServoEntry {
    kp_nm_per_rad: f64,
    kv_nm_s_per_rad: f64,
    torque_limit_nm: f64,
}

/// The body's thickness when the file gives none, m: the height of the seed coxa's box.
pub const DEFAULT_BODY_THICKNESS: f64 = 0.040;

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct StandingEntry {
    body_height: f64,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct LimitsEntry {
    #[serde(deserialize_with = "crate::fixed_len::array")]
    joint_rate: [f64; 3],
    singularity_knee_angle: f64,
    singularity_coxa_distance: f64,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct LegEntry {
    id: String,
    model: Option<String>,
    file: Option<PathBuf>,
    #[serde(deserialize_with = "crate::fixed_len::array")]
    mount: [f64; 3],
    #[serde(deserialize_with = "crate::fixed_len::array")]
    mount_rpy: [f64; 3],
    neutral_reach: f64,
}

/// A robot loaded from a file (or the embedded default) with the units it was written in.
#[derive(Debug, Clone)]
pub struct LoadedRobot {
    /// The validated model, SI.
    pub model: HexapodModel,
    /// Unit of lengths in the file; outputs use it.
    pub length_unit: LengthUnit,
    /// Unit of angles in the file.
    pub angle_unit: AngleUnit,
    /// Where it came from.
    pub source: String,
    /// Where each leg's model came from, in `LegId` order.
    pub leg_sources: [String; 6],
    /// The file's `[servo]` table, when it has one.
    pub servo: Option<ServoGains>,
}

/// Load the robot file at `path`, or the embedded default robot when `None`.
pub fn load(path: Option<&Path>) -> Result<LoadedRobot> {
    match path {
        None => parse(DEFAULT_ROBOT_TOML, DEFAULT_ROBOT_SOURCE, None),
        Some(p) => {
            let text = crate::input::read_text(p, "robot file", crate::input::MAX_TOML_BYTES)?;
            parse(&text, &p.display().to_string(), p.parent())
        }
    }
}

/// Every value finite; `file` is the file, `source` where the field is (the file, or a
/// leg of it), `prefix` the field's table in the file (`leg[2].`, or empty).
fn check_finite(file: &str, source: &str, prefix: &str, field: &str, values: &[f64], unit: &str) -> Result<()> {
    for (i, v) in values.iter().enumerate() {
        if !v.is_finite() {
            let at = if values.len() > 1 {
                format!("{field}[{i}]")
            } else {
                field.to_string()
            };
            crate::bad!(
                file,
                format!("{prefix}{at}"),
                v,
                "{source}: {at} = {v} {unit} is not a finite number"
            );
        }
    }
    Ok(())
}

/// Parse robot-file text; `source` names it in messages; leg files are found relative
/// to `dir` (the robot file's directory; the current directory when `None`).
pub fn parse(text: &str, source: &str, dir: Option<&Path>) -> Result<LoadedRobot> {
    let file: RobotFile = toml::from_str(text).map_err(|e| toml_error(source, text, &e))?;
    crate::input::check_name(source, "name", &format!("{source}: name"), &file.name)?;
    let check_top = |field: &str, values: &[f64], unit: &str| check_finite(source, source, "", field, values, unit);
    let (lu, au) = (file.length_unit, file.angle_unit);
    let (l, a) = (lu.as_str(), au.as_str());
    // The margins' ranges, in the file's units, named by their field (the library checks
    // the same ranges in SI).
    let knee_max = au.si_to_unit(std::f64::consts::FRAC_PI_2);
    let knee = file.limits.singularity_knee_angle;
    if knee.is_finite() && !(0.0..knee_max).contains(&knee) {
        crate::bad!(
            source,
            "limits.singularity_knee_angle",
            knee,
            "{source}: limits.singularity_knee_angle = {knee} {a} is outside [0, {knee_max}) {a}: it is the smallest angle the knee keeps from straight or folded"
        );
    }
    let coxa = file.limits.singularity_coxa_distance;
    if coxa < 0.0 {
        crate::bad!(
            source,
            "limits.singularity_coxa_distance",
            coxa,
            "{source}: limits.singularity_coxa_distance = {coxa} {l} must be ≥ 0 {l}"
        );
    }
    check_top("body.mass_kg", &[file.body.mass_kg], "kg")?;
    check_top("body.com", &file.body.com, l)?;
    for (i, p) in file.body.outline.iter().enumerate() {
        check_top(&format!("body.outline[{i}]"), p, l)?;
    }
    if let Some(t) = file.body.thickness {
        check_top("body.thickness", &[t], l)?;
        if t <= 0.0 {
            crate::bad!(
                source,
                "body.thickness",
                t,
                "{source}: body.thickness = {t} {l} must be positive"
            );
        }
    }
    let servo = match &file.servo {
        None => None,
        Some(e) => {
            let gains = ServoGains {
                kp: e.kp_nm_per_rad,
                kv: e.kv_nm_s_per_rad,
                torque_limit: e.torque_limit_nm,
            };
            if let Err(ExportError::BadGain { name, value, bound }) = gains.validate() {
                let (key, unit) = match name {
                    "kp" => ("kp_nm_per_rad", "N·m/rad"),
                    "kv" => ("kv_nm_s_per_rad", "N·m·s/rad"),
                    _ => ("torque_limit_nm", "N·m"),
                };
                crate::bad!(
                    source,
                    format!("servo.{key}"),
                    value,
                    "{source}: servo.{key} = {value} {unit} must be a finite number {bound}"
                );
            }
            Some(gains)
        }
    };
    check_top("standing.body_height", &[file.standing.body_height], l)?;
    check_top("limits.joint_rate", &file.limits.joint_rate, &format!("{a}/s"))?;
    check_top(
        "limits.singularity_knee_angle",
        &[file.limits.singularity_knee_angle],
        a,
    )?;
    check_top(
        "limits.singularity_coxa_distance",
        &[file.limits.singularity_coxa_distance],
        l,
    )?;
    if file.legs.len() != 6 {
        crate::bad!(
            source,
            "leg",
            file.legs.len(),
            "{source}: expected 6 [[leg]] tables (lf lm lr rf rm rr), got {}",
            file.legs.len()
        );
    }
    let mut legs = Vec::with_capacity(6);
    let mut leg_sources: [String; 6] = Default::default();
    for (i, entry) in file.legs.iter().enumerate() {
        let at = format!("{source}: leg {} (id = '{}')", i + 1, entry.id);
        let table = format!("leg[{}].", i + 1);
        let key = |field: &str| format!("{table}{field}");
        let Some(id) = LegId::from_short(&entry.id) else {
            crate::bad!(source, key("id"), entry.id, "{at}: id must be one of lf lm lr rf rm rr");
        };
        check_finite(source, &at, &table, "mount", &entry.mount, l)?;
        check_finite(source, &at, &table, "mount_rpy", &entry.mount_rpy, a)?;
        check_finite(source, &at, &table, "neutral_reach", &[entry.neutral_reach], l)?;
        let loaded = match (&entry.model, &entry.file) {
            (Some(_), Some(_)) | (None, None) => {
                crate::bad!(source, key("model"), "", "{at}: give exactly one of model = \"NAME\" (a [leg_model.NAME] table or \"default\") and file = \"PATH\"")
            }
            (Some(name), None) if name == "default" => leg_file::load(None)?,
            (Some(name), None) => {
                let Some(table) = file.leg_model.get(name) else {
                    let known: Vec<_> = file.leg_model.keys().map(String::as_str).collect();
                    crate::bad!(
                        source,
                        key("model"),
                        name,
                        "{at}: model = \"{name}\" is neither \"default\" nor a [leg_model.{name}] table of this file (defined: {})",
                        if known.is_empty() { "none".to_string() } else { known.join(", ") }
                    );
                };
                let text = toml::to_string(table).map_err(|e| {
                    FormatError::bad(
                        source,
                        &format!("leg_model.{name}"),
                        "",
                        format!("{source}: [leg_model.{name}]: {e}"),
                    )
                })?;
                leg_file::parse(&text, &format!("{source}: [leg_model.{name}]"))?
            }
            (None, Some(path)) => {
                let full = dir.map(|d| d.join(path)).unwrap_or_else(|| path.clone());
                leg_file::load(Some(&full)).map_err(|e| e.within(&format!("{at}: file: ")))?
            }
        };
        leg_sources[id.index()] = loaded.source.clone();
        let xyz = entry.mount.map(|v| lu.unit_to_si(v));
        let rpy = entry.mount_rpy.map(|v| au.unit_to_si(v));
        let body_from_leg_base = mount_pose(xyz, rpy);
        // The neutral foot: `neutral_reach` from the hip axis along the leg's x0 axis, on
        // the ground (the library's rule, also for tilted mounts).
        let reach = lu.unit_to_si(entry.neutral_reach);
        let body_height = lu.unit_to_si(file.standing.body_height);
        let Some(neutral) = neutral_foot_at_reach(&body_from_leg_base, reach, body_height) else {
            let value = format!("{:?}", entry.mount_rpy);
            crate::bad!(source, key("mount_rpy"), value, "{at}: mount_rpy turns the leg's hip axis (z0) horizontal; the neutral foot at neutral_reach from it along x0 cannot be put on the ground");
        };
        legs.push(MountedLegSpec {
            id,
            name: loaded.model.name().to_string(),
            model: loaded.model,
            body_from_leg_base,
            neutral_foot_xy_in_body: neutral,
        });
    }
    let spec = HexapodSpec {
        name: file.name,
        body: BodySpec {
            outline_in_body: file
                .body
                .outline
                .iter()
                .map(|p| Vector2::new(lu.unit_to_si(p[0]), lu.unit_to_si(p[1])))
                .collect(),
            mass: file.body.mass_kg,
            com_in_body: Vector3::from(file.body.com.map(|v| lu.unit_to_si(v))),
            thickness: file.body.thickness.map_or(DEFAULT_BODY_THICKNESS, |t| lu.unit_to_si(t)),
        },
        legs,
        body_height: lu.unit_to_si(file.standing.body_height),
        limits: HexapodLimits {
            joint_rate: Vector3::from(file.limits.joint_rate.map(|v| au.unit_to_si(v))),
            singularity: Tolerance {
                knee_angle: au.unit_to_si(file.limits.singularity_knee_angle),
                coxa_distance: lu.unit_to_si(file.limits.singularity_coxa_distance),
            },
        },
    };
    let model = HexapodModel::new(spec)
        .map_err(|e| FormatError::bad(source, "", "", format!("{source}: {e} (SI units: m, rad, kg, s)")))?;
    Ok(LoadedRobot {
        model,
        length_unit: lu,
        angle_unit: au,
        source: source.to_string(),
        leg_sources,
        servo,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The file's joint-rate limit is 458.366 deg/s, 8 rad/s to 6 significant digits.
    const FILE_ROUNDING: f64 = 1e-5;

    #[test]
    fn a_bad_leg_entry_names_the_leg_field_and_value() {
        let text = DEFAULT_ROBOT_TOML.replacen("id = \"lf\"", "id = \"xx\"", 1);
        let e = parse(&text, "r.toml", None).unwrap_err();
        assert_eq!((e.file(), e.field(), e.value()), ("r.toml", "leg[1].id", "xx"));
        assert_eq!(
            e.to_string(),
            "r.toml: leg 1 (id = 'xx'): id must be one of lf lm lr rf rm rr"
        );
    }

    #[test]
    fn embedded_robot_file_is_the_librarys_default_robot() {
        let file = load(None).unwrap().model;
        let lib = HexapodModel::default_robot();
        for id in LegId::ALL {
            let (a, b) = (file.leg(id), lib.leg(id));
            assert_eq!(a.model, b.model, "{id}");
            let d = (a.body_from_leg_base.to_homogeneous() - b.body_from_leg_base.to_homogeneous()).norm();
            assert!(d < 1e-12, "{id}: mount differs by {d}");
            assert!((a.neutral_foot_in_body - b.neutral_foot_in_body).norm() < 1e-12, "{id}");
        }
        assert_eq!(file.body(), lib.body());
        assert!((file.body_height() - lib.body_height()).abs() < 1e-15);
        assert!((file.limits().joint_rate - lib.limits().joint_rate).norm() < FILE_ROUNDING);
        assert!((file.limits().singularity.knee_angle - lib.limits().singularity.knee_angle).abs() < 1e-15);
    }
}
