//! Dynamics against independent sources: identities (ABA∘RNEA = id, M = RNEA of unit
//! accelerations, T = ½ q̇ᵀ M q̇, g = ∂V/∂q, Coriolis from the Christoffel symbols of M
//! by central differences), closed forms derived by hand (the seed leg's gravity torques,
//! the pendulum), and conservation of energy of a passive leg under RK4.

use hexabot::dynamics::actuator::ActuatorError;
use hexabot::dynamics::{
    self, aba, coriolis_torques, crba, gravity_torques, kinetic_energy, potential_energy, rnea, servo_sim, simulate,
    Actuator, Integrator, JointTarget, Multibody, SimSettings,
};
use hexabot::model::{seed_inertia, seed_lengths, seed_spec};
use hexabot::{DhFrame, Inertial, JointFriction, JointKind, LegModel, LegSpec, ModelError};
use nalgebra::{DMatrix, DVector, Matrix3, Rotation3, Vector3};
use proptest::prelude::*;
use std::f64::consts::{FRAC_PI_2, PI};

/// ABA∘RNEA round trip: both are O(10²) flops on torques ~1 N·m and inertias ~1e-4 kg·m²,
/// so q̈ ~1e2 rad/s² comes back to ~1e-13 relative; 1e-8 leaves room for ill-conditioned
/// random chains (condition numbers of M up to ~1e4).
const ROUND_TRIP_RTOL: f64 = 1e-8;
/// Two exact algorithms for the same matrix (CRBA vs RNEA columns): rounding only.
const EXACT_RTOL: f64 = 1e-10;
/// Central differences with h = 1e-6: truncation ~h²·|∂³| ≈ 1e-12, rounding ~eps·|M|/h ≈ 1e-10·|M|.
const FD_STEP: f64 = 1e-6;
const FD_RTOL: f64 = 1e-6;
/// Closed forms against the DH-built model: rounding of a few products (N·m ~0.05).
const CLOSED_FORM_TOL: f64 = 1e-12;
/// RK4 at dt = 1 ms over 10 s of a passive leg swinging through large angles (E0 ≈ 0.034 J):
/// local error ~dt⁵·|q⁽⁵⁾| per step, measured max |E − E0| ≈ 1.7e-8 J (5e-7 of E0). The
/// bound, 1e-7 J (3e-6 of E0), keeps a factor ~6 of margin across platforms' libm.
const RK4_ENERGY_DRIFT_J: f64 = 1e-7;

fn seed() -> (LegModel, Multibody<3>) {
    let leg = LegModel::seed_default();
    let mb = Multibody::<3>::new(&leg).unwrap();
    (leg, mb)
}

fn seed_without_gravity() -> Multibody<3> {
    let mut spec = seed_spec(seed_lengths::R0, seed_lengths::L1, seed_lengths::L2, seed_lengths::L3);
    spec.gravity = Vector3::zeros();
    Multibody::<3>::new(&LegModel::new(spec).unwrap()).unwrap()
}

fn v3(a: [f64; 3]) -> Vector3<f64> {
    Vector3::from(a)
}

fn rel_err(a: &DVector<f64>, b: &DVector<f64>) -> f64 {
    (a - b).norm() / (1.0 + b.norm())
}

/// A random chain: 1–6 rows, revolute, prismatic and fixed mixed, every row with a
/// random rotated box inertia, random friction and armature on the joints.
#[derive(Debug, Clone)]
struct RandomRow {
    kind: u8,
    dh: [f64; 4],
    mass: f64,
    ext: [f64; 3],
    com: [f64; 3],
    rot: [f64; 3],
    friction: [f64; 2],
    armature: f64,
}

fn random_row() -> impl Strategy<Value = RandomRow> {
    (
        0u8..5,
        [-0.2..0.2f64, -PI..PI, -0.2..0.2f64, -PI..PI],
        0.01..1.0f64,
        [0.005..0.2f64, 0.005..0.2f64, 0.005..0.2f64],
        [-0.1..0.1f64, -0.1..0.1f64, -0.1..0.1f64],
        [-PI..PI, -PI..PI, -PI..PI],
        [0.0..0.05f64, 0.0..0.05f64],
        0.0..1e-3f64,
    )
        .prop_map(|(kind, dh, mass, ext, com, rot, friction, armature)| RandomRow {
            kind,
            dh,
            mass,
            ext,
            com,
            rot,
            friction,
            armature,
        })
}

fn chain_from(rows: &[RandomRow]) -> LegModel {
    let mut frames = Vec::new();
    for (i, r) in rows.iter().enumerate() {
        // kinds 0–1 revolute, 2–3 prismatic, 4 fixed; the first row always moves
        let joint = match (i, r.kind) {
            (0, k) if k >= 4 => JointKind::Revolute,
            (_, 0 | 1) => JointKind::Revolute,
            (_, 2 | 3) => JointKind::Prismatic,
            _ => JointKind::Fixed,
        };
        let boxed = Inertial::solid_box(r.mass, v3(r.ext), v3(r.com)).unwrap();
        let rot = Rotation3::from_euler_angles(r.rot[0], r.rot[1], r.rot[2]).into_inner();
        let tensor = rot * boxed.inertia_com() * rot.transpose();
        let moving = joint.is_joint();
        frames.push(DhFrame {
            name: format!("f{i}"),
            joint,
            d: r.dh[0],
            alpha: r.dh[1],
            r: r.dh[2],
            theta: r.dh[3],
            limits: None,
            inertial: Some(Inertial::new(r.mass, v3(r.com), tensor).unwrap()),
            friction: if moving {
                JointFriction {
                    viscous: r.friction[0],
                    coulomb: r.friction[1],
                }
            } else {
                JointFriction::default()
            },
            armature: if moving { r.armature } else { 0.0 },
        });
    }
    LegModel::new(LegSpec {
        name: "random".into(),
        frames,
        gravity: Vector3::new(0.3, -1.0, -9.81),
    })
    .unwrap()
}

