//! Solve the IK benchmark's 512 targets N times with one solver, for load-independent
//! instruction counts (`ik` bench's target set: FK of angles uniform in [−π, π]³):
//!
//! ```sh
//! cargo build --release -p hexabot --example ik_repeat
//! valgrind --tool=callgrind --callgrind-out-file=/tmp/cg.out \
//!     target/release/examples/ik_repeat 20 analytic     # or: lm
//! valgrind --tool=callgrind target/release/examples/ik_repeat 0 analytic   # start-up only
//! ```
//!
//! (instructions(N) − instructions(0)) / (512 N) is the count per solve.

use hexabot::ik::{self, IkSolver, LevenbergMarquardt};
use hexabot::LegModel;
use nalgebra::Vector3;
use std::f64::consts::PI;
use std::hint::black_box;

fn main() {
    let mut args = std::env::args().skip(1);
    let n: usize = args.next().and_then(|a| a.parse().ok()).unwrap_or(100);
    let which = args.next().unwrap_or_else(|| "analytic".into());
    let leg = LegModel::seed_default();
    let g = *leg.geometry().expect("seed structure");
    let mut state = 0x2545_f491_4f6c_dd1du64;
    let mut next = move || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        ((state >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0) * PI
    };
    let targets: Vec<Vector3<f64>> = (0..512)
        .map(|_| g.foot_position(&Vector3::new(next(), next(), next())))
        .collect();
    let seed = [30f64.to_radians(), 20f64.to_radians(), -110f64.to_radians()];
    // optional third argument: LM's initial damping μ₀
    let mut lm = LevenbergMarquardt::default();
    if let Some(mu) = args.next().and_then(|a| a.parse().ok()) {
        lm.initial_damping = mu;
    }
    let (mut solved, mut iterations) = (0usize, 0usize);
    for _ in 0..n {
        for t in &targets {
            if which == "lm" {
                if let Ok(s) = lm.solve(&leg, black_box(t), &seed) {
                    solved += 1;
                    iterations += s.iterations;
                }
            } else if let Ok(set) = ik::solve_all(&g, &[None; 3], black_box(t), 0.0) {
                solved += black_box(set).len().min(1);
            }
        }
    }
    println!(
        "{which}: {solved} of {} solved, {iterations} iterations",
        n * targets.len()
    );
}
