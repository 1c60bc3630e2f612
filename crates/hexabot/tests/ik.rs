//! Inverse kinematics against independent sources: std forward kinematics of every
//! returned configuration (FK∘IK = id), configurations drawn at random and solved back
//! (IK∘FK contains q), the reach shell computed by hand from the lengths, std's atan2,
//! and the coxa-axis and stretched-knee singular cases.

use hexabot::ik::{
    self, analytic, Analytic, Branch, Coxa, GradientDescent, IkError, IkSolver, Knee, LevenbergMarquardt, LimitSide,
    Newton,
};
use hexabot::model::seed_spec;
use hexabot::{kinematics::fk, DhFrame, JointKind, JointLimits, LegGeometry, LegModel, LegSpec};
use nalgebra::Vector3;
use proptest::prelude::*;
use std::f64::consts::{FRAC_PI_2, PI};

/// FK of a closed-form solution against its target, m: the angles are a few ulp from
/// exact and the leg is 0.28 m long, so ~1e-16 m; 1e-12 m leaves room for std sin/cos.
const ROUND_TRIP_TOL_M: f64 = 1e-12;
/// Joint angles recovered from FK(q), rad: near the singular loci the inverse map's
/// sensitivity grows like 1/sin q3, so configurations closer than 1e-3 rad to a locus
/// are excluded from that property and 1e-7 rad covers the rest.
const ANGLE_TOL_RAD: f64 = 1e-7;
/// Fast atan2 against std, in ulps of the result.
const ATAN2_ULP: f64 = 4.0;
/// A target this far outside (or inside) the reach shell, m: 1e3 times the reach test's
/// slack on the default leg (REACH_RTOL · 0.23 m = 2.3e-13 m).
const SHELL_STEP_M: f64 = 1e-9;
/// The same few operations on the same inputs done twice (by the library and here, in
/// the same order): equal to the last bit or within an ulp of ~0.3 m (5.6e-17 m).
const SAME_ARITHMETIC_TOL: f64 = 1e-15;
/// An angle from a closed form of std functions against its exact value, rad: a few ulp
/// of ~5 rad (8.9e-16 each); 1e-12 rad.
const ANGLE_ROUNDING_RAD: f64 = 1e-12;
/// Configurations closer than this to a singular locus (|sin q3| or |rho| in m) are left
/// out of the IK∘FK property (see ANGLE_TOL_RAD).
const NEAR_LOCUS_EXCLUSION: f64 = 1e-3;
/// Two numeric solves of the same target from the same seed (closed-form and generic
/// chain): each lands within NUMERIC_TOL_M of the target; away from singularities the
/// angles then differ by ≲ NUMERIC_TOL_M / σ_min ≈ 1e-9 m / 0.01 m = 1e-7 rad; 1e-6 rad.
const SOLVER_AGREEMENT_RAD: f64 = 1e-6;
/// Numeric solvers' tolerance in the tests, m (their default, 1e-6 mm).
const NUMERIC_TOL_M: f64 = 1e-9;
/// Joint angles of the minimisers' best reach toward an unreachable target, rad: at the
/// minimum the residual is flat to second order in q, so a residual within NUMERIC_TOL_M
/// leaves the angles within ~√(2·1e-9 m / 0.1 m) ≈ 1.4e-4 rad; observed ≤ 1.3e-6 rad.
const UNREACHABLE_ANGLE_TOL_RAD: f64 = 1e-4;

/// The report's foot formulas written out with std trigonometry (independent of the
/// library's `sin_cos3`): P_x, P_y, P_z with a_i = q_i + theta_i.
fn foot_std(g: &LegGeometry, q: &Vector3<f64>) -> Vector3<f64> {
    let (a1, a2, a3) = (q.x + g.offsets[0], q.y + g.offsets[1], q.z + g.offsets[2]);
    let rho = g.l1 + g.l2 * a2.cos() + g.l3 * (a2 + a3).cos();
    Vector3::new(
        a1.cos() * rho,
        a1.sin() * rho,
        g.r0 + g.l2 * a2.sin() + g.l3 * (a2 + a3).sin(),
    )
}

fn seed_geometry() -> LegGeometry {
    *LegModel::seed_default().geometry().unwrap()
}

fn standing_seed() -> [f64; 3] {
    [30f64.to_radians(), 20f64.to_radians(), -110f64.to_radians()]
}

fn angle_diff(a: f64, b: f64) -> f64 {
    (a - b + PI).rem_euclid(2.0 * PI) - PI
}

/// Distance from the femur joint to the target for the coxa pointing at it (front) or
/// away (back), by hand: the femur joint sits at L1 along the leg plane, r0 up.
fn femur_distances(g: &LegGeometry, t: &Vector3<f64>) -> (f64, f64) {
    let r = t.x.hypot(t.y);
    let h = t.z - g.r0;
    ((r - g.l1).hypot(h), (r + g.l1).hypot(h))
}

fn ulps(a: f64, b: f64) -> f64 {
    let scale = b.abs().max(f64::MIN_POSITIVE);
    let ulp = f64::EPSILON * 2f64.powi(scale.log2().floor() as i32);
    (a - b).abs() / ulp
}

#[test]
fn fast_atan2_matches_std() {
    // a deterministic sweep of directions and magnitudes, plus the axes and octant edges
    let mut worst: f64 = 0.0;
    let mut state = 0x9e37_79b9_7f4a_7c15u64;
    let mut next = || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        (state >> 11) as f64 / (1u64 << 53) as f64
    };
    let mut cases: Vec<(f64, f64)> = vec![
        (0.0, 1.0),
        (1.0, 0.0),
        (0.0, -1.0),
        (-1.0, 0.0),
        (1.0, 1.0),
        (-1.0, -1.0),
        (0.41421356237309503, 1.0),
        (0.41421356237309515, 1.0),
        (1e-300, 1.0),
        (1.0, 1e-300),
        (-0.0, -1.0),
    ];
    for _ in 0..200_000 {
        let a = (next() * 2.0 - 1.0) * PI;
        let r = 10f64.powf(next() * 8.0 - 4.0);
        cases.push((r * a.sin(), r * a.cos()));
    }
    for (y, x) in cases {
        let (fast, std) = (hexabot::kernels::trig::atan2(y, x), y.atan2(x));
        worst = worst.max(ulps(fast, std));
    }
    assert!(worst <= ATAN2_ULP, "worst error {worst} ulp");
    assert_eq!(hexabot::kernels::trig::atan2(0.0, 0.0), 0.0);
}

/// Fast sin/cos against std: absolute error, the values are O(1).
const SIN_COS_TOL: f64 = 2.5e-16;