fn state(n: usize, seed: &[f64]) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    let take = |k: usize, scale: f64| {
        (0..n)
            .map(|i| seed[(k * 6 + i) % seed.len()] * scale)
            .collect::<Vec<_>>()
    };
    (take(0, 1.0), take(1, 2.0), take(2, 10.0))
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    /// A multibody built once and used for many calls is the multibody each slice call
    /// builds for itself, and on three joints the fixed-size functions': the same bits.
    #[test]
    fn a_multibody_built_once_gives_the_bits_of_one_built_per_call(rows in prop::collection::vec(random_row(), 1..=dynamics::MAX_DOF),
                                                                   s in prop::collection::vec(-PI..PI, 18)) {
        let model = chain_from(&rows);
        let n = model.dof();
        let (q, qd, qdd) = state(n, &s);
        let mb = dynamics::AnyMultibody::new(&model).unwrap();
        for _ in 0..2 {
            let tau = mb.inverse_dynamics(&model, &q, &qd, &qdd).unwrap();
            prop_assert_eq!(&tau, &dynamics::inverse_dynamics(&model, &q, &qd, &qdd).unwrap());
            let back = mb.forward_dynamics(&model, &q, &qd, tau.as_slice()).unwrap();
            prop_assert_eq!(&back, &dynamics::forward_dynamics(&model, &q, &qd, tau.as_slice()).unwrap());
            prop_assert_eq!(mb.terms(&model, &q, &qd).unwrap(), dynamics::terms(&model, &q, &qd).unwrap());
            if let dynamics::AnyMultibody::Three(m3) = &mb {
                let fixed = rnea(m3, &Vector3::from_column_slice(&q), &Vector3::from_column_slice(&qd), &Vector3::from_column_slice(&qdd));
                prop_assert_eq!(tau.as_slice(), fixed.as_slice());
            }
        }
    }

    #[test]
    fn aba_inverts_rnea_on_random_chains(rows in prop::collection::vec(random_row(), 1..=dynamics::MAX_DOF),
                                         s in prop::collection::vec(-PI..PI, 18)) {
        let model = chain_from(&rows);
        let n = model.dof();
        let (q, qd, qdd) = state(n, &s);
        let tau = dynamics::inverse_dynamics(&model, &q, &qd, &qdd).unwrap();
        let back = dynamics::forward_dynamics(&model, &q, &qd, tau.as_slice()).unwrap();
        let qdd = DVector::from_vec(qdd);
        prop_assert!(rel_err(&back, &qdd) < ROUND_TRIP_RTOL, "qdd {qdd} came back as {back}");
    }

    #[test]
    fn mass_matrix_is_spd_and_rnea_of_unit_accelerations(rows in prop::collection::vec(random_row(), 1..=dynamics::MAX_DOF),
                                                        s in prop::collection::vec(-PI..PI, 18)) {
        let model = chain_from(&rows);
        let n = model.dof();
        let (q, _, _) = state(n, &s);
        let zero = vec![0.0; n];
        let terms = dynamics::terms(&model, &q, &zero).unwrap();
        let m = &terms.mass_matrix;
        prop_assert!((m - m.transpose()).abs().max() <= EXACT_RTOL * m.abs().max());
        prop_assert!(m.clone().cholesky().is_some(), "M not positive definite: {m}");
        // column j = τ(q, 0, e_j) − τ(q, 0, 0): removes gravity (friction is zero at q̇ = 0)
        let g = dynamics::inverse_dynamics(&model, &q, &zero, &zero).unwrap();
        prop_assert!(rel_err(&g, &terms.gravity) < EXACT_RTOL);
        for j in 0..n {
            let mut e = zero.clone();
            e[j] = 1.0;
            let col = dynamics::inverse_dynamics(&model, &q, &zero, &e).unwrap() - &g;
            let want = m.column(j).into_owned();
            prop_assert!(rel_err(&col, &want) < EXACT_RTOL, "column {j}: RNEA {col} vs CRBA {want}");
        }
    }

    #[test]
    fn kinetic_energy_is_half_qd_m_qd(rows in prop::collection::vec(random_row(), 1..=dynamics::MAX_DOF),
                                      s in prop::collection::vec(-PI..PI, 18)) {
        let model = chain_from(&rows);
        let (q, qd, _) = state(model.dof(), &s);
        let t = dynamics::terms(&model, &q, &qd).unwrap();
        let qd = DVector::from_vec(qd);
        let quad = 0.5 * (qd.transpose() * &t.mass_matrix * &qd)[0];
        prop_assert!((t.kinetic_energy - quad).abs() <= EXACT_RTOL * (1.0 + quad.abs()));
    }

    #[test]
    fn seed_leg_round_trip_and_energy_identities(q in [-PI..PI, -PI..PI, -PI..PI],
                                                 qd in [-5.0..5.0f64, -5.0..5.0f64, -5.0..5.0f64],
                                                 qdd in [-50.0..50.0f64, -50.0..50.0f64, -50.0..50.0f64]) {
        let (_, mb) = seed();
        let (q, qd, qdd) = (v3(q), v3(qd), v3(qdd));
        let tau = rnea(&mb, &q, &qd, &qdd);
        prop_assert!((aba(&mb, &q, &qd, &tau) - qdd).norm() <= ROUND_TRIP_RTOL * (1.0 + qdd.norm()));
        // τ = M q̈ + C q̇ + g, each term by its own algorithm
        let sum = crba(&mb, &q) * qdd + coriolis_torques(&mb, &q, &qd) + gravity_torques(&mb, &q);
        prop_assert!((sum - tau).norm() <= EXACT_RTOL * (1.0 + tau.norm()));
        // the power identity: q̇ᵀ C q̇ = ½ q̇ᵀ Ṁ q̇ (C q̇ from RNEA, Ṁ by central differences)
        let mdot = (crba(&mb, &(q + qd * FD_STEP)) - crba(&mb, &(q - qd * FD_STEP))) / (2.0 * FD_STEP);
        let lhs = qd.dot(&coriolis_torques(&mb, &q, &qd));
        let rhs = 0.5 * qd.dot(&(mdot * qd));
        prop_assert!((lhs - rhs).abs() <= FD_RTOL * (1.0 + rhs.abs()), "q̇ᵀCq̇ = {lhs}, ½q̇ᵀṀq̇ = {rhs}");
    }

    #[test]
    fn coriolis_matches_christoffel_symbols(q in [-PI..PI, -PI..PI, -PI..PI],
                                            qd in [-5.0..5.0f64, -5.0..5.0f64, -5.0..5.0f64]) {
        // (C q̇)_i = Σ_jk (∂M_ij/∂q_k − ½ ∂M_jk/∂q_i) q̇_j q̇_k, ∂M by central differences
        let (_, mb) = seed();
        let (q, qd) = (v3(q), v3(qd));
        let dm: Vec<_> = (0..3)
            .map(|k| {
                let e = Vector3::ith(k, FD_STEP);
                (crba(&mb, &(q + e)) - crba(&mb, &(q - e))) / (2.0 * FD_STEP)
            })
            .collect();
        let mut want = Vector3::zeros();
        for i in 0..3 {
            for j in 0..3 {
                for k in 0..3 {
                    want[i] += (dm[k][(i, j)] - 0.5 * dm[i][(j, k)]) * qd[j] * qd[k];
                }
            }
        }
        let got = coriolis_torques(&mb, &q, &qd);
        prop_assert!((got - want).norm() <= FD_RTOL * (1.0 + want.norm()), "RNEA {got} vs Christoffel {want}");
    }

    #[test]
    fn gravity_torques_are_the_gradient_of_potential_energy(q in [-PI..PI, -PI..PI, -PI..PI]) {
        let (_, mb) = seed();
        let q = v3(q);
        let fd = Vector3::from_fn(|k, _| {
            let e = Vector3::ith(k, FD_STEP);
            (potential_energy(&mb, &(q + e)) - potential_energy(&mb, &(q - e))) / (2.0 * FD_STEP)
        });
        prop_assert!((gravity_torques(&mb, &q) - fd).norm() <= FD_RTOL * (1.0 + fd.norm()));
    }

    #[test]
    fn seed_gravity_torques_match_the_hand_derived_closed_form(q in [-PI..PI, -PI..PI, -PI..PI]) {
        // V = g0 [m2 (r0 + L2/2 s2) + m3 (r0 + L2 s2 + L3/2 s23)] + const (the coxa's centre
        // stays at height r0; femur and tibia centres at (L/2, 0, 0) of frames 2 and 3, whose
        // heights follow the FK's z row). τ_g = ∂V/∂q:
        use seed_inertia::{FEMUR_KG as M2, TIBIA_KG as M3};
        use seed_lengths::{L2, L3};
        let g0 = 9.81;
        let (c2, c23) = (q[1].cos(), (q[1] + q[2]).cos());
        let want = Vector3::new(
            0.0,
            g0 * (M2 * L2 / 2.0 * c2 + M3 * (L2 * c2 + L3 / 2.0 * c23)),
            g0 * M3 * L3 / 2.0 * c23,
        );
        let (_, mb) = seed();
        let got = gravity_torques(&mb, &v3(q));
        prop_assert!((got - want).norm() < CLOSED_FORM_TOL, "got {got}, closed form {want}");
    }
}

