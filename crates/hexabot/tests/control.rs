//! Resolved-rate control and the seed's simulation, against independent sources:
//! the closed-form foot path x0 + (A/ω)(1 − cos ωt), the workspace edge computed by hand
//! from the link lengths, integrators' observed order on problems with known solutions,
//! central finite differences, and nalgebra's SVD and pseudo-inverse.

use hexabot::control::command::{Command, Plane, Target, TimeScaling, VelocityProfile};
use hexabot::control::experiment::{simulate, Mode, Run, Scenario, ScenarioError};
use hexabot::control::resolved_rate::*;
use hexabot::integrate::{step, Integrator};
use hexabot::kinematics::conditioning::{det_gradient, leg_singular_values};
use hexabot::kinematics::singularity::Locus;
use hexabot::{LegGeometry, LegModel};
use nalgebra::{Matrix3, Vector1, Vector2, Vector3};
use proptest::prelude::*;
use std::f64::consts::{FRAC_PI_2, PI};

/// The seed's ω, rad/s.
const OMEGA: f64 = FRAC_PI_2;
/// The seed's threshold, 1e5 mm³ in m³.
const SEED_THRESHOLD: f64 = 1e5 * 1e-9;

fn geometry() -> LegGeometry {
    *LegModel::seed_default().geometry().unwrap()
}

fn q0() -> Vector3<f64> {
    Vector3::new(30f64.to_radians(), 20f64.to_radians(), -110f64.to_radians())
}

/// The seed's scenario: v_x = A sin(ωt), v_y = v_z = 0, 4 s, 1 ms, open loop.
fn seed(amplitude: f64, integrator: Integrator, policy: SingularityPolicy) -> Scenario {
    let sine = VelocityProfile::Sine {
        amplitude,
        omega: OMEGA,
        phase: 0.0,
    };
    Scenario {
        mode: Mode::Kinematic,
        q0: q0(),
        duration: 4.0,
        dt: 1e-3,
        integrator,
        command: Command::Velocity([sine, VelocityProfile::Zero, VelocityProfile::Zero]),
        control: RateControl {
            controller: Controller::OpenLoop,
            policy,
            threshold: Threshold {
                det: SEED_THRESHOLD,
                sigma_min: None,
            },
            max_joint_rate: None,
        },
        decimation: 1,
        departure_tolerance: 1e-3,
        loci_tolerance: Default::default(),
    }
}

/// Closed form of the commanded (and, exactly resolved, the true) foot x: x0 + (A/ω)(1 − cos ωt).
fn x_closed_form(x0: f64, amplitude: f64, t: f64) -> f64 {
    x0 + amplitude / OMEGA * (1.0 - (OMEGA * t).cos())
}

/// The x at which the seed's x line leaves the workspace, by hand: with the foot at
/// height z and distance y from the x axis, the femur joint at (rho = L1, z = r0) can
/// reach rho ≤ L1 + sqrt((L2 + L3)² − (z − r0)²), and x = sqrt(rho² − y²).
fn workspace_edge_x(g: &LegGeometry, y: f64, z: f64) -> f64 {
    let rho_max = g.l1 + ((g.l2 + g.l3).powi(2) - (z - g.r0).powi(2)).sqrt();
    (rho_max * rho_max - y * y).sqrt()
}

fn all_finite(run: &Run) -> bool {
    run.samples.iter().all(|s| {
        s.t.is_finite()
            && s.q
                .iter()
                .chain(s.qd.iter())
                .chain(s.foot.iter())
                .chain(s.foot_velocity.iter())
                .all(|v| v.is_finite())
            && s.det.is_finite()
            && s.sigma_min.is_finite()
            && s.scale.is_finite()
            && s.damping.is_finite()
    })
}

/// RK4 at 1 ms on the seed's smooth problem: its local error is ~dt⁵·(rates)⁵; the
/// foot's closed-form path is then met to rounding over 4000 steps. 1e-9 m = 1 nm leaves
/// three orders of magnitude of margin above what is observed (~1e-15 m).
const RK4_PATH_TOL: f64 = 1e-9;

#[test]
fn rk4_a70_foot_stays_on_the_x_line_and_follows_the_closed_form() {
    let g = geometry();
    let run = simulate(&g, &seed(0.07, Integrator::Rk4, SingularityPolicy::None)).unwrap();
    let p0 = g.foot_position(&q0());
    assert_eq!(run.samples.len(), 4001);
    for s in &run.samples {
        assert!(
            (s.foot.y - p0.y).abs() < RK4_PATH_TOL,
            "y drifted at t = {}: {}",
            s.t,
            s.foot.y - p0.y
        );
        assert!(
            (s.foot.z - p0.z).abs() < RK4_PATH_TOL,
            "z drifted at t = {}: {}",
            s.t,
            s.foot.z - p0.z
        );
        let x = x_closed_form(p0.x, 0.07, s.t);
        assert!(
            (s.foot.x - x).abs() < RK4_PATH_TOL,
            "x off the closed form at t = {}",
            s.t
        );
    }
    // No singularity at amplitude 70 (seed, fig. 10): |det J| stays above the threshold.
    assert!(run.summary.episodes.is_empty());
    assert!(run.summary.min_abs_det.value > SEED_THRESHOLD);
}

