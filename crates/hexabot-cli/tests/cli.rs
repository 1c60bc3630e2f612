//! The `hexabot` binary: JSON contracts of `fk`, `jacobian` and `singularity` checked
//! against the closed forms written out here by hand (not the library's functions), the
//! batch CSV path, the |det J| map, and every bad-input case of issue 2: exit code 2, a
//! message naming the file, field and value, no panic, and no output file.

use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::atomic::{AtomicUsize, Ordering};

/// JSON numbers are printed in shortest round-trip form; values computed two ways (the
/// binary's closed form and the hand-written one here) differ by rounding of ~300 mm.
const MM_TOL: f64 = 1e-9;
/// Angles printed in rad, converted from degrees the same way (to_radians).
const RAD_TOL: f64 = 1e-12;
/// det J in mm³ (~1e6 mm³ = 90 · 140 · 280 at most), computed as a product of three
/// closed-form factors here and by the binary: a relative rounding of ~1e-15, so
/// ~1e-9 mm³; 1e-6 mm³ is 1e-12 relative.
const DET_TOL_MM3: f64 = 1e-6;
/// Identities between the SVD's outputs (product of σ = |det J|, σmax/σmin): the
/// iterative SVD is accurate to ~1e-15 relative per σ; 1e-9 relative.
const SVD_IDENTITY_RTOL: f64 = 1e-9;
/// The foot in m for a leg file in m: a few products of ~0.3 m lengths.
const M_TOL: f64 = 1e-12;

const R0: f64 = 20.0;
const L1: f64 = 50.0;
const L2: f64 = 90.0;
const L3: f64 = 140.0;

fn models() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../models")
}

