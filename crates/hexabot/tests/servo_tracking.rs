//! Servo tracking of a leg experiment against independent sources: the reference's q̈ by
//! central differences against a hand-differentiated q(t), the IK reference's forward
//! kinematics against the commanded path, and inverse-then-forward dynamics (open-loop
//! inverse-dynamics torque reproduces the reference it was computed from).

use hexabot::control::command::{Command, Plane};
use hexabot::control::experiment::{simulate, Scenario};
use hexabot::control::servo_tracking::{resolved_rate_targets, track, Reference, TrackingError, TrackingSettings};
use hexabot::dynamics::{Actuator, Integrator};
use hexabot::LegModel;
use nalgebra::Vector3;

/// Central differences of q̇ at dt = 1 ms: truncation dt²/6·|q⁗| ≤ 1e-6/6·16 ≈ 3e-6 rad/s²
/// for the q(t) below (|q⁗| ≤ 16 rad/s⁴); 1e-5 with margin.
const CENTRAL_TOL: f64 = 1e-5;
/// One-sided differences at the ends: dt/2·|q⃛| ≤ 5e-4·8 = 4e-3 rad/s².
const END_TOL: f64 = 5e-3;
/// The IK reference's FK against the commanded path, m: a closed-form IK round trip.
const IK_FK_TOL_M: f64 = 1e-10;
/// Open-loop inverse dynamics along the IK reference, 0.5 s, RK4 (the bound derived in
/// tests/ik_reference.rs: linear interpolation between samples grown by the unstable
/// modes of the leg under gravity), m.
const ID_FD_FOOT_TOL_M: f64 = 1e-6;

fn seed_q0() -> Vector3<f64> {
    Vector3::new(30f64.to_radians(), 20f64.to_radians(), -110f64.to_radians())
}

/// The embedded ellipse-step on the seed leg for `duration` s: radii 40 mm (x) and 20 mm
/// (z), period 2 s, starting at the foot.
fn ellipse_scenario(leg: &LegModel, duration: f64) -> Scenario {
    let start = leg.geometry().unwrap().foot_position(&seed_q0());
    let mut s = Scenario::seed(0.07, hexabot::integrate::Integrator::Rk4);
    s.duration = duration;
    s.command = Command::Ellipse {
        centre: start - Vector3::new(0.04, 0.0, 0.0),
        radii: [0.04, 0.02],
        plane: Plane::Xz,
        period: 2.0,
    };
    s
}

#[test]
fn resolved_rate_reference_acceleration_is_the_derivative_of_its_rate() {
    let leg = LegModel::seed_default();
    let mut s = Scenario::seed(0.07, hexabot::integrate::Integrator::Rk4);
    s.duration = 0.5;
    let mut run = simulate(leg.geometry().unwrap(), &s).unwrap().samples;
    // q(t) = (sin 2t, cos t, t³/3): q̇ = (2 cos 2t, −sin t, t²), q̈ = (−4 sin 2t, −cos t, 2t)
    for smp in &mut run {
        let t = smp.t;
        smp.q = Vector3::new((2.0 * t).sin(), t.cos(), t * t * t / 3.0);
        smp.qd = Vector3::new(2.0 * (2.0 * t).cos(), -t.sin(), t * t);
    }
    let targets = resolved_rate_targets(&run, s.dt);
    assert_eq!(targets.len(), run.len());
    let last = run.len() - 1;
    for (k, (tg, smp)) in targets.iter().zip(&run).enumerate() {
        let t = smp.t;
        let qdd = Vector3::new(-4.0 * (2.0 * t).sin(), -t.cos(), 2.0 * t);
        let tol = if k == 0 || k == last { END_TOL } else { CENTRAL_TOL };
        assert!((tg.qdd - qdd).amax() < tol, "t = {t}: {} vs {qdd}", tg.qdd);
        assert_eq!((tg.q, tg.qd), (smp.q, smp.qd));
    }
}