/// Observed order p = log2(e(h) / e(h/2)) must be within this of the theoretical order:
/// the asymptotic regime is reached at the step sizes used, where higher-order terms
/// change the ratio by a few percent.
const ORDER_TOL: f64 = 0.15;

fn observed_orders(errors: &[f64]) -> Vec<f64> {
    errors.windows(2).map(|w| (w[0] / w[1]).log2()).collect()
}

#[test]
fn integrators_converge_at_their_order_on_a_known_solution() {
    // ẏ = y cos t, y(0) = 1: y(t) = exp(sin t). Integrate to t = 2.
    let exact = 2f64.sin().exp();
    for integ in [Integrator::Euler, Integrator::Rk4] {
        let errors: Vec<f64> = [0.02, 0.01, 0.005, 0.0025]
            .iter()
            .map(|&h: &f64| {
                let n = (2.0 / h).round() as usize;
                let mut y = Vector1::new(1.0);
                for k in 0..n {
                    y = step(integ, k as f64 * h, &y, h, |t, y| y * t.cos());
                }
                (y.x - exact).abs()
            })
            .collect();
        for p in observed_orders(&errors) {
            assert!(
                (p - integ.order() as f64).abs() < ORDER_TOL,
                "{integ:?}: observed order {p}, errors {errors:?}"
            );
        }
    }
    // A 2-state oscillator too (ÿ = −y: (y, ẏ) = (cos t, −sin t)), so the vector path is
    // exercised; the error is the state's distance from the exact one.
    let exact = Vector2::new(3f64.cos(), -3f64.sin());
    let errors: Vec<f64> = [0.05f64, 0.025, 0.0125]
        .iter()
        .map(|&h| {
            let mut y = Vector2::new(1.0, 0.0);
            for k in 0..(3.0f64 / h).round() as usize {
                y = step(Integrator::Rk4, k as f64 * h, &y, h, |_, y| Vector2::new(y.y, -y.x));
            }
            (y - exact).norm()
        })
        .collect();
    for p in observed_orders(&errors) {
        assert!((p - 4.0).abs() < ORDER_TOL, "oscillator: observed order {p}");
    }
}

#[test]
fn the_seed_simulation_converges_at_the_integrators_order() {
    // On the leg itself: the foot's exact path is the closed form, so the largest error
    // over the run measures the integration error of the resolved-rate ODE q̇ = J⁻¹ẋ_d(t).
    // (Not the error at t = 4 s alone: there the command returns to rest and RK4's error
    // happens to cancel to fifth order.)
    let g = geometry();
    let p0 = g.foot_position(&q0());
    for (integ, dts) in [
        (Integrator::Euler, [4e-3, 2e-3, 1e-3, 5e-4]),
        (Integrator::Rk4, [0.1, 0.05, 0.025, 0.0125]),
    ] {
        let errors: Vec<f64> = dts
            .iter()
            .map(|&dt| {
                let mut sc = seed(0.07, integ, SingularityPolicy::None);
                sc.dt = dt;
                let run = simulate(&g, &sc).unwrap();
                assert!((run.samples.last().unwrap().t - 4.0).abs() < 1e-12);
                run.samples
                    .iter()
                    .map(|smp| (smp.foot - Vector3::new(x_closed_form(p0.x, 0.07, smp.t), p0.y, p0.z)).norm())
                    .fold(0.0, f64::max)
            })
            .collect();
        for p in observed_orders(&errors) {
            assert!(
                (p - integ.order() as f64).abs() < ORDER_TOL,
                "{integ:?}: observed order {p}, errors {errors:?}"
            );
        }
    }
}

#[test]
fn a150_crosses_the_threshold_at_the_knee_locus_and_stays_finite() {
    let g = geometry();
    let p0 = g.foot_position(&q0());
    let edge = workspace_edge_x(&g, p0.y, p0.z);
    for integ in [Integrator::Euler, Integrator::Rk4] {
        let run = simulate(&g, &seed(0.15, integ, SingularityPolicy::None)).unwrap();
        assert!(all_finite(&run), "{integ:?}: non-finite sample");
        let s = &run.summary;
        assert!(!s.episodes.is_empty(), "{integ:?}: no threshold crossing");
        let first = &s.episodes[0];
        assert_eq!(first.closest_locus, Locus::KneeStraightOrFolded);
        assert!(first.loci.contains(&Locus::KneeStraightOrFolded));
        // It crosses where the line leaves the workspace (the knee straightens there):
        // within 2 mm of the hand-computed edge, and before the command passes it.
        assert!(
            (first.start.foot.x - edge).abs() < 2e-3,
            "crossing at x = {}, edge {edge}",
            first.start.foot.x
        );
        // The joint rates grow: far above the largest rate of the A = 70 run (0.68 rad/s).
        assert!(s.max_joint_rate.value > 10.0);
        assert!(s.max_joint_rate.value.is_finite() && s.max_path_deviation.value.is_finite());
        assert!(s.departed.is_some());
        assert!(s.final_position_error.is_finite());
    }
}

