//! `hexabot ik` as a user runs it: the JSON contract checked against forward kinematics
//! written out by hand from the report's formulas (section 4: P_x, P_y, P_z) with the
//! default leg's lengths, the reach shell computed by hand, and every bad-input path
//! (exit code 2, a message naming the value, no output file).

use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// FK of a returned solution against the target, mm: the library's round trip is
/// ~1e-13 mm; JSON prints shortest round-trip decimals, so 1e-9 mm is generous.
const ROUND_TRIP_TOL_MM: f64 = 1e-9;
/// Numeric methods stop below 1e-6 mm (their default tolerance).
const NUMERIC_TOL_MM: f64 = 1e-6;
/// An angle given in degrees and printed in rad: one to_radians and the shortest
/// round-trip print, a few ulp of ~1 rad.
const RAD_TOL: f64 = 1e-12;

// the embedded default leg (models/seed-leg.toml), mm
const R0: f64 = 20.0;
const L1: f64 = 50.0;
const L2: f64 = 90.0;
const L3: f64 = 140.0;

fn hexabot(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_hexabot"))
        .args(args)
        .output()
        .expect("run hexabot")
}

fn json_of(out: &Output) -> Value {
    serde_json::from_slice(&out.stdout)
        .unwrap_or_else(|e| panic!("stdout is not JSON ({e}): {}", String::from_utf8_lossy(&out.stdout)))
}

fn stderr(out: &Output) -> String {
    String::from_utf8_lossy(&out.stderr).to_string()
}

/// The report's P_x, P_y, P_z.
fn foot_mm(q: &[f64]) -> [f64; 3] {
    let (q1, q2, q3) = (q[0], q[1], q[2]);
    let rho = L1 + L2 * q2.cos() + L3 * (q2 + q3).cos();
    [
        q1.cos() * rho,
        q1.sin() * rho,
        R0 + L2 * q2.sin() + L3 * (q2 + q3).sin(),
    ]
}

fn dist(a: [f64; 3], b: [f64; 3]) -> f64 {
    ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt()
}