/// One revolute row with alpha = 90° turns about z1 = −y0, horizontal: a pendulum whose
/// centre of mass at (l, 0, 0) in frame 1 sits at l (cos q, 0, sin q) in frame 0.
fn pendulum(mass: f64, l: f64, izz: f64) -> LegModel {
    let inertial = Inertial::new(
        mass,
        Vector3::new(l, 0.0, 0.0),
        Matrix3::from_diagonal(&Vector3::new(izz, izz, izz)),
    )
    .unwrap();
    LegModel::new(LegSpec {
        name: "pendulum".into(),
        frames: vec![DhFrame {
            name: "arm".into(),
            joint: JointKind::Revolute,
            alpha: FRAC_PI_2,
            inertial: Some(inertial),
            ..Default::default()
        }],
        ..Default::default()
    })
    .unwrap()
}

#[test]
fn single_link_matches_the_pendulum() {
    // (I_zz + m l²) q̈ + m g l cos q = τ
    let (m, l, izz, g0) = (0.3, 0.25, 2e-3, 9.81);
    let mb = Multibody::<1>::new(&pendulum(m, l, izz)).unwrap();
    let j = izz + m * l * l;
    for &(q, qd, qdd) in &[(0.0f64, 0.0f64, 0.0f64), (0.7, 2.0, -3.0), (-2.5, -1.0, 10.0)] {
        let (q, qd, qdd) = (
            nalgebra::Vector1::new(q),
            nalgebra::Vector1::new(qd),
            nalgebra::Vector1::new(qdd),
        );
        let want = j * qdd[0] + m * g0 * l * q[0].cos();
        let tau = rnea(&mb, &q, &qd, &qdd)[0];
        assert!((tau - want).abs() < CLOSED_FORM_TOL, "τ = {tau}, closed form {want}");
        assert!((crba(&mb, &q)[(0, 0)] - j).abs() < CLOSED_FORM_TOL);
        let acc = aba(&mb, &q, &qd, &nalgebra::Vector1::new(0.0))[0];
        assert!((acc + m * g0 * l * q[0].cos() / j).abs() < CLOSED_FORM_TOL);
    }
    // small swings about q = −π/2 (hanging) with ω² = m g l / J
    let omega = (m * g0 * l / j).sqrt();
    let amp = 1e-3; // rad: the nonlinearity's error is ~amp³/16 ≈ 6e-11 rad
    let dt = 1e-3;
    let mut q = nalgebra::Vector1::new(-FRAC_PI_2 + amp);
    let mut qd = nalgebra::Vector1::new(0.0);
    let hold = JointTarget { q, qd, qdd: qd };
    let steps = 2000;
    for _ in 0..steps {
        (q, qd) = servo_sim::step(&mb, Integrator::Rk4, &Actuator::Passive, dt, &q, &qd, &hold, &hold);
    }
    let t = steps as f64 * dt;
    let want = -FRAC_PI_2 + amp * (omega * t).cos();
    const SMALL_SWING_TOL: f64 = 1e-9; // rad: amp³ nonlinearity + RK4 error (~1e-12)
    assert!(
        (q[0] - want).abs() < SMALL_SWING_TOL,
        "q(2 s) = {}, linear pendulum {want}",
        q[0]
    );
}

