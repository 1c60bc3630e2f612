//! `hexabot simulate` and `hexabot plot` from outside: the files written (columns, units,
//! PNG and SVG), the summary's contract, the seed's physics checked from the CSV against
//! the closed form, and every bad-input path (exit code 2, message, nothing written).

use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

const BIN: &str = env!("CARGO_BIN_EXE_hexabot");
const SEED_A70: &str = include_str!("../../../scenarios/seed-a70.toml");

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("hexabot-sim-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn run(args: &[&str]) -> Output {
    Command::new(BIN).args(args).output().expect("run hexabot")
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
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

fn summary(dir: &Path) -> Value {
    serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap()
}

const EXPECTED_HEADER: &str = "t [s],q1 [rad],q2 [rad],q3 [rad],qd1 [rad/s],qd2 [rad/s],qd3 [rad/s],\
foot_x [mm],foot_y [mm],foot_z [mm],foot_vx [mm/s],foot_vy [mm/s],foot_vz [mm/s],\
cmd_x [mm],cmd_y [mm],cmd_z [mm],cmd_vx [mm/s],cmd_vy [mm/s],cmd_vz [mm/s],\
det_j [mm^3],sigma_min [mm/rad],manipulability [mm^3],det_threshold [mm^3],\
near_singular,pseudo_inverse,policy_active,scale,damping [mm/rad],stopped,rate_limited";

const FIGURES: [&str; 7] = [
    "foot_position",
    "foot_velocity",
    "det_j",
    "joint_angles",
    "joint_rates",
    "path_xz",
    "path_xy",
];

fn check_figures(dir: &Path) {
    for f in FIGURES {
        let png = std::fs::read(dir.join(format!("{f}.png"))).unwrap();
        assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n", "{f}.png signature");
        let svg = std::fs::read_to_string(dir.join(format!("{f}.svg"))).unwrap();
        assert!(svg.starts_with("<svg") || svg.contains("<svg "), "{f}.svg");
        assert!(
            ["[mm", " mm", "[deg", "rad/s]"].iter().any(|u| svg.contains(u)),
            "{f}.svg names a unit"
        );
    }
}

/// Euler at 1 ms: the foot follows the closed form x0 + (A/ω)(1 − cos ωt) and stays on
/// the line to the integrator's drift, observed ≤ 0.04 mm over 4 s; 0.1 mm bounds it.
const EULER_PATH_TOL_MM: f64 = 0.1;
/// The seed scenarios' step, s.
const DT_S: f64 = 1e-3;
/// The seed leg's lengths, mm (models/seed-leg.toml).
const R0: f64 = 20.0;
const L1: f64 = 50.0;
const L2: f64 = 90.0;
const L3: f64 = 140.0;
/// A time shift from the integrator's drift along the path: Euler's foot is off the closed
/// form by ≤ 0.04 mm (EULER_PATH_TOL_MM's note), and the a150 foot moves at ≥ 140 mm/s
/// near t = 1.2 s (A sin ωt = 150 · sin(0.6π) mm/s): 0.04 / 140 s ≈ 0.3 ms.
const CROSSING_DRIFT_S: f64 = 3e-4;
/// Forward Euler's lag at the crossing: near the stretched knee q̇ grows like
/// 1/√(t* − t), and Euler, taking each step's rate at its start, reaches the threshold
/// late: 3 steps here (1.215 s, which scripts/check_seed_reference.py's plain-Python Euler
/// reproduces); one step more of margin.
const EULER_CROSSING_LAG_S: f64 = 4e-3;
/// Values printed to samples.csv with 17 significant digits and compared with a closed
/// form of a few products (mm, mm/rad, rad/s): rounding ~1e-13 relative; 1e-9 relative.
const CSV_REL_TOL: f64 = 1e-9;
/// Angles and the first sample's foot: the file's degrees converted once (rad) and the
/// seed's FK of them by hand (mm), both a few roundings.
const START_RAD_TOL: f64 = 1e-12;
const START_MM_TOL: f64 = 1e-9;

/// The seed's start q0 = (30°, 20°, −110°) and its foot by hand (mm): the report's P_x, P_y, P_z.
fn seed_foot_by_hand(q: [f64; 3]) -> [f64; 3] {
    let rho = L1 + L2 * q[1].cos() + L3 * (q[1] + q[2]).cos();
    [
        rho * q[0].cos(),
        rho * q[0].sin(),
        R0 + L2 * q[1].sin() + L3 * (q[1] + q[2]).sin(),
    ]
}

/// The seed leg's position Jacobian by hand (mm/rad), rows x, y, z.
fn seed_jacobian_by_hand(q: [f64; 3]) -> [[f64; 3]; 3] {
    let (s1, c1) = q[0].sin_cos();
    let rho = L1 + L2 * q[1].cos() + L3 * (q[1] + q[2]).cos();
    let (dr2, dr3) = (-L2 * q[1].sin() - L3 * (q[1] + q[2]).sin(), -L3 * (q[1] + q[2]).sin());
    let (dz2, dz3) = (L2 * q[1].cos() + L3 * (q[1] + q[2]).cos(), L3 * (q[1] + q[2]).cos());
    [
        [-s1 * rho, c1 * dr2, c1 * dr3],
        [c1 * rho, s1 * dr2, s1 * dr3],
        [0.0, dz2, dz3],
    ]
}

/// The time (s) at which |det J| of the exact a150 foot path drops below 1e5 mm³, by hand:
/// the foot at (x0 + (A/ω)(1 − cos ωt), y0, z0) with A = 150 mm/s, ω = π/2 rad/s; its
/// distance from the coxa axis rho = hypot(x, y0), from the femur joint
/// d² = (rho − L1)² + (z0 − r0)², the knee by the law of cosines
/// cos q3 = (d² − L2² − L3²) / (2 L2 L3), and |det J| = L2 L3 |sin q3| rho. Bisection on
/// the interval where the knee is still bent (≈ 1.21198 s).
fn a150_crossing_by_hand() -> f64 {
    let q0 = [30f64.to_radians(), 20f64.to_radians(), -110f64.to_radians()];
    let [x0, y0, z0] = seed_foot_by_hand(q0);
    let (a, w) = (150.0, std::f64::consts::FRAC_PI_2);
    let below = |t: f64| {
        let rho = (x0 + a / w * (1.0 - (w * t).cos())).hypot(y0);
        let c3 = ((rho - L1).powi(2) + (z0 - R0).powi(2) - L2 * L2 - L3 * L3) / (2.0 * L2 * L3);
        c3 >= 1.0 || L2 * L3 * (1.0 - c3 * c3).sqrt() * rho < 1e5
    };
    let (mut lo, mut hi) = (0.5, 1.5);
    assert!(!below(lo) && below(hi));
    for _ in 0..60 {
        let mid = 0.5 * (lo + hi);
        if below(mid) {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    hi
}

/// Column `name` of every row.
fn column(header: &[String], rows: &[Vec<f64>], name: &str) -> Vec<f64> {
    let c = col(header, name);
    rows.iter().map(|r| r[c]).collect()
}

/// Three columns `prefix{1,2,3} [unit]` or `prefix_{x,y,z} [unit]` of row `r`.
fn triple(header: &[String], r: &[f64], names: [&str; 3]) -> [f64; 3] {
    names.map(|n| r[col(header, n)])
}

#[test]
fn default_simulate_writes_the_seed_a70_outputs() {
    let d = tmp("a70");
    let out = d.join("out");
    let o = run(&["simulate", "--out", out.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    let (header, rows) = read_csv(&out.join("samples.csv"));
    assert_eq!(header.join(","), EXPECTED_HEADER);
    assert_eq!(rows.len(), 4001, "one row per step t = k·dt, k = 0..=4000");
    let (t, x, y, z) = (
        col(&header, "t [s]"),
        col(&header, "foot_x [mm]"),
        col(&header, "foot_y [mm]"),
        col(&header, "foot_z [mm]"),
    );
    // The start foot position from the seed's FK by hand: rho = L1 + L2 cos 20° + L3 cos(−90°).
    let rho = 50.0 + 90.0 * 20f64.to_radians().cos() + 140.0 * (-90f64).to_radians().cos();
    let (x0, y0) = (rho * 30f64.to_radians().cos(), rho * 30f64.to_radians().sin());
    let z0 = 20.0 + 90.0 * 20f64.to_radians().sin() + 140.0 * (-90f64).to_radians().sin();
    let (a, w) = (70.0, std::f64::consts::FRAC_PI_2);
    for (k, r) in rows.iter().enumerate() {
        assert!(r.iter().all(|v| v.is_finite()));
        assert!((r[t] - k as f64 * DT_S).abs() < START_RAD_TOL);
        let xc = x0 + a / w * (1.0 - (w * r[t]).cos());
        assert!((r[x] - xc).abs() < EULER_PATH_TOL_MM, "x at t = {}", r[t]);
        assert!((r[y] - y0).abs() < EULER_PATH_TOL_MM && (r[z] - z0).abs() < EULER_PATH_TOL_MM);
    }
    let s = summary(&out);
    assert_eq!(s["scenario"], "seed-a70");
    assert_eq!(s["units"]["length"], "mm");
    assert_eq!(s["units"]["angle"], "rad");
    assert_eq!(s["units"]["det_j"], "mm^3");
    assert_eq!(s["integrator"], "euler");
    assert_eq!(s["threshold"]["det_j"], 1e5);
    assert_eq!(s["threshold_crossed"], false);
    assert_eq!(s["episodes"].as_array().unwrap().len(), 0);
    assert!(s["min_abs_det_j"]["value"].as_f64().unwrap() > 1e5);
    assert_eq!(s["samples_recorded"], 4001);
    check_figures(&out);
    assert_eq!(std::fs::read_to_string(out.join("scenario.toml")).unwrap(), SEED_A70);
    std::fs::remove_dir_all(&d).ok();
}

#[test]
fn a150_reports_the_knee_crossing_with_finite_output() {
    let d = tmp("a150");
    let out = d.join("out");
    for integ in ["euler", "rk4"] {
        let o = run(&[
            "simulate",
            "--scenario",
            "seed-a150",
            "--integrator",
            integ,
            "--out",
            out.to_str().unwrap(),
        ]);
        assert!(o.status.success(), "{}", stderr(&o));
        let (header, rows) = read_csv(&out.join("samples.csv"));
        assert!(rows
            .iter()
            .all(|r| r.len() == header.len() && r.iter().all(|v| v.is_finite())));
        let near = col(&header, "near_singular");
        assert!(rows.iter().any(|r| r[near] == 1.0));
        let s = summary(&out);
        assert_eq!(s["integrator"], integ);
        assert_eq!(s["threshold_crossed"], true);
        let ep = &s["episodes"][0];
        assert_eq!(ep["closest_locus"], "knee_straight_or_folded");
        assert!(ep["loci"]
            .as_array()
            .unwrap()
            .iter()
            .any(|l| l == "knee_straight_or_folded"));
        let t0 = ep["start"]["t"].as_f64().unwrap();
        // The episode starts at the first sample (a multiple of dt) at or after the time
        // the exact foot path's |det J| drops below the threshold (`a150_crossing_by_hand`),
        // give or take the integrator's drift along the path.
        let t_hand = a150_crossing_by_hand();
        let lag = if integ == "euler" {
            EULER_CROSSING_LAG_S
        } else {
            CROSSING_DRIFT_S
        };
        assert!(
            t0 >= t_hand - CROSSING_DRIFT_S && t0 < t_hand + DT_S + lag,
            "{integ}: first crossing at t = {t0} s, by hand {t_hand} s"
        );
        assert!(s["max_joint_rate"]["value"].as_f64().unwrap() > 10.0);
        assert!(!s["departed_from_command"].is_null());
        assert!(s["verdict"].as_str().unwrap().contains("knee_straight_or_folded"));
    }
    std::fs::remove_dir_all(&d).ok();
}

#[test]
fn every_policy_override_runs_on_a150() {
    let d = tmp("policies");
    for policy in ["none", "stop", "damp", "scale"] {
        let out = d.join(policy);
        let o = run(&[
            "simulate",
            "--scenario",
            "seed-a150",
            "--integrator",
            "rk4",
            "--policy",
            policy,
            "--json",
            "--out",
            out.to_str().unwrap(),
        ]);
        assert!(o.status.success(), "{policy}: {}", stderr(&o));
        let s: Value = serde_json::from_slice(&o.stdout).unwrap();
        assert_eq!(s["policy"]["name"], policy);
        assert_eq!(s, summary(&out), "--json prints summary.json");
        match policy {
            "stop" => assert!(!s["policy_report"]["stopped"].is_null()),
            "scale" => assert!(s["policy_report"]["min_scale"].as_f64().unwrap() < 1.0),
            "damp" => {
                // Inside the threshold the damping follows λ² = λ_max²(1 − r²) with
                // r = |det J| / det_threshold (resolved_rate.rs; no σ_min threshold here,
                // open loop so no base damping), λ_max = 20 mm/rad (the override's
                // default); outside it is 0.
                const LAMBDA_MAX: f64 = 20.0; // mm/rad
                let (header, rows) = read_csv(&out.join("samples.csv"));
                let det = column(&header, &rows, "det_j [mm^3]");
                let threshold = column(&header, &rows, "det_threshold [mm^3]");
                let damping = column(&header, &rows, "damping [mm/rad]");
                let mut inside = 0;
                for k in 0..rows.len() {
                    let expected = if det[k].abs() < threshold[k] {
                        inside += 1;
                        let r = det[k].abs() / threshold[k];
                        LAMBDA_MAX * (1.0 - r * r).sqrt()
                    } else {
                        0.0
                    };
                    assert!(
                        (damping[k] - expected).abs() <= CSV_REL_TOL * LAMBDA_MAX,
                        "row {k}: λ = {} mm/rad, the law gives {expected}",
                        damping[k]
                    );
                    assert!(damping[k] <= LAMBDA_MAX, "row {k}: λ = {} > λ_max", damping[k]);
                }
                assert!(inside > 0, "the a150 run enters the threshold");
                let peak = s["policy_report"]["max_damping"].as_f64().unwrap();
                let column_peak = damping.iter().cloned().fold(0.0, f64::max);
                assert!((peak - column_peak).abs() <= CSV_REL_TOL * LAMBDA_MAX && peak <= LAMBDA_MAX);
                assert_eq!(
                    s["policy_report"]["active_steps"], inside,
                    "one active step per row inside"
                );
            }
            _ => {}
        }
    }
    std::fs::remove_dir_all(&d).ok();
}

#[test]
fn every_embedded_scenario_is_a_shipped_file_and_runs() {
    let o = run(&["simulate", "--list"]);
    assert!(o.status.success());
    let listed: Vec<String> = String::from_utf8_lossy(&o.stdout)
        .lines()
        .map(|l| l.split_whitespace().next().unwrap().to_string())
        .collect();
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios");
    let mut shipped: Vec<String> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path().file_stem().unwrap().to_string_lossy().into_owned())
        .collect();
    shipped.sort();
    let mut sorted = listed.clone();
    sorted.sort();
    assert_eq!(sorted, shipped);
    // Each embedded scenario's run against the shipped file's own statement, read here
    // with the toml crate (not the command's parser): the step count, the start in the
    // file's degrees, the seed's FK of it by hand, the threshold and the integrator.
    let d = tmp("embedded");
    for name in &listed {
        let out = d.join(name);
        let file: toml::Value =
            toml::from_str(&std::fs::read_to_string(dir.join(format!("{name}.toml"))).unwrap()).unwrap();
        assert_eq!(
            file["length_unit"].as_str(),
            Some("mm"),
            "{name}: the checks below are in mm"
        );
        assert_eq!(file["angle_unit"].as_str(), Some("deg"), "{name}");
        assert!(file.get("leg").is_none(), "{name}: the checks below use the seed leg");
        let o = run(&["simulate", "--scenario", name, "--json", "--out", out.to_str().unwrap()]);
        assert!(o.status.success(), "{name}: {}", stderr(&o));
        let s: Value = serde_json::from_slice(&o.stdout).unwrap();
        let num = |v: &toml::Value| v.as_float().or_else(|| v.as_integer().map(|i| i as f64)).unwrap();
        let (duration, dt) = (num(&file["duration"]), num(&file["dt"]));
        let (header, rows) = read_csv(&out.join("samples.csv"));
        assert_eq!(
            rows.len(),
            (duration / dt).round() as usize + 1,
            "{name}: one row per step"
        );
        let t = column(&header, &rows, "t [s]");
        assert!(
            (t[t.len() - 1] - duration).abs() < START_RAD_TOL,
            "{name}: ends at {duration} s"
        );
        let q0_deg: Vec<f64> = file["start"]["q"].as_array().unwrap().iter().map(num).collect();
        let q0 = [0, 1, 2].map(|i| q0_deg[i].to_radians());
        let q_first = triple(&header, &rows[0], ["q1 [rad]", "q2 [rad]", "q3 [rad]"]);
        let foot_first = triple(&header, &rows[0], ["foot_x [mm]", "foot_y [mm]", "foot_z [mm]"]);
        let foot_hand = seed_foot_by_hand(q0);
        for i in 0..3 {
            assert!(
                (q_first[i] - q0[i]).abs() < START_RAD_TOL,
                "{name}: q{} = {}, file {}°",
                i + 1,
                q_first[i],
                q0_deg[i]
            );
            assert!(
                (foot_first[i] - foot_hand[i]).abs() < START_MM_TOL,
                "{name}: start foot {foot_first:?}, by hand {foot_hand:?}"
            );
        }
        let threshold = num(&file["singularity"]["det_threshold"]);
        assert!(
            column(&header, &rows, "det_threshold [mm^3]")
                .iter()
                .all(|&v| v == threshold),
            "{name}"
        );
        assert_eq!(s["threshold"]["det_j"].as_f64(), Some(threshold), "{name}");
        assert_eq!(s["integrator"].as_str(), file["integrator"].as_str(), "{name}");
        assert_eq!(s["scenario"].as_str(), Some(name.as_str()));
        assert_eq!(s["samples_recorded"].as_u64(), Some(rows.len() as u64), "{name}");
    }
    std::fs::remove_dir_all(&d).ok();
}

/// A scenario file: `a150-damped` with `edit` applied, written to `dir/name.toml`.
fn a150_damped_with(dir: &Path, name: &str, edit: impl Fn(&str) -> String) -> PathBuf {
    let text = std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/a150-damped.toml"))
        .unwrap();
    let file = dir.join(format!("{name}.toml"));
    std::fs::write(&file, edit(&text)).unwrap();
    file
}

/// `controller.type = "damped_least_squares"` and `singularity.sigma_min_threshold` from a
/// scenario file: every row's q̇ is the damped least-squares solution
/// Jᵀ(JJᵀ + λ²I)⁻¹(ẋ_d + K(x_d − x)) with J by hand from the row's q; λ is the file's 5 mm/rad
/// outside the band and √(λ₀² + λ_max²(1 − r²)) inside it, with
/// r = min(|det J| / det_threshold, σ_min / sigma_min_threshold); a row is near-singular
/// exactly when r < 1, and some rows are near by σ_min alone.
#[test]
fn damped_least_squares_and_the_sigma_min_threshold_follow_their_laws() {
    const BASE_DAMPING: f64 = 5.0; // mm/rad, λ₀
    const LAMBDA_MAX: f64 = 20.0; // mm/rad, a150-damped.toml's max_damping
    const GAIN: f64 = 10.0; // 1/s, a150-damped.toml's K
    const DET_THRESHOLD: f64 = 1e5; // mm³
    const SIGMA_THRESHOLD: f64 = 8.0; // mm/rad
    let d = tmp("dls");
    let file = a150_damped_with(&d, "dls", |t| {
        t.replace(
            "type = \"closed_loop\"      # q̇ = J⁻¹(ẋ_d + K(x_d − x))",
            &format!("type = \"damped_least_squares\"\ndamping = {BASE_DAMPING}"),
        )
        .replace(
            "det_threshold = 1e5 ",
            &format!("sigma_min_threshold = {SIGMA_THRESHOLD}\ndet_threshold = 1e5 "),
        )
    });
    let out = d.join("out");
    let o = run(&[
        "simulate",
        file.to_str().unwrap(),
        "--json",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let (header, rows) = read_csv(&out.join("samples.csv"));
    let (mut near_rows, mut sigma_only) = (0, 0);
    for (k, r) in rows.iter().enumerate() {
        let q = triple(&header, r, ["q1 [rad]", "q2 [rad]", "q3 [rad]"]);
        let qd = triple(&header, r, ["qd1 [rad/s]", "qd2 [rad/s]", "qd3 [rad/s]"]);
        let foot = triple(&header, r, ["foot_x [mm]", "foot_y [mm]", "foot_z [mm]"]);
        let cmd = triple(&header, r, ["cmd_x [mm]", "cmd_y [mm]", "cmd_z [mm]"]);
        let cmd_v = triple(&header, r, ["cmd_vx [mm/s]", "cmd_vy [mm/s]", "cmd_vz [mm/s]"]);
        let (det, sigma) = (r[col(&header, "det_j [mm^3]")], r[col(&header, "sigma_min [mm/rad]")]);
        let lambda = r[col(&header, "damping [mm/rad]")];
        // the closeness ratio and the damping law
        let ratio = |v: f64, threshold: f64| if v < threshold { v / threshold } else { 1.0 };
        let rr = ratio(det.abs(), DET_THRESHOLD).min(ratio(sigma, SIGMA_THRESHOLD));
        let near = rr < 1.0;
        assert_eq!(r[col(&header, "near_singular")] == 1.0, near, "row {k}: r = {rr}");
        near_rows += near as usize;
        sigma_only += (near && det.abs() >= DET_THRESHOLD) as usize;
        let lambda_law = if near {
            (BASE_DAMPING * BASE_DAMPING + LAMBDA_MAX * LAMBDA_MAX * (1.0 - rr * rr)).sqrt()
        } else {
            BASE_DAMPING
        };
        assert!(
            (lambda - lambda_law).abs() <= CSV_REL_TOL * LAMBDA_MAX,
            "row {k}: λ = {lambda}, law {lambda_law}"
        );
        // q̇ = Jᵀ(JJᵀ + λ²I)⁻¹ v, solved here with nalgebra from J by hand
        let j = nalgebra::Matrix3::from_fn(|i, c| seed_jacobian_by_hand(q)[i][c]);
        let v = nalgebra::Vector3::from_fn(|i, _| cmd_v[i] + GAIN * (cmd[i] - foot[i]));
        let a = j * j.transpose() + nalgebra::Matrix3::identity() * (lambda * lambda);
        let expected = j.transpose() * a.lu().solve(&v).unwrap();
        let scale = 1.0 + expected.amax();
        for i in 0..3 {
            assert!(
                (qd[i] - expected[i]).abs() <= CSV_REL_TOL * scale,
                "row {k}: q̇ = {qd:?}, DLS {expected}"
            );
        }
    }
    assert!(
        near_rows > 0 && sigma_only > 0,
        "near rows {near_rows}, by σ_min alone {sigma_only}"
    );
    std::fs::remove_dir_all(&d).ok();
}

#[test]
fn plot_redraws_the_figures_from_the_csv() {
    let d = tmp("plot");
    let out = d.join("out");
    assert!(
        run(&["simulate", "--scenario", "seed-a150", "--out", out.to_str().unwrap()])
            .status
            .success()
    );
    let plots = d.join("plots");
    let o = run(&[
        "plot",
        out.join("samples.csv").to_str().unwrap(),
        "--out",
        plots.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    check_figures(&plots);
    // A CSV without the columns is bad input.
    std::fs::write(d.join("bad.csv"), "a,b\n1,2\n").unwrap();
    let bad_out = d.join("bad-plots");
    let o = run(&[
        "plot",
        d.join("bad.csv").to_str().unwrap(),
        "--out",
        bad_out.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("no column 'foot_x'"), "{}", stderr(&o));
    assert!(!bad_out.exists());
    std::fs::remove_dir_all(&d).ok();
}

#[test]
fn a_leg_file_relative_to_the_scenario_is_used_and_copied() {
    let d = tmp("leg");
    let leg =
        std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("../../models/seed-leg.toml")).unwrap();
    // A longer tibia (160 mm): the start foot height changes by −20 mm.
    std::fs::write(d.join("long-leg.toml"), leg.replace("d = 140.0", "d = 160.0")).unwrap();
    let text = SEED_A70.replace("# leg = \"../models/seed-leg.toml\"", "leg = \"long-leg.toml\"");
    std::fs::write(d.join("s.toml"), text).unwrap();
    let out = d.join("out");
    let o = run(&[
        "simulate",
        d.join("s.toml").to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(std::fs::read_to_string(out.join("leg.toml"))
        .unwrap()
        .contains("d = 160.0"));
    let (header, rows) = read_csv(&out.join("samples.csv"));
    let z0 = 20.0 + 90.0 * 20f64.to_radians().sin() - 160.0;
    assert!((rows[0][col(&header, "foot_z [mm]")] - z0).abs() < START_MM_TOL);
    std::fs::remove_dir_all(&d).ok();
}

#[test]
fn decimation_records_every_nth_step() {
    let d = tmp("decimation");
    let out = d.join("out");
    let o = run(&["simulate", "--decimation", "10", "--out", out.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    let (_, rows) = read_csv(&out.join("samples.csv"));
    assert_eq!(rows.len(), 401);
    std::fs::remove_dir_all(&d).ok();
}

/// A bad scenario: exit code 2, a message with every `needles`, and no output directory;
/// a previous output directory is left as it was.
fn assert_bad(name: &str, scenario_text: Option<&str>, extra: &[&str], needles: &[&str]) {
    let d = tmp(&format!("bad-{name}"));
    let out = d.join("out");
    let file = d.join(format!("{name}.toml"));
    let mut args: Vec<String> = vec!["simulate".into()];
    if let Some(text) = scenario_text {
        std::fs::write(&file, text).unwrap();
        args.push(file.to_str().unwrap().into());
    }
    args.extend(extra.iter().map(|s| s.to_string()));
    args.extend(["--out".into(), out.to_str().unwrap().into()]);
    let o = Command::new(BIN).args(&args).output().unwrap();
    assert_eq!(o.status.code(), Some(2), "{name}: {}", stderr(&o));
    let msg = stderr(&o);
    for n in needles {
        assert!(msg.contains(n), "{name}: message lacks '{n}': {msg}");
    }
    if scenario_text.is_some() {
        assert!(
            msg.contains(&format!("{name}.toml")),
            "{name}: message names the file: {msg}"
        );
    }
    assert!(!out.exists(), "{name}: output written");
    // With --json the error is a JSON object on stdout.
    args.push("--json".into());
    let o = Command::new(BIN).args(&args).output().unwrap();
    let v: Value = serde_json::from_slice(&o.stdout).unwrap_or_else(|_| panic!("{name}: no JSON error"));
    assert_eq!(v["error"]["kind"], "bad_input");
    // A previous output directory survives a failed run.
    std::fs::create_dir_all(&out).unwrap();
    std::fs::write(out.join("marker"), "previous").unwrap();
    let o = Command::new(BIN).args(&args).output().unwrap();
    assert_eq!(o.status.code(), Some(2));
    assert_eq!(std::fs::read_to_string(out.join("marker")).unwrap(), "previous");
    std::fs::remove_dir_all(&d).ok();
}

#[test]
fn bad_scenario_files_are_refused_with_the_field_and_value() {
    let s = SEED_A70;
    assert_bad(
        "unknown-key",
        Some(&format!("colour = \"red\"\n{s}")),
        &[],
        &["unknown field", "colour"],
    );
    assert_bad(
        "unknown-profile-key",
        Some(&s.replace("phase = 0.0 }", "phase = 0.0, offset = 1.0 }")),
        &[],
        &["offset"],
    );
    assert_bad(
        "dt-zero",
        Some(&s.replace("dt = 0.001", "dt = 0.0")),
        &[],
        &["dt = 0 s must be > 0"],
    );
    assert_bad(
        "dt-negative",
        Some(&s.replace("dt = 0.001", "dt = -0.001")),
        &[],
        &["dt = -0.001 s must be > 0"],
    );
    assert_bad(
        "dt-missing",
        Some(&s.replace("dt = 0.001", "")),
        &[],
        &["missing field", "dt"],
    );
    assert_bad(
        "duration-nan",
        Some(&s.replace("duration = 4.0", "duration = nan")),
        &[],
        &["duration = NaN s is not a finite number"],
    );
    assert_bad(
        "amplitude-inf",
        Some(&s.replace("amplitude = 70.0", "amplitude = inf")),
        &[],
        &["command.x.amplitude = inf mm/s is not a finite number"],
    );
    assert_bad(
        "start-count",
        Some(&s.replace("q = [30.0, 20.0, -110.0]", "q = [30.0, 20.0]")),
        &[],
        &["start.q has 2 values"],
    );
    assert_bad(
        "threshold-negative",
        Some(&s.replace("det_threshold = 1e5", "det_threshold = -1.0")),
        &[],
        &["singularity.det_threshold = -1 mm^3 must be >= 0"],
    );
    assert_bad(
        "unknown-policy",
        Some(&s.replace("policy = \"none\"", "policy = \"panic\"")),
        &[],
        &["unknown variant", "panic"],
    );
    assert_bad(
        "gain-on-open-loop",
        Some(&s.replace("type = \"open_loop\"", "type = \"open_loop\"\ngain = 3.0")),
        &[],
        &["controller.gain"],
    );
    assert_bad(
        "missing-leg",
        Some(&s.replace("# leg = \"../models/seed-leg.toml\"", "leg = \"no-such-leg.toml\"")),
        &[],
        &["no-such-leg.toml", "cannot read leg file"],
    );
    assert_bad(
        "too-many-steps",
        Some(&s.replace("duration = 4.0", "duration = 1e12")),
        &[],
        &["steps is more than"],
    );
    assert_bad(
        "unknown-name",
        None,
        &["--scenario", "seed-a71"],
        &["seed-a71", "seed-a70, seed-a150"],
    );
    assert_bad("decimation-zero", None, &["--decimation", "0"], &["--decimation 0"]);
}

/// Without `--out` each scenario writes `out/NAME`: a second scenario run in the same
/// folder leaves the first one's results in place (no documented sequence of commands
/// replaces another's output).
#[test]
fn default_output_folder_is_per_scenario() {
    let d = tmp("default-out");
    let sim = |extra: &[&str]| {
        let o = Command::new(BIN)
            .arg("simulate")
            .args(extra)
            .current_dir(&d)
            .output()
            .expect("run hexabot");
        assert!(o.status.success(), "{}", stderr(&o));
        String::from_utf8_lossy(&o.stdout).into_owned()
    };
    let first = sim(&[]);
    assert!(first.contains("out/seed-a70"), "{first}");
    let before = std::fs::read(d.join("out/seed-a70/samples.csv")).unwrap();
    sim(&["--scenario", "a150-scale", "--decimation", "100"]);
    assert_eq!(std::fs::read(d.join("out/seed-a70/samples.csv")).unwrap(), before);
    assert_eq!(summary(&d.join("out/a150-scale"))["scenario"], "a150-scale");
    // A scenario file whose name is not a plain file name goes under its file stem.
    std::fs::write(
        d.join("my-run.toml"),
        SEED_A70.replace("name = \"seed-a70\"", "name = \"a/b\""),
    )
    .unwrap();
    sim(&["my-run.toml", "--decimation", "100"]);
    assert!(d.join("out/my-run/samples.csv").exists());
}