fn tmp(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("hexabot-ik-test-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn q_of(sol: &Value) -> Vec<f64> {
    sol["q"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_f64().unwrap())
        .collect()
}

#[test]
fn analytic_json_lists_every_branch_and_each_reaches_the_target() {
    let out = hexabot(&["ik", "--target", "-100,50,-80", "--json"]);
    assert!(out.status.success(), "{}", stderr(&out));
    let v = json_of(&out);
    assert_eq!(v["method"], "analytic");
    assert_eq!(v["length_unit"], "mm");
    let sols = v["solutions"].as_array().unwrap();
    // by hand: front distance from the femur joint hypot(hypot(-100, 50) - 50, -100) = 118.0 mm,
    // back hypot(111.8 + 50, -100) = 190.1 mm: both inside [50, 230], so four branches
    assert_eq!(sols.len(), 4);
    let names: Vec<&str> = sols.iter().map(|s| s["branch"].as_str().unwrap()).collect();
    assert_eq!(
        names,
        ["front_knee_up", "front_knee_down", "back_knee_up", "back_knee_down"]
    );
    for s in sols {
        let q = q_of(s);
        assert_eq!(q.len(), 3);
        assert!(dist(foot_mm(&q), [-100.0, 50.0, -80.0]) < ROUND_TRIP_TOL_MM, "{s}");
        assert!(s["residual"].as_f64().unwrap() < ROUND_TRIP_TOL_MM);
        assert_eq!(s["within_limits"], true);
        assert_eq!(s["iterations"], 0);
    }
}

#[test]
fn numeric_methods_return_one_solution_that_reaches_the_target() {
    for method in ["lm", "newton", "gradient"] {
        let out = hexabot(&["ik", "--target", "150,50,-80", "--method", method, "--json"]);
        assert!(out.status.success(), "{method}: {}", stderr(&out));
        let v = json_of(&out);
        assert_eq!(v["method"], method);
        let sols = v["solutions"].as_array().unwrap();
        assert_eq!(sols.len(), 1);
        let q = q_of(&sols[0]);
        assert!(dist(foot_mm(&q), [150.0, 50.0, -80.0]) < NUMERIC_TOL_MM, "{method}");
        assert!(sols[0]["iterations"].as_u64().unwrap() > 0);
        assert!(sols[0]["branch"].is_string());
    }
}

#[test]
fn seed_in_degrees_and_on_axis_q1() {
    let out = hexabot(&["ik", "--target", "0,0,-120", "--seed", "45,0,0", "--deg", "--json"]);
    assert!(out.status.success(), "{}", stderr(&out));
    let v = json_of(&out);
    assert_eq!(v["q1_free"], true);
    let first = q_of(&v["solutions"][0]);
    assert!((first[0] - 45f64.to_radians()).abs() < RAD_TOL);
    for s in v["solutions"].as_array().unwrap() {
        assert!(dist(foot_mm(&q_of(s)), [0.0, 0.0, -120.0]) < ROUND_TRIP_TOL_MM);
    }
}

/// On the coxa axis q1 is free: without --seed the command uses the standing pose's
/// q1 = 30° (the default seed, `ik --help`), and says so; the solutions carry it.
#[test]
fn on_axis_q1_defaults_to_the_standing_pose_and_says_so() {
    let out = hexabot(&["ik", "--target", "0,0,-120", "--json"]);
    assert!(out.status.success(), "{}", stderr(&out));
    let v = json_of(&out);
    assert_eq!(v["q1_free"], true);
    for s in v["solutions"].as_array().unwrap() {
        let q1 = q_of(s)[0];
        // front branches at q1, back branches at q1 − π
        let off = (q1 - 30f64.to_radians()).rem_euclid(std::f64::consts::PI);
        assert!(off.min(std::f64::consts::PI - off) < 1e-12, "q1 = {q1}");
    }
    let out = hexabot(&["ik", "--target", "0,0,-120"]);
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        text.contains("q1 = 30 deg (the standing pose's, the default of --seed)"),
        "{text}"
    );
    let out = hexabot(&["ik", "--target", "0,0,-120", "--seed", "0.5,0,0"]);
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(text.contains("q1 = 0.5 rad (from --seed)"), "{text}");
    let help = String::from_utf8_lossy(&hexabot(&["ik", "--help"]).stdout).into_owned();
    assert!(help.contains("so 30 deg by default"), "{help}");
    assert!(help.contains("tolerance in the leg file's length unit"), "{help}");
}

#[test]
fn unreachable_target_is_exit_2_with_the_numbers() {
    let out = hexabot(&["ik", "--target", "400,0,0"]);
    assert_eq!(out.status.code(), Some(2));
    let msg = stderr(&out);
    assert!(
        msg.contains("out of reach") && msg.contains("230") && msg.contains("mm"),
        "{msg}"
    );
    let out = hexabot(&["ik", "--target", "400,0,0", "--json"]);
    assert_eq!(out.status.code(), Some(2));
    let e = &json_of(&out)["error"];
    assert_eq!(e["kind"], "unreachable");
    let by_hand = ((400.0 - L1).powi(2) + (0.0 - R0).powi(2)).sqrt();
    assert!((e["distance"].as_f64().unwrap() - by_hand).abs() < ROUND_TRIP_TOL_MM);
    assert!((e["min_reach"].as_f64().unwrap() - (L3 - L2)).abs() < ROUND_TRIP_TOL_MM);
    assert!((e["max_reach"].as_f64().unwrap() - (L2 + L3)).abs() < ROUND_TRIP_TOL_MM);
    assert_eq!(e["length_unit"], "mm");
}

