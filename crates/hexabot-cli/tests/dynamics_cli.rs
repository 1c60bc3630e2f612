//! `hexabot dynamics` and `hexabot export`: JSON contracts, values against hand-derived
//! closed forms and round trips, the URDF parsed back by urdf-rs to the same FK, and every
//! bad-input path (exit code 2, a message naming file, field and value, no output file).

use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};
use serde_json::Value;
use std::path::PathBuf;
use std::process::{Command, Output};

const BIN: &str = env!("CARGO_BIN_EXE_hexabot");
/// Values printed by serde_json round-trip exactly; the tolerance covers the closed forms'
/// own rounding (N·m ~0.1).
const CLOSED_FORM_TOL: f64 = 1e-12;
/// ABA after RNEA through the JSON interface: rounding of ~100 flops on q̈ ~10 rad/s².
const ROUND_TRIP_TOL: f64 = 1e-9;
/// FK of the parsed URDF (xyz + rpy, printed in shortest round-trip form) against `hexabot fk`
/// (mm in its JSON): rounding of the rpy decomposition, ~1e-15 m, shown in mm.
const URDF_FK_TOL_MM: f64 = 1e-9;

fn run(args: &[&str]) -> Output {
    Command::new(BIN).args(args).output().expect("hexabot runs")
}

fn json_of(args: &[&str]) -> Value {
    let out = run(args);
    assert!(
        out.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).expect("JSON on stdout")
}

fn floats(v: &Value) -> Vec<f64> {
    v.as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect()
}

fn csv(v: &[f64]) -> String {
    v.iter().map(|x| format!("{x:?}")).collect::<Vec<_>>().join(",")
}

