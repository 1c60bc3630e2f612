//! Dynamics benchmarks on the default leg: `cargo bench -p hexabot --bench dynamics`.
//!
//! Baselines in the same run: RNEA written with dense 6×6 nalgebra matrices (the
//! textbook spatial algebra without the 3 + 3 structure), the mass matrix as N RNEA calls
//! (one per unit acceleration), forward dynamics as CRBA + RNEA bias + Cholesky, and the
//! recursive algorithms on the same leg (`Multibody::recursive_only`, the path every
//! chain without the report's structure takes).
//!
//! The per-call benchmarks fix divan's sample size at [`PER_CALL`] calls: left to itself
//! divan sometimes calibrated on a cold first call and timed single calls (iters = 100),
//! so that a ~60 ns call read as ~110 ns of timer overhead.

use divan::black_box;
use hexabot::dynamics::spatial::{hat, Transform};
use hexabot::dynamics::{
    aba, crba, gravity_torques, rnea, servo_sim, simulate, Actuator, Integrator, JointTarget, Multibody, SimSettings,
};
use hexabot::LegModel;
use nalgebra::{Matrix3, Matrix6, Vector3, Vector6};

fn main() {
    divan::main();
}

/// Calls per timed sample of the per-call benchmarks (100 samples, so 40 000 calls).
const PER_CALL: u32 = 400;

fn setup() -> (LegModel, Multibody<3>) {
    let leg = LegModel::seed_default();
    let mb = Multibody::<3>::new(&leg).expect("default leg has inertias");
    (leg, mb)
}

const Q: Vector3<f64> = Vector3::new(0.5, 0.35, -1.9);
const QD: Vector3<f64> = Vector3::new(1.0, -0.5, 2.0);
const QDD: Vector3<f64> = Vector3::new(3.0, 1.0, -2.0);

#[divan::bench(sample_size = PER_CALL)]
fn rnea_default_leg(b: divan::Bencher) {
    let (_, mb) = setup();
    b.bench(|| rnea(&mb, black_box(&Q), black_box(&QD), black_box(&QDD)));
}

#[divan::bench(sample_size = PER_CALL)]
fn crba_mass_matrix(b: divan::Bencher) {
    let (_, mb) = setup();
    b.bench(|| crba(&mb, black_box(&Q)));
}

#[divan::bench(sample_size = PER_CALL)]
fn aba_forward_dynamics(b: divan::Bencher) {
    let (_, mb) = setup();
    let tau = Vector3::new(0.1, 0.5, -0.2);
    b.bench(|| aba(&mb, black_box(&Q), black_box(&QD), black_box(&tau)));
}

#[divan::bench(sample_size = PER_CALL)]
fn gravity_torques_default_leg(b: divan::Bencher) {
    let (_, mb) = setup();
    b.bench(|| gravity_torques(&mb, black_box(&Q)));
}

const SERVO: Actuator = Actuator::PositionServo {
    stiffness: 8.0,
    damping: 0.15,
    torque_limit: 1.5,
};

#[divan::bench(sample_size = PER_CALL)]
fn rk4_step_with_servos(b: divan::Bencher) {
    let (_, mb) = setup();
    let r = JointTarget {
        q: Q + Vector3::new(0.01, 0.02, -0.01),
        qd: QD,
        qdd: QDD,
    };
    b.bench(|| {
        servo_sim::step(
            &mb,
            Integrator::Rk4,
            &SERVO,
            1e-3,
            black_box(&Q),
            black_box(&QD),
            &r,
            &r,
        )
    });
}

#[divan::bench(sample_size = PER_CALL)]
fn semi_implicit_euler_step_with_servos(b: divan::Bencher) {
    let (_, mb) = setup();
    let r = JointTarget {
        q: Q + Vector3::new(0.01, 0.02, -0.01),
        qd: QD,
        qdd: QDD,
    };
    b.bench(|| {
        servo_sim::step(
            &mb,
            Integrator::SemiImplicitEuler,
            &SERVO,
            1e-3,
            black_box(&Q),
            black_box(&QD),
            &r,
            &r,
        )
    });
}

