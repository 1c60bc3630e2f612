//! The leg experiment's `samples.csv`: written by `simulate` (with the multibody columns
//! of a `[dynamics]` run), read back by `plot` (the figures) and by `view --replay`.
//!
//! Columns (docs/conventions.md, "samples.csv"): `t [s]`, `q1..3 [rad]`, `qd1..3 [rad/s]`,
//! the foot, its velocity, the commanded position and velocity (`foot_x [u]` …
//! `cmd_vz [u/s]`), `det_j [u^3]`, `sigma_min [u/rad]`, `manipulability [u^3]`,
//! `det_threshold [u^3]`, the flags `near_singular`, `pseudo_inverse`, `policy_active`,
//! `scale`, `damping [u/rad]`, `stopped`, `rate_limited`; then for a multibody run
//! `q_dyn1..3`, `qd_dyn1..3`, `tau1..3 [N·m]`, `e_q1..3 [rad]`, `foot_dyn_x..z [u]`,
//! `foot_error [u]`, `kinetic_energy [J]`, `potential_energy [J]`, `saturated1..3`.
//!
//! The replay contract (docs/conventions.md, "Replay files"): a header cell is `NAME [UNIT]` or
//! `NAME`; the loader needs `t [s]` and `q1 … qN` (N = the leg's joints; rad or deg,
//! prismatic mm or m), and takes an optional plotted series: the first column whose name
//! starts with `det`, else with `margin` or `stability_margin`. A multibody run's
//! columns are read when `q_dyn1` is present:
//! `q_dyn1 … q_dynN` (all of them), and optionally `tau1 … tauN` (N·m; N for a prismatic
//! joint) and `foot_error` (mm or m). Other columns are ignored.
//! Values are converted to SI there (via `units.rs`); messages name the file, row, column
//! and value. (`det_j` itself is preferred over other `det…` columns such as
//! `det_threshold`.)

use super::table::{self, Table};
use crate::figures::{DynTrace, Trace};
use crate::leg_file::LoadedLeg;
use crate::units::{AngleUnit, LengthUnit};
use anyhow::Result;
use hexabot::control::experiment::Sample;
use hexabot::dynamics::SimSample;
use hexabot::JointKind;
use hexabot_formats::column::Column;
use std::fmt::Write as _;
use std::path::Path;

pub use hexabot_formats::leg_samples::FILE_NAME;

/// The samples.csv header line (`hexabot_formats::leg_samples`), with its newline.
pub fn header(columns: &[Column]) -> String {
    let mut h = hexabot_formats::column::header_line(columns);
    h.push('\n');
    h
}

/// Append one row: the kinematic sample `s` and, for a multibody run, its simulated sample
/// `d`; `k` converts m to the length unit, `th` is the det J threshold in unit³; `values`
/// is scratch space.
pub fn write_row(
    csv: &mut String,
    columns: &[Column],
    values: &mut Vec<f64>,
    s: &Sample,
    d: Option<&SimSample<3>>,
    k: f64,
    th: f64,
) {
    values.clear();
    hexabot_formats::leg_samples::values(values, s, d, k, th);
    for (i, (c, v)) in columns.iter().zip(values.iter()).enumerate() {
        if i > 0 {
            csv.push(',');
        }
        let _ = write!(csv, "{}", c.format(*v));
    }
    csv.push('\n');
}

/// What the figures take from `summary.json` beside the CSV, when it is there (a missing
/// or foreign file only loses the scenario's name in the titles and the limit lines).
#[derive(Default)]
struct SummaryBeside {
    /// The scenario's name.
    scenario: Option<String>,
    /// The actuator's torque limit, N·m, when finite.
    torque_limit: Option<f64>,
    /// The reference a multibody run tracked (`resolved_rate`, `ik`).
    reference: Option<String>,
}

fn summary_beside(csv: &Path) -> SummaryBeside {
    let Some(v) = csv.parent().and_then(table::read_summary) else {
        return SummaryBeside::default();
    };
    let d = &v["dynamics"];
    SummaryBeside {
        scenario: v["scenario"].as_str().map(String::from),
        torque_limit: d["actuator"]["torque_limit"]
            .as_f64()
            .filter(|x| x.is_finite() && *x > 0.0),
        reference: d["reference"].as_str().map(String::from),
    }
}

