//! Run the seed's 4 s, 1 ms scenario N times (compute only; samples handed to a no-op),
//! for measuring CPU time on a busy machine, where wall-clock benchmarks are noisy:
//!
//! ```sh
//! cargo build --release -p hexabot --example seed_repeat
//! perf stat -e task-clock target/release/examples/seed_repeat 2000 euler
//! perf stat -e task-clock target/release/examples/seed_repeat 0 euler   # start-up only
//! ```
//!
//! (task-clock − start-up) / N is the CPU time of one whole scenario.

use hexabot::control::experiment::{simulate_with, Scenario};
use hexabot::integrate::Integrator;

fn main() {
    let mut args = std::env::args().skip(1);
    let n: usize = args.next().and_then(|a| a.parse().ok()).unwrap_or(1000);
    let integrator = match args.next().as_deref() {
        Some("rk4") => Integrator::Rk4,
        _ => Integrator::Euler,
    };
    let g = *hexabot::LegModel::seed_default().geometry().expect("seed structure");
    let sc = Scenario::seed(0.07, integrator);
    let mut checksum = 0.0;
    for _ in 0..n {
        let s = simulate_with(&g, &sc, |s| checksum += s.foot.x, |_, _| {}).expect("valid scenario");
        checksum += s.final_position_error;
    }
    println!("{n} runs, checksum {checksum:e}");
}