/// The seed's kinematic reference: q̇ = J⁻¹ (A sin ωt, 0, 0) from (30°, 20°, −110°),
/// ω = π/2 rad/s, 4 s at 1 ms (RK4 on the resolved rate; setup, not timed).
fn seed_reference(leg: &LegModel, amplitude: f64) -> Vec<JointTarget<3>> {
    let g = *leg.geometry().expect("seed structure");
    let omega = std::f64::consts::FRAC_PI_2;
    let rate = |q: &Vector3<f64>, t: f64| {
        let v = Vector3::new(amplitude * (omega * t).sin(), 0.0, 0.0);
        g.position_jacobian(q).lu().solve(&v).unwrap_or_else(Vector3::zeros)
    };
    let dt = 1e-3;
    let mut q = Vector3::new(30f64.to_radians(), 20f64.to_radians(), -110f64.to_radians());
    let mut out = Vec::with_capacity(4001);
    for k in 0..=4000 {
        let t = k as f64 * dt;
        let qd = rate(&q, t);
        out.push(JointTarget {
            q,
            qd,
            qdd: Vector3::zeros(),
        });
        let k1 = qd;
        let k2 = rate(&(q + k1 * dt / 2.0), t + dt / 2.0);
        let k3 = rate(&(q + k2 * dt / 2.0), t + dt / 2.0);
        let k4 = rate(&(q + k3 * dt), t + dt);
        q += (k1 + k2 * 2.0 + k3 * 2.0 + k4) * (dt / 6.0);
    }
    out
}

#[divan::bench(args = [0.070, 0.150])]
fn servo_scenario_4s_at_1ms_rk4(b: divan::Bencher, amplitude_m_per_s: f64) {
    let (leg, mb) = setup();
    let reference = seed_reference(&leg, amplitude_m_per_s);
    let settings = SimSettings {
        dt: 1e-3,
        integrator: Integrator::Rk4,
        actuator: SERVO,
    };
    let q0 = reference[0].q;
    b.bench(|| simulate(&leg, &mb, &settings, black_box(&reference), &q0, &Vector3::zeros()).map(|(_, s)| s));
}

// ---- baselines ----

fn x6(t: &Transform) -> Matrix6<f64> {
    // child_from_parent motion transform [[Rᵀ, 0], [−Rᵀ p̂, Rᵀ]]
    let rt = t.rotation.transpose();
    let mut x = Matrix6::zeros();
    x.fixed_view_mut::<3, 3>(0, 0).copy_from(&rt);
    x.fixed_view_mut::<3, 3>(3, 3).copy_from(&rt);
    x.fixed_view_mut::<3, 3>(3, 0).copy_from(&(-rt * hat(&t.translation)));
    x
}

fn cross_m(v: &Vector6<f64>) -> Matrix6<f64> {
    let (w, u) = (Vector3::new(v[0], v[1], v[2]), Vector3::new(v[3], v[4], v[5]));
    let mut m = Matrix6::zeros();
    m.fixed_view_mut::<3, 3>(0, 0).copy_from(&hat(&w));
    m.fixed_view_mut::<3, 3>(3, 3).copy_from(&hat(&w));
    m.fixed_view_mut::<3, 3>(3, 0).copy_from(&hat(&u));
    m
}

fn dense_rnea(mb: &Multibody<3>, q: &Vector3<f64>, qd: &Vector3<f64>, qdd: &Vector3<f64>) -> Vector3<f64> {
    let x = mb.joint_transforms(q);
    let s = Vector6::new(0.0, 0.0, 1.0, 0.0, 0.0, 0.0);
    let inertia: Vec<Matrix6<f64>> = mb
        .bodies()
        .iter()
        .map(|b| {
            let i = &b.inertia;
            let mut m = Matrix6::zeros();
            m.fixed_view_mut::<3, 3>(0, 0).copy_from(&i.rot);
            m.fixed_view_mut::<3, 3>(0, 3).copy_from(&hat(&i.h));
            m.fixed_view_mut::<3, 3>(3, 0).copy_from(&hat(&i.h).transpose());
            m.fixed_view_mut::<3, 3>(3, 3)
                .copy_from(&(Matrix3::identity() * i.mass));
            m
        })
        .collect();
    let g = mb.gravity();
    let mut v = Vector6::zeros();
    let mut a = Vector6::new(0.0, 0.0, 0.0, -g.x, -g.y, -g.z);
    let mut f = [Vector6::zeros(); 3];
    let xs: Vec<Matrix6<f64>> = x.iter().map(x6).collect();
    for i in 0..3 {
        v = xs[i] * v + s * qd[i];
        a = xs[i] * a + s * qdd[i] + cross_m(&v) * s * qd[i];
        f[i] = inertia[i] * a - cross_m(&v).transpose() * inertia[i] * v;
    }
    let mut tau = Vector3::zeros();
    for i in (0..3).rev() {
        tau[i] = s.dot(&f[i]);
        if i > 0 {
            let up = xs[i].transpose() * f[i];
            f[i - 1] += up;
        }
    }
    tau
}