#[test]
fn passive_leg_conserves_energy_under_rk4_for_10_s() {
    let (leg, mb) = seed();
    let q0 = Vector3::new(30f64.to_radians(), 20f64.to_radians(), -110f64.to_radians());
    let qd0 = Vector3::new(1.0, -2.0, 3.0);
    let settings = SimSettings {
        dt: 1e-3,
        integrator: Integrator::Rk4,
        actuator: Actuator::Passive,
    };
    let hold = JointTarget {
        q: q0,
        qd: Vector3::zeros(),
        qdd: Vector3::zeros(),
    };
    let (samples, summary) = simulate(&leg, &mb, &settings, &vec![hold; 10_001], &q0, &qd0).unwrap();
    let e0 = samples[0].kinetic + samples[0].potential;
    assert!(e0 > 0.0);
    assert!(
        summary.max_energy_change < RK4_ENERGY_DRIFT_J,
        "energy drift {} J over 10 s (E0 = {e0} J)",
        summary.max_energy_change
    );
    // the leg really moved: a large swing, not a near-rest trajectory
    let spread = samples.iter().map(|s| s.q[2]).fold(f64::NEG_INFINITY, f64::max)
        - samples.iter().map(|s| s.q[2]).fold(f64::INFINITY, f64::min);
    assert!(spread > 1.0, "tibia joint range {spread} rad");
}

#[test]
fn rk4_and_semi_implicit_euler_converge_at_their_orders() {
    // halving dt divides the endpoint error by ~16 for RK4, ~2 for Euler (reference: RK4 at dt/8;
    // at dt = 4 ms the observed RK4 order is still pre-asymptotic, ≈ 4.7)
    let (_, mb) = seed();
    let q0 = Vector3::new(0.3, 0.2, -1.5);
    let qd0 = Vector3::new(0.5, -1.0, 1.0);
    let run = |integrator, dt: f64, t_end: f64| {
        let (mut q, mut qd) = (q0, qd0);
        let hold = JointTarget {
            q: q0,
            qd: qd0,
            qdd: qd0,
        };
        for _ in 0..(t_end / dt).round() as usize {
            (q, qd) = servo_sim::step(&mb, integrator, &Actuator::Passive, dt, &q, &qd, &hold, &hold);
        }
        (q, qd)
    };
    let (t_end, dt) = (0.2, 4e-3);
    let reference = run(Integrator::Rk4, dt / 8.0, t_end).0;
    let e1 = (run(Integrator::Rk4, dt, t_end).0 - reference).norm();
    let e2 = (run(Integrator::Rk4, dt / 2.0, t_end).0 - reference).norm();
    let order = (e1 / e2).log2();
    assert!(
        order > 3.5 && order < 5.0,
        "RK4 observed order {order} (errors {e1}, {e2})"
    );
    let s1 = (run(Integrator::SemiImplicitEuler, dt / 8.0, t_end).0 - reference).norm();
    let s2 = (run(Integrator::SemiImplicitEuler, dt / 16.0, t_end).0 - reference).norm();
    let order = (s1 / s2).log2();
    assert!(order > 0.8 && order < 1.3, "semi-implicit Euler observed order {order}");
}

