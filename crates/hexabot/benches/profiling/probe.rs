//! Instruction-count probe for the dynamics on the default leg, for a machine too noisy
//! for wall-clock figures: callgrind's instruction count does not depend on the load.
//!
//! ```sh
//! cargo build --release -p hexabot --example probe
//! valgrind --tool=callgrind target/release/examples/probe none 20000   # loop overhead
//! valgrind --tool=callgrind target/release/examples/probe rnea 20000   # (Ir − overhead) / 20000
//! ```
//!
//! Kinds: none, xf (joint transforms), rnea, crba, aba, gravity, energies, rk4 (one RK4
//! step with position servos), euler (one semi-implicit Euler step), scenario (a 1 s
//! servo run at 1 ms per call: divide by the call count and by 1000 for per-sample
//! figures). Append `-rec` (e.g. `rnea-rec`) to run on `Multibody::recursive_only`.
//! Prints the wall time per call too, which on a shared machine is only indicative.

use hexabot::dynamics::*;
use nalgebra::Vector3;
use std::hint::black_box;
fn main() {
    let which = std::env::args().nth(1).unwrap();
    let n: usize = std::env::args().nth(2).unwrap().parse().unwrap();
    let leg = hexabot::LegModel::seed_default();
    let fitted = Multibody::<3>::new(&leg).unwrap();
    let (which, mb) = match which.strip_suffix("-rec") {
        Some(base) => (base.to_string(), fitted.recursive_only()),
        None => (which, fitted),
    };
    let servo = Actuator::PositionServo {
        stiffness: 8.0,
        damping: 0.15,
        torque_limit: 1.5,
    };
    let target = JointTarget {
        q: Vector3::new(0.51, 0.37, -1.91),
        qd: Vector3::new(1.0, -0.5, 2.0),
        qdd: Vector3::zeros(),
    };
    let settings = SimSettings {
        dt: 1e-3,
        integrator: Integrator::Rk4,
        actuator: servo,
    };
    let hold = vec![target; 1001];
    let q = Vector3::new(0.5, 0.35, -1.9);
    let qd = Vector3::new(1.0, -0.5, 2.0);
    let mut acc = 0.0;
    let t0 = std::time::Instant::now();
    for i in 0..n {
        let qq = black_box(q) + Vector3::new(i as f64 * 1e-9, 0.0, 0.0);
        acc += match which.as_str() {
            "none" => qq[0],
            "rnea" => rnea(&mb, &qq, &qd, &qd)[0],
            "crba" => crba(&mb, &qq)[0],
            "aba" => aba(&mb, &qq, &qd, &qd)[0],
            "gravity" => gravity_torques(&mb, &qq)[1], // [0] (the hip) is 0 under vertical gravity
            "xf" => mb.joint_transforms(&qq)[2].translation[0],
            "energies" => energies(&mb, &qq, &qd).0,
            "rk4" => servo_sim::step(&mb, Integrator::Rk4, &servo, 1e-3, &qq, &qd, &target, &target).0[0],
            "euler" => {
                servo_sim::step(
                    &mb,
                    Integrator::SemiImplicitEuler,
                    &servo,
                    1e-3,
                    &qq,
                    &qd,
                    &target,
                    &target,
                )
                .0[0]
            }
            "scenario" => simulate(&leg, &mb, &settings, &hold, &qq, &qd).map_or(0.0, |(_, s)| s.max_foot_error),
            _ => 0.0,
        };
    }
    eprintln!(
        "{which}: {:.1} ns/call wall {}",
        t0.elapsed().as_nanos() as f64 / n as f64,
        acc > 1e300
    );
}
