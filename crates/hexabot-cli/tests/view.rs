//! `hexabot view`: the server's routes and refusals over real TCP (the binary on port 0),
//! the JSON API against the seed leg's closed form, the replay loader's contract and
//! bad-input paths, and `--export` (self-contained, atomic).

mod view_fixture;

use std::process::Command;
use view_fixture::*;

/// The API sends f64 through JSON (shortest round-trip form), and the closed form and the
/// DH product differ by a few ulps on ~300 mm: 1e-9 mm.
const FOOT_TOL_MM: f64 = 1e-9;
/// A limit given in degrees and embedded in rad: one to_radians and a shortest round-trip print.
const RAD_TOL: f64 = 1e-12;
/// det J in mm³ is ~1e6; closed form vs the library's factorized form, relative 1e-12.
const DET_REL_TOL: f64 = 1e-12;
/// Replay poses are rounded to 9 decimals (of a mm) before sending (api.rs, REPLAY_DECIMALS);
/// the CSV's angles print in shortest round-trip form: 2e-9 mm.
const REPLAY_FOOT_TOL_MM: f64 = 2e-9;

fn hexabot(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_hexabot")).args(args).output().unwrap()
}

fn foot_of(v: &serde_json::Value) -> [f64; 3] {
    let f = v["foot"].as_array().unwrap();
    [f[0].as_f64().unwrap(), f[1].as_f64().unwrap(), f[2].as_f64().unwrap()]
}

#[test]
fn serves_on_loopback_by_default_and_prints_the_real_port() {
    let s = Server::start(&[]);
    assert!(s.banner.contains("http://127.0.0.1:"), "{}", s.banner);
    let port: u16 = s.addr.rsplit(':').next().unwrap().parse().unwrap();
    assert_ne!(port, 0, "the printed port is the one bound, not 0");
    let (status, head, body) = s.request("GET", "/");
    assert_eq!(status, 200);
    assert!(head.to_ascii_lowercase().contains("content-type: text/html"), "{head}");
    assert!(String::from_utf8_lossy(&body).contains("hexabot view"));
}

#[test]
fn serves_its_assets_and_the_vendored_three_js_byte_for_byte() {
    let s = Server::start(&[]);
    // The vendored three.js, the pages' code, shared module and style, as the files are.
    let assets = [
        ("three.module.min.js", "three"),
        ("app.js", "view"),
        ("boot.js", "view"),
        ("common.js", "view"),
        ("robot.js", "view"),
        ("view.css", "view"),
    ];
    for (name, dir) in assets {
        let file = std::fs::read(format!("{}/assets/{dir}/{name}", env!("CARGO_MANIFEST_DIR"))).unwrap();
        let (status, head, body) = s.request("GET", &format!("/assets/{name}"));
        assert_eq!(status, 200, "{name}");
        let kind = if name.ends_with(".css") {
            "text/css"
        } else {
            "text/javascript"
        };
        assert!(head.to_ascii_lowercase().contains(kind), "{name}: {head}");
        assert!(
            body == file,
            "{name}: served {} bytes, the file has {}",
            body.len(),
            file.len()
        );
    }
}

#[test]
fn fk_api_matches_the_closed_form_and_the_fk_command() {
    let s = Server::start(&[]);
    let q = [0.4, -0.3, 1.1];
    let (status, v) = s.get_json(&format!("/api/fk?q={},{},{}", q[0], q[1], q[2]));
    assert_eq!(status, 200, "{v}");
    assert_eq!(v["length_unit"], "mm");
    let foot = foot_of(&v);
    let want = foot_closed_form(q);
    for i in 0..3 {
        assert!((foot[i] - want[i]).abs() < FOOT_TOL_MM, "{foot:?} vs {want:?}");
    }
    let det = v["det"].as_f64().unwrap();
    assert!((det - det_closed_form(q)).abs() <= DET_REL_TOL * det.abs(), "{det}");
    // The same numbers as `hexabot fk --json`: the page's readout contract.
    let out = hexabot(&["fk", "--json", "--q", "0.4,-0.3,1.1"]);
    let cli: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["foot"], cli["foot"]);
    // Percent-encoded commas are decoded.
    let (status, v2) = s.get_json("/api/fk?q=0.4%2C-0.3%2C1.1");
    assert_eq!(status, 200);
    assert_eq!(v2["foot"], v["foot"]);
}

#[test]
fn fk_api_names_the_singular_locus_and_reports_full_nearness_on_it() {
    let s = Server::start(&[]);
    let (_, v) = s.get_json("/api/fk?q=0.2,0.5,0");
    assert_eq!(v["nearness"], 1.0);
    assert_eq!(v["singularity"]["loci"][0], "knee_straight_or_folded");
    assert_eq!(v["det"], 0.0);
    let (_, far) = s.get_json("/api/fk?q=0.2,0.5,-1.5");
    assert_eq!(far["nearness"], 0.0);
    assert!(far["singularity"]["loci"].as_array().unwrap().is_empty());
}

#[test]
fn model_api_lists_joints_with_slider_ranges() {
    let s = Server::start(&[]);
    let (status, v) = s.get_json("/api/model");
    assert_eq!(status, 200);
    let joints = v["joints"].as_array().unwrap();
    assert_eq!(joints.len(), 3);
    for j in joints {
        assert_eq!(j["unit"], "rad");
        // The seed leg's file has no limits: the sliders span ±π.
        assert_eq!(j["range"][0], -std::f64::consts::PI);
        assert_eq!(j["range"][1], std::f64::consts::PI);
    }
    assert_eq!(v["replay"], false);
    let (status, e) = s.get_json("/api/replay");
    assert_eq!(status, 404);
    assert_eq!(e["error"]["kind"], "no_replay");
}

