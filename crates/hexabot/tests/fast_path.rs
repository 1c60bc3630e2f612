//! The simulation's fast path against the plain pieces it was built from, bit for bit,
//! and its new closed forms against independent references:
//!
//! * every step of `simulate` agrees, to rounding scaled by J's condition number, with the
//!   same step composed from the public, individually dispatched pieces
//!   (`LegGeometry::kinematics`, `Command::target`, `joint_rates_with`,
//!   `integrate::step_from`; the loop solves J q̇ = v by J's block structure, the pieces by
//!   Cramer's rule), and `simulation::step` equals the loop's step bit for bit;
//! * `Command::targets4` equals four `Command::target` calls and `trig::sin_cos4` four
//!   `trig::sin_cos` calls, bit for bit;
//! * `OffAxis::squared` against the off-axis distance worked out by hand per command;
//! * `LegGeometry::jacobian_norm_squared_bound` against ‖J‖_F² of random configurations.

use hexabot::control::command::{Command, Plane, TimeScaling, VelocityProfile};
use hexabot::control::experiment::{simulate, step, Scenario};
use hexabot::control::resolved_rate::*;
use hexabot::integrate::{step_from, Integrator};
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

/// One step composed from the public pieces, each dispatching on the processor itself.
fn composed_step(
    g: &LegGeometry,
    sc: &Scenario,
    start: &Vector3<f64>,
    t: f64,
    q: &Vector3<f64>,
) -> (Vector3<f64>, Vector3<f64>) {
    let f = |t: f64, q: &Vector3<f64>| {
        let kin = g.kinematics(q);
        joint_rates_with(g, q, &kin, &sc.command.target(start, t), &sc.control).qd
    };
    let k1 = f(t, q);
    (step_from(sc.integrator, t, q, sc.dt, &k1, f), k1)
}

/// Relative size of the joint-rate difference between the loop's block-structured solve
/// (q̇1 from the hip column, a 2×2 solve in the leg plane, det J factored) and the
/// composed pieces' Cramer rule, per unit of condition number κ = ‖J‖_F/σ_min: both are
/// exact formulas evaluated with a few dozen roundings, so their forward errors are
/// ≲ c·κ·ε with c of order 10 (observed ≤ 3 ε on these runs); 1e-14 ≈ 45 ε leaves room
/// for the damped branch, whose λ depends on det J (factored vs expanded: a few ε).
const QD_RTOL: f64 = 1e-14;

/// q has |q_i| ≤ 4 rad: one step adds the rate difference times dt to a few ulp of rounding
/// in q + dt·q̇ (and RK4's weighted sum), 4 rad · 8 ε ≈ 7e-15 rad.
const Q_ATOL: f64 = 7e-15;

/// The commanded position (≈ 0.2 m) and velocity (≤ 0.15 m/s) from a sine evaluated with
/// and without fused multiply-adds: each within ~1 ulp of sin/cos, times A/ω ≤ 0.1 m or
/// A ≤ 0.15 m/s, plus the rounding of start + displacement (ulp(0.2 m) = 2.8e-17 m):
/// 2e-16 leaves a factor ~3.
const TARGET_TOL: f64 = 2e-16;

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
fn every_simulated_step_agrees_with_the_composed_public_pieces_to_rounding() {
    let g = geometry();
    for integrator in [Integrator::Euler, Integrator::Rk4] {
        for (amplitude, policy) in [
            (0.07, SingularityPolicy::None),
            // through the singular crossing (chaotic afterwards, but each step is compared
            // from the simulation's own state, so differences do not accumulate)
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
            let mut worst = 0.0f64;
            for w in run.samples.windows(2) {
                let (now, next) = (&w[0], &w[1]);
                let (q_next, qd) = composed_step(&g, &sc, &start, now.t, &now.q);
                // κ over the step (RK4's stages lie between q and q_next)
                let kappa = condition(&g, &now.q).max(condition(&g, &next.q));
                let scale = qd.amax().max(now.qd.amax());
                // The `scale` policy's s = a/|ḋ| has a ∝ 2r − 1 (r = |det J|/threshold), which
                // it drives to 0 (|det J| settles onto half the threshold): det J's relative
                // rounding is amplified by 1/|2r − 1| there.
                let r = now.det.abs() / sc.control.threshold.det;
                let amplification = if now.scale < 1.0 {
                    1.0 + 1.0 / (2.0 * r - 1.0).abs()
                } else {
                    1.0
                };
                let qd_tol = QD_RTOL * kappa * scale * amplification;
                let e = (qd - now.qd).amax();
                worst = worst.max(e / (kappa * scale * amplification).max(1e-300));
                assert!(
                    e <= qd_tol,
                    "{integrator:?} {policy:?} q̇ at t = {}: {qd} vs {}",
                    now.t,
                    now.qd
                );
                let q_tol = Q_ATOL + sc.dt * qd_tol;
                assert!(
                    (q_next - next.q).amax() <= q_tol,
                    "{integrator:?} {policy:?} q at t = {}",
                    next.t
                );
                // `simulation::step` is the loop's step: the same bits
                let (q_step, rates) = step(&g, &sc, &start, now.t, &now.q);
                assert_eq!(
                    (q_step, rates.qd),
                    (next.q, now.qd),
                    "simulation::step at t = {}",
                    now.t
                );
                // the loop evaluates the Euler command's sine in a lane of the joint angles'
                // (fused multiply-adds): the same formula to a few ulp
                let target = sc.command.target(&start, now.t);
                let target_error = (now.target.position - target.position)
                    .amax()
                    .max((now.target.velocity - target.velocity).amax());
                assert!(target_error <= TARGET_TOL, "target at t = {}: {target_error:e}", now.t);
            }
            eprintln!("{integrator:?} {amplitude} {policy:?}: worst |Δq̇|/(κ|q̇|) = {worst:e}");
        }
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
/// ellipse; two sine axes, which the loop evaluates the plain way): the loop's targets
/// equal `Command::target` to the rounding of the sine (`TARGET_TOL`).
#[test]
fn simulated_targets_agree_with_the_command_for_every_kind() {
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
                let target = sc.command.target(&start, s.t);
                let e = (s.target.position - target.position)
                    .amax()
                    .max((s.target.velocity - target.velocity).amax());
                assert!(e <= TARGET_TOL, "{integrator:?} kind {kind} at t = {}: {e:e}", s.t);
            }
        }
    }
}
