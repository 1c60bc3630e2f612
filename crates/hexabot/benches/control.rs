//! Resolved-rate control benchmarks on the default leg, the seed's scenario:
//! `cargo bench -p hexabot --bench control`.
//!
//! `naive_try_inverse_step` is the baseline for the ratio: the same Euler step written
//! the obvious way with nalgebra (`try_inverse` of J, no robust fallback, no σ_min, no
//! policy). `euler_step` and `rk4_step` time `experiment::step`, one step of the
//! experiment's loop (kinematics, command targets, joint rates, integrator); the
//! `_composed` variants build a step from the same public pieces here, each target
//! evaluated on its own (`Command::target` per stage, where the loop takes RK4's from one
//! `Command::targets4`). The whole-scenario benches run the 4 s, 1 ms seed scenario:
//! `compute` hands samples to a no-op closure, `collect` stores all 4001 of them;
//! `peer_naive_seed_a70_4s_euler` is the same 4 s Euler loop written the obvious way.

use divan::black_box;
use hexabot::control::experiment::{simulate, simulate_with, step, Scenario};
use hexabot::control::resolved_rate::*;
use hexabot::integrate::{step_from, Integrator};
use hexabot::{LegGeometry, LegModel};
use nalgebra::Vector3;

fn main() {
    divan::main();
}

fn seed(amplitude: f64, integrator: Integrator) -> Scenario {
    Scenario::seed(amplitude, integrator)
}

const T: f64 = 1.3; // s, mid-stroke
const DT: f64 = 1e-3; // s

#[divan::bench(sample_size = 2000)]
fn naive_try_inverse_step(b: divan::Bencher) {
    let g = *LegModel::seed_default().geometry().unwrap();
    let sc = seed(0.07, Integrator::Euler);
    let start = g.foot_position(&sc.q0);
    b.bench(|| naive_euler_step(&g, &sc, &start, &black_box(sc.q0), black_box(T)));
}

/// One Euler step written the obvious way: FK + J, `try_inverse` of J (no fallback), the
/// command's target velocity.
#[inline(always)]
fn naive_euler_step(g: &LegGeometry, sc: &Scenario, start: &Vector3<f64>, q: &Vector3<f64>, t: f64) -> Vector3<f64> {
    let (_foot, j) = g.foot_and_jacobian(q);
    let target = sc.command.target(start, t);
    let qd = j.try_inverse().map(|ji| ji * target.velocity).unwrap_or_default();
    q + qd * sc.dt
}

#[divan::bench(sample_size = 2000)]
fn euler_step(b: divan::Bencher) {
    let g = *LegModel::seed_default().geometry().unwrap();
    let sc = seed(0.07, Integrator::Euler);
    let start = g.foot_position(&sc.q0);
    b.bench(|| step(&g, &sc, &start, black_box(T), &black_box(sc.q0)).0);
}

#[divan::bench(sample_size = 2000)]
fn rk4_step(b: divan::Bencher) {
    let g = *LegModel::seed_default().geometry().unwrap();
    let sc = seed(0.07, Integrator::Rk4);
    let start = g.foot_position(&sc.q0);
    b.bench(|| step(&g, &sc, &start, black_box(T), &black_box(sc.q0)).0);
}

#[divan::bench(sample_size = 2000)]
fn euler_step_composed(b: divan::Bencher) {
    let g = *LegModel::seed_default().geometry().unwrap();
    let sc = seed(0.07, Integrator::Euler);
    let start = g.foot_position(&sc.q0);
    b.bench(|| {
        let q = black_box(sc.q0);
        let t = black_box(T);
        let kin = g.kinematics(&q);
        let target = sc.command.target(&start, t);
        let r = joint_rates_with(&g, &q, &kin, &target, &sc.control);
        step_from(Integrator::Euler, t, &q, DT, &r.qd, |_, _| Vector3::zeros())
    });
}

#[divan::bench(sample_size = 2000)]
fn rk4_step_composed(b: divan::Bencher) {
    let g = *LegModel::seed_default().geometry().unwrap();
    let sc = seed(0.07, Integrator::Rk4);
    let start = g.foot_position(&sc.q0);
    let f = |t: f64, q: &Vector3<f64>| {
        let kin = g.kinematics(q);
        let target = sc.command.target(&start, t);
        joint_rates_with(&g, q, &kin, &target, &sc.control).qd
    };
    b.bench(|| {
        let q = black_box(sc.q0);
        let t = black_box(T);
        let k1 = f(t, &q);
        step_from(Integrator::Rk4, t, &q, DT, &k1, f)
    });
}

#[divan::bench(args = ["euler", "rk4"])]
fn seed_a70_4s_compute(b: divan::Bencher, integrator: &str) {
    let g = *LegModel::seed_default().geometry().unwrap();
    let integ = if integrator == "rk4" {
        Integrator::Rk4
    } else {
        Integrator::Euler
    };
    let sc = seed(0.07, integ);
    b.bench(|| simulate_with(&g, black_box(&sc), |s| _ = black_box(s), |_, _| {}).unwrap());
}

/// The peer of the whole-scenario benches: the seed's 4 s Euler loop written the obvious
/// way (FK + J, `try_inverse`, the command's target; no samples, summary or fallback).
#[divan::bench]
fn peer_naive_seed_a70_4s_euler(b: divan::Bencher) {
    let g = *LegModel::seed_default().geometry().unwrap();
    let sc = seed(0.07, Integrator::Euler);
    let start = g.foot_position(&sc.q0);
    b.bench(|| {
        let mut q = black_box(sc.q0);
        for k in 0..sc.steps() {
            q = naive_euler_step(&g, &sc, &start, &q, k as f64 * sc.dt);
        }
        q
    });
}

#[divan::bench(args = ["euler", "rk4"])]
fn seed_a70_4s_collect(b: divan::Bencher, integrator: &str) {
    let g = *LegModel::seed_default().geometry().unwrap();
    let integ = if integrator == "rk4" {
        Integrator::Rk4
    } else {
        Integrator::Euler
    };
    let sc = seed(0.07, integ);
    b.bench(|| simulate(&g, black_box(&sc)).unwrap());
}

#[divan::bench]
fn seed_a150_4s_compute_euler(b: divan::Bencher) {
    let g = *LegModel::seed_default().geometry().unwrap();
    let sc = seed(0.15, Integrator::Euler);
    b.bench(|| simulate_with(&g, black_box(&sc), |s| _ = black_box(s), |_, _| {}).unwrap());
}
