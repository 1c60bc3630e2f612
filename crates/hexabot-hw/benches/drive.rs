//! The drive's latency: `cargo bench -p hexabot-hw --bench drive`.
//!
//! A command change reaches the servos at the next frame boundary (at most one frame
//! period, 20 ms at 50 Hz) plus the time to compute and send that frame, timed here:
//!
//! * `frame_scenario_ssc32`: one 50 Hz frame of a tripod walk at 1 kHz — 20 control ticks,
//!   the frame's check, its 18 pulses and the SSC-32 line (into memory: the serial port's
//!   time, ~16 ms for 180 bytes at 115200 baud, is the wire's);
//! * `frame_check_and_pulses`: the check and the pulses alone;
//! * peer in the same run: `ticks_only` (the 20 walk ticks, the library's part).

use divan::black_box;
use hexabot::hexapod::body_trajectory::{BodyCommand, Scenario};
use hexabot::hexapod::gait::{Gait, GaitKind};
use hexabot::hexapod::walk::{WalkParams, Walker};
use hexabot::HexapodModel;
use hexabot_hw::calibration::{nominal_servos, Calibration};
use hexabot_hw::drive::{check_frame, MotionSource, ScenarioSource};
use hexabot_hw::output::ssc32::Ssc32;
use hexabot_hw::output::{Frame, ServoOutput};

fn main() {
    divan::main();
}

fn scenario() -> Scenario {
    Scenario::constant(
        BodyCommand {
            forward: 0.05,
            lateral: 0.01,
            yaw_rate: 0.05,
        },
        3600.0,
    )
    .unwrap()
}

/// A frame's bytes written nowhere.
struct Sink;

impl std::io::Write for Sink {
    fn write(&mut self, b: &[u8]) -> std::io::Result<usize> {
        Ok(black_box(b).len())
    }
    fn flush(&mut self) -> std::io::Result<()> {
        Ok(())
    }
}

#[divan::bench]
fn frame_scenario_ssc32(b: divan::Bencher) {
    let robot = HexapodModel::default_robot();
    let cal = Calibration::new(&robot, &nominal_servos(&robot)).unwrap();
    let scenario = scenario();
    let params = WalkParams::for_speed(Gait::of(GaitKind::Tripod), 0.05);
    let mut source = ScenarioSource::new(&robot, params, &scenario, 20).unwrap();
    let mut out = Ssc32::new(Sink, &cal, 20);
    let mut last = source.next_frame().unwrap().q;
    for _ in 0..100 {
        last = source.next_frame().unwrap().q; // into the walk, past the start-up
    }
    let mut t = 0.0;
    b.bench_local(|| {
        let f = source.next_frame().unwrap();
        let pulses = check_frame(&robot, &cal, Some(&last), &f.q, 0.02).unwrap();
        t += 0.02;
        out.write_frame(&Frame { t, q: f.q, pulses }).unwrap();
        last = f.q;
    });
}

#[divan::bench]
fn frame_check_and_pulses(b: divan::Bencher) {
    let robot = HexapodModel::default_robot();
    let cal = Calibration::new(&robot, &nominal_servos(&robot)).unwrap();
    let q = robot.standing_state().q;
    b.bench_local(|| check_frame(&robot, &cal, Some(black_box(&q)), black_box(&q), 0.02).unwrap());
}

#[divan::bench]
fn ticks_only(b: divan::Bencher) {
    let robot = HexapodModel::default_robot();
    let scenario = scenario();
    let params = WalkParams::for_speed(Gait::of(GaitKind::Tripod), 0.05);
    let mut walker = Walker::new(&robot, params, &scenario).unwrap();
    for _ in 0..2000 {
        walker.tick();
    }
    b.bench_local(|| {
        for _ in 0..20 {
            black_box(walker.tick());
        }
    });
}
