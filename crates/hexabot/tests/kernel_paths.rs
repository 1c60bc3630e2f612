//! Every code path this processor can run (`kernels::dispatch`: baseline, AVX2, AVX-512)
//! gives the same bits on the property inputs: trigonometry, FK, J, det J, the batch,
//! analytic and LM IK, RNEA, CRBA, ABA and the dynamics closed forms.
//!
//! The path is chosen once per process, so the test runs this test binary again once per
//! path with `HEXABOT_KERNEL` set (the ignored test [`digest_on_this_path`] writes the
//! bits of every result to a file) and compares the files line by line. The independent
//! source is the baseline path itself: the wide paths must reproduce it exactly. Paths the
//! processor lacks are listed on stderr, not compared (they cannot run here).
//!
//! The standard build only: without std the path is not read from the environment (the
//! no_std build runs the paths its build enables; `no_std_bits.rs` compares it with this
//! build).
#![cfg(feature = "std")]

use hexabot::dynamics::{aba, crba, gravity_torques, rnea, Multibody};
use hexabot::hexapod::body_pose::BodyPose;
use hexabot::hexapod::body_trajectory::{BodyCommand, BodyTarget, Scenario};
use hexabot::hexapod::gait::{Gait, GaitKind};
use hexabot::hexapod::walk::{WalkParams, Walker};
use hexabot::ik::{self, IkSolver, LevenbergMarquardt};
use hexabot::kernels::dispatch::{path, selection, Path, KERNEL_ENV};
use hexabot::kernels::trig;
use hexabot::kinematics::batch::{
    foot_and_jacobians, foot_and_jacobians_rows, foot_positions, FootBatch, FootJacobianBatch, FootJacobianRows,
    JointBatch,
};
use hexabot::{HexapodModel, LegGeometry, LegModel};
use nalgebra::Vector3;
use std::f64::consts::PI;
use std::fmt::Write;
use std::process::{Command, Stdio};

/// Where the child writes its lines (set by the parent only).
const OUT_ENV: &str = "HEXABOT_KERNEL_PATHS_OUT";
/// Configurations per family of inputs: enough to visit every branch of the kernels
/// (quadrants, IK branches, the batch's partial last group) many times.
const CASES: usize = 400;
/// Batch size: not a multiple of the lanes (4 or 8) nor of the chunk (256).
const BATCH: usize = 1_003;

/// xorshift64: uniform in [−1, 1).
struct Rng(u64);
impl Rng {
    fn next(&mut self) -> f64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        (self.0 >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
    }
    fn angle(&mut self) -> f64 {
        // mostly joint angles; some far beyond them, one in 50 beyond the fast path
        let u = self.next();
        match (self.0 >> 3) % 50 {
            0 => u * 1e8,
            1..=5 => u * 1e3,
            _ => u * PI,
        }
    }
}

/// One line: a label and the bits of the values.
fn line(out: &mut Vec<String>, label: &str, values: impl IntoIterator<Item = f64>) {
    let mut s = String::from(label);
    for v in values {
        write!(s, " {:016x}", v.to_bits()).unwrap();
    }
    out.push(s);
}

