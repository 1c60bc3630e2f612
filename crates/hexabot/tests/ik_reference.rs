//! The IK reference of a foot path (`hexabot::ik::reference`), against independent
//! sources: forward kinematics of the reference (FK∘IK round trip), central finite
//! differences of the sampled q_ref and q̇_ref, the reach shell computed by hand from the
//! link lengths, and central differences of the command's own velocity.

use hexabot::control::command::{Command, Plane, TimeScaling, VelocityProfile};
use hexabot::ik::reference::{
    ik_reference, jacobian_rate_times_rate, IkReference, IkReferenceError, IkReferenceSettings, PathProblem,
};
use hexabot::ik::{Branch, Coxa, IkError, Knee};
use hexabot::kinematics::singularity::Locus;
use hexabot::{LegGeometry, LegModel};
use nalgebra::Vector3;
use proptest::prelude::*;

/// The seed's threshold, 1e5 mm³ in m³.
const SEED_THRESHOLD: f64 = 1e5 * 1e-9;

/// FK of the reference against the path, m: the closed-form IK lands on the target to
/// rounding (a few 1e-16 m on 0.2 m lengths); 1e-12 m leaves room for the arctangents'
/// few ulp and is far below anything physical (1 nm = 1e-9 m).
const ROUND_TRIP_TOL_M: f64 = 1e-12;

/// The reference's first sample against its start when the path starts at the foot, rad:
/// the closed-form IK of FK(q0) returns q0 to a few ulp of the arctangents; 1e-9 rad.
const START_OFFSET_TOL_RAD: f64 = 1e-9;
/// Quintic time scaling ends at rest: q̇ and q̈ there are J⁻¹ times a velocity and an
/// acceleration that are exactly zero up to the rounding of s'(1), s''(1) (a few ulp of
/// the polynomial's coefficients 30 and 60): ~1e-14 rad/s, ~1e-13 rad/s².
const REST_RATE_TOL: f64 = 1e-12;
const REST_ACCEL_TOL: f64 = 1e-9;
/// The same quantity computed twice from the same inputs in the same order, m or s.
const SAME_ARITHMETIC_TOL: f64 = 1e-15;
/// Lengths and times of a few products, m or s: 1e-12.
const ROUNDING_TOL: f64 = 1e-12;
/// Step of the finite-difference checks, s. Central differences err by h²/6 · q''' with
/// |q'''| ≲ 50 rad/s³ on these paths: ~1e-7 rad/s at h = 1e-4 s.
const FD_STEP_S: f64 = 1e-4;
/// q̇_ref against (q(t+h) − q(t−h)) / 2h, rad/s: 10× the truncation estimate above
/// (rounding adds ~ε·|q|/h ≈ 3e-12).
const QD_FD_TOL: f64 = 1e-6;
/// q̈_ref against (q̇(t+h) − q̇(t−h)) / 2h, rad/s²: h²/6 · q'''' with |q''''| ≲ 1e3 rad/s⁴.
const QDD_FD_TOL: f64 = 1e-5;
/// The rounding part of a central difference at FD_STEP_S, rad/s or rad/s²: ε·|q| / h and
/// ε·|q̇| / h with |q| ≤ π and |q̇| ≲ 50 rad/s: ≲ 1e-10.
const FD_ROUNDING: f64 = 1e-9;

fn leg() -> LegModel {
    LegModel::seed_default()
}

fn geometry() -> LegGeometry {
    *leg().geometry().unwrap()
}

/// The seed's start configuration q0 = (30°, 20°, −110°).
fn q0() -> Vector3<f64> {
    Vector3::new(30f64.to_radians(), 20f64.to_radians(), -110f64.to_radians())
}

/// The embedded ellipse-step: radii 40 mm (x) and 20 mm (z), period 2 s, starting at the foot.
fn ellipse_step(start: &Vector3<f64>) -> Command {
    Command::Ellipse {
        centre: start - Vector3::new(0.04, 0.0, 0.0),
        radii: [0.04, 0.02],
        plane: Plane::Xz,
        period: 2.0,
    }
}