#[test]
fn fast_sin_cos3_matches_std() {
    let mut worst: f64 = 0.0;
    let mut check = |a: [f64; 3]| {
        let (s, c) = hexabot::kernels::trig::sin_cos3(a);
        for i in 0..3 {
            worst = worst.max((s[i] - a[i].sin()).abs()).max((c[i] - a[i].cos()).abs());
        }
    };
    for k in -2000..=2000 {
        let x = k as f64 * 0.0157; // ±31 rad, crossing every octant
        check([x, x * 0.5 + 1e-3, -x]);
        let m = k as f64 * std::f64::consts::FRAC_PI_2; // the multiples of π/2 themselves
        check([m, m + 1e-9, m - 1e-12]);
    }
    check([1e4, -9.9e4, 12345.678]);
    check([2e5, f64::NAN, 0.0]); // beyond FAST_RANGE: std
    assert!(worst <= SIN_COS_TOL, "worst {worst:e}");
    let (s, c) = hexabot::kernels::trig::sin_cos3([0.0, PI, -PI]);
    assert_eq!((s[0], c[0]), (0.0, 1.0));
    assert_eq!(s[1], PI.sin());
    assert_eq!(c[2], -1.0);
}

#[test]
fn standing_pose_is_recovered_on_the_front_knee_up_branch() {
    let g = seed_geometry();
    let q = Vector3::from(standing_seed());
    let set = ik::solve_all(&g, &[None; 3], &g.foot_position(&q), 0.0).unwrap();
    let s = set
        .get(Branch::new(Coxa::Front, Knee::Up))
        .expect("front knee up reaches");
    assert!((s.q - q).norm() < ANGLE_TOL_RAD, "{:?} vs {q:?}", s.q);
    assert_eq!(Branch::of(&g, &q), s.branch);
}

#[test]
fn branch_names_follow_the_knee_height() {
    // front branch, target straight out at femur height: knee up has the knee joint above z = r0
    let g = seed_geometry();
    let t = Vector3::new(g.l1 + 0.15, 0.0, g.r0);
    let set = ik::solve_all(&g, &[None; 3], &t, 0.0).unwrap();
    for s in set.as_slice() {
        let knee = {
            let (s1, c1) = s.q.x.sin_cos();
            let rho_k = g.l1 + g.l2 * s.q.y.cos();
            Vector3::new(c1 * rho_k, s1 * rho_k, g.r0 + g.l2 * s.q.y.sin())
        };
        let up = knee.z > g.r0; // the femur–foot line is horizontal at z = r0 here
        assert_eq!(s.branch.knee == Knee::Up, up, "{} knee at {knee:?}", s.branch);
    }
    assert_eq!(set.len(), 2); // the back branch's femur joint is 0.30 m away: too far
}

#[test]
fn just_outside_the_reach_shell_is_unreachable_with_numbers() {
    let g = seed_geometry();
    let (min_r, max_r) = (g.l3 - g.l2, g.l2 + g.l3);
    // straight out: front distance L2 + L3 + step, back farther still
    let t = Vector3::new(g.l1 + max_r + SHELL_STEP_M, 0.0, g.r0);
    match ik::solve_all(&g, &[None; 3], &t, 0.0) {
        Err(IkError::Unreachable {
            distance,
            min_reach,
            max_reach,
            coxa,
        }) => {
            assert!((distance - (max_r + SHELL_STEP_M)).abs() < SAME_ARITHMETIC_TOL);
            assert!((min_reach - min_r).abs() < SAME_ARITHMETIC_TOL && (max_reach - max_r).abs() < SAME_ARITHMETIC_TOL);
            assert_eq!(coxa, Coxa::Front);
        }
        other => panic!("expected Unreachable, got {other:?}"),
    }
    // just inside: one solution (the knee stretched within 1e-9 m), FK lands on the target
    let t = Vector3::new(g.l1 + max_r - SHELL_STEP_M, 0.0, g.r0);
    let set = ik::solve_all(&g, &[None; 3], &t, 0.0).unwrap();
    for s in set.as_slice() {
        assert!((foot_std(&g, &s.q) - t).norm() < ROUND_TRIP_TOL_M);
    }
    // exactly on the shell: knee up and knee down coincide, listed once
    let t = Vector3::new(g.l1 + max_r, 0.0, g.r0);
    let set = ik::solve_all(&g, &[None; 3], &t, 0.0).unwrap();
    assert_eq!(set.len(), 1);
    assert!(set.as_slice()[0].residual < ROUND_TRIP_TOL_M);
    // inner shell, above the femur joint, on a leg with a long coxa so the back branch
    // (whose femur joint is 2 L1 away) cannot help
    let g = LegGeometry::new(0.02, 0.2, 0.09, 0.14);
    let t = Vector3::new(g.l1, 0.0, g.r0 + min_r - SHELL_STEP_M);
    let (front, back) = femur_distances(&g, &t);
    assert!(front < min_r && back > max_r);
    match ik::solve_all(&g, &[None; 3], &t, 0.0) {
        Err(IkError::Unreachable { distance, coxa, .. }) => {
            // nearest to the shell: the front branch, 1e-9 m inside the inner shell
            assert_eq!(coxa, Coxa::Front);
            assert!((distance - front).abs() < SAME_ARITHMETIC_TOL);
        }
        other => panic!("expected Unreachable, got {other:?}"),
    }
    let t = Vector3::new(g.l1, 0.0, g.r0 + min_r + SHELL_STEP_M);
    assert!(ik::solve_all(&g, &[None; 3], &t, 0.0).is_ok());
}

#[test]
fn a_target_near_the_femur_joint_is_reached_by_the_back_branch_only() {
    let g = seed_geometry();
    let t = Vector3::new(g.l1, 0.0, g.r0 + 0.01); // 10 mm from the femur joint, inside |L2 − L3|
    let set = ik::solve_all(&g, &[None; 3], &t, 0.0).unwrap();
    assert!(set.as_slice().iter().all(|s| s.branch.coxa == Coxa::Back));
    for s in set.as_slice() {
        assert!((foot_std(&g, &s.q) - t).norm() < ROUND_TRIP_TOL_M);
    }
}

#[test]
fn on_the_coxa_axis_q1_is_free_and_taken_from_the_caller() {
    let g = seed_geometry();
    let t = Vector3::new(0.0, 0.0, -0.12);
    for q1 in [0.0, 0.7, -2.5] {
        let set = ik::solve_all(&g, &[None; 3], &t, q1).unwrap();
        assert!(set.q1_free);
        assert_eq!(set.len(), 4);
        for s in set.as_slice() {
            assert!((foot_std(&g, &s.q) - t).norm() < ROUND_TRIP_TOL_M, "{}", s.branch);
            let q1_back = angle_diff(q1 + PI, 0.0);
            let expect = if s.branch.coxa == Coxa::Front { q1 } else { q1_back };
            assert!(angle_diff(s.q.x, expect).abs() < SAME_ARITHMETIC_TOL);
        }
    }
    // near the axis: q1 determined, still exact
    for eps in [1e-12, 1e-9, 1e-6] {
        let t = Vector3::new(eps, -eps, -0.12);
        let set = ik::solve_all(&g, &[None; 3], &t, 0.0).unwrap();
        assert!(!set.q1_free);
        for s in set.as_slice() {
            assert!((foot_std(&g, &s.q) - t).norm() < ROUND_TRIP_TOL_M);
        }
    }
}

