//! The numeric domain (`docs/conventions.md`, "Numeric domain"): finite inputs beyond it
//! are refused with an error that names the bound, inside it every result is finite,
//! and no input makes a decomposition loop.

use hexabot::dynamics::{forward_dynamics, inverse_dynamics};
use hexabot::ik::{solve_all, Analytic, GradientDescent, IkError, IkSolver, LevenbergMarquardt, Newton};
use hexabot::kinematics::batch::{foot_positions, FootBatch, JointBatch};
use hexabot::kinematics::jacobian::manipulability;
use hexabot::kinematics::singularity::{classify, Tolerance};
use hexabot::kinematics::{fk, jacobian};
use hexabot::model::leg::domain::{MAX_ANGLE, MAX_JOINT_INPUT, MAX_LENGTH};
use hexabot::model::seed_spec;
use hexabot::{DhFrame, JointKind, LegModel, LegSpec, ModelError};
use nalgebra::{DMatrix, Vector3};
use std::f64::consts::FRAC_PI_2;

/// Batch and single FK at |q| ≈ 10⁶ rad: the angle sums q2 + q3 round at 10⁶·2⁻⁵³ rad
/// ≈ 1.1e-10 rad, times a lever of at most 0.28 m, plus the reductions' error: 1e-9 m.
const EDGE_TOL_M: f64 = 1e-9;
/// Relative error of the distance of a far target, computed without overflow.
const FAR_REL_TOL: f64 = 1e-12;

fn is_out_of_domain(r: Result<impl std::fmt::Debug, ModelError>, joint: usize, bound: f64) -> bool {
    matches!(r, Err(ModelError::JointOutOfDomain { joint: j, bound: b, .. }) if j == joint && b == bound)
}

#[test]
fn joint_values_beyond_the_angle_domain_are_refused_by_every_model_call() {
    // before: fk printed NaN, and classify never returned (the SVD of a NaN Jacobian)
    let leg = LegModel::seed_default();
    let q = [1e308, 1e308, 1e308];
    assert!(is_out_of_domain(fk::frame_poses(&leg, &q), 1, MAX_ANGLE));
    assert!(is_out_of_domain(fk::foot_transform(&leg, &q), 1, MAX_ANGLE));
    assert!(is_out_of_domain(fk::foot_position(&leg, &q), 1, MAX_ANGLE));
    assert!(is_out_of_domain(jacobian::position_jacobian(&leg, &q), 1, MAX_ANGLE));
    assert!(is_out_of_domain(jacobian::geometric_jacobian(&leg, &q), 1, MAX_ANGLE));
    assert!(is_out_of_domain(
        classify(&leg, &q, &Tolerance::default()),
        1,
        MAX_ANGLE
    ));
    // the first joint within, the second beyond: the message names joint 2 and the bound
    let e = fk::foot_position(&leg, &[0.0, 1e20, 0.5]).unwrap_err();
    assert!(is_out_of_domain(Err::<(), _>(e.clone()), 2, MAX_ANGLE));
    let message = e.to_string();
    assert!(
        message.contains("femur") && message.contains("1e20") && message.contains("1e6 rad"),
        "{message}"
    );
    // the bound itself is inside
    assert!(fk::foot_position(&leg, &[MAX_ANGLE, -MAX_ANGLE, MAX_ANGLE]).is_ok());
}

#[test]
fn a_prismatic_joint_beyond_the_length_domain_is_refused() {
    let row = |name: &str, joint, d, alpha| DhFrame {
        name: name.into(),
        joint,
        d,
        alpha,
        ..Default::default()
    };
    let m = LegModel::new(LegSpec {
        name: "slide".into(),
        frames: vec![
            row("hip", JointKind::Revolute, 0.0, 0.0),
            row("slide", JointKind::Prismatic, 0.05, FRAC_PI_2),
            row("foot", JointKind::Fixed, 0.1, 0.0),
        ],
        ..Default::default()
    })
    .unwrap();
    assert!(is_out_of_domain(
        fk::foot_position(&m, &[0.0, 2.0 * MAX_LENGTH]),
        2,
        MAX_LENGTH
    ));
    let p = fk::foot_position(&m, &[0.0, MAX_LENGTH]).unwrap();
    assert!(p.iter().all(|v| v.is_finite()));
}