fn settings(dt: f64, duration: f64, det_threshold: f64) -> IkReferenceSettings {
    IkReferenceSettings {
        dt,
        samples: (duration / dt).round() as usize + 1,
        det_threshold,
    }
}

/// ‖FK(q_ref(t_k)) − x_d(t_k)‖ for every sample, m, and the largest.
fn max_round_trip(g: &LegGeometry, command: &Command, q0: &Vector3<f64>, r: &IkReference, dt: f64) -> f64 {
    let start = g.foot_position(q0);
    r.targets
        .iter()
        .enumerate()
        .map(|(k, s)| (g.foot_position(&s.q) - command.target(&start, k as f64 * dt).position).norm())
        .fold(0.0, f64::max)
}

/// Every sample on one side of both singular loci (sin a3 and ρ keep their signs), and
/// the branch labels those of `Branch::of` at the listed changes.
fn one_family(g: &LegGeometry, r: &IkReference) -> bool {
    let s3 = |q: &Vector3<f64>| (q.z + g.offsets[2]).sin().signum();
    let rho = |q: &Vector3<f64>| g.rho(q).signum();
    let first = &r.targets[0].q;
    let mut label = Branch::of(g, first);
    let mut changes = Vec::new();
    for (k, s) in r.targets.iter().enumerate() {
        let b = Branch::of(g, &s.q);
        if b != label {
            changes.push(k);
            label = b;
        }
    }
    r.targets
        .iter()
        .all(|s| s3(&s.q) == s3(first) && rho(&s.q) == rho(first))
        && Branch::of(g, first) == r.branch
        && changes.len() == r.branch_changes.len()
}

/// Largest central-difference mismatch of q̇ (from q) and q̈ (from q̇), skipping the ends.
fn fd_mismatch(r: &IkReference, h: f64) -> (f64, f64) {
    let (mut qd, mut qdd) = (0.0f64, 0.0f64);
    for k in 1..r.targets.len() - 1 {
        let (a, b, c) = (&r.targets[k - 1], &r.targets[k], &r.targets[k + 1]);
        qd = qd.max(((c.q - a.q) / (2.0 * h) - b.qd).amax());
        qdd = qdd.max(((c.qd - a.qd) / (2.0 * h) - b.qdd).amax());
    }
    (qd, qdd)
}

/// The largest |q'''| and |q''''| along a reference sampled every `h`, estimated from q̈:
/// (q̈(t+h) − q̈(t−h)) / 2h and (q̈(t+h) − 2q̈(t) + q̈(t−h)) / h².
fn higher_derivatives(r: &IkReference, h: f64) -> (f64, f64) {
    let (mut q3, mut q4) = (0.0f64, 0.0f64);
    for k in 1..r.targets.len() - 1 {
        let (a, b, c) = (&r.targets[k - 1].qdd, &r.targets[k].qdd, &r.targets[k + 1].qdd);
        q3 = q3.max(((c - a) / (2.0 * h)).amax());
        q4 = q4.max(((c - b * 2.0 + a) / (h * h)).amax());
    }
    (q3, q4)
}

#[test]
fn ellipse_step_round_trip_fk_of_reference_is_the_path() {
    let (leg, g, q0) = (leg(), geometry(), q0());
    let cmd = ellipse_step(&g.foot_position(&q0));
    let r = ik_reference(&leg, &cmd, &q0, &settings(1e-3, 4.0, SEED_THRESHOLD)).unwrap();
    assert_eq!(r.targets.len(), 4001);
    assert!(max_round_trip(&g, &cmd, &q0, &r, 1e-3) < ROUND_TRIP_TOL_M);
    // the ellipse starts at the foot: the reference starts at q0, on q0's branch
    assert!(r.start_offset < START_OFFSET_TOL_RAD);
    assert_eq!(r.branch, Branch::of(&g, &q0));
    assert!(one_family(&g, &r));
    assert!(r.min_abs_det >= SEED_THRESHOLD);
}