#[test]
fn a_leg_in_metres_with_a_prismatic_joint_is_served_in_its_units() {
    let leg = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/view_fixture/prismatic-leg.toml");
    let s = Server::start(&["--leg", leg]);
    let (_, m) = s.get_json("/api/model");
    assert_eq!(m["length_unit"], "m");
    assert_eq!(m["det_unit"], "mixed");
    assert_eq!(m["joints"][1]["kind"], "prismatic");
    assert_eq!(m["joints"][1]["unit"], "m");
    assert_eq!(m["joints"][1]["range"], serde_json::json!([0.0, 0.2]));
    let (status, v) = s.get_json("/api/fk?q=0.5,0.1,0.3");
    assert_eq!(status, 200, "{v}");
    let out = hexabot(&["fk", "--json", "--leg", leg, "--q", "0.5,0.1,0.3"]);
    let cli: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["foot"], cli["foot"]);
    // Limits from the file are enforced, in the file's terms.
    let (status, e) = s.get_json("/api/fk?q=2,0.1,0.3");
    assert_eq!(status, 400);
    assert!(
        e["error"]["message"]
            .as_str()
            .unwrap()
            .contains("outside its limits [-1, 1] rad"),
        "{e}"
    );
}

#[test]
fn refuses_unknown_paths_and_any_dot_dot_with_404() {
    let s = Server::start(&[]);
    for path in [
        "/nope",
        "/assets/",
        "/assets/../Cargo.toml",
        "/../../../../etc/passwd",
        "/assets/%2e%2e/%2e%2e/Cargo.toml",
        "/assets/..%2f..%2fCargo.toml",
        "//etc/passwd",
        "/api/fk/../model",
        "/index.html/..",
        "/assets/three.module.min.js.map",
    ] {
        let (status, _, body) = s.request("GET", path);
        assert_eq!(status, 404, "{path}");
        let v: serde_json::Value = serde_json::from_slice(&body).unwrap();
        assert_eq!(v["error"]["kind"], "not_found", "{path}");
    }
    // Still serving after the refusals.
    assert_eq!(s.request("GET", "/api/model").0, 200);
}

#[test]
fn refuses_methods_other_than_get_with_405() {
    let s = Server::start(&[]);
    for (method, path) in [
        ("POST", "/api/model"),
        ("POST", "/api/fk?q=0,0,0"),
        ("PUT", "/"),
        ("DELETE", "/api/replay"),
        ("PATCH", "/assets/app.js"),
    ] {
        let (status, head, _) = s.request(method, path);
        assert_eq!(status, 405, "{method} {path}");
        assert!(head.contains("Allow: GET"), "{head}");
    }
    // A POST with a body is refused too, and the server keeps going.
    let (status, _, _) = s.raw(&format!(
        "POST /api/fk HTTP/1.0\r\nHost: {}\r\nContent-Type: application/json\r\nContent-Length: 13\r\n\r\n{{\"q\":[0,0,0]}}",
        s.addr
    ));
    assert_eq!(status, 405);
    assert_eq!(s.request("GET", "/api/model").0, 200);
}

#[test]
fn refuses_a_foreign_host_header_on_loopback_with_403() {
    let s = Server::start(&[]);
    let (status, _, body) = s.raw("GET /api/model HTTP/1.0\r\nHost: rebinding.example:7878\r\n\r\n");
    assert_eq!(status, 403);
    let v: serde_json::Value = serde_json::from_slice(&body).unwrap();
    assert_eq!(v["error"]["kind"], "forbidden_host");
    let port = s.addr.rsplit(':').next().unwrap();
    let (status, _, _) = s.raw(&format!("GET /api/model HTTP/1.0\r\nHost: localhost:{port}\r\n\r\n"));
    assert_eq!(status, 200);
}

#[test]
fn refuses_an_oversized_request_target_with_414() {
    let s = Server::start(&[]);
    let long = format!("/api/fk?q={}", "1,".repeat(2000));
    let (status, _, body) = s.request("GET", &long);
    assert_eq!(status, 414);
    let v: serde_json::Value = serde_json::from_slice(&body).unwrap();
    assert_eq!(v["error"]["kind"], "uri_too_long");
    assert_eq!(s.request("GET", "/").0, 200);
}

#[test]
fn refuses_bad_fk_parameters_with_400_and_a_json_error() {
    let s = Server::start(&[]);
    for (target, needle) in [
        ("/api/fk", "missing q"),
        ("/api/fk?q=0.1,0.2", "expected 3 joint values"),
        ("/api/fk?q=0.1,abc,0.3", "not a number"),
        ("/api/fk?q=0.1,NaN,0.3", "not a finite number"),
        ("/api/fk?q=0.1,inf,0.3", "not a finite number"),
        ("/api/fk?q=0,0,0&path=/etc/passwd", "unknown parameter"),
        ("/api/fk?q=0,0,0&q=1,1,1", "twice"),
        ("/api/fk?q=%zz", "percent"),
        ("/api/model?file=/etc/passwd", "no query parameters"),
    ] {
        let (status, v) = s.get_json(target);
        assert_eq!(status, 400, "{target}");
        let msg = v["error"]["message"].as_str().unwrap();
        assert!(msg.contains(needle), "{target}: {msg}");
    }
}

#[test]
fn replay_api_precomputes_every_sample_by_the_library() {
    let dir = fresh_dir("view-replay-api");
    write_replay(&dir);
    let s = Server::start(&["--replay", dir.to_str().unwrap()]);
    let (status, v) = s.get_json("/api/replay");
    assert_eq!(status, 200);
    let n = n_samples();
    assert_eq!(v["t"].as_array().unwrap().len(), n);
    assert_eq!(v["series"]["name"], "det_j");
    assert_eq!(v["series"]["unit"], "mm^3");
    let nf = v["frames_per_sample"].as_u64().unwrap() as usize;
    assert_eq!(nf, 4);
    for k in [0, n / 3, n / 2, n - 1] {
        let p = v["poses"][k].as_array().unwrap();
        assert_eq!(p.len(), 12 * nf);
        let foot = [0, 1, 2].map(|i| p[12 * (nf - 1) + i].as_f64().unwrap());
        let want = foot_closed_form(q_of_t(k as f64 * DT));
        for i in 0..3 {
            assert!(
                (foot[i] - want[i]).abs() < REPLAY_FOOT_TOL_MM,
                "sample {k}: {foot:?} vs {want:?}"
            );
        }
    }
    let (_, m) = s.get_json("/api/model");
    assert_eq!(m["replay"], true);
}

