//! `hexabot leg show` prints the leg's dynamics: the inertial parameters of every moving
//! frame against the solid-box formula I = m/12 · diag(ly² + lz², lx² + lz², lx² + ly²)
//! of the issue's default leg, gravity, and friction and armature when a file has them,
//! in text (the file's units) and in JSON (SI masses and inertias, lengths in length_unit).

use serde_json::Value;
use std::process::{Command, Output};

const BIN: &str = env!("CARGO_BIN_EXE_hexabot");
const SEED_LEG: &str = include_str!("../../../models/seed-leg.toml");
/// The box inertias round-trip through g·mm² → kg·m²: a few ulp of ~1e-5 kg·m².
const INERTIA_TOL: f64 = 1e-15;
/// A centre of mass printed in mm from the file's mm through SI (×1e-3, ×1e3): a few ulp of
/// ~100 mm.
const COM_TOL_MM: f64 = 1e-9;

fn run(args: &[&str]) -> Output {
    Command::new(BIN).args(args).output().expect("hexabot runs")
}

fn json(args: &[&str]) -> Value {
    let o = run(args);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    serde_json::from_slice(&o.stdout).unwrap()
}

#[test]
fn default_leg_shows_the_issue_boxes_and_gravity() {
    let j = json(&["leg", "show", "--json"]);
    let d = &j["dynamics"];
    assert_eq!(d["mass_unit"], "kg");
    assert_eq!(d["com_unit"], "mm");
    assert_eq!(d["inertia_unit"], "kg·m^2");
    assert_eq!(d["gravity_unit"], "m/s^2");
    assert_eq!(d["gravity"], serde_json::json!([0.0, 0.0, -9.81]));
    // issue 5: coxa 60 g, 50 × 30 × 40 mm; femur 80 g, 90 × 20 × 30; tibia 40 g, 140 × 15 × 20
    let boxes = [
        ("coxa", 0.060, [0.050, 0.030, 0.040]),
        ("femur", 0.080, [0.090, 0.020, 0.030]),
        ("tibia", 0.040, [0.140, 0.015, 0.020]),
    ];
    let inertial = d["inertial"].as_array().unwrap();
    assert_eq!(inertial.len(), 3);
    for ((name, m, [lx, ly, lz]), e) in boxes.iter().zip(inertial) {
        assert_eq!(e["frame"], *name);
        assert!((e["mass"].as_f64().unwrap() - m).abs() < INERTIA_TOL);
        let com: Vec<f64> = e["com"]
            .as_array()
            .unwrap()
            .iter()
            .map(|v| v.as_f64().unwrap())
            .collect();
        assert!(
            (com[0] - lx * 1e3 / 2.0).abs() < COM_TOL_MM && com[1] == 0.0 && com[2] == 0.0,
            "{com:?}"
        );
        let diag = [ly * ly + lz * lz, lx * lx + lz * lz, lx * lx + ly * ly].map(|v| m / 12.0 * v);
        for r in 0..3 {
            for c in 0..3 {
                let v = e["inertia"][r][c].as_f64().unwrap();
                let want = if r == c { diag[r] } else { 0.0 };
                assert!((v - want).abs() < INERTIA_TOL, "{name} I[{r}][{c}] = {v}, want {want}");
            }
        }
    }
    assert!((d["total_mass"].as_f64().unwrap() - 0.18).abs() < INERTIA_TOL);
    assert_eq!(d["joints"].as_array().unwrap().len(), 0);
    let o = run(&["leg", "show"]);
    let text = String::from_utf8_lossy(&o.stdout);
    for needle in [
        "gravity: (0, 0, -9.81) m/s^2 in frame 0",
        "mass [g]",
        "com [mm]",
        "inertia [g·mm^2]",
        "femur",
        "8666.666667", // 80 g / 12 · (20² + 30²) mm² in g·mm²
        "total mass 180 g",
        "joint friction and armature: none",
    ] {
        assert!(text.contains(needle), "{text} lacks {needle}");
    }
}

#[test]
fn friction_and_armature_are_shown_when_the_file_has_them() {
    let text = SEED_LEG.replacen(
        "box = [90.0, 20.0, 30.0]  # mm along x2, y2, z2",
        "box = [90.0, 20.0, 30.0]\nfriction_viscous = 0.01\nfriction_coulomb = 0.02\narmature = 3e-6",
        1,
    );
    assert_ne!(text, SEED_LEG);
    let file = std::env::temp_dir().join(format!("hexabot-legshow-{}.toml", std::process::id()));
    std::fs::write(&file, text).unwrap();
    let f = file.to_str().unwrap();
    let j = json(&["leg", "show", "--leg", f, "--json"]);
    let joints = j["dynamics"]["joints"].as_array().unwrap();
    assert_eq!(joints.len(), 1);
    let e = &joints[0];
    assert_eq!((e["frame"].as_str(), e["joint"].as_str()), (Some("femur"), Some("q2")));
    assert_eq!(e["friction_viscous"], 0.01);
    assert_eq!(e["friction_viscous_unit"], "N·m·s/rad");
    assert_eq!(e["friction_coulomb"], 0.02);
    assert_eq!(e["friction_coulomb_unit"], "N·m");
    assert_eq!(e["armature"], 3e-6);
    assert_eq!(e["armature_unit"], "kg·m^2");
    let o = run(&["leg", "show", "--leg", f]);
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(
        text.contains("viscous [N·m·s/rad]") && text.contains("armature [kg·m^2]"),
        "{text}"
    );
    assert!(text.contains("0.01") && text.contains("0.000003"), "{text}");
    std::fs::remove_file(&file).ok();
}

#[test]
fn a_leg_without_masses_says_so() {
    let long = concat!(env!("CARGO_MANIFEST_DIR"), "/../../models/long-leg.toml");
    let j = json(&["leg", "show", "--leg", long, "--json"]);
    assert_eq!(j["dynamics"]["inertial"].as_array().unwrap().len(), 0);
    assert_eq!(j["dynamics"]["gravity"][2], -9.81);
    let o = run(&["leg", "show", "--leg", long]);
    assert!(String::from_utf8_lossy(&o.stdout).contains("inertial parameters: none"));
}
