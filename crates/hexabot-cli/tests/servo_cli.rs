//! `hexabot simulate` with a `[dynamics]` table: the embedded servo scenarios' outputs
//! (samples.csv columns and units, summary.json's `dynamics` object, the figures), the
//! servo torque against the hand-derived gravity torque of the slow a70 stroke, and every
//! bad-input path of the table (exit code 2, message naming file and field, no output).

use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

const BIN: &str = env!("CARGO_BIN_EXE_hexabot");
/// The a70 stroke is slow (q̈ ≲ 1 rad/s², M ≲ 2e-3 kg·m²): the servo torque differs from
/// the static gravity torque by the inertial and Coriolis part, ≲ 3e-3 N·m.
const QUASI_STATIC_TOL_NM: f64 = 5e-3;

fn run(args: &[&str]) -> Output {
    Command::new(BIN).args(args).output().expect("hexabot runs")
}

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("hexabot-servo-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}

fn simulate(scenario: &str, out: &Path) -> Value {
    let o = out.display().to_string();
    let r = run(&["simulate", "--scenario", scenario, "--out", &o, "--json"]);
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    serde_json::from_slice(&r.stdout).unwrap()
}

#[test]
fn seed_a70_servo_writes_dynamics_columns_summary_and_figures() {
    let out = scratch("a70");
    let j = simulate("seed-a70-servo", &out);
    let d = &j["dynamics"];
    assert_eq!(d["actuator"]["name"], "position_servo");
    assert_eq!(d["actuator"]["stiffness"], 8.0);
    assert_eq!(d["actuator"]["torque_limit"], 1.5);
    assert_eq!(d["units"]["torque"], "N·m");
    for key in [
        "peak_torque",
        "rms_torque",
        "max_foot_error",
        "rms_foot_error",
        "time_saturated",
        "max_joint_error",
    ] {
        assert!(d.get(key).is_some(), "summary.dynamics lacks {key}");
    }
    assert_eq!(d["saturated"], false);
    for f in ["torques", "tracking_error"] {
        for ext in ["png", "svg"] {
            assert!(out.join(format!("{f}.{ext}")).exists(), "{f}.{ext}");
        }
    }
    let csv = std::fs::read_to_string(out.join("samples.csv")).unwrap();
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = |name: &str| {
        header
            .iter()
            .position(|h| *h == name)
            .unwrap_or_else(|| panic!("no column {name}"))
    };
    let (q2, q3, t2, t3) = (
        col("q_dyn2 [rad]"),
        col("q_dyn3 [rad]"),
        col("tau2 [N·m]"),
        col("tau3 [N·m]"),
    );
    col("foot_error [mm]");
    col("saturated1");
    col("kinetic_energy [J]");
    // the servo holds the leg up: τ ≈ g(q) of the closed form
    // g2 = g0 (m2 L2/2 c2 + m3 (L2 c2 + L3/2 c23)), g3 = g0 m3 L3/2 c23
    let (g0, m2, m3, l2, l3) = (9.81, 0.080, 0.040, 0.090, 0.140);
    let mut rows = 0;
    for line in lines.skip(200) {
        // after the first 0.2 s the servo's initial sag transient has died out
        let v: Vec<f64> = line.split(',').map(|x| x.parse().unwrap()).collect();
        let (c2, c23) = (v[q2].cos(), (v[q2] + v[q3]).cos());
        let g2 = g0 * (m2 * l2 / 2.0 * c2 + m3 * (l2 * c2 + l3 / 2.0 * c23));
        let g3 = g0 * m3 * l3 / 2.0 * c23;
        assert!((v[t2] - g2).abs() < QUASI_STATIC_TOL_NM, "τ2 {} vs g2 {g2}", v[t2]);
        assert!((v[t3] - g3).abs() < QUASI_STATIC_TOL_NM, "τ3 {} vs g3 {g3}", v[t3]);
        rows += 1;
    }
    assert!(rows > 3000);
}

#[test]
fn seed_a150_servo_saturates_at_the_singularity() {
    let out = scratch("a150");
    let j = simulate("seed-a150-servo", &out);
    let d = &j["dynamics"];
    assert_eq!(d["saturated"], true);
    assert!(d["time_saturated"].as_f64().unwrap() > 0.0);
    let peak: Vec<f64> = d["peak_torque"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect();
    assert!(peak.iter().all(|&p| p <= 1.5));
    assert!(peak.contains(&1.5), "{peak:?}");
}

#[test]
fn bad_dynamics_tables_exit_2_without_output() {
    let seed = include_str!("../../../scenarios/seed-a70-servo.toml");
    for (edit, needles) in [
        (
            ("actuator = \"position_servo\"", "actuator = \"hydraulic\""),
            vec!["hydraulic"],
        ),
        (
            ("stiffness = 8.0", "gain = 8.0"),
            vec!["dynamics.gain", "does not apply"],
        ),
        (
            ("damping = 0.15 ", "# no damping "),
            vec!["dynamics.damping", "required"],
        ),
        (
            ("torque_limit = 1.5", "torque_limit = -1.5"),
            vec!["dynamics.torque_limit", "-1.5"],
        ),
        (
            ("stiffness = 8.0", "stiffness = nan"),
            vec!["dynamics.stiffness", "finite"],
        ),
        (
            ("integrator = \"rk4\"        # or", "integrator = \"verlet\"  # or"),
            vec!["verlet"],
        ),
    ] {
        let text = seed.replace(edit.0, edit.1);
        assert_ne!(text, seed, "edit {edit:?} did not apply");
        let file = scratch("bad.toml");
        std::fs::write(&file, text).unwrap();
        let out = scratch("bad-out");
        let (f, o) = (file.display().to_string(), out.display().to_string());
        let r = run(&["simulate", &f, "--out", &o]);
        assert_eq!(r.status.code(), Some(2), "{edit:?}");
        let err = String::from_utf8_lossy(&r.stderr);
        assert!(err.contains(&f), "{err}");
        for n in needles {
            assert!(err.contains(n), "{edit:?}: {err} lacks {n}");
        }
        assert!(!out.exists(), "no output directory after a failure");
    }
}

/// `actuator = "velocity_servo"` from a scenario file: every row's torque is
/// sat(k_v (q̇_ref − q̇)) of the row's kinematic rates (the reference) and the leg's rates,
/// flagged saturated exactly where the law exceeds the limit. A limit of 0.05 N·m, below
/// the femur's gravity torque (≈ 0.09 N·m, the closed form above), makes both kinds of row.
#[test]
fn velocity_servo_scenario_applies_the_clamped_rate_error() {
    const GAIN: f64 = 0.5; // N·m·s/rad
    const LIMIT: f64 = 0.05; // N·m
                             // τ is printed with 17 significant digits and the law is one product: rounding only
    const TORQUE_TOL_NM: f64 = 1e-15;
    let seed = include_str!("../../../scenarios/seed-a70-servo.toml");
    let text = seed
        .replace("actuator = \"position_servo\"", "actuator = \"velocity_servo\"")
        .replace("stiffness = 8.0", &format!("gain = {GAIN}"))
        .replace("damping = 0.15 ", "# no damping ")
        .replace("torque_limit = 1.5", &format!("torque_limit = {LIMIT}"));
    let file = scratch("velocity-servo.toml");
    std::fs::write(&file, text).unwrap();
    let out = scratch("velocity-servo-out");
    let r = run(&[
        "simulate",
        &file.display().to_string(),
        "--out",
        &out.display().to_string(),
        "--json",
    ]);
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let summary: Value = serde_json::from_slice(&r.stdout).unwrap();
    assert_eq!(summary["dynamics"]["actuator"]["name"], "velocity_servo");
    assert_eq!(summary["dynamics"]["actuator"]["gain"], GAIN);
    let csv = std::fs::read_to_string(out.join("samples.csv")).unwrap();
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = |name: String| {
        header
            .iter()
            .position(|h| *h == name)
            .unwrap_or_else(|| panic!("no column {name}"))
    };
    let (mut saturated, mut free) = (0, 0);
    for line in lines {
        let v: Vec<f64> = line.split(',').map(|x| x.parse().unwrap()).collect();
        for j in 1..=3 {
            let raw = GAIN * (v[col(format!("qd{j} [rad/s]"))] - v[col(format!("qd_dyn{j} [rad/s]"))]);
            let tau = v[col(format!("tau{j} [N·m]"))];
            assert!(
                (tau - raw.clamp(-LIMIT, LIMIT)).abs() <= TORQUE_TOL_NM,
                "τ{j} = {tau}, law {raw} clamped"
            );
            let flag = v[col(format!("saturated{j}"))] == 1.0;
            assert_eq!(flag, raw.abs() > LIMIT, "saturated{j}: τ law {raw}");
            if flag {
                saturated += 1;
            } else {
                free += 1;
            }
        }
    }
    assert!(saturated > 0 && free > 0, "saturated {saturated}, free {free}");
}
