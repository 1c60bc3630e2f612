//! Numbers at the edge of the range (`docs/conventions.md`, "Numeric domain"): finite
//! values whose computation would overflow are refused before any work, exit 2, with the
//! flag or file, the field, the value and the bound in the message; nothing hangs and no
//! NaN or inf reaches an output.

mod view_fixture;

use std::io::{Read, Write};
use std::net::TcpStream;
use std::path::PathBuf;
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};
use view_fixture::Server;

/// Longest a refused command may take (a debug build on a loaded machine); before the fix
/// `jacobian` and `singularity` never returned.
const DEADLINE: Duration = Duration::from_secs(60);
/// Batch and single `fk` at |q| = 10⁶ rad: the angle sums round at 10⁶·2⁻⁵³ rad, times a
/// lever of 280 mm, plus the shortest round-trip printing: 1e-6 mm.
const EDGE_TOL_MM: f64 = 1e-6;

/// Run `hexabot ARGS` and kill it after [`DEADLINE`] (a hang fails the test, not the suite).
fn hexabot(args: &[&str]) -> Output {
    let mut child = Command::new(env!("CARGO_BIN_EXE_hexabot"))
        .args(args)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let start = Instant::now();
    while child.try_wait().unwrap().is_none() {
        if start.elapsed() > DEADLINE {
            child.kill().unwrap();
            panic!("hexabot {args:?} still running after {DEADLINE:?}");
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    child.wait_with_output().unwrap()
}

/// Exit 2, nothing on stdout, and a message holding every one of `needles`.
fn assert_refused(out: &Output, needles: &[&str]) {
    let stderr = String::from_utf8_lossy(&out.stderr);
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert_eq!(out.status.code(), Some(2), "stderr: {stderr}\nstdout: {stdout}");
    assert!(stdout.is_empty(), "printed before refusing: {stdout}");
    for n in needles {
        assert!(stderr.contains(n), "no '{n}' in: {stderr}");
    }
    assert!(!stderr.to_lowercase().contains("nan"), "{stderr}");
}

fn scratch(name: &str) -> PathBuf {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("edge_of_range");
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}

#[test]
fn fk_of_joint_values_beyond_the_domain_is_refused_not_nan() {
    let out = hexabot(&["fk", "--q", "1e308,1e308,1e308"]);
    assert_refused(&out, &["--q", "joint 1", "coxa", "1e308 rad", "|q| ≤ 1e6 rad"]);
    // the same in degrees: the bound in the unit typed
    let out = hexabot(&["fk", "--deg", "--q", "0,1e300,0"]);
    assert_refused(&out, &["--q", "joint 2", "1e300 deg", "|q| ≤ 5.72957795"]);
}

#[test]
fn jacobian_and_singularity_beyond_the_domain_exit_2_instead_of_hanging() {
    let out = hexabot(&["jacobian", "--q", "1e308,1e308,1e308"]);
    assert_refused(&out, &["--q", "joint 1", "|q| ≤ 1e6 rad"]);
    let out = hexabot(&["singularity", "--q", "1e308,1e308,1e308"]);
    assert_refused(&out, &["--q", "joint 1", "|q| ≤ 1e6 rad"]);
}

#[test]
fn a_leg_file_with_lengths_near_1e308_is_refused() {
    let leg = scratch("huge-leg.toml");
    let seed = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../../models/seed-leg.toml")).unwrap();
    let huge: String = seed
        .lines()
        .map(|l| {
            if l.trim_start().starts_with("d = 90") {
                "d = 1e300"
            } else {
                l
            }
        })
        .collect::<Vec<_>>()
        .join("\n");
    assert_ne!(huge, seed, "the fixture changed the femur length");
    std::fs::write(&leg, huge).unwrap();
    let leg = leg.to_str().unwrap();
    for cmd in ["fk", "jacobian", "singularity"] {
        let out = hexabot(&[cmd, "--leg", leg, "--q", "0,0,0"]);
        assert_refused(&out, &["huge-leg.toml", "frame 3", "tibia", "|d| ≤ 1e6 m"]);
    }
}

#[test]
fn dynamics_with_a_torque_beyond_the_domain_is_refused_not_nan() {
    let out = hexabot(&["dynamics", "--q", "0,0.3,-1.2", "--qd", "0,0,0", "--tau", "1e308,0,0"]);
    assert_refused(&out, &["--tau", "joint 1", "1e308 N·m", "|tau| ≤ 1e6 N·m"]);
    let out = hexabot(&["dynamics", "--q", "0,0.3,-1.2", "--qd", "0,1e308,0", "--qdd", "0,0,0"]);
    assert_refused(&out, &["--qd", "joint 2", "1e308 rad/s", "|qd| ≤ 1e6 rad/s"]);
}

#[test]
fn ik_with_a_seed_beyond_the_domain_is_refused_not_residual_nan() {
    for method in ["analytic", "lm", "newton", "gradient"] {
        let out = hexabot(&[
            "ik",
            "--method",
            method,
            "--target",
            "150,50,-80",
            "--seed",
            "1e308,0,0",
        ]);
        assert_refused(&out, &["--seed", "joint 1", "|q| ≤ 1e6 rad"]);
    }
}

#[test]
fn ik_of_a_target_beyond_the_domain_names_the_bound_not_distance_0() {
    let out = hexabot(&["ik", "--target", "1e200,0,0"]);
    assert_refused(&out, &["--target", "X = 1e200 mm", "|x| ≤ 1e9 mm"]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(!stderr.contains("distance 0"), "{stderr}");
}

#[test]
fn ik_input_with_targets_near_1e300_is_refused_before_writing() {
    let input = scratch("far-targets.csv");
    let mut text = String::from("x,y,z\n");
    for i in 0..50 {
        text += &format!("{},{},{}\n", 100.0 + i as f64, 20.0, -80.0);
    }
    text += "1e300,-1e300,1e300\n";
    std::fs::write(&input, text).unwrap();
    let out_csv = scratch("far-targets-out.csv");
    let _ = std::fs::remove_file(&out_csv);
    let out = hexabot(&[
        "ik",
        "--method",
        "lm",
        "--input",
        input.to_str().unwrap(),
        "--out",
        out_csv.to_str().unwrap(),
    ]);
    assert_refused(
        &out,
        &["far-targets.csv", "line 52", "column x", "1e300 mm", "|x| ≤ 1e9 mm"],
    );
    assert!(!out_csv.exists(), "an output was written");
}

#[test]
fn batch_fk_refuses_what_single_fk_refuses_and_agrees_inside_the_domain() {
    // before: at q = (0, 1e20, 0.5) the batch and single paths differed by 62 mm
    let input = scratch("edge-rows.csv");
    std::fs::write(&input, "q1 [rad],q2 [rad],q3 [rad]\n0,0.3,-1\n0,1e20,0.5\n").unwrap();
    let out = hexabot(&["fk", "--input", input.to_str().unwrap()]);
    assert_refused(
        &out,
        &["edge-rows.csv", "data row 2", "q2", "1e20 rad", "|q| ≤ 1e6 rad"],
    );
    let single = hexabot(&["fk", "--q", "0,1e20,0.5"]);
    assert_refused(&single, &["--q", "joint 2", "|q| ≤ 1e6 rad"]);

    // inside: the batch row and the single call agree to rounding at |q| = 1e6 rad
    let q = "1e6,-1e6,999999.5";
    std::fs::write(&input, format!("q1 [rad],q2 [rad],q3 [rad]\n{q}\n")).unwrap();
    let batch = hexabot(&["fk", "--input", input.to_str().unwrap()]);
    assert_eq!(
        batch.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&batch.stderr)
    );
    let text = String::from_utf8(batch.stdout).unwrap();
    let row: Vec<f64> = text
        .lines()
        .nth(1)
        .unwrap()
        .split(',')
        .map(|v| v.parse().unwrap())
        .collect();
    let single = hexabot(&["fk", "--json", "--q", q]);
    assert_eq!(
        single.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&single.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&single.stdout).unwrap();
    for (k, b) in row.iter().enumerate() {
        let s = v["foot"][k].as_f64().unwrap();
        assert!((s - b).abs() < EDGE_TOL_MM, "axis {k}: single {s} mm, batch {b} mm");
    }
}

#[test]
fn view_api_fk_beyond_the_domain_answers_400_and_keeps_serving() {
    // before: the request never returned, and the server served nobody after it
    let server = Server::start(&[]);
    let get = |target: &str| -> (u16, String) {
        let mut s = TcpStream::connect(&server.addr).unwrap();
        s.set_read_timeout(Some(DEADLINE)).unwrap();
        write!(s, "GET {target} HTTP/1.0\r\nHost: {}\r\n\r\n", server.addr).unwrap();
        let mut buf = Vec::new();
        s.read_to_end(&mut buf).expect("an answer before the deadline");
        let text = String::from_utf8_lossy(&buf).to_string();
        let status = text.split(' ').nth(1).unwrap().parse().unwrap();
        (status, text)
    };
    let (status, text) = get("/api/fk?q=1e308,1e308,1e308");
    assert_eq!(status, 400, "{text}");
    assert!(text.contains("bad_input") && text.contains("1e6 rad"), "{text}");
    let (status, text) = get("/api/fk?q=0,0.3,-1");
    assert_eq!(status, 200, "{text}");
}