/// `/api/replay` of a replay directory `target/tmp/NAME` holding `csv` as samples.csv.
fn replay_of_csv(name: &str, csv: &str) -> serde_json::Value {
    let dir = fresh_dir(name);
    std::fs::write(dir.join("samples.csv"), csv).unwrap();
    let s = Server::start(&["--replay", dir.to_str().unwrap()]);
    let (status, v) = s.get_json("/api/replay");
    assert_eq!(status, 200, "{v}");
    v
}

#[test]
fn replay_without_a_det_column_plots_det_j_computed_from_q_and_reads_degrees() {
    let q = [10.0f64, 40.0, -80.0]; // deg
    let v = replay_of_csv(
        "view-replay-deg",
        &format!(
            "time,q3 [deg],q1 [deg],q2 [deg],note\n0,{},{},{},x\n0.5,{},{},{},y\n",
            q[2], q[0], q[1], q[2], q[0], q[1]
        ),
    );
    assert_eq!(v["series"]["from"], "computed by hexabot from q");
    let q_rad = q.map(f64::to_radians);
    let det = v["series"]["values"][0].as_f64().unwrap();
    assert!((det - det_closed_form(q_rad)).abs() <= DET_REL_TOL * det.abs(), "{det}");
    assert!(v["summary"].is_null());
}

#[test]
fn replay_reads_the_simulate_commands_header() {
    // The header `hexabot simulate` (issue 4) writes, copied from its csv_header("mm"):
    // flags as words, a det_threshold column after det_j.
    let header = "t [s],q1 [rad],q2 [rad],q3 [rad],qd1 [rad/s],qd2 [rad/s],qd3 [rad/s],\
        foot_x [mm],foot_y [mm],foot_z [mm],foot_vx [mm/s],foot_vy [mm/s],foot_vz [mm/s],\
        cmd_x [mm],cmd_y [mm],cmd_z [mm],cmd_vx [mm/s],cmd_vy [mm/s],cmd_vz [mm/s],\
        det_j [mm^3],sigma_min [mm/rad],manipulability [mm^3],det_threshold [mm^3],\
        near_singular,pseudo_inverse,policy_active,scale,damping [mm/rad],stopped,rate_limited";
    let mut csv = format!("{header}\n");
    for k in 0..3 {
        let t = k as f64 * 0.5;
        let q = q_of_t(t);
        csv.push_str(&format!(
            "{t},{},{},{},0,0,0,1,2,3,0,0,0,1,2,3,0,0,0,{},5,6,100000,false,false,false,1,0,false,false\n",
            q[0],
            q[1],
            q[2],
            det_closed_form(q)
        ));
    }
    let v = replay_of_csv("view-replay-simulate", &csv);
    assert_eq!(v["series"]["name"], "det_j");
    assert_eq!(v["series"]["from"], "samples.csv");
    assert_eq!(v["t"].as_array().unwrap().len(), 3);
}

/// Torques and foot errors pass through the view untouched but for the mm ↔ m conversion
/// there and back and the JSON parser's last-ulp float reading: 1e-12 relative.
const PASS_THROUGH_REL_TOL: f64 = 1e-12;

fn close_rel(got: f64, want: f64, tol: f64) -> bool {
    (got - want).abs() <= tol * want.abs().max(1.0)
}

/// The foot (last frame's origin) of sample k of a flattened pose list.
fn pose_foot(poses: &serde_json::Value, k: usize, nf: usize) -> [f64; 3] {
    let p = poses[k].as_array().unwrap();
    [0, 1, 2].map(|i| p[12 * (nf - 1) + i].as_f64().unwrap())
}

/// Sample k of `/api/replay`'s `dynamics` has these torques (N·m) and foot error (mm).
fn assert_torques_and_foot_error(d: &serde_json::Value, k: usize, tau: [f64; 3], foot_error: f64) {
    for (j, want) in tau.into_iter().enumerate() {
        let got = d["tau"][k][j].as_f64().unwrap();
        assert!(
            close_rel(got, want, PASS_THROUGH_REL_TOL),
            "tau{} at {k}: {got} vs {want}",
            j + 1
        );
    }
    let e = d["foot_error"][k].as_f64().unwrap();
    assert!(
        close_rel(e, foot_error, PASS_THROUGH_REL_TOL),
        "foot_error at {k}: {e} vs {foot_error}"
    );
}

