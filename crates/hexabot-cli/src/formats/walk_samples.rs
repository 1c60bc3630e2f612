//! The walk's `samples.csv`: written by `walk`, read back by `view --robot --replay`.
//!
//! Columns (`docs/conventions.md`, "Walk output"): `t [s]`, `body_x/y/z [u]`,
//! `body_roll/pitch/yaw [rad]`, the 18 joints `<leg>_q<j> [rad]` and their rates
//! `<leg>_qd<j> [rad/s]`, the feet in the world `<leg>_foot_x/y/z [u]`, the contact flags
//! `<leg>_contact` (1 stance, 0 swing), `com_x/y [u]`, `support_vertices` and
//! `margin [u]` (u the robot file's length unit).
//!
//! The reader (`docs/conventions.md`, "Replay files", robot part) takes by header name:
//! `t [s]`; the 18 joints `<leg>_q<j>` (rad or deg; or `q1 … q18` in `LegId` order);
//! optional `body_x/y/z` (mm or m), `body_roll/pitch/yaw` (rad or deg), `<leg>_contact`
//! and `margin` (plotted). Values are converted to SI; messages name the file, line and
//! column.

use super::table::{read_summary, Table};
use crate::failure::Failure;
use crate::output::write_atomic;
use crate::robot_file::LoadedRobot;
use crate::units::{AngleUnit, LengthUnit};
use anyhow::{anyhow, Result};
use hexabot::hexapod::walk::TickData;
use hexabot::{HexapodState, LegId, PerLeg};
use nalgebra::{IsometryMatrix3, Rotation3, Translation3, Vector3};
use serde_json::Value;
use std::path::Path;

pub use hexabot_formats::walk_samples::FILE_NAME;

/// Write `samples` (one row per output sample) to `path`, atomically; the columns are
/// `hexabot_formats::walk_samples`'s.
pub fn write(path: &Path, samples: &[TickData], lu: LengthUnit) -> Result<()> {
    let columns = hexabot_formats::walk_samples::columns(lu);
    let mut w = csv::Writer::from_writer(Vec::new());
    w.write_record(columns.iter().map(|c| c.header()))?;
    let mut values: Vec<f64> = Vec::with_capacity(columns.len());
    for d in samples {
        values.clear();
        hexabot_formats::walk_samples::values(&mut values, d, lu);
        w.write_record(columns.iter().zip(&values).map(|(c, v)| c.format(*v)))?;
    }
    let bytes = w.into_inner().map_err(|e| anyhow!("csv: {e}"))?;
    write_atomic(path, &bytes)
}

/// A walk replay: times, body poses and joint angles (SI), contacts and the plotted margin.
#[derive(Debug, Clone)]
pub struct RobotReplay {
    /// Where it came from (the directory as given).
    pub source: String,
    /// Sample times, s, non-decreasing.
    pub t: Vec<f64>,
    /// The robot's state per sample, SI.
    pub states: Vec<HexapodState>,
    /// Contact flags per sample (from `<leg>_contact`), when the file has them.
    pub contact: Option<Vec<PerLeg<bool>>>,
    /// The `margin` column (name, unit, values), when present.
    pub margin: Option<(String, String, Vec<f64>)>,
    /// `summary.json`, when present and valid JSON.
    pub summary: Option<Value>,
    /// Rows in samples.csv (more than `t.len()` once thinned).
    pub samples_in_file: usize,
}