#[test]
fn mass_on_a_fixed_frame_equals_the_same_mass_on_its_parent_link() {
    // a 20 g point mass at the foot frame (fixed row) vs the same mass at (L3, 0, 0) of
    // the tibia's frame: the bodies must be the same
    use seed_lengths::*;
    let point = |com| Inertial::new(0.020, com, Matrix3::zeros()).unwrap();
    let mut on_foot = seed_spec(R0, L1, L2, L3);
    on_foot.frames[3].inertial = Some(point(Vector3::zeros()));
    let mut on_tibia = seed_spec(R0, L1, L2, L3);
    let tibia = on_tibia.frames[2].inertial.unwrap();
    let merged = |a: Inertial| {
        // both point-mass-plus-box combinations written as one inertial in frame 3
        let (m1, c1) = (a.mass(), a.com());
        let (m2, c2) = (0.020, Vector3::new(L3, 0.0, 0.0));
        let c = (c1 * m1 + c2 * m2) / (m1 + m2);
        let shift = |m: f64, d: Vector3<f64>| (Matrix3::identity() * d.norm_squared() - d * d.transpose()) * m;
        Inertial::new(m1 + m2, c, a.inertia_com() + shift(m1, c1 - c) + shift(m2, c2 - c)).unwrap()
    };
    on_tibia.frames[2].inertial = Some(merged(tibia));
    let a = Multibody::<3>::new(&LegModel::new(on_foot).unwrap()).unwrap();
    let b = Multibody::<3>::new(&LegModel::new(on_tibia).unwrap()).unwrap();
    let q = Vector3::new(0.4, -0.3, 1.2);
    let (ma, mb_) = (crba(&a, &q), crba(&b, &q));
    assert!((ma - mb_).abs().max() < EXACT_RTOL * ma.abs().max(), "{ma} vs {mb_}");
    assert!((gravity_torques(&a, &q) - gravity_torques(&b, &q)).norm() < CLOSED_FORM_TOL);
}

#[test]
fn kinematics_only_leg_has_no_dynamics_and_says_which_joint() {
    use seed_lengths::*;
    let mut spec = seed_spec(R0, L1, L2, L3);
    spec.frames[1].inertial = None;
    let err = Multibody::<3>::new(&LegModel::new(spec).unwrap()).unwrap_err();
    assert!(matches!(err, ModelError::NoInertia { joint: 2, .. }), "{err}");
    // an armature alone is enough
    let mut spec = seed_spec(R0, L1, L2, L3);
    spec.frames[1].inertial = None;
    spec.frames[1].armature = 1e-5;
    assert!(Multibody::<3>::new(&LegModel::new(spec).unwrap()).is_ok());
}

#[test]
fn invalid_inertials_and_joint_parameters_are_rejected_with_numbers() {
    use hexabot::InertialProblem;
    assert!(matches!(
        Inertial::new(-0.1, Vector3::zeros(), Matrix3::zeros()),
        Err(InertialProblem::Mass { mass }) if mass == -0.1
    ));
    let not_psd = Matrix3::new(1e-4, 2e-4, 0.0, 2e-4, 1e-4, 0.0, 0.0, 0.0, 1e-4);
    assert!(matches!(
        Inertial::new(0.1, Vector3::zeros(), not_psd),
        Err(InertialProblem::NotPositive { .. })
    ));
    let triangle = Matrix3::from_diagonal(&Vector3::new(1e-4, 1e-4, 3e-4));
    assert!(matches!(
        Inertial::new(0.1, Vector3::zeros(), triangle),
        Err(InertialProblem::Triangle { .. })
    ));
    use seed_lengths::*;
    let mut spec = seed_spec(R0, L1, L2, L3);
    spec.frames[3].armature = 1e-4;
    assert!(matches!(
        LegModel::new(spec),
        Err(ModelError::JointParameterOnFixed { frame: 4, .. })
    ));
    let mut spec = seed_spec(R0, L1, L2, L3);
    spec.frames[0].friction.viscous = -1.0;
    assert!(matches!(
        LegModel::new(spec),
        Err(ModelError::NegativeJointParameter {
            field: "friction_viscous",
            ..
        })
    ));
    let mut spec = seed_spec(R0, L1, L2, L3);
    spec.gravity.z = f64::NAN;
    assert!(matches!(LegModel::new(spec), Err(ModelError::NonFiniteGravity { .. })));
}

#[test]
fn friction_and_armature_enter_inverse_and_forward_dynamics() {
    use seed_lengths::*;
    let mut spec = seed_spec(R0, L1, L2, L3);
    for f in &mut spec.frames[..3] {
        f.friction = JointFriction {
            viscous: 0.01,
            coulomb: 0.02,
        };
        f.armature = 2e-5;
    }
    let rough = Multibody::<3>::new(&LegModel::new(spec).unwrap()).unwrap();
    let (_, smooth) = seed();
    let (q, qd, qdd) = (
        Vector3::new(0.1, 0.2, -1.0),
        Vector3::new(1.0, -2.0, 0.5),
        Vector3::new(3.0, 1.0, -4.0),
    );
    // τ_rough − τ_smooth = armature q̈ + b q̇ + c tanh(q̇/ε)
    let extra = rnea(&rough, &q, &qd, &qdd) - rnea(&smooth, &q, &qd, &qdd);
    let want = Vector3::from_fn(|i, _| {
        2e-5 * qdd[i] + 0.01 * qd[i] + 0.02 * (qd[i] / hexabot::model::inertia::COULOMB_SMOOTHING).tanh()
    });
    assert!((extra - want).norm() < CLOSED_FORM_TOL, "{extra} vs {want}");
    let back = aba(&rough, &q, &qd, &rnea(&rough, &q, &qd, &qdd));
    assert!((back - qdd).norm() < ROUND_TRIP_RTOL * qdd.norm());
}

