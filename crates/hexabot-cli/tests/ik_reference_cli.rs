//! `hexabot simulate` with `[dynamics] reference = "ik"` and `hexabot plot` of a dynamics
//! CSV, from outside: the embedded `ellipse-step-servo` scenario's files (dynamics
//! columns, finite values, summary), the servo-driven foot against the ellipse written
//! by hand, the IK reference against the resolved-rate one on the same path, and every
//! bad-input path (exit code 2, message naming file, field and value, no output).

use serde_json::Value;
use std::f64::consts::TAU;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

const BIN: &str = env!("CARGO_BIN_EXE_hexabot");
const ELLIPSE_SERVO: &str = include_str!("../../../scenarios/ellipse-step-servo.toml");
const SEED_A70_SERVO: &str = include_str!("../../../scenarios/seed-a70-servo.toml");
const LINE: &str = include_str!("../../../scenarios/line.toml");

/// Servo sag and lag against the ellipse, mm: with k_p = 8 N·m/rad the femur's gravity
/// torque (~0.1 N·m) and the shaft damping k_d·q̇ (0.15 × ≤ 1 rad/s) leave joint errors
/// of ~20 mrad, i.e. a few mm at the foot 0.15–0.2 m away; 5 mm bounds it.
const SERVO_FOLLOW_TOL_MM: f64 = 5.0;
/// FK(q_ref) is the commanded point to rounding, so |foot_dyn − x_d| equals the CSV's
/// foot_error = |FK(q) − FK(q_ref)| to far below a micrometre (CSV digits are exact).
const FOOT_ERROR_IDENTITY_TOL_MM: f64 = 1e-6;
/// The closed-loop resolved-rate run follows the ellipse to ~1e-9 mm, so its joint
/// reference equals the IK one to ~1e-11 rad; a position servo sees only q_ref, so both
/// runs' feet agree to that over 4 s (1e-4 mm leaves room for the integration).
const SAME_PATH_TOL_MM: f64 = 1e-4;

