//! The build without the standard library gives the bits of the standard build.
//!
//! This test runs in both builds (`cargo test -p hexabot` and `cargo test -p hexabot
//! --no-default-features`): each writes the bits of a fixed set of results (FK and the
//! closed forms, the analytic IK and Levenberg–Marquardt, body poses with the feet planted,
//! the body's planned path, walk ticks of three gaits with a body offset, live engine
//! ticks) to its own file under `target/tmp/no_std_bits/`. `scripts/test.sh` runs the
//! standard build first and the no_std build second with `HEXABOT_NO_STD_BITS=required`,
//! which then compares its results line by line with the file the first run just wrote. The values' correctness is the other
//! tests' subject (closed forms, finite differences, the `k` crate); this one pins that
//! the two builds agree bit for bit.

use hexabot::hexapod::body_pose::{solve_body_pose, BodyPose};
use hexabot::hexapod::body_trajectory::{BodyCommand, BodyTarget, Scenario, Segment};
use hexabot::hexapod::gait::{Gait, GaitKind};
use hexabot::hexapod::live::{LiveCommand, LiveEngine, LiveLimits};
use hexabot::hexapod::walk::{WalkParams, Walker};
use hexabot::ik::{analytic, IkSolver, LevenbergMarquardt};
use hexabot::kinematics::fk;
use hexabot::{HexapodModel, LegId, LegModel};
use nalgebra::{IsometryMatrix3, Vector3};
use std::fmt::Write as _;
use std::path::PathBuf;

/// This build's name and the other's.
const THIS: &str = if cfg!(feature = "std") { "std" } else { "no_std" };
const OTHER: &str = if cfg!(feature = "std") { "no_std" } else { "std" };

/// The results as lines `label hex-bits`, appended in a fixed order.
#[derive(Default)]
struct Bits(String);

impl Bits {
    fn f(&mut self, label: &str, x: f64) {
        writeln!(self.0, "{label} {:016x}", x.to_bits()).unwrap();
    }
    fn v(&mut self, label: &str, v: &Vector3<f64>) {
        for (i, x) in v.iter().enumerate() {
            self.f(&format!("{label}[{i}]"), *x);
        }
    }
    fn pose(&mut self, label: &str, p: &IsometryMatrix3<f64>) {
        for (i, x) in p.to_homogeneous().iter().enumerate() {
            self.f(&format!("{label}[{i}]"), *x);
        }
    }
}

/// Joint values spread over the range, from a fixed linear congruential sequence (no
/// random source, the same in both builds).
fn configurations(n: usize) -> Vec<[f64; 3]> {
    let mut state: u64 = 0x2545_f491_4f6c_dd1d;
    let mut next = move || {
        state = state
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1_442_695_040_888_963_407);
        (state >> 11) as f64 / (1u64 << 53) as f64 // [0, 1)
    };
    (0..n)
        .map(|_| [(next() - 0.5) * 3.0, (next() - 0.5) * 2.4, -0.3 - next() * 2.4])
        .collect()
}

fn leg_results(out: &mut Bits) {
    let leg = LegModel::seed_default();
    let g = *leg.geometry().unwrap();
    let lm = LevenbergMarquardt::default();
    for (k, q) in configurations(64).iter().enumerate() {
        let foot = fk::foot_position(&leg, q).unwrap();
        out.v(&format!("fk{k}"), &foot);
        let qv = Vector3::from(*q);
        let kin = g.kinematics(&qv);
        out.f(&format!("det{k}"), kin.det);
        for (i, x) in kin.jacobian.iter().enumerate() {
            out.f(&format!("jac{k}[{i}]"), *x);
        }
        // the foot back to joints: every branch, and LM from a nearby seed
        let all = analytic::solve_all_model(&leg, &foot, 0.0).unwrap();
        for (b, s) in all.as_slice().iter().enumerate() {
            out.v(&format!("ik{k}.{b}"), &s.q);
        }
        let seed = [q[0] + 0.1, q[1] - 0.1, q[2] + 0.1];
        if let Ok(s) = lm.solve(&leg, &foot, &seed) {
            for (i, x) in s.q.iter().enumerate() {
                out.f(&format!("lm{k}[{i}]"), *x);
            }
            out.f(&format!("lm{k}.residual"), s.residual);
        }
    }
}

fn body_results(out: &mut Bits, robot: &HexapodModel) {
    for (k, (roll, pitch, yaw, z)) in [
        (0.0, 0.0, 0.0, 0.0),
        (0.1, -0.05, 0.2, 0.01),
        (-0.08, 0.12, -0.3, -0.015),
    ]
    .into_iter()
    .enumerate()
    {
        let pose = BodyPose {
            translation: Vector3::new(0.01, -0.02, z),
            roll,
            pitch,
            yaw,
        };
        let state = solve_body_pose(robot, &pose).unwrap();
        out.pose(&format!("body{k}"), &state.world_from_body);
        for id in LegId::ALL {
            out.v(&format!("body{k}.{id}"), &state.q[id]);
        }
    }
}