#[test]
fn replay_of_a_multibody_run_sends_the_simulated_leg_torques_and_tracking_error() {
    let dir = fresh_dir("view-replay-dynamics");
    write_dynamics_replay(&dir);
    let s = Server::start(&["--replay", dir.to_str().unwrap()]);
    let (status, v) = s.get_json("/api/replay");
    assert_eq!(status, 200, "{v}");
    let d = &v["dynamics"];
    assert!(d.is_object(), "dynamics: {d}");
    let n = dyn_samples();
    let nf = v["frames_per_sample"].as_u64().unwrap() as usize;
    assert_eq!(d["poses"].as_array().unwrap().len(), n);
    assert_eq!(d["tau_units"], serde_json::json!(["N·m", "N·m", "N·m"]));
    assert_eq!(d["foot_error_unit"], "mm");
    for k in [0, n / 4, n / 2, n - 1] {
        let t = k as f64 * DYN_DT;
        // The simulated leg is FK of q_dyn, the reference (the ghost) FK of q.
        let (sim, reference) = (pose_foot(&d["poses"], k, nf), pose_foot(&v["poses"], k, nf));
        let (want_sim, want_ref) = (foot_closed_form(q_dyn_of_t(t)), foot_closed_form(q_of_t(t)));
        for i in 0..3 {
            assert!(
                (sim[i] - want_sim[i]).abs() < REPLAY_FOOT_TOL_MM,
                "sample {k}: {sim:?} vs {want_sim:?}"
            );
            assert!(
                (reference[i] - want_ref[i]).abs() < REPLAY_FOOT_TOL_MM,
                "sample {k}: {reference:?} vs {want_ref:?}"
            );
        }
        let q = d["q"][k].as_array().unwrap();
        for (j, want) in q_dyn_of_t(t).into_iter().enumerate() {
            assert!(
                close_rel(q[j].as_f64().unwrap(), want, PASS_THROUGH_REL_TOL),
                "q_dyn{} at {k}",
                j + 1
            );
        }
        assert_torques_and_foot_error(d, k, tau_of_t(t), foot_error_closed_form(t));
        let det = d["det"][k].as_f64().unwrap();
        let want_det = det_closed_form(q_dyn_of_t(t));
        assert!(
            (det - want_det).abs() <= DET_REL_TOL * want_det.abs(),
            "det at {k}: {det} vs {want_det}"
        );
    }
    // A plain kinematic replay has no dynamics.
    let plain = fresh_dir("view-replay-no-dynamics");
    write_replay(&plain);
    let s = Server::start(&["--replay", plain.to_str().unwrap()]);
    assert!(s.get_json("/api/replay").1["dynamics"].is_null());
}

#[test]
fn replay_reads_a_multibody_run_in_degrees_and_metres_without_torques() {
    let (q, qd) = ([10.0f64, 40.0, -80.0], [12.0f64, 35.0, -70.0]); // deg
    let v = replay_of_csv(
        "view-replay-dynamics-units",
        &format!(
            "t [s],q1 [deg],q2 [deg],q3 [deg],q_dyn1 [deg],q_dyn2 [deg],q_dyn3 [deg],foot_error [m]\n0,{},{},{},{},{},{},0.0125\n",
            q[0], q[1], q[2], qd[0], qd[1], qd[2]
        ),
    );
    let d = &v["dynamics"];
    assert!(d["tau"].is_null(), "{d}");
    // 0.0125 m is 12.5 mm, the seed leg's unit.
    assert!(
        close_rel(d["foot_error"][0].as_f64().unwrap(), 12.5, PASS_THROUGH_REL_TOL),
        "{d}"
    );
    let foot = pose_foot(&d["poses"], 0, 4);
    let want = foot_closed_form(qd.map(f64::to_radians));
    for i in 0..3 {
        assert!((foot[i] - want[i]).abs() < REPLAY_FOOT_TOL_MM, "{foot:?} vs {want:?}");
    }
}

