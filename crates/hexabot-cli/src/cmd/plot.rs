//! `hexabot plot samples.csv`: redraw a simulation's figures from its CSV, and the
//! dynamics figures (torques, tracking error) when the CSV has the multibody columns
//! (`tau1..3`, `e_q1..3`, `foot_error`; `multibody_run::DynTrace`). The torque limit
//! and the reference's name come from a `summary.json` beside the CSV when there is one.

use crate::figures::Trace;
use crate::multibody_run::DynTrace;
use crate::output::StagedDir;
use anyhow::Result;
use clap::Args;
use std::path::{Path, PathBuf};

/// Redraw the figures (PNG + SVG) from a samples.csv written by `simulate` (with the
/// torque and tracking-error figures when it has the multibody columns).
#[derive(Debug, Args)]
pub struct PlotArgs {
    /// The samples.csv to read.
    #[arg(value_name = "SAMPLES_CSV")]
    pub csv: PathBuf,
    /// Output directory for the figures (replaced whole, atomically).
    #[arg(long, value_name = "DIR", default_value = "out/plots")]
    pub out: PathBuf,
}

/// Run `hexabot plot`.
pub fn run(args: &PlotArgs) -> Result<()> {
    crate::output::check_out_dir("--out", &args.out, &[&args.csv])?;
    let (trace, dynamics) = read_traces(&args.csv)?;
    let staged = StagedDir::new(&args.out)?;
    trace.render_all(staged.path())?;
    let mut figures = crate::figures::FIGURES.len();
    if let Some(d) = &dynamics {
        d.render(staged.path())?;
        figures += crate::multibody_run::FIGURES.len();
    }
    let dir = staged.commit()?;
    println!(
        "wrote {figures} figures ({} samples{}) to {}",
        trace.t.len(),
        if dynamics.is_some() {
            ", with the dynamics columns"
        } else {
            ""
        },
        dir.display()
    );
    Ok(())
}

/// The torque limit (N·m) and the reference's name from `summary.json` beside the CSV,
/// when it is there and has them (a missing or foreign file only loses the limit lines).
fn summary_beside(csv: &Path) -> (Option<f64>, Option<String>) {
    let Some(text) = csv
        .parent()
        .map(|d| d.join("summary.json"))
        .and_then(|p| std::fs::read_to_string(p).ok())
    else {
        return (None, None);
    };
    let Ok(v) = serde_json::from_str::<serde_json::Value>(&text) else {
        return (None, None);
    };
    let d = &v["dynamics"];
    let limit = d["actuator"]["torque_limit"]
        .as_f64()
        .filter(|x| x.is_finite() && *x > 0.0);
    (limit, d["reference"].as_str().map(String::from))
}

/// Split `name [unit]` into (name, unit).
fn split_header(h: &str) -> (String, String) {
    let h = h.trim();
    match (h.find('['), h.rfind(']')) {
        (Some(a), Some(b)) if b > a => (h[..a].trim().to_string(), h[a + 1..b].trim().to_string()),
        _ => (h.to_string(), String::new()),
    }
}

/// Read the columns the figures need from a samples.csv, and the dynamics columns when
/// all of them are there.
pub fn read_traces(path: &Path) -> Result<(Trace, Option<DynTrace>)> {
    let src = path.display().to_string();
    let mut rdr = csv::ReaderBuilder::new()
        .has_headers(true)
        .from_path(path)
        .map_err(|e| crate::failure::Failure::bad_input(format!("{src}: cannot read: {e}")))?;
    let headers: Vec<(String, String)> = rdr
        .headers()
        .map_err(|e| crate::failure::Failure::bad_input(format!("{src}: cannot read the header: {e}")))?
        .iter()
        .map(split_header)
        .collect();
    let find = |name: &str| headers.iter().position(|(n, _)| n == name);
    let need = |name: &str, units: &[&str]| -> Result<usize> {
        let Some(i) = find(name) else {
            crate::bad_input!("{src}: no column '{name}' (expected the samples.csv of hexabot simulate)")
        };
        if !units.is_empty() && !units.contains(&headers[i].1.as_str()) {
            crate::bad_input!(
                "{src}: column '{name}' has unit '{}'; expected {}",
                headers[i].1,
                units.join(" or ")
            );
        }
        Ok(i)
    };
    let foot_x = need("foot_x", &["mm", "m"])?;
    let u = headers[foot_x].1.clone();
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
    // the multibody columns (multibody_run::csv_header): all or none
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
    let mut dt = dyn_cols.map(|_| {
        let (torque_limit, reference) = summary_beside(path);
        DynTrace {
            length_unit: u.clone(),
            torque_limit,
            reference,
            ..Default::default()
        }
    });
    let mut tr = Trace {
        length_unit: u.clone(),
        cmd: cmd.map(|_| Default::default()),
        cmd_v: cmd_v.map(|_| Default::default()),
        near: near.map(|_| Vec::new()),
        ..Default::default()
    };
    for (row, rec) in rdr.records().enumerate() {
        let rec = rec.map_err(|e| crate::failure::Failure::bad_input(format!("{src}: row {}: {e}", row + 2)))?;
        let cell = |i: usize| -> Result<f64> {
            let text = rec.get(i).unwrap_or("").trim();
            match text.parse::<f64>() {
                Ok(v) if v.is_finite() => Ok(v),
                _ => crate::bad_input!(
                    "{src}: row {}, column '{}': '{text}' is not a finite number",
                    row + 2,
                    headers[i].0
                ),
            }
        };
        tr.t.push(cell(t)?);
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
            d.t.push(cell(t)?);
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