/// Read the columns the figures need from a samples.csv, and the dynamics columns when
/// all of them are there.
pub fn read_figures(path: &Path) -> Result<(Trace, Option<DynTrace>)> {
    let table = Table::read(path, "the samples")?;
    let (src, headers) = (&table.file, &table.headers);
    let find = |name: &str| table.find(name);
    let need = |name: &str, units: &[&str]| -> Result<usize> {
        let Some(i) = find(name) else {
            crate::bad_input!("{src}: no column '{name}' (expected the samples.csv of hexabot simulate)")
        };
        if !units.is_empty() && !units.contains(&headers[i].unit.as_str()) {
            crate::bad_input!(
                "{src}: column '{name}' has unit '{}'; expected {}",
                headers[i].unit,
                units.join(" or ")
            );
        }
        Ok(i)
    };
    let foot_x = need("foot_x", &["mm", "m"])?;
    let u = headers[foot_x].unit.clone();
    let (uv, u3) = (format!("{u}/s"), format!("{u}^3"));
    let (ul, uvl, u3l) = ([u.as_str()], [uv.as_str()], [u3.as_str()]);
    let t = need("t", &["s"])?;
    let q = [need("q1", &["rad"])?, need("q2", &["rad"])?, need("q3", &["rad"])?];
    let qd = [
        need("qd1", &["rad/s"])?,
        need("qd2", &["rad/s"])?,
        need("qd3", &["rad/s"])?,
    ];
    let foot = [foot_x, need("foot_y", &ul)?, need("foot_z", &ul)?];
    let foot_v = [need("foot_vx", &uvl)?, need("foot_vy", &uvl)?, need("foot_vz", &uvl)?];
    let det = need("det_j", &u3l)?;
    let opt3 = |names: [&str; 3], unit: &[&str]| -> Result<Option<[usize; 3]>> {
        if names.iter().all(|n| find(n).is_some()) {
            Ok(Some([
                need(names[0], unit)?,
                need(names[1], unit)?,
                need(names[2], unit)?,
            ]))
        } else {
            Ok(None)
        }
    };
    let cmd = opt3(["cmd_x", "cmd_y", "cmd_z"], &ul)?;
    let cmd_v = opt3(["cmd_vx", "cmd_vy", "cmd_vz"], &uvl)?;
    let th = match find("det_threshold") {
        Some(_) => Some(need("det_threshold", &u3l)?),
        None => None,
    };
    let near = find("near_singular");
    // the multibody columns (hexabot_formats::leg_samples::columns): all or none
    let tau = opt3(["tau1", "tau2", "tau3"], &["N·m"])?;
    let e_q = opt3(["e_q1", "e_q2", "e_q3"], &["rad"])?;
    let foot_error = find("foot_error");
    let dyn_cols = match (tau, e_q, foot_error) {
        (Some(tau), Some(e_q), Some(_)) => Some((tau, e_q, need("foot_error", &ul)?)),
        (None, None, None) => None,
        _ => crate::bad_input!(
            "{src}: some of the dynamics columns tau1..3 [N·m], e_q1..3 [rad], foot_error [{u}] are missing; \
             expected all of them (simulate with a [dynamics] table) or none"
        ),
    };
    let beside = summary_beside(path);
    let mut dt = dyn_cols.map(|_| DynTrace {
        scenario: beside.scenario.clone(),
        length_unit: u.clone(),
        torque_limit: beside.torque_limit,
        reference: beside.reference.clone(),
        ..Default::default()
    });
    let mut tr = Trace {
        scenario: beside.scenario.clone(),
        length_unit: u.clone(),
        cmd: cmd.map(|_| Default::default()),
        cmd_v: cmd_v.map(|_| Default::default()),
        near: near.map(|_| Vec::new()),
        ..Default::default()
    };
    // the sample times, checked non-decreasing as for a replay
    tr.t = table.times(t)?;
    for (line, rec) in table.rows() {
        let cell = |i: usize| table.cell(line, rec, i);
        for i in 0..3 {
            tr.q[i].push(cell(q[i])?);
            tr.qd[i].push(cell(qd[i])?);
            tr.foot[i].push(cell(foot[i])?);
            tr.foot_v[i].push(cell(foot_v[i])?);
            if let (Some(c), Some(ix)) = (&mut tr.cmd, cmd) {
                c[i].push(cell(ix[i])?);
            }
            if let (Some(c), Some(ix)) = (&mut tr.cmd_v, cmd_v) {
                c[i].push(cell(ix[i])?);
            }
        }
        tr.det.push(cell(det)?);
        if let Some(i) = th {
            tr.det_threshold = Some(cell(i)?);
        }
        if let (Some(n), Some(i)) = (&mut tr.near, near) {
            n.push(cell(i)? != 0.0);
        }
        if let (Some(d), Some((tau, e_q, fe))) = (&mut dt, dyn_cols) {
            d.t.push(tr.t[d.t.len()]);
            for j in 0..3 {
                d.torque[j].push(cell(tau[j])?);
                d.joint_error[j].push(cell(e_q[j])?);
            }
            d.foot_error.push(cell(fe)?);
        }
    }
    if tr.t.is_empty() {
        crate::bad_input!("{src}: no samples after the header");
    }
    Ok((tr, dt))
}