#[test]
fn just_inside_and_just_outside_the_shell() {
    // straight out at femur height: the front branch's distance is x − L1
    let inside = format!("{},0,{R0}", L1 + L2 + L3 - 1e-6);
    let outside = format!("{},0,{R0}", L1 + L2 + L3 + 1e-6);
    assert!(hexabot(&["ik", "--target", &inside]).status.success());
    assert_eq!(hexabot(&["ik", "--target", &outside]).status.code(), Some(2));
}

#[test]
fn not_converged_is_exit_2_with_residual_and_iterations() {
    let out = hexabot(&["ik", "--target", "400,0,0", "--method", "lm", "--json"]);
    assert_eq!(out.status.code(), Some(2));
    let e = &json_of(&out)["error"];
    assert_eq!(e["kind"], "not_converged");
    // the best a 230 mm femur-to-foot reach can do, by hand
    let best = ((400.0 - L1).powi(2) + R0.powi(2)).sqrt() - (L2 + L3);
    assert!(e["residual"].as_f64().unwrap() >= best - 1e-6);
    assert!(e["iterations"].as_u64().unwrap() > 0);
    let out = hexabot(&[
        "ik",
        "--target",
        "150,50,-80",
        "--method",
        "gradient",
        "--max-iterations",
        "10",
    ]);
    assert_eq!(out.status.code(), Some(2));
    assert!(stderr(&out).contains("after 10 iterations"), "{}", stderr(&out));
}

#[test]
fn bad_flags_are_exit_2_naming_the_value() {
    let cases: [(&[&str], &str); 7] = [
        (&["ik", "--target", "1,2"], "expected 3 values"),
        (&["ik", "--target", "1,abc,3"], "('abc') is not a number"),
        (&["ik", "--target", "1,inf,3"], "not a finite number"),
        (
            &["ik", "--target", "100,0,0", "--seed", "1,2"],
            "--seed: expected 3 joint values",
        ),
        (
            &["ik", "--target", "100,0,0", "--method", "lm", "--tolerance", "-1"],
            "--tolerance",
        ),
        (&["ik", "--target", "100,0,0", "--tolerance", "0.1"], "numeric methods"),
        (&["ik", "--input", "/nonexistent/targets.csv"], "cannot read targets"),
    ];
    for (args, needle) in cases {
        let out = hexabot(args);
        assert_eq!(out.status.code(), Some(2), "{args:?}");
        assert!(stderr(&out).contains(needle), "{args:?}: {}", stderr(&out));
    }
    let out = hexabot(&["ik", "--target", "1,2", "--json"]);
    assert_eq!(json_of(&out)["error"]["kind"], "bad_input");
}

#[test]
fn analytic_on_a_chain_without_closed_form_is_refused_and_lm_solves_it() {
    let dir = tmp("four");
    let leg = dir.join("four.toml");
    std::fs::write(
        &leg,
        r#"name = "four-joint"
length_unit = "mm"
angle_unit = "deg"
[[frame]]
name = "coxa"
joint = "revolute"
d = 0.0
alpha = 0.0
r = 20.0
theta = 0.0
[[frame]]
name = "femur"
joint = "revolute"
d = 50.0
alpha = 90.0
r = 0.0
theta = 0.0
[[frame]]
name = "tibia"
joint = "revolute"
d = 90.0
alpha = 0.0
r = 0.0
theta = 0.0
[[frame]]
name = "toe"
joint = "revolute"
d = 100.0
alpha = 0.0
r = 0.0
theta = 0.0
[[frame]]
name = "foot"
joint = "fixed"
d = 40.0
alpha = 0.0
r = 0.0
theta = 0.0
"#,
    )
    .unwrap();
    let leg = leg.to_str().unwrap();
    let out = hexabot(&[
        "ik",
        "--leg",
        leg,
        "--target",
        "150,50,-80",
        "--method",
        "analytic",
        "--json",
    ]);
    assert_eq!(out.status.code(), Some(2));
    assert_eq!(json_of(&out)["error"]["kind"], "no_closed_form");
    // default method for such a leg: lm, seed zeros
    let out = hexabot(&["ik", "--leg", leg, "--target", "150,50,-80", "--json"]);
    assert!(out.status.success(), "{}", stderr(&out));
    let v = json_of(&out);
    assert_eq!(v["method"], "lm");
    let q = q_of(&v["solutions"][0]);
    assert_eq!(q.len(), 4);
    // FK of the 4-joint planar chain, by hand
    let (a2, a23, a234) = (q[1], q[1] + q[2], q[1] + q[2] + q[3]);
    let rho = 50.0 + 90.0 * a2.cos() + 100.0 * a23.cos() + 40.0 * a234.cos();
    let z = 20.0 + 90.0 * a2.sin() + 100.0 * a23.sin() + 40.0 * a234.sin();
    assert!(dist([q[0].cos() * rho, q[0].sin() * rho, z], [150.0, 50.0, -80.0]) < NUMERIC_TOL_MM);
    assert!(v["solutions"][0]["branch"].is_null());
}