#[test]
fn mass_matrix_without_gravity_is_rnea_of_unit_accelerations() {
    let mb = seed_without_gravity();
    let q = Vector3::new(-0.7, 1.1, -2.0);
    let m = crba(&mb, &q);
    for j in 0..3 {
        let col = rnea(&mb, &q, &Vector3::zeros(), &Vector3::ith(j, 1.0));
        assert!((col - m.column(j)).norm() < EXACT_RTOL * m.norm());
    }
    assert!(kinetic_energy(&mb, &q, &Vector3::zeros()) == 0.0);
    let _ = DMatrix::<f64>::zeros(1, 1);
}

#[test]
fn computed_torque_tracks_exactly_and_pd_gravity_holds_still() {
    let (leg, mb) = seed();
    // a smooth reference q_ref(t) = q0 + a sin(2t), with its exact derivatives
    let q0 = Vector3::new(0.5, 0.35, -1.9);
    let a = Vector3::new(0.3, 0.2, -0.4);
    let dt = 1e-3;
    let reference: Vec<_> = (0..=1000)
        .map(|k| {
            let t = k as f64 * dt;
            JointTarget {
                q: q0 + a * (2.0 * t).sin(),
                qd: a * 2.0 * (2.0 * t).cos(),
                qdd: -a * 4.0 * (2.0 * t).sin(),
            }
        })
        .collect();
    let ct = SimSettings {
        dt,
        integrator: Integrator::Rk4,
        actuator: Actuator::ComputedTorque {
            kp: 400.0,
            kd: 40.0,
            torque_limit: f64::INFINITY,
        },
    };
    let (_, summary) = simulate(&leg, &mb, &ct, &reference, &q0, &reference[0].qd).unwrap();
    // exact model: the error stays at the integrator's level (the reference is linearly
    // interpolated inside a step: ~dt²/8·|q⃛| ≈ 1e-7 rad of stage error, damped by kd)
    const CT_TRACKING_TOL_M: f64 = 1e-6;
    assert!(
        summary.max_foot_error < CT_TRACKING_TOL_M,
        "computed torque foot error {} m",
        summary.max_foot_error
    );
    assert_eq!(summary.time_saturated, 0.0);
    // PD + gravity compensation started at rest on the target stays there exactly
    let hold = JointTarget {
        q: q0,
        qd: Vector3::zeros(),
        qdd: Vector3::zeros(),
    };
    let pd = SimSettings {
        actuator: Actuator::PdGravity {
            stiffness: 2.0,
            damping: 0.05,
            torque_limit: 1.5,
        },
        ..ct
    };
    let (samples, _) = simulate(&leg, &mb, &pd, &vec![hold; 200], &q0, &Vector3::zeros()).unwrap();
    const HOLD_TOL_RAD: f64 = 1e-12;
    assert!(samples.iter().all(|s| s.joint_error.norm() < HOLD_TOL_RAD));
    // the plain position servo sags under gravity: the steady error is g(q)/k_p at the knee
    let servo = SimSettings {
        actuator: Actuator::PositionServo {
            stiffness: 8.0,
            damping: 0.15,
            torque_limit: 1.5,
        },
        ..ct
    };
    let (samples, _) = simulate(&leg, &mb, &servo, &vec![hold; 3001], &q0, &Vector3::zeros()).unwrap();
    let last = samples.last().unwrap();
    let sag = gravity_torques(&mb, &last.q) / 8.0;
    const SAG_TOL_RAD: f64 = 1e-6; // after 3 s the servo's transient (ζ ≈ 0.5) has decayed
    assert!(
        (last.joint_error - sag).norm() < SAG_TOL_RAD,
        "error {} vs g/kp {}",
        last.joint_error,
        sag
    );
}

#[test]
fn position_servo_saturates_and_reports_it() {
    let (leg, mb) = seed();
    let q0 = Vector3::new(0.0, 0.3, -1.5);
    let far = JointTarget {
        q: q0 + Vector3::new(1.0, 0.0, 0.0),
        qd: Vector3::zeros(),
        qdd: Vector3::zeros(),
    };
    let settings = SimSettings {
        dt: 1e-3,
        integrator: Integrator::SemiImplicitEuler,
        actuator: Actuator::PositionServo {
            stiffness: 8.0,
            damping: 0.15,
            torque_limit: 1.5,
        },
    };
    let (samples, summary) = simulate(&leg, &mb, &settings, &vec![far; 11], &q0, &Vector3::zeros()).unwrap();
    assert!(samples[0].saturated[0]);
    assert_eq!(samples[0].torque[0], 1.5);
    assert!(summary.time_saturated > 0.0);
    assert!(summary.peak_torque.iter().all(|&t| t <= 1.5));
    let bad = SimSettings { dt: -1.0, ..settings };
    assert!(matches!(
        simulate(&leg, &mb, &bad, &vec![far; 11], &q0, &Vector3::zeros()),
        Err(servo_sim::SimError::Step { dt }) if dt == -1.0
    ));
}