#[test]
fn closed_loop_removes_euler_drift() {
    let g = geometry();
    let open = simulate(&g, &seed(0.07, Integrator::Euler, SingularityPolicy::None)).unwrap();
    let mut sc = seed(0.07, Integrator::Euler, SingularityPolicy::None);
    sc.control.controller = Controller::ClosedLoop { gain: 20.0 };
    let closed = simulate(&g, &sc).unwrap();
    let (eo, ec) = (open.summary.max_off_axis.value, closed.summary.max_off_axis.value);
    // Open-loop Euler drifts off the line by tens of µm and the drift accumulates; the
    // loop (K = 20/s) turns it into a bounded lag of the per-step error over K·dt,
    // observed 14 to 40 times smaller: require 10.
    assert!(eo > 1e-5, "open loop should drift: {eo}");
    assert!(ec < eo / 10.0, "closed loop off-axis {ec} vs open loop {eo}");
    let (fo, fc) = (open.summary.final_position_error, closed.summary.final_position_error);
    assert!(fc < fo / 10.0, "final error: closed {fc} vs open {fo}");
}

/// Off-axis tolerance for a policy that keeps the foot on the line (RK4): 1 µm.
const ON_LINE_TOL: f64 = 1e-6;

#[test]
fn every_policy_runs_the_a150_scenario_with_finite_output() {
    let g = geometry();
    let p0 = g.foot_position(&q0());
    let edge = workspace_edge_x(&g, p0.y, p0.z);
    for integ in [Integrator::Euler, Integrator::Rk4] {
        for policy in [
            SingularityPolicy::None,
            SingularityPolicy::Stop,
            SingularityPolicy::Damp { max_damping: 0.02 },
            SingularityPolicy::Scale { approach_time: 0.05 },
        ] {
            let run = simulate(&g, &seed(0.15, integ, policy)).unwrap();
            assert!(all_finite(&run), "{integ:?} {policy:?}");
            let s = &run.summary;
            let dep = s
                .departed
                .as_ref()
                .expect("the command leaves the workspace, so the foot departs");
            // Every policy follows the line until the workspace edge.
            // Every policy follows the command while it is reachable: the foot departs only
            // once the command has reached the workspace edge (within 3 mm).
            assert!(
                dep.commanded.x > edge - 3e-3,
                "{integ:?} {policy:?}: departed with the command at x = {}",
                dep.commanded.x
            );
            let off_line = |smp: &hexabot::control::experiment::Sample| {
                ((smp.foot.y - p0.y).powi(2) + (smp.foot.z - p0.z).powi(2)).sqrt()
            };
            if integ == Integrator::Rk4 {
                // Until the threshold is first crossed, the foot is on the line.
                let first = s.episodes[0].start.t;
                assert!(run
                    .samples
                    .iter()
                    .filter(|smp| smp.t < first)
                    .all(|smp| off_line(smp) < ON_LINE_TOL));
                // Stop and scale keep it on the line for the whole run.
                if matches!(policy, SingularityPolicy::Stop | SingularityPolicy::Scale { .. }) {
                    assert!(run.samples.iter().all(|smp| off_line(smp) < ON_LINE_TOL), "{policy:?}");
                }
            }
            match policy {
                SingularityPolicy::Stop => {
                    let stop = s.policy.stopped.as_ref().expect("stop policy halts");
                    assert!((stop.t - s.episodes[0].start.t).abs() < 1e-12);
                    let after: Vec<_> = run.samples.iter().filter(|smp| smp.t >= stop.t).collect();
                    assert!(after.iter().all(|smp| smp.q == stop.q && smp.qd == Vector3::zeros()));
                }
                SingularityPolicy::Scale { .. } if integ == Integrator::Rk4 => {
                    // |det J| settles onto half the threshold, never below; the foot stays
                    // on the line the whole run.
                    assert!(
                        s.min_abs_det.value > 0.5 * SEED_THRESHOLD * (1.0 - 1e-6),
                        "{}",
                        s.min_abs_det.value
                    );
                    assert!(s.max_off_axis.value < ON_LINE_TOL);
                    assert!(s.det_sign_changes.is_empty());
                }
                SingularityPolicy::Damp { .. } => {
                    assert!(s.policy.max_damping > 0.0 && s.policy.active_steps > 0);
                }
                _ => {}
            }
        }
    }
}

