//! `hexabot view --robot --live`: the live routes refuse what they should (no header, a
//! command out of range, the wrong method, a view that is not live), the stream delivers
//! at least 50 frames a second, a forward command moves the body forward (+x at heading 0)
//! and a stop brings the ramped speed back to zero, and clients that never read block
//! neither the engine nor another reader.

mod view_fixture;

use serde_json::Value;
use std::io::{BufRead, BufReader, Write};
use std::net::TcpStream;
use std::time::{Duration, Instant};
use view_fixture::*;

/// The stream rate the page needs, frames/s (the engine ticks at 100/s).
const MIN_RATE: f64 = 50.0;
/// A client's own timeout, so no test hangs when the server does.
const CLIENT_TIMEOUT: Duration = Duration::from_secs(20);
/// A planted foot, mm: the closed-form IK's round trip on 0.1 m numbers, ~1e-13 mm, and
/// JSON carries f64 exactly; 1e-9 mm (1e-12 m) is far below anything a servo resolves.
const PLANTED_MM: f64 = 1e-9;

fn post(s: &Server, target: &str, header: bool) -> (u16, Value) {
    let extra = if header { "X-Hexabot: live\r\n" } else { "" };
    let (status, _, body) = s.raw(&format!(
        "POST {target} HTTP/1.0\r\nHost: {}\r\n{extra}Content-Length: 0\r\n\r\n",
        s.addr
    ));
    (status, serde_json::from_slice(&body).unwrap_or(Value::Null))
}

/// An open stream: a reader of its events.
struct Stream(BufReader<TcpStream>);

impl Stream {
    fn open(s: &Server) -> Stream {
        let mut c = TcpStream::connect(&s.addr).unwrap();
        c.set_read_timeout(Some(CLIENT_TIMEOUT)).unwrap();
        c.write_all(format!("GET /api/live/stream HTTP/1.1\r\nHost: {}\r\n\r\n", s.addr).as_bytes())
            .unwrap();
        let mut r = BufReader::new(c);
        let mut line = String::new();
        r.read_line(&mut line).unwrap();
        assert!(line.starts_with("HTTP/1.1 200"), "{line}");
        while line != "\r\n" {
            line.clear();
            r.read_line(&mut line).unwrap();
        }
        Stream(r)
    }

    /// The next frame.
    fn frame(&mut self) -> Value {
        let mut line = String::new();
        loop {
            line.clear();
            assert!(self.0.read_line(&mut line).unwrap() > 0, "the stream ended");
            if let Some(data) = line.strip_prefix("data: ") {
                return serde_json::from_str(data).unwrap();
            }
        }
    }

    /// Frames per second over `run`.
    fn rate(&mut self, run: Duration) -> f64 {
        let first = self.frame()["seq"].as_u64().unwrap();
        let t = Instant::now();
        let mut last = first;
        while t.elapsed() < run {
            last = self.frame()["seq"].as_u64().unwrap();
        }
        (last - first) as f64 / t.elapsed().as_secs_f64()
    }
}

#[test]
fn the_live_routes_refuse_what_they_should() {
    let s = Server::start(&["--robot", "--live"]);
    let (status, body) = post(&s, "/api/live/command?forward_mm_s=50", false);
    assert_eq!(status, 403, "{body}");
    let (status, body) = post(&s, "/api/live/command?forward_mm_s=500", true);
    assert_eq!(status, 400);
    let m = body["error"]["message"].as_str().unwrap();
    assert!(
        m.contains("forward_mm_s 500") && m.contains("0.5 m/s") && m.contains("[-0.1, 0.1] m/s"),
        "{m}"
    );
    let (status, body) = post(&s, "/api/live/command?speed=1", true);
    assert_eq!(status, 400);
    assert!(body["error"]["message"]
        .as_str()
        .unwrap()
        .contains("unknown parameter 'speed=1'"));
    let (status, _) = post(&s, "/api/live/command?gait=gallop", true);
    assert_eq!(status, 400);
    let (status, head, _) = s.request("GET", "/api/live/command?forward_mm_s=1");
    assert_eq!(status, 405);
    assert!(head.contains("Allow: POST\r\n"), "{head}");
    let (status, head, _) = s.request("POST", "/api/live/stream");
    assert_eq!(status, 405);
    assert!(head.contains("Allow: GET\r\n"), "{head}");
    let (status, _, body) = s.request("GET", "/api/live");
    assert_eq!(status, 200);
    let info: Value = serde_json::from_slice(&body).unwrap();
    assert_eq!(info["limits"]["max_speed_mm_s"], 100.0);
    let plain = Server::start(&["--robot"]);
    let (status, _, _) = plain.request("GET", "/api/live/stream");
    assert_eq!(status, 404);
}

