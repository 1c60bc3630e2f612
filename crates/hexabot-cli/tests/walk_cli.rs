//! `hexabot walk`, `hexabot robot show` and `hexabot robot pose`, run as a user would:
//! files written with their columns and units, the stability margin recomputed from the
//! CSV by an independent (brute-force) support polygon, the JSON contracts, and every
//! bad-input path (exit code 2, a message naming the file/field/value, no output).

use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// The CSV holds lengths to 1e-6 mm; margins recomputed from it agree to rounding.
const CSV_MARGIN_TOL_MM: f64 = 1e-4;
/// A length as printed in the CSV (to 1e-6 mm): within half a unit of the last digit.
const CSV_PRINT_TOL_MM: f64 = 5e-7;
/// Times in the CSV: k·tick printed to 1e-9 s or better.
const TIME_TOL_S: f64 = 1e-9;
/// The summary's body displacement and path length (JSON, full precision) against the
/// closed-form integral: the library's own bound (tests/walk.rs POSE_TOL, 1e-9 m) in mm.
const JSON_PATH_TOL_MM: f64 = 1e-6;
/// The heading: a sum of ω·Δt over the ticks, ~4000 additions of ~1e-4 rad.
const HEADING_TOL_RAD: f64 = 1e-12;
/// A cross product (mm²) of support-polygon corners treated as zero in the naive hull:
/// only a corner repeated or exactly on an edge; stance feet are never nearly collinear.
const COLLINEAR_TOL_MM2: f64 = 1e-9;

fn hexabot(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_hexabot")).args(args).output().unwrap()
}

fn tmp(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("hexabot-walk-cli-{}-{name}", std::process::id()));
    std::fs::remove_dir_all(&dir).ok();
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn read_csv(path: &Path) -> (Vec<String>, Vec<Vec<f64>>) {
    let mut r = csv::Reader::from_path(path).unwrap();
    let headers = r.headers().unwrap().iter().map(String::from).collect();
    let rows = r
        .records()
        .map(|rec| rec.unwrap().iter().map(|c| c.parse::<f64>().unwrap()).collect())
        .collect();
    (headers, rows)
}

/// Signed distance from c to the convex hull of `pts`, by brute force: a pair (a, b) is
/// a hull edge when no point lies right of a→b; inside iff left of every hull edge.
fn brute_margin(pts: &[(f64, f64)], c: (f64, f64)) -> f64 {
    let cross = |o: (f64, f64), a: (f64, f64), b: (f64, f64)| (a.0 - o.0) * (b.1 - o.1) - (a.1 - o.1) * (b.0 - o.0);
    let dist = |p: (f64, f64), a: (f64, f64), b: (f64, f64)| {
        let (dx, dy) = (b.0 - a.0, b.1 - a.1);
        let t = (((p.0 - a.0) * dx + (p.1 - a.1) * dy) / (dx * dx + dy * dy)).clamp(0.0, 1.0);
        ((p.0 - a.0 - t * dx).powi(2) + (p.1 - a.1 - t * dy).powi(2)).sqrt()
    };
    let mut inside = true;
    let mut d = f64::INFINITY;
    for &a in pts {
        for &b in pts {
            if a == b {
                continue;
            }
            if pts.iter().all(|&k| cross(a, b, k) >= -COLLINEAR_TOL_MM2) {
                inside &= cross(a, b, c) >= 0.0;
                d = d.min(dist(c, a, b));
            }
        }
    }
    if inside {
        d
    } else {
        -d
    }
}