#[test]
fn damped_closed_loop_returns_to_the_path_after_the_singularity() {
    let g = geometry();
    let mut sc = seed(0.15, Integrator::Rk4, SingularityPolicy::Damp { max_damping: 0.02 });
    sc.control.controller = Controller::ClosedLoop { gain: 10.0 };
    let run = simulate(&g, &sc).unwrap();
    assert!(all_finite(&run));
    // The command comes back into the workspace; the loop brings the foot back onto it.
    assert!(
        run.summary.final_position_error < 1e-6,
        "{}",
        run.summary.final_position_error
    );
}

#[test]
fn joint_rate_limit_bounds_every_rate() {
    let g = geometry();
    let mut sc = seed(0.15, Integrator::Euler, SingularityPolicy::None);
    sc.control.max_joint_rate = Some(2.0);
    let run = simulate(&g, &sc).unwrap();
    assert!(run.samples.iter().all(|s| s.qd.amax() <= 2.0 * (1.0 + 1e-12)));
    assert!(run.summary.policy.rate_limited_steps > 0);
}

#[test]
fn decimation_records_every_nth_step_and_the_last() {
    let g = geometry();
    let mut sc = seed(0.07, Integrator::Euler, SingularityPolicy::None);
    sc.decimation = 7;
    let run = simulate(&g, &sc).unwrap();
    assert_eq!(run.samples.len(), 4000 / 7 + 2); // k = 0, 7, …, 3997, and k = 4000
    assert_eq!(run.samples.last().unwrap().t, 4.0);
}

#[test]
fn invalid_scenarios_are_refused_with_the_field() {
    let g = geometry();
    let mut sc = seed(0.07, Integrator::Euler, SingularityPolicy::None);
    sc.dt = 0.0;
    assert!(matches!(
        simulate(&g, &sc),
        Err(ScenarioError::OutOfRange { field: "dt", .. })
    ));
    sc.dt = f64::NAN;
    assert!(matches!(
        simulate(&g, &sc),
        Err(ScenarioError::NonFinite { field: "dt", .. })
    ));
    let mut sc = seed(0.07, Integrator::Euler, SingularityPolicy::Damp { max_damping: -1.0 });
    assert!(matches!(
        simulate(&g, &sc),
        Err(ScenarioError::OutOfRange {
            field: "singularity.max_damping",
            ..
        })
    ));
    sc.control.policy = SingularityPolicy::None;
    sc.duration = 1e9;
    assert!(matches!(simulate(&g, &sc), Err(ScenarioError::TooManySteps { .. })));
}

/// Singular values from the structure against nalgebra's SVD: both are accurate to a
/// few ulps of σ_max (≤ 0.3 m/rad here), so 1e-12 m/rad.
const SV_TOL: f64 = 1e-12;
/// Central differences with h = 1e-6 rad on det J (≤ 3e-3 m³, smooth): truncation
/// ~h²·|det'''| ≈ 1e-15, rounding ~1e-19/h; 1e-10 m³/rad is ample.
const FD_TOL: f64 = 1e-10;

fn random_q() -> impl Strategy<Value = Vector3<f64>> {
    (-PI..PI, -PI..PI, -PI..PI).prop_map(|(a, b, c)| Vector3::new(a, b, c))
}