fn data(name: &str) -> String {
    format!("{}/tests/data/{name}", env!("CARGO_MANIFEST_DIR"))
}

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("hexabot-dyn-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}

fn expect_bad_input(args: &[&str], needles: &[&str]) {
    let out = run(args);
    assert_eq!(out.status.code(), Some(2), "{args:?} should exit 2");
    let err = String::from_utf8_lossy(&out.stderr);
    for n in needles {
        assert!(err.contains(n), "{args:?}: message {err:?} lacks {n:?}");
    }
}

#[test]
fn inverse_dynamics_json_contract_and_the_stretched_leg_closed_form() {
    let j = json_of(&["dynamics", "--q", "0,0,0", "--qd", "0,0,0", "--qdd", "0,0,0", "--json"]);
    for key in [
        "tau",
        "qdd",
        "mass_matrix",
        "gravity",
        "coriolis",
        "friction",
        "kinetic_energy",
        "potential_energy",
        "units",
    ] {
        assert!(j.get(key).is_some(), "missing {key}");
    }
    assert_eq!(j["mode"], "inverse");
    assert_eq!(j["units"]["tau"], "N·m (N)");
    assert_eq!(j["mass_matrix"].as_array().unwrap().len(), 3);
    // stretched leg at rest: femur joint τ = g0 (m2 L2/2 + m3 (L2 + L3/2)), tibia joint g0 m3 L3/2, coxa 0
    let g0 = 9.81;
    let (m2, m3, l2, l3) = (0.080, 0.040, 0.090, 0.140);
    let want = [0.0, g0 * (m2 * l2 / 2.0 + m3 * (l2 + l3 / 2.0)), g0 * m3 * l3 / 2.0];
    let tau = floats(&j["tau"]);
    for (t, w) in tau.iter().zip(want) {
        assert!((t - w).abs() < CLOSED_FORM_TOL, "τ {tau:?} vs closed form {want:?}");
    }
    // the hip's inertia about the vertical axis with the leg stretched: each box's own I_zz
    // plus m·(distance of its centre from the axis)²
    let m = &j["mass_matrix"][0][0].as_f64().unwrap();
    let box_zz = |mass: f64, lx: f64, ly: f64| mass / 12.0 * (lx * lx + ly * ly);
    // femur and tibia frames have z horizontal (alpha = 90°): about z0 their x–z extents count
    let box_yy = |mass: f64, lx: f64, lz: f64| mass / 12.0 * (lx * lx + lz * lz);
    let hip = box_zz(0.060, 0.050, 0.030)
        + 0.060 * 0.025f64.powi(2)
        + box_yy(0.080, 0.090, 0.030)
        + 0.080 * (0.050 + 0.045f64).powi(2)
        + box_yy(0.040, 0.140, 0.020)
        + 0.040 * (0.050 + 0.090 + 0.070f64).powi(2);
    assert!((m - hip).abs() < CLOSED_FORM_TOL, "M[0][0] = {m}, by hand {hip}");
}

#[test]
fn forward_dynamics_inverts_inverse_dynamics_through_the_command() {
    for leg in [None, Some(data("odd-leg.toml"))] {
        let mut base: Vec<String> = vec![];
        if let Some(l) = &leg {
            base = vec!["--leg".into(), l.clone()];
        }
        let q = "0.4,0.01,-1.1";
        let qd = "1.5,-0.05,2.0";
        let qdd = [3.0, -0.7, 8.0];
        let mut a: Vec<&str> = vec!["dynamics", "--q", q, "--qd", qd];
        let qdd_s = csv(&qdd);
        a.extend(["--qdd", &qdd_s, "--json"]);
        a.extend(base.iter().map(String::as_str));
        let inv = json_of(&a);
        let tau = csv(&floats(&inv["tau"]));
        let mut b: Vec<&str> = vec!["dynamics", "--q", q, "--qd", qd, "--tau", &tau, "--json"];
        b.extend(base.iter().map(String::as_str));
        let fwd = json_of(&b);
        assert_eq!(fwd["mode"], "forward");
        let back = floats(&fwd["qdd"]);
        for (x, w) in back.iter().zip(qdd) {
            assert!(
                (x - w).abs() < ROUND_TRIP_TOL * (1.0 + w.abs()),
                "{leg:?}: q̈ {back:?} vs {qdd:?}"
            );
        }
    }
}

#[test]
fn degrees_are_converted_for_positions_speeds_and_accelerations() {
    let rad = json_of(&[
        "dynamics",
        "--q",
        "0.5,0.3,-1.9",
        "--qd",
        "1,2,-1",
        "--qdd",
        "0.5,0,1",
        "--json",
    ]);
    let d = |x: f64| x.to_degrees().to_string();
    let (q, qd, qdd) = (
        [d(0.5), d(0.3), d(-1.9)].join(","),
        [d(1.0), d(2.0), d(-1.0)].join(","),
        [d(0.5), d(0.0), d(1.0)].join(","),
    );
    let deg = json_of(&["dynamics", "--q", &q, "--qd", &qd, "--qdd", &qdd, "--deg", "--json"]);
    for (a, b) in floats(&rad["tau"]).iter().zip(floats(&deg["tau"])) {
        assert!((a - b).abs() < CLOSED_FORM_TOL);
    }
}

#[test]
fn dynamics_bad_input_exits_2_with_a_message() {
    expect_bad_input(
        &["dynamics", "--q", "0,0", "--qd", "0,0,0", "--qdd", "0,0,0"],
        &["--q", "expected 3", "got 2"],
    );
    expect_bad_input(
        &["dynamics", "--q", "0,0,0", "--qd", "0,x,0", "--qdd", "0,0,0"],
        &["--qd", "'x'"],
    );
    expect_bad_input(
        &["dynamics", "--q", "0,0,0", "--qd", "0,0,0", "--tau", "0,inf,0"],
        &["--tau", "finite"],
    );
    expect_bad_input(&["dynamics", "--q", "0,0,0", "--qd", "0,0,0"], &["--qdd", "--tau"]);
    expect_bad_input(
        &[
            "dynamics", "--q", "0,0,0", "--qd", "0,0,0", "--qdd", "0,0,0", "--tau", "0,0,0",
        ],
        &["cannot be used with"],
    );
    expect_bad_input(
        &["dynamics", "--q", "0,0,0", "--qd", "1e200,0,0", "--qdd", "0,0,0"],
        &["not finite", "too large"],
    );
    // --json errors are JSON on stdout
    let out = run(&["dynamics", "--q", "0,0", "--qd", "0,0,0", "--qdd", "0,0,0", "--json"]);
    assert_eq!(out.status.code(), Some(2));
    let j: Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(j["error"]["kind"], "bad_input");
}

fn leg_variant(name: &str, edit: impl Fn(String) -> String) -> String {
    let seed = std::fs::read_to_string(format!("{}/../../models/seed-leg.toml", env!("CARGO_MANIFEST_DIR"))).unwrap();
    let path = scratch(name);
    std::fs::write(&path, edit(seed)).unwrap();
    path.display().to_string()
}

#[test]
fn leg_file_inertia_errors_name_file_frame_and_field() {
    let args = |leg: &str| -> Vec<String> {
        [
            "dynamics", "--leg", leg, "--q", "0,0,0", "--qd", "0,0,0", "--qdd", "0,0,0",
        ]
        .iter()
        .map(|s| s.to_string())
        .collect()
    };
    let check = |leg: String, needles: &[&str]| {
        let a = args(&leg);
        let a: Vec<&str> = a.iter().map(String::as_str).collect();
        let mut n = vec![leg.as_str()];
        n.extend_from_slice(needles);
        expect_bad_input(&a, &n);
    };
    check(
        leg_variant("neg-mass.toml", |s| s.replacen("mass = 80.0", "mass = -80.0", 1)),
        &["frame 2 ('femur')", "mass = -80", "g"],
    );
    check(
        leg_variant("no-com.toml", |s| {
            s.replacen("com = [45.0, 0.0, 0.0]    # mm, in frame 2: half of L2\n", "", 1)
        }),
        &["frame 2 ('femur')", "needs com"],
    );
    check(
        leg_variant("triangle.toml", |s| {
            s.replacen(
                "box = [90.0, 20.0, 30.0]",
                "inertia = [100.0, 100.0, 300.0, 0.0, 0.0, 0.0]",
                1,
            )
        }),
        &["frame 2 ('femur')", "inertia", "triangle"],
    );
    check(
        leg_variant("both.toml", |s| {
            s.replacen(
                "box = [90.0, 20.0, 30.0]",
                "box = [90.0, 20.0, 30.0]\ninertia = [1.0, 1.0, 1.0, 0.0, 0.0, 0.0]",
                1,
            )
        }),
        &["either inertia or box"],
    );
    check(
        leg_variant("fixed-armature.toml", |s| {
            s.replace(
                "d = 140.0                 # L3: tibia length",
                "d = 140.0\narmature = 0.001",
            )
        }),
        &["frame 4 ('foot')", "armature", "fixed"],
    );
    check(
        leg_variant("bad-gravity.toml", |s| {
            s.replace("gravity = [0.0, 0.0, -9.81]", "gravity = [0.0, 0.0, nan]")
        }),
        &["gravity", "not finite"],
    );
    check(
        leg_variant("unknown.toml", |s| s.replacen("mass = 80.0", "weight = 80.0", 1)),
        &["unknown field", "weight"],
    );
    // a kinematics-only leg (no masses) has no dynamics: the message says which joint
    let kin = leg_variant("kinematic.toml", |s| {
        s.lines()
            .filter(|l| !l.starts_with("mass") && !l.starts_with("com") && !l.starts_with("box"))
            .collect::<Vec<_>>()
            .join("\n")
    });
    check(kin, &["joint 1 ('coxa')", "no inertia", "armature"]);
}

/// URDF semantics, independent of hexabot's DH code: child_from_parent =
/// origin(xyz, rpy = Rz·Ry·Rx) · rotation (or translation) q about/along the axis.
fn urdf_frames(robot: &urdf_rs::Robot, q: &[f64]) -> Vec<(String, Vector3<f64>)> {
    let mut pose = Isometry3::identity();
    let mut j = 0;
    let mut out = vec![];
    for joint in &robot.joints {
        let o = &joint.origin;
        let rpy = o.rpy;
        let origin = Isometry3::from_parts(
            Translation3::new(o.xyz[0], o.xyz[1], o.xyz[2]),
            UnitQuaternion::from_euler_angles(rpy[0], rpy[1], rpy[2]),
        );
        let axis = Vector3::new(joint.axis.xyz[0], joint.axis.xyz[1], joint.axis.xyz[2]);
        let motion = match joint.joint_type {
            urdf_rs::JointType::Revolute | urdf_rs::JointType::Continuous => {
                j += 1;
                Isometry3::rotation(axis * q[j - 1])
            }
            urdf_rs::JointType::Prismatic => {
                j += 1;
                Isometry3::translation(axis.x * q[j - 1], axis.y * q[j - 1], axis.z * q[j - 1])
            }
            _ => Isometry3::identity(),
        };
        pose = pose * origin * motion;
        out.push((joint.child.link.clone(), pose.translation.vector));
    }
    out
}

#[test]
fn exported_urdf_parses_back_to_the_same_fk() {
    for (leg, q) in [
        (None, vec![0.3, -0.8, 1.9]),
        (None, vec![-2.0, 0.4, -1.1]),
        (Some(data("odd-leg.toml")), vec![0.7, 0.015, -2.2]),
    ] {
        let out = scratch("leg.urdf");
        let out_s = out.display().to_string();
        let mut args = vec!["export", "--format", "urdf", "--out", out_s.as_str()];
        if let Some(l) = &leg {
            args.extend(["--leg", l.as_str()]);
        }
        let status = run(&args);
        assert!(status.status.success(), "{}", String::from_utf8_lossy(&status.stderr));
        let robot = urdf_rs::read_file(&out).expect("urdf-rs parses the export");
        // inertials survive: the femur (or slider) mass in kg
        assert!(robot.links.iter().any(|l| l.inertial.mass.value > 0.0));
        let q_s = csv(&q);
        let mut fk_args = vec!["fk", "--q", q_s.as_str(), "--json"];
        if let Some(l) = &leg {
            fk_args.extend(["--leg", l.as_str()]);
        }
        let fk = json_of(&fk_args);
        let scale = if fk["length_unit"] == "mm" { 1e3 } else { 1.0 };
        let frames = urdf_frames(&robot, &q);
        for f in fk["frames"].as_array().unwrap() {
            let name = f["name"].as_str().unwrap();
            let want = floats(&f["origin"]);
            let got = frames.iter().find(|(n, _)| n == name).expect("link per frame").1 * scale;
            let err = (0..3).map(|k| (got[k] - want[k]).abs()).fold(0.0, f64::max);
            assert!(err < URDF_FK_TOL_MM, "{leg:?} frame {name}: URDF {got} vs fk {want:?}");
        }
    }
}

#[test]
fn export_writes_mjcf_with_servos_and_rejects_bad_servo_numbers() {
    let out = run(&["export", "--format", "mjcf"]);
    assert!(out.status.success());
    let text = String::from_utf8(out.stdout).unwrap();
    for needle in [
        r#"<position name="femur_servo" joint="femur" kp="8" kv="0.15" forcerange="-1.5 1.5"/>"#,
        r#"gravity="0 0 -9.81""#,
        r#"fullinertia="#,
    ] {
        assert!(text.contains(needle), "MJCF lacks {needle}");
    }
    let path = scratch("bad.xml");
    let p = path.display().to_string();
    expect_bad_input(
        &["export", "--format", "mjcf", "--torque-limit", "0", "--out", &p],
        &["--torque-limit", "> 0"],
    );
    assert!(!path.exists(), "no file after a failure");
    expect_bad_input(
        &["export", "--format", "urdf", "--leg", "/nonexistent.toml", "--out", &p],
        &["/nonexistent.toml"],
    );
    assert!(!path.exists());
}

/// Sums and products of a few numbers of ~100 mm in float64.
const ROBOT_FK_TOL_MM: f64 = 1e-9;

#[test]
fn export_robot_writes_the_floor_servos_pairs_and_standing_keyframe() {
    let out = run(&["export", "--robot", "--format", "mjcf"]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let text = String::from_utf8(out.stdout).unwrap();
    for needle in [
        r#"<freejoint name="root"/>"#,
        r#"<geom name="floor" type="plane""#,
        r#"<pair name="lf_foot_floor" geom1="lf_foot" geom2="floor" condim="3" solref="0.004 1" friction="1 1 0.005 0.0001 0.0001"/>"#,
        // the robot file's [servo]: 8 N·m/rad, 0.15 N·m·s/rad, 1.5 N·m; ctrlrange the coxa's ±60°
        r#"<position name="rr_coxa_servo" joint="rr_coxa" kp="8" kv="0.15" forcerange="-1.5 1.5" ctrlrange="-1.0471975511965976 1.0471975511965976"/>"#,
        r#"<key name="standing" qpos="0 0 0.1075"#, // 100 mm + the 7.5 mm foot sphere (to rounding)
    ] {
        assert!(text.contains(needle), "robot MJCF lacks {needle}");
    }
    let weak = run(&[
        "export",
        "--robot",
        "--format",
        "mjcf",
        "--torque-limit",
        "0.05",
        "--friction",
        "0.6",
    ]);
    let text = String::from_utf8(weak.stdout).unwrap();
    assert!(text.contains(r#"forcerange="-0.05 0.05""#) && text.contains(r#"friction="0.6 0.6 "#));
    let urdf = run(&["export", "--robot", "--format", "urdf"]);
    let robot = urdf_rs::read_from_string(&String::from_utf8(urdf.stdout).unwrap()).unwrap();
    assert_eq!(
        robot
            .joints
            .iter()
            .filter(|j| j.name.ends_with("_joint") && j.name.contains("_coxa"))
            .count(),
        6
    );
}

#[test]
fn export_robot_refuses_bad_servo_friction_and_a_body_the_legs_outweigh() {
    let path = scratch("bad-robot.xml");
    let p = path.display().to_string();
    expect_bad_input(
        &["export", "--robot", "--format", "mjcf", "--friction", "-1", "--out", &p],
        &["--friction", "-1", "≥ 0"],
    );
    expect_bad_input(
        &[
            "export",
            "--robot",
            "--leg",
            &data("odd-leg.toml"),
            "--format",
            "mjcf",
            "--out",
            &p,
        ],
        &["--leg", "--robot"],
    );
    let robot_text =
        std::fs::read_to_string(format!("{}/../../models/hexabot.toml", env!("CARGO_MANIFEST_DIR"))).unwrap();
    let write = |name: &str, text: &str| {
        let f = scratch(name);
        std::fs::write(&f, text).unwrap();
        f.display().to_string()
    };
    let servo = write(
        "servo.toml",
        &robot_text.replace("torque_limit_nm = 1.5", "torque_limit_nm = -2"),
    );
    expect_bad_input(
        &["export", "--robot", &servo, "--format", "mjcf", "--out", &p],
        &["servo.toml", "servo.torque_limit_nm", "-2", "N·m"],
    );
    // the legs' links weigh 1.08 kg: a whole robot of 1 kg leaves the body nothing
    let light = write("light.toml", &robot_text.replace("mass_kg = 1.5", "mass_kg = 1.0"));
    expect_bad_input(
        &["export", "--robot", &light, "--format", "urdf", "--out", &p],
        &["light.toml", "1 kg", "1.08"],
    );
    let thin = write("thin.toml", &robot_text.replace("thickness = 40.0", "thickness = 0.0"));
    expect_bad_input(&["robot", "show", &thin], &["thin.toml", "body.thickness", "0 mm"]);
    assert!(!path.exists(), "no file after a failure");
}

#[test]
fn robot_fk_standing_puts_the_feet_on_the_ground_and_the_com_at_the_files_point() {
    let fk = json_of(&["robot", "fk", "--json"]);
    assert_eq!(fk["length_unit"], "mm");
    assert_eq!(fk["mass"].as_f64().unwrap(), 1.5);
    // the file's com (0, 0, 0) in the body frame, the body 100 mm above the world origin
    let com = floats(&fk["com_in_world"]);
    for (got, want) in com.iter().zip([0.0, 0.0, 100.0]) {
        assert!((got - want).abs() < ROBOT_FK_TOL_MM, "com {com:?}");
    }
    for leg in ["lf", "lm", "lr", "rf", "rm", "rr"] {
        let frames = fk["legs"][leg].as_array().unwrap();
        assert_eq!(frames.len(), 5, "base and four DH frames");
        let foot = floats(&frames[4]["origin"]);
        assert!(foot[2].abs() < ROBOT_FK_TOL_MM, "{leg} foot {foot:?}");
    }
    expect_bad_input(&["robot", "fk", "--q", "0,0,0"], &["--q", "18", "got 3"]);
    expect_bad_input(&["robot", "fk", "--stance", "lf,xx,rm"], &["--stance", "'xx'"]);
    expect_bad_input(
        &["robot", "fk", "--stance", "lf,rr"],
        &["--stance lf,rr", "2 stance feet"],
    );
    expect_bad_input(
        &["robot", "fk", "--q", &["0"; 18].join(",")],
        &["--q", "lf", "joint 3", "limits"],
    );
}
