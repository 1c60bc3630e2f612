//! Shared by the view tests: a replay directory generated from a known joint trajectory,
//! the seed leg's foot by its closed form written out here by hand (independent of the
//! library's DH product), and a running `hexabot view` that is killed on drop.

#![allow(dead_code)] // each test file uses part of this module

use std::io::{BufRead, BufReader, Read, Write};
use std::net::TcpStream;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};

/// Seed leg lengths, mm (docs/conventions.md, "The seed leg").
pub const R0: f64 = 20.0;
pub const L1: f64 = 50.0;
pub const L2: f64 = 90.0;
pub const L3: f64 = 140.0;

/// Angular frequency of the fixture trajectory, rad/s (the seed's ω = π/2).
pub const OMEGA: f64 = std::f64::consts::FRAC_PI_2;
/// Fixture duration, s, and time step, s: the seed scenario's 4 s at 1 ms.
pub const DURATION: f64 = 4.0;
pub const DT: f64 = 1e-3;

/// The fixture's joint trajectory, rad: the seed's start (30°, 20°, −110°) plus smooth
/// motions of every joint.
pub fn q_of_t(t: f64) -> [f64; 3] {
    [
        30f64.to_radians() + 0.5 * (OMEGA * t).sin(),
        20f64.to_radians() + 0.3 * (2.0 * OMEGA * t).sin(),
        (-110f64).to_radians() + 0.8 * (1.0 - (OMEGA * t).cos()),
    ]
}

/// Foot of the seed leg in frame 0, mm, by the closed form
/// p = (c1·rho, s1·rho, r0 + L2 s2 + L3 s23), rho = L1 + L2 c2 + L3 c23.
pub fn foot_closed_form(q: [f64; 3]) -> [f64; 3] {
    let rho = L1 + L2 * q[1].cos() + L3 * (q[1] + q[2]).cos();
    [
        q[0].cos() * rho,
        q[0].sin() * rho,
        R0 + L2 * q[1].sin() + L3 * (q[1] + q[2]).sin(),
    ]
}

/// det J of the seed leg, mm³: −L2·L3·sin q3·rho.
pub fn det_closed_form(q: [f64; 3]) -> f64 {
    let rho = L1 + L2 * q[1].cos() + L3 * (q[1] + q[2]).cos();
    -L2 * L3 * q[2].sin() * rho
}

/// Number of samples of the fixture.
pub fn n_samples() -> usize {
    (DURATION / DT).round() as usize + 1
}