#[test]
fn ellipse_step_rates_match_central_differences() {
    let (leg, g, q0) = (leg(), geometry(), q0());
    let cmd = ellipse_step(&g.foot_position(&q0));
    let r = ik_reference(&leg, &cmd, &q0, &settings(FD_STEP_S, 2.0, SEED_THRESHOLD)).unwrap();
    let (qd, qdd) = fd_mismatch(&r, FD_STEP_S);
    assert!(qd < QD_FD_TOL, "q̇ vs FD: {qd:e} rad/s");
    assert!(qdd < QDD_FD_TOL, "q̈ vs FD: {qdd:e} rad/s²");
}

#[test]
fn quintic_line_rates_match_central_differences_and_end_at_rest() {
    let (leg, g, q0) = (leg(), geometry(), q0());
    let start = g.foot_position(&q0);
    let cmd = Command::Line {
        to: start + Vector3::new(-0.05, 0.03, 0.02),
        duration: 1.0,
        scaling: TimeScaling::Quintic,
    };
    let r = ik_reference(&leg, &cmd, &q0, &settings(FD_STEP_S, 1.0, SEED_THRESHOLD)).unwrap();
    assert!(max_round_trip(&g, &cmd, &q0, &r, FD_STEP_S) < ROUND_TRIP_TOL_M);
    let (qd, qdd) = fd_mismatch(&r, FD_STEP_S);
    assert!(qd < QD_FD_TOL, "q̇ vs FD: {qd:e} rad/s");
    assert!(qdd < QDD_FD_TOL, "q̈ vs FD: {qdd:e} rad/s²");
    // quintic scaling: zero velocity and acceleration at both ends
    for s in [&r.targets[0], r.targets.last().unwrap()] {
        assert!(s.qd.amax() < REST_RATE_TOL && s.qdd.amax() < REST_ACCEL_TOL);
    }
}

#[test]
fn jacobian_rate_matches_central_differences_of_the_jacobian() {
    // J̇ q̇ = d/ds J(q + s q̇) q̇ at s = 0
    const H: f64 = 1e-6; // rad; error h² · |∂³x| ~ 1e-13 m/s² plus rounding ε/h ~ 1e-10
    const TOL: f64 = 1e-8; // m/s²
    let g = geometry();
    for (q, qd) in [
        (Vector3::new(0.3, 0.4, -1.2), Vector3::new(1.0, -0.5, 0.8)),
        (Vector3::new(-2.0, 1.1, 0.7), Vector3::new(-3.0, 2.0, -1.5)),
        (Vector3::new(3.0, -0.2, -2.9), Vector3::new(0.2, 4.0, 0.1)),
    ] {
        let fd = (g.position_jacobian(&(q + qd * H)) - g.position_jacobian(&(q - qd * H))) * qd / (2.0 * H);
        assert!((jacobian_rate_times_rate(&g, &q, &qd) - fd).norm() < TOL);
    }
}

#[test]
fn command_acceleration_matches_central_differences_of_its_velocity() {
    const H: f64 = 1e-5; // s
    const TOL: f64 = 1e-6; // m/s²: h²/6 · |x⁗| ≲ 1e-9 plus rounding ε·|v|/h ~ 1e-11
    let start = Vector3::new(0.1, 0.05, -0.08);
    let commands = [
        Command::Velocity([
            VelocityProfile::Sine {
                amplitude: 0.07,
                omega: 1.5,
                phase: 0.3,
            },
            VelocityProfile::Constant { velocity: 0.01 },
            VelocityProfile::Zero,
        ]),
        Command::Line {
            to: Vector3::new(0.2, 0.0, 0.0),
            duration: 2.0,
            scaling: TimeScaling::Cubic,
        },
        Command::Line {
            to: Vector3::new(0.2, 0.0, 0.0),
            duration: 2.0,
            scaling: TimeScaling::Quintic,
        },
        ellipse_step(&start),
    ];
    for cmd in &commands {
        for t in [0.1, 0.7, 1.3, 1.9] {
            let fd = (cmd.target(&start, t + H).velocity - cmd.target(&start, t - H).velocity) / (2.0 * H);
            assert!(
                (cmd.acceleration(&start, t) - fd).norm() < TOL,
                "{} at t = {t}",
                cmd.kind()
            );
        }
    }
}

