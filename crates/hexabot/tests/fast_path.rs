//! The leg experiment's loop against compositions written here, and the command's and
//! the trigonometry's batched forms against their one-at-a-time forms:
//!
//! * every step of `simulate`, and `experiment::step`, equals bit for bit the step
//!   composed in this file from the public pieces (`LegGeometry::kinematics_anchored`
//!   at the step's start, `LegGeometry::kinematics_near_by` at RK4's later stages,
//!   `Command::target`, `joint_rates_with`) with Euler and the classical RK4 written out
//!   by hand (the law: the same arithmetic in the same order);
//! * `LegGeometry::kinematics_near` against `LegGeometry::kinematics` at random
//!   configurations and increments, to the angle addition's bound;
//! * that step against the one composed with the full trigonometry at every stage
//!   (`LegGeometry::kinematics`), to the angle addition's bound carried through J⁻¹;
//! * the open-loop joint rates equal Cramer's rule by determinants, to rounding scaled by
//!   J's condition number;
//! * `Command::targets4` equals four `Command::target` calls and `trig::sin_cos4` four
//!   `trig::sin_cos` calls, bit for bit;
//! * `OffAxis::squared` against the off-axis distance worked out by hand per command;
//! * `LegGeometry::jacobian_norm_squared_bound` against ‖J‖_F² of random configurations.

use hexabot::control::command::{Command, Plane, TimeScaling, VelocityProfile};
use hexabot::control::experiment::{simulate, step, Scenario};
use hexabot::control::resolved_rate::*;
use hexabot::integrate::Integrator;
use hexabot::kernels::trig::{sin_cos, sin_cos4};
use hexabot::kinematics::geometry::{Kinematics, NEAR_TRIG_ABS_TOL};
use hexabot::{LegGeometry, LegModel};
use nalgebra::Vector3;
use proptest::prelude::*;
use std::f64::consts::PI;

fn geometry() -> LegGeometry {
    *LegModel::seed_default().geometry().unwrap()
}

/// The seed's scenario at amplitude `amplitude` (m/s) with `policy`.
fn seed(amplitude: f64, integrator: Integrator, policy: SingularityPolicy) -> Scenario {
    let mut sc = Scenario::seed(amplitude, integrator);
    sc.control.policy = policy;
    sc
}

/// q̇(t, q) from the kinematics `kin` at q, the command's target and the joint rates, each
/// a public piece.
fn rates(g: &LegGeometry, sc: &Scenario, start: &Vector3<f64>, t: f64, q: &Vector3<f64>, kin: &Kinematics) -> Rates {
    joint_rates_with(g, q, kin, &sc.command.target(start, t), &sc.control)
}

/// How RK4's later stages evaluate the kinematics.
#[derive(Clone, Copy, PartialEq)]
enum Stages {
    /// By angle addition from the step's start with the stage's increment
    /// (`kinematics_near_by`): the simulation's law.
    Near,
    /// The full trigonometry (`kinematics`): the independent reference.
    Full,
}

/// One step by hand: explicit Euler q + dt·k1, or the classical RK4
/// k1 = f(t, q), k2 = f(t + dt/2, q + dt/2·k1), k3 = f(t + dt/2, q + dt/2·k2),
/// k4 = f(t + dt, q + dt·k3), q + dt/6·(k1 + 2k2 + 2k3 + k4): the next q, k1 and the
/// increment added to q.
fn step_by_hand(
    g: &LegGeometry,
    sc: &Scenario,
    start: &Vector3<f64>,
    t: f64,
    q: &Vector3<f64>,
    stages: Stages,
) -> (Vector3<f64>, Vector3<f64>, Vector3<f64>) {
    let (kin, anchor) = g.kinematics_anchored(q);
    // the stage at q + δ, δ = a slope times a time
    let f = |t: f64, delta: Vector3<f64>| {
        let q = q + delta;
        let kin = match stages {
            Stages::Near => g.kinematics_near_by(&q, &delta, &anchor),
            Stages::Full => g.kinematics(&q),
        };
        rates(g, sc, start, t, &q, &kin).qd
    };
    let (dt, h) = (sc.dt, 0.5 * sc.dt);
    let k1 = rates(g, sc, start, t, q, &kin).qd;
    let increment = match sc.integrator {
        Integrator::Euler => k1 * dt,
        Integrator::Rk4 => {
            let k2 = f(t + h, k1 * h);
            let k3 = f(t + h, k2 * h);
            let k4 = f(t + dt, k3 * dt);
            (k1 + (k2 + k3) * 2.0 + k4) * (dt / 6.0)
        }
    };
    (q + increment, k1, increment)
}