#[test]
fn non_finite_and_degenerate_inputs_are_errors_not_nan() {
    let g = seed_geometry();
    for t in [Vector3::new(f64::NAN, 0.0, 0.0), Vector3::new(0.1, f64::INFINITY, 0.0)] {
        assert!(matches!(
            ik::solve_all(&g, &[None; 3], &t, 0.0),
            Err(IkError::NonFiniteTarget { .. })
        ));
    }
    let flat = LegGeometry::new(0.02, 0.05, 0.09, 0.0);
    assert!(matches!(
        ik::solve_all(&flat, &[None; 3], &Vector3::new(0.1, 0.0, 0.0), 0.0),
        Err(IkError::NoClosedForm { .. })
    ));
    // a huge target: unreachable with a finite distance
    let far = Vector3::new(1e200, 1e200, 0.0);
    match ik::solve_all(&g, &[None; 3], &far, 0.0) {
        Err(IkError::Unreachable { distance, .. }) => assert!(distance.is_finite()),
        other => panic!("{other:?}"),
    }
}

#[test]
fn joint_limits_are_reported_per_branch_with_the_binding_joint() {
    let g = seed_geometry();
    let lim = |lo: f64, hi: f64| {
        Some(JointLimits {
            lower: lo.to_radians(),
            upper: hi.to_radians(),
        })
    };
    // a knee that only bends negative (knee up on the front branch)
    let limits = [lim(-180.0, 180.0), lim(-90.0, 90.0), lim(-170.0, 0.0)];
    let q = Vector3::from(standing_seed());
    let set = ik::solve_all(&g, &limits, &g.foot_position(&q), 0.0).unwrap();
    let up = set.get(Branch::new(Coxa::Front, Knee::Up)).unwrap();
    assert!(up.within_limits && up.binding_limit.is_none());
    let down = set.get(Branch::new(Coxa::Front, Knee::Down)).unwrap();
    assert!(!down.within_limits);
    let v = down.binding_limit.unwrap();
    // the first joint in order outside its range, and the side it leaves by
    let first_out = (0..3).find(|&j| !limits[j].unwrap().contains(down.q[j])).unwrap();
    assert_eq!(v.joint, first_out);
    let l = limits[first_out].unwrap();
    let expect_side = if v.value > l.upper {
        LimitSide::Upper
    } else {
        LimitSide::Lower
    };
    assert_eq!(v.side, expect_side);
    assert!(down.q.z > 0.0, "knee down on the front branch bends q3 positive");
    // limits beyond ±180°: the representative mod 2π inside the range is returned
    let limits = [lim(90.0, 300.0), None, None];
    let t = g.foot_position(&Vector3::new(-100f64.to_radians(), 0.3, -1.2)); // q1 = 260° mod 360°
    let set = ik::solve_all(&g, &limits, &t, 0.0).unwrap();
    let front = set.get(Branch::new(Coxa::Front, Knee::Up)).unwrap();
    assert!(front.within_limits);
    assert!((front.q.x - 260f64.to_radians()).abs() < ANGLE_ROUNDING_RAD);
}

fn away_from_loci(g: &LegGeometry, q: &Vector3<f64>) -> bool {
    q.z.sin().abs() > NEAR_LOCUS_EXCLUSION && g.rho(q).abs() > NEAR_LOCUS_EXCLUSION
}

proptest! {
    #[test]
    fn every_branch_round_trips_through_fk(
        (r0, l1, l2, l3) in (-0.05..0.05f64, 0.0..0.1f64, 0.02..0.2f64, 0.02..0.25f64),
        q in [-PI..PI, -PI..PI, -PI..PI],
        offsets in [-1.0..1.0f64, -1.0..1.0f64, -1.0..1.0f64],
    ) {
        let g = LegGeometry::with_offsets(r0, l1, l2, l3, offsets);
        let q = Vector3::from(q);
        let t = g.foot_position(&q);
        let set = ik::solve_all(&g, &[None; 3], &t, 0.0).unwrap();
        for s in set.as_slice() {
            prop_assert!((foot_std(&g, &s.q) - t).norm() < ROUND_TRIP_TOL_M, "{} misses", s.branch);
            prop_assert!(s.residual < ROUND_TRIP_TOL_M);
            prop_assert!(s.q.iter().all(|a| a.is_finite() && *a > -PI - ANGLE_ROUNDING_RAD && *a <= PI + ANGLE_ROUNDING_RAD));
        }
        if away_from_loci(&g, &(q + Vector3::from(offsets))) {
            let hit = set.as_slice().iter().any(|s| (0..3).all(|i| angle_diff(s.q[i], q[i]).abs() < ANGLE_TOL_RAD));
            prop_assert!(hit, "q = {q:?} not among {:?}", set.as_slice().iter().map(|s| s.q).collect::<Vec<_>>());
            // the branch q lies on is the branch that returns it
            let own = set.get(Branch::of(&g, &q)).unwrap();
            prop_assert!((0..3).all(|i| angle_diff(own.q[i], q[i]).abs() < ANGLE_TOL_RAD));
        }
    }

    #[test]
    fn reachability_matches_the_hand_computed_shell(t in [-0.35..0.35f64, -0.35..0.35f64, -0.35..0.35f64]) {
        let g = seed_geometry();
        let t = Vector3::from(t);
        let (front, back) = femur_distances(&g, &t);
        let (lo, hi) = (g.l3 - g.l2, g.l2 + g.l3);
        let inside = |d: f64| d >= lo && d <= hi;
        match ik::solve_all(&g, &[None; 3], &t, 0.0) {
            Ok(set) => {
                prop_assert!(inside(front) || inside(back));
                prop_assert_eq!(set.as_slice().iter().any(|s| s.branch.coxa == Coxa::Front), inside(front));
                prop_assert_eq!(set.as_slice().iter().any(|s| s.branch.coxa == Coxa::Back), inside(back));
                for s in set.as_slice() {
                    prop_assert!((foot_std(&g, &s.q) - t).norm() < ROUND_TRIP_TOL_M);
                }
            }
            Err(IkError::Unreachable { distance, .. }) => {
                prop_assert!(!inside(front) && !inside(back));
                prop_assert!((distance - front).abs() < SAME_ARITHMETIC_TOL || (distance - back).abs() < SAME_ARITHMETIC_TOL);
            }
            Err(e) => prop_assert!(false, "{e}"),
        }
    }

    #[test]
    fn lm_converges_from_the_standing_seed_over_the_workspace(q in [-PI..PI, -PI..PI, -PI..PI]) {
        let leg = LegModel::seed_default();
        let t = fk::foot_position(&leg, &q).unwrap();
        let sol = LevenbergMarquardt::default().solve(&leg, &t, &standing_seed()).unwrap();
        prop_assert!((fk::foot_position(&leg, &sol.q).unwrap() - t).norm() < NUMERIC_TOL_M);
    }

    #[test]
    fn numeric_solvers_match_the_target_on_a_four_joint_chain(q in [-PI..PI, -1.5..1.5f64, -2.5..-0.3f64, -1.0..1.0f64]) {
        let leg = four_joint_leg();
        let t = fk::foot_position(&leg, &q).unwrap();
        let seed = [0.5, 0.35, -1.9, 0.0];
        let sol = LevenbergMarquardt::default().solve(&leg, &t, &seed).unwrap();
        prop_assert!((fk::foot_position(&leg, &sol.q).unwrap() - t).norm() < NUMERIC_TOL_M);
        prop_assert!(sol.branch.is_none());
    }
}