/// Load a walk output directory's `samples.csv` (and `summary.json`) for `robot`.
pub fn load_replay(dir: &Path, robot: &LoadedRobot) -> Result<RobotReplay> {
    let csv = Table::read(&dir.join(FILE_NAME), "the replay's samples")?;
    let (file, headers) = (&csv.file, &csv.headers);
    let find = |name: &str| csv.position(&|n| n == name);
    let unit_err = |c: usize, expected: &str| -> anyhow::Error {
        Failure::bad_input(format!(
            "{file}: column {} ('{} [{}]'): unit '{}'; expected {expected}",
            c + 1,
            headers[c].name,
            headers[c].unit,
            headers[c].unit
        ))
        .into()
    };
    let angle_scale = |c: usize| -> Result<f64> {
        match headers[c].unit.as_str() {
            "rad" | "" => Ok(1.0),
            "deg" => Ok(AngleUnit::Deg.unit_to_si(1.0)),
            _ => Err(unit_err(c, "rad or deg")),
        }
    };
    let length_scale = |c: usize| -> Result<f64> {
        match headers[c].unit.as_str() {
            "mm" => Ok(LengthUnit::Mm.metres()),
            "m" | "" => Ok(LengthUnit::M.metres()),
            _ => Err(unit_err(c, "mm or m")),
        }
    };
    let Some(t_col) = find("t").or_else(|| find("time")) else {
        crate::bad_input!("{file}: no time column (expected a header 't [s]')");
    };
    if !matches!(headers[t_col].unit.as_str(), "s" | "") {
        return Err(unit_err(t_col, "s"));
    }
    // Joints: <leg>_q<j> for all 18, else q1 … q18 in LegId order.
    let mut q_cols = Vec::with_capacity(18);
    // Named columns as soon as one is there (then a missing one is named in the message).
    let named = LegId::ALL
        .iter()
        .any(|id| (1..=3).any(|j| find(&format!("{id}_q{j}")).is_some()));
    for (k, id) in LegId::ALL.iter().flat_map(|id| [id; 3]).enumerate() {
        let j = k % 3 + 1;
        let name = if named {
            format!("{id}_q{j}")
        } else {
            format!("q{}", k + 1)
        };
        let Some(c) = find(&name) else {
            crate::bad_input!(
                "{file}: no column '{name}' for joint {j} of leg {id} ({}); a robot replay needs the 18 joint columns lf_q1 … rr_q3 (or q1 … q18 in that order), rad or deg",
                id.describe()
            );
        };
        q_cols.push((c, angle_scale(c)?));
    }
    let body_len: Vec<Option<(usize, f64)>> = ["body_x", "body_y", "body_z"]
        .iter()
        .map(|n| find(n).map(|c| length_scale(c).map(|s| (c, s))).transpose())
        .collect::<Result<_>>()?;
    let body_ang: Vec<Option<(usize, f64)>> = ["body_roll", "body_pitch", "body_yaw"]
        .iter()
        .map(|n| find(n).map(|c| angle_scale(c).map(|s| (c, s))).transpose())
        .collect::<Result<_>>()?;
    let contact_cols: Option<Vec<usize>> = LegId::ALL.iter().map(|id| find(&format!("{id}_contact"))).collect();
    let margin_col = find("margin").or_else(|| find("stability_margin"));

    let height = robot.model.body_height();
    let t = csv.times(t_col)?;
    let mut states = Vec::new();
    let mut contact = Vec::new();
    let mut margin = Vec::new();
    for (row, rec) in csv.rows() {
        let cell = |c: usize| csv.cell(row, rec, c);
        let get = |col: &Option<(usize, f64)>, default: f64| -> Result<f64> {
            match col {
                Some((c, s)) => Ok(cell(*c)? * s),
                None => Ok(default),
            }
        };
        let xyz = [
            get(&body_len[0], 0.0)?,
            get(&body_len[1], 0.0)?,
            get(&body_len[2], height)?,
        ];
        let rpy = [
            get(&body_ang[0], 0.0)?,
            get(&body_ang[1], 0.0)?,
            get(&body_ang[2], 0.0)?,
        ];
        let world_from_body = IsometryMatrix3::from_parts(
            Translation3::new(xyz[0], xyz[1], xyz[2]),
            Rotation3::from_euler_angles(rpy[0], rpy[1], rpy[2]),
        );
        let mut q = [0.0; 18];
        for (k, &(c, s)) in q_cols.iter().enumerate() {
            q[k] = cell(c)? * s;
        }
        states.push(HexapodState {
            world_from_body,
            q: PerLeg::from_fn(|id| {
                let k = 3 * id.index();
                Vector3::new(q[k], q[k + 1], q[k + 2])
            }),
        });
        if let Some(cols) = &contact_cols {
            let mut flags = PerLeg([false; 6]);
            for (id, &c) in LegId::ALL.iter().zip(cols) {
                flags[*id] = match rec.get(c).unwrap_or("") {
                    "1" => true,
                    "0" => false,
                    other => crate::bad_input!(
                        "{file}: line {row}, column {} ('{}'): '{other}' is not a contact flag (1 stance, 0 swing)",
                        c + 1,
                        headers[c].name
                    ),
                };
            }
            contact.push(flags);
        }
        if let Some(c) = margin_col {
            margin.push(cell(c)?);
        }
    }
    let summary = read_summary(dir);
    Ok(RobotReplay {
        source: dir.display().to_string(),
        samples_in_file: t.len(),
        t,
        states,
        contact: contact_cols.map(|_| contact),
        margin: margin_col.map(|c| (headers[c].name.clone(), headers[c].unit.clone(), margin)),
        summary,
    })
}