/// The open-loop rates against Cramer's rule by determinants, x_i = det(J with column i
/// replaced by v)/det J, while the library forms the same ratio with cross and dot
/// products: two exact formulas of a few dozen roundings each, so their forward errors
/// are ≲ c·κ·ε with c of order 10, κ = ‖J‖_F/σ_min; 1e-14 ≈ 45 ε per unit of κ.
const QD_RTOL: f64 = 1e-14;

/// κ = ‖J‖_F / σ_min(J) at q (1e300 at an exactly singular J: nothing to compare there).
fn condition(g: &LegGeometry, q: &Vector3<f64>) -> f64 {
    let j = g.position_jacobian(q);
    let s = hexabot::kinematics::conditioning::leg_sigma_min(&j);
    if s > 0.0 {
        j.norm() / s
    } else {
        1e300
    }
}

#[test]
fn every_simulated_step_equals_the_step_composed_by_hand() {
    let g = geometry();
    for integrator in [Integrator::Euler, Integrator::Rk4] {
        for (amplitude, policy) in [
            (0.07, SingularityPolicy::None),
            // through the singular crossing (chaotic afterwards, but each step is compared
            // from the simulation's own state, so nothing accumulates)
            (0.15, SingularityPolicy::None),
            (0.15, SingularityPolicy::Damp { max_damping: 0.02 }),
            (0.15, SingularityPolicy::Scale { approach_time: 0.05 }),
        ] {
            let mut sc = seed(amplitude, integrator, policy);
            if amplitude == 0.15 {
                // a closed loop and a rate limit too, so every branch of the controller runs
                sc.control.controller = Controller::ClosedLoop { gain: 5.0 };
                sc.control.max_joint_rate = Some(3.0);
            }
            let start = g.foot_position(&sc.q0);
            let run = simulate(&g, &sc).unwrap();
            for w in run.samples.windows(2) {
                let (now, next) = (&w[0], &w[1]);
                let (q_next, qd, _) = step_by_hand(&g, &sc, &start, now.t, &now.q, Stages::Near);
                assert_eq!(qd, now.qd, "{integrator:?} {policy:?} q̇ at t = {}", now.t);
                assert_eq!(q_next, next.q, "{integrator:?} {policy:?} q at t = {}", next.t);
                let (q_step, r) = step(&g, &sc, &start, now.t, &now.q);
                assert_eq!((q_step, r.qd), (next.q, now.qd), "experiment::step at t = {}", now.t);
            }
        }
    }
}

/// RK4's stages by angle addition against the full trigonometry, one step from each
/// sample of the regular seed run (A = 70 mm/s: no threshold, no branch of the controller
/// decided differently by a rounding). The sines and cosines differ by at most
/// NEAR_TRIG_ABS_TOL; J's entries, products of one or two of them with the lengths, by at
/// most 2·reach·tol each, so ‖δJ‖_F ≤ 6·reach·tol; a stage's q̇ = J⁻¹v then moves by at
/// most κ·‖δJ‖_F/‖J‖_F·|q̇| to first order, the update by dt times that (the stages'
/// weights sum to one). On top, the two compositions round on their own: QD_RTOL·κ·|q̇|·dt
/// in the increments, and a stage's q = q₀ + δ, rounded, differs from the angles the
/// angle addition evaluates (q₀'s + δ exactly) by one ulp of q, which J⁻¹v carries as the
/// trigonometric error: ε·|q| joins NEAR_TRIG_ABS_TOL. The increments are compared, before
/// they are added to q (where differences below an ulp of q would round away).
const NEAR_J_FACTOR: f64 = 6.0;