/// The seed leg with an extra revolute "foot" joint (a toe) before the foot point:
/// not the report's structure, 4 joints, redundant for a position target.
fn four_joint_leg() -> LegModel {
    let mut spec = seed_spec(0.02, 0.05, 0.09, 0.10);
    spec.frames.insert(
        3,
        DhFrame {
            name: "toe".into(),
            joint: JointKind::Revolute,
            d: 0.10,
            ..Default::default()
        },
    );
    spec.frames[4].d = 0.04;
    let m = LegModel::new(spec).unwrap();
    assert!(m.geometry().is_none() && m.dof() == 4);
    m
}

/// The seed leg's table with an extra zero-length fixed frame: the same chain, but the
/// model must use the generic DH product.
fn generic_seed_leg() -> LegModel {
    let mut spec = seed_spec(0.02, 0.05, 0.09, 0.14);
    spec.frames.push(DhFrame {
        name: "tip".into(),
        ..Default::default()
    });
    LegModel::new(spec).unwrap()
}

fn solvers() -> Vec<Box<dyn IkSolver>> {
    vec![
        Box::new(LevenbergMarquardt::default()),
        Box::new(Newton::default()),
        Box::new(GradientDescent::default()),
    ]
}

#[test]
fn numeric_solvers_seeded_at_the_stretched_knee_reach_inward_targets() {
    // q3 = 0 exactly: J is singular and a target straight inward makes Jᵀe = 0.
    let leg = LegModel::seed_default();
    let g = seed_geometry();
    let seeds = [[0.0, 0.0, 0.0], [0.3, -0.4, 0.0], [0.0, 0.2, PI]];
    let targets = [
        Vector3::new(0.20, 0.0, 0.02), // straight in along the stretched leg
        Vector3::new(0.15, 0.05, -0.10),
        Vector3::new(0.05, 0.0, -0.15), // below the femur joint
    ];
    for solver in [&LevenbergMarquardt::default() as &dyn IkSolver, &Newton::default()] {
        for (i, seed) in seeds.iter().enumerate() {
            for (k, t) in targets.iter().enumerate() {
                // Undamped Newton cannot leave a stretched seed toward a target straight
                // in along the leg (seeds 0 and 1, target 0): the error lies in the null
                // space of Jᵀ, so the pseudo-inverse step is zero (seed 0: it stays put)
                // or, off that exact line, blows up. Every other case converges.
                let newton_stalls = solver.name() == "newton" && k == 0 && i < 2;
                match solver.solve(&leg, t, seed) {
                    Ok(sol) => {
                        assert!(
                            !newton_stalls,
                            "newton from {seed:?} to {t:?} converged: update this test"
                        );
                        let q = Vector3::new(sol.q[0], sol.q[1], sol.q[2]);
                        assert!(
                            (g.foot_position(&q) - t).norm() < NUMERIC_TOL_M,
                            "{} from {seed:?}",
                            solver.name()
                        );
                    }
                    Err(IkError::NotConverged { residual, q, .. }) if newton_stalls => {
                        // it says so with honest numbers: the residual is that of the q it returns
                        let q = Vector3::new(q[0], q[1], q[2]);
                        let actual = (foot_std(&g, &q) - t).norm();
                        assert!(
                            (residual - actual).abs() < ROUND_TRIP_TOL_M,
                            "residual {residual} m, FK of q {actual} m"
                        );
                        if i == 0 {
                            // stationary: still at the seed, the stretched foot (L1 + L2 + L3, 0, r0)
                            // 0.28 − 0.20 = 0.08 m from the target (by hand)
                            assert!((residual - 0.08).abs() < ROUND_TRIP_TOL_M, "residual {residual} m");
                        }
                    }
                    Err(e) => panic!("{} from {seed:?} to {t:?}: {e}", solver.name()),
                }
            }
        }
    }
    // LM, specifically: the exact stationary point (stretched, target inward) is left
    let sol = LevenbergMarquardt::default()
        .solve(&leg, &targets[0], &[0.0, 0.0, 0.0])
        .unwrap();
    assert!(sol.residual < NUMERIC_TOL_M && sol.iterations > 0);
}

#[test]
fn numeric_solvers_agree_on_the_closed_form_and_generic_paths() {
    let closed = LegModel::seed_default();
    let generic = generic_seed_leg();
    assert!(generic.geometry().is_none());
    let t = Vector3::new(0.14, 0.08, -0.09);
    for solver in solvers() {
        let a = solver.solve(&closed, &t, &standing_seed()).unwrap();
        let mut seed4 = standing_seed().to_vec();
        seed4.truncate(3);
        let b = solver.solve(&generic, &t, &seed4).unwrap();
        for s in [&a, &b] {
            let p = fk::foot_position(&closed, &s.q).unwrap();
            assert!((p - t).norm() < NUMERIC_TOL_M, "{} residual", solver.name());
        }
        assert!(
            a.q.iter()
                .zip(&b.q)
                .all(|(x, y)| angle_diff(*x, *y).abs() < SOLVER_AGREEMENT_RAD),
            "{}",
            solver.name()
        );
    }
}