/// A fresh empty directory `target/tmp/NAME` (each test uses its own NAME).
pub fn fresh_dir(name: &str) -> PathBuf {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(name);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// Write a `simulate`-like output dir: samples.csv with units in the headers (angles,
/// rates, the foot from the library's FK, det J) and a summary.json.
pub fn write_replay(dir: &Path) {
    let leg = hexabot::LegModel::seed_default();
    let mut csv = String::from("t [s],q1 [rad],q2 [rad],q3 [rad],qd1 [rad/s],qd2 [rad/s],qd3 [rad/s],foot_x [mm],foot_y [mm],foot_z [mm],det_j [mm^3]\n");
    for k in 0..n_samples() {
        let t = k as f64 * DT;
        let q = q_of_t(t);
        let qd = [
            0.5 * OMEGA * (OMEGA * t).cos(),
            0.6 * OMEGA * (2.0 * OMEGA * t).cos(),
            0.8 * OMEGA * (OMEGA * t).sin(),
        ];
        let foot = hexabot::kinematics::fk::foot_position(&leg, &q).unwrap() * 1e3;
        let det = det_closed_form(q);
        csv.push_str(&format!(
            "{t},{},{},{},{},{},{},{},{},{},{det}\n",
            q[0], q[1], q[2], qd[0], qd[1], qd[2], foot.x, foot.y, foot.z
        ));
    }
    std::fs::write(dir.join("samples.csv"), csv).unwrap();
    std::fs::write(
        dir.join("summary.json"),
        "{\"fixture\": \"view tests\", \"note\": \"</script><b>escaped</b>\"}\n",
    )
    .unwrap();
}

/// A multibody replay's duration, s, and time step, s: short, the page plays it quickly.
pub const DYN_DURATION: f64 = 2.0;
pub const DYN_DT: f64 = 0.01;
/// Largest offset of the simulated joints from the reference, rad: ~40 mm at the foot,
/// plainly visible beside the ghost.
pub const DYN_OFFSET: [f64; 3] = [0.05, 0.25, -0.2];

/// Samples of the multibody fixture.
pub fn dyn_samples() -> usize {
    (DYN_DURATION / DYN_DT).round() as usize + 1
}

/// The multibody fixture's simulated joints, rad: the reference `q_of_t` plus an offset
/// between 0 and `DYN_OFFSET`.
pub fn q_dyn_of_t(t: f64) -> [f64; 3] {
    let q = q_of_t(t);
    let k = 0.5 + 0.5 * (OMEGA * t).sin();
    [0, 1, 2].map(|j| q[j] + k * DYN_OFFSET[j])
}

/// The multibody fixture's joint torques, N·m: smooth functions of t of a servo's size.
pub fn tau_of_t(t: f64) -> [f64; 3] {
    [0.01 * (OMEGA * t).sin(), 0.08 + 0.02 * (OMEGA * t).cos(), -0.015 * t]
}

/// |closed form(q_dyn) − closed form(q)|, mm: the fixture's foot tracking error.
pub fn foot_error_closed_form(t: f64) -> f64 {
    let (a, b) = (foot_closed_form(q_dyn_of_t(t)), foot_closed_form(q_of_t(t)));
    ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt()
}

/// Write a multibody `simulate`-like output dir (the columns of a `[dynamics]` run that
/// the view reads, in simulate's header form and units) for the seed leg.
pub fn write_dynamics_replay(dir: &Path) {
    let mut csv = String::from(
        "t [s],q1 [rad],q2 [rad],q3 [rad],det_j [mm^3],q_dyn1 [rad],q_dyn2 [rad],q_dyn3 [rad],\
         qd_dyn1 [rad/s],qd_dyn2 [rad/s],qd_dyn3 [rad/s],tau1 [N·m],tau2 [N·m],tau3 [N·m],foot_error [mm]\n",
    );
    for k in 0..dyn_samples() {
        let t = k as f64 * DYN_DT;
        let (q, qd, tau) = (q_of_t(t), q_dyn_of_t(t), tau_of_t(t));
        csv.push_str(&format!(
            "{t},{},{},{},{},{},{},{},0,0,0,{},{},{},{}\n",
            q[0],
            q[1],
            q[2],
            det_closed_form(q),
            qd[0],
            qd[1],
            qd[2],
            tau[0],
            tau[1],
            tau[2],
            foot_error_closed_form(t)
        ));
    }
    std::fs::write(dir.join("samples.csv"), csv).unwrap();
}

/// `hexabot view ARGS… --export FILE`, checked to succeed.
pub fn export(args: &[&str], file: &Path) {
    let out = Command::new(env!("CARGO_BIN_EXE_hexabot"))
        .arg("view")
        .args(args)
        .args(["--export", file.to_str().unwrap()])
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
}

/// `hexabot view` running on a free port; killed when dropped.
pub struct Server {
    child: Child,
    /// `127.0.0.1:PORT` as printed.
    pub addr: String,
    /// The whole first line printed.
    pub banner: String,
}

impl Server {
    /// Start `hexabot view --port 0 ARGS…` and read the address it prints.
    pub fn start(args: &[&str]) -> Server {
        let mut child = Command::new(env!("CARGO_BIN_EXE_hexabot"))
            .arg("view")
            .args(["--port", "0"])
            .args(args)
            .stdout(Stdio::piped())
            .stderr(Stdio::inherit())
            .spawn()
            .expect("start hexabot view");
        let mut line = String::new();
        BufReader::new(child.stdout.take().unwrap())
            .read_line(&mut line)
            .unwrap();
        let addr = line
            .split("http://")
            .nth(1)
            .and_then(|s| s.split('/').next())
            .unwrap_or_else(|| panic!("no address in {line:?}"))
            .to_string();
        Server {
            child,
            addr,
            banner: line,
        }
    }

    /// Send a raw request (the request line and headers as given) and read the answer:
    /// (status, headers, body).
    pub fn raw(&self, request: &str) -> (u16, String, Vec<u8>) {
        let mut s = TcpStream::connect(&self.addr).unwrap();
        s.write_all(request.as_bytes()).unwrap();
        let mut buf = Vec::new();
        s.read_to_end(&mut buf).unwrap();
        let split = buf.windows(4).position(|w| w == b"\r\n\r\n").expect("end of headers");
        let head = String::from_utf8_lossy(&buf[..split]).to_string();
        let status = head.split(' ').nth(1).unwrap().parse().unwrap();
        (status, head, buf[split + 4..].to_vec())
    }

    /// `METHOD target` as HTTP/1.0 (no chunked answers; the server closes after it).
    pub fn request(&self, method: &str, target: &str) -> (u16, String, Vec<u8>) {
        self.raw(&format!(
            "{method} {target} HTTP/1.0\r\nHost: {}\r\nContent-Length: 0\r\n\r\n",
            self.addr
        ))
    }

    /// The server's process id.
    pub fn pid(&self) -> u32 {
        self.child.id()
    }

    /// Is the server still running?
    pub fn is_running(&mut self) -> bool {
        matches!(self.child.try_wait(), Ok(None))
    }

    /// GET and parse JSON.
    pub fn get_json(&self, target: &str) -> (u16, serde_json::Value) {
        let (status, _, body) = self.request("GET", target);
        (
            status,
            serde_json::from_slice(&body)
                .unwrap_or_else(|e| panic!("{target}: not JSON ({e}): {}", String::from_utf8_lossy(&body))),
        )
    }
}

impl Drop for Server {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

/// The default robot's mounts (docs/conventions.md, "Legs: LegId and PerLeg"): leg id,
/// hip (x, y) in the body frame, mm, and mount yaw, deg; the body stands 100 mm high.
pub const ROBOT_MOUNTS: [(&str, [f64; 2], f64); 6] = [
    ("lf", [100.0, 50.0], 45.0),
    ("lm", [0.0, 60.0], 90.0),
    ("lr", [-100.0, 50.0], 135.0),
    ("rf", [100.0, -50.0], -45.0),
    ("rm", [0.0, -60.0], -90.0),
    ("rr", [-100.0, -50.0], -135.0),
];
/// Standing height of the default robot's body frame, mm.
pub const ROBOT_HEIGHT: f64 = 100.0;

/// Foot of leg `k` of the default robot in the world, mm, written out by hand: the seed
/// leg's closed form in its base frame, turned by the mount yaw and moved to the hip, then
/// turned by the body's yaw and moved to the body's position `body` (x, y, z, mm; the
/// body level, as while walking).
pub fn robot_foot_by_hand(k: usize, q: [f64; 3], body: [f64; 3], body_yaw: f64) -> [f64; 3] {
    let (_, [mx, my], yaw_deg) = ROBOT_MOUNTS[k];
    let p = foot_closed_form(q);
    let (s, c) = yaw_deg.to_radians().sin_cos();
    let in_body = [mx + c * p[0] - s * p[1], my + s * p[0] + c * p[1], p[2]];
    let (s, c) = body_yaw.sin_cos();
    [
        body[0] + c * in_body[0] - s * in_body[1],
        body[1] + s * in_body[0] + c * in_body[1],
        body[2] + in_body[2],
    ]
}

/// Run `hexabot walk ARGS… --out DIR` (the embedded default robot) and check it succeeded.
pub fn run_walk(dir: &Path, args: &[&str]) {
    let out = Command::new(env!("CARGO_BIN_EXE_hexabot"))
        .arg("walk")
        .args(args)
        .args(["--out", dir.to_str().unwrap()])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "hexabot walk: {}",
        String::from_utf8_lossy(&out.stderr)
    );
}

/// samples.csv of a walk as (headers without units, rows of cells).
pub fn read_walk_csv(dir: &Path) -> (Vec<String>, Vec<Vec<String>>) {
    let text = std::fs::read_to_string(dir.join("samples.csv")).unwrap();
    let mut lines = text.lines();
    let headers = lines
        .next()
        .unwrap()
        .split(',')
        .map(|h| h.split(" [").next().unwrap().trim().to_string())
        .collect();
    let rows = lines.map(|l| l.split(',').map(str::to_string).collect()).collect();
    (headers, rows)
}