fn run(args: &[&str]) -> Output {
    Command::new(BIN).args(args).output().expect("hexabot runs")
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("hexabot-ikref-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn read_csv(path: &Path) -> (Vec<String>, Vec<Vec<f64>>) {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    let header: Vec<String> = lines.next().unwrap().split(',').map(String::from).collect();
    let rows = lines
        .map(|l| l.split(',').map(|c| c.parse::<f64>().unwrap()).collect::<Vec<f64>>())
        .collect();
    (header, rows)
}

fn col(header: &[String], name: &str) -> usize {
    header
        .iter()
        .position(|h| h == name)
        .unwrap_or_else(|| panic!("no column {name}"))
}

fn simulate_file(text: &str, dir: &Path, name: &str) -> (Output, PathBuf, String) {
    let file = dir.join(format!("{name}.toml"));
    std::fs::write(&file, text).unwrap();
    let out = dir.join(format!("{name}-out"));
    let o = run(&[
        "simulate",
        file.to_str().unwrap(),
        "--json",
        "--out",
        out.to_str().unwrap(),
    ]);
    (o, out, file.display().to_string())
}

fn check_png_svg(dir: &Path, stem: &str, unit: &str) {
    let png = std::fs::read(dir.join(format!("{stem}.png"))).unwrap();
    assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n", "{stem}.png signature");
    let svg = std::fs::read_to_string(dir.join(format!("{stem}.svg"))).unwrap();
    assert!(svg.contains("<svg"), "{stem}.svg");
    assert!(svg.contains(unit), "{stem}.svg names the unit {unit}");
}

/// The seed leg's foot (mm) by the report's closed form, for q0 = (30°, 20°, −110°).
fn seed_start_foot_mm() -> [f64; 3] {
    let (q1, q2, q3) = (30f64.to_radians(), 20f64.to_radians(), -110f64.to_radians());
    let rho = 50.0 + 90.0 * q2.cos() + 140.0 * (q2 + q3).cos();
    [
        q1.cos() * rho,
        q1.sin() * rho,
        20.0 + 90.0 * q2.sin() + 140.0 * (q2 + q3).sin(),
    ]
}

#[test]
fn ellipse_step_servo_tracks_the_ellipse_with_finite_dynamics_columns() {
    let d = tmp("ess");
    let out = d.join("out");
    let o = run(&[
        "simulate",
        "--scenario",
        "ellipse-step-servo",
        "--json",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let j: Value = serde_json::from_slice(&o.stdout).unwrap();
    let dy = &j["dynamics"];
    assert_eq!(dy["reference"], "ik");
    assert_eq!(dy["actuator"]["name"], "position_servo");
    assert_eq!(dy["actuator"]["stiffness"], 8.0);
    assert_eq!(dy["actuator"]["damping"], 0.15);
    assert_eq!(dy["actuator"]["torque_limit"], 1.5);
    assert_eq!(dy["gravity"][2], -9.81);
    assert_eq!(dy["ik_reference"]["branch"], "front_knee_up");
    assert_eq!(dy["ik_reference"]["min_abs_det_j"]["unit"], "mm^3");
    assert!(dy["ik_reference"]["min_abs_det_j"]["value"].as_f64().unwrap() >= 1e5);
    let max_err = dy["max_foot_error"].as_f64().unwrap();
    assert!(
        max_err.is_finite() && max_err > 0.0 && max_err < SERVO_FOLLOW_TOL_MM,
        "{max_err}"
    );
    assert!(dy["rms_foot_error"].as_f64().unwrap() <= max_err);
    // summary.json on disk is what --json printed
    let on_disk: Value = serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(on_disk, j);

    let (h, rows) = read_csv(&out.join("samples.csv"));
    assert_eq!(rows.len(), 4001);
    assert!(rows.iter().flatten().all(|v| v.is_finite()));
    let t = col(&h, "t [s]");
    let foot = [
        col(&h, "foot_dyn_x [mm]"),
        col(&h, "foot_dyn_y [mm]"),
        col(&h, "foot_dyn_z [mm]"),
    ];
    let fe = col(&h, "foot_error [mm]");
    for name in [
        "tau1 [N·m]",
        "tau2 [N·m]",
        "tau3 [N·m]",
        "e_q1 [rad]",
        "q_dyn1 [rad]",
        "saturated1",
    ] {
        col(&h, name);
    }
    // the ellipse by hand: c = start − a·x, x_d = c + a cos(2πt/T) x + b sin(2πt/T) z
    let s = seed_start_foot_mm();
    let (a, b, period) = (40.0, 20.0, 2.0);
    let mut worst: f64 = 0.0;
    for r in &rows {
        let w = TAU * r[t] / period;
        let xd = [s[0] - a + a * w.cos(), s[1], s[2] + b * w.sin()];
        let err = (0..3).map(|i| (r[foot[i]] - xd[i]).powi(2)).sum::<f64>().sqrt();
        assert!(
            (err - r[fe]).abs() < FOOT_ERROR_IDENTITY_TOL_MM,
            "t = {}: |foot − x_d| = {err}, foot_error = {}",
            r[t],
            r[fe]
        );
        worst = worst.max(err);
    }
    assert!(worst < SERVO_FOLLOW_TOL_MM, "{worst} mm");
    check_png_svg(&out, "torques", "[N·m]");
    check_png_svg(&out, "tracking_error", "[mm]");
    std::fs::remove_dir_all(&d).ok();
}

#[test]
fn ik_and_resolved_rate_references_agree_on_a_path_the_kinematic_run_follows() {
    let d = tmp("same");
    let (ik, ik_out, _) = simulate_file(ELLIPSE_SERVO, &d, "ik");
    let rr_text = ELLIPSE_SERVO.replace("reference = \"ik\"  ", "reference = \"resolved_rate\"  ");
    assert_ne!(rr_text, ELLIPSE_SERVO);
    let (rr, rr_out, _) = simulate_file(&rr_text, &d, "rr");
    assert!(
        ik.status.success() && rr.status.success(),
        "{}{}",
        stderr(&ik),
        stderr(&rr)
    );
    let rr_json: Value = serde_json::from_slice(&rr.stdout).unwrap();
    assert_eq!(rr_json["dynamics"]["reference"], "resolved_rate");
    assert!(rr_json["dynamics"]["ik_reference"].is_null());
    let (h, a) = read_csv(&ik_out.join("samples.csv"));
    let (h2, b) = read_csv(&rr_out.join("samples.csv"));
    assert_eq!(h, h2, "the same columns");
    let foot = [
        col(&h, "foot_dyn_x [mm]"),
        col(&h, "foot_dyn_y [mm]"),
        col(&h, "foot_dyn_z [mm]"),
    ];
    for (ra, rb) in a.iter().zip(&b) {
        let gap = (0..3).map(|i| (ra[foot[i]] - rb[foot[i]]).powi(2)).sum::<f64>().sqrt();
        assert!(gap < SAME_PATH_TOL_MM, "t = {}: {gap} mm", ra[0]);
    }
    std::fs::remove_dir_all(&d).ok();
}

#[test]
fn a_bad_reference_word_exits_2_naming_file_field_and_value() {
    let d = tmp("badword");
    let text = ELLIPSE_SERVO.replace("reference = \"ik\"  ", "reference = \"spline\"  ");
    assert_ne!(text, ELLIPSE_SERVO);
    let (o, out, file) = simulate_file(&text, &d, "bad");
    assert_eq!(o.status.code(), Some(2));
    let err = stderr(&o);
    for needle in [file.as_str(), "reference", "spline", "resolved_rate", "ik"] {
        assert!(err.contains(needle), "{err} lacks {needle}");
    }
    assert!(!out.exists(), "no output directory after a failure");
    // --json prints the error object on stdout
    let j: Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(j["error"]["kind"], "bad_input");
    std::fs::remove_dir_all(&d).ok();
}

#[test]
fn ik_with_a_velocity_command_exits_2_naming_the_field() {
    let d = tmp("velocity");
    let text = SEED_A70_SERVO.replace(
        "torque_limit = 1.5        # N·m: |τ| ≤ 1.5 N·m per joint",
        "torque_limit = 1.5\nreference = \"ik\"",
    );
    assert_ne!(text, SEED_A70_SERVO);
    let (o, out, file) = simulate_file(&text, &d, "vel");
    assert_eq!(o.status.code(), Some(2));
    let err = stderr(&o);
    for needle in [
        file.as_str(),
        "dynamics.reference = \"ik\"",
        "command.type = \"velocity\"",
        "line",
        "ellipse",
    ] {
        assert!(err.contains(needle), "{err} lacks {needle}");
    }
    assert!(!out.exists());
    std::fs::remove_dir_all(&d).ok();
}

#[test]
fn an_unknown_key_in_dynamics_is_still_refused() {
    let d = tmp("unknown");
    let text = ELLIPSE_SERVO.replace("reference = \"ik\"  ", "reference = \"ik\"\nreferense = \"ik\"  ");
    let (o, out, file) = simulate_file(&text, &d, "unknown");
    assert_eq!(o.status.code(), Some(2));
    let err = stderr(&o);
    assert!(err.contains(&file) && err.contains("referense"), "{err}");
    assert!(!out.exists());
    std::fs::remove_dir_all(&d).ok();
}

/// The quintic line of `line.toml`, from the seed start to `to` (mm) in 2 s.
fn quintic_point(s: &[f64; 3], to: &[f64; 3], t: f64) -> [f64; 3] {
    let tau = (t / 2.0).clamp(0.0, 1.0);
    let sc = tau.powi(3) * (10.0 - 15.0 * tau + 6.0 * tau * tau);
    [0, 1, 2].map(|i| s[i] + sc * (to[i] - s[i]))
}

/// Distance from the femur joint (mm) of a foot point of the seed leg (front coxa branch).
fn femur_distance_mm(p: &[f64; 3]) -> f64 {
    (p[0].hypot(p[1]) - 50.0).hypot(p[2] - 20.0)
}

#[test]
fn an_out_of_reach_line_exits_2_with_the_time_and_the_point() {
    let d = tmp("reach");
    let to = [400.0, 20.0, -60.0];
    let text = format!(
        "{}\n[dynamics]\nintegrator = \"rk4\"\nactuator = \"position_servo\"\nstiffness = 8.0\ndamping = 0.15\n\
         torque_limit = 1.5\nreference = \"ik\"\n",
        LINE.replace("to = [180.0, 20.0, -60.0]", "to = [400.0, 20.0, -60.0]")
            .replace("det_threshold = 1e5 ", "det_threshold = 0.0 ")
    );
    let (o, out, file) = simulate_file(&text, &d, "far");
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    let err = stderr(&o);
    assert!(
        err.contains(&file) && err.contains("dynamics.reference = \"ik\""),
        "{err}"
    );
    assert!(err.contains("out of reach") && err.contains(" mm"), "{err}");
    assert!(!out.exists());
    let j: Value = serde_json::from_slice(&o.stdout).unwrap();
    let e = &j["error"];
    assert_eq!(e["kind"], "unreachable");
    assert_eq!(e["length_unit"], "mm");
    let t = e["t"].as_f64().unwrap();
    let target: Vec<f64> = e["target"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_f64().unwrap())
        .collect();
    // the reported point is the line's at t, beyond L2 + L3 = 230 mm; the sample before is not
    let s = seed_start_foot_mm();
    let p = quintic_point(&s, &to, t);
    assert!(
        (0..3).all(|i| (p[i] - target[i]).abs() < FOOT_ERROR_IDENTITY_TOL_MM),
        "{p:?} vs {target:?}"
    );
    assert!(femur_distance_mm(&p) > 230.0);
    assert!(femur_distance_mm(&quintic_point(&s, &to, t - 0.001)) <= 230.0 + 1e-9);
    assert!(err.contains(&format!("t = {t} s")), "{err}");
    std::fs::remove_dir_all(&d).ok();
}

#[test]
fn plot_of_a_dynamics_csv_redraws_the_torque_and_tracking_figures() {
    let d = tmp("plot");
    let out = d.join("out");
    let o = run(&[
        "simulate",
        "--scenario",
        "ellipse-step-servo",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let plots = d.join("plots");
    let o = run(&[
        "plot",
        out.join("samples.csv").to_str().unwrap(),
        "--out",
        plots.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(String::from_utf8_lossy(&o.stdout).contains("wrote 9 figures"));
    for (f, unit) in [
        ("torques", "[N·m]"),
        ("tracking_error", "[mrad]"),
        ("foot_position", "[mm]"),
        ("path_xz", "[mm]"),
    ] {
        check_png_svg(&plots, f, unit);
    }
    let svg = std::fs::read_to_string(plots.join("torques.svg")).unwrap();
    assert!(
        svg.contains("N·m") && svg.contains("limit"),
        "torque unit and the limit from summary.json"
    );
    let svg = std::fs::read_to_string(plots.join("tracking_error.svg")).unwrap();
    assert!(svg.contains("IK reference") && svg.contains("mrad"));
    // a CSV with only some of the dynamics columns is bad input, nothing written
    let text = std::fs::read_to_string(out.join("samples.csv")).unwrap();
    let partial = d.join("partial.csv");
    std::fs::write(&partial, text.replacen("tau3 [N·m]", "torque3 [N·m]", 1)).unwrap(); // tau3 gone
    let bad = d.join("bad-plots");
    let o = run(&["plot", partial.to_str().unwrap(), "--out", bad.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("tau1..3") && stderr(&o).contains(partial.to_str().unwrap()));
    assert!(!bad.exists());
    // a kinematic CSV: the seven kinematic figures only
    let kin = d.join("kin");
    assert!(
        run(&["simulate", "--scenario", "ellipse-step", "--out", kin.to_str().unwrap()])
            .status
            .success()
    );
    let kplots = d.join("kplots");
    let o = run(&[
        "plot",
        kin.join("samples.csv").to_str().unwrap(),
        "--out",
        kplots.to_str().unwrap(),
    ]);
    assert!(o.status.success());
    assert!(kplots.join("path_xz.png").exists() && !kplots.join("torques.png").exists());
    std::fs::remove_dir_all(&d).ok();
}