/// A fresh, empty directory for one test.
fn scratch() -> PathBuf {
    static N: AtomicUsize = AtomicUsize::new(0);
    let d = std::env::temp_dir().join(format!(
        "hexabot-cli-test-{}-{}",
        std::process::id(),
        N.fetch_add(1, Ordering::SeqCst)
    ));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

struct Out {
    code: i32,
    stdout: String,
    stderr: String,
}

fn hexabot(args: &[&str]) -> Out {
    let o = Command::new(env!("CARGO_BIN_EXE_hexabot")).args(args).output().unwrap();
    Out {
        code: o.status.code().unwrap_or(-1),
        stdout: String::from_utf8_lossy(&o.stdout).into_owned(),
        stderr: String::from_utf8_lossy(&o.stderr).into_owned(),
    }
}

fn json(args: &[&str]) -> Value {
    let o = hexabot(args);
    assert_eq!(o.code, 0, "{args:?}: {}", o.stderr);
    serde_json::from_str(&o.stdout).unwrap_or_else(|e| panic!("{args:?}: not JSON ({e}): {}", o.stdout))
}

fn num(v: &Value) -> f64 {
    v.as_f64().unwrap_or_else(|| panic!("not a number: {v}"))
}

/// The seed leg's foot by hand (mm): the report's P_x, P_y, P_z.
fn foot_by_hand(q: [f64; 3]) -> [f64; 3] {
    let rho = L1 + L2 * q[1].cos() + L3 * (q[1] + q[2]).cos();
    [
        q[0].cos() * rho,
        q[0].sin() * rho,
        R0 + L2 * q[1].sin() + L3 * (q[1] + q[2]).sin(),
    ]
}

/// The seed leg's position Jacobian by hand (mm/rad), row-major.
fn jacobian_by_hand(q: [f64; 3]) -> [[f64; 3]; 3] {
    let (s1, c1) = q[0].sin_cos();
    let (s2, c2) = q[1].sin_cos();
    let (s23, c23) = (q[1] + q[2]).sin_cos();
    let rho = L1 + L2 * c2 + L3 * c23;
    let h = L2 * s2 + L3 * s23;
    [
        [-s1 * rho, -c1 * h, -c1 * L3 * s23],
        [c1 * rho, -s1 * h, -s1 * L3 * s23],
        [0.0, L2 * c2 + L3 * c23, L3 * c23],
    ]
}

/// A bad-input run: exit code 2, no panic, every `needle` in the message.
fn assert_bad_input(o: &Out, needles: &[&str]) {
    assert_eq!(o.code, 2, "exit code; stderr: {}", o.stderr);
    assert!(!o.stderr.contains("panicked"), "panic: {}", o.stderr);
    for n in needles {
        assert!(o.stderr.contains(n), "message lacks '{n}': {}", o.stderr);
    }
}

// ---------------------------------------------------------------- JSON contracts

#[test]
fn fk_json_contract_matches_the_closed_form() {
    let q = [-30f64.to_radians(), 20f64.to_radians(), -110f64.to_radians()];
    let v = json(&["fk", "--q", "-30,20,-110", "--deg", "--json"]); // negative values as typed
    assert_eq!(v["length_unit"], "mm");
    for (i, qi) in q.iter().enumerate() {
        assert!((num(&v["q"][i]) - qi).abs() < RAD_TOL, "q is in rad");
    }
    let p = foot_by_hand(q);
    for i in 0..3 {
        assert!((num(&v["foot"][i]) - p[i]).abs() < MM_TOL, "foot {i}");
        assert!(
            (num(&v["transform"][i][3]) - p[i]).abs() < MM_TOL,
            "transform translation {i}"
        );
    }
    // T_4^0 rotation by hand, with the report's T[2,2] erratum fixed: −s1·s23
    let (s1, c1) = q[0].sin_cos();
    let (s23, c23) = (q[1] + q[2]).sin_cos();
    let rot = [[c1 * c23, -c1 * s23, s1], [s1 * c23, -s1 * s23, -c1], [s23, c23, 0.0]];
    for (r, row) in rot.iter().enumerate() {
        for (c, x) in row.iter().enumerate() {
            assert!((num(&v["transform"][r][c]) - x).abs() < RAD_TOL, "R[{r}][{c}]");
        }
    }
    assert_eq!(v["transform"][3], serde_json::json!([0.0, 0.0, 0.0, 1.0]));
    let frames = v["frames"].as_array().unwrap();
    assert_eq!(frames.len(), 4);
    assert_eq!(frames[0]["name"], "coxa");
    // frame 2 (femur joint) sits L1 out along the hip's direction at height r0
    let o2 = &frames[1]["origin"];
    assert!((num(&o2[0]) - L1 * c1).abs() < MM_TOL && (num(&o2[1]) - L1 * s1).abs() < MM_TOL);
    assert!((num(&o2[2]) - R0).abs() < MM_TOL);
}

#[test]
fn fk_accepts_the_equals_form_of_negative_values() {
    let v = json(&["fk", "--q=-0.5,0.3,1.2", "--json"]);
    let p = foot_by_hand([-0.5, 0.3, 1.2]);
    for i in 0..3 {
        assert!((num(&v["foot"][i]) - p[i]).abs() < MM_TOL);
    }
}

#[test]
fn jacobian_json_contract_matches_the_closed_form() {
    let q = [-0.5, 0.3, 1.2];
    let v = json(&["jacobian", "--q=-0.5,0.3,1.2", "--json"]);
    let j = jacobian_by_hand(q);
    for (r, row) in j.iter().enumerate() {
        for (c, x) in row.iter().enumerate() {
            assert!((num(&v["jacobian"][r][c]) - x).abs() < MM_TOL, "J[{r}][{c}]");
        }
    }
    // det J = −L2·L3·sin q3·rho (mm³)
    let rho = L1 + L2 * q[1].cos() + L3 * (q[1] + q[2]).cos();
    let det = -L2 * L3 * q[2].sin() * rho;
    assert!((num(&v["det"]) - det).abs() < DET_TOL_MM3, "det {} vs {det}", v["det"]);
    let sv: Vec<f64> = v["singular_values"].as_array().unwrap().iter().map(num).collect();
    assert_eq!(sv.len(), 3);
    assert!(sv[0] >= sv[1] && sv[1] >= sv[2] && sv[2] > 0.0, "sorted, positive");
    // identities: product of singular values = |det J|; condition = σmax/σmin
    assert!((num(&v["manipulability"]) - det.abs()).abs() < SVD_IDENTITY_RTOL * det.abs());
    assert!((num(&v["condition"]) - sv[0] / sv[2]).abs() < SVD_IDENTITY_RTOL * sv[0] / sv[2]);
    assert_eq!(v["singularity"]["singular"], false);
    assert_eq!(v["singularity"]["rank"], 3);
}

#[test]
fn jacobian_names_the_knee_locus_when_stretched() {
    let v = json(&["jacobian", "--q", "0.4,-0.2,0", "--json"]);
    assert_eq!(v["singularity"]["singular"], true);
    assert_eq!(v["det"], 0.0);
    assert!(v["singularity"]["loci"]
        .as_array()
        .unwrap()
        .contains(&Value::from("knee_straight_or_folded")));
}

#[test]
fn singularity_json_gives_the_factorized_det_and_both_loci() {
    let v = json(&["singularity", "--json"]);
    assert_eq!(v["structure"], "report");
    assert_eq!(num(&v["det_factor_l2_l3"]), L2 * L3);
    assert_eq!(v["det_unit"], "mm^3");
    assert_eq!(v["independent_of"], serde_json::json!(["q1"]));
    let loci: Vec<&str> = v["loci"]
        .as_array()
        .unwrap()
        .iter()
        .map(|l| l["locus"].as_str().unwrap())
        .collect();
    assert_eq!(loci, ["knee_straight_or_folded", "foot_on_coxa_axis"]);
    assert_eq!(v["classification"], Value::Null);
}

#[test]
fn singularity_classifies_the_foot_on_the_coxa_axis() {
    // q2 = 90°, sin q3 = L1/L3 puts the foot on the hip axis: rho = L1 + L3 cos(90° + q3) = 0
    let q3 = (L1 / L3).asin();
    let arg = format!("--q=0.3,{},{q3}", std::f64::consts::FRAC_PI_2);
    let v = json(&["singularity", &arg, "--json"]);
    let s = &v["classification"]["singularity"];
    assert_eq!(s["singular"], true);
    assert!(s["loci"]
        .as_array()
        .unwrap()
        .contains(&Value::from("foot_on_coxa_axis")));
    assert_eq!(s["rank"], 2);
    let det = num(&v["classification"]["det"]);
    // on the locus det J = −L2 L3 sin q3 · rho has rho = 0 up to the rounding of the
    // chosen q3 = asin(L1 / L3) (~1e-17 mm relative to 140 mm): |det| ≲ 1e-10 mm³
    assert!(det.abs() < DET_TOL_MM3, "det {det}");
}

#[test]
fn singularity_of_a_generic_chain_says_so() {
    let leg = models().join("telescopic-leg.toml");
    let o = hexabot(&[
        "singularity",
        "--leg",
        leg.to_str().unwrap(),
        "--q",
        "10,20,30",
        "--deg",
    ]);
    assert_eq!(o.code, 0, "{}", o.stderr);
    assert!(
        o.stdout.contains("does not have the report's structure"),
        "{}",
        o.stdout
    );
    assert!(o.stdout.contains("smallest singular value"), "{}", o.stdout);
    let v = json(&["singularity", "--leg", leg.to_str().unwrap(), "--json"]);
    assert_eq!(v["structure"], "generic");
    assert_eq!(v["det_formula"], Value::Null);
}

#[test]
fn singularity_text_prints_the_leg_numbers() {
    let o = hexabot(&["singularity"]);
    assert_eq!(o.code, 0);
    assert!(o.stdout.contains("-(90 mm)·(140 mm)·sin q3"), "{}", o.stdout);
    assert!(o.stdout.contains("12600 mm^2"), "{}", o.stdout);
    assert!(o.stdout.contains("does not depend on q1"), "{}", o.stdout);
}

// ---------------------------------------------------------------- limits

#[test]
fn joint_limits_are_inclusive() {
    let leg = models().join("long-leg.toml");
    let leg = leg.to_str().unwrap();
    // long-leg: coxa [−60, 60]°, femur [−90, 90]°, tibia [−150, 30]°
    let v = json(&["fk", "--leg", leg, "--q", "60,-90,30", "--deg", "--json"]);
    assert_eq!(v["length_unit"], "m");
    let o = hexabot(&["fk", "--leg", leg, "--q", "60.001,-90,30", "--deg"]);
    assert_bad_input(&o, &["joint 1", "coxa", "60.001", "outside its limits [-60, 60] deg"]);
}

#[test]
fn long_leg_offset_moves_the_knee_locus() {
    // a3 = q3 − 30°: the knee is stretched at q3 = 30°
    let leg = models().join("long-leg.toml");
    let v = json(&[
        "singularity",
        "--leg",
        leg.to_str().unwrap(),
        "--q",
        "0,10,30",
        "--deg",
        "--json",
    ]);
    let s = &v["classification"]["singularity"];
    assert!(s["loci"]
        .as_array()
        .unwrap()
        .contains(&Value::from("knee_straight_or_folded")));
    // and the foot by hand, in m: rho = L1 + L2 c2 + L3 cos(a2 + a3) with a3 = 0
    let v = json(&[
        "fk",
        "--leg",
        leg.to_str().unwrap(),
        "--q",
        "0,10,30",
        "--deg",
        "--json",
    ]);
    let a2 = 10f64.to_radians();
    let rho = 0.06 + 0.12 * a2.cos() + 0.18 * a2.cos();
    assert!((num(&v["foot"][0]) - rho).abs() < M_TOL);
    assert!((num(&v["foot"][2]) - (0.03 + 0.30 * a2.sin())).abs() < M_TOL);
}

// ---------------------------------------------------------------- other chains

#[test]
fn six_joint_arm_loads_and_reports_a_6xn_geometric_jacobian() {
    let leg = models().join("arm6.toml");
    let v = json(&[
        "jacobian",
        "--leg",
        leg.to_str().unwrap(),
        "--q",
        "0,0,0,0,0,0",
        "--json",
    ]);
    assert_eq!(v["geometric_jacobian"].as_array().unwrap().len(), 6);
    assert_eq!(v["geometric_jacobian"][0].as_array().unwrap().len(), 6);
    let v = json(&["fk", "--leg", leg.to_str().unwrap(), "--q", "0,0,0,0,0,0", "--json"]);
    // by hand (see the library's six_joint_arm_zero_pose_is_hand_derived): mm
    let expected = [431.8 + 20.3, 149.1, -(433.1 + 56.25)];
    for i in 0..3 {
        assert!(
            (num(&v["foot"][i]) - expected[i]).abs() < MM_TOL,
            "foot {i}: {}",
            v["foot"][i]
        );
    }
}

#[test]
fn prismatic_leg_uses_the_length_unit_for_its_slide() {
    let leg = models().join("telescopic-leg.toml");
    // all angles zero, slide q3 = 20 mm: hand-derived foot. Frame 2 is (50, 0, 20), axes
    // x2 = x0, y2 = z0, z2 = −y0. Row 3 (d 90, alpha 90°): z3 = RotX(90°)·z2-frame = −y2 = −z0,
    // origin at 90 along x2 and r = 60 + 20 along z3: (140, 0, 20 − 80).
    let v = json(&["fk", "--leg", leg.to_str().unwrap(), "--q", "0,0,20", "--json"]);
    let expected = [140.0, 0.0, -60.0];
    for i in 0..3 {
        assert!(
            (num(&v["foot"][i]) - expected[i]).abs() < MM_TOL,
            "foot {i}: {}",
            v["foot"][i]
        );
    }
    assert_eq!(v["q_units"], serde_json::json!(["rad", "rad", "mm"]));
    let o = hexabot(&["fk", "--leg", leg.to_str().unwrap(), "--q", "0,0,81"]);
    assert_bad_input(&o, &["joint 3", "shin", "81 mm", "outside its limits"]);
}

// ---------------------------------------------------------------- bad leg files

fn seed_text() -> String {
    std::fs::read_to_string(models().join("seed-leg.toml")).unwrap()
}

/// Write `text` as a leg file; run fk, jacobian and singularity on it (the latter with a
/// grid into a file): each must fail with exit code 2 naming the file and every needle,
/// and leave no output file.
fn check_bad_leg(name: &str, text: &str, needles: &[&str]) {
    let dir = scratch();
    let leg = dir.join(name);
    std::fs::write(&leg, text).unwrap();
    let leg = leg.to_str().unwrap();
    let out = dir.join("map.csv");
    let out = out.to_str().unwrap();
    let mut all = vec![name];
    all.extend_from_slice(needles);
    for args in [
        vec!["fk", "--leg", leg, "--q", "0,0,0"],
        vec!["jacobian", "--leg", leg, "--q", "0,0,0", "--json"],
        vec!["singularity", "--leg", leg, "--grid", "4", "--out", out],
    ] {
        let o = hexabot(&args);
        assert_bad_input(&o, &all);
        if args.contains(&"--json") {
            let v: Value = serde_json::from_str(&o.stdout).unwrap();
            assert_eq!(v["error"]["kind"], "bad_input");
        }
    }
    assert!(!Path::new(out).exists(), "no output file");
    let leftovers: Vec<_> = std::fs::read_dir(&dir).unwrap().collect();
    assert_eq!(leftovers.len(), 1, "only the leg file remains: {leftovers:?}");
}

#[test]
fn unknown_key_is_named() {
    let text = seed_text().replacen("theta = 0.0\n", "theta = 0.0\nlenght = 3.0\n", 1);
    check_bad_leg("unknown_key.toml", &text, &["unknown field `lenght`", "line"]);
}

#[test]
fn missing_key_is_named() {
    let text = seed_text().replacen("alpha = 90.0\n", "", 1);
    check_bad_leg("missing_key.toml", &text, &["missing field `alpha`"]);
}

#[test]
fn unknown_unit_is_named() {
    let text = seed_text().replace("length_unit = \"mm\"", "length_unit = \"inch\"");
    check_bad_leg("unknown_unit.toml", &text, &["inch", "`mm` or `m`"]);
    let text = seed_text().replace("angle_unit = \"deg\"", "angle_unit = \"grad\"");
    check_bad_leg("unknown_angle_unit.toml", &text, &["grad"]);
}

#[test]
fn unknown_joint_kind_is_named() {
    let text = seed_text().replacen("joint = \"revolute\"", "joint = \"spherical\"", 1);
    check_bad_leg(
        "unknown_joint.toml",
        &text,
        &["spherical", "revolute", "prismatic", "fixed"],
    );
}

#[test]
fn non_finite_numbers_are_named() {
    let text = seed_text().replace("d = 90.0", "d = inf");
    check_bad_leg(
        "inf.toml",
        &text,
        &["frame 3", "tibia", "d = inf", "not a finite number"],
    );
    let text = seed_text().replace("alpha = 90.0", "alpha = nan");
    check_bad_leg(
        "nan.toml",
        &text,
        &["frame 2", "femur", "alpha = NaN", "not a finite number"],
    );
    let text = seed_text().replacen("theta = 0.0\n", "theta = 0.0\nlimits = [-inf, 90.0]\n", 1);
    check_bad_leg("inf_limit.toml", &text, &["frame 1", "coxa", "limits", "not finite"]);
}

#[test]
fn empty_table_is_named() {
    check_bad_leg(
        "empty.toml",
        "name = \"empty\"\nlength_unit = \"mm\"\nangle_unit = \"deg\"\n",
        &["DH table is empty"],
    );
}

// ---------------------------------------------------------------- bad joint values

#[test]
fn wrong_number_of_joint_values_is_named() {
    let o = hexabot(&["fk", "--q", "1,2"]);
    assert_bad_input(&o, &["--q", "expected 3 joint values", "got 2"]);
    let o = hexabot(&["jacobian", "--q", "1,2,3,4", "--json"]);
    assert_bad_input(&o, &["expected 3 joint values", "got 4"]);
    let v: Value = serde_json::from_str(&o.stdout).unwrap();
    assert_eq!(v["error"]["kind"], "bad_input");
    let o = hexabot(&["singularity", "--q", "1"]);
    assert_bad_input(&o, &["expected 3 joint values", "got 1"]);
}

#[test]
fn non_numbers_and_non_finite_joint_values_are_named() {
    let o = hexabot(&["fk", "--q", "1,abc,3"]);
    assert_bad_input(&o, &["--q", "value 2", "'abc'", "not a number"]);
    let o = hexabot(&["fk", "--q", "1,inf,3"]);
    assert_bad_input(&o, &["--q", "value 2", "not a finite number"]);
    let o = hexabot(&["jacobian", "--q", "NaN,0,0"]);
    assert_bad_input(&o, &["--q", "value 1", "not a finite number"]);
}

// ---------------------------------------------------------------- batch CSV

#[test]
fn fk_batch_csv_matches_the_closed_form_row_by_row() {
    let dir = scratch();
    let input = dir.join("q.csv");
    let rows: [[f64; 3]; 3] = [[-30.0, 20.0, -110.0], [0.0, 0.0, 0.0], [45.5, -12.25, 3e1]];
    let mut text = String::from("q1 [deg], q2 [deg] ,q3 [deg]\r\n");
    for r in rows {
        text += &format!("{},{},{}\r\n", r[0], r[1], r[2]);
    }
    text += "\n"; // empty lines are skipped
    std::fs::write(&input, text).unwrap();
    let out = dir.join("foot.csv");
    let o = hexabot(&["fk", "--input", input.to_str().unwrap(), "--out", out.to_str().unwrap()]);
    assert_eq!(o.code, 0, "{}", o.stderr);
    let csv = std::fs::read_to_string(&out).unwrap();
    let mut lines = csv.lines();
    assert_eq!(lines.next(), Some("x [mm],y [mm],z [mm]"));
    for r in rows {
        let got: Vec<f64> = lines.next().unwrap().split(',').map(|s| s.parse().unwrap()).collect();
        let p = foot_by_hand([r[0].to_radians(), r[1].to_radians(), r[2].to_radians()]);
        for i in 0..3 {
            assert!((got[i] - p[i]).abs() < MM_TOL, "{got:?} vs {p:?}");
        }
    }
    assert_eq!(lines.next(), None);
}

#[test]
fn jacobian_batch_csv_to_stdout_matches_the_closed_form() {
    let dir = scratch();
    let input = dir.join("q.csv");
    std::fs::write(&input, "q1 [rad],q2 [rad],q3 [rad]\n-0.5,0.3,1.2\n0.1,-2.5,-0.7\n").unwrap();
    let o = hexabot(&["jacobian", "--input", input.to_str().unwrap()]);
    assert_eq!(o.code, 0, "{}", o.stderr);
    let mut lines = o.stdout.lines();
    let header = lines.next().unwrap();
    assert!(header.starts_with("J11 [mm/rad],J12 [mm/rad],"), "{header}");
    assert!(header.ends_with(",J33 [mm/rad],det [mm^3]"), "{header}");
    for q in [[-0.5, 0.3, 1.2], [0.1, -2.5, -0.7]] {
        let got: Vec<f64> = lines.next().unwrap().split(',').map(|s| s.parse().unwrap()).collect();
        let j = jacobian_by_hand(q);
        for k in 0..9 {
            assert!((got[k] - j[k / 3][k % 3]).abs() < MM_TOL, "J entry {k}");
        }
        let rho = L1 + L2 * q[1].cos() + L3 * (q[1] + q[2]).cos();
        assert!((got[9] - (-L2 * L3 * q[2].sin() * rho)).abs() < DET_TOL_MM3, "det");
    }
}

#[test]
fn batch_csv_on_a_generic_chain() {
    let dir = scratch();
    let input = dir.join("q.csv");
    std::fs::write(&input, "q1 [deg],q2 [deg],q3 [mm]\n0,0,20\n0,0,0\n").unwrap();
    let leg = models().join("telescopic-leg.toml");
    let o = hexabot(&["fk", "--leg", leg.to_str().unwrap(), "--input", input.to_str().unwrap()]);
    assert_eq!(o.code, 0, "{}", o.stderr);
    let lines: Vec<&str> = o.stdout.lines().collect();
    assert_eq!(lines.len(), 3);
    let got: Vec<f64> = lines[1].split(',').map(|s| s.parse().unwrap()).collect();
    assert!(
        (got[0] - 140.0).abs() < MM_TOL && got[1].abs() < MM_TOL && (got[2] + 60.0).abs() < MM_TOL,
        "{got:?}"
    );
    let o = hexabot(&[
        "jacobian",
        "--leg",
        leg.to_str().unwrap(),
        "--input",
        input.to_str().unwrap(),
    ]);
    assert_eq!(o.code, 0, "{}", o.stderr);
    assert!(
        o.stdout.starts_with("J11 [mm/rad],J12 [mm/rad],J13 [1],"),
        "{}",
        o.stdout
    );
    assert!(o.stdout.lines().next().unwrap().ends_with("det [mm^2]"));
}

/// A bad batch CSV: exit 2, the message names file, line and column; no output file.
fn check_bad_csv(csv: &str, leg: Option<&Path>, needles: &[&str]) {
    let dir = scratch();
    let input = dir.join("bad.csv");
    std::fs::write(&input, csv).unwrap();
    let out = dir.join("out.csv");
    for cmd in ["fk", "jacobian"] {
        let mut args = vec![cmd, "--input", input.to_str().unwrap(), "--out", out.to_str().unwrap()];
        if let Some(l) = leg {
            args.extend(["--leg", l.to_str().unwrap()]);
        }
        let o = hexabot(&args);
        let mut all = vec!["bad.csv"];
        all.extend_from_slice(needles);
        assert_bad_input(&o, &all);
        assert!(!out.exists(), "no output file");
        assert!(o.stdout.is_empty(), "no output on stdout");
        assert_eq!(std::fs::read_dir(&dir).unwrap().count(), 1, "no temporary file left");
    }
}

#[test]
fn batch_csv_errors_name_file_line_and_column() {
    let h = "q1 [deg],q2 [deg],q3 [deg]\n";
    check_bad_csv(
        &format!("{h}1,2,3\n4,x5,6\n"),
        None,
        &["line 3", "column 2", "'x5'", "not a number"],
    );
    check_bad_csv(
        &format!("{h}1,2,3\n4,5\n"),
        None,
        &["line 3", "expected 3 values", "found 2"],
    );
    check_bad_csv(
        &format!("{h}1,2,3,4\n"),
        None,
        &["line 2", "expected 3 values", "found 4"],
    );
    check_bad_csv(
        &format!("{h}1,2,inf\n"),
        None,
        &["line 2", "column 3", "not a finite number"],
    );
    check_bad_csv(
        &format!("{h}1,NaN,3\n"),
        None,
        &["line 2", "column 2", "not a finite number"],
    );
    check_bad_csv(
        "q1 [deg],q2 [grad],q3 [deg]\n1,2,3\n",
        None,
        &["line 1", "column 2", "q2 [grad]", "'q2 [rad]' or 'q2 [deg]'"],
    );
    check_bad_csv(
        "q1 [deg],q2 [deg]\n1,2\n",
        None,
        &["line 1", "header has 2 columns", "3 joints"],
    );
    check_bad_csv("", None, &["empty"]);
    let long = models().join("long-leg.toml");
    check_bad_csv(
        &format!("{h}0,0,0\n60,90,30\n61,0,0\n"),
        Some(&long),
        &["line 4", "column 1", "coxa", "61 deg", "outside its limits"],
    );
    let tele = models().join("telescopic-leg.toml");
    check_bad_csv(
        "q1 [deg],q2 [deg],q3 [deg]\n0,0,0\n",
        Some(&tele),
        &["line 1", "column 3", "'q3 [mm]' or 'q3 [m]'", "prismatic"],
    );
}

#[test]
fn batch_csv_limits_are_inclusive() {
    let dir = scratch();
    let input = dir.join("q.csv");
    std::fs::write(&input, "q1 [deg],q2 [deg],q3 [deg]\n60,-90,30\n-60,90,-150\n").unwrap();
    let leg = models().join("long-leg.toml");
    let o = hexabot(&["fk", "--leg", leg.to_str().unwrap(), "--input", input.to_str().unwrap()]);
    assert_eq!(o.code, 0, "{}", o.stderr);
    assert_eq!(o.stdout.lines().count(), 3);
}

#[test]
fn batch_excludes_json_and_q() {
    let o = hexabot(&["fk", "--input", "x.csv", "--json"]);
    assert_eq!(o.code, 2);
    let o = hexabot(&["fk", "--input", "x.csv", "--q", "1,2,3"]);
    assert_eq!(o.code, 2);
    let o = hexabot(&["fk", "--input", "/nonexistent/q.csv"]);
    assert_bad_input(&o, &["/nonexistent/q.csv", "cannot read"]);
}

// ---------------------------------------------------------------- the |det J| map

#[test]
fn det_map_covers_q2_by_q3_and_matches_the_factorized_form() {
    let dir = scratch();
    let out = dir.join("map.csv");
    let o = hexabot(&["singularity", "--grid", "9", "--out", out.to_str().unwrap()]);
    assert_eq!(o.code, 0, "{}", o.stderr);
    let csv = std::fs::read_to_string(&out).unwrap();
    let mut lines = csv.lines();
    assert_eq!(lines.next(), Some("q2 [rad],q3 [rad],abs_det_J [mm^3]"));
    let rows: Vec<Vec<f64>> = lines
        .map(|l| l.split(',').map(|s| s.parse().unwrap()).collect())
        .collect();
    assert_eq!(rows.len(), 81);
    let pi = std::f64::consts::PI;
    assert!(
        (rows[0][0] + pi).abs() < RAD_TOL && (rows[80][1] - pi).abs() < RAD_TOL,
        "ends included"
    );
    for r in &rows {
        let rho = L1 + L2 * r[0].cos() + L3 * (r[0] + r[1]).cos();
        let det = (L2 * L3 * r[1].sin() * rho).abs();
        assert!((r[2] - det).abs() < DET_TOL_MM3, "{r:?} vs {det}");
    }
}

#[test]
fn det_map_with_out_also_draws_the_heat_map_with_its_loci() {
    let dir = scratch();
    let out = dir.join("map.csv");
    let o = hexabot(&["singularity", "--grid", "21", "--out", out.to_str().unwrap(), "--json"]);
    assert_eq!(o.code, 0, "{}", o.stderr);
    let v: Value = serde_json::from_str(&o.stdout).unwrap();
    let png = dir.join("map.png");
    let svg = dir.join("map.svg");
    assert_eq!(v["grid"]["picture"][0], png.to_str().unwrap());
    assert_eq!(&std::fs::read(&png).unwrap()[1..4], b"PNG");
    let text = std::fs::read_to_string(&svg).unwrap();
    for needle in [
        "q2 [deg]",
        "q3 [deg]",
        "|det J| [mm^3]",
        "sin q3 = 0",
        "foot on the coxa axis",
    ] {
        assert!(text.contains(needle), "the picture names '{needle}'");
    }
}

#[test]
fn batch_csv_accepts_a_byte_order_mark_before_the_header() {
    let dir = scratch();
    let input = dir.join("q.csv");
    std::fs::write(&input, "\u{feff}q1 [deg],q2 [deg],q3 [deg]\n0,0,0\n").unwrap();
    let o = hexabot(&["fk", "--input", input.to_str().unwrap()]);
    assert_eq!(o.code, 0, "{}", o.stderr);
    let lines: Vec<&str> = o.stdout.lines().collect();
    assert_eq!(lines.len(), 2);
    let got: Vec<f64> = lines[1].split(',').map(|s| s.parse().unwrap()).collect();
    let p = foot_by_hand([0.0, 0.0, 0.0]);
    for i in 0..3 {
        assert!((got[i] - p[i]).abs() < MM_TOL, "{got:?} vs {p:?}");
    }
}

#[test]
fn det_map_of_a_generic_chain_grids_all_joints_within_limits() {
    let dir = scratch();
    let out = dir.join("map.csv");
    let leg = models().join("telescopic-leg.toml");
    let o = hexabot(&[
        "singularity",
        "--leg",
        leg.to_str().unwrap(),
        "--grid",
        "3",
        "--out",
        out.to_str().unwrap(),
        "--json",
    ]);
    assert_eq!(o.code, 0, "{}", o.stderr);
    let v: Value = serde_json::from_str(&o.stdout).unwrap();
    assert_eq!(v["grid"]["rows"], 27);
    let csv = std::fs::read_to_string(&out).unwrap();
    assert!(csv.starts_with("q1 [rad],q2 [rad],q3 [mm],abs_det_J [mm^2]\n"), "{csv}");
    assert_eq!(csv.lines().count(), 28);
    assert!(
        csv.lines()
            .last()
            .unwrap()
            .starts_with("1.5707963267948966,1.5707963267948966,80.0,"),
        "{csv}"
    );
}

#[test]
fn absurd_grids_are_refused_before_writing() {
    let dir = scratch();
    let out = dir.join("map.csv");
    let arm = models().join("arm6.toml");
    let o = hexabot(&[
        "singularity",
        "--leg",
        arm.to_str().unwrap(),
        "--grid",
        "100",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_bad_input(&o, &["--grid 100", "100^6", "exceed the limit", "at most 14 per joint"]);
    let o = hexabot(&["singularity", "--grid", "100000", "--out", out.to_str().unwrap()]);
    assert_bad_input(&o, &["--grid 100000", "exceed the limit"]);
    let o = hexabot(&["singularity", "--grid", "1", "--out", out.to_str().unwrap()]);
    assert_bad_input(&o, &["--grid", "at least 2"]);
    assert!(!out.exists());
    assert_eq!(std::fs::read_dir(&dir).unwrap().count(), 0);
}

#[test]
fn leg_show_reach_of_a_negative_femur_length_is_by_the_magnitudes() {
    // A DH d may be negative (the femur points along −x2): the foot is then between
    // ||L2| − |L3|| = 50 mm and |L2| + |L3| = 230 mm from the femur joint, and at most
    // |L1| + |L2| + |L3| = 280 mm from the coxa axis (the seed's numbers, by hand).
    const REACH_TOL_MM: f64 = 1e-9; // mm ↔ m conversions of ~200 mm
    let dir = std::path::PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("negative-femur");
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("leg.toml");
    let row = |name: &str, joint: &str, d: f64, alpha: f64, r: f64| {
        format!("[[frame]]\nname = \"{name}\"\njoint = \"{joint}\"\nd = {d}\nalpha = {alpha}\nr = {r}\ntheta = 0.0\n\n")
    };
    let text = format!(
        "name = \"negative-femur\"\nlength_unit = \"mm\"\nangle_unit = \"deg\"\n\n{}{}{}{}",
        row("coxa", "revolute", 0.0, 0.0, 20.0),
        row("femur", "revolute", 50.0, 90.0, 0.0),
        row("tibia", "revolute", -90.0, 0.0, 0.0),
        row("foot", "fixed", 140.0, 0.0, 0.0)
    );
    std::fs::write(&file, text).unwrap();
    let v = json(&["leg", "show", "--leg", file.to_str().unwrap(), "--json"]);
    let reach = &v["reach"];
    let femur = reach["femur_joint_to_foot"].as_array().unwrap();
    assert!((num(&femur[0]) - 50.0).abs() < REACH_TOL_MM, "{reach}");
    assert!((num(&femur[1]) - 230.0).abs() < REACH_TOL_MM, "{reach}");
    assert!(
        (num(&reach["max_horizontal_from_coxa_axis"]) - 280.0).abs() < REACH_TOL_MM,
        "{reach}"
    );
}

/// `hexabot --help` opens with what the tool is for: the robot as well as its legs.
#[test]
fn help_names_the_robot_and_its_legs() {
    let o = hexabot(&["--help"]);
    assert_eq!(o.code, 0, "{}", o.stderr);
    let first = o.stdout.lines().next().unwrap_or_default();
    assert!(first.contains("hexapod robot") && first.contains("legs"), "{first}");
}
