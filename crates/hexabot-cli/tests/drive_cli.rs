//! `hexabot servo pulses` and `hexabot drive` without hardware: an SSC-32 emulated on a
//! pseudo-terminal (every command line parsed, its pulses turned back into angles through
//! the calibration file and compared with `hexabot walk`'s samples of the same scenario),
//! Ctrl-C walking to standing then releasing, a refused frame, `--max-speed`, `--keyboard`
//! on a second pseudo-terminal (keys typed, frames read, the key-to-frame latency printed),
//! SIGTERM and SIGHUP doing what Ctrl-C does (the dry run's log ending with the ramp to
//! standing then the release row, the pseudo-terminal's modes read back restored), a
//! second SIGTERM releasing at once, a closed keyboard terminal as a stop, `--gamepad`'s
//! refusals, and the bad inputs (exit 2, naming the file, servo and field).

#![cfg(unix)]

use serde_json::Value;
use std::collections::HashMap;
use std::io::Read;
use std::os::fd::{FromRawFd, OwnedFd};
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

const BIN: &str = env!("CARGO_BIN_EXE_hexabot");
const SERVOS: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../models/hexabot-servos.toml");
/// 1000 / 50: the walk's control ticks per frame.
const DT: f64 = 0.02;
/// A pulse is a whole µs: its angle is within half a µs's worth (0.5 / |µs per rad|) of the
/// planned angle, plus the 9 decimals of samples.csv (5e-10 rad).
fn quantisation_rad(us_per_rad: f64) -> f64 {
    0.5 / us_per_rad.abs() + 5e-10 + 1e-12
}