/// A plotted series read from the CSV, in the unit of its header.
#[derive(Debug, Clone)]
pub struct Series {
    /// Column name without the unit, e.g. `det_j`.
    pub name: String,
    /// Unit as written in the header (`mm^3`), empty when the header has none.
    pub unit: String,
    /// One value per sample.
    pub values: Vec<f64>,
}

/// A replay: times and joint values (SI), loaded once at startup.
#[derive(Debug, Clone)]
pub struct Replay {
    /// Where it came from (the directory as given).
    pub source: String,
    /// Sample times, s, non-decreasing.
    pub t: Vec<f64>,
    /// Joint values per sample, SI (rad, m), `dof` each.
    pub q: Vec<Vec<f64>>,
    /// det J or stability margin from the file, when it has such a column.
    pub series: Option<Series>,
    /// `summary.json`, when present and valid JSON.
    pub summary: Option<serde_json::Value>,
    /// Rows in samples.csv (more than `t.len()` once thinned).
    pub samples_in_file: usize,
    /// The simulated leg of a multibody run, when the file has `q_dyn1 … q_dynN`.
    pub dynamics: Option<Dynamics>,
}

/// The columns of a multibody run (`hexabot simulate` with a `[dynamics]` table): the
/// simulated leg, which the page draws over the kinematic reference `q`.
#[derive(Debug, Clone)]
pub struct Dynamics {
    /// Simulated joint values per sample, SI (rad, m), `dof` each (`q_dyn1 … q_dynN`).
    pub q: Vec<Vec<f64>>,
    /// Joint torques per sample, N·m (N for a prismatic joint), `dof` each (`tau1 …
    /// tauN`), when the file has them.
    pub tau: Option<Vec<Vec<f64>>>,
    /// Foot tracking error per sample, m (`foot_error`, |FK(q_dyn) − FK(q)| as simulate
    /// writes it), when the file has it.
    pub foot_error: Option<Vec<f64>>,
}

/// How a joint column's unit converts to SI.
fn joint_scale(leg: &LoadedLeg, j: usize, unit: &str, at: &str) -> Result<f64> {
    let kind = leg.model.joint(j).joint;
    let scale = match (kind, unit) {
        (JointKind::Prismatic, "mm") => LengthUnit::Mm.metres(),
        (JointKind::Prismatic, "m" | "") => LengthUnit::M.metres(),
        (JointKind::Prismatic, _) => {
            crate::bad_input!("{at}: unit '{unit}' of a prismatic joint; expected mm or m")
        }
        (_, "rad" | "") => 1.0,
        (_, "deg") => AngleUnit::Deg.unit_to_si(1.0),
        _ => crate::bad_input!("{at}: unit '{unit}' of a revolute joint angle; expected rad or deg"),
    };
    Ok(scale)
}

/// How a torque column's unit converts to SI (N·m for a revolute joint, N for a
/// prismatic one).
fn torque_scale(leg: &LoadedLeg, j: usize, unit: &str, at: &str) -> Result<f64> {
    match (leg.model.joint(j).joint, unit) {
        (JointKind::Prismatic, "N" | "") => Ok(1.0),
        (JointKind::Prismatic, _) => crate::bad_input!("{at}: unit '{unit}' of a prismatic joint's force; expected N"),
        (_, "N·m" | "N m" | "Nm" | "") => Ok(1.0),
        _ => crate::bad_input!("{at}: unit '{unit}' of a joint torque; expected N·m"),
    }
}

/// How a length column's unit converts to SI (m).
fn length_scale(unit: &str, at: &str) -> Result<f64> {
    match unit {
        "mm" => Ok(LengthUnit::Mm.metres()),
        "m" | "" => Ok(LengthUnit::M.metres()),
        _ => crate::bad_input!("{at}: unit '{unit}' of a length; expected mm or m"),
    }
}