/// The report's structure with random links (rotated full tensors, off-axis centres of
/// mass), random θ offsets, armature, friction and a tilted gravity: still recognised.
fn structured_leg(r: &[RandomRow], offsets: [f64; 3]) -> LegModel {
    use seed_lengths::*;
    let mut spec = seed_spec(R0, L1, L2, L3);
    for (i, f) in spec.frames[..3].iter_mut().enumerate() {
        let row = &r[i];
        let boxed = Inertial::solid_box(row.mass, v3(row.ext), v3(row.com)).unwrap();
        let rot = Rotation3::from_euler_angles(row.rot[0], row.rot[1], row.rot[2]).into_inner();
        f.inertial = Some(Inertial::new(row.mass, v3(row.com), rot * boxed.inertia_com() * rot.transpose()).unwrap());
        f.theta = offsets[i];
        f.armature = row.armature;
        f.friction = JointFriction {
            viscous: row.friction[0],
            coulomb: row.friction[1],
        };
    }
    spec.gravity = Vector3::new(1.5, -0.7, -9.7);
    let leg = LegModel::new(spec).unwrap();
    assert!(leg.geometry().is_some());
    leg
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    #[test]
    fn closed_form_matches_the_recursive_algorithms(rows in prop::collection::vec(random_row(), 3),
                                                    offsets in [-PI..PI, -PI..PI, -PI..PI],
                                                    q in [-PI..PI, -PI..PI, -PI..PI],
                                                    qd in [-5.0..5.0f64, -5.0..5.0f64, -5.0..5.0f64],
                                                    qdd in [-50.0..50.0f64, -50.0..50.0f64, -50.0..50.0f64]) {
        for leg in [LegModel::seed_default(), structured_leg(&rows, offsets)] {
            let fast = Multibody::<3>::new(&leg).unwrap();
            prop_assert!(fast.closed_form().is_some(), "the fit failed for a leg of the report's structure");
            let slow = fast.recursive_only();
            let (q, qd, qdd) = (v3(q), v3(qd), v3(qdd));
            let (mf, ms) = (crba(&fast, &q), crba(&slow, &q));
            prop_assert!((mf - ms).abs().max() <= EXACT_RTOL * ms.abs().max(), "M {mf} vs {ms}");
            let close = |a: Vector3<f64>, b: Vector3<f64>, what: &str| -> Result<(), TestCaseError> {
                prop_assert!((a - b).norm() <= EXACT_RTOL * (1.0 + b.norm()), "{what}: closed form {a} vs recursive {b}");
                Ok(())
            };
            close(gravity_torques(&fast, &q), gravity_torques(&slow, &q), "g")?;
            close(coriolis_torques(&fast, &q, &qd), coriolis_torques(&slow, &q, &qd), "C q̇")?;
            close(rnea(&fast, &q, &qd, &qdd), rnea(&slow, &q, &qd, &qdd), "RNEA")?;
            let (tf, ts) = (kinetic_energy(&fast, &q, &qd), kinetic_energy(&slow, &q, &qd));
            prop_assert!((tf - ts).abs() <= EXACT_RTOL * (1.0 + ts.abs()), "T {tf} vs {ts}");
            let (vf, vs) = (potential_energy(&fast, &q), potential_energy(&slow, &q));
            prop_assert!((vf - vs).abs() <= EXACT_RTOL * (1.0 + vs.abs()), "V {vf} vs {vs}");
            let tau = rnea(&slow, &q, &qd, &qdd);
            let (af, as_) = (aba(&fast, &q, &qd, &tau), aba(&slow, &q, &qd, &tau));
            prop_assert!((af - as_).norm() <= ROUND_TRIP_RTOL * (1.0 + as_.norm()), "ABA {af} vs {as_}");
            // one RK4 step of the servo-driven leg: the whole hot path, both ways
            let servo = Actuator::PositionServo { stiffness: 8.0, damping: 0.15, torque_limit: 1.5 };
            let target = JointTarget { q: q + v3([0.05, -0.03, 0.02]), qd, qdd };
            let step = |mb: &Multibody<3>| servo_sim::step(mb, Integrator::Rk4, &servo, 1e-3, &q, &qd, &target, &target);
            let ((qf, qdf), (qs, qds)) = (step(&fast), step(&slow));
            prop_assert!((qf - qs).norm() <= ROUND_TRIP_RTOL * (1.0 + qs.norm()), "RK4 q {qf} vs {qs}");
            prop_assert!((qdf - qds).norm() <= ROUND_TRIP_RTOL * (1.0 + qds.norm()), "RK4 q̇ {qdf} vs {qds}");
        }
    }
}

#[test]
fn an_unvalidated_torque_limit_never_panics_and_never_gives_nan() {
    // `Actuator::validate` refuses these limits; a caller who skips it still gets finite
    // torques: NaN means no limit, a negative limit counts by its magnitude.
    let (_, mb) = seed();
    let q = Vector3::new(0.5, 0.35, -1.9);
    let target = JointTarget {
        q: q + Vector3::new(0.0, 0.0, 1.0),
        qd: Vector3::zeros(),
        qdd: Vector3::zeros(),
    };
    for (limit, expected_q3) in [(f64::NAN, 8.0), (-1.5, 1.5)] {
        let servo = Actuator::PositionServo {
            stiffness: 8.0,
            damping: 0.15,
            torque_limit: limit,
        };
        assert!(matches!(
            servo.validate(),
            Err(ActuatorError::Parameter { field: "torque_limit", value, .. }) if value.is_nan() || value == limit
        ));
        let out = servo.torque(&mb, &q, &Vector3::zeros(), &target);
        // 8 N·m/rad × 1 rad on q3, unclamped (NaN) or clamped at 1.5 N·m
        assert_eq!(out.torque[2], expected_q3);
        let (q1, qd1) = servo_sim::step(
            &mb,
            Integrator::Rk4,
            &servo,
            1e-3,
            &q,
            &Vector3::zeros(),
            &target,
            &target,
        );
        assert!(q1.iter().chain(qd1.iter()).all(|x| x.is_finite()));
    }
}

