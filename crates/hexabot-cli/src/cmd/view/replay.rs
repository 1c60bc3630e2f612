//! Replay files: `DIR/samples.csv` (and optional `DIR/summary.json`) read by header name.
//!
//! The contract (docs/conventions.md, "Replay files"): a header cell is `NAME [UNIT]` or
//! `NAME`; the loader needs `t [s]` and `q1 … qN` (N = the leg's joints; rad or deg,
//! prismatic mm or m), and takes an optional plotted series: the first column whose name
//! starts with `det`, else with `margin` or `stability_margin`. A multibody run's
//! (`simulate` with a `[dynamics]` table) columns are read when `q_dyn1` is present:
//! `q_dyn1 … q_dynN` (all of them), and optionally `tau1 … tauN` (N·m; N for a prismatic
//! joint) and `foot_error` (mm or m). Other columns are ignored.
//! Values are converted to SI here (via `units.rs`); messages name the file, row, column
//! and value. (`det_j` itself is preferred over other `det…` columns such as
//! `det_threshold`.)

use crate::failure::Failure;
use crate::leg_file::LoadedLeg;
use crate::units::{AngleUnit, LengthUnit};
use anyhow::Result;
use hexabot::JointKind;
use std::path::Path;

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

impl Dynamics {
    /// The samples at `idx`, in that order.
    fn pick(&self, idx: &[usize]) -> Dynamics {
        Dynamics {
            q: idx.iter().map(|&i| self.q[i].clone()).collect(),
            tau: self.tau.as_ref().map(|v| idx.iter().map(|&i| v[i].clone()).collect()),
            foot_error: self.foot_error.as_ref().map(|v| idx.iter().map(|&i| v[i]).collect()),
        }
    }
}

/// Most samples the page receives: a longer run is thinned to every k-th sample (and the
/// last), keeping the JSON near 15 MB and playback smooth; 20 000 is 20 s at 1 kHz.
pub const MAX_VIEW_SAMPLES: usize = 20_000;

impl Replay {
    /// At most `max` samples: every k-th (k = ⌈n / max⌉) and always the last.
    pub fn thinned(&self, max: usize) -> Replay {
        let (n, max) = (self.t.len(), max.max(2));
        if n <= max {
            return self.clone();
        }
        let k = n.div_ceil(max - 1);
        let mut idx: Vec<usize> = (0..n).step_by(k).collect();
        if idx.last() != Some(&(n - 1)) {
            idx.push(n - 1);
        }
        Replay {
            source: self.source.clone(),
            t: idx.iter().map(|&i| self.t[i]).collect(),
            q: idx.iter().map(|&i| self.q[i].clone()).collect(),
            series: self.series.as_ref().map(|s| Series {
                name: s.name.clone(),
                unit: s.unit.clone(),
                values: idx.iter().map(|&i| s.values[i]).collect(),
            }),
            summary: self.summary.clone(),
            samples_in_file: self.samples_in_file,
            dynamics: self.dynamics.as_ref().map(|d| d.pick(&idx)),
        }
    }
}

/// `NAME [UNIT]` → (`NAME`, `UNIT`); `NAME` → (`NAME`, ``).
pub fn split_header(cell: &str) -> (String, String) {
    let cell = cell.trim();
    match (cell.find('['), cell.ends_with(']')) {
        (Some(open), true) => (
            cell[..open].trim().to_string(),
            cell[open + 1..cell.len() - 1].trim().to_string(),
        ),
        _ => (cell.to_string(), String::new()),
    }
}

/// `DIR/samples.csv` read whole, for the leg's and the robot's replay loaders: the header
/// cells as (name, unit) and the records; messages name the file, line and column.
pub(super) struct SamplesCsv {
    /// The file's path as given, for messages.
    pub file: String,
    /// Header cells as (`NAME`, `UNIT`).
    pub headers: Vec<(String, String)>,
    records: Vec<csv::StringRecord>,
}

impl SamplesCsv {
    /// Read `dir/samples.csv`; a missing file or a malformed header or record is bad input.
    pub fn read(dir: &Path) -> Result<SamplesCsv> {
        let csv_path = dir.join("samples.csv");
        let file = csv_path.display().to_string();
        let text = std::fs::read_to_string(&csv_path)
            .map_err(|e| Failure::bad_input(format!("{file}: cannot read the replay's samples: {e}")))?;
        let mut reader = csv::ReaderBuilder::new()
            .trim(csv::Trim::All)
            .from_reader(text.as_bytes());
        let headers = reader
            .headers()
            .map_err(|e| Failure::bad_input(format!("{file}: header: {e}")))?
            .iter()
            .map(split_header)
            .collect();
        let mut records = Vec::new();
        for (i, rec) in reader.records().enumerate() {
            // Line numbers in the file: the header is line 1.
            records.push(rec.map_err(|e| Failure::bad_input(format!("{file}: line {}: {e}", i + 2)))?);
        }
        Ok(SamplesCsv { file, headers, records })
    }

    /// The first column whose name satisfies `pred`.
    pub fn position(&self, pred: &dyn Fn(&str) -> bool) -> Option<usize> {
        self.headers.iter().position(|(n, _)| pred(n))
    }

    /// The records with their line numbers in the file.
    pub fn rows(&self) -> impl Iterator<Item = (usize, &csv::StringRecord)> {
        self.records.iter().enumerate().map(|(i, r)| (i + 2, r))
    }