#[test]
fn near_stages_are_the_full_trigonometry_to_the_angle_addition_bound() {
    let g = geometry();
    let sc = seed(0.07, Integrator::Rk4, SingularityPolicy::None);
    let start = g.foot_position(&sc.q0);
    let run = simulate(&g, &sc).unwrap();
    let mut largest = 0.0f64; // the largest difference, rad
    for s in &run.samples {
        let (_, qd, near) = step_by_hand(&g, &sc, &start, s.t, &s.q, Stages::Near);
        let (_, _, full) = step_by_hand(&g, &sc, &start, s.t, &s.q, Stages::Full);
        let kappa = condition(&g, &s.q);
        let trig = NEAR_TRIG_ABS_TOL + f64::EPSILON * (s.q.amax() + 1.0);
        let j_rel = NEAR_J_FACTOR * g.max_reach() * trig / g.position_jacobian(&s.q).norm();
        let ulp_increment = f64::EPSILON * near.amax().max(full.amax());
        // the slopes' size: k1's, or the stages' mean (k1 is ~0 where the command's sine is)
        let slope = qd.amax().max(full.amax() / sc.dt).max(f64::MIN_POSITIVE);
        let tol = (kappa * j_rel + QD_RTOL * kappa) * slope * sc.dt + ulp_increment;
        let err = (near - full).amax();
        assert!(err <= tol, "t = {}: {err:e} > {tol:e}", s.t);
        largest = largest.max(err);
    }
    // the two differ at all (else the comparison would test nothing)
    assert!(largest > 0.0);
}

#[test]
fn open_loop_rates_are_cramers_rule() {
    let g = geometry();
    for amplitude in [0.07, 0.15] {
        let sc = seed(amplitude, Integrator::Euler, SingularityPolicy::None);
        let run = simulate(&g, &sc).unwrap();
        let mut compared = 0;
        for s in &run.samples {
            let j = g.position_jacobian(&s.q);
            let det = j.determinant();
            assert_eq!(s.det, det, "det J at t = {}", s.t);
            if s.solve != Solve::Regular {
                continue;
            }
            let v = s.target.velocity;
            let cramer = |i: usize| {
                let mut ji = j;
                ji.set_column(i, &v);
                ji.determinant() / det
            };
            let qd = Vector3::new(cramer(0), cramer(1), cramer(2));
            let tol = QD_RTOL * condition(&g, &s.q) * qd.amax().max(s.qd.amax());
            assert!(
                (qd - s.qd).amax() <= tol,
                "A = {amplitude} at t = {}: {qd} vs {}",
                s.t,
                s.qd
            );
            compared += 1;
        }
        assert!(compared + 2 >= run.samples.len(), "regular solves: {compared}");
    }
}

fn command(kind: usize, start: &Vector3<f64>) -> Command {
    match kind {
        0 => Command::Velocity([
            VelocityProfile::Sine {
                amplitude: 0.07,
                omega: 1.3,
                phase: 0.3,
            },
            VelocityProfile::Constant { velocity: -0.02 },
            VelocityProfile::Sine {
                amplitude: -0.01,
                omega: 0.0,
                phase: 0.5,
            },
        ]),
        1 => Command::Line {
            to: Vector3::new(0.2, 0.0, -0.05),
            duration: 3.0,
            scaling: TimeScaling::Quintic,
        },
        _ => Command::Ellipse {
            centre: *start,
            radii: [0.04, 0.02],
            plane: Plane::Xz,
            period: 2.0,
        },
    }
}