#[test]
fn leg_parameters_beyond_the_domain_are_refused_by_new() {
    // before: a leg with lengths near 1e308 loaded, and its Jacobian's SVD hung
    let e = LegModel::new(seed_spec(0.02, 0.05, 1e300, 0.14)).unwrap_err();
    assert_eq!(
        e,
        ModelError::ParameterOutOfDomain {
            frame: 3,
            name: "tibia".into(),
            field: "d",
            value: 1e300,
            bound: MAX_LENGTH,
            unit: "m",
        }
    );
    let mut spec = seed_spec(0.02, 0.05, 0.09, 0.14);
    spec.frames[1].theta = 2.0 * MAX_ANGLE;
    assert!(matches!(
        LegModel::new(spec),
        Err(ModelError::ParameterOutOfDomain { frame: 2, field: "theta", bound, .. }) if bound == MAX_ANGLE
    ));
}

#[test]
fn singular_values_of_a_non_finite_matrix_are_an_error_not_a_hang() {
    // before: nalgebra's SVD without an iteration cap never returned on NaN
    for bad in [f64::NAN, f64::INFINITY] {
        let j = DMatrix::from_row_slice(3, 3, &[1.0, 0.0, 0.0, 0.0, bad, 0.0, 0.0, 0.0, 1.0]);
        assert!(matches!(
            manipulability(&j),
            Err(ModelError::SingularValues { rows: 3, cols: 3, .. })
        ));
    }
}

#[test]
fn dynamics_inputs_beyond_the_domain_are_refused_and_results_inside_are_finite() {
    // before: forward dynamics with tau = 1e308 returned NaN accelerations
    let leg = LegModel::seed_default();
    let (q, zero) = ([0.0, 0.3, -1.2], [0.0; 3]);
    let refused = |r: Result<nalgebra::DVector<f64>, ModelError>, quantity: &str| {
        matches!(r, Err(ModelError::JointInputOutOfDomain { quantity: got, joint: 1, bound, .. })
            if got == quantity && bound == MAX_JOINT_INPUT)
    };
    assert!(refused(forward_dynamics(&leg, &q, &zero, &[1e308, 0.0, 0.0]), "tau"));
    assert!(refused(forward_dynamics(&leg, &q, &[1e308, 0.0, 0.0], &zero), "qd"));
    assert!(refused(inverse_dynamics(&leg, &q, &zero, &[1e308, 0.0, 0.0]), "qdd"));
    assert!(refused(inverse_dynamics(&leg, &q, &[f64::NAN, 0.0, 0.0], &zero), "qd"));
    assert!(is_out_of_domain(
        forward_dynamics(&leg, &[1e308, 0.0, 0.0], &zero, &zero),
        1,
        MAX_ANGLE
    ));
    // at the edge of the domain: finite, or an error, never NaN
    let edge = [MAX_JOINT_INPUT; 3];
    for r in [
        forward_dynamics(&leg, &q, &edge, &edge),
        inverse_dynamics(&leg, &q, &edge, &edge),
    ] {
        match r {
            Ok(v) => assert!(v.iter().all(|x| x.is_finite()), "{v}"),
            Err(e) => assert!(matches!(e, ModelError::NonFiniteResult { .. }), "{e}"),
        }
    }
}

#[test]
fn every_ik_solver_refuses_a_seed_beyond_the_domain() {
    // before: `ik --seed 1e308,…` printed "residual NaN"
    let leg = LegModel::seed_default();
    let target = Vector3::new(0.15, 0.05, -0.08);
    let seed = [1e308, 0.0, 0.0];
    let solvers: [&dyn IkSolver; 4] = [
        &Analytic,
        &GradientDescent::default(),
        &Newton::default(),
        &LevenbergMarquardt::default(),
    ];
    for s in solvers {
        let r = s.solve(&leg, &target, &seed);
        assert!(
            matches!(r, Err(IkError::Seed(ModelError::JointOutOfDomain { joint: 1, .. }))),
            "{}: {r:?}",
            s.name()
        );
    }
}

