//! The leg experiment's loop against compositions written here, and the command's and
//! the trigonometry's batched forms against their one-at-a-time forms:
//!
//! * every step of `simulate`, and `experiment::step`, equals bit for bit the step
//!   composed in this file from the public pieces (`LegGeometry::kinematics`,
//!   `Command::target`, `joint_rates_with`) with Euler and the classical RK4 written out
//!   by hand (the law: the same arithmetic in the same order);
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

/// q̇(t, q): the kinematics, the command's target and the joint rates, each a public piece.
fn rates(g: &LegGeometry, sc: &Scenario, start: &Vector3<f64>, t: f64, q: &Vector3<f64>) -> Rates {
    let kin = g.kinematics(q);
    joint_rates_with(g, q, &kin, &sc.command.target(start, t), &sc.control)
}

/// One step by hand: explicit Euler q + dt·k1, or the classical RK4
/// k1 = f(t, q), k2 = f(t + dt/2, q + dt/2·k1), k3 = f(t + dt/2, q + dt/2·k2),
/// k4 = f(t + dt, q + dt·k3), q + dt/6·(k1 + 2k2 + 2k3 + k4).
fn step_by_hand(
    g: &LegGeometry,
    sc: &Scenario,
    start: &Vector3<f64>,
    t: f64,
    q: &Vector3<f64>,
) -> (Vector3<f64>, Vector3<f64>) {
    let f = |t: f64, q: &Vector3<f64>| rates(g, sc, start, t, q).qd;
    let (dt, h) = (sc.dt, 0.5 * sc.dt);
    let k1 = f(t, q);
    let next = match sc.integrator {
        Integrator::Euler => q + k1 * dt,
        Integrator::Rk4 => {
            let k2 = f(t + h, &(q + k1 * h));
            let k3 = f(t + h, &(q + k2 * h));
            let k4 = f(t + dt, &(q + k3 * dt));
            q + (k1 + (k2 + k3) * 2.0 + k4) * (dt / 6.0)
        }
    };
    (next, k1)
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
                let (q_next, qd) = step_by_hand(&g, &sc, &start, now.t, &now.q);
                assert_eq!(qd, now.qd, "{integrator:?} {policy:?} q̇ at t = {}", now.t);
                assert_eq!(q_next, next.q, "{integrator:?} {policy:?} q at t = {}", next.t);
                let (q_step, r) = step(&g, &sc, &start, now.t, &now.q);
                assert_eq!((q_step, r.qd), (next.q, now.qd), "experiment::step at t = {}", now.t);
            }
        }
    }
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