#[test]
fn walk_writes_samples_summary_and_plots_with_units() {
    let dir = tmp("default");
    let out = dir.join("out");
    let o = hexabot(&["walk", "--duration", "4", "--out", out.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    for f in [
        "samples.csv",
        "summary.json",
        "gait_diagram.png",
        "gait_diagram.svg",
        "margin.png",
        "margin.svg",
        "top_view.png",
        "top_view.svg",
        "joint_angles.png",
        "joint_angles.svg",
    ] {
        let bytes = std::fs::read(out.join(f)).unwrap_or_else(|_| panic!("{f} missing"));
        assert!(bytes.len() > 500, "{f} is {} bytes", bytes.len());
        if f.ends_with(".png") {
            assert_eq!(&bytes[1..4], b"PNG", "{f}");
        }
    }
    let (headers, rows) = read_csv(&out.join("samples.csv"));
    for h in [
        "t [s]",
        "body_x [mm]",
        "body_y [mm]",
        "body_z [mm]",
        "body_roll [rad]",
        "body_pitch [rad]",
        "body_yaw [rad]",
        "lf_q1 [rad]",
        "rr_q3 [rad]",
        "lm_qd2 [rad/s]",
        "rf_foot_x [mm]",
        "lr_foot_z [mm]",
        "rm_contact",
        "com_x [mm]",
        "margin [mm]",
    ] {
        assert!(headers.iter().any(|x| x == h), "column {h} missing: {headers:?}");
    }
    // 18 joint angle columns named <leg>_q<j> in LegId order (the replay contract).
    let q_cols: Vec<_> = headers
        .iter()
        .filter(|h| h.ends_with(" [rad]") && h.contains("_q"))
        .collect();
    assert_eq!(q_cols.len(), 18);
    assert_eq!(q_cols[0], "lf_q1 [rad]");
    assert_eq!(q_cols[17], "rr_q3 [rad]");
    assert_eq!(rows.len(), 401); // 4 s at 100 Hz, both ends
    let col = |name: &str| headers.iter().position(|h| h == name).unwrap();
    let (ix, it, im) = (col("body_x [mm]"), col("t [s]"), col("margin [mm]"));
    assert!((rows.last().unwrap()[ix] - 200.0).abs() <= CSV_PRINT_TOL_MM); // 50 mm/s for 4 s
    assert!((rows.last().unwrap()[it] - 4.0).abs() < TIME_TOL_S);
    // The margin column against an independent support polygon of the stance feet.
    let legs = ["lf", "lm", "lr", "rf", "rm", "rr"];
    let (cx, cy) = (col("com_x [mm]"), col("com_y [mm]"));
    for row in &rows {
        let pts: Vec<(f64, f64)> = legs
            .iter()
            .filter(|l| row[col(&format!("{l}_contact"))] == 1.0)
            .map(|l| {
                (
                    row[col(&format!("{l}_foot_x [mm]"))],
                    row[col(&format!("{l}_foot_y [mm]"))],
                )
            })
            .collect();
        assert!(pts.len() >= 3);
        let m = brute_margin(&pts, (row[cx], row[cy]));
        assert!(
            (m - row[im]).abs() < CSV_MARGIN_TOL_MM,
            "t = {}: {m} vs {}",
            row[it],
            row[im]
        );
        assert!(row[im] > 0.0);
    }
    let summary: Value = serde_json::from_slice(&std::fs::read(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["length_unit"], "mm");
    assert_eq!(summary["angle_unit"], "rad");
    assert_eq!(summary["gait"]["name"], "tripod");
    assert_eq!(summary["gait"]["duty_factor"], 0.5);
    assert!((summary["distance_travelled"].as_f64().unwrap() - 200.0).abs() < JSON_PATH_TOL_MM);
    assert!(summary["min_margin"]["value"].as_f64().unwrap() > 0.0);
    assert!(summary["min_margin"]["t"].as_f64().is_some());
    assert_eq!(summary["infeasible"]["samples"], 0);
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn walk_follows_a_scenario_file() {
    let dir = tmp("scenario");
    let scenario = dir.join("turn.toml");
    std::fs::write(
        &scenario,
        r#"
length_unit = "mm"
angle_unit = "deg"
gait = "wave"
swing = "cycloid"
step_height = 25.0
[[segment]]
duration = 2.0
forward = 30.0
[[segment]]
duration = 3.0
forward = 20.0
yaw_rate = 10.0
"#,
    )
    .unwrap();
    let out = dir.join("out");
    let o = hexabot(&[
        "walk",
        "--scenario",
        scenario.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--json",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let s: Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(s["gait"]["name"], "wave");
    assert_eq!(s["gait"]["swing"], "cycloid");
    assert_eq!(s["segments"].as_array().unwrap().len(), 2);
    // By hand: 60 mm straight, then an arc of radius 20/(10° in rad) over 30°.
    let w = 10f64.to_radians();
    let r = 20.0 / w;
    let (x, y) = (60.0 + r * (3.0 * w).sin(), r * (1.0 - (3.0 * w).cos()));
    let d = s["displacement"].as_array().unwrap();
    assert!(
        (d[0].as_f64().unwrap() - x).abs() < JSON_PATH_TOL_MM && (d[1].as_f64().unwrap() - y).abs() < JSON_PATH_TOL_MM
    );
    assert!((s["final_heading"].as_f64().unwrap() - 3.0 * w).abs() < HEADING_TOL_RAD);
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn an_infeasible_walk_is_caught_before_anything_is_written() {
    let dir = tmp("infeasible");
    let out = dir.join("out");
    // A previous result (marked as hexabot's, so replaceable) stays untouched.
    std::fs::create_dir_all(&out).unwrap();
    std::fs::write(out.join(".hexabot-output"), "").unwrap();
    std::fs::write(out.join("marker"), "previous").unwrap();
    let o = hexabot(&[
        "walk",
        "--speed",
        "400",
        "--cycle-time",
        "1",
        "--duration",
        "3",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    let msg = stderr(&o);
    assert!(
        msg.contains("infeasible walk") && msg.contains("t = ") && msg.contains("leg "),
        "{msg}"
    );
    assert!(msg.contains("nothing written"));
    assert_eq!(std::fs::read_to_string(out.join("marker")).unwrap(), "previous");
    assert!(!out.join("samples.csv").exists());
    // --json: the violations with time, leg and kind.
    let o = hexabot(&[
        "walk",
        "--speed",
        "400",
        "--cycle-time",
        "1",
        "--duration",
        "3",
        "--out",
        out.to_str().unwrap(),
        "--json",
    ]);
    assert_eq!(o.status.code(), Some(2));
    let e: Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(e["error"]["kind"], "infeasible");
    let v = &e["error"]["violations"][0];
    assert!(v["t"].as_f64().is_some() && v["leg"].as_str().is_some() && v["kind"].as_str().is_some());
    // With --allow-infeasible the outputs are written and list the violations.
    let o = hexabot(&[
        "walk",
        "--speed",
        "400",
        "--cycle-time",
        "1",
        "--duration",
        "3",
        "--out",
        out.to_str().unwrap(),
        "--allow-infeasible",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let s: Value = serde_json::from_slice(&std::fs::read(out.join("summary.json")).unwrap()).unwrap();
    assert!(s["infeasible"]["samples"].as_u64().unwrap() > 0);
    assert!(!out.join("marker").exists()); // replaced whole
    std::fs::remove_dir_all(&dir).ok();
}

fn assert_bad(args: &[&str], needles: &[&str], out: &Path) {
    let o = hexabot(args);
    assert_eq!(o.status.code(), Some(2), "{args:?}: {}", stderr(&o));
    let msg = stderr(&o);
    for n in needles {
        assert!(msg.contains(n), "{args:?}: message lacks '{n}': {msg}");
    }
    assert!(!out.exists(), "{args:?} wrote {}", out.display());
}

#[test]
fn bad_input_exits_2_naming_file_field_and_value_and_writes_nothing() {
    let dir = tmp("bad");
    let out = dir.join("out");
    let o = out.to_str().unwrap();
    let robot_text =
        std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../../models/hexabot.toml")).unwrap();
    let write = |name: &str, text: &str| {
        let p = dir.join(name);
        std::fs::write(&p, text).unwrap();
        p.to_str().unwrap().to_string()
    };
    // Robot files.
    let unknown = write(
        "unknown.toml",
        &robot_text.replace("mass_kg = 1.5", "mass_kg = 1.5\ncolour = \"red\""),
    );
    assert_bad(&["walk", &unknown, "--out", o], &["unknown.toml", "colour"], &out);
    let nan = write("nan.toml", &robot_text.replace("mass_kg = 1.5", "mass_kg = nan"));
    assert_bad(&["walk", &nan, "--out", o], &["nan.toml", "body.mass_kg", "NaN"], &out);
    let missing = write("missing.toml", &robot_text.replace("body_height = 100.0", ""));
    assert_bad(&["walk", &missing, "--out", o], &["missing.toml", "body_height"], &out);
    let bad_id = write("badid.toml", &robot_text.replace("id = \"rr\"", "id = \"xx\""));
    assert_bad(
        &["walk", &bad_id, "--out", o],
        &["badid.toml", "xx", "lf lm lr rf rm rr"],
        &out,
    );
    let dup = write("dup.toml", &robot_text.replace("id = \"rr\"", "id = \"lf\""));
    assert_bad(&["walk", &dup, "--out", o], &["dup.toml", "lf", "twice"], &out);
    let tall = write(
        "tall.toml",
        &robot_text.replace("body_height = 100.0", "body_height = 400.0"),
    );
    assert_bad(
        &["walk", &tall, "--out", o],
        &["tall.toml", "standing", "out of reach"],
        &out,
    );
    let nofile = write(
        "nofile.toml",
        &robot_text.replacen("model = \"hexabot-leg\"", "file = \"no-such-leg.toml\"", 1),
    );
    assert_bad(
        &["walk", &nofile, "--out", o],
        &["nofile.toml", "no-such-leg.toml"],
        &out,
    );
    let nomodel = write(
        "nomodel.toml",
        &robot_text.replacen("model = \"hexabot-leg\"", "model = \"spider\"", 1),
    );
    assert_bad(
        &["walk", &nomodel, "--out", o],
        &["nomodel.toml", "spider", "hexabot-leg"],
        &out,
    );
    assert_bad(
        &["walk", "/no/such/robot.toml", "--out", o],
        &["/no/such/robot.toml", "cannot read"],
        &out,
    );
    // Scenario files.
    let sc = write(
        "sc-unknown.toml",
        "length_unit = \"mm\"\nangle_unit = \"deg\"\n[[segment]]\nduration = 1.0\nspeed = 3.0\n",
    );
    assert_bad(
        &["walk", "--scenario", &sc, "--out", o],
        &["sc-unknown.toml", "speed"],
        &out,
    );
    let sc = write(
        "sc-zero.toml",
        "length_unit = \"mm\"\nangle_unit = \"deg\"\n[[segment]]\nduration = 0.0\n",
    );
    assert_bad(
        &["walk", "--scenario", &sc, "--out", o],
        &["sc-zero.toml", "segment 1", "duration"],
        &out,
    );
    let sc = write("sc-empty.toml", "length_unit = \"mm\"\nangle_unit = \"deg\"\n");
    assert_bad(
        &["walk", "--scenario", &sc, "--out", o],
        &["sc-empty.toml", "segment"],
        &out,
    );
    let sc = write(
        "sc-inf.toml",
        "length_unit = \"mm\"\nangle_unit = \"deg\"\n[[segment]]\nduration = 1.0\nforward = inf\n",
    );
    assert_bad(
        &["walk", "--scenario", &sc, "--out", o],
        &["sc-inf.toml", "forward", "inf"],
        &out,
    );
    // Flags.
    assert_bad(&["walk", "--speed", "NaN", "--out", o], &["--speed", "NaN"], &out);
    assert_bad(&["walk", "--duration", "-1", "--out", o], &["--duration", "-1"], &out);
    assert_bad(
        &["walk", "--output-rate", "300", "--out", o],
        &["--output-rate", "300"],
        &out,
    );
    assert_bad(
        &[
            "walk",
            "--rate",
            "20",
            "--output-rate",
            "20",
            "--gait",
            "wave",
            "--speed",
            "100",
            "--out",
            o,
        ],
        &["tick", "swing"],
        &out,
    );
    assert_bad(
        &["walk", "--step-height", "0", "--out", o],
        &["--step-height", "0"],
        &out,
    );
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn a_robot_file_can_take_legs_from_leg_files_and_the_embedded_default() {
    let dir = tmp("legfile");
    let models = concat!(env!("CARGO_MANIFEST_DIR"), "/../../models");
    let robot = std::fs::read_to_string(format!("{models}/hexabot.toml")).unwrap();
    std::fs::create_dir_all(dir.join("legs")).unwrap();
    std::fs::copy(format!("{models}/seed-leg.toml"), dir.join("legs/seed.toml")).unwrap();
    // lf from a leg file next to the robot file, lm the embedded seed leg (no limits).
    let text = robot
        .replacen("model = \"hexabot-leg\"", "file = \"legs/seed.toml\"", 1)
        .replacen("model = \"hexabot-leg\"", "model = \"default\"", 1);
    let path = dir.join("robot.toml");
    std::fs::write(&path, text).unwrap();
    let o = hexabot(&["robot", "show", path.to_str().unwrap(), "--json"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: Value = serde_json::from_slice(&o.stdout).unwrap();
    assert!(v["legs"][0]["model_source"]
        .as_str()
        .unwrap()
        .ends_with("legs/seed.toml"));
    assert!(v["legs"][1]["model_source"]
        .as_str()
        .unwrap()
        .contains("embedded default"));
    assert_eq!(v["legs"][1]["limits"][0], Value::Null);
    let out = dir.join("out");
    let o = hexabot(&[
        "walk",
        path.to_str().unwrap(),
        "--duration",
        "2",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn robot_show_and_pose_json_contracts() {
    let o = hexabot(&["robot", "show", "--json"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["length_unit"], "mm");
    assert_eq!(v["angle_unit"], "rad");
    let legs = v["legs"].as_array().unwrap();
    assert_eq!(legs.len(), 6);
    assert_eq!(legs[0]["id"], "lf");
    // Standing feet on the ground (z = 0 mm).
    for l in legs {
        assert!(l["standing_foot_in_world"][2].as_f64().unwrap().abs() < JSON_PATH_TOL_MM);
    }
    assert!(hexabot(&["robot", "show"]).status.success());

    let o = hexabot(&[
        "robot",
        "pose",
        "--translate",
        "5,0,-10",
        "--rpy",
        "0,3,5",
        "--deg",
        "--json",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["angle_unit"], "rad");
    assert_eq!(v["q"]["rm"].as_array().unwrap().len(), 3);

    // Out of reach: every leg named, exit 2, a JSON error with the per-leg kinds.
    let o = hexabot(&["robot", "pose", "--translate", "0,0,200", "--json"]);
    assert_eq!(o.status.code(), Some(2));
    let e: Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(e["error"]["kind"], "unreachable");
    let legs = e["error"]["legs"].as_array().unwrap();
    assert_eq!(legs.len(), 6);
    assert!(legs.iter().all(|l| l["kind"] == "unreachable"));
    let o = hexabot(&["robot", "pose", "--rpy", "1,2"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("--rpy"));
}

#[test]
fn robot_pose_bad_numbers_name_the_flag_and_what_it_takes() {
    for (args, needle) in [
        (
            &["robot", "pose", "--translate", "0,x,0"][..],
            "--translate: value 2 ('x') is not a number; expected the body's translation X,Y,Z in mm",
        ),
        (
            &["robot", "pose", "--rpy", "0,0,y"][..],
            "--rpy: value 3 ('y') is not a number; expected the body's roll,pitch,yaw in rad",
        ),
        (
            &["robot", "pose", "--rpy", "0,0,y", "--deg"][..],
            "roll,pitch,yaw in deg",
        ),
    ] {
        let o = hexabot(args);
        assert_eq!(o.status.code(), Some(2), "{args:?}");
        assert!(stderr(&o).contains(needle), "{args:?}: {}", stderr(&o));
        assert!(!stderr(&o).contains("per joint"), "{args:?}: {}", stderr(&o));
    }
}

/// Body-pose errors speak the robot file's units (mm, deg) with a precision fit for them,
/// and the text output echoes `--deg` input in degrees. Expected numbers by hand: the
/// seed leg's reach [|L2 − L3|, L2 + L3] = [50, 230] mm; the default robot's femur limit
/// 90° (models/hexabot.toml).
#[test]
fn robot_pose_speaks_the_file_units() {
    let o = hexabot(&["robot", "pose", "--rpy", "0,40,0", "--deg"]);
    assert_eq!(o.status.code(), Some(2));
    let e = stderr(&o);
    assert!(e.contains("--rpy 0,40,0 deg"), "{e}");
    assert!(e.contains("outside the reach [50.00 mm, 230.00 mm]"), "{e}");
    assert!(e.contains("beyond its upper limit 90.00 deg"), "{e}");
    // No number with more than two decimals (the library's SI value would have ~17 digits).
    let long_decimals = e
        .split(|c: char| !(c.is_ascii_digit() || c == '.'))
        .filter_map(|tok| tok.split_once('.'))
        .any(|(_, frac)| frac.len() > 2);
    assert!(!long_decimals, "{e}");
    assert!(!e.contains(" m)") && !e.contains("rad"), "{e}");

    let o = hexabot(&["robot", "pose", "--rpy", "0,40,0", "--deg", "--json"]);
    let v: Value = serde_json::from_slice(&o.stdout).unwrap();
    let legs = v["error"]["legs"].as_array().unwrap();
    assert!(legs.iter().any(|l| l["kind"] == "outside_limits"));
    assert!(legs
        .iter()
        .all(|l| l["message"].as_str().unwrap().contains(" mm") || l["kind"] == "outside_limits"));

    let o = hexabot(&["robot", "pose", "--rpy", "0,5,10", "--deg"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(text.contains("roll/pitch/yaw 0, 5, 10 deg"), "{text}");
}

/// The default robot in metres, two of its mounts pitched −10° (x0 10° up).
const METRIC_ROBOT: &str = r#"
name = "metric"
length_unit = "m"
angle_unit = "deg"
[body]
mass_kg = 1.5
com = [0.0, 0.0, 0.0]
outline = [[0.1, -0.05], [0.1, 0.05], [0.0, 0.06], [-0.1, 0.05], [-0.1, -0.05], [0.0, -0.06]]
[standing]
body_height = 0.12
[limits]
joint_rate = [458.366, 458.366, 458.366]
singularity_knee_angle = 10.0
singularity_coxa_distance = 0.02
[[leg]]
id = "lf"
model = "default"
mount = [0.1, 0.05, 0.0]
mount_rpy = [0.0, -10.0, 45.0]
neutral_reach = 0.15
[[leg]]
id = "lm"
model = "default"
mount = [0.0, 0.06, 0.0]
mount_rpy = [0.0, -10.0, 90.0]
neutral_reach = 0.15
[[leg]]
id = "lr"
model = "default"
mount = [-0.1, 0.05, 0.0]
mount_rpy = [0.0, 0.0, 135.0]
neutral_reach = 0.15
[[leg]]
id = "rf"
model = "default"
mount = [0.1, -0.05, 0.0]
mount_rpy = [0.0, 0.0, -45.0]
neutral_reach = 0.15
[[leg]]
id = "rm"
model = "default"
mount = [0.0, -0.06, 0.0]
mount_rpy = [0.0, 0.0, -90.0]
neutral_reach = 0.15
[[leg]]
id = "rr"
model = "default"
mount = [-0.1, -0.05, 0.0]
mount_rpy = [0.0, 0.0, -135.0]
neutral_reach = 0.15
"#;

/// The neutral foot's horizontal distance from a mount pitched −θ, for reach r and body
/// height h, by hand: the foot (r, 0, z) in the leg's base frame on the ground,
/// d = r / cos θ + h · tan θ (m); rounding of a few products.
const NEUTRAL_TOL_M: f64 = 1e-12;

#[test]
fn a_robot_file_in_metres_keeps_its_precision_and_tilted_mounts_their_reach() {
    let dir = tmp("metric");
    let file = dir.join("metric.toml");
    std::fs::write(&file, METRIC_ROBOT).unwrap();
    let f = file.to_str().unwrap();
    // Text: 0.12 m stays 0.12 m (it printed as "0.1 m").
    let o = hexabot(&["robot", "show", f]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(text.contains("body 0.1200 m above the ground"), "{text}");
    // JSON: the tilted legs' neutral feet at r / cos θ + h · tan θ from their mounts.
    let o = hexabot(&["robot", "show", f, "--json"]);
    let v: Value = serde_json::from_slice(&o.stdout).unwrap();
    let (r, h, theta) = (0.15f64, 0.12f64, 10f64.to_radians());
    for l in v["legs"].as_array().unwrap() {
        let m: Vec<f64> = l["mount"]
            .as_array()
            .unwrap()
            .iter()
            .map(|x| x.as_f64().unwrap())
            .collect();
        let n: Vec<f64> = l["neutral_foot_in_body"]
            .as_array()
            .unwrap()
            .iter()
            .map(|x| x.as_f64().unwrap())
            .collect();
        let d = (n[0] - m[0]).hypot(n[1] - m[1]);
        let tilted = l["id"] == "lf" || l["id"] == "lm";
        let expect = if tilted { r / theta.cos() + h * theta.tan() } else { r };
        assert!(
            (d - expect).abs() < NEUTRAL_TOL_M,
            "{}: {d} m, expected {expect} m",
            l["id"]
        );
        assert!(
            l["standing_q"][0].as_f64().unwrap().abs() < NEUTRAL_TOL_M,
            "{}: q1",
            l["id"]
        );
    }
    // robot pose --json: the translation as numbers in the file's unit.
    let o = hexabot(&["robot", "pose", f, "--translate", "0.01,0,-0.005", "--json"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["translate"], serde_json::json!([0.01, 0.0, -0.005]));
    assert_eq!(v["length_unit"], "m");
    // A body lowered under the ground: refused with the depth, 0.13 − 0.12 = 0.01 m.
    let o = hexabot(&["robot", "pose", f, "--translate", "0,0,-0.13", "--json"]);
    assert_eq!(o.status.code(), Some(2));
    let e: Value = serde_json::from_slice(&o.stdout).unwrap();
    let body = e["error"]["legs"]
        .as_array()
        .unwrap()
        .iter()
        .find(|l| l["leg"] == "body")
        .cloned()
        .unwrap();
    assert_eq!(body["kind"], "below_ground");
    assert!(
        body["message"].as_str().unwrap().contains("0.01000 m under it"),
        "{body}"
    );
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn a_foot_on_the_hip_axis_is_reported_near_singular() {
    // The left middle hip at y = 60 mm, its foot 150 mm out: 150 mm left puts it on the axis.
    let o = hexabot(&["robot", "pose", "--translate", "0,150,0", "--json"]);
    assert_eq!(o.status.code(), Some(2));
    let e: Value = serde_json::from_slice(&o.stdout).unwrap();
    let lm = e["error"]["legs"]
        .as_array()
        .unwrap()
        .iter()
        .find(|l| l["leg"] == "lm")
        .cloned()
        .unwrap();
    assert_eq!(lm["kind"], "near_singular", "{lm}");
    assert!(
        lm["message"]
            .as_str()
            .unwrap()
            .contains("0.00 mm from the locus 'foot_on_coxa_axis'"),
        "{lm}"
    );
}

/// The body offset as printed in samples.csv (1e-6 mm, 1e-9 rad) against the values typed.
const OFFSET_PRINT_TOL: f64 = 1e-6;

#[test]
fn a_walk_carries_a_body_offset_and_attitude_from_flags_and_scenario_segments() {
    let dir = tmp("body-offset");
    // Flags: forward at 50 mm/s, the body 20 mm lower and pitched 5° nose-down after 1 s.
    let out = dir.join("flags");
    let o = hexabot(&[
        "walk",
        "--speed",
        "50",
        "--duration",
        "3",
        "--body-height",
        "-20",
        "--body-pitch",
        "5",
        "--body-ramp",
        "1",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let (h, rows) = read_csv(&out.join("samples.csv"));
    let col = |name: &str| h.iter().position(|c| c.starts_with(name)).unwrap();
    let (z, pitch, roll) = (col("body_z"), col("body_pitch"), col("body_roll"));
    let first = &rows[0];
    assert!((first[z] - 100.0).abs() < OFFSET_PRINT_TOL && first[pitch].abs() < OFFSET_PRINT_TOL);
    for r in rows.iter().filter(|r| r[0] >= 1.0) {
        assert!((r[z] - 80.0).abs() < OFFSET_PRINT_TOL, "t = {}: body_z {}", r[0], r[z]);
        assert!((r[pitch] - 5f64.to_radians()).abs() < OFFSET_PRINT_TOL && r[roll].abs() < OFFSET_PRINT_TOL);
    }
    // A scenario file: the second segment rolls the body 4° and shifts it 10 mm left.
    let file = dir.join("body.toml");
    std::fs::write(
        &file,
        r#"
length_unit = "mm"
angle_unit = "deg"
[[segment]]
duration = 2.0
forward = 40.0
body_height = -10.0
[[segment]]
duration = 2.0
forward = 40.0
body_height = -10.0
body_lateral = 10.0
body_roll = 4.0
body_ramp = 0.5
"#,
    )
    .unwrap();
    let out = dir.join("file");
    let o = hexabot(&[
        "walk",
        "--scenario",
        file.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let (h, rows) = read_csv(&out.join("samples.csv"));
    let col = |name: &str| h.iter().position(|c| c.starts_with(name)).unwrap();
    let (y, z, roll) = (col("body_y"), col("body_z"), col("body_roll"));
    let end = rows.last().unwrap();
    // Heading along x throughout: the lateral shift is world y.
    assert!((end[y] - 10.0).abs() < OFFSET_PRINT_TOL, "body_y {}", end[y]);
    assert!((end[z] - 90.0).abs() < OFFSET_PRINT_TOL && (end[roll] - 4f64.to_radians()).abs() < OFFSET_PRINT_TOL);
    // Bad values name the key (or flag) and the value; nothing is written.
    std::fs::write(
        &file,
        "length_unit = \"mm\"\nangle_unit = \"deg\"\n[[segment]]\nduration = 2.0\nbody_pitch = 75.0\n",
    )
    .unwrap();
    let bad = dir.join("bad");
    let o = hexabot(&[
        "walk",
        "--scenario",
        file.to_str().unwrap(),
        "--out",
        bad.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("segment 1") && stderr(&o).contains("pitch"),
        "{}",
        stderr(&o)
    );
    assert!(!bad.exists());
    let o = hexabot(&["walk", "--body-roll", "nan", "--out", bad.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("--body-roll"), "{}", stderr(&o));
    std::fs::remove_dir_all(&dir).ok();
}

/// A settled pose against the pose the joint angles came from (JSON, full precision): the
/// library's bound (tests/robot.rs SETTLE_TOL, 1e-10) in mm or rad.
const SETTLE_TOL: f64 = 1e-7;

#[test]
fn robot_settle_rests_the_body_pose_iks_joints_back_on_the_ground() {
    // Joints of a body 10 mm lower, rolled and pitched 0.05 rad, from `robot pose`.
    let o = hexabot(&[
        "robot",
        "pose",
        "--translate",
        "0,0,-10",
        "--rpy",
        "0.05,0.05,0",
        "--json",
    ]);
    let v: Value = serde_json::from_slice(&o.stdout).unwrap();
    let q: Vec<String> = ["lf", "lm", "lr", "rf", "rm", "rr"]
        .iter()
        .flat_map(|l| {
            v["q"][l]
                .as_array()
                .unwrap()
                .iter()
                .map(|x| x.as_f64().unwrap().to_string())
        })
        .collect();
    let q = q.join(",");
    let o = hexabot(&["robot", "settle", "--q", &q, "--json"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let s: Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(s["length_unit"], "mm");
    assert!((s["height"].as_f64().unwrap() - 90.0).abs() < SETTLE_TOL, "{s}");
    assert!((s["roll"].as_f64().unwrap() - 0.05).abs() < SETTLE_TOL);
    assert!((s["pitch"].as_f64().unwrap() - 0.05).abs() < SETTLE_TOL);
    assert!(s["contact"].as_object().unwrap().values().all(|c| c == true));
    let text = hexabot(&["robot", "settle", "--q", &q]);
    assert!(String::from_utf8_lossy(&text.stdout).contains("resting on 6 feet"));
    // Bad input: the count, a joint beyond its limit.
    let o = hexabot(&["robot", "settle", "--q", "1,2,3"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("expected 18 joint angles"), "{}", stderr(&o));
    let far = ["0,2,-1.7"; 6].join(",");
    let o = hexabot(&["robot", "settle", "--q", &far]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("--q") && stderr(&o).contains("limits"),
        "{}",
        stderr(&o)
    );
}