/// The time at which the line from `start` to `to` (linear scaling over `duration`)
/// leaves the reach shell D = L2 + L3, by bisection on the hand-written reach condition
/// (distance from the femur joint, conventions.md "Inverse kinematics").
fn shell_crossing(g: &LegGeometry, start: &Vector3<f64>, to: &Vector3<f64>, duration: f64) -> f64 {
    let d = |t: f64| {
        let p = start + (to - start) * (t / duration);
        let u = p.x.hypot(p.y) - g.l1;
        u.hypot(p.z - g.r0) - (g.l2 + g.l3)
    };
    let (mut lo, mut hi) = (0.0, duration);
    assert!(d(lo) < 0.0 && d(hi) > 0.0);
    for _ in 0..100 {
        let mid = 0.5 * (lo + hi);
        if d(mid) > 0.0 {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    hi
}

#[test]
fn out_of_reach_line_fails_at_the_shell_crossing_with_time_and_target() {
    let (leg, g, q0) = (leg(), geometry(), q0());
    let start = g.foot_position(&q0);
    let to = Vector3::new(0.35, 0.15, 0.0); // beyond L1 + L2 + L3 = 0.28 m
    let cmd = Command::Line {
        to,
        duration: 2.0,
        scaling: TimeScaling::Linear,
    };
    let dt = 1e-3;
    let t_star = shell_crossing(&g, &start, &to, 2.0);
    // threshold 0: only an unreachable target (or an exactly singular J) stops it, at the
    // first sample past the shell
    let err = ik_reference(&leg, &cmd, &q0, &settings(dt, 2.0, 0.0)).unwrap_err();
    let IkReferenceError::AtTime { t, target, reason } = &err else {
        panic!("expected AtTime, got {err}")
    };
    assert!(
        *t >= t_star - ROUNDING_TOL && *t < t_star + dt + ROUNDING_TOL,
        "t = {t}, crossing {t_star}"
    );
    assert!((target - cmd.target(&start, *t).position).norm() < SAME_ARITHMETIC_TOL);
    assert!(
        matches!(reason, PathProblem::Ik(IkError::Unreachable { max_reach, .. }) if (*max_reach - 0.23).abs() < ROUNDING_TOL),
        "{reason}"
    );
    let msg = err.to_string();
    assert!(
        msg.contains(&format!("t = {t} s")) && msg.contains("out of reach"),
        "{msg}"
    );
    // a threshold 5× the seed's: the stretched knee is near-singular a few samples before
    // the shell (at the seed's own 1e5 mm³ the band is thinner than one sample here)
    let err = ik_reference(&leg, &cmd, &q0, &settings(dt, 2.0, 5.0 * SEED_THRESHOLD)).unwrap_err();
    let IkReferenceError::AtTime { t, reason, .. } = err else {
        panic!("expected AtTime")
    };
    assert!(t < t_star && t > 0.0, "t = {t}, crossing {t_star}");
    assert!(matches!(
        reason,
        PathProblem::NearSingular {
            locus: Locus::KneeStraightOrFolded,
            ..
        }
    ));
}

#[test]
fn line_through_the_coxa_axis_fails_near_that_locus() {
    let (leg, g, q0) = (leg(), geometry(), q0());
    let cmd = Command::Line {
        to: Vector3::new(-0.02, -0.01, -0.1), // passes x = y = 0 at z ≈ −0.1 m (reachable there)
        duration: 2.0,
        scaling: TimeScaling::Linear,
    };
    let err = ik_reference(&leg, &cmd, &q0, &settings(1e-3, 2.0, SEED_THRESHOLD)).unwrap_err();
    let IkReferenceError::AtTime { t, target, reason } = err else {
        panic!("expected AtTime")
    };
    assert!(t > 0.0 && t < 2.0);
    // It stops at the first sample whose |det J| = L2 L3 |sin q3| |rho| falls below the
    // threshold, by hand: |rho| = hypot(x, y) here, q3 by the law of cosines from the
    // foot's distance to the femur joint. That puts the foot within
    // 1e5 mm³ / (L2 L3 |sin q3|) of the axis (7.9 mm / |sin q3|: 9 mm here), and the
    // sample before still outside the threshold.
    let start = g.foot_position(&q0);
    let abs_det_by_hand = |p: &Vector3<f64>| {
        let rho = p.x.hypot(p.y);
        let d2 = (rho - g.l1).powi(2) + (p.z - g.r0).powi(2);
        let c3 = (d2 - g.l2 * g.l2 - g.l3 * g.l3) / (2.0 * g.l2 * g.l3);
        (g.l2 * g.l3 * (1.0 - c3 * c3).max(0.0).sqrt() * rho, rho)
    };
    let (det_at, rho_at) = abs_det_by_hand(&target);
    assert!(
        det_at < SEED_THRESHOLD,
        "|det J| at the stop {det_at} m³, {rho_at} m from the axis"
    );
    let (det_before, _) = abs_det_by_hand(&cmd.target(&start, t - 1e-3).position);
    assert!(
        det_before >= SEED_THRESHOLD,
        "|det J| one sample before {det_before} m³"
    );
    assert!(
        matches!(
            reason,
            PathProblem::NearSingular {
                locus: Locus::FootOnCoxaAxis,
                ..
            }
        ),
        "{reason}"
    );
}

#[test]
fn velocity_command_is_not_a_foot_path() {
    let cmd = Command::Velocity([VelocityProfile::Zero; 3]);
    let err = ik_reference(&leg(), &cmd, &q0(), &settings(1e-3, 1.0, 0.0)).unwrap_err();
    assert_eq!(err, IkReferenceError::NotAFootPath { kind: "velocity" });
}

#[test]
fn bad_settings_are_refused_by_field_and_value() {
    let (leg, q0) = (leg(), q0());
    let cmd = ellipse_step(&geometry().foot_position(&q0));
    let with = |dt, samples, det_threshold| IkReferenceSettings {
        dt,
        samples,
        det_threshold,
    };
    for (s, start, field, value) in [
        (with(0.0, 10, 0.0), q0, "dt", 0.0),
        (with(f64::NAN, 10, 0.0), q0, "dt", f64::NAN),
        (with(1e-3, 0, 0.0), q0, "samples", 0.0),
        (with(1e-3, 10, -1.0), q0, "det_threshold", -1.0),
        (
            with(1e-3, 10, 0.0),
            Vector3::new(0.0, f64::INFINITY, 0.0),
            "q0[2]",
            f64::INFINITY,
        ),
    ] {
        match ik_reference(&leg, &cmd, &start, &s) {
            Err(IkReferenceError::Setting { field: f, value: v, .. }) => {
                assert_eq!(f, field);
                assert!(
                    v == value || (v.is_nan() && value.is_nan()),
                    "{field} = {v}, given {value}"
                );
            }
            other => panic!("{field}: expected Setting, got {other:?}"),
        }
    }
}

#[test]
fn knee_down_start_stays_on_knee_down() {
    let (leg, g) = (leg(), geometry());
    // the same foot as q0 on the other knee branch
    let foot = g.foot_position(&q0());
    let set = hexabot::ik::solve_all(&g, &[None; 3], &foot, 0.0).unwrap();
    let other = set.get(Branch::new(Coxa::Front, Knee::Down)).unwrap().q;
    assert_ne!(Branch::of(&g, &q0()).knee, Knee::Down);
    let cmd = ellipse_step(&foot);
    let r = ik_reference(&leg, &cmd, &other, &settings(1e-3, 2.0, SEED_THRESHOLD)).unwrap();
    assert_eq!(r.branch, Branch::new(Coxa::Front, Knee::Down));
    assert!((r.targets[0].q - other).norm() < START_OFFSET_TOL_RAD);
    assert!(max_round_trip(&g, &cmd, &other, &r, 1e-3) < ROUND_TRIP_TOL_M);
}

/// Random start configurations and small ellipses in random planes, drawn from a fixed
/// seed: every reference that exists lands on the path, stays on one branch and has
/// central-difference rates; the others stop with a typed reason at a time (near a locus,
/// or out of reach); and most exist: with this seed 92 of 96 (the 4 others stop near a
/// locus or at the reach shell),
/// 2 of them starting inside the threshold (|det J| by hand at q0), which must fail. At
/// least 90 % must exist.
#[test]
fn random_ellipses_round_trip_and_differences() {
    use proptest::strategy::ValueTree;
    use proptest::test_runner::TestRunner;
    const CASES: usize = 96;
    const MIN_SUCCESS_SHARE: f64 = 0.9;
    let (leg, g) = (leg(), geometry());
    let strategy = (
        (-3.0f64..3.0, -0.8f64..0.8, -2.6f64..-0.4),
        (0.005f64..0.03, 0.005f64..0.03, 0usize..3, 0.5f64..3.0),
    );
    let mut runner = TestRunner::deterministic();
    let (mut succeeded, mut near_start) = (0, 0);
    for case in 0..CASES {
        let ((q1, q2, q3), (a, b, plane, period)) = strategy.new_tree(&mut runner).unwrap().current();
        let q0 = Vector3::new(q1, q2, q3);
        // the start's own |det J| = L2 L3 |sin q3| |rho| by hand, against the threshold
        near_start += (g.l2 * g.l3 * q3.sin().abs() * g.rho(&q0).abs() < SEED_THRESHOLD) as usize;
        let plane = [Plane::Xy, Plane::Xz, Plane::Yz][plane];
        let start = g.foot_position(&q0);
        let cmd = Command::Ellipse {
            centre: start - plane.axes().0 * a,
            radii: [a, b],
            plane,
            period,
        };
        let h = FD_STEP_S;
        match ik_reference(&leg, &cmd, &q0, &settings(h, 0.2, SEED_THRESHOLD)) {
            Ok(r) => {
                succeeded += 1;
                assert!(max_round_trip(&g, &cmd, &q0, &r, h) < ROUND_TRIP_TOL_M, "case {case}");
                assert!(one_family(&g, &r), "case {case}");
                let (qd, qdd) = fd_mismatch(&r, h);
                // Central differences err by h²/6 · |q'''| (q̇ from q) and h²/6 · |q''''|
                // (q̈ from q̇); near the threshold these grow with the rates (∝ 1/|det J|),
                // so they are bounded from this reference's own samples: q''' by central
                // differences of q̈, q'''' by second differences of q̈; twice that, plus
                // the rounding of the differences (FD_ROUNDING).
                let (q3, q4) = higher_derivatives(&r, h);
                let qd_bound = 2.0 * h * h / 6.0 * q3 + FD_ROUNDING;
                let qdd_bound = 2.0 * h * h / 6.0 * q4 + FD_ROUNDING;
                assert!(qd < qd_bound, "case {case}: q̇ FD {qd:e}, bound {qd_bound:e}");
                assert!(qdd < qdd_bound, "case {case}: q̈ FD {qdd:e}, bound {qdd_bound:e}");
            }
            Err(IkReferenceError::AtTime { t, reason, .. }) => {
                assert!((0.0..=0.2).contains(&t), "case {case}: t = {t}");
                assert!(
                    matches!(
                        reason,
                        PathProblem::NearSingular { .. } | PathProblem::Ik(IkError::Unreachable { .. })
                    ),
                    "case {case}: {reason}"
                );
            }
            Err(e) => panic!("case {case}: {e}"),
        }
    }
    assert!(
        succeeded as f64 >= MIN_SUCCESS_SHARE * CASES as f64 && succeeded <= CASES - near_start,
        "{succeeded} of {CASES} references exist ({near_start} starts inside the threshold)"
    );
}

#[test]
fn inverse_dynamics_of_the_reference_drives_the_leg_along_the_path() {
    // ID∘FD along the path: the open-loop torque RNEA(q_ref, q̇_ref, q̈_ref) applied to
    // the multibody leg started on the reference must reproduce it, which holds only if
    // q̈_ref is the true second derivative of q_ref. The leg under gravity is unstable
    // open loop (error growth ~e^{10 t}), so the run is short: 0.5 s.
    use hexabot::dynamics::{simulate, Actuator, Integrator, Multibody, SimSettings};
    // RK4 sees the reference interpolated linearly between 1 ms samples: dt²/8·|q̈| ≈ 1e-7
    // rad per stage, grown ~e^5 by the unstable modes: ≲ 1e-5 rad at the joints, and
    // 1e-6 m at the foot bounds the observed 4e-8 m with margin. (A q̈ by central
    // differences of q̇ gives 10× more.)
    const ID_FD_FOOT_TOL_M: f64 = 1e-6;
    let (leg, g, q0) = (leg(), geometry(), q0());
    let cmd = ellipse_step(&g.foot_position(&q0));
    let r = ik_reference(&leg, &cmd, &q0, &settings(1e-3, 0.5, SEED_THRESHOLD)).unwrap();
    let mb = Multibody::<3>::new(&leg).unwrap();
    let settings = SimSettings {
        dt: 1e-3,
        integrator: Integrator::Rk4,
        actuator: Actuator::IdealTorque,
    };
    let (samples, summary) = simulate(&leg, &mb, &settings, &r.targets, &r.targets[0].q, &r.targets[0].qd).unwrap();
    assert_eq!(samples.len(), r.targets.len());
    assert!(
        summary.max_foot_error < ID_FD_FOOT_TOL_M,
        "{} m",
        summary.max_foot_error
    );
}

/// The seed leg with theta offsets on the three joints and optional limits on q2.
fn offset_leg(limits_q2: Option<hexabot::JointLimits>) -> LegModel {
    let mut spec = hexabot::model::seed_spec(0.02, 0.05, 0.09, 0.14);
    for (f, th) in spec.frames.iter_mut().zip([0.3, -0.2, 0.5]) {
        f.theta = th;
    }
    spec.frames[1].limits = limits_q2;
    LegModel::new(spec).unwrap()
}

#[test]
fn joint_offsets_round_trip_and_rates_match_central_differences() {
    let leg = offset_leg(None);
    let g = *leg.geometry().unwrap();
    assert_eq!(g.offsets, [0.3, -0.2, 0.5]);
    // the seed start's joint angles a_i, expressed as q_i = a_i − theta_i
    let q0 = q0() - Vector3::new(0.3, -0.2, 0.5);
    let cmd = ellipse_step(&g.foot_position(&q0));
    let r = ik_reference(&leg, &cmd, &q0, &settings(FD_STEP_S, 1.0, SEED_THRESHOLD)).unwrap();
    assert!(r.start_offset < START_OFFSET_TOL_RAD);
    assert!(max_round_trip(&g, &cmd, &q0, &r, FD_STEP_S) < ROUND_TRIP_TOL_M);
    let (qd, qdd) = fd_mismatch(&r, FD_STEP_S);
    assert!(qd < QD_FD_TOL && qdd < QDD_FD_TOL, "{qd:e} {qdd:e}");
}

#[test]
fn a_path_that_leaves_a_joint_limit_fails_with_the_joint_and_bound() {
    // q2 (femur) in [q2(0) − 0.05, q2(0) + 0.05] rad; the ellipse step swings it by more
    let q0 = q0() - Vector3::new(0.3, -0.2, 0.5);
    let lim = hexabot::JointLimits {
        lower: q0.y - 0.05,
        upper: q0.y + 0.05,
    };
    let leg = offset_leg(Some(lim));
    let g = *leg.geometry().unwrap();
    let cmd = ellipse_step(&g.foot_position(&q0));
    let free = ik_reference(&offset_leg(None), &cmd, &q0, &settings(1e-3, 2.0, SEED_THRESHOLD)).unwrap();
    // where the unlimited reference (the same path without limits, its round trip checked
    // above) first leaves [lower, upper]
    let k_out = free
        .targets
        .iter()
        .position(|s| !lim.contains(s.q.y))
        .expect("q2 swings wider");
    let err = ik_reference(&leg, &cmd, &q0, &settings(1e-3, 2.0, SEED_THRESHOLD)).unwrap_err();
    let IkReferenceError::AtTime { t, reason, .. } = err else {
        panic!("expected AtTime")
    };
    assert!(
        (t - k_out as f64 * 1e-3).abs() < ROUNDING_TOL,
        "t = {t}, first out at sample {k_out}"
    );
    let PathProblem::OutsideLimits { joint, value, bound } = reason else {
        panic!("expected OutsideLimits, got {reason}")
    };
    assert_eq!(joint, 1);
    assert!(!lim.contains(value) && (bound == lim.lower || bound == lim.upper));
}