/// The bits of every public entry point on the property inputs.
fn digest() -> Vec<String> {
    let mut out = Vec::new();
    let mut rng = Rng(0x9e37_79b9_7f4a_7c15);
    let leg = LegModel::seed_default();
    let g = *leg.geometry().expect("the seed leg has the report's structure");
    let offset = LegGeometry::with_offsets(0.02, 0.05, 0.09, 0.14, [0.3, -0.7, 1.1]);

    // trigonometry
    for i in 0..CASES {
        let x: [f64; 8] = std::array::from_fn(|_| rng.angle());
        let (s, c) = trig::sin_cos_lanes(x);
        line(&mut out, &format!("sin_cos_lanes {i}"), s.into_iter().chain(c));
        let (s, c) = trig::sin_cos4([x[0], x[1], x[2], x[3]]);
        line(&mut out, &format!("sin_cos4 {i}"), s.into_iter().chain(c));
        let (s, c) = trig::sin_cos3([x[4], x[5], x[6]]);
        line(&mut out, &format!("sin_cos3 {i}"), s.into_iter().chain(c));
        let y: [f64; 8] = std::array::from_fn(|_| rng.next());
        line(
            &mut out,
            &format!("atan2_lanes {i}"),
            trig::atan2_lanes(y, x.map(|v| v.sin())),
        );
    }

    // the leg's closed forms
    for i in 0..CASES {
        let q = Vector3::new(rng.angle(), rng.angle(), rng.angle());
        for (name, g) in [("seed", &g), ("offset", &offset)] {
            let k = g.kinematics(&q);
            line(
                &mut out,
                &format!("kinematics {name} {i}"),
                k.foot.iter().chain(k.jacobian.iter()).copied().chain([k.det]),
            );
            let (p, j) = g.foot_and_jacobian(&q);
            line(
                &mut out,
                &format!("foot_and_jacobian {name} {i}"),
                p.iter().chain(j.iter()).copied(),
            );
            line(
                &mut out,
                &format!("foot_position {name} {i}"),
                g.foot_position(&q).iter().copied(),
            );
            line(
                &mut out,
                &format!("position_jacobian {name} {i}"),
                g.position_jacobian(&q).iter().copied(),
            );
            line(
                &mut out,
                &format!("det_jacobian {name} {i}"),
                [g.det_jacobian(&q), g.rho(&q)],
            );
        }
    }

    // the batch
    let rows: Vec<[f64; 3]> = (0..BATCH).map(|_| [rng.angle(), rng.angle(), rng.angle()]).collect();
    let q = JointBatch::from_rows(&rows);
    let mut feet = FootBatch::default();
    foot_positions(&offset, &q, &mut feet);
    let mut fj = FootJacobianBatch::default();
    foot_and_jacobians(&offset, &q, &mut fj);
    for i in 0..BATCH {
        line(&mut out, &format!("batch foot {i}"), [feet.x[i], feet.y[i], feet.z[i]]);
        line(
            &mut out,
            &format!("batch foot_and_jacobians {i}"),
            [fj.foot.x[i], fj.foot.y[i], fj.foot.z[i], fj.det[i]]
                .into_iter()
                .chain(fj.jacobian.iter().map(|c| c[i])),
        );
    }
    let (mut foot, mut jacobian, mut det) = (vec![[0.0; 3]; BATCH], vec![[[0.0; 3]; 3]; BATCH], vec![0.0; BATCH]);
    let rows_out = FootJacobianRows {
        foot: Some(&mut foot),
        jacobian: Some(&mut jacobian),
        det: Some(&mut det),
    };
    foot_and_jacobians_rows(&offset, &rows, rows_out).expect("outputs of the batch's length");
    for i in 0..BATCH {
        line(
            &mut out,
            &format!("batch foot_and_jacobians_rows {i}"),
            foot[i]
                .into_iter()
                .chain([det[i]])
                .chain(jacobian[i].into_iter().flatten()),
        );
    }

    // inverse kinematics: targets inside and outside the reach, on and off the coxa axis
    let lm = LevenbergMarquardt::default();
    let seed = [30f64.to_radians(), 20f64.to_radians(), -110f64.to_radians()];
    for i in 0..CASES {
        let q = Vector3::new(rng.next() * PI, rng.next() * PI, rng.next() * PI);
        let mut t = g.foot_position(&q);
        if i % 10 == 0 {
            t *= 1.5; // out of reach
        }
        if i % 37 == 0 {
            t.x = 0.0;
            t.y = 0.0;
        }
        match ik::solve_all(&g, &[None; 3], &t, 0.1) {
            Ok(set) => {
                for s in set.as_slice() {
                    line(
                        &mut out,
                        &format!("solve_all {i} {:?}", s.branch),
                        s.q.iter().copied().chain([s.residual]),
                    );
                }
            }
            Err(e) => out.push(format!("solve_all {i} error {e}")),
        }
        match lm.solve(&leg, &t, &seed) {
            Ok(s) => line(
                &mut out,
                &format!("lm {i} iterations {}", s.iterations),
                s.q.iter().copied().chain([s.residual]),
            ),
            Err(e) => out.push(format!("lm {i} error {e}")),
        }
    }

    // dynamics: the closed forms behind rnea, crba, aba, and the recursive twin
    let mb = Multibody::<3>::new(&leg).expect("the seed leg");
    let slow = mb.recursive_only();
    let cf = mb.closed_form().expect("the seed leg has the report's structure");
    for i in 0..CASES {
        let q = Vector3::new(rng.angle(), rng.angle(), rng.angle());
        let qd = Vector3::new(rng.next() * 5.0, rng.next() * 5.0, rng.next() * 5.0);
        let qdd = Vector3::new(rng.next() * 20.0, rng.next() * 20.0, rng.next() * 20.0);
        let tau = Vector3::new(rng.next(), rng.next(), rng.next());
        for (name, mb) in [("closed", &mb), ("recursive", &slow)] {
            line(
                &mut out,
                &format!("rnea {name} {i}"),
                rnea(mb, &q, &qd, &qdd).iter().copied(),
            );
            line(&mut out, &format!("crba {name} {i}"), crba(mb, &q).iter().copied());
            line(
                &mut out,
                &format!("aba {name} {i}"),
                aba(mb, &q, &qd, &tau).iter().copied(),
            );
            line(
                &mut out,
                &format!("gravity {name} {i}"),
                gravity_torques(mb, &q).iter().copied(),
            );
        }
        let (m, c, gq) = cf.terms(&q, &qd);
        line(
            &mut out,
            &format!("terms {i}"),
            m.iter().chain(c.iter()).chain(gq.iter()).copied(),
        );
        line(&mut out, &format!("coriolis {i}"), cf.coriolis(&q, &qd).iter().copied());
        line(
            &mut out,
            &format!("inverse_dynamics {i}"),
            cf.inverse_dynamics(&q, &qd, &qdd).iter().copied(),
        );
        let fd = cf.forward_dynamics(&q, &qd, &tau);
        line(
            &mut out,
            &format!("forward_dynamics {i}"),
            fd.iter().flat_map(|v| v.iter().copied()),
        );
        let (t, v) = cf.energies(&q, &qd);
        line(&mut out, &format!("energies {i}"), [t, v]);
    }

    // the walk: a turning tripod walk of the default robot with a body offset, every
    // tick's joints, rates, feet and margin (the tick runs under one dispatch)
    let robot = HexapodModel::default_robot();
    let turn = BodyCommand {
        forward: 0.04,
        lateral: 0.01,
        yaw_rate: 0.3,
    };
    let scenario = Scenario::constant(turn, 1.5)
        .and_then(|s| {
            s.with_body(vec![BodyTarget {
                pose: BodyPose {
                    translation: Vector3::new(0.005, -0.004, 0.01),
                    roll: 0.03,
                    pitch: -0.02,
                    yaw: 0.05,
                },
                ramp: 0.5,
            }])
        })
        .expect("a valid scenario");
    let params = WalkParams::for_speed(Gait::of(GaitKind::Tripod), turn.speed());
    let mut walker = Walker::new(&robot, params, &scenario).expect("valid walk parameters");
    for k in 0..1500 {
        let d = walker.tick();
        line(
            &mut out,
            &format!("walk tick {k}"),
            d.q.0
                .iter()
                .chain(&d.qd.0)
                .chain(&d.feet_in_world.0)
                .flat_map(|v| v.iter().copied())
                .chain([d.margin]),
        );
    }
    out
}

