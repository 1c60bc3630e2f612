//! Call one resolved-rate step of the seed's scenario N times, as `benches/control.rs`
//! does, for counting instructions (load-independent) on a busy machine:
//!
//! ```sh
//! cargo build --release -p hexabot --example step_repeat
//! valgrind --tool=callgrind target/release/examples/step_repeat 200000 euler
//! ```
//!
//! (Ir(2N) − Ir(N)) / N is the instruction count of one step. Variants: `euler`, `rk4`
//! (`simulation::step`), `euler-composed`, `rk4-composed` (the public pieces), `naive`.

use hexabot::control::experiment::{step, Scenario};
use hexabot::control::resolved_rate::*;
use hexabot::integrate::{step_from, Integrator};
use nalgebra::Vector3;
use std::hint::black_box;

fn main() {
    let mut args = std::env::args().skip(1);
    let n: usize = args.next().and_then(|a| a.parse().ok()).unwrap_or(100_000);
    let variant = args.next().unwrap_or_else(|| "euler".into());
    let g = *hexabot::LegModel::seed_default().geometry().expect("seed structure");
    let integrator = if variant.starts_with("rk4") {
        Integrator::Rk4
    } else {
        Integrator::Euler
    };
    let sc = Scenario::seed(0.07, integrator);
    let start = g.foot_position(&sc.q0);
    let (t, dt) = (1.3, 1e-3);
    let f = |t: f64, q: &Vector3<f64>| {
        let kin = g.kinematics(q);
        let target = sc.command.target(&start, t);
        joint_rates_with(&g, q, &kin, &target, &sc.control).qd
    };
    let mut checksum = 0.0;
    for _ in 0..n {
        let q = black_box(sc.q0);
        let t = black_box(t);
        let next = match variant.as_str() {
            "euler" | "rk4" => step(&g, &sc, &start, t, &q).0,
            "euler-composed" => step_from(Integrator::Euler, t, &q, dt, &f(t, &q), f),
            "rk4-composed" => step_from(Integrator::Rk4, t, &q, dt, &f(t, &q), f),
            _ => {
                let (_foot, j) = g.foot_and_jacobian(&q);
                let target = sc.command.target(&start, t);
                let qd = j.try_inverse().map(|ji| ji * target.velocity).unwrap_or_default();
                q + qd * dt
            }
        };
        checksum += black_box(next).x;
    }
    println!("{n} steps, checksum {checksum:e}");
}