fn hexabot(args: &[&str]) -> Output {
    Command::new(BIN).args(args).output().expect("hexabot runs")
}

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("hexabot-drive-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// One servo of the calibration file, read here with `toml` (not through hexabot).
#[derive(Debug, Clone, Copy)]
struct Servo {
    leg: usize,
    joint: usize,
    zero_us: f64,
    us_per_rad: f64,
}

const LEGS: [&str; 6] = ["lf", "lm", "lr", "rf", "rm", "rr"];
const JOINTS: [&str; 3] = ["coxa", "femur", "tibia"];

/// SSC-32 channel (16·board + channel) → servo.
fn calibration(path: &str) -> HashMap<u32, Servo> {
    let v: toml::Value = toml::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
    let mut map = HashMap::new();
    for s in v["servo"].as_array().unwrap() {
        let ch = (s["board"].as_integer().unwrap() * 16 + s["channel"].as_integer().unwrap()) as u32;
        let servo = Servo {
            leg: LEGS.iter().position(|&l| l == s["leg"].as_str().unwrap()).unwrap(),
            joint: JOINTS.iter().position(|&j| j == s["joint"].as_str().unwrap()).unwrap(),
            zero_us: s["zero_us"].as_float().unwrap(),
            us_per_rad: s["us_per_rad"].as_float().unwrap(),
        };
        assert!(map.insert(ch, servo).is_none());
    }
    assert_eq!(map.len(), 18);
    map
}

/// A group move `#<ch>P<µs>…T<ms>` parsed: the (channel, pulse) pairs and T.
fn parse_line(line: &str) -> (Vec<(u32, u32)>, Option<u32>) {
    let (moves, t) = match line.split_once('T') {
        Some((m, t)) => (m, Some(t.parse().unwrap_or_else(|_| panic!("T in {line:?}")))),
        None => (line, None),
    };
    let pairs = moves
        .split('#')
        .filter(|s| !s.is_empty())
        .map(|m| {
            let (ch, p) = m.split_once('P').unwrap_or_else(|| panic!("{m:?} in {line:?}"));
            (ch.parse().unwrap(), p.parse().unwrap())
        })
        .collect();
    (pairs, t)
}

/// A pseudo-terminal pair: the master end read on a thread into lines (split on CR);
/// the slave's path for `--ssc32`.
struct Pty {
    path: String,
    lines: Arc<Mutex<Vec<String>>>,
    done: Arc<AtomicBool>,
    reader: Option<std::thread::JoinHandle<()>>,
    _slave: OwnedFd,
}

impl Pty {
    fn open() -> Pty {
        let (mut master, mut slave) = (0, 0);
        // SAFETY: openpty writes two descriptors; no name buffer, default termios and size.
        let rc = unsafe {
            libc::openpty(
                &mut master,
                &mut slave,
                std::ptr::null_mut(),
                std::ptr::null(),
                std::ptr::null(),
            )
        };
        assert_eq!(rc, 0, "openpty: {}", std::io::Error::last_os_error());
        // SAFETY: the descriptors were just opened and are owned here.
        let (master, slave) = unsafe { (OwnedFd::from_raw_fd(master), OwnedFd::from_raw_fd(slave)) };
        let path = {
            use std::os::fd::AsRawFd;
            // SAFETY: ttyname returns a static buffer for an open terminal descriptor.
            let p = unsafe { libc::ttyname(slave.as_raw_fd()) };
            assert!(!p.is_null());
            unsafe { std::ffi::CStr::from_ptr(p) }.to_string_lossy().into_owned()
        };
        let lines = Arc::new(Mutex::new(Vec::new()));
        let done = Arc::new(AtomicBool::new(false));
        let (l, d) = (lines.clone(), done.clone());
        let reader = std::thread::spawn(move || {
            use std::os::fd::AsRawFd;
            let fd = master.as_raw_fd();
            let mut file = std::fs::File::from(master);
            let mut partial = Vec::new();
            let mut buf = [0u8; 4096];
            loop {
                let mut pfd = libc::pollfd {
                    fd,
                    events: libc::POLLIN,
                    revents: 0,
                };
                // SAFETY: one valid pollfd.
                let n = unsafe { libc::poll(&mut pfd, 1, 200) };
                if n == 0 {
                    if d.load(Ordering::SeqCst) {
                        break; // the writer has exited and nothing more came
                    }
                    continue;
                }
                match file.read(&mut buf) {
                    Ok(0) | Err(_) => break,
                    Ok(k) => {
                        for &b in &buf[..k] {
                            if b == b'\r' || b == b'\n' {
                                if !partial.is_empty() {
                                    l.lock()
                                        .unwrap()
                                        .push(String::from_utf8(std::mem::take(&mut partial)).unwrap());
                                }
                            } else {
                                partial.push(b);
                            }
                        }
                    }
                }
            }
        });
        Pty {
            path,
            lines,
            done,
            reader: Some(reader),
            _slave: slave,
        }
    }

    fn count(&self) -> usize {
        self.lines.lock().unwrap().len()
    }

    /// Every line, after the writer has exited.
    fn finish(mut self) -> Vec<String> {
        self.done.store(true, Ordering::SeqCst);
        self.reader.take().unwrap().join().unwrap();
        std::mem::take(&mut *self.lines.lock().unwrap())
    }
}

fn write_scenario(dir: &Path, segments: &str) -> PathBuf {
    let p = dir.join("scenario.toml");
    std::fs::write(
        &p,
        format!("length_unit = \"mm\"\nangle_unit = \"deg\"\ngait = \"tripod\"\ncycle_time = 1.0\n{segments}"),
    )
    .unwrap();
    p
}

/// `hexabot walk`'s joint angles at 50 Hz: row k is t = k·DT.
fn walk_samples(scenario: &Path, dir: &Path) -> Vec<[f64; 18]> {
    let out = dir.join("walk");
    let o = hexabot(&[
        "walk",
        "--scenario",
        scenario.to_str().unwrap(),
        "--output-rate",
        "50",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let mut r = csv::Reader::from_path(out.join("samples.csv")).unwrap();
    let h: Vec<String> = r.headers().unwrap().iter().map(str::to_string).collect();
    let cols: Vec<usize> = LEGS
        .iter()
        .flat_map(|l| (1..=3).map(move |j| format!("{l}_q{j} [rad]")))
        .map(|name| h.iter().position(|c| *c == name).unwrap())
        .collect();
    r.records()
        .map(|rec| {
            let rec = rec.unwrap();
            std::array::from_fn(|i| rec[cols[i]].parse().unwrap())
        })
        .collect()
}

/// The angles of a line's 18 pulses, through the calibration.
fn angles(pairs: &[(u32, u32)], cal: &HashMap<u32, Servo>) -> [f64; 18] {
    assert_eq!(pairs.len(), 18, "{pairs:?}");
    let mut q = [f64::NAN; 18];
    for &(ch, p) in pairs {
        let s = cal[&ch];
        q[3 * s.leg + s.joint] = (f64::from(p) - s.zero_us) / s.us_per_rad;
    }
    q
}

fn standing_q() -> [f64; 18] {
    let o = hexabot(&["robot", "show", "--json"]);
    let v: Value = serde_json::from_slice(&o.stdout).unwrap();
    let mut q = [0.0; 18];
    for (i, leg) in v["legs"].as_array().unwrap().iter().enumerate() {
        for j in 0..3 {
            q[3 * i + j] = leg["standing_q"][j].as_f64().unwrap();
        }
    }
    q
}

#[test]
fn the_ssc32_emulator_receives_the_planned_walk_pulse_for_pulse() {
    let dir = tmp("ssc32");
    let scenario = write_scenario(
        &dir,
        "[[segment]]\nduration = 1.5\nforward = 50.0\n[[segment]]\nduration = 1.0\nyaw_rate = 20.0\n",
    );
    let planned = walk_samples(&scenario, &dir);
    let cal = calibration(SERVOS);
    let pty = Pty::open();
    let o = hexabot(&[
        "drive",
        "--ssc32",
        &pty.path,
        "--scenario",
        scenario.to_str().unwrap(),
        "--json",
    ]);
    let lines = pty.finish();
    assert!(o.status.success(), "{}", stderr(&o));
    let summary: Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(summary["end"], "finished");
    let start = summary["start_ramp_frames"].as_u64().unwrap() as usize;
    let motion = summary["motion_frames"].as_u64().unwrap() as usize;
    assert_eq!(
        lines.len() as u64,
        summary["frames"].as_u64().unwrap(),
        "one line per frame"
    );
    assert_eq!(
        motion,
        planned.len() - 1,
        "every walk sample after t = 0 (standing, sent by the ramp)"
    );
    let mut worst = 0.0f64;
    for (i, line) in lines.iter().enumerate() {
        let (pairs, t) = parse_line(line);
        assert_eq!(t, Some(20), "line {i}: the group move lasts the 20 ms frame");
        let q = angles(&pairs, &cal);
        if (start..start + motion).contains(&i) {
            let want = planned[i - start + 1];
            for k in 0..18 {
                let s = cal.values().find(|s| 3 * s.leg + s.joint == k).unwrap();
                let e = (q[k] - want[k]).abs();
                worst = worst.max(e * s.us_per_rad.abs());
                assert!(
                    e <= quantisation_rad(s.us_per_rad),
                    "line {i}, joint {k}: {} vs {}",
                    q[k],
                    want[k]
                );
            }
        }
    }
    assert!(worst <= 0.5 + 1e-6, "worst pulse error {worst} µs");
    // the start ramp ends standing, the end ramp too
    let standing = standing_q();
    for i in [start - 1, lines.len() - 1] {
        let q = angles(&parse_line(&lines[i]).0, &cal);
        for k in 0..18 {
            let s = cal.values().find(|s| 3 * s.leg + s.joint == k).unwrap();
            assert!((q[k] - standing[k]).abs() <= quantisation_rad(s.us_per_rad), "line {i}");
        }
    }
}

/// The ramps' joint speed (30 deg/s by default) over a frame, plus one pulse's quantisation
/// at each end (2 × 0.5 µs at 2000/π µs/rad).
const RAMP_STEP_RAD: f64 =
    30.0 * std::f64::consts::PI / 180.0 * DT + 2.0 * 0.5 / (2000.0 / std::f64::consts::PI) + 1e-9;

#[test]
fn ctrl_c_walks_to_standing_then_releases_the_servos() {
    let dir = tmp("sigint");
    let scenario = write_scenario(&dir, "[[segment]]\nduration = 20.0\nforward = 50.0\n");
    let cal = calibration(SERVOS);
    let pty = Pty::open();
    let child = Command::new(BIN)
        .args([
            "drive",
            "--ssc32",
            &pty.path,
            "--scenario",
            scenario.to_str().unwrap(),
            "--json",
        ])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    // wait for the start ramp (26 frames) and about a second of walking
    let deadline = Instant::now() + Duration::from_secs(30);
    while pty.count() < 26 + 50 {
        assert!(Instant::now() < deadline, "no frames");
        std::thread::sleep(Duration::from_millis(20));
    }
    // SAFETY: the child's pid; SIGINT is what Ctrl-C sends.
    assert_eq!(unsafe { libc::kill(child.id() as i32, libc::SIGINT) }, 0);
    let o = child.wait_with_output().unwrap();
    let lines = pty.finish();
    assert!(o.status.success(), "{}", stderr(&o));
    let summary: Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(summary["end"], "stopped");
    assert!(summary["motion_frames"].as_u64().unwrap() < 20 * 50, "stopped early");
    // the last line releases every servo: P0 on all 18 channels, no T
    let (release, t) = parse_line(lines.last().unwrap());
    assert_eq!(t, None);
    let mut chans: Vec<u32> = release
        .iter()
        .map(|&(c, p)| {
            assert_eq!(p, 0);
            c
        })
        .collect();
    chans.sort();
    let mut want: Vec<u32> = cal.keys().copied().collect();
    want.sort();
    assert_eq!(chans, want);
    // before it, the stop ramp: steps bounded by the ramp speed, ending standing
    let n = lines.len() - 1;
    let end = summary["end_ramp_frames"].as_u64().unwrap() as usize;
    let qs: Vec<[f64; 18]> = lines[n - end - 1..n]
        .iter()
        .map(|l| angles(&parse_line(l).0, &cal))
        .collect();
    for w in qs.windows(2) {
        let step = (0..18).map(|k| (w[1][k] - w[0][k]).abs()).fold(0.0, f64::max);
        assert!(step <= RAMP_STEP_RAD, "a stop-ramp step of {step} rad");
    }
    let standing = standing_q();
    let last = qs.last().unwrap();
    for k in 0..18 {
        assert!((last[k] - standing[k]).abs() <= 0.5 / (2000.0 / std::f64::consts::PI) + 1e-9);
    }
}

fn read_log(path: &Path) -> (Vec<String>, Vec<Vec<f64>>) {
    let mut r = csv::Reader::from_path(path).unwrap();
    let h = r.headers().unwrap().iter().map(str::to_string).collect();
    let rows = r
        .records()
        .map(|rec| rec.unwrap().iter().map(|c| c.parse().unwrap()).collect())
        .collect();
    (h, rows)
}

#[test]
fn a_frame_the_walk_refuses_stops_the_drive_and_says_why() {
    let dir = tmp("refused");
    // 400 mm/s with a 1 s cycle: steps of 200 mm, beyond the legs' reach
    let scenario = write_scenario(&dir, "[[segment]]\nduration = 3.0\nforward = 400.0\n");
    let log = dir.join("log.csv");
    let o = hexabot(&[
        "drive",
        "--dry-run",
        log.to_str().unwrap(),
        "--scenario",
        scenario.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    let msg = stderr(&o);
    assert!(
        msg.contains("refused, not sent") && msg.contains("hold the last good pose"),
        "{msg}"
    );
    assert!(msg.contains("t = "), "{msg}");
    // the log holds what was sent: the start ramp, then the walk until the refused frame
    let (h, rows) = read_log(&log);
    assert_eq!(h.len(), 37);
    assert!(rows.len() >= 26 && rows.len() < 26 + 150, "{} rows", rows.len());
}

#[test]
fn max_speed_slows_the_scenario_to_the_walk_at_that_speed() {
    let dir = tmp("max-speed");
    let fast = write_scenario(&dir, "[[segment]]\nduration = 2.0\nforward = 400.0\n");
    let log = dir.join("log.csv");
    let o = hexabot(&[
        "drive",
        "--dry-run",
        log.to_str().unwrap(),
        "--scenario",
        fast.to_str().unwrap(),
        "--max-speed",
        "50",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(String::from_utf8_lossy(&o.stdout).contains("--max-speed slowed 1 of the scenario's segments"));
    let slow_dir = tmp("max-speed-slow");
    let slow = write_scenario(&slow_dir, "[[segment]]\nduration = 2.0\nforward = 50.0\n");
    let planned = walk_samples(&slow, &slow_dir);
    let (_, rows) = read_log(&log);
    let start = 26; // the 0.5 s ramp from the mid-range pose at 50 Hz, both ends
    for (k, want) in planned.iter().enumerate().skip(1) {
        let row = &rows[start + k - 1];
        for j in 0..18 {
            assert!((row[1 + j] - want[j]).abs() <= 5e-10 + 1e-12, "frame {k} joint {j}");
        }
    }
}

#[test]
fn servo_pulses_prints_the_calibrations_pulses_of_standing() {
    let o = hexabot(&["servo", "pulses", "--standing", "--json"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["pulse_unit"], "us");
    let cal = calibration(SERVOS);
    let standing = standing_q();
    let rows = v["servos"].as_array().unwrap();
    assert_eq!(rows.len(), 18);
    for r in rows {
        let ch = r["ssc32_channel"].as_u64().unwrap() as u32;
        let s = cal[&ch];
        // the line written out: round(zero + k·q)
        let want = (s.zero_us + s.us_per_rad * standing[3 * s.leg + s.joint]).round();
        assert_eq!(r["pulse"].as_f64().unwrap(), want, "{r}");
    }
}

fn bad_calibration(dir: &Path, from: &str, to: &str) -> PathBuf {
    let text = std::fs::read_to_string(SERVOS).unwrap();
    assert!(text.contains(from));
    let p = dir.join("servos.toml");
    std::fs::write(&p, text.replacen(from, to, 1)).unwrap();
    p
}

#[test]
fn bad_calibrations_exit_2_naming_the_file_servo_and_field() {
    let dir = tmp("bad-cal");
    let cases = [
        (
            "channel = 1\n",
            "channel = 0\n",
            "servo 2 (leg lf femur), channel: board 0 channel 0 is used twice",
        ),
        (
            "joint = \"femur\"",
            "joint = \"coxa\"",
            "servo 2 (leg lf coxa), joint: leg lf joint coxa is mapped twice",
        ),
        (
            "max_us = 2500.0",
            "max_us = 2000.0",
            "servo 1 (leg lf coxa), max_us: the joint's upper limit",
        ),
        (
            "board = 0",
            "board = 3",
            "servo 1 (leg lf coxa), board: board = 3 is outside 0..2",
        ),
        ("leg = \"lf\"", "leg = \"xx\"", "servo 1: leg = \"xx\" is not one of"),
        (
            "robot = \"hexabot-default\"",
            "robot = \"other\"",
            "made for another robot",
        ),
        ("baud = 115200", "baud = 1234", "ssc32.baud = 1234"),
        ("min_us = 500.0\n", "min_us = 500.0\nspeed = 1\n", "unknown field"),
    ];
    for (from, to, needle) in cases {
        let p = bad_calibration(&dir, from, to);
        let o = hexabot(&["servo", "pulses", "--standing", "--servos", p.to_str().unwrap()]);
        assert_eq!(o.status.code(), Some(2), "{to}: {}", stderr(&o));
        let msg = stderr(&o);
        assert!(msg.contains(p.to_str().unwrap()) && msg.contains(needle), "{to}: {msg}");
    }
    // a servo missing: the joint named
    let text = std::fs::read_to_string(SERVOS).unwrap();
    let cut = text.rfind("[[servo]]").unwrap();
    let p = dir.join("seventeen.toml");
    std::fs::write(&p, &text[..cut]).unwrap();
    let o = hexabot(&["servo", "pulses", "--standing", "--servos", p.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("leg rr joint tibia has no servo"), "{}", stderr(&o));
}

#[test]
fn bad_drive_flags_exit_2_and_write_nothing() {
    let dir = tmp("bad-flags");
    let scenario = write_scenario(&dir, "[[segment]]\nduration = 1.0\nforward = 50.0\n");
    let s = scenario.to_str().unwrap();
    let log = dir.join("log.csv");
    let l = log.to_str().unwrap();
    let missing = dir.join("no-such-dir").join("log.csv");
    let cases: [(&[&str], &str); 6] = [
        (&["--rate", "30"], "--rate 30 Hz must divide --control-rate 1000 Hz"),
        (
            &["--ramp-speed", "1000"],
            "--ramp-speed 1000 deg/s is above the robot's joint-rate limit",
        ),
        (&["--max-speed", "-5"], "--max-speed"),
        (&["--start-q", "1,2,3"], "--start-q: expected 18 joint angles"),
        (&["--start-q", "0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0"], "--start-q"),
        (&["--control-rate", "nan"], "--control-rate"),
    ];
    for (extra, needle) in cases {
        let mut args = vec!["drive", "--dry-run", l, "--scenario", s];
        args.extend_from_slice(extra);
        let o = hexabot(&args);
        assert_eq!(o.status.code(), Some(2), "{extra:?}: {}", stderr(&o));
        assert!(stderr(&o).contains(needle), "{extra:?}: {}", stderr(&o));
        assert!(!log.exists(), "{extra:?}: wrote the log");
    }
    let o = hexabot(&["drive", "--dry-run", missing.to_str().unwrap(), "--scenario", s]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("does not exist"), "{}", stderr(&o));
    // --keyboard: its flags, and a stdin that is not a terminal
    let keyboard: [(&[&str], &str); 4] = [
        (&["--watchdog-ms", "0"], "--watchdog-ms"),
        (&["--watchdog-ms", "inf"], "--watchdog-ms"),
        (
            &["--max-speed", "500"],
            "--max-speed 500 mm/s is above the live engine's 100 mm/s",
        ),
        (&[], "--keyboard needs a terminal on stdin"),
    ];
    for (extra, needle) in keyboard {
        let mut args = vec!["drive", "--dry-run", l, "--keyboard"];
        args.extend_from_slice(extra);
        let o = Command::new(BIN).args(&args).stdin(Stdio::null()).output().unwrap();
        assert_eq!(o.status.code(), Some(2), "{extra:?}: {}", stderr(&o));
        assert!(stderr(&o).contains(needle), "{extra:?}: {}", stderr(&o));
        assert!(!log.exists(), "{extra:?}: wrote the log");
    }
    // a scenario and the keyboard, or neither: clap refuses (exit 2)
    let o = hexabot(&["drive", "--dry-run", l, "--scenario", s, "--keyboard"]);
    assert_eq!(o.status.code(), Some(2));
    let o = hexabot(&["drive", "--dry-run", l]);
    assert_eq!(o.status.code(), Some(2));
    // no output chosen: clap refuses (exit 2)
    let o = hexabot(&["drive", "--scenario", s]);
    assert_eq!(o.status.code(), Some(2));
    // the default SSC-32 line (140 bytes) takes 12.2 ms at 115200 baud: no 100 Hz frames
    let o = hexabot(&["drive", "--ssc32", "/dev/no-such-tty", "--scenario", s, "--rate", "100"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("longer than the 10.0 ms frame"), "{}", stderr(&o));
    // a serial port that is not there
    let o = hexabot(&["drive", "--ssc32", "/dev/no-such-tty", "--scenario", s]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("--ssc32 /dev/no-such-tty"), "{}", stderr(&o));
}

/// Two frames are the same pose when every pulse agrees within this many µs: a pulse is
/// rounded to 1 µs, so the same angles computed on two paths may differ by one step.
const SAME_POSE_US: u32 = 1;

fn pulses_differ(a: &[(u32, u32)], b: &[(u32, u32)]) -> bool {
    a.iter()
        .zip(b)
        .any(|(&(ca, pa), &(cb, pb))| ca != cb || pa.abs_diff(pb) > SAME_POSE_US)
}

/// The key side of a terminal: the drive's stdin is the slave, the test types on the master.
fn key_terminal() -> (std::fs::File, OwnedFd) {
    let (mut master, mut slave) = (0, 0);
    // SAFETY: openpty writes two descriptors; no name buffer, default termios and size.
    let rc = unsafe {
        libc::openpty(
            &mut master,
            &mut slave,
            std::ptr::null_mut(),
            std::ptr::null(),
            std::ptr::null(),
        )
    };
    assert_eq!(rc, 0, "openpty: {}", std::io::Error::last_os_error());
    // openpty's descriptors are inherited by every child: close them on exec, so that the
    // drive (and any other child) does not hold the master open after the test closes it.
    for fd in [master, slave] {
        // SAFETY: fcntl on a descriptor just opened.
        assert_eq!(unsafe { libc::fcntl(fd, libc::F_SETFD, libc::FD_CLOEXEC) }, 0);
    }
    // SAFETY: the descriptors were just opened and are owned here.
    unsafe { (std::fs::File::from_raw_fd(master), OwnedFd::from_raw_fd(slave)) }
}

/// Is the terminal in its cooked mode (canonical input, echo), as before the drive?
fn cooked(fd: &OwnedFd) -> bool {
    use std::os::fd::AsRawFd;
    // SAFETY: a zeroed termios filled by tcgetattr on an open terminal descriptor.
    let mut t: libc::termios = unsafe { std::mem::zeroed() };
    assert_eq!(unsafe { libc::tcgetattr(fd.as_raw_fd(), &mut t) }, 0);
    t.c_lflag & libc::ICANON != 0 && t.c_lflag & libc::ECHO != 0
}

/// A key repeat's interval, as a terminal's 30 Hz auto-repeat.
const REPEAT: Duration = Duration::from_millis(33);

/// Held by each test that types keys to a drive in real time: one at a time, so that
/// their frames keep their times on two shared cores.
static KEYBOARD_DRIVE: Mutex<()> = Mutex::new(());

fn one_keyboard_drive() -> std::sync::MutexGuard<'static, ()> {
    KEYBOARD_DRIVE.lock().unwrap_or_else(|e| e.into_inner())
}

#[test]
fn keyboard_w_walks_space_stops_and_esc_walks_to_standing_then_releases() {
    use std::io::Write;
    let _one = one_keyboard_drive();
    let cal = calibration(SERVOS);
    let pty = Pty::open();
    let (mut keys, slave) = key_terminal();
    assert!(cooked(&slave));
    let child = Command::new(BIN)
        .args(["drive", "--ssc32", &pty.path, "--keyboard", "--json"])
        .stdin(Stdio::from(slave.try_clone().unwrap()))
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let lines = |from: usize| -> Vec<String> { pty.lines.lock().unwrap()[from..].to_vec() };
    // the start ramp (26 frames), then half a second of standing
    let deadline = Instant::now() + Duration::from_secs(30);
    while pty.count() < 26 + 25 {
        assert!(Instant::now() < deadline, "no frames");
        std::thread::sleep(Duration::from_millis(10));
    }
    let standing = parse_line(lines(pty.count() - 1).last().unwrap()).0;
    let standing_angles = angles(&standing, &cal);
    let want = standing_q();
    for k in 0..18 {
        assert!((standing_angles[k] - want[k]).abs() <= 0.5 / (2000.0 / std::f64::consts::PI) + 1e-9);
    }
    // W held: a press, then the repeats; time from the press to the first changed frame
    let seen = pty.count();
    let pressed = Instant::now();
    let mut latency = None;
    let mut walked = 0.0f64;
    while pressed.elapsed() < Duration::from_millis(1500) {
        keys.write_all(b"w").unwrap();
        let until = Instant::now() + REPEAT;
        while Instant::now() < until {
            for l in lines(seen) {
                let p = parse_line(&l).0;
                if latency.is_none() && pulses_differ(&p, &standing) {
                    latency = Some(pressed.elapsed());
                }
                let q = angles(&p, &cal);
                walked = walked.max((0..18).map(|k| (q[k] - want[k]).abs()).fold(0.0, f64::max));
            }
            std::thread::sleep(Duration::from_millis(1));
        }
    }
    let latency = latency.expect("a held W changes the frames");
    eprintln!(
        "keyboard latency: {:.1} ms from the W key to the first changed SSC-32 frame (50 Hz frames)",
        latency.as_secs_f64() * 1e3
    );
    // walking moves the joints well past a pulse's resolution (a step of tens of mm)
    assert!(walked > 0.05, "the largest joint change while walking was {walked} rad");
    // space: the velocity ramps to zero and the feet return to their neutral points: the
    // frames settle on the standing pose and stay there (v/a = 0.5 s, then two cycles of
    // 4 s at most: 425 frames, counted in frames, not wall time: a debug build on a loaded
    // machine sends fewer than 50 a second)
    const SETTLE_FRAMES: usize = 425 + 25;
    keys.write_all(b" ").unwrap();
    let spaced = pty.count();
    let deadline = Instant::now() + Duration::from_secs(120);
    loop {
        let l = lines(spaced);
        if l.len() > SETTLE_FRAMES || Instant::now() >= deadline {
            let worst: Vec<u32> = l[l.len().saturating_sub(5)..]
                .iter()
                .map(|x| {
                    parse_line(x)
                        .0
                        .iter()
                        .zip(&standing)
                        .map(|(a, b)| a.1.abs_diff(b.1))
                        .max()
                        .unwrap_or(0)
                })
                .collect();
            panic!(
                "the robot did not settle after space: {} lines since, the last ones off standing by {worst:?} µs",
                l.len()
            );
        }
        if l.len() > 25
            && l[l.len() - 25..]
                .iter()
                .all(|x| !pulses_differ(&parse_line(x).0, &standing))
        {
            break;
        }
        std::thread::sleep(Duration::from_millis(50));
    }
    // Esc: the stop sequence, ending with the release line
    keys.write_all(b"\x1b").unwrap();
    let o = child.wait_with_output().unwrap();
    let all = pty.finish();
    assert!(o.status.success(), "{}", stderr(&o));
    let summary: Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(summary["end"], "stopped");
    let (release, t) = parse_line(all.last().unwrap());
    assert_eq!(t, None);
    assert_eq!(release.len(), 18);
    assert!(release.iter().all(|&(_, p)| p == 0), "{release:?}");
    assert!(!pulses_differ(&parse_line(&all[all.len() - 2]).0, &standing));
    // the terminal is back in cooked mode
    assert!(cooked(&slave));
}

/// A drive started with its stderr read on a thread: `started` turns true at the drive's
/// first note (the files are read and checked, the start ramp begins).
struct Running {
    child: std::process::Child,
    started: Arc<AtomicBool>,
    stderr: Arc<Mutex<String>>,
    reader: std::thread::JoinHandle<()>,
}

impl Running {
    fn spawn(args: &[&str], stdin: Stdio) -> Running {
        let mut child = Command::new(BIN)
            .args(args)
            .stdin(stdin)
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        let mut err = child.stderr.take().unwrap();
        let started = Arc::new(AtomicBool::new(false));
        let stderr = Arc::new(Mutex::new(String::new()));
        let (s, e) = (started.clone(), stderr.clone());
        let reader = std::thread::spawn(move || {
            let mut buf = [0u8; 1024];
            while let Ok(n @ 1..) = err.read(&mut buf) {
                let mut text = e.lock().unwrap();
                text.push_str(&String::from_utf8_lossy(&buf[..n]));
                if text.contains("drive: ramp to standing") {
                    s.store(true, Ordering::SeqCst);
                }
            }
        });
        Running {
            child,
            started,
            stderr,
            reader,
        }
    }

    /// Wait for the start ramp to begin, then `then` more.
    fn wait_started(&self, then: Duration) {
        let deadline = Instant::now() + Duration::from_secs(60);
        while !self.started.load(Ordering::SeqCst) {
            assert!(Instant::now() < deadline, "the drive did not start");
            std::thread::sleep(Duration::from_millis(10));
        }
        std::thread::sleep(then);
    }

    fn signal(&self, signal: libc::c_int) {
        // SAFETY: the child's pid (not yet reaped: `self.child` is not waited on).
        assert_eq!(unsafe { libc::kill(self.child.id() as i32, signal) }, 0);
    }

    /// Wait for the exit: its JSON summary, after checking it succeeded.
    fn summary(mut self) -> Value {
        let deadline = Instant::now() + Duration::from_secs(60);
        let status = loop {
            if let Some(s) = self.child.try_wait().unwrap() {
                break s;
            }
            if Instant::now() > deadline {
                let _ = self.child.kill();
                panic!("the drive did not end: {}", self.stderr.lock().unwrap());
            }
            std::thread::sleep(Duration::from_millis(20));
        };
        let mut out = Vec::new();
        self.child.stdout.take().unwrap().read_to_end(&mut out).unwrap();
        self.reader.join().unwrap();
        let err = self.stderr.lock().unwrap().clone();
        assert!(status.success(), "{status}: {err}");
        serde_json::from_slice(&out).unwrap_or_else(|e| panic!("{e}: {}", String::from_utf8_lossy(&out)))
    }
}

/// The ramp's joint speed (30 deg/s by default) over a frame, with the rounding of
/// q₀ + s·Δq (a few ulps of 3 rad): the dry run's angles are exact, not pulses.
const EXACT_RAMP_STEP_RAD: f64 = 30.0 * std::f64::consts::PI / 180.0 * DT + 1e-12;
/// Standing read back from the dry run's shortest round-trip decimals and from `robot show
/// --json`'s: both exact, so equal up to the last bit of the arithmetic that made them.
const SAME_ANGLE_RAD: f64 = 1e-12;

/// The dry run's rows after a stop: the end ramp (`end` rows, steps within the ramp speed)
/// ending standing, then the release row (the last frame's time and angles, pulses 0).
fn assert_ends_standing_then_released(log: &Path, end: usize) {
    let (h, rows) = read_log(log);
    assert_eq!(h.len(), 37);
    let release = rows.last().unwrap();
    let last = &rows[rows.len() - 2];
    assert!(release[19..].iter().all(|&p| p == 0.0), "the release row: {release:?}");
    assert_eq!(release[..19], last[..19], "released in the last pose sent");
    let standing = standing_q();
    for k in 0..18 {
        assert!(
            (last[1 + k] - standing[k]).abs() <= SAME_ANGLE_RAD,
            "joint {k} not standing"
        );
    }
    let ramp = &rows[rows.len() - 2 - end..rows.len() - 1];
    for w in ramp.windows(2) {
        let step = (1..19).map(|k| (w[1][k] - w[0][k]).abs()).fold(0.0, f64::max);
        assert!(step <= EXACT_RAMP_STEP_RAD, "a stop-ramp step of {step} rad");
        assert!((w[1][0] - w[0][0] - DT).abs() < 1e-9, "frames {DT} s apart");
    }
}

#[test]
fn sigterm_and_sighup_stop_a_scenario_drive_as_ctrl_c_does() {
    let dir = tmp("sigterm-scenario");
    let scenario = write_scenario(&dir, "[[segment]]\nduration = 20.0\nforward = 50.0\n");
    for (signal, name) in [(libc::SIGTERM, "term"), (libc::SIGHUP, "hup")] {
        let log = dir.join(format!("{name}.csv"));
        let drive = Running::spawn(
            &[
                "drive",
                "--dry-run",
                log.to_str().unwrap(),
                "--real-time",
                "--scenario",
                scenario.to_str().unwrap(),
                "--json",
            ],
            Stdio::null(),
        );
        // the start ramp (0.52 s), then about a second of walking
        drive.wait_started(Duration::from_millis(1500));
        drive.signal(signal);
        let summary = drive.summary();
        assert_eq!(summary["end"], "stopped", "{name}");
        let motion = summary["motion_frames"].as_u64().unwrap();
        assert!(motion > 0 && motion < 20 * 50, "{name}: {motion} walk frames");
        let end = summary["end_ramp_frames"].as_u64().unwrap() as usize;
        assert!(end > 0, "{name}: a ramp from the walk back to standing");
        assert_ends_standing_then_released(&log, end);
    }
}

/// `w` typed on the drive's terminal for `for_how_long`, at a key repeat's interval.
fn hold_w(keys: &mut std::fs::File, for_how_long: Duration) {
    use std::io::Write;
    let until = Instant::now() + for_how_long;
    while Instant::now() < until {
        keys.write_all(b"w").unwrap();
        std::thread::sleep(REPEAT);
    }
}

fn keyboard_dry_run(log: &Path, slave: &OwnedFd) -> Running {
    Running::spawn(
        &["drive", "--dry-run", log.to_str().unwrap(), "--keyboard", "--json"],
        Stdio::from(slave.try_clone().unwrap()),
    )
}

#[test]
fn sigterm_on_a_keyboard_drive_walks_to_standing_releases_and_restores_the_terminal() {
    let _one = one_keyboard_drive();
    let dir = tmp("sigterm-keyboard");
    let log = dir.join("log.csv");
    let (mut keys, slave) = key_terminal();
    assert!(cooked(&slave));
    let drive = keyboard_dry_run(&log, &slave);
    // the start ramp (0.52 s), then W held for 1.5 s (full speed after 0.5 s)
    drive.wait_started(Duration::from_millis(800));
    hold_w(&mut keys, Duration::from_millis(1500));
    drive.signal(libc::SIGTERM);
    let summary = drive.summary();
    assert_eq!(summary["end"], "stopped");
    assert!(cooked(&slave), "the terminal is back in cooked mode");
    let end = summary["end_ramp_frames"].as_u64().unwrap() as usize;
    assert_ends_standing_then_released(&log, end);
    // the walk to standing came before the end ramp: the robot had walked
    let (_, rows) = read_log(&log);
    let standing = standing_q();
    let start = summary["start_ramp_frames"].as_u64().unwrap() as usize;
    let walked = rows[start..rows.len() - 1]
        .iter()
        .map(|r| (0..18).map(|k| (r[1 + k] - standing[k]).abs()).fold(0.0, f64::max))
        .fold(0.0, f64::max);
    assert!(walked > 0.05, "the largest joint change while walking was {walked} rad");
}

#[test]
fn a_second_sigterm_during_the_walk_to_standing_releases_at_once() {
    let _one = one_keyboard_drive();
    let dir = tmp("sigterm-twice");
    let log = dir.join("log.csv");
    let (mut keys, slave) = key_terminal();
    let drive = keyboard_dry_run(&log, &slave);
    // the start ramp (0.52 s), then W held for 1.5 s (full speed after 0.5 s)
    drive.wait_started(Duration::from_millis(800));
    hold_w(&mut keys, Duration::from_millis(1500));
    // at full speed the walk to standing takes v/a = 0.5 s and up to two cycles more
    drive.signal(libc::SIGTERM);
    std::thread::sleep(Duration::from_millis(100));
    drive.signal(libc::SIGTERM);
    let summary = drive.summary();
    assert_eq!(summary["end"], "stopped_at_once");
    assert_eq!(summary["end_ramp_frames"], 0);
    assert!(cooked(&slave));
    let (_, rows) = read_log(&log);
    let release = rows.last().unwrap();
    assert!(release[19..].iter().all(|&p| p == 0.0), "the release row: {release:?}");
    let standing = standing_q();
    let off = (0..18)
        .map(|k| (release[1 + k] - standing[k]).abs())
        .fold(0.0, f64::max);
    assert!(off > SAME_ANGLE_RAD, "released on the way, not standing yet");
}

#[test]
fn a_closed_keyboard_terminal_walks_to_standing_and_releases() {
    let _one = one_keyboard_drive();
    let dir = tmp("hangup");
    let log = dir.join("log.csv");
    let (mut keys, slave) = key_terminal();
    let drive = keyboard_dry_run(&log, &slave);
    // the start ramp (0.52 s), then W held for 1.5 s (full speed after 0.5 s)
    drive.wait_started(Duration::from_millis(800));
    hold_w(&mut keys, Duration::from_millis(1500));
    drop(keys); // the terminal's other end closes: its reads fail
    drop(slave);
    let summary = drive.summary();
    assert_eq!(summary["end"], "stopped");
    let end = summary["end_ramp_frames"].as_u64().unwrap() as usize;
    assert_ends_standing_then_released(&log, end);
}

#[test]
fn gamepad_refusals_exit_2_and_write_nothing() {
    let dir = tmp("gamepad");
    let log = dir.join("log.csv");
    let l = log.to_str().unwrap();
    let run = |extra: &[&str]| {
        let mut args = vec!["drive", "--dry-run", l, "--gamepad"];
        args.extend_from_slice(extra);
        Command::new(BIN).args(&args).stdin(Stdio::null()).output().unwrap()
    };
    if cfg!(feature = "gamepad") {
        for (extra, needle) in [
            (
                &["--dead-zone", "1.5"][..],
                "--dead-zone: gamepad dead zone 1.5 is outside [0, 1)",
            ),
            (&["--dead-zone", "nan"][..], "--dead-zone"),
            (&["--max-speed", "500"][..], "--max-speed 500 mm/s is above"),
        ] {
            let o = run(extra);
            assert_eq!(o.status.code(), Some(2), "{extra:?}: {}", stderr(&o));
            assert!(stderr(&o).contains(needle), "{extra:?}: {}", stderr(&o));
        }
        // no pad on this machine (a container has no /dev/input): refused, naming what
        // gilrs found; with a pad attached the drive would start, so that case is skipped
        if !Path::new("/dev/input").exists() {
            let o = run(&["7"]);
            assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
            assert!(
                stderr(&o).contains("--gamepad: no gamepad 7 connected"),
                "{}",
                stderr(&o)
            );
        } else {
            eprintln!("gamepad_refusals: /dev/input exists, the no-pad case is not run");
        }
    } else {
        let o = run(&[]);
        assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
        assert!(stderr(&o).contains("--features gamepad"), "{}", stderr(&o));
    }
    assert!(!log.exists(), "wrote the log");
    // --gamepad with --keyboard or a scenario: clap refuses (exit 2)
    let o = run(&["--keyboard"]);
    assert_eq!(o.status.code(), Some(2));
}

/// Standard error closed by its reader (the drive piped into a program that exited): the
/// notes cannot be written, and the drive still runs to its end as it would otherwise,
/// the same frames sent (here: until the frame it refuses, exit code 2). Every other
/// command ends at such a write by SIGPIPE; a drive must not stop with the servos in
/// mid-walk.
#[test]
fn a_closed_standard_error_does_not_end_the_drive() {
    use std::process::{Command, Stdio};
    let dir = tmp("closed-stderr");
    let scenario = write_scenario(&dir, "[[segment]]\nduration = 3.0\nforward = 400.0\n");
    let (open_log, closed_log) = (dir.join("open.csv"), dir.join("closed.csv"));
    let open = hexabot(&[
        "drive",
        "--dry-run",
        open_log.to_str().unwrap(),
        "--scenario",
        scenario.to_str().unwrap(),
    ]);
    assert_eq!(open.status.code(), Some(2), "{}", stderr(&open));
    let mut child = Command::new(env!("CARGO_BIN_EXE_hexabot"))
        .args([
            "drive",
            "--dry-run",
            closed_log.to_str().unwrap(),
            "--scenario",
            scenario.to_str().unwrap(),
        ])
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    drop(child.stderr.take()); // the reader goes away before the drive writes a note
    let status = child.wait().unwrap();
    assert_eq!(status.code(), Some(2), "ended with {status:?}");
    assert_eq!(read_log(&closed_log), read_log(&open_log));
}