#[test]
fn the_stream_runs_at_50_frames_a_second_and_a_forward_command_moves_the_body_forward() {
    let s = Server::start(&["--robot", "--live"]);
    let mut stream = Stream::open(&s);
    let rate = stream.rate(Duration::from_secs(2));
    assert!(rate >= MIN_RATE, "{rate} frames/s");
    let x0 = stream.frame()["body_xy_mm"][0].as_f64().unwrap();
    let (status, body) = post(&s, "/api/live/command?forward_mm_s=60", true);
    assert_eq!(status, 200, "{body}");
    // Ramped at 200 mm/s²: 60 mm/s after 0.3 s; after 1 s the body has moved ≥ 30 mm.
    let t = Instant::now();
    let mut f = stream.frame();
    while t.elapsed() < Duration::from_secs(1) {
        f = stream.frame();
    }
    // Meanwhile the stance feet hold: a foot down in two consecutive frames has not moved,
    // and a foot down is on the ground.
    let mut prev: Option<Value> = None;
    for _ in 0..100 {
        let g = stream.frame();
        for k in 0..6 {
            let foot = |f: &Value| -> Vec<f64> {
                (0..3)
                    .map(|i| f["state"]["legs"][k]["foot"][i].as_f64().unwrap())
                    .collect()
            };
            assert_eq!(g["contact"][k], g["state"]["legs"][k]["on_ground"]);
            if g["contact"][k] == true {
                assert!(foot(&g)[2].abs() < PLANTED_MM, "a foot down at z = {} mm", foot(&g)[2]);
                if let Some(p) = prev
                    .as_ref()
                    .filter(|p| p["seq"].as_u64().unwrap() + 1 == g["seq"].as_u64().unwrap() && p["contact"][k] == true)
                {
                    let d: f64 = foot(p)
                        .iter()
                        .zip(foot(&g))
                        .map(|(a, b)| (a - b).powi(2))
                        .sum::<f64>()
                        .sqrt();
                    assert!(d < PLANTED_MM, "a stance foot moved {d} mm between frames");
                }
            }
        }
        prev = Some(g);
    }
    let x1 = f["body_xy_mm"][0].as_f64().unwrap();
    assert!(x1 - x0 > 30.0, "moved {} mm", x1 - x0);
    assert!(f["body_xy_mm"][1].as_f64().unwrap().abs() < 1e-6);
    assert_eq!(f["ramped"]["forward_mm_s"], 60.0);
    assert_eq!(f["outcome"], "followed");
    let (status, _) = post(&s, "/api/live/stop", true);
    assert_eq!(status, 200);
    let t = Instant::now();
    while stream.frame()["ramped"]["forward_mm_s"].as_f64().unwrap() > 0.0 {
        assert!(t.elapsed() < Duration::from_secs(3), "no stop");
    }
}

#[test]
fn clients_that_never_read_block_neither_the_engine_nor_another_reader() {
    let s = Server::start(&["--robot", "--live"]);
    let idle: Vec<TcpStream> = (0..6)
        .map(|_| {
            let mut c = TcpStream::connect(&s.addr).unwrap();
            c.write_all(format!("GET /api/live/stream HTTP/1.1\r\nHost: {}\r\n\r\n", s.addr).as_bytes())
                .unwrap();
            c
        })
        .collect();
    std::thread::sleep(Duration::from_secs(3)); // their buffers fill
    let mut reader = Stream::open(&s);
    let rate = reader.rate(Duration::from_secs(2));
    assert!(rate >= MIN_RATE, "{rate} frames/s with 6 clients not reading");
    drop(idle);
}

#[test]
fn live_needs_the_robot_and_excludes_a_replay() {
    for args in [
        &["view", "--live"][..],
        &["view", "--robot", "--live", "--replay", "x"][..],
    ] {
        let out = std::process::Command::new(env!("CARGO_BIN_EXE_hexabot"))
            .args(args)
            .output()
            .unwrap();
        assert_eq!(out.status.code(), Some(2), "{args:?}");
        assert!(String::from_utf8_lossy(&out.stderr).contains("--live"), "{args:?}");
    }
}

#[test]
fn streams_past_the_cap_are_refused_with_503() {
    const MAX_STREAMS: usize = 8; // feed.rs
    let s = Server::start(&["--robot", "--live"]);
    let open: Vec<Stream> = (0..MAX_STREAMS).map(|_| Stream::open(&s)).collect();
    let (status, _, body) = s.request("GET", "/api/live/stream");
    assert_eq!(status, 503, "{}", String::from_utf8_lossy(&body));
    drop(open);
}
