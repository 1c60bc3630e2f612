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

use hexabot::command::{Command, VelocityProfile};
use hexabot::integrate::Integrator;
use hexabot::resolved_rate::*;
use hexabot::simulation::{simulate_with, Mode, Scenario};
use nalgebra::Vector3;

fn main() {
    let mut args = std::env::args().skip(1);
    let n: usize = args.next().and_then(|a| a.parse().ok()).unwrap_or(1000);
    let integrator = match args.next().as_deref() {
        Some("rk4") => Integrator::Rk4,
        _ => Integrator::Euler,
    };
    let g = *hexabot::LegModel::seed_default().geometry().expect("seed structure");
    let sine = VelocityProfile::Sine {
        amplitude: 0.07,
        omega: std::f64::consts::FRAC_PI_2,
        phase: 0.0,
    };
    let sc = Scenario {
        mode: Mode::Kinematic,
        q0: Vector3::new(30f64.to_radians(), 20f64.to_radians(), -110f64.to_radians()),
        duration: 4.0,
        dt: 1e-3,
        integrator,
        command: Command::Velocity([sine, VelocityProfile::Zero, VelocityProfile::Zero]),
        control: RateControl {
            controller: Controller::OpenLoop,
            policy: SingularityPolicy::None,
            threshold: Threshold {
                det: 1e-4,
                sigma_min: None,
            },
            max_joint_rate: None,
        },
        decimation: 1,
        departure_tolerance: 1e-3,
        loci_tolerance: Default::default(),
    };
    let mut checksum = 0.0;
    for _ in 0..n {
        let s = simulate_with(&g, &sc, |s| checksum += s.foot.x, |_, _| {}).expect("valid scenario");
        checksum += s.final_position_error;
    }
    println!("{n} runs, checksum {checksum:e}");
}