#[test]
fn iterative_ik_refuses_targets_beyond_the_domain_and_stays_finite_inside() {
    // before: `ik --input` with targets near 1e300 and `--method lm` wrote inf residuals
    let leg = LegModel::seed_default();
    let seed = [0.5, 0.3, -1.9];
    let solvers: [&dyn IkSolver; 3] = [
        &GradientDescent::default(),
        &Newton::default(),
        &LevenbergMarquardt::default(),
    ];
    for s in solvers {
        let r = s.solve(&leg, &Vector3::new(1e300, -1e300, 1e300), &seed);
        assert!(
            matches!(r, Err(IkError::TargetOutOfDomain { axis: 'x', bound, .. }) if bound == MAX_LENGTH),
            "{}: {r:?}",
            s.name()
        );
        // the largest target inside: out of reach, with a finite residual
        match s.solve(&leg, &Vector3::new(MAX_LENGTH, -MAX_LENGTH, MAX_LENGTH), &seed) {
            Err(IkError::NotConverged { residual, q, .. }) => {
                assert!(residual.is_finite() && q.iter().all(|v| v.is_finite()), "{}", s.name())
            }
            other => panic!("{}: {other:?}", s.name()),
        }
    }
}

#[test]
fn analytic_ik_reports_the_true_distance_of_a_far_target() {
    // before: `ik --target 1e200,0,0` reported "distance 0 mm" (D² overflowed)
    let leg = LegModel::seed_default();
    let g = leg.geometry().unwrap();
    match solve_all(g, &[None; 3], &Vector3::new(1e200, 0.0, 0.0), 0.0) {
        Err(IkError::Unreachable { distance, .. }) => {
            assert!((distance / 1e200 - 1.0).abs() < FAR_REL_TOL, "distance {distance}")
        }
        other => panic!("{other:?}"),
    }
    // beyond f64 itself the distance is the largest double, never inf or 0
    match solve_all(g, &[None; 3], &Vector3::new(1.5e308, 1.5e308, 0.0), 0.0) {
        Err(IkError::Unreachable { distance, .. }) => assert_eq!(distance, f64::MAX),
        other => panic!("{other:?}"),
    }
}

#[test]
fn batch_and_single_fk_agree_to_rounding_at_the_edge_of_the_domain() {
    // before: at q = (0, 1e20, 0.5) they differed by 62 mm; now the single path refuses it
    // and inside the domain both agree with each other and with libm
    let leg = LegModel::seed_default();
    let g = *leg.geometry().unwrap();
    let rows = [
        [0.0, MAX_ANGLE, 0.5],
        [0.0, -MAX_ANGLE, 0.5],
        [MAX_ANGLE, 0.999_999e6, -MAX_ANGLE],
        [-0.7e6, 0.3e6, -0.123_456_789e6],
    ];
    let mut out = FootBatch::default();
    foot_positions(&g, &JointBatch::from_rows(&rows), &mut out);
    for (i, q) in rows.iter().enumerate() {
        let single = fk::foot_position(&leg, q).unwrap();
        let batch = Vector3::new(out.x[i], out.y[i], out.z[i]);
        // libm: the report's closed form with f64::sin_cos and the angle-sum formulas
        let (s1, c1) = q[0].sin_cos();
        let (s2, c2) = q[1].sin_cos();
        let (s3, c3) = q[2].sin_cos();
        let (s23, c23) = (s2 * c3 + c2 * s3, c2 * c3 - s2 * s3);
        let rho = g.l1 + g.l2 * c2 + g.l3 * c23;
        let libm = Vector3::new(c1 * rho, s1 * rho, g.r0 + g.l2 * s2 + g.l3 * s23);
        assert!(
            (single - batch).norm() < EDGE_TOL_M,
            "{q:?}: single {single} batch {batch}"
        );
        assert!(
            (single - libm).norm() < EDGE_TOL_M,
            "{q:?}: single {single} libm {libm}"
        );
    }
    assert!(is_out_of_domain(
        fk::foot_position(&leg, &[0.0, 1e20, 0.5]),
        2,
        MAX_ANGLE
    ));
}
