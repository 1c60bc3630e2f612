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

use hexabot::command::{Command, VelocityProfile};
use hexabot::integrate::{step_from, Integrator};
use hexabot::resolved_rate::*;
use hexabot::simulation::{step, Mode, Scenario};
use nalgebra::Vector3;
use std::hint::black_box;

fn main() {
    let mut args = std::env::args().skip(1);
    let n: usize = args.next().and_then(|a| a.parse().ok()).unwrap_or(100_000);
    let variant = args.next().unwrap_or_else(|| "euler".into());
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
        integrator: if variant.starts_with("rk4") {
            Integrator::Rk4
        } else {
            Integrator::Euler
        },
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
