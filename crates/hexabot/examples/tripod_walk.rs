//! Walk the default robot forward at 50 mm/s for 10 s in a tripod gait, at 1 kHz, and
//! watch the static stability margin.
//!
//! `cargo run --release -p hexabot --example tripod_walk`
//!
//! Every leg is driven by the seed's resolved rate (q̇ = J⁻¹ẋ); each tick is checked for
//! reach, joint limits, joint rates and the singularity margins. Same as
//! `hexabot walk --gait tripod --speed 50 --duration 10`, which also writes the samples
//! and plots.

use hexabot::hexapod::body_trajectory::{BodyCommand, Scenario};
use hexabot::hexapod::gait::{Gait, GaitKind};
use hexabot::hexapod::walk::{run, WalkParams};
use hexabot::HexapodModel;

/// The body's travel against speed × duration, m: the body's path is integrated exactly.
const TRAVEL_TOL: f64 = 1e-9;

pub fn main() {
    let robot = HexapodModel::default_robot();
    let (speed, duration) = (0.05, 10.0); // m/s, s
    let forward = BodyCommand {
        forward: speed,
        ..Default::default()
    };
    let scenario = Scenario::constant(forward, duration).expect("a valid command");
    // the cycle time follows from the speed (a 50 mm step), swing height 30 mm, 1 kHz
    let params = WalkParams::for_speed(Gait::of(GaitKind::Tripod), speed);
    let mut lowest_margin = f64::INFINITY;
    let report = run(&robot, params, &scenario, 10, |tick| {
        lowest_margin = lowest_margin.min(tick.margin)
    })
    .expect("valid walk parameters");
    println!(
        "{} ticks, cycle time {:.2} s: the body went {:.1} mm forward; minimum stability margin {:.1} mm at t = {:.3} s; {} violation(s)",
        report.ticks,
        params.cycle_time,
        report.final_body.x * 1e3,
        report.min_margin.0 * 1e3,
        report.min_margin.1,
        report.violation_count
    );
    assert_eq!(report.violation_count, 0);
    assert!(report.min_margin.0 > 0.0, "statically stable throughout");
    assert_eq!(report.min_margin.0, lowest_margin);
    assert!((report.final_body.x - speed * duration).abs() < TRAVEL_TOL);
}
