//! `hexabot jacobian`: Jacobians, determinant, manipulability and singularity of one configuration.

use crate::args::{JointsOrBatch, LegArg};
use crate::leg_file::LoadedLeg;
use crate::report::singularity::{position_jacobian_out, Singularity};
use anyhow::Result;
use clap::Args;
use hexabot::kinematics::jacobian::{geometric_jacobian, manipulability};
use hexabot::kinematics::singularity::{classify, Tolerance};
use hexabot::JointKind;
use nalgebra::DMatrix;
use serde::Serialize;
use std::fmt::Write as _;

/// Position and geometric Jacobian of the foot, det J, singular values, manipulability,
/// condition number and singularity classification.
#[derive(Debug, Args)]
pub struct JacobianArgs {
    #[command(flatten)]
    leg: LegArg,
    #[command(flatten)]
    joints: JointsOrBatch,
    /// Print JSON: {"jacobian", "det", "singular_values", "manipulability", "condition", "singularity", ...}.
    #[arg(long, conflicts_with = "input")]
    pub json: bool,
}

/// Run `hexabot jacobian`.
pub fn run(args: &JacobianArgs) -> Result<()> {
    crate::batch_run::one_or_batch(
        &args.leg,
        &args.joints,
        args.json,
        crate::formats::batch::BatchKind::Jacobian,
        JacobianReport::new,
        JacobianReport::text,
    )
}

/// The report of `hexabot jacobian`: printed as JSON (`--json`) or as text.
#[derive(Debug, Serialize)]
struct JacobianReport {
    /// Joint values, output units.
    q: Vec<f64>,
    /// The position Jacobian, rows; columns in `jacobian_column_units`.
    jacobian: Vec<Vec<f64>>,
    jacobian_column_units: Vec<String>,
    /// The 6×n geometric Jacobian (linear rows in output units, angular rows 1 or 1/unit).
    geometric_jacobian: Vec<Vec<f64>>,
    /// det J, length_unit³ (for three revolute joints).
    det: Option<f64>,
    det_unit: String,
    singular_values: Vec<f64>,
    manipulability: f64,
    condition: Option<f64>,
    singularity: Singularity,
    length_unit: &'static str,
    /// Rank of J, for the text (the JSON has it inside `singularity`).
    #[serde(skip)]
    rank: usize,
}

impl JacobianReport {
    fn new(leg: &LoadedLeg, q: &[f64]) -> Result<Self> {
        let lu = leg.length_unit;
        let u = lu.as_str();
        let n = q.len();
        let jac6 = geometric_jacobian(&leg.model, q)?;
        let jpos_si = hexabot::kinematics::jacobian::position_jacobian(&leg.model, q)?;
        let jpos = position_jacobian_out(leg, &DMatrix::from_column_slice(3, n, jpos_si.as_slice()));
        let meas = manipulability(&jpos)?;
        let class = classify(&leg.model, q, &Tolerance::default())?;
        let all_revolute = (0..n).all(|j| leg.model.joint(j).joint == JointKind::Revolute);
        // det of the output-unit Jacobian: the factorized form (exact zero on a locus) when
        // the leg has the report's structure, else the 3×3 determinant.
        let det = match (class.det, all_revolute) {
            (Some(d_si), true) => Some(d_si / lu.metres().powi(3)),
            _ => (n == 3).then(|| jpos.determinant()),
        };
        let col_unit = |j: usize| {
            if leg.model.joint(j).joint == JointKind::Revolute {
                format!("{u}/rad")
            } else {
                "1".into()
            }
        };
        let rows = |m: &DMatrix<f64>| -> Vec<Vec<f64>> {
            (0..m.nrows())
                .map(|i| (0..m.ncols()).map(|j| m[(i, j)]).collect())
                .collect()
        };
        let mut g = DMatrix::from_column_slice(6, n, jac6.as_slice());
        let lin = position_jacobian_out(
            leg,
            &DMatrix::from_column_slice(3, n, g.rows(0, 3).clone_owned().as_slice()),
        );
        g.rows_mut(0, 3).copy_from(&lin);
        Ok(JacobianReport {
            q: (0..n).map(|j| leg.joint_from_si(j, q[j])).collect(),
            jacobian: rows(&jpos),
            jacobian_column_units: (0..n).map(col_unit).collect(),
            geometric_jacobian: rows(&g),
            det,
            det_unit: if all_revolute { format!("{u}^3") } else { "mixed".into() },
            singular_values: meas.singular_values.clone(),
            manipulability: meas.yoshikawa,
            condition: meas.condition,
            singularity: Singularity::new(leg, &class, meas.sigma_min),
            length_unit: u,
            rank: class.rank,
        })
    }

    /// The report for people.
    fn text(&self, leg: &LoadedLeg) -> String {
        let u = self.length_unit;
        let mut out = format!("leg '{}' ({})\n", leg.model.name(), leg.source);
        let _ = writeln!(
            out,
            "position Jacobian of the foot in frame 0 [columns: {}]:",
            self.jacobian_column_units.join(", ")
        );
        for row in &self.jacobian {
            let cells: Vec<String> = row.iter().map(|v| format!("{v:>12.4}")).collect();
            let _ = writeln!(out, "  [{}]", cells.join(" "));
        }
        if let Some(d) = self.det {
            let _ = writeln!(out, "det J = {d:.6e} {u}^3");
        }
        let _ = writeln!(out, "singular values [{u}/rad]: {:?}", self.singular_values);
        let _ = writeln!(out, "manipulability (Yoshikawa) = {:.6e}", self.manipulability);
        match self.condition {
            Some(c) => {
                let _ = writeln!(out, "condition number = {c:.6}");
            }
            None => out.push_str("condition number = infinite (exactly singular)\n"),
        }
        let _ = writeln!(
            out,
            "rank = {}, singular: {}",
            self.rank,
            if self.singularity.singular { "yes" } else { "no" }
        );
        out.push_str(&self.singularity.loci_text(4));
        out
    }
}