#[test]
fn unreachable_targets_are_not_converged_with_numbers() {
    let leg = LegModel::seed_default();
    let t = Vector3::new(0.35, 0.0, 0.0);
    for solver in solvers() {
        match solver.solve(&leg, &t, &standing_seed()) {
            Err(IkError::NotConverged {
                residual,
                iterations,
                tolerance,
                q,
            }) => {
                // the best the leg can do: stretched from the femur joint (L1, 0, r0) toward
                // the target, L2 + L3 = 0.23 m long; the distance from the target to the
                // reach shell, 0.0706659 m, is the exact minimum of the residual
                let best = (t.x - 0.05).hypot(t.z - 0.02) - 0.23;
                assert!(residual >= best - ROUND_TRIP_TOL_M, "{}: {residual}", solver.name());
                // the residual is that of the q returned
                let qv = Vector3::new(q[0], q[1], q[2]);
                let actual = (foot_std(&seed_geometry(), &qv) - t).norm();
                assert!(
                    (residual - actual).abs() < ROUND_TRIP_TOL_M,
                    "{}: {residual} vs FK {actual}",
                    solver.name()
                );
                if solver.name() != "newton" {
                    // the minimisers reach that minimum to their tolerance, stretched
                    // (q3 = 0) and pointing at the target (q1 = 0, q2 = atan2(z − r0, x − L1))
                    assert!(
                        residual - best < NUMERIC_TOL_M,
                        "{}: {residual} m, minimum {best} m",
                        solver.name()
                    );
                    assert!(
                        angle_diff(qv.x, 0.0).abs() < UNREACHABLE_ANGLE_TOL_RAD
                            && angle_diff(qv.z, 0.0).abs() < UNREACHABLE_ANGLE_TOL_RAD,
                        "{}: {q:?}",
                        solver.name()
                    );
                    let q2 = (t.z - 0.02).atan2(t.x - 0.05);
                    assert!(
                        angle_diff(qv.y, q2).abs() < UNREACHABLE_ANGLE_TOL_RAD,
                        "{}: {q:?}",
                        solver.name()
                    );
                }
                assert!(iterations > 0 && tolerance > 0.0 && q.len() == 3);
            }
            other => panic!("{}: expected NotConverged, got {other:?}", solver.name()),
        }
    }
    match Analytic.solve(&leg, &t, &standing_seed()) {
        Err(IkError::Unreachable {
            distance,
            max_reach,
            coxa,
            ..
        }) => {
            assert_eq!(coxa, Coxa::Front);
            // the front femur distance hypot(0.35 − L1, 0 − r0) and L2 + L3, by hand
            assert!((distance - 0.3f64.hypot(0.02)).abs() < ROUND_TRIP_TOL_M, "{distance}");
            assert!((max_reach - 0.23).abs() < ROUND_TRIP_TOL_M, "{max_reach}");
        }
        other => panic!("expected Unreachable, got {other:?}"),
    }
}

#[test]
fn numeric_solvers_stay_inside_joint_limits() {
    let mut spec = seed_spec(0.02, 0.05, 0.09, 0.14);
    let lim = |lo: f64, hi: f64| {
        Some(JointLimits {
            lower: lo.to_radians(),
            upper: hi.to_radians(),
        })
    };
    spec.frames[0].limits = lim(-60.0, 60.0);
    spec.frames[1].limits = lim(-45.0, 90.0);
    spec.frames[2].limits = lim(-160.0, 0.0);
    let leg = LegModel::new(spec).unwrap();
    let g = *leg.geometry().unwrap();
    let inside = Vector3::new(0.3, -0.2, -1.6);
    let t = g.foot_position(&inside);
    for solver in solvers() {
        let sol = solver.solve(&leg, &t, &standing_seed()).unwrap();
        assert!(sol.within_limits, "{}", solver.name());
        for j in 0..3 {
            assert!(leg.joint(j).limits.unwrap().contains(sol.q[j]));
        }
    }
    // a target only reachable with q1 outside ±60°: not converged, q inside the limits
    let t = g.foot_position(&Vector3::new(2.0, 0.3, -1.6));
    match LevenbergMarquardt::default().solve(&leg, &t, &standing_seed()) {
        Err(IkError::NotConverged { q, .. }) => assert!((0..3).all(|j| leg.joint(j).limits.unwrap().contains(q[j]))),
        other => panic!("{other:?}"),
    }
    // the closed form says which limit binds
    match Analytic.solve(&leg, &t, &standing_seed()) {
        Err(IkError::OutsideLimits { violation, .. }) => assert_eq!(violation.joint, 0),
        other => panic!("{other:?}"),
    }
}

#[test]
fn analytic_solver_picks_the_branch_nearest_the_seed() {
    let leg = LegModel::seed_default();
    let g = seed_geometry();
    let q = Vector3::new(0.4, -0.3, 1.2); // knee down on the front branch
    let t = g.foot_position(&q);
    let sol = Analytic.solve(&leg, &t, &[0.3, -0.2, 1.0]).unwrap();
    assert_eq!(sol.branch, Some(Branch::new(Coxa::Front, Knee::Down)));
    assert!(sol.q.iter().zip(q.iter()).all(|(a, b)| (a - b).abs() < ANGLE_TOL_RAD));
}

#[test]
fn bad_options_and_seeds_are_typed_errors() {
    let leg = LegModel::seed_default();
    let t = Vector3::new(0.15, 0.0, -0.1);
    let bad = GradientDescent {
        step_size: -1.0,
        ..Default::default()
    };
    assert!(matches!(
        bad.solve(&leg, &t, &standing_seed()),
        Err(IkError::InvalidOption { name: "step_size", .. })
    ));
    assert!(matches!(
        LevenbergMarquardt::default().solve(&leg, &t, &[0.0, 0.0]),
        Err(IkError::Seed(_))
    ));
    // LM's options, each refused by name with its value
    for (lm, field, value) in [
        (
            LevenbergMarquardt {
                tolerance: 0.0,
                ..Default::default()
            },
            "tolerance",
            0.0,
        ),
        (
            LevenbergMarquardt {
                tolerance: -1e-9,
                ..Default::default()
            },
            "tolerance",
            -1e-9,
        ),
        (
            LevenbergMarquardt {
                initial_damping: 0.0,
                ..Default::default()
            },
            "initial_damping",
            0.0,
        ),
        (
            LevenbergMarquardt {
                initial_damping: f64::INFINITY,
                ..Default::default()
            },
            "initial_damping",
            f64::INFINITY,
        ),
    ] {
        match lm.solve(&leg, &t, &standing_seed()) {
            Err(IkError::InvalidOption { name, value: v, .. }) => assert_eq!((name, v), (field, value)),
            other => panic!("{field} = {value}: {other:?}"),
        }
    }
    assert!(matches!(
        Newton::default().solve(&leg, &t, &[0.0, f64::NAN, 0.0]),
        Err(IkError::Seed(_))
    ));
    let four = four_joint_leg();
    assert!(matches!(
        analytic::solve_all_model(&four, &t, 0.0),
        Err(IkError::NoClosedForm { .. })
    ));
}