proptest! {
    #[test]
    fn structured_singular_values_match_svd(q in random_q()) {
        let g = geometry();
        let j = g.position_jacobian(&q);
        let s = leg_singular_values(&j);
        let mut svd: Vec<f64> = j.svd(false, false).singular_values.iter().copied().collect();
        svd.sort_by(|a, b| b.total_cmp(a));
        for i in 0..3 {
            prop_assert!((s[i] - svd[i]).abs() < SV_TOL, "σ{}: {} vs {}", i + 1, s[i], svd[i]);
        }
    }

    #[test]
    fn det_gradient_matches_central_differences(q in random_q()) {
        let g = geometry();
        let grad = det_gradient(&g, &q);
        let h = 1e-6;
        for i in 0..3 {
            let e = Vector3::ith(i, h);
            let fd = (g.det_jacobian(&(q + e)) - g.det_jacobian(&(q - e))) / (2.0 * h);
            prop_assert!((grad[i] - fd).abs() < FD_TOL, "∂det/∂q{}: {} vs {}", i + 1, grad[i], fd);
        }
    }

    #[test]
    fn regular_solve_satisfies_j_qd_equals_v(q in random_q(), v in (-1.0..1.0, -1.0..1.0, -1.0..1.0)) {
        let g = geometry();
        let j = g.position_jacobian(&q);
        let det = j.determinant();
        let v = Vector3::new(v.0, v.1, v.2);
        let (x, how) = solve(&j, det, &v);
        prop_assert!(x.iter().all(|c| c.is_finite()));
        if how == Solve::Regular {
            // Residual relative to the conditioning: |J x − v| ≤ cond · ε · |v| scale.
            let cond = leg_singular_values(&j)[0] / leg_singular_values(&j)[2];
            prop_assert!((j * x - v).norm() <= 1e-13 * cond.max(1.0) * v.norm().max(1.0));
        }
    }

    #[test]
    fn damped_least_squares_solves_its_normal_equations(q in random_q(), lambda in 1e-3..0.1f64) {
        let g = geometry();
        let j = g.position_jacobian(&q);
        let v = Vector3::new(0.1, -0.05, 0.02);
        let (x, how) = damped_solve(&j, lambda, &v);
        prop_assert_eq!(how, Solve::Damped);
        // (JᵀJ + λ²I) x = Jᵀ v.
        let lhs = (j.transpose() * j + Matrix3::identity() * lambda * lambda) * x;
        prop_assert!((lhs - j.transpose() * v).norm() < 1e-12);
    }

    #[test]
    fn commanded_velocity_is_the_derivative_of_the_commanded_position(t in 0.0..4.0f64, kind in 0..5usize) {
        let start = Vector3::new(0.1, 0.05, -0.08);
        let cmd = match kind {
            0 => Command::Velocity([
                VelocityProfile::Sine { amplitude: 0.07, omega: OMEGA, phase: 0.3 },
                VelocityProfile::Constant { velocity: -0.02 },
                VelocityProfile::Zero,
            ]),
            1 => Command::Line { to: Vector3::new(0.2, 0.0, -0.05), duration: 3.0, scaling: TimeScaling::Linear },
            2 => Command::Line { to: Vector3::new(0.2, 0.0, -0.05), duration: 3.0, scaling: TimeScaling::Cubic },
            3 => Command::Line { to: Vector3::new(0.2, 0.0, -0.05), duration: 3.0, scaling: TimeScaling::Quintic },
            _ => Command::Ellipse { centre: start, radii: [0.04, 0.02], plane: Plane::Xz, period: 2.0 },
        };
        let h = 1e-6;
        // Skip the linear line's corner at t = duration, where the velocity jumps.
        prop_assume!(!(kind == 1 && (t - 3.0).abs() < 2.0 * h));
        let fd = (cmd.target(&start, t + h).position - cmd.target(&start, t - h).position) / (2.0 * h);
        prop_assert!((fd - cmd.target(&start, t).velocity).norm() < 1e-8);
    }
}

#[test]
fn pseudo_inverse_at_an_exact_singularity_is_the_minimum_norm_solution() {
    let g = geometry();
    let q = Vector3::new(0.4, 0.3, 0.0); // knee stretched: det J = 0 exactly
    let j = g.position_jacobian(&q);
    let v = Vector3::new(0.1, 0.0, 0.0);
    let (x, how) = solve(&j, g.det_jacobian(&q), &v);
    assert_eq!(how, Solve::PseudoInverse);
    let reference = j.pseudo_inverse(1e-9 * j.norm()).unwrap() * v;
    assert!((x - reference).norm() < 1e-10, "{x} vs {reference}");
}

#[test]
fn velocity_profiles_integrate_to_their_closed_forms() {
    // ∫ A sin(ωt) = (A/ω)(1 − cos ωt), checked by the trapezoid rule on a fine grid.
    let p = VelocityProfile::Sine {
        amplitude: 0.15,
        omega: OMEGA,
        phase: 0.0,
    };
    let n = 100_000;
    let h = 4.0 / n as f64;
    let trap: f64 = (0..n)
        .map(|i| 0.5 * h * (p.velocity(i as f64 * h) + p.velocity((i + 1) as f64 * h)))
        .sum();
    assert!((trap - p.displacement(4.0)).abs() < 1e-9);
    assert!((p.displacement(2.0) - 2.0 * 0.15 / OMEGA).abs() < 1e-15);
}

#[test]
fn scenario_seed_is_the_reports_experiment_as_written_here() {
    // `Scenario::seed` (used by the benches and examples) against this file's own
    // statement of section 5: every field, for both amplitudes and integrators.
    for amplitude in [0.07, 0.15] {
        for integrator in [Integrator::Euler, Integrator::Rk4] {
            assert_eq!(
                Scenario::seed(amplitude, integrator),
                seed(amplitude, integrator, SingularityPolicy::None)
            );
        }
    }
}

/// The pivot test's decision against its definition, |det J| > PIVOT_RTOL·‖J‖_F³ (module
/// docs), on both sides of it: a factor 4 in det²/(PIVOT_RTOL²·‖J‖_F⁶) either way, far
/// beyond rounding, close enough that a threshold off by a factor (a mutated product)
/// decides one of the two wrongly.
const PIVOT_SIDE_FACTOR: f64 = 4.0;