proptest! {
    #[test]
    fn targets4_equals_four_targets(kind in 0..3usize, t0 in -1.0..5.0f64, dt in 0.0..0.1f64, far in 0..2usize) {
        let start = Vector3::new(0.1, 0.05, -0.08);
        let cmd = command(kind, &start);
        // `far`: one time so large that its angle leaves the fast trigonometric path
        let last = if far == 1 { 3.0e6 } else { t0 + 3.0 * dt };
        let t = [t0, t0 + dt, t0 + 2.0 * dt, last];
        let four = cmd.targets4(&start, t);
        for i in 0..4 {
            prop_assert_eq!(four[i], cmd.target(&start, t[i]), "t = {}", t[i]);
        }
    }

    #[test]
    fn sin_cos4_equals_four_sin_cos(a in -1.0e6..1.0e6f64, b in -10.0..10.0f64, c in -1e-3..1e-3f64, d in -2.0e6..2.0e6f64) {
        let x = [a, b, c, d];
        let (s, co) = sin_cos4(x);
        for i in 0..4 {
            let (si, ci) = sin_cos(x[i]);
            prop_assert_eq!((s[i].to_bits(), co[i].to_bits()), (si.to_bits(), ci.to_bits()), "x = {}", x[i]);
        }
    }
}

/// The off-axis parts computed by hand agree with `OffAxis::squared` to rounding: a
/// handful of products and sums of terms up to |e|², so 16 ε relative to |e|² (the sampled
/// errors are ≤ √3 m, |e|² ≤ 3 m²; a fixed 1e-15 m² was below one ulp-sum there).
const OFF_AXIS_RTOL: f64 = 16.0 * f64::EPSILON;

proptest! {
    #[test]
    fn off_axis_measure_matches_the_distance_by_hand(e in (-1.0..1.0f64, -1.0..1.0f64, -1.0..1.0f64)) {
        let start = Vector3::new(0.1, 0.05, -0.08);
        let e = Vector3::new(e.0, e.1, e.2);
        let tol = OFF_AXIS_RTOL * e.norm_squared().max(f64::MIN_POSITIVE);
        // velocity: the zero axes only (here y, with x a sine and z a constant)
        let vel = Command::Velocity([
            VelocityProfile::Sine { amplitude: 0.07, omega: 1.0, phase: 0.0 },
            VelocityProfile::Zero,
            VelocityProfile::Constant { velocity: 0.01 },
        ]);
        prop_assert!((vel.off_axis_measure(&start).squared(&e) - e.y * e.y).abs() < tol);
        // line: |e × u|² with u the unit direction from start to `to`
        let to = Vector3::new(0.3, -0.1, 0.02);
        let line = Command::Line { to, duration: 1.0, scaling: TimeScaling::Linear };
        let u = (to - start) / (to - start).norm();
        prop_assert!((line.off_axis_measure(&start).squared(&e) - e.cross(&u).norm_squared()).abs() < tol);
        // a line of zero length: all of the error
        let point = Command::Line { to: start, duration: 1.0, scaling: TimeScaling::Linear };
        prop_assert!((point.off_axis_measure(&start).squared(&e) - e.norm_squared()).abs() < tol);
        // ellipse in the x–y plane: the z part
        let ell = Command::Ellipse { centre: start, radii: [0.04, 0.02], plane: Plane::Xy, period: 2.0 };
        prop_assert!((ell.off_axis_measure(&start).squared(&e) - e.z * e.z).abs() < tol);
    }

    #[test]
    fn jacobian_norm_bound_holds_everywhere(
        q in (-PI..PI, -PI..PI, -PI..PI),
        lengths in (-0.1..0.1f64, 0.001..0.3f64, 0.001..0.3f64),
        offsets in (-PI..PI, -PI..PI, -PI..PI),
        stretch in 0..2usize,
    ) {
        let g = LegGeometry::with_offsets(0.02, lengths.0, lengths.1, lengths.2, [offsets.0, offsets.1, offsets.2]);
        // `stretch`: the configuration where the bound is reached (knee straight, leg
        // pointing outward), where rounding matters most
        let q = if stretch == 1 {
            Vector3::new(q.0, -offsets.1, -offsets.2)
        } else {
            Vector3::new(q.0, q.1, q.2)
        };
        let j = g.position_jacobian(&q);
        prop_assert!(j.norm_squared() <= g.jacobian_norm_squared_bound(), "{} > {}", j.norm_squared(), g.jacobian_norm_squared_bound());
    }
}