#[test]
fn gradient_descent_is_the_seed_algorithm() {
    // one step of the report's update, by hand: θ₁ = θ₀ − α Jᵀ(f(θ₀) − X)
    let leg = LegModel::seed_default();
    let g = seed_geometry();
    let theta0 = Vector3::from(standing_seed());
    let t = Vector3::new(0.15, 0.02, -0.1);
    let alpha = 3.0;
    let (f, j) = g.foot_and_jacobian(&theta0);
    let theta1 = theta0 - alpha * j.transpose() * (f - t);
    let one = GradientDescent {
        step_size: alpha,
        threshold: 1e-30,
        max_iterations: 1,
    };
    match one.solve(&leg, &t, theta0.as_slice()) {
        Err(IkError::NotConverged {
            q,
            iterations,
            residual,
            ..
        }) => {
            assert_eq!(iterations, 1);
            assert!((Vector3::from_column_slice(&q) - theta1).norm() < SAME_ARITHMETIC_TOL);
            assert!((residual - (g.foot_position(&theta1) - t).norm()).abs() < SAME_ARITHMETIC_TOL);
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn a_chain_with_a_prismatic_joint_is_solved_numerically() {
    let leg = LegModel::new(LegSpec {
        name: "telescope".into(),
        frames: vec![
            DhFrame {
                name: "yaw".into(),
                joint: JointKind::Revolute,
                r: 0.02,
                ..Default::default()
            },
            DhFrame {
                name: "pitch".into(),
                joint: JointKind::Revolute,
                d: 0.05,
                alpha: FRAC_PI_2,
                ..Default::default()
            },
            DhFrame {
                name: "slide".into(),
                joint: JointKind::Prismatic,
                alpha: FRAC_PI_2,
                r: 0.1,
                limits: Some(JointLimits {
                    lower: 0.0,
                    upper: 0.15,
                }),
                ..Default::default()
            },
            DhFrame {
                name: "foot".into(),
                ..Default::default()
            },
        ],
        ..Default::default()
    })
    .unwrap();
    let q = [0.4, -0.5, 0.08];
    let t = fk::foot_position(&leg, &q).unwrap();
    let sol = LevenbergMarquardt::default()
        .solve(&leg, &t, &[0.0, 0.0, 0.02])
        .unwrap();
    assert!((fk::foot_position(&leg, &sol.q).unwrap() - t).norm() < NUMERIC_TOL_M);
    assert!((0.0..=0.15).contains(&sol.q[2]));
}

/// A stopped run's residual against the seed's, m: the iterates include the seed (the
/// default leg has no limits to project it into), so the best one's residual is never
/// larger; the library's and std's FK of one q agree to ~1e-16 m; 1e-12 m.
const BEST_ITERATE_TOL_M: f64 = 1e-12;

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    /// Newton (undamped, it overshoots) and gradient descent with a step size beyond its
    /// stability bound 2/σ²_max (it diverges), stopped early: the configuration they
    /// report is the best they visited — its std-FK residual is the reported one and
    /// no larger than the seed's.
    #[test]
    fn a_stopped_solver_reports_its_best_iterate(
        q in prop::array::uniform3(-3.0f64..3.0),
        seed in prop::array::uniform3(-3.0f64..3.0),
        iterations in 1usize..6,
    ) {
        let leg = LegModel::seed_default();
        let g = seed_geometry();
        let t = foot_std(&g, &Vector3::from(q));
        let seed_residual = (foot_std(&g, &Vector3::from(seed)) - t).norm();
        let newton = Newton { max_iterations: iterations, ..Newton::default() };
        // σ²_max ≤ 0.16 m² on this leg: α = 40 rad²/m² is far beyond 2/σ²_max = 12.5
        let gradient = GradientDescent { step_size: 40.0, max_iterations: 10 * iterations, ..GradientDescent::default() };
        for solver in [&newton as &dyn IkSolver, &gradient] {
            if let Err(IkError::NotConverged { residual, q, .. }) = solver.solve(&leg, &t, &seed) {
                let actual = (foot_std(&g, &Vector3::new(q[0], q[1], q[2])) - t).norm();
                prop_assert!((residual - actual).abs() < BEST_ITERATE_TOL_M,
                    "{}: residual {} m, FK of q {} m", solver.name(), residual, actual);
                prop_assert!(residual <= seed_residual + BEST_ITERATE_TOL_M,
                    "{}: residual {} m, the seed's {} m", solver.name(), residual, seed_residual);
            }
        }
    }
}

#[test]
fn a_solution_set_is_never_empty_and_counts_its_branches() {
    // a reachable target off the coxa axis: the front coxa's two knee branches at least
    // (the back coxa's too when the target is within reach from behind), each once
    let g = seed_geometry();
    let t = foot_std(&g, &Vector3::new(0.4, 0.3, -1.2));
    let set = analytic::solve_all(&g, &[None; 3], &t, 0.0).unwrap();
    assert!(!set.is_empty());
    assert!(set.len() >= 2 && set.len() == set.as_slice().len(), "{}", set.len());
    let branches: std::collections::HashSet<_> = set.as_slice().iter().map(|s| s.branch).collect();
    assert_eq!(branches.len(), set.len(), "a branch listed twice");
}

#[test]
fn analytic_angles_are_wrapped_into_minus_pi_pi_and_limit_sides_have_names() {
    // BranchSolution::q's documented range without limits, over configurations whose
    // coxa angle covers both signs (so both coxa branches' a1 ± π are exercised)
    let g = seed_geometry();
    let mut n = 0;
    for i in 0..64 {
        let q1 = -3.0 + 6.0 * i as f64 / 63.0;
        let t = foot_std(&g, &Vector3::new(q1, 0.3, -1.2));
        let set = analytic::solve_all(&g, &[None; 3], &t, 0.0).unwrap();
        for s in set.as_slice() {
            for v in s.q.iter() {
                assert!(*v > -PI && *v <= PI, "q = {:?} from q1 = {q1}", s.q);
            }
            n += 1;
        }
    }
    assert!(n >= 128, "{n} solutions");
    assert_eq!(LimitSide::Lower.as_str(), "lower");
    assert_eq!(LimitSide::Upper.as_str(), "upper");
}

/// LM's first steps against its documented schedule (module docs of `ik::lm`): λ₀ =
/// μ₀‖J‖²_F/3, δ = Jᵀ(JJᵀ + λI)⁻¹e, a step capped at 1 rad in its largest joint, and after
/// an accepted step λ ← λ·max(1/3, 1 − (2ϱ − 1)³) with ϱ = ½(‖e‖² − ‖e_new‖²) / (½δᵀ(λδ +
/// Jᵀe)). J here by central differences of std FK (h = 1e-6 rad: error ~1e-12 m/rad), so
/// the configurations agree to 1e-8 rad; the schedule's mutations move them by far more.
const LM_SCHEDULE_TOL_RAD: f64 = 1e-8;

/// One documented LM step from `q` toward `t` with damping `lambda`: (q_new, δ, gain ϱ).
fn lm_step_by_hand(
    g: &LegGeometry,
    q: &Vector3<f64>,
    t: &Vector3<f64>,
    lambda: f64,
) -> Option<(Vector3<f64>, f64, bool)> {
    let h = 1e-6;
    let mut j = nalgebra::Matrix3::zeros();
    for c in 0..3 {
        let mut dq = Vector3::zeros();
        dq[c] = h;
        j.set_column(c, &((foot_std(g, &(q + dq)) - foot_std(g, &(q - dq))) / (2.0 * h)));
    }
    let e = t - foot_std(g, q);
    let a = j * j.transpose() + nalgebra::Matrix3::identity() * lambda;
    let mut delta = j.transpose() * a.lu().solve(&e).unwrap();
    let biggest = delta.amax();
    let capped = biggest > 1.0;
    if capped {
        delta *= 1.0 / biggest;
    }
    let q_new = q + delta;
    let cost_new = (t - foot_std(g, &q_new)).norm_squared();
    let predicted = 0.5 * delta.dot(&(delta * lambda + j.transpose() * e));
    let gain = 0.5 * (e.norm_squared() - cost_new) / predicted;
    // a rejected step is another branch of the schedule: the caller skips the case
    (cost_new < e.norm_squared()).then_some((q_new, gain, capped))
}

fn lm_after(iterations: usize, seed: [f64; 3], t: &Vector3<f64>) -> Vector3<f64> {
    let lm = LevenbergMarquardt {
        max_iterations: iterations,
        ..LevenbergMarquardt::default()
    };
    match lm.solve(&LegModel::seed_default(), t, &seed) {
        Err(IkError::NotConverged { q, .. }) => Vector3::new(q[0], q[1], q[2]),
        other => panic!("expected a stopped run, got {other:?}"),
    }
}

#[test]
fn lm_takes_its_documented_first_steps() {
    let g = seed_geometry();
    let mu0 = LevenbergMarquardt::default().initial_damping;
    let jnorm2 = |q: &Vector3<f64>| {
        let h = 1e-6;
        (0..3)
            .map(|c| {
                let mut dq = Vector3::zeros();
                dq[c] = h;
                ((foot_std(&g, &(q + dq)) - foot_std(&g, &(q - dq))) / (2.0 * h)).norm_squared()
            })
            .sum::<f64>()
    };
    // targets near and far from the standing seed: some steps within the 1 rad cap, some capped
    let seed = standing_seed();
    let s = Vector3::from(seed);
    let (mut plain, mut capped_seen) = (0, 0);
    for q in [
        [0.6, 0.3, -1.7],
        [0.3, 0.5, -1.5],
        [-1.5, -0.6, -0.8],
        [1.5, 0.8, -0.6],
        [2.5, 0.2, -1.0],
        [-2.5, -0.2, -2.0],
        [0.0, -1.0, -0.5],
        [1.0, 1.2, -2.4],
    ] {
        let t = foot_std(&g, &Vector3::from(q));
        let lambda0 = mu0 * jnorm2(&s) / 3.0;
        let Some((q1, gain, capped)) = lm_step_by_hand(&g, &s, &t, lambda0) else {
            continue;
        };
        let got1 = lm_after(1, seed, &t);
        assert!(
            (got1 - q1).amax() < LM_SCHEDULE_TOL_RAD,
            "step 1 to {t}: {got1} vs {q1}"
        );
        // the second step with Nielsen's update of λ
        let r = 2.0 * gain - 1.0;
        let lambda1 = lambda0 * (1.0 - r * r * r).max(1.0 / 3.0);
        let Some((q2, _, _)) = lm_step_by_hand(&g, &q1, &t, lambda1) else {
            continue;
        };
        let got2 = lm_after(2, seed, &t);
        assert!(
            (got2 - q2).amax() < LM_SCHEDULE_TOL_RAD,
            "step 2 to {t}: {got2} vs {q2}"
        );
        if capped {
            capped_seen += 1
        } else {
            plain += 1
        }
    }
    assert!(
        plain >= 2 && capped_seen >= 1,
        "cases: {plain} within the cap, {capped_seen} capped"
    );
}

/// Squared Frobenius norm of J at `q` by central differences of std FK, m²/rad².
fn jacobian_norm2_std(g: &LegGeometry, q: &Vector3<f64>) -> f64 {
    let h = 1e-6;
    (0..3)
        .map(|c| {
            let mut dq = Vector3::zeros();
            dq[c] = h;
            ((foot_std(g, &(q + dq)) - foot_std(g, &(q - dq))) / (2.0 * h)).norm_squared()
        })
        .sum()
}

/// LM with its options after at most `iterations` iterations from `seed`: the
/// configuration it stopped at and the iterations it reports.
fn lm_stopped(lm: &LevenbergMarquardt, seed: [f64; 3], t: &Vector3<f64>) -> (Vector3<f64>, usize) {
    match lm.solve(&LegModel::seed_default(), t, &seed) {
        Err(IkError::NotConverged { q, iterations, .. }) => (Vector3::new(q[0], q[1], q[2]), iterations),
        other => panic!("expected a stopped run, got {other:?}"),
    }
}

/// A seed that already meets the tolerance is the first start (the seed itself, not a
/// turned copy) and is returned as it is, after no iteration.
#[test]
fn lm_returns_a_seed_that_already_solves_unchanged() {
    let g = seed_geometry();
    let leg = LegModel::seed_default();
    for seed in [standing_seed(), [0.6, 0.3, -1.7], [-1.0, -0.5, 1.2], [2.5, 0.9, -0.4]] {
        let t = foot_std(&g, &Vector3::from(seed));
        let sol = LevenbergMarquardt::default().solve(&leg, &t, &seed).unwrap();
        assert_eq!(sol.iterations, 0, "seed {seed:?}");
        assert_eq!(sol.q, seed.to_vec(), "seed {seed:?}");
    }
}

/// An initial damping so small that λ₀ = μ₀‖J‖²_F/3 underflows to zero still damps a
/// singular JJᵀ (λ is floored at 1e-16‖J‖²_F, module `ik::lm`): from the stretched,
/// singular q = 0, LM with μ₀ = 5e-324 (the smallest positive f64) reaches reachable
/// targets as the default μ₀ does, instead of never moving.
#[test]
fn lm_with_an_underflowing_initial_damping_still_moves_off_a_singular_seed() {
    let g = seed_geometry();
    let leg = LegModel::seed_default();
    let lm = LevenbergMarquardt {
        initial_damping: 5e-324,
        max_iterations: 1000,
        ..Default::default()
    };
    for q in [[0.5, 0.3, -1.2], [-0.7, -0.2, 1.4], [1.2, 0.6, -0.8]] {
        let t = foot_std(&g, &Vector3::from(q));
        let sol = lm
            .solve(&leg, &t, &[0.0; 3])
            .unwrap_or_else(|e| panic!("target from {q:?}: {e:?}"));
        let reached = foot_std(&g, &Vector3::new(sol.q[0], sol.q[1], sol.q[2]));
        assert!(
            (reached - t).norm() < lm.tolerance,
            "target from {q:?}: {}",
            (reached - t).norm()
        );
    }
}

/// λ beyond 1e10·‖J‖²_F marks a start as stalled (module docs of `ik::lm`). With μ₀ =
/// 1e12 the first step's damping, λ₀ = μ₀‖J‖²_F/3, leaves that bound exceeded even after
/// an accepted step's largest cut (λ/3): every one of the four starts stops after its
/// first step, so the solve ends after exactly four iterations, not converged.
#[test]
fn lm_gives_up_each_start_whose_damping_exceeds_the_stall_bound() {
    const LAMBDA_STALL_REL: f64 = 1e10; // the documented bound, in units of ‖J‖²_F
    let g = seed_geometry();
    let lm = LevenbergMarquardt {
        initial_damping: 1e12,
        ..LevenbergMarquardt::default()
    };
    assert!(
        lm.initial_damping / 9.0 > LAMBDA_STALL_REL,
        "the case needs λ₀/3 above the bound"
    );
    // the bound is relative: on this leg ‖J‖²_F is well below 1 m², so a bound of
    // 1e10 / ‖J‖²_F (or 1e10 m² outright) would not be reached after one step
    let s = Vector3::from(standing_seed());
    assert!(
        jacobian_norm2_std(&g, &s) < 0.3,
        "‖J‖²_F = {}",
        jacobian_norm2_std(&g, &s)
    );
    for q in [[0.6, 0.3, -1.7], [-1.5, -0.6, -0.8], [1.0, 1.2, -2.4]] {
        let t = foot_std(&g, &Vector3::from(q));
        let (_, iterations) = lm_stopped(&lm, standing_seed(), &t);
        assert_eq!(iterations, 4, "target {t}");
    }
}

/// A rejected step leaves q and grows λ by ν, with ν = 2, 4, 8, … doubled on each
/// rejection in a row (module docs of `ik::lm`). From a seed with the knee nearly folded
/// and a small μ₀ the first steps are near Gauss–Newton steps, capped at 1 rad, that
/// overshoot and are rejected; the first accepted step, after n ≥ 3 rejections, has
/// λ = λ₀·2·4·⋯·2ⁿ, which the hand-made schedule reproduces (another growth, e.g. 2, 4,
/// 6, …, gives another step). Fewer than 8 rejections keep the stall window (8
/// iterations) out of the way.
#[test]
fn lm_grows_damping_by_doubling_factors_on_rejected_steps() {
    let g = seed_geometry();
    let mut checked = 0;
    for seed in [[0.0, 0.0, 3.1], [0.4, 0.3, -3.05], [-0.3, 0.6, 3.0]] {
        let s = Vector3::from(seed);
        for q in [
            [0.0, -1.0, -0.5],
            [1.0, 1.2, -2.4],
            [0.3, 0.2, -1.0],
            [0.3, -0.5, 0.5],
            [-1.5, -0.6, -0.8],
            [2.5, 0.2, -1.0],
        ] {
            for mu0 in [1e-6, 1e-3] {
                let lm = LevenbergMarquardt {
                    initial_damping: mu0,
                    ..LevenbergMarquardt::default()
                };
                let t = foot_std(&g, &Vector3::from(q));
                let (mut lambda, mut nu) = (mu0 * jacobian_norm2_std(&g, &s) / 3.0, 2.0);
                let mut rejections = 0;
                let accepted = loop {
                    if let Some((q1, _, _)) = lm_step_by_hand(&g, &s, &t, lambda) {
                        break Some(q1);
                    }
                    rejections += 1;
                    if rejections >= 8 {
                        break None;
                    }
                    lambda *= nu;
                    nu *= 2.0;
                };
                let Some(q1) = accepted else { continue };
                if rejections < 3 {
                    continue;
                }
                // the rejected iterations leave the seed where it is
                let stop = |n| LevenbergMarquardt {
                    max_iterations: n,
                    ..lm
                };
                let (before, _) = lm_stopped(&stop(rejections), seed, &t);
                assert_eq!(before, s, "target {t}: moved during the rejected steps");
                let (got, _) = lm_stopped(&stop(rejections + 1), seed, &t);
                // the returned angles are wrapped into (−π, π]
                let off = (0..3).map(|j| angle_diff(got[j], q1[j]).abs()).fold(0.0, f64::max);
                assert!(
                    off < LM_SCHEDULE_TOL_RAD,
                    "seed {seed:?}, target {t}, μ₀ {mu0}, {rejections} rejections: {got} vs {q1}"
                );
                checked += 1;
            }
        }
    }
    assert!(checked >= 3, "{checked} cases with 3 to 7 rejected steps");
}

/// The stretched leg (q = 0) with the target straight inward is a stationary point that
/// is not a solution (Jᵀe = 0, e ≠ 0): LM's first iteration is the documented kick of
/// 0.1 rad per joint, alternating in sign (+, −, +), and what a run stopped there
/// reports is the kicked configuration with its own residual ‖FK(q) − X‖ by std FK. The
/// full solve then converges.
#[test]
fn lm_kicks_the_stretched_leg_off_an_inward_target() {
    let g = seed_geometry();
    let leg = LegModel::seed_default();
    let seed = [0.0, 0.0, 0.0];
    let stretched = foot_std(&g, &Vector3::from(seed));
    let femur_joint = Vector3::new(g.l1, 0.0, g.r0);
    let t = femur_joint + 0.6 * (stretched - femur_joint); // on the leg's line, inward
    let one = LevenbergMarquardt {
        max_iterations: 1,
        ..LevenbergMarquardt::default()
    };
    match one.solve(&leg, &t, &seed) {
        Err(IkError::NotConverged {
            q,
            residual,
            iterations,
            ..
        }) => {
            assert_eq!(iterations, 1);
            assert_eq!(q, vec![0.1, -0.1, 0.1]);
            let expected = (foot_std(&g, &Vector3::new(0.1, -0.1, 0.1)) - t).norm();
            assert!(
                (residual - expected).abs() < ROUND_TRIP_TOL_M,
                "{residual} vs {expected}"
            );
        }
        other => panic!("expected a stopped run, got {other:?}"),
    }
    let sol = LevenbergMarquardt::default().solve(&leg, &t, &seed).unwrap();
    assert!((foot_std(&g, &Vector3::new(sol.q[0], sol.q[1], sol.q[2])) - t).norm() < NUMERIC_TOL_M);
}

/// The solvers' stable names, as the trait documents them (the command's `--solver`).
#[test]
fn solvers_have_their_documented_names() {
    assert_eq!(Analytic.name(), "analytic");
    assert_eq!(GradientDescent::default().name(), "gradient");
    assert_eq!(Newton::default().name(), "newton");
    assert_eq!(LevenbergMarquardt::default().name(), "lm");
}