/// det² / (PIVOT_RTOL² ‖J‖_F⁶) from nalgebra's determinant and Frobenius norm.
fn pivot_ratio(j: &Matrix3<f64>) -> f64 {
    let n2 = j.norm_squared();
    j.determinant().powi(2) / (PIVOT_RTOL * PIVOT_RTOL * n2 * n2 * n2)
}

#[test]
fn the_pivot_test_decides_at_its_documented_threshold() {
    // diagonal matrices with ‖J‖_F² ≈ 10 (so that a sum of the norms in place of a product
    // moves the threshold), the smallest entry at either side of the threshold
    for side in [1.0 / PIVOT_SIDE_FACTOR, PIVOT_SIDE_FACTOR] {
        // det² = 9e², n ≈ 10: e = sqrt(side·r²·n³/9), iterated once for n's own e²
        let mut e: f64 = (side * PIVOT_RTOL * PIVOT_RTOL * 1e3 / 9.0).sqrt();
        e = (side * PIVOT_RTOL * PIVOT_RTOL * (10.0 + e * e).powi(3) / 9.0).sqrt();
        let j = Matrix3::from_diagonal(&Vector3::new(3.0, 1.0, e));
        let ratio = pivot_ratio(&j);
        assert!(
            (ratio / side - 1.0).abs() < 1e-9,
            "constructed ratio {ratio}, wanted {side}"
        );
        let v = Vector3::new(0.3, -0.2, 0.1);
        let (x, how) = solve(&j, j.determinant(), &v);
        if side > 1.0 {
            assert_eq!(how, Solve::Regular, "|det| above the threshold (ratio {ratio})");
            // the exact inverse of a diagonal matrix, entry by entry
            let exact = Vector3::new(v.x / 3.0, v.y, v.z / e);
            assert!((x - exact).norm() <= 1e-12 * exact.norm(), "{x} vs {exact}");
        } else {
            assert_eq!(how, Solve::PseudoInverse, "|det| below the threshold (ratio {ratio})");
            // J⁺ drops singular values ≤ PIVOT_RTOL·σ_max = 3e-9: e ≈ 1.7e-8 is kept, so the
            // minimum-norm solution is still the exact inverse here
            let exact = Vector3::new(v.x / 3.0, v.y, v.z / e);
            assert!((x - exact).norm() <= 1e-9 * exact.norm(), "{x} vs {exact}");
        }
    }
}