#[test]
fn replay_of_simulates_multibody_output_matches_its_own_dynamic_columns() {
    let dir = fresh_dir("view-replay-simulate-dynamics");
    let out = hexabot(&[
        "simulate",
        "--scenario",
        "seed-a70-servo",
        "--out",
        dir.to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let (headers, rows) = read_walk_csv(&dir);
    let col = |name: &str| {
        headers
            .iter()
            .position(|h| h == name)
            .unwrap_or_else(|| panic!("no {name}"))
    };
    let s = Server::start(&["--replay", dir.to_str().unwrap()]);
    let (status, v) = s.get_json("/api/replay");
    assert_eq!(status, 200);
    let d = &v["dynamics"];
    assert_eq!(
        d["q"].as_array().unwrap().len(),
        rows.len(),
        "4001 samples, under the thinning limit"
    );
    for k in [0, rows.len() / 2, rows.len() - 1] {
        let cell = |name: &str| rows[k][col(name)].parse::<f64>().unwrap();
        // simulate's foot_dyn_* is FK(q_dyn) by the library too; the view's is recomputed
        // from the q_dyn column, to the replay's 1e-9 mm rounding.
        let foot = pose_foot(&d["poses"], k, 4);
        for (i, a) in ["x", "y", "z"].iter().enumerate() {
            assert!(
                (foot[i] - cell(&format!("foot_dyn_{a}"))).abs() < REPLAY_FOOT_TOL_MM,
                "sample {k}: {foot:?}"
            );
        }
        let tau = [1, 2, 3].map(|j| cell(&format!("tau{j}")));
        assert_torques_and_foot_error(d, k, tau, cell("foot_error"));
    }
}

/// How an exported page starts: on three.js, common.js and the data, all inlined.
const EMBEDDED_START: &str = "window.hexabotStart(THREE, view, JSON.parse(text('hexabot-data')))";

/// `hexabot view ARGS… --export FILE`, and the file's text, checked self-contained:
/// three.js, the shared module and style inlined, nothing loaded from anywhere (no script
/// or link with a src/href, no asset route), started on the inlined data.
fn export_self_contained(args: &[&str], file: &std::path::Path) -> String {
    export(args, file);
    let html = std::fs::read_to_string(file).unwrap();
    for needle in ["<script src", "<link", "/assets/", "src=\"http"] {
        assert!(!html.contains(needle), "export contains {needle:?}");
    }
    assert!(html.contains(EMBEDDED_START), "the page starts on the inlined data");
    assert!(html.contains(include_str!("../assets/three/three.module.min.js")));
    assert!(html.contains(include_str!("../assets/view/common.js")));
    assert!(html.contains(include_str!("../assets/view/view.css")));
    html
}

fn export_fails(dir: &std::path::Path, csv: &str, needle: &str) {
    std::fs::write(dir.join("samples.csv"), csv).unwrap();
    let out_file = dir.join("out.html");
    let out = hexabot(&[
        "view",
        "--replay",
        dir.to_str().unwrap(),
        "--export",
        out_file.to_str().unwrap(),
    ]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{csv}: {stderr}");
    assert!(stderr.contains(needle), "{csv}: expected '{needle}' in: {stderr}");
    assert!(stderr.contains("samples.csv"), "message names the file: {stderr}");
    assert!(!out_file.exists(), "no output file after a failure");
}

#[test]
fn bad_replay_files_are_refused_with_the_file_row_column_and_value() {
    let dir = fresh_dir("view-replay-bad");
    export_fails(&dir, "q1 [rad],q2 [rad],q3 [rad]\n0,0,0\n", "no time column");
    export_fails(&dir, "t [s],q1 [rad],q3 [rad]\n0,0,0\n", "no column 'q2'");
    export_fails(&dir, "t [ms],q1,q2,q3\n0,0,0,0\n", "time unit must be s");
    export_fails(&dir, "t [s],q1 [mm],q2,q3\n0,0,0,0\n", "unit 'mm' of a revolute joint");
    export_fails(
        &dir,
        "t [s],q1,q2,q3\n0,0,0,0\n0.1,0,abc,0\n",
        "line 3, column 3 ('q2'): 'abc'",
    );
    export_fails(&dir, "t [s],q1,q2,q3\n0,0,inf,0\n", "'inf' is not a finite number");
    export_fails(&dir, "t [s],q1,q2,q3\n0,0,0,0\n0.2,0,0\n", "line 3");
    export_fails(
        &dir,
        "t [s],q1,q2,q3\n0.5,0,0,0\n0.1,0,0,0\n",
        "before the previous sample",
    );
    export_fails(&dir, "t [s],q1,q2,q3\n", "no samples");
    // A multibody run's columns: q_dyn all or none, tau all or none, units checked.
    export_fails(&dir, "t,q1,q2,q3,q_dyn1,q_dyn2\n0,0,0,0,0,0\n", "no column 'q_dyn3'");
    export_fails(
        &dir,
        "t,q1,q2,q3,q_dyn1,q_dyn2,q_dyn3,tau1,tau3\n0,0,0,0,0,0,0,0,0\n",
        "no 'tau2'",
    );
    export_fails(
        &dir,
        "t,q1,q2,q3,q_dyn1,q_dyn2,q_dyn3 [mm]\n0,0,0,0,0,0,0\n",
        "unit 'mm' of a revolute joint",
    );
    export_fails(
        &dir,
        "t,q1,q2,q3,q_dyn1,q_dyn2,q_dyn3,tau1 [kg],tau2,tau3\n0,0,0,0,0,0,0,0,0,0\n",
        "unit 'kg' of a joint torque",
    );
    export_fails(
        &dir,
        "t,q1,q2,q3,q_dyn1,q_dyn2,q_dyn3,foot_error [deg]\n0,0,0,0,0,0,0,0\n",
        "unit 'deg' of a length",
    );
    export_fails(
        &dir,
        "t,q1,q2,q3,q_dyn1,q_dyn2,q_dyn3,tau1,tau2,tau3\n0,0,0,0,0,0,0,0,nan,0\n",
        "line 2, column 9 ('tau2'): 'nan'",
    );
    let missing = dir.join("missing");
    let out = hexabot(&[
        "view",
        "--replay",
        missing.to_str().unwrap(),
        "--export",
        dir.join("x.html").to_str().unwrap(),
    ]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("cannot read the replay's samples"));
}

#[test]
fn export_needs_a_replay_and_an_existing_directory() {
    let dir = fresh_dir("view-export-args");
    let out = hexabot(&["view", "--export", dir.join("a.html").to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("needs --replay"));
    assert!(!dir.join("a.html").exists());
    write_replay(&dir);
    let target = dir.join("no-such-dir").join("a.html");
    let out = hexabot(&[
        "view",
        "--replay",
        dir.to_str().unwrap(),
        "--export",
        target.to_str().unwrap(),
    ]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("does not exist"));
}

#[test]
fn export_is_one_self_contained_file_written_atomically() {
    let dir = fresh_dir("view-export");
    write_replay(&dir);
    let html = export_self_contained(&["--replay", dir.to_str().unwrap()], &dir.join("replay.html"));
    // summary.json's "</script>" cannot end the data block early.
    assert_eq!(html.matches("</script>").count(), 5, "three, common, data, app, boot");
    // Only the final file is left: no temporary next to it.
    let names: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    assert!(names.iter().all(|n| !n.to_string_lossy().contains(".tmp")), "{names:?}");
}

// ---- The robot view (`hexabot view --robot [FILE]`) ----

/// The robot's feet through the API (f64 in JSON) vs the hand-written FK through the mount:
/// lengths of ~300 mm, a few ulps apart: 1e-9 mm.
const ROBOT_FOOT_TOL_MM: f64 = 1e-9;
/// samples.csv prints feet with 6 decimals (walk.rs) and angles with 9; a 5e-10 rad error
/// on a 300 mm leg moves a foot 1.5e-7 mm, so CSV feet vs FK of CSV angles: 2e-6 mm.
const CSV_FOOT_TOL_MM: f64 = 2e-6;

fn foot3(v: &serde_json::Value) -> [f64; 3] {
    let f = v.as_array().unwrap();
    [f[0].as_f64().unwrap(), f[1].as_f64().unwrap(), f[2].as_f64().unwrap()]
}

fn assert_close3(what: &str, got: [f64; 3], want: [f64; 3], tol: f64) {
    for i in 0..3 {
        assert!(
            (got[i] - want[i]).abs() <= tol,
            "{what}: {got:?} vs {want:?} (tol {tol})"
        );
    }
}

#[test]
fn robot_fk_route_matches_fk_written_by_hand_through_each_mount() {
    let s = Server::start(&["--robot"]);
    assert!(s.banner.contains("robot 'hexabot-default'"), "{}", s.banner);
    let (status, m) = s.get_json("/api/model");
    assert_eq!(status, 200);
    assert_eq!(m["kind"], "robot");
    assert_eq!(m["length_unit"], "mm");
    assert_eq!(m["legs"].as_array().unwrap().len(), 6);
    // The default robot's limits: coxa ±60°, femur −60°…90°, tibia −160°…−20°.
    let r = &m["legs"][0]["joints"][2]["range"];
    assert!((r[0].as_f64().unwrap() - (-160f64).to_radians()).abs() < RAD_TOL, "{r}");
    // Different angles on every leg, the body moved and turned about z.
    let q: Vec<[f64; 3]> = (0..6)
        .map(|k| [0.1 * k as f64 - 0.25, 0.2 + 0.05 * k as f64, -1.2 - 0.1 * k as f64])
        .collect();
    let q_text: Vec<String> = q.iter().flatten().map(|v| v.to_string()).collect();
    let (tx, ty, tz, yaw) = (12.5, -7.0, 4.0, 0.3);
    let (status, v) = s.get_json(&format!(
        "/api/robot/fk?q={}&translate={tx},{ty},{tz}&rpy=0,0,{yaw}",
        q_text.join(",")
    ));
    assert_eq!(status, 200, "{v}");
    for (k, (id, [mx, my], _)) in ROBOT_MOUNTS.iter().enumerate() {
        let leg = &v["legs"][k];
        assert_eq!(leg["id"], *id);
        let want = robot_foot_by_hand(k, q[k], [tx, ty, ROBOT_HEIGHT + tz], yaw);
        assert_close3(id, foot3(&leg["foot"]), want, ROBOT_FOOT_TOL_MM);
        // The last frame is the foot; frames[0] is the leg's base at its hip.
        let frames = leg["frames"].as_array().unwrap();
        let last = frames.last().unwrap().as_array().unwrap();
        let last = [
            last[0].as_f64().unwrap(),
            last[1].as_f64().unwrap(),
            last[2].as_f64().unwrap(),
        ];
        assert_close3(id, last, want, ROBOT_FOOT_TOL_MM);
        let (s_, c) = yaw.sin_cos();
        let hip = [tx + c * mx - s_ * my, ty + s_ * mx + c * my, ROBOT_HEIGHT + tz];
        let base = frames[0].as_array().unwrap();
        let base = [
            base[0].as_f64().unwrap(),
            base[1].as_f64().unwrap(),
            base[2].as_f64().unwrap(),
        ];
        assert_close3(id, base, hip, ROBOT_FOOT_TOL_MM);
    }
    // With these angles the feet are in the air: no support, no margin.
    assert!(v["legs"].as_array().unwrap().iter().all(|l| l["on_ground"] == false));
    assert!(v["margin"].is_null());
}

#[test]
fn robot_pose_route_is_the_body_pose_ik_of_robot_pose_with_the_feet_planted() {
    let s = Server::start(&["--robot"]);
    let (status, v) = s.get_json("/api/robot/pose?translate=10,-5,8&rpy=0.05,-0.04,0.1");
    assert_eq!(status, 200, "{v}");
    let out = hexabot(&[
        "robot",
        "pose",
        "--json",
        "--translate",
        "10,-5,8",
        "--rpy",
        "0.05,-0.04,0.1",
    ]);
    let cli: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    for (k, (id, [mx, my], yaw)) in ROBOT_MOUNTS.iter().enumerate() {
        let leg = &v["legs"][k];
        assert_eq!(
            leg["q"], cli["q"][id],
            "{id}: the same joint angles as `hexabot robot pose`"
        );
        // Planted: each foot at its standing point, 150 mm out from the hip along the
        // mount yaw, on the ground (written by hand from the default robot's numbers).
        let (s_, c) = yaw.to_radians().sin_cos();
        // 1e-9 mm: the IK's round trip on ~300 mm, a few ulps.
        assert_close3(id, foot3(&leg["foot"]), [mx + 150.0 * c, my + 150.0 * s_, 0.0], 1e-9);
        assert_eq!(leg["on_ground"], true);
    }
    // All six feet down, CoM at the body's origin projected: the margin is positive.
    assert!(v["margin"].as_f64().unwrap() > 0.0, "{v}");
    assert_eq!(v["support"].as_array().unwrap().len(), 6);
}

#[test]
fn robot_pose_route_names_every_leg_that_cannot_take_the_pose() {
    let s = Server::start(&["--robot"]);
    // 120 mm to the left: the right legs' feet end up beyond their reach (L2 + L3 =
    // 230 mm from the femur joint), the left legs only fold.
    let (status, e) = s.get_json("/api/robot/pose?translate=0,120,0&rpy=0,0,0");
    assert_eq!(status, 422, "{e}");
    assert_eq!(e["error"]["kind"], "unreachable");
    let ids = |v: &serde_json::Value| -> Vec<String> {
        v.as_array()
            .unwrap()
            .iter()
            .map(|l| l["leg"].as_str().unwrap().to_string())
            .collect()
    };
    assert_eq!(ids(&e["error"]["legs"]), ["rf", "rm", "rr"], "{e}");
    for l in e["error"]["legs"].as_array().unwrap() {
        assert_eq!(l["kind"], "unreachable", "{l}");
        assert!(l["message"].as_str().unwrap().contains("out of reach"), "{l}");
    }
    // The same legs and reasons as `hexabot robot pose --json` reports.
    let out = hexabot(&["robot", "pose", "--json", "--translate", "0,120,0"]);
    assert_eq!(out.status.code(), Some(2));
    let cli: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(e["error"]["legs"], cli["error"]["legs"]);
}

#[test]
fn robot_routes_refuse_bad_parameters_and_the_other_subjects_routes() {
    let s = Server::start(&["--robot"]);
    // Inside every joint's limits (coxa ±60°, femur −60°…90°, tibia −160°…−20°).
    let q18 = ["0,0.2,-1.5"; 6].join(",");
    let q_out = format!("2,{}", &q18[2..]);
    for (target, needle) in [
        ("/api/robot/fk".to_string(), "missing q"),
        ("/api/robot/fk?q=0,0,0".to_string(), "expected 18 joint values"),
        (
            format!("/api/robot/fk?q={q_out}"),
            "leg lf (left front) joint 1 = 2 rad is outside its limits",
        ),
        (format!("/api/robot/fk?q={q18}&translate=1,2"), "translate: expected 3"),
        (
            format!("/api/robot/fk?q={q18}&rpy=a,0,0"),
            "rpy: value 1 ('a') is not a number",
        ),
        (format!("/api/robot/fk?q={q18}&q={q18}"), "q given twice"),
        (format!("/api/robot/fk?q={q18}&leg=lf"), "unknown parameter 'leg=lf'"),
        ("/api/robot/pose?translate=0,0,nan".to_string(), "not a finite number"),
        ("/api/robot/pose?x=1".to_string(), "unknown parameter"),
    ] {
        let (status, e) = s.get_json(&target);
        assert_eq!(status, 400, "{target}: {e}");
        let msg = e["error"]["message"].as_str().unwrap();
        assert!(msg.contains(needle), "{target}: expected '{needle}' in '{msg}'");
    }
    let (status, e) = s.get_json("/api/fk?q=0,0,0");
    assert_eq!(status, 404);
    assert_eq!(e["error"]["kind"], "no_leg");
    assert_eq!(s.request("POST", "/api/robot/pose").0, 405);
    assert_eq!(s.request("GET", "/api/robot/../model").0, 404);
    let (status, _, body) = s.request("GET", "/");
    assert_eq!(status, 200);
    assert!(String::from_utf8_lossy(&body).contains("/assets/robot.js"));
    // A leg view has no robot routes.
    let leg = Server::start(&[]);
    let (status, e) = leg.get_json(&format!("/api/robot/fk?q={q18}"));
    assert_eq!(status, 404);
    assert_eq!(e["error"]["kind"], "no_robot");
}

#[test]
fn robot_and_leg_are_mutually_exclusive_and_a_bad_robot_file_is_refused() {
    let out = hexabot(&["view", "--robot", "--leg", "models/seed-leg.toml"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("cannot be used with"));
    let dir = fresh_dir("view-robot-bad-file");
    let bad = dir.join("robot.toml");
    std::fs::write(&bad, "name = \"x\"\n").unwrap();
    let out = hexabot(&[
        "view",
        "--robot",
        bad.to_str().unwrap(),
        "--export",
        dir.join("a.html").to_str().unwrap(),
    ]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("robot.toml"));
    let out = hexabot(&["view", "--robot", "--export", dir.join("a.html").to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("needs --replay"));
    assert!(!dir.join("a.html").exists());
}

fn cell(headers: &[String], row: &[String], name: &str) -> f64 {
    let c = headers
        .iter()
        .position(|h| h == name)
        .unwrap_or_else(|| panic!("no column {name}"));
    row[c].parse().unwrap()
}

#[test]
fn robot_replay_of_a_walk_is_fk_of_every_sample_through_the_moving_body() {
    let dir = fresh_dir("view-robot-walk");
    let walk = dir.join("walk");
    // Turning while walking, so the body's yaw matters.
    run_walk(&walk, &["--duration", "2", "--speed", "40", "--yaw-rate", "10"]);
    let (headers, rows) = read_walk_csv(&walk);
    let s = Server::start(&["--robot", "--replay", walk.to_str().unwrap()]);
    let (status, m) = s.get_json("/api/model");
    assert_eq!(status, 200);
    assert_eq!(m["replay"], true);
    let (status, r) = s.get_json("/api/replay");
    assert_eq!(status, 200);
    let n = r["t"].as_array().unwrap().len();
    assert_eq!(n, rows.len());
    assert_eq!(r["series"]["name"], "margin");
    assert_eq!(r["series"]["from"], "samples.csv");
    assert_eq!(r["contact_from"], "samples.csv");
    for k in [0, n / 3, n / 2, n - 1] {
        let row = &rows[k];
        let body = [
            cell(&headers, row, "body_x"),
            cell(&headers, row, "body_y"),
            cell(&headers, row, "body_z"),
        ];
        let yaw = cell(&headers, row, "body_yaw");
        let feet = r["feet"][k].as_array().unwrap();
        let contact = r["contact"][k].as_str().unwrap();
        for (l, (id, _, _)) in ROBOT_MOUNTS.iter().enumerate() {
            let q = [1, 2, 3].map(|j| cell(&headers, row, &format!("{id}_q{j}")));
            let got = [0, 1, 2].map(|i| feet[3 * l + i].as_f64().unwrap());
            // The page's feet: FK by hand of the CSV's angles through the moving body.
            assert_close3(
                &format!("sample {k} {id}"),
                got,
                robot_foot_by_hand(l, q, body, yaw),
                ROBOT_FOOT_TOL_MM * 1e3,
            );
            // … and the walk's own feet columns (6 decimals).
            let csv_foot = ["x", "y", "z"].map(|a| cell(&headers, row, &format!("{id}_foot_{a}")));
            assert_close3(&format!("sample {k} {id} vs CSV"), got, csv_foot, CSV_FOOT_TOL_MM);
            let flag = if cell(&headers, row, &format!("{id}_contact")) == 1.0 {
                '1'
            } else {
                '0'
            };
            assert_eq!(contact.chars().nth(l), Some(flag), "sample {k} {id}");
        }
        let margin = r["series"]["values"][k].as_f64().unwrap();
        assert_eq!(margin, cell(&headers, row, "margin"));
    }
    // Some legs swing during a walk.
    assert!(r["contact"]
        .as_array()
        .unwrap()
        .iter()
        .any(|c| c.as_str().unwrap().contains('0')));
}

#[test]
fn robot_replay_export_is_self_contained_and_bad_walk_files_are_refused() {
    let dir = fresh_dir("view-robot-export");
    let walk = dir.join("walk");
    run_walk(&walk, &["--duration", "1"]);
    let html = export_self_contained(&["--robot", "--replay", walk.to_str().unwrap()], &dir.join("walk.html"));
    assert!(html.contains("\"kind\":\"robot\""));
    // A walk replayed as a leg: the message points to --robot.
    let out = hexabot(&[
        "view",
        "--replay",
        walk.to_str().unwrap(),
        "--export",
        dir.join("leg.html").to_str().unwrap(),
    ]);
    assert_eq!(out.status.code(), Some(2));
    assert!(
        String::from_utf8_lossy(&out.stderr).contains("with --robot"),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    // A walk CSV without one joint column, with a bad cell, with a bad contact flag.
    let bad = dir.join("bad");
    std::fs::create_dir_all(&bad).unwrap();
    let text = std::fs::read_to_string(walk.join("samples.csv")).unwrap();
    let header = text.lines().next().unwrap().to_string();
    let second = text.lines().nth(1).unwrap().to_string();
    let col = |name: &str| header.split(',').position(|h| h.starts_with(name)).unwrap();
    let with_cell = |c: usize, v: &str| -> String {
        let mut cells: Vec<&str> = second.split(',').collect();
        cells[c] = v;
        cells.join(",")
    };
    for (csv, needle) in [
        (
            header.replace("lm_q2 [rad]", "lm_qx [rad]"),
            "no column 'lm_q2'".to_string(),
        ),
        (
            format!("{header}\n{}\n", with_cell(col("rr_q3"), "nan")),
            format!("line 2, column {} ('rr_q3'): 'nan'", col("rr_q3") + 1),
        ),
        (
            format!("{header}\n{}\n", with_cell(col("lf_contact"), "2")),
            "'2' is not a contact flag".to_string(),
        ),
        (
            header.replace("body_x [mm]", "body_x [in]"),
            "unit 'in'; expected mm or m".to_string(),
        ),
        (format!("{header}\n"), "no samples".to_string()),
    ] {
        std::fs::write(bad.join("samples.csv"), &csv).unwrap();
        let out_file = bad.join("out.html");
        let out = hexabot(&[
            "view",
            "--robot",
            "--replay",
            bad.to_str().unwrap(),
            "--export",
            out_file.to_str().unwrap(),
        ]);
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{needle}: {stderr}");
        assert!(stderr.contains(&needle), "expected '{needle}' in: {stderr}");
        assert!(stderr.contains("samples.csv"), "{stderr}");
        assert!(!out_file.exists());
    }
}

// ---- Names from files are text, never markup ----

/// A frame name that runs script wherever it is parsed as HTML.
const HOSTILE_NAME: &str = "<img src=x onerror=alert(1)>";

/// The seed leg with its first frame named [`HOSTILE_NAME`], in `dir`.
fn hostile_leg(dir: &std::path::Path) -> std::path::PathBuf {
    let seed = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../../models/seed-leg.toml")).unwrap();
    let leg = seed.replacen("name = \"coxa\"", &format!("name = \"{HOSTILE_NAME}\""), 1);
    assert_ne!(leg, seed);
    let path = dir.join("hostile-leg.toml");
    std::fs::write(&path, leg).unwrap();
    path
}

#[test]
fn names_from_a_leg_file_reach_the_pages_as_text_and_the_export_allows_only_its_own_scripts() {
    let dir = fresh_dir("view-hostile-name");
    let leg = hostile_leg(&dir);
    let s = Server::start(&["--leg", leg.to_str().unwrap()]);
    let (status, m) = s.get_json("/api/model");
    assert_eq!(status, 200);
    assert_eq!(m["frames"][0]["name"], HOSTILE_NAME, "the name is data in the JSON");
    // No served script inserts markup: names go in with textContent / createElement.
    for asset in ["app.js", "common.js", "robot.js", "boot.js"] {
        let (_, _, body) = s.request("GET", &format!("/assets/{asset}"));
        let js = String::from_utf8(body).unwrap();
        for sink in ["innerHTML", "outerHTML", "insertAdjacentHTML", "document.write"] {
            assert!(!js.contains(sink), "{asset} uses {sink}");
        }
    }
    let (_, head, _) = s.request("GET", "/");
    assert!(
        head.contains("Content-Security-Policy: default-src 'self'; script-src 'self';"),
        "{head}"
    );
    // The export: the name only inside the JSON block, escaped; a policy that lets only
    // the export's two inline scripts run (by hash), never inline handlers.
    let replay = dir.join("replay");
    std::fs::create_dir_all(&replay).unwrap();
    write_replay(&replay);
    let html = export_self_contained(
        &["--leg", leg.to_str().unwrap(), "--replay", replay.to_str().unwrap()],
        &dir.join("replay.html"),
    );
    assert!(!html.contains("<img"), "the name reached the export as markup");
    assert!(html.contains("\\u003cimg src=x onerror=alert(1)>"));
    let csp_at = html
        .find("<meta http-equiv=\"Content-Security-Policy\"")
        .expect("the export has a CSP");
    assert!(
        csp_at < html.find("<script").unwrap(),
        "the policy comes before any script"
    );
    let csp = &html[csp_at..csp_at + html[csp_at..].find('>').unwrap()];
    assert!(csp.contains("default-src 'none'"), "{csp}");
    let script_src = csp.split("script-src").nth(1).unwrap().split(';').next().unwrap();
    assert!(!script_src.contains("unsafe"), "{csp}");
    let executable = html.matches("<script>").count() + html.matches("<script type=\"module\">").count();
    assert_eq!(script_src.matches("'sha256-").count(), executable, "{csp}");
}