proptest! {
    /// The velocity servo's law, τ = sat(k_v (q̇_ref − q̇)) per joint: independent of q and
    /// q_ref, saturated exactly where |k_v ė| > τ_max.
    #[test]
    fn velocity_servo_is_the_clamped_rate_error(
        q in prop::array::uniform3(-PI..PI),
        q_ref in prop::array::uniform3(-PI..PI),
        qd in prop::array::uniform3(-5.0..5.0f64),
        qd_ref in prop::array::uniform3(-5.0..5.0f64),
        gain in 0.0..2.0f64,
        torque_limit in 0.1..3.0f64,
    ) {
        let (_, mb) = seed();
        let servo = Actuator::VelocityServo { gain, torque_limit };
        prop_assert!(servo.validate().is_ok());
        let target = JointTarget { q: Vector3::from(q_ref), qd: Vector3::from(qd_ref), qdd: Vector3::zeros() };
        let out = servo.torque(&mb, &Vector3::from(q), &Vector3::from(qd), &target);
        for j in 0..3 {
            let raw = gain * (qd_ref[j] - qd[j]);
            prop_assert_eq!(out.torque[j], raw.clamp(-torque_limit, torque_limit));
            prop_assert_eq!(out.saturated[j], raw.abs() > torque_limit);
        }
    }
}

#[test]
fn velocity_servo_refuses_a_negative_gain_or_limit_by_field() {
    for (servo, field, value) in [
        (
            Actuator::VelocityServo {
                gain: -0.5,
                torque_limit: 1.5,
            },
            "gain",
            -0.5,
        ),
        (
            Actuator::VelocityServo {
                gain: f64::INFINITY,
                torque_limit: 1.5,
            },
            "gain",
            f64::INFINITY,
        ),
        (
            Actuator::VelocityServo {
                gain: 0.5,
                torque_limit: 0.0,
            },
            "torque_limit",
            0.0,
        ),
    ] {
        match servo.validate() {
            Err(ActuatorError::Parameter { field: f, value: v, .. }) => {
                assert_eq!((f, v), (field, value), "{servo:?}");
            }
            other => panic!("{servo:?}: {other:?}"),
        }
    }
}

#[test]
fn velocity_servo_gives_no_torque_at_the_reference_rate() {
    // whatever the position error and the reference acceleration
    let (_, mb) = seed();
    let servo = Actuator::VelocityServo {
        gain: 0.5,
        torque_limit: 1.5,
    };
    let qd = Vector3::new(0.3, -0.2, 0.1);
    let target = JointTarget {
        q: Vector3::new(1.0, 2.0, 3.0),
        qd,
        qdd: Vector3::new(5.0, 5.0, 5.0),
    };
    let out = servo.torque(&mb, &Vector3::new(-0.4, 0.2, -1.0), &qd, &target);
    assert_eq!(out.torque, Vector3::zeros());
    assert_eq!(out.saturated, [false; 3]);
}

#[test]
fn the_servo_step_with_friction_is_semi_implicit_euler_of_aba() {
    // One semi-implicit Euler step of the passive leg with joint friction, composed here
    // from `aba()`: q̇₁ = q̇ + Δt·ABA(q, q̇, 0), q₁ = q + Δt·q̇₁. The step's fused kernel
    // must add the same friction torque with the same sign.
    use seed_lengths::*;
    const STEP_RTOL: f64 = 1e-12; // the same operations, up to FMA contraction
    let mut spec = seed_spec(R0, L1, L2, L3);
    for f in &mut spec.frames[..3] {
        f.friction = JointFriction {
            viscous: 0.01,
            coulomb: 0.02,
        };
    }
    let rough = Multibody::<3>::new(&LegModel::new(spec).unwrap()).unwrap();
    let (q, qd, dt) = (Vector3::new(0.1, 0.2, -1.0), Vector3::new(1.0, -2.0, 0.5), 1e-3);
    let rest = JointTarget {
        q,
        qd: Vector3::zeros(),
        qdd: Vector3::zeros(),
    };
    let (q1, qd1) = servo_sim::step(
        &rough,
        Integrator::SemiImplicitEuler,
        &Actuator::Passive,
        dt,
        &q,
        &qd,
        &rest,
        &rest,
    );
    let qd_expected = qd + aba(&rough, &q, &qd, &Vector3::zeros()) * dt;
    let q_expected = q + qd_expected * dt;
    assert!(
        (qd1 - qd_expected).norm() <= STEP_RTOL * qd_expected.norm(),
        "{qd1} vs {qd_expected}"
    );
    assert!(
        (q1 - q_expected).norm() <= STEP_RTOL * q_expected.norm(),
        "{q1} vs {q_expected}"
    );
}