#[test]
fn the_leg_rates_take_the_pivot_decision_of_solve_on_both_sides_of_the_threshold() {
    // The seed leg near the stretched knee: det J = −L2 L3 sin q3 (L1 + L2 c2 + L3 c23)
    // is linear in sin q3 there while ‖J‖_F barely moves, so q3 is found by bisection on
    // the pivot ratio (nalgebra's determinant and norm of the closed-form J)
    let g = geometry();
    let control = RateControl {
        controller: Controller::OpenLoop,
        policy: SingularityPolicy::None,
        threshold: Threshold {
            det: SEED_THRESHOLD,
            sigma_min: None,
        },
        max_joint_rate: None,
    };
    let (q1, q2) = (0.2, 0.3);
    for side in [1.0 / PIVOT_SIDE_FACTOR, PIVOT_SIDE_FACTOR] {
        let ratio_at = |q3: f64| pivot_ratio(&g.position_jacobian(&Vector3::new(q1, q2, q3)));
        let (mut lo, mut hi) = (0.0f64, 1e-3f64); // ratio 0 at q3 = 0, ≫ 4 at 1e-3 rad
        assert!(ratio_at(hi) > side);
        for _ in 0..200 {
            let mid = 0.5 * (lo + hi);
            if ratio_at(mid) < side {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        let q = Vector3::new(q1, q2, hi);
        let k = g.kinematics(&q);
        let target = Target {
            position: k.foot,
            velocity: Vector3::new(0.01, 0.02, -0.01),
        };
        let r = joint_rates_with(&g, &q, &k, &target, &control);
        let expect = if side > 1.0 {
            Solve::Regular
        } else {
            Solve::PseudoInverse
        };
        assert_eq!(r.solve, expect, "q3 = {:e} rad, ratio {}", hi, ratio_at(hi));
        assert_eq!(r.solve, solve(&k.jacobian, k.det, &target.velocity).1);
        assert!(r.qd.iter().all(|v| v.is_finite()));
    }
    // exactly singular (q3 = 0): never Cramer's rule
    let q = Vector3::new(q1, q2, 0.0);
    let k = g.kinematics(&q);
    let target = Target {
        position: k.foot,
        velocity: Vector3::new(0.01, 0.02, -0.01),
    };
    let r = joint_rates_with(&g, &q, &k, &target, &control);
    assert_eq!(r.solve, Solve::PseudoInverse);
    assert!(r.qd.iter().all(|v| v.is_finite()));
}

#[test]
fn controllers_and_policies_have_their_documented_identifiers() {
    // the identifiers the scenario files and summary.json use (docs/formats)
    assert_eq!(Controller::OpenLoop.as_str(), "open_loop");
    assert_eq!(Controller::ClosedLoop { gain: 1.0 }.as_str(), "closed_loop");
    assert_eq!(
        Controller::DampedLeastSquares {
            damping: 0.01,
            gain: 1.0
        }
        .as_str(),
        "damped_least_squares"
    );
    assert_eq!(SingularityPolicy::None.as_str(), "none");
    assert_eq!(SingularityPolicy::Stop.as_str(), "stop");
    assert_eq!(SingularityPolicy::Damp { max_damping: 0.01 }.as_str(), "damp");
    assert_eq!(SingularityPolicy::Scale { approach_time: 0.1 }.as_str(), "scale");
}

/// The damping law against its statement (module docs): below the threshold, with the
/// closeness r = |det J| / threshold (or σ_min / its threshold when that is smaller),
/// λ = sqrt(λ_base² + λ_max² (1 − r²)); det from nalgebra's determinant, σ_min from
/// nalgebra's SVD of the same J. Both are rounded differently from the library's own, so
/// λ agrees to a relative 1e-9 (r ∈ (0.1, 0.9) here, far from where the law is steep).
const DAMPING_LAW_RTOL: f64 = 1e-9;

#[test]
fn the_damping_law_uses_the_closeness_of_det_and_of_sigma_min() {
    let g = geometry();
    let max_damping = 0.02;
    let q = Vector3::new(0.2, 0.3, 0.05); // knee nearly straight: |det J| small
    let k = g.kinematics(&q);
    let det = k.jacobian.determinant();
    let sigma = k.jacobian.svd(false, false).singular_values.min();
    let target = Target {
        position: k.foot,
        velocity: Vector3::new(0.01, 0.0, 0.0),
    };
    // (threshold det, threshold σ_min, r expected): det alone; σ_min the closer of the two
    let cases = [
        (det.abs() / 0.4, None, 0.4f64),
        (det.abs() / 0.8, Some(sigma / 0.3), 0.3),
    ];
    for (det_threshold, sigma_threshold, r) in cases {
        let control = RateControl {
            controller: Controller::OpenLoop,
            policy: SingularityPolicy::Damp { max_damping },
            threshold: Threshold {
                det: det_threshold,
                sigma_min: sigma_threshold,
            },
            max_joint_rate: None,
        };
        let rates = joint_rates_with(&g, &q, &k, &target, &control);
        assert!(rates.near);
        let expect = max_damping * (1.0 - r * r).sqrt();
        assert!(
            (rates.damping - expect).abs() <= DAMPING_LAW_RTOL * expect,
            "λ = {} m/rad, the law gives {expect} (r = {r})",
            rates.damping
        );
    }
}

/// The normal equations of damped least squares, (JᵀJ + λ²I) q̇ = Jᵀ v, solved by
/// nalgebra's LU, against the controller's q̇: κ ≈ 10 here, so a relative 1e-10.
const DLS_RTOL: f64 = 1e-10;

#[test]
fn the_damped_least_squares_controller_damps_away_from_singularities() {
    let g = geometry();
    let damping = 0.05;
    let q = q0(); // the standing pose: far from the loci, so no policy acts
    let k = g.kinematics(&q);
    let target = Target {
        position: k.foot,
        velocity: Vector3::new(0.03, -0.01, 0.02),
    };
    let control = RateControl {
        controller: Controller::DampedLeastSquares { damping, gain: 0.0 },
        policy: SingularityPolicy::None,
        threshold: Threshold {
            det: SEED_THRESHOLD,
            sigma_min: None,
        },
        max_joint_rate: None,
    };
    let rates = joint_rates_with(&g, &q, &k, &target, &control);
    assert!(!rates.near);
    assert_eq!(rates.damping, damping);
    let j = k.jacobian;
    let normal = j.transpose() * j + Matrix3::identity() * damping * damping;
    let expect = normal.lu().solve(&(j.transpose() * target.velocity)).unwrap();
    assert!(
        (rates.qd - expect).norm() <= DLS_RTOL * expect.norm(),
        "{} vs {expect}",
        rates.qd
    );
    // and it is not the undamped solve
    let plain = j.lu().solve(&target.velocity).unwrap();
    assert!((rates.qd - plain).norm() > 1e3 * DLS_RTOL * plain.norm());
}

/// The scale policy's law against its statement (module docs): approaching the locus
/// (d|det J|/dt < 0 along the resolved motion) with closeness r, the task velocity is
/// scaled by min(1, allowed / −ḋ), allowed = |det J|·max(0, 2r − 1) / (τ r (1 − r)).
/// ḋ here is a central difference of nalgebra's |det J| along q̇ (step 1e-6 s: error
/// ~1e-12 relative), so the scale agrees to a relative 1e-6.
const SCALE_LAW_RTOL: f64 = 1e-6;

#[test]
fn the_scale_policy_slows_the_approach_by_its_law() {
    let g = geometry();
    let q = Vector3::new(0.2, 0.3, 0.3);
    let k = g.kinematics(&q);
    let abs_det = |q: &Vector3<f64>| g.position_jacobian(q).determinant().abs();
    // the joint motion that shrinks |det J| fastest, and the task velocity that asks for it
    let h = 1e-6;
    let grad = Vector3::from_fn(|i, _| {
        let e = Vector3::from_fn(|j, _| if i == j { h } else { 0.0 });
        (abs_det(&(q + e)) - abs_det(&(q - e))) / (2.0 * h)
    });
    let qd_wanted = -grad.normalize() * 0.5; // rad/s
    let target = Target {
        position: k.foot,
        velocity: k.jacobian * qd_wanted,
    };
    let r = 0.7;
    let approach_time = 10.0;
    let control = RateControl {
        controller: Controller::OpenLoop,
        policy: SingularityPolicy::Scale { approach_time },
        threshold: Threshold {
            det: abs_det(&q) / r,
            sigma_min: None,
        },
        max_joint_rate: None,
    };
    let rates = joint_rates_with(&g, &q, &k, &target, &control);
    assert!(rates.near);
    let dt = 1e-6;
    let ddet = (abs_det(&(q + qd_wanted * dt)) - abs_det(&(q - qd_wanted * dt))) / (2.0 * dt);
    assert!(ddet < 0.0, "the motion approaches the locus");
    let allowed = abs_det(&q) * (2.0 * r - 1.0) / (approach_time * r * (1.0 - r));
    let expect = (allowed / -ddet).min(1.0);
    assert!(expect < 1.0, "the case must exercise the law (scale {expect})");
    assert!(
        (rates.scale - expect).abs() <= SCALE_LAW_RTOL * expect,
        "scale {} vs the law's {expect}",
        rates.scale
    );
    assert!((rates.qd - qd_wanted * rates.scale).norm() <= SCALE_LAW_RTOL * qd_wanted.norm());
}

#[test]
fn a_sample_names_its_first_non_finite_quantity_and_passes_huge_finite_ones() {
    use hexabot::control::experiment::Sample;
    let v = |x: f64| Vector3::new(x, -x, 0.5 * x);
    let finite = |x: f64| Sample {
        t: 1.0,
        q: v(x),
        qd: v(x),
        foot: v(x),
        foot_velocity: v(x),
        target: Target {
            position: v(x),
            velocity: v(x),
        },
        det: x,
        sigma_min: x,
        manipulability: x,
        near: false,
        solve: Solve::Regular,
        policy_active: false,
        scale: 1.0,
        damping: x,
        stopped: false,
        rate_limited: false,
    };
    // finite at the ends of the range: nothing to name
    for x in [0.0, -0.0, 5e-324, f64::MIN_POSITIVE, 1.0, f64::MAX, -f64::MAX] {
        assert_eq!(finite(x).non_finite(), None, "x = {x:e}");
    }
    // each quantity in turn, each kind of non-finite value, in a sample otherwise huge
    type Set = fn(&mut Sample, f64);
    let fields: [(&str, Set); 17] = [
        ("q", |s, x| s.q.y = x),
        ("qd", |s, x| s.qd.z = x),
        ("foot", |s, x| s.foot.x = x),
        ("foot_velocity", |s, x| s.foot_velocity.y = x),
        ("target position", |s, x| s.target.position.z = x),
        ("target velocity", |s, x| s.target.velocity.x = x),
        ("det J", |s, x| s.det = x),
        ("sigma_min", |s, x| s.sigma_min = x),
        ("manipulability", |s, x| s.manipulability = x),
        ("scale", |s, x| s.scale = x),
        ("damping", |s, x| s.damping = x),
        ("q", |s, x| s.q.x = x),
        ("q", |s, x| s.q.z = x),
        ("qd", |s, x| s.qd.x = x),
        ("foot", |s, x| s.foot.z = x),
        ("foot_velocity", |s, x| s.foot_velocity.x = x),
        ("target velocity", |s, x| s.target.velocity.z = x),
    ];
    for (name, set) in fields {
        for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            let mut s = finite(1e300);
            set(&mut s, bad);
            assert_eq!(s.non_finite(), Some(name), "{name} = {bad}");
        }
    }
}