    /// Cell `c` of the record `rec` at `line`, as a finite number.
    pub fn cell(&self, line: usize, rec: &csv::StringRecord, c: usize) -> Result<f64> {
        let s = rec.get(c).unwrap_or("");
        match s.parse::<f64>() {
            Ok(v) if v.is_finite() => Ok(v),
            _ => crate::bad_input!(
                "{}: line {line}, column {} ('{}'): '{s}' is not a finite number",
                self.file,
                c + 1,
                self.headers[c].0
            ),
        }
    }

    /// Column `c` of every record as the sample times, s: non-decreasing, at least one.
    pub fn times(&self, c: usize) -> Result<Vec<f64>> {
        let mut t: Vec<f64> = Vec::with_capacity(self.records.len());
        for (line, rec) in self.rows() {
            let ti = self.cell(line, rec, c)?;
            if let Some(&prev) = t.last() {
                if ti < prev {
                    crate::bad_input!(
                        "{}: line {line}: t = {ti} s is before the previous sample's {prev} s",
                        self.file
                    );
                }
            }
            t.push(ti);
        }
        if t.is_empty() {
            crate::bad_input!("{}: no samples (only a header)", self.file);
        }
        Ok(t)
    }
}

/// `DIR/summary.json`, when present and valid JSON.
pub(super) fn read_summary(dir: &Path) -> Option<serde_json::Value> {
    std::fs::read_to_string(dir.join("summary.json"))
        .ok()
        .and_then(|s| serde_json::from_str(&s).ok())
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
pub fn load(dir: &Path, leg: &LoadedLeg) -> Result<Replay> {
    let csv = SamplesCsv::read(dir)?;
    let (file, headers) = (&csv.file, &csv.headers);
    let find = |pred: &dyn Fn(&str) -> bool| csv.position(pred);

    // Time: `t [s]` (or `time`), seconds.
    let Some(t_col) = find(&|n| n == "t" || n == "time") else {
        crate::bad_input!("{file}: no time column; expected a header 't [s]'");
    };
    if !matches!(headers[t_col].1.as_str(), "s" | "") {
        crate::bad_input!(
            "{file}: column {} ('{} [{}]'): time unit must be s",
            t_col + 1,
            headers[t_col].0,
            headers[t_col].1
        );
    }
    // Joints: q1 … qN by exact name.
    let dof = leg.model.dof();
    let at = |c: usize| format!("{file}: column {} ('{} [{}]')", c + 1, headers[c].0, headers[c].1);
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
        q_cols.push((c, joint_scale(leg, j, &headers[c].1, &at(c))?));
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
            dyn_cols.push((c, joint_scale(leg, j, &headers[c].1, &at(c))?));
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
                    tau_cols.push((c, torque_scale(leg, j, &headers[c].1, &at(c))?));
                }
            }
            _ => {}
        }
        if let Some(c) = find(&|n| n == "foot_error") {
            foot_error_col = Some((c, length_scale(&headers[c].1, &at(c))?));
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
        name: headers[c].0.clone(),
        unit: headers[c].1.clone(),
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
        summary: read_summary(dir),
        dynamics,
    })
}

#[cfg(test)]
mod tests {
    use super::{split_header, Dynamics, Replay};

    #[test]
    fn thinning_keeps_the_first_and_last_samples_and_at_most_max() {
        let n = 10_001;
        let r = Replay {
            source: String::new(),
            t: (0..n).map(|i| i as f64).collect(),
            q: (0..n).map(|i| vec![i as f64]).collect(),
            series: None,
            summary: None,
            samples_in_file: n,
            dynamics: None,
        };
        for max in [2, 3, 100, 999, 10_000] {
            let th = r.thinned(max);
            assert!(th.t.len() <= max, "{max}: {}", th.t.len());
            assert_eq!(th.t[0], 0.0);
            assert_eq!(*th.t.last().unwrap(), (n - 1) as f64);
            assert!(th.t.windows(2).all(|w| w[0] < w[1]));
        }
        assert_eq!(r.thinned(n).t.len(), n);
    }

    #[test]
    fn thinning_keeps_a_multibody_runs_columns_on_the_same_samples() {
        let n = 1_001;
        let sample = |i: usize| i as f64;
        let r = Replay {
            source: String::new(),
            t: (0..n).map(sample).collect(),
            q: (0..n).map(|i| vec![sample(i)]).collect(),
            series: None,
            summary: None,
            samples_in_file: n,
            dynamics: Some(Dynamics {
                q: (0..n).map(|i| vec![-sample(i)]).collect(),
                tau: Some((0..n).map(|i| vec![2.0 * sample(i)]).collect()),
                foot_error: Some((0..n).map(|i| 3.0 * sample(i)).collect()),
            }),
        };
        let th = r.thinned(100);
        let d = th.dynamics.unwrap();
        for (k, &t) in th.t.iter().enumerate() {
            assert_eq!(d.q[k], vec![-t]);
            assert_eq!(d.tau.as_ref().unwrap()[k], vec![2.0 * t]);
            assert_eq!(d.foot_error.as_ref().unwrap()[k], 3.0 * t);
        }
    }

    #[test]
    fn header_cells_split_into_name_and_unit() {
        assert_eq!(split_header(" q1 [rad] "), ("q1".into(), "rad".into()));
        assert_eq!(split_header("det_j [mm^3]"), ("det_j".into(), "mm^3".into()));
        assert_eq!(split_header("t"), ("t".into(), String::new()));
        assert_eq!(split_header("odd [x"), ("odd [x".into(), String::new()));
    }
}