#[divan::bench(sample_size = PER_CALL)]
fn baseline_rnea_dense_6x6(b: divan::Bencher) {
    let (_, mb) = setup();
    b.bench(|| dense_rnea(&mb, black_box(&Q), black_box(&QD), black_box(&QDD)));
}

#[divan::bench(sample_size = PER_CALL)]
fn baseline_rnea_recursive_only(b: divan::Bencher) {
    let mb = setup().1.recursive_only();
    b.bench(|| rnea(&mb, black_box(&Q), black_box(&QD), black_box(&QDD)));
}

#[divan::bench(sample_size = PER_CALL)]
fn baseline_aba_recursive_only(b: divan::Bencher) {
    let mb = setup().1.recursive_only();
    let tau = Vector3::new(0.1, 0.5, -0.2);
    b.bench(|| aba(&mb, black_box(&Q), black_box(&QD), black_box(&tau)));
}

#[divan::bench(sample_size = PER_CALL)]
fn baseline_mass_matrix_by_rnea_columns(b: divan::Bencher) {
    let (_, mb) = setup();
    b.bench(|| {
        let q = black_box(&Q);
        let z = Vector3::zeros();
        let g = rnea(&mb, q, &z, &z);
        nalgebra::Matrix3::from_columns(&[
            rnea(&mb, q, &z, &Vector3::x()) - g,
            rnea(&mb, q, &z, &Vector3::y()) - g,
            rnea(&mb, q, &z, &Vector3::z()) - g,
        ])
    });
}

#[divan::bench(sample_size = PER_CALL)]
fn baseline_forward_dynamics_crba_cholesky(b: divan::Bencher) {
    let (_, mb) = setup();
    let tau = Vector3::new(0.1, 0.5, -0.2);
    b.bench(|| {
        let (q, qd) = (black_box(&Q), black_box(&QD));
        let bias = rnea(&mb, q, qd, &Vector3::zeros());
        crba(&mb, q).cholesky().map(|c| c.solve(&(tau - bias)))
    });
}

// ---- the IK reference of a foot path (issue 5, item 3) ----

/// The embedded `ellipse-step-servo` path: radii 40 mm (x), 20 mm (z), period 2 s, from
/// the seed start; 4 s at 1 ms = 4001 samples.
fn ellipse_step_path() -> (LegModel, hexabot::control::command::Command, Vector3<f64>) {
    let leg = LegModel::seed_default();
    let q0 = Vector3::new(30f64.to_radians(), 20f64.to_radians(), -110f64.to_radians());
    let start = leg.geometry().expect("seed structure").foot_position(&q0);
    let cmd = hexabot::control::command::Command::Ellipse {
        centre: start - Vector3::new(0.04, 0.0, 0.0),
        radii: [0.04, 0.02],
        plane: hexabot::control::command::Plane::Xz,
        period: 2.0,
    };
    (leg, cmd, q0)
}

/// q_ref, q̇_ref, q̈_ref by the analytic IK at all 4001 samples of the ellipse step.
#[divan::bench]
fn ik_reference_ellipse_4s_at_1ms(b: divan::Bencher) {
    use hexabot::ik::reference::{ik_reference, IkReferenceSettings};
    let (leg, cmd, q0) = ellipse_step_path();
    let settings = IkReferenceSettings {
        dt: 1e-3,
        samples: 4001,
        det_threshold: 1e-4,
    };
    b.bench(|| ik_reference(&leg, black_box(&cmd), &q0, &settings).map(|r| r.targets.len()));
}

/// Peer in the same run: the resolved-rate reference of the same path (open loop, RK4,
/// the kinematic run `simulate` tracks with `reference = "resolved_rate"`).
#[divan::bench]
fn peer_resolved_rate_ellipse_4s_at_1ms_rk4(b: divan::Bencher) {
    use hexabot::control::experiment::{simulate as kinematic, Scenario};
    let (leg, cmd, q0) = ellipse_step_path();
    let g = *leg.geometry().expect("seed structure");
    let sc = Scenario {
        q0,
        command: cmd,
        ..Scenario::seed(0.0, hexabot::integrate::Integrator::Rk4)
    };
    b.bench(|| kinematic(&g, black_box(&sc)).map(|r| r.samples.len()));
}