#[test]
fn ik_reference_follows_the_commanded_path_and_open_loop_torque_reproduces_it() {
    let leg = LegModel::seed_default();
    let g = *leg.geometry().unwrap();
    let s = ellipse_scenario(&leg, 0.5);
    let run = simulate(&g, &s).unwrap().samples;
    let settings = TrackingSettings {
        integrator: Integrator::Rk4,
        actuator: Actuator::IdealTorque,
        reference: Reference::Ik,
    };
    let r = track(&leg, &s, &run, &settings).unwrap();
    assert_eq!(r.samples.len(), run.len());
    let start = g.foot_position(&s.q0);
    for smp in &r.samples {
        let path = s.command.target(&start, smp.t).position;
        assert!(
            (g.foot_position(&smp.q_ref) - path).norm() < IK_FK_TOL_M,
            "t = {}",
            smp.t
        );
    }
    let ik = r.ik.expect("the IK reference reports its branch");
    assert!(ik.start_offset < IK_FK_TOL_M); // the ellipse starts at the foot
    assert!(
        r.summary.max_foot_error < ID_FD_FOOT_TOL_M,
        "{} m",
        r.summary.max_foot_error
    );
}

#[test]
fn resolved_rate_tracking_follows_the_kinematic_run() {
    let leg = LegModel::seed_default();
    let mut s = Scenario::seed(0.07, hexabot::integrate::Integrator::Rk4);
    s.duration = 0.5;
    let run = simulate(leg.geometry().unwrap(), &s).unwrap().samples;
    let settings = TrackingSettings {
        integrator: Integrator::Rk4,
        actuator: Actuator::IdealTorque,
        reference: Reference::ResolvedRate,
    };
    let r = track(&leg, &s, &run, &settings).unwrap();
    assert!(r.ik.is_none());
    for (smp, k) in r.samples.iter().zip(&run) {
        assert_eq!(smp.q_ref, k.q);
    }
}

#[test]
fn ik_reference_needs_a_foot_path() {
    let leg = LegModel::seed_default();
    let s = Scenario::seed(0.07, hexabot::integrate::Integrator::Rk4);
    let settings = TrackingSettings {
        integrator: Integrator::Rk4,
        actuator: Actuator::Passive,
        reference: Reference::Ik,
    };
    let e = track(&leg, &s, &[], &settings).unwrap_err();
    assert_eq!(e, TrackingError::NotAFootPath { command: "velocity" });
    assert_eq!(Reference::Ik.check(&s.command), Err(e));
}

#[test]
fn actuator_kind_names_the_variant_and_its_gains() {
    let inf = f64::INFINITY;
    let all = [
        Actuator::Passive,
        Actuator::IdealTorque,
        Actuator::PositionServo {
            stiffness: 1.0,
            damping: 1.0,
            torque_limit: 1.0,
        },
        Actuator::VelocityServo {
            gain: 1.0,
            torque_limit: inf,
        },
        Actuator::PdGravity {
            stiffness: 1.0,
            damping: 1.0,
            torque_limit: 1.0,
        },
        Actuator::ComputedTorque {
            kp: 1.0,
            kd: 1.0,
            torque_limit: 1.0,
        },
    ];
    for a in all {
        let kind = a.kind();
        // the derived Debug text of the variant is the independent source of its fields
        let debug = format!("{a:?}");
        let camel: String = kind
            .as_str()
            .split('_')
            .map(|w| w[..1].to_uppercase() + &w[1..])
            .collect();
        assert!(debug.starts_with(&camel), "{debug} vs {}", kind.as_str());
        for g in kind.gains() {
            assert!(debug.contains(&format!("{g}: ")), "{debug} lacks {g}");
        }
        let fields = debug.matches(": ").count();
        assert_eq!(
            fields,
            kind.gains().len() + usize::from(kind.has_torque_limit()),
            "{debug}"
        );
    }
}