/// Load `DIR/samples.csv` (and `DIR/summary.json`) for `leg`.
pub fn load_replay(dir: &Path, leg: &LoadedLeg) -> Result<Replay> {
    let csv = Table::read(&dir.join(FILE_NAME), "the replay's samples")?;
    let (file, headers) = (&csv.file, &csv.headers);
    let find = |pred: &dyn Fn(&str) -> bool| csv.position(pred);

    // Time: `t [s]` (or `time`), seconds.
    let Some(t_col) = find(&|n| n == "t" || n == "time") else {
        crate::bad_input!("{file}: no time column; expected a header 't [s]'");
    };
    if !matches!(headers[t_col].unit.as_str(), "s" | "") {
        crate::bad_input!(
            "{file}: column {} ('{} [{}]'): time unit must be s",
            t_col + 1,
            headers[t_col].name,
            headers[t_col].unit
        );
    }
    // Joints: q1 … qN by exact name.
    let dof = leg.model.dof();
    let at = |c: usize| format!("{file}: column {} ('{} [{}]')", c + 1, headers[c].name, headers[c].unit);
    let mut q_cols = Vec::with_capacity(dof);
    for j in 0..dof {
        let name = format!("q{}", j + 1);
        let Some(c) = find(&|n| n == name) else {
            let walk_hint = if find(&|n| n == "lf_q1").is_some() {
                "; it has robot joint columns (lf_q1 …): replay a `hexabot walk` output with --robot"
            } else {
                ""
            };
            crate::bad_input!(
                "{file}: no column '{name}' for joint {} ('{}') of leg '{}' ({} joints; expected headers q1 … q{dof} with units){walk_hint}",
                j + 1,
                leg.model.joint(j).name,
                leg.model.name(),
                dof
            );
        };
        q_cols.push((c, joint_scale(leg, j, &headers[c].unit, &at(c))?));
    }
    // A multibody run: q_dyn1 … q_dynN (all, once q_dyn1 is there), then the optional
    // tau1 … tauN (all or none) and foot_error.
    let mut dyn_cols = Vec::new();
    let mut tau_cols = Vec::new();
    let mut foot_error_col = None;
    if find(&|n| n == "q_dyn1").is_some() {
        for j in 0..dof {
            let name = format!("q_dyn{}", j + 1);
            let Some(c) = find(&|n| n == name) else {
                crate::bad_input!(
                    "{file}: has 'q_dyn1' but no column '{name}' for joint {} of leg '{}' (a multibody run needs q_dyn1 … q_dyn{dof})",
                    j + 1,
                    leg.model.name()
                );
            };
            dyn_cols.push((c, joint_scale(leg, j, &headers[c].unit, &at(c))?));
        }
        let taus: Vec<Option<usize>> = (0..dof).map(|j| find(&|n| n == format!("tau{}", j + 1))).collect();
        match (
            taus.iter().position(Option::is_some),
            taus.iter().position(Option::is_none),
        ) {
            (Some(_), Some(missing)) => crate::bad_input!(
                "{file}: has torque columns but no 'tau{}' (expected tau1 … tau{dof} [N·m], all or none)",
                missing + 1
            ),
            (Some(_), None) => {
                for (j, c) in taus.into_iter().flatten().enumerate() {
                    tau_cols.push((c, torque_scale(leg, j, &headers[c].unit, &at(c))?));
                }
            }
            _ => {}
        }
        if let Some(c) = find(&|n| n == "foot_error") {
            foot_error_col = Some((c, length_scale(&headers[c].unit, &at(c))?));
        }
    }
    // The plotted series: det J first, else a stability margin.
    let series_col = find(&|n| n == "det_j")
        .or_else(|| find(&|n| n.starts_with("det")))
        .or_else(|| find(&|n| n.starts_with("margin") || n.starts_with("stability_margin")));

    let t = csv.times(t_col)?;
    let mut q = Vec::new();
    let mut series_values = Vec::new();
    let (mut q_dyn, mut tau, mut foot_error) = (Vec::new(), Vec::new(), Vec::new());
    for (line, rec) in csv.rows() {
        let cell = |c: usize| csv.cell(line, rec, c);
        let scaled = |cols: &[(usize, f64)]| -> Result<Vec<f64>> {
            cols.iter().map(|&(c, scale)| cell(c).map(|v| v * scale)).collect()
        };
        q.push(scaled(&q_cols)?);
        if !dyn_cols.is_empty() {
            q_dyn.push(scaled(&dyn_cols)?);
        }
        if !tau_cols.is_empty() {
            tau.push(scaled(&tau_cols)?);
        }
        if let Some((c, scale)) = foot_error_col {
            foot_error.push(cell(c)? * scale);
        }
        if let Some(c) = series_col {
            series_values.push(cell(c)?);
        }
    }
    let series = series_col.map(|c| Series {
        name: headers[c].name.clone(),
        unit: headers[c].unit.clone(),
        values: series_values,
    });
    let dynamics = (!dyn_cols.is_empty()).then(|| Dynamics {
        q: q_dyn,
        tau: (!tau_cols.is_empty()).then_some(tau),
        foot_error: foot_error_col.map(|_| foot_error),
    });
    Ok(Replay {
        source: dir.display().to_string(),
        samples_in_file: t.len(),
        t,
        q,
        series,
        summary: table::read_summary(dir),
        dynamics,
    })
}