/// A walk with a turn and a body offset, so that the ticks run the gait's phases, the swing
/// paths, the body's planned path and its offset (Euler angles) together.
fn scenario() -> Scenario {
    let forward = BodyCommand {
        forward: 0.04,
        lateral: 0.01,
        yaw_rate: 0.0,
    };
    let turn = BodyCommand {
        forward: 0.03,
        lateral: 0.0,
        yaw_rate: 0.3,
    };
    let tilt = BodyTarget {
        pose: BodyPose {
            translation: Vector3::new(0.005, 0.0, -0.01),
            roll: 0.05,
            pitch: -0.04,
            yaw: 0.1,
        },
        ramp: 0.5,
    };
    Scenario::new(vec![
        Segment {
            duration: 1.0,
            command: forward,
        },
        Segment {
            duration: 1.0,
            command: turn,
        },
    ])
    .unwrap()
    .with_body(vec![
        tilt,
        BodyTarget {
            pose: BodyPose::default(),
            ramp: 0.5,
        },
    ])
    .unwrap()
}

fn walk_results(out: &mut Bits, robot: &HexapodModel) {
    let scenario = scenario();
    for t in [0.25, 0.8, 1.3, 1.9] {
        let p = scenario.pose_at(t);
        out.f(&format!("plan{t}.x"), p.x);
        out.f(&format!("plan{t}.y"), p.y);
        out.f(&format!("plan{t}.yaw"), p.yaw);
        let b = scenario.body_pose_at(t);
        out.v(&format!("plan{t}.offset"), &b.translation);
        out.f(&format!("plan{t}.roll"), b.roll);
    }
    for kind in [GaitKind::Tripod, GaitKind::Ripple, GaitKind::Wave] {
        let params = WalkParams::for_scenario(Gait::of(kind), &scenario);
        let mut walker = Walker::new(robot, params, &scenario).unwrap();
        for n in 0..400 {
            let d = walker.tick();
            let label = format!("{}{n}", kind.as_str());
            out.pose(&format!("{label}.body"), &d.world_from_body);
            for id in LegId::ALL {
                out.v(&format!("{label}.q.{id}"), &d.q[id]);
                out.v(&format!("{label}.foot.{id}"), &d.feet_in_world[id]);
                out.v(&format!("{label}.target.{id}"), &d.targets_in_world[id]);
            }
            out.f(&format!("{label}.margin"), d.margin);
            writeln!(out.0, "{label}.violations {}", d.violation_count).unwrap();
        }
    }
}

fn live_results(out: &mut Bits, robot: &HexapodModel) {
    let mut engine = LiveEngine::new(robot, LiveLimits::default()).unwrap();
    let go = LiveCommand {
        velocity: BodyCommand {
            forward: 0.05,
            lateral: -0.01,
            yaw_rate: 0.2,
        },
        roll: 0.03,
        ..Default::default()
    };
    engine.set_command(go).unwrap();
    for n in 0..300 {
        let d = engine.tick(0.01).unwrap();
        out.pose(&format!("live{n}.body"), &d.state.robot.world_from_body);
        for id in LegId::ALL {
            out.v(&format!("live{n}.q.{id}"), &d.state.robot.q[id]);
        }
        out.f(&format!("live{n}.margin"), d.margin);
        writeln!(out.0, "live{n}.outcome {}", d.outcome.as_str()).unwrap();
    }
}

fn dir() -> PathBuf {
    PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("no_std_bits")
}

#[test]
fn no_std_and_std_builds_give_the_same_bits() {
    let robot = HexapodModel::default_robot();
    let mut out = Bits::default();
    leg_results(&mut out);
    body_results(&mut out, &robot);
    walk_results(&mut out, &robot);
    live_results(&mut out, &robot);

    let dir = dir();
    std::fs::create_dir_all(&dir).unwrap();
    // written whole under a temporary name, then renamed: the other build never reads half a file
    let tmp = dir.join(format!("{THIS}.txt.tmp"));
    std::fs::write(&tmp, &out.0).unwrap();
    std::fs::rename(&tmp, dir.join(format!("{THIS}.txt"))).unwrap();

    // The comparison: by the no_std build, when asked (scripts/test.sh, right after the
    // standard build's run wrote its file: a file left by an older build would be stale).
    let required = std::env::var("HEXABOT_NO_STD_BITS").is_ok_and(|v| v == "required");
    if cfg!(feature = "std") || !required {
        eprintln!(
            "no_std_bits: {THIS} results written; compared by the no_std build with HEXABOT_NO_STD_BITS=required"
        );
        return;
    }
    let other = std::fs::read_to_string(dir.join(format!("{OTHER}.txt")))
        .unwrap_or_else(|e| panic!("HEXABOT_NO_STD_BITS=required but the {OTHER} build's results are missing: {e}"));
    let ours: Vec<&str> = out.0.lines().collect();
    let theirs: Vec<&str> = other.lines().collect();
    for (a, b) in ours.iter().zip(&theirs) {
        assert_eq!(a, b, "{THIS} build (left) and {OTHER} build (right) differ");
    }
    assert_eq!(
        ours.len(),
        theirs.len(),
        "{THIS} and {OTHER} builds give different numbers of results"
    );
}