/// Run by [`every_path_gives_the_same_bits`] in a child process, once per path: writes
/// the path in use, the selection, then the digest to the file named by [`OUT_ENV`].
#[test]
#[ignore = "run by every_path_gives_the_same_bits in a child process, once per code path"]
fn digest_on_this_path() {
    let Ok(file) = std::env::var(OUT_ENV) else {
        return;
    };
    let mut lines = vec![
        format!("path {}", path()),
        format!("selection {:?}", selection().map_err(|e| e.to_string())),
    ];
    lines.extend(digest());
    std::fs::write(file, lines.join("\n")).expect("write the digest");
}

/// This test binary's digest with `HEXABOT_KERNEL=value`.
fn digest_with(value: &str) -> Vec<String> {
    let file = std::env::temp_dir().join(format!("hexabot-kernel-paths-{}-{value}.txt", std::process::id()));
    let status = Command::new(std::env::current_exe().expect("the test binary"))
        .args([
            "--exact",
            "digest_on_this_path",
            "--ignored",
            "--test-threads=1",
            "--quiet",
        ])
        .env(KERNEL_ENV, value)
        .env(OUT_ENV, &file)
        .stdout(Stdio::null())
        .status()
        .expect("run the test binary again");
    assert!(status.success(), "the child with {KERNEL_ENV}={value} failed");
    let text = std::fs::read_to_string(&file).expect("the child's digest");
    std::fs::remove_file(&file).ok();
    text.lines().map(str::to_string).collect()
}

#[test]
fn every_path_gives_the_same_bits() {
    let baseline = digest_with("baseline");
    assert_eq!(baseline[0], "path baseline");
    assert!(
        baseline.len() > 5 * CASES,
        "the digest is too short: {}",
        baseline.len()
    );
    for p in Path::ALL.into_iter().skip(1) {
        if !p.is_supported() {
            eprintln!("kernel paths: {p} not compared (this processor cannot run it)");
            continue;
        }
        let other = digest_with(p.name());
        assert_eq!(other[0], format!("path {p}"), "{KERNEL_ENV}={p} was not obeyed");
        assert_eq!(other.len(), baseline.len(), "{p}: another number of results");
        for (a, b) in baseline.iter().zip(&other).skip(2) {
            assert_eq!(a, b, "{p} differs from the baseline");
        }
        eprintln!(
            "kernel paths: {p} = baseline, {} results bit for bit",
            baseline.len() - 2
        );
    }
}

#[test]
fn a_path_that_cannot_run_is_reported_and_the_baseline_runs() {
    let unknown = digest_with("sse9");
    assert_eq!(unknown[0], "path baseline");
    assert!(unknown[1].contains("names no code path"), "{}", unknown[1]);
    if let Some(p) = Path::ALL.into_iter().find(|p| !p.is_supported()) {
        let lacking = digest_with(p.name());
        assert_eq!(lacking[0], "path baseline");
        assert!(lacking[1].contains("cannot run that path"), "{}", lacking[1]);
    }
}
