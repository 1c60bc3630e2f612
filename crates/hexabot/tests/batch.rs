//! The structure-of-arrays batch path against the scalar closed forms, row by row, for
//! random configurations (small and huge angles), legs with offsets, and odd batch sizes.

use hexabot::kinematics::batch::{
    foot_and_jacobians, foot_and_jacobians_rows, foot_positions, foot_positions_rows, FootBatch, FootJacobianBatch,
    FootJacobianRows, JointBatch, CHUNK,
};
use hexabot::LegGeometry;
use nalgebra::Vector3;
use proptest::prelude::*;

/// Batch and scalar differ by rounding only: the batch takes sin/cos of a2 + a3 by the
/// angle-sum formulas where the scalar path takes them directly; entries are ~0.3 m, so a few ulp
/// of the trigonometry times the lengths is ~1e-16 m.
const BATCH_TOL_M: f64 = 1e-14;
/// det J ~ 1e-3 m³: the same relative rounding.
const BATCH_TOL_M3: f64 = 1e-16;

/// The tolerances grow with the angles: rounding a2 + a3 of size A costs A·eps/2 rad,
/// about 1e-16·A m at these lengths, so the tolerance is scaled by 1 + |a2| + |a3|.
fn scale(g: &LegGeometry, q: &[f64; 3]) -> f64 {
    1.0 + (q[1] + g.offsets[1]).abs() + (q[2] + g.offsets[2]).abs()
}

fn leg() -> impl Strategy<Value = LegGeometry> {
    (
        -0.05..0.05f64,
        0.0..0.1f64,
        0.02..0.2f64,
        0.02..0.25f64,
        [-1.0..1.0f64, -1.0..1.0f64, -1.0..1.0f64],
    )
        .prop_map(|(r0, l1, l2, l3, off)| LegGeometry::with_offsets(r0, l1, l2, l3, off))
}

fn angle() -> impl Strategy<Value = f64> {
    prop_oneof![8 => -7.0..7.0f64, 1 => -1e8..1e8f64]
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    #[test]
    fn batch_equals_scalar_closed_forms(g in leg(), rows in prop::collection::vec([angle(), angle(), angle()], 0..(2 * CHUNK + 7))) {
        let q = JointBatch::from_rows(&rows);
        let mut foot = FootBatch::default();
        let mut fj = FootJacobianBatch::default();
        foot_positions(&g, &q, &mut foot);
        foot_and_jacobians(&g, &q, &mut fj);
        prop_assert_eq!(foot.x.len(), rows.len());
        prop_assert_eq!(fj.det.len(), rows.len());
        for (i, r) in rows.iter().enumerate() {
            let qv = Vector3::from(*r);
            let (tol, tol3) = (BATCH_TOL_M * scale(&g, r), BATCH_TOL_M3 * scale(&g, r));
            let (p, j) = g.foot_and_jacobian(&qv);
            for (k, (a, b)) in [(foot.x[i], p.x), (foot.y[i], p.y), (foot.z[i], p.z)].into_iter().enumerate() {
                prop_assert!((a - b).abs() < tol, "row {i} foot {k}: {a} vs {b}");
            }
            prop_assert!((fj.foot.x[i] - p.x).abs() < tol);
            for rr in 0..3 {
                for c in 0..3 {
                    let a = fj.jacobian[3 * rr + c][i];
                    prop_assert!((a - j[(rr, c)]).abs() < tol, "row {i} J{}{}: {a} vs {}", rr + 1, c + 1, j[(rr, c)]);
                }
            }
            prop_assert!((fj.det[i] - g.det_jacobian(&qv)).abs() < tol3, "row {i} det");
        }
    }

    /// The row-wise form runs the same kernel on the same values: the same bits as the
    /// column form (which the property above ties to the closed forms), whatever is left out.
    #[test]
    fn rows_form_gives_the_bits_of_the_column_form(g in leg(), rows in prop::collection::vec([angle(), angle(), angle()], 0..(2 * CHUNK + 7))) {
        let mut columns = FootJacobianBatch::default();
        foot_and_jacobians(&g, &JointBatch::from_rows(&rows), &mut columns);
        let n = rows.len();
        let (mut foot, mut jacobian, mut det) = (vec![[0.0; 3]; n], vec![[[0.0; 3]; 3]; n], vec![0.0; n]);
        let out = FootJacobianRows { foot: Some(&mut foot), jacobian: Some(&mut jacobian), det: Some(&mut det) };
        prop_assert!(foot_and_jacobians_rows(&g, &rows, out).is_ok());
        let mut det_only = vec![0.0; n];
        let out = FootJacobianRows { det: Some(&mut det_only), ..Default::default() };
        prop_assert!(foot_and_jacobians_rows(&g, &rows, out).is_ok());
        let mut feet = vec![[0.0; 3]; n];
        prop_assert!(foot_positions_rows(&g, &rows, &mut feet).is_ok());
        for i in 0..n {
            let f = [columns.foot.x[i], columns.foot.y[i], columns.foot.z[i]];
            prop_assert_eq!(foot[i].map(f64::to_bits), f.map(f64::to_bits));
            prop_assert_eq!(feet[i].map(f64::to_bits), f.map(f64::to_bits));
            let flat = jacobian[i].as_flattened(); // row-major: entry 3r + c is J_(r+1)(c+1)
            for (k, column) in columns.jacobian.iter().enumerate() {
                prop_assert_eq!(flat[k].to_bits(), column[i].to_bits());
            }
            prop_assert_eq!(det[i].to_bits(), columns.det[i].to_bits());
            prop_assert_eq!(det_only[i].to_bits(), columns.det[i].to_bits());
        }
    }
}

#[test]
fn rows_form_refuses_outputs_of_another_length() {
    let g = LegGeometry::new(0.02, 0.05, 0.09, 0.14);
    let q = [[0.1, 0.2, 0.3]; 3];
    let e = foot_positions_rows(&g, &q, &mut [[0.0; 3]; 2]).unwrap_err();
    assert_eq!((e.output, e.rows, e.configurations), ("foot", 2, 3));
    let mut det = [0.0; 4];
    let out = FootJacobianRows {
        det: Some(&mut det),
        ..Default::default()
    };
    let e = foot_and_jacobians_rows(&g, &q, out).unwrap_err();
    assert_eq!((e.output, e.rows, e.configurations), ("det", 4, 3));
    assert_eq!(det, [0.0; 4]); // nothing written
}

#[test]
fn empty_batch_gives_empty_results() {
    let g = LegGeometry::new(0.02, 0.05, 0.09, 0.14);
    let mut out = FootBatch {
        x: vec![1.0],
        ..Default::default()
    };
    foot_positions(&g, &JointBatch::default(), &mut out);
    assert!(out.x.is_empty());
}

#[test]
fn non_finite_angles_do_not_disturb_their_neighbours() {
    // NaN never reaches the library from the command, but the batch must stay total.
    let g = LegGeometry::new(0.02, 0.05, 0.09, 0.14);
    let q = JointBatch::from_rows(&[[0.1, 0.2, 0.3], [f64::NAN, 0.0, 0.0], [0.3, 0.2, 0.1]]);
    let mut out = FootBatch::default();
    foot_positions(&g, &q, &mut out);
    assert!(out.x[1].is_nan());
    let p = g.foot_position(&Vector3::new(0.3, 0.2, 0.1));
    assert!((out.x[2] - p.x).abs() < BATCH_TOL_M);
}
