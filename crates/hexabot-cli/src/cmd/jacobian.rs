//! `hexabot jacobian`: Jacobians, determinant, manipulability and singularity of one configuration.

use crate::args::{JointsOrBatch, LegArg};
use crate::report::singularity::Singularity;
use crate::{joints, leg_file};
use anyhow::Result;
use clap::Args;
use hexabot::kinematics::jacobian::{geometric_jacobian, manipulability};
use hexabot::kinematics::singularity::{classify, Tolerance};
use hexabot::JointKind;
use nalgebra::DMatrix;
use serde_json::json;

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
    let leg = leg_file::load(args.leg.leg.as_deref())?;
    if let Some(input) = &args.joints.input {
        return crate::batch_run::run(
            &leg,
            input,
            args.joints.out.as_ref(),
            crate::formats::batch::BatchKind::Jacobian,
        );
    }
    let q_text = args.joints.q.as_deref().unwrap_or_default(); // clap requires --q without --input
    let typed = joints::parse_list(q_text, "--q")?;
    let q = joints::typed_to_si(&leg, &typed, args.joints.deg, "--q")?;
    let lu = leg.length_unit;
    let u = lu.as_str();
    let n = q.len();
    let jac6 = geometric_jacobian(&leg.model, &q)?;
    let jpos_si = hexabot::kinematics::jacobian::position_jacobian(&leg.model, &q)?;
    let jpos =
        crate::report::singularity::position_jacobian_out(&leg, &DMatrix::from_column_slice(3, n, jpos_si.as_slice()));
    let meas = manipulability(&jpos);
    let class = classify(&leg.model, &q, &Tolerance::default())?;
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
    if args.json {
        let rows = |m: &DMatrix<f64>, r: std::ops::Range<usize>| -> Vec<Vec<f64>> {
            r.map(|i| (0..m.ncols()).map(|j| m[(i, j)]).collect()).collect()
        };
        let mut g = DMatrix::from_column_slice(6, n, jac6.as_slice());
        let lin = crate::report::singularity::position_jacobian_out(
            &leg,
            &DMatrix::from_column_slice(3, n, g.rows(0, 3).clone_owned().as_slice()),
        );
        g.rows_mut(0, 3).copy_from(&lin);
        let out = json!({
            "q": (0..n).map(|j| leg.joint_from_si(j, q[j])).collect::<Vec<_>>(),
            "jacobian": rows(&jpos, 0..3),
            "jacobian_column_units": (0..n).map(col_unit).collect::<Vec<_>>(),
            "geometric_jacobian": rows(&g, 0..6),
            "det": det,
            "det_unit": if all_revolute { format!("{u}^3") } else { "mixed".into() },
            "singular_values": meas.singular_values,
            "manipulability": meas.yoshikawa,
            "condition": meas.condition,
            "singularity": Singularity::new(&leg, &class, meas.sigma_min),
            "length_unit": u,
        });
        println!("{}", serde_json::to_string_pretty(&out)?);
        return Ok(());
    }
    println!("leg '{}' ({})", leg.model.name(), leg.source);
    println!(
        "position Jacobian of the foot in frame 0 [columns: {}]:",
        (0..n).map(col_unit).collect::<Vec<_>>().join(", ")
    );
    for i in 0..3 {
        let row: Vec<String> = (0..n).map(|j| format!("{:>12.4}", jpos[(i, j)])).collect();
        println!("  [{}]", row.join(" "));
    }
    if let Some(d) = det {
        println!("det J = {d:.6e} {u}^3");
    }
    println!("singular values [{u}/rad]: {:?}", meas.singular_values);
    println!("manipulability (Yoshikawa) = {:.6e}", meas.yoshikawa);
    match meas.condition {
        Some(c) => println!("condition number = {c:.6}"),
        None => println!("condition number = infinite (exactly singular)"),
    }
    println!(
        "rank = {}, singular: {}",
        class.rank,
        if class.singular { "yes" } else { "no" }
    );
    crate::report::singularity::print_loci(&leg, &class, 4);
    Ok(())
}