#[test]
fn a_leg_in_metres_takes_targets_in_metres() {
    let dir = tmp("metres");
    let leg = dir.join("m.toml");
    let text = std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("../../models/seed-leg.toml"))
        .unwrap()
        .replace("length_unit = \"mm\"", "length_unit = \"m\"")
        .replace("r = 20.0", "r = 0.02")
        .replace("d = 50.0", "d = 0.05")
        .replace("d = 90.0", "d = 0.09")
        .replace("d = 140.0", "d = 0.14");
    std::fs::write(&leg, text).unwrap();
    let out = hexabot(&[
        "ik",
        "--leg",
        leg.to_str().unwrap(),
        "--target",
        "0.15,0.05,-0.08",
        "--json",
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    let v = json_of(&out);
    assert_eq!(v["length_unit"], "m");
    for s in v["solutions"].as_array().unwrap() {
        let p = foot_mm(&q_of(s));
        assert!(dist(p, [150.0, 50.0, -80.0]) < ROUND_TRIP_TOL_MM);
    }
}

#[test]
fn batch_csv_reports_each_row_and_keeps_going() {
    let dir = tmp("batch");
    let input = dir.join("targets.csv");
    std::fs::write(
        &input,
        "x [mm],y [mm],z [mm]\n150,50,-80\n400,0,0\n# a comment\n0,0,-120\n",
    )
    .unwrap();
    let out_csv = dir.join("out.csv");
    let out = hexabot(&[
        "ik",
        "--input",
        input.to_str().unwrap(),
        "--out",
        out_csv.to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    let text = std::fs::read_to_string(&out_csv).unwrap();
    let mut reader = csv::Reader::from_reader(text.as_bytes());
    let header: Vec<String> = reader.headers().unwrap().iter().map(String::from).collect();
    assert_eq!(
        header,
        [
            "target",
            "x [mm]",
            "y [mm]",
            "z [mm]",
            "status",
            "branch",
            "q1 [rad]",
            "q2 [rad]",
            "q3 [rad]",
            "residual [mm]",
            "within_limits",
            "iterations",
            "message"
        ]
    );
    let rows: Vec<csv::StringRecord> = reader.records().map(|r| r.unwrap()).collect();
    // target 1: two front branches; target 2: unreachable; target 3: four (on the axis)
    let status: Vec<(&str, &str)> = rows.iter().map(|r| (&r[0], &r[4])).collect();
    assert_eq!(status.iter().filter(|(t, _)| *t == "1").count(), 2);
    assert_eq!(
        status.iter().filter(|(t, s)| *t == "2" && *s == "unreachable").count(),
        1
    );
    assert_eq!(status.iter().filter(|(t, s)| *t == "3" && *s == "ok").count(), 4);
    for r in rows.iter().filter(|r| &r[4] == "ok") {
        let q: Vec<f64> = (6..9).map(|i| r[i].parse().unwrap()).collect();
        let t: Vec<f64> = (1..4).map(|i| r[i].parse().unwrap()).collect();
        assert!(dist(foot_mm(&q), [t[0], t[1], t[2]]) < ROUND_TRIP_TOL_MM);
    }
    let unreachable = rows.iter().find(|r| &r[4] == "unreachable").unwrap();
    assert!(unreachable[12].contains("out of reach"));
    // numeric batch to stdout, with the JSON summary refused without --out
    let out = hexabot(&["ik", "--input", input.to_str().unwrap(), "--method", "lm"]);
    assert!(out.status.success());
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        text.lines().any(|l| l.starts_with("2,") && l.contains("not_converged")),
        "{text}"
    );
    let out = hexabot(&["ik", "--input", input.to_str().unwrap(), "--json"]);
    assert_eq!(out.status.code(), Some(2));
}

#[test]
fn malformed_batch_csv_names_the_line_and_writes_nothing() {
    let dir = tmp("malformed");
    let cases = [
        ("a,b,c\n1,2,3\n", "line 1, column 1"),
        ("x,y,z\n1,2,3\n4,5\n", "line 3"),
        ("x,y,z\n1,2,3\n4,five,6\n", "line 3, column y"),
        ("x [in],y,z\n1,2,3\n", "unit 'in'"),
        ("x,y,z\n", "no targets"),
    ];
    for (i, (text, needle)) in cases.iter().enumerate() {
        let input = dir.join(format!("bad{i}.csv"));
        std::fs::write(&input, text).unwrap();
        let out_csv = dir.join(format!("out{i}.csv"));
        let out = hexabot(&[
            "ik",
            "--input",
            input.to_str().unwrap(),
            "--out",
            out_csv.to_str().unwrap(),
        ]);
        assert_eq!(out.status.code(), Some(2), "{text}");
        assert!(stderr(&out).contains(needle), "{text}: {}", stderr(&out));
        assert!(!out_csv.exists(), "no output file on error");
    }
    let leftovers: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .filter_map(|e| e.ok())
        .filter(|e| e.file_name().to_string_lossy().contains(".tmp"))
        .collect();
    assert!(leftovers.is_empty());
}

#[test]
fn a_bad_target_value_names_the_flag_and_asks_for_a_point_not_joint_values() {
    // The message names --target, the value, and what --target takes: a Cartesian point
    // in the leg file's unit; not the joint-list example of --q.
    let long_leg = concat!(env!("CARGO_MANIFEST_DIR"), "/../../models/long-leg.toml");
    for (args, unit) in [
        (&["ik", "--target", "120,abc,-80"][..], "mm"),
        (&["ik", "--leg", long_leg, "--target", "0.1,abc,-0.1"][..], "m"),
    ] {
        let out = hexabot(args);
        assert_eq!(out.status.code(), Some(2), "{args:?}");
        let msg = stderr(&out);
        for needle in [
            "--target",
            "value 2",
            "('abc') is not a number",
            &format!("target point X,Y,Z in {unit} "),
        ] {
            assert!(msg.contains(needle), "{args:?}: lacks {needle:?}: {msg}");
        }
        assert!(
            !msg.contains("30,20,-110") && !msg.contains("per joint"),
            "{args:?}: {msg}"
        );
    }
    let out = hexabot(&["ik", "--target", "1,inf,3", "--json"]);
    let e = json_of(&out);
    assert_eq!(e["error"]["kind"], "bad_input");
    let msg = e["error"]["message"].as_str().unwrap();
    assert!(
        msg.contains("--target") && msg.contains("not a finite number") && msg.contains("target point"),
        "{msg}"
    );
    // A joint list still says it wants one value per joint.
    let out = hexabot(&["ik", "--target", "100,0,0", "--seed", "1,x,3"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(
        stderr(&out).contains("--seed: value 2 ('x') is not a number; expected one value per joint"),
        "{}",
        stderr(&out)
    );
}