/// Every command kind (one sine axis plus a constant and a zero-ω sine; a line; an
/// ellipse; two sine axes): each sample's target is the command's at the sample's time,
/// bit for bit.
#[test]
fn simulated_targets_are_the_commands_for_every_kind() {
    let g = geometry();
    for integrator in [Integrator::Euler, Integrator::Rk4] {
        for kind in 0..4 {
            let mut sc = seed(0.07, integrator, SingularityPolicy::None);
            sc.duration = 0.5;
            let start = g.foot_position(&sc.q0);
            sc.command = if kind == 3 {
                let sine = |omega| VelocityProfile::Sine {
                    amplitude: 0.03,
                    omega,
                    phase: 0.2,
                };
                Command::Velocity([sine(1.0), sine(2.0), VelocityProfile::Zero])
            } else {
                command(kind, &start)
            };
            let run = simulate(&g, &sc).unwrap();
            for s in &run.samples {
                assert_eq!(
                    s.target,
                    sc.command.target(&start, s.t),
                    "{integrator:?} kind {kind} at t = {}",
                    s.t
                );
            }
        }
    }
}

proptest! {
    /// The sines and cosines by angle addition are within NEAR_TRIG_ABS_TOL of the full
    /// ones (`geometry.rs`). The foot, c1·rho etc., then moves by at most
    /// 2·reach·tol per component (|rho| ≤ reach), each J entry likewise, and det J, a sum of
    /// products of an entry with its cofactor (|cofactor| ≤ 2·reach²), by at most
    /// 9·2·reach·tol·2·reach² = 36·reach³·tol, plus both determinants' own rounding
    /// (a dozen roundings of terms ≤ reach³: 16 ε·reach³).
    #[test]
    fn near_kinematics_are_the_full_ones_to_the_bound(
        q in (-PI..PI, -PI..PI, -PI..PI),
        d in (-1.0..1.0f64, -1.0..1.0f64, -1.0..1.0f64),
        offsets in (-PI..PI, -PI..PI, -PI..PI),
    ) {
        let g = LegGeometry::with_offsets(0.02, 0.05, 0.09, 0.14, [offsets.0, offsets.1, offsets.2]);
        let q0 = Vector3::new(q.0, q.1, q.2);
        // a2 + a3 moves by δ2 + δ3: keep every lane within the kernel's 1/16 rad
        let q = q0 + Vector3::new(d.0, d.1, d.2) * (1.0 / 32.0);
        let (k0, anchor) = g.kinematics_anchored(&q0);
        prop_assert_eq!(k0, g.kinematics(&q0));
        let (near, full) = (g.kinematics_near(&q, &anchor), g.kinematics(&q));
        let reach = g.max_reach();
        let tol = 2.0 * reach * NEAR_TRIG_ABS_TOL;
        prop_assert!((near.foot - full.foot).amax() <= tol, "foot {} vs {}", near.foot, full.foot);
        prop_assert!((near.jacobian - full.jacobian).amax() <= tol, "J {} vs {}", near.jacobian, full.jacobian);
        let det_tol = (36.0 * NEAR_TRIG_ABS_TOL + 16.0 * f64::EPSILON) * reach.powi(3);
        prop_assert!((near.det - full.det).abs() <= det_tol, "det {:e} vs {:e}", near.det, full.det);
        prop_assert_eq!(near.det, near.jacobian.determinant());
    }
}
