//! Batch forward kinematics and Jacobians: `fk --input FILE.csv` and `jacobian --input
//! FILE.csv` (the format in `formats/batch.rs` and `docs/conventions.md`, "Batch CSV").
//!
//! The whole input is parsed and checked first, so a bad line leaves no output. Legs with
//! the report's structure go through the library's structure-of-arrays batch path
//! (`hexabot::kinematics::batch`) in chunks; other chains through the generic product of DH matrices,
//! one configuration at a time.

use crate::args::{JointsOrBatch, LegArg};
use crate::formats::batch::{self, BatchKind, JointTable, RowWriter, Sink};
use crate::leg_file::LoadedLeg;
use anyhow::Result;
use hexabot::kinematics::batch::{foot_and_jacobians, foot_positions, FootBatch, FootJacobianBatch, JointBatch};
use hexabot::JointKind;
use std::path::{Path, PathBuf};

/// Configurations per chunk of the structure-of-arrays path.
const CHUNK_ROWS: usize = 1 << 16;

/// The frame of `fk` and `jacobian`: one configuration from `--q` (in the flag's units,
/// `--deg` for degrees), reported by `report` on the SI values and printed as pretty JSON
/// (`json`) or as `text`; or a batch from `--input`, written as the CSV of `kind`.
pub fn one_or_batch<R: serde::Serialize>(
    leg_arg: &LegArg,
    joints: &JointsOrBatch,
    json: bool,
    kind: BatchKind,
    report: impl FnOnce(&LoadedLeg, &[f64]) -> Result<R>,
    text: impl FnOnce(&R, &LoadedLeg) -> String,
) -> Result<()> {
    let leg = crate::leg_file::load(leg_arg.leg.as_deref())?;
    if let Some(input) = &joints.input {
        return run(&leg, input, joints.out.as_ref(), kind);
    }
    let q_text = joints.q.as_deref().unwrap_or_default(); // clap requires --q without --input
    let typed = crate::joints::parse_list(q_text, "--q")?;
    let q = crate::joints::typed_to_si(&leg, &typed, joints.deg, "--q")?;
    let report = report(&leg, &q)?;
    if json {
        outln!("{}", serde_json::to_string_pretty(&report)?);
    } else {
        out!("{}", text(&report, &leg));
    }
    Ok(())
}

/// Read `input`, compute, write the CSV to `out` (stdout when `None`).
pub fn run(leg: &LoadedLeg, input: &Path, out: Option<&PathBuf>, kind: BatchKind) -> Result<()> {
    if let Some(out) = out {
        crate::output::check_out_file("--out", out)?;
    }
    let table = batch::read(input, leg)?;
    check_domain(leg, &table, input)?;
    let mut sink = Sink::open(out)?;
    write(leg, &table, kind, &mut sink)?;
    sink.finish()
}

/// Refuse a table with a joint value beyond the library's numeric domain (|q| ≤
/// `MAX_ANGLE` rad, `MAX_LENGTH` m for a prismatic joint), before any output: the batch
/// and single paths agree to rounding only within it (`docs/conventions.md`).
fn check_domain(leg: &LoadedLeg, table: &JointTable, input: &Path) -> Result<()> {
    let bounds: Vec<_> = (0..table.dof).map(|j| leg.model.joint_bound(j)).collect();
    for i in 0..table.rows() {
        for (j, (&v, &(bound, unit))) in table.row(i).iter().zip(&bounds).enumerate() {
            if v.abs() > bound {
                crate::bad_input!(
                    "{}: data row {}, column {} (q{}): joint '{}' = {v:e} {unit} is beyond the numeric domain |q| ≤ {bound:e} {unit}",
                    input.display(),
                    i + 1,
                    j + 1,
                    j + 1,
                    leg.model.joint(j).name
                );
            }
        }
    }
    Ok(())
}

/// Compute every row of `table` and write header and rows to `sink`.
pub fn write(leg: &LoadedLeg, table: &JointTable, kind: BatchKind, sink: &mut Sink) -> Result<()> {
    let mut w = RowWriter::default();
    w.text(&batch::header(leg, kind));
    let scale = 1.0 / leg.length_unit.metres(); // m → output length unit
    match leg.model.geometry() {
        Some(g) => {
            let mut q = JointBatch::with_capacity(CHUNK_ROWS);
            let mut foot = FootBatch::default();
            let mut fj = FootJacobianBatch::default();
            for lo in (0..table.rows()).step_by(CHUNK_ROWS) {
                q.clear();
                for i in lo..(lo + CHUNK_ROWS).min(table.rows()) {
                    let r = table.row(i);
                    q.push([r[0], r[1], r[2]]);
                }
                match kind {
                    BatchKind::Foot => {
                        foot_positions(g, &q, &mut foot);
                        for i in 0..q.len() {
                            w.row(&[foot.x[i] * scale, foot.y[i] * scale, foot.z[i] * scale]);
                            w.drain_to(sink, false)?;
                        }
                    }
                    BatchKind::Jacobian => {
                        foot_and_jacobians(g, &q, &mut fj);
                        let det_scale = scale * scale * scale; // m³ → unit³
                        for i in 0..q.len() {
                            let mut row = [0.0; 10];
                            for (k, col) in fj.jacobian.iter().enumerate() {
                                row[k] = col[i] * scale;
                            }
                            row[9] = fj.det[i] * det_scale;
                            w.row(&row);
                            w.drain_to(sink, false)?;
                        }
                    }
                }
            }
        }
        None => {
            let n = table.dof;
            let mut row = Vec::with_capacity(3 * n + 1);
            for i in 0..table.rows() {
                let q = table.row(i);
                row.clear();
                match kind {
                    BatchKind::Foot => {
                        let p = hexabot::kinematics::fk::foot_position(&leg.model, q)? * scale;
                        row.extend([p.x, p.y, p.z]);
                    }
                    BatchKind::Jacobian => {
                        let mut j = hexabot::kinematics::jacobian::position_jacobian(&leg.model, q)?.to_dmatrix();
                        for c in 0..n {
                            if leg.model.joint(c).joint != JointKind::Prismatic {
                                j.column_mut(c).scale_mut(scale);
                            }
                        }
                        row.extend((0..3).flat_map(|r| (0..n).map(move |c| (r, c))).map(|(r, c)| j[(r, c)]));
                        if n == 3 {
                            row.push(nalgebra::Matrix3::from_column_slice(j.as_slice()).determinant());
                        }
                    }
                }
                w.row(&row);
                w.drain_to(sink, false)?;
            }
        }
    }
    w.drain_to(sink, true)
}
