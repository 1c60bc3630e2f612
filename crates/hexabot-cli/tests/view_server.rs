//! `hexabot view` stays up whatever its clients do: a client that never reads, a
//! connection left half-open, a request line without an end, more connections than the
//! cap, a descriptor limit reached, a request whose computation does not end. Each test
//! runs the real binary on a loopback port and checks that a well-formed request from
//! another client is still answered in bounded time. `load_figures` (ignored: run it
//! for the docs) measures the latency under abuse and the memory of half-open
//! connections.

mod view_fixture;

use std::io::{Read, Write};
use std::net::TcpStream;
use std::process::{Command, Stdio};
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::Arc;
use std::thread;
use std::time::{Duration, Instant};
use view_fixture::*;

/// How soon a well-formed request must be answered while others misbehave: the slowest
/// route answers in milliseconds; 3 s leaves room for a shared 2-core machine.
const ANSWER_WITHIN: Duration = Duration::from_secs(3);
/// How soon a half-open connection must be closed: the server's idle and head timeouts
/// (5 s each, `http.rs`) plus scheduling slack.
const CLOSE_WITHIN: Duration = Duration::from_secs(8);
/// The server's connection cap (`http.rs`, `LIMITS.max_connections`).
const MAX_CONNECTIONS: usize = 512;
/// Growth of the server's resident memory allowed while a 64 MiB request line arrives:
/// the head buffer is 8 KiB; 16 MiB is allocator and thread noise, a quarter of the line.
const FLOOD_RSS_KIB: u64 = 16 * 1024;
/// A client's own timeout, so no test hangs when the server does.
const CLIENT_TIMEOUT: Duration = Duration::from_secs(20);
/// The flood: a request line of 64 MiB without a line end.
const FLOOD_BYTES: usize = 64 << 20;

fn connect(addr: &str) -> TcpStream {
    let s = TcpStream::connect(addr).unwrap();
    s.set_read_timeout(Some(CLIENT_TIMEOUT)).unwrap();
    s.set_write_timeout(Some(CLIENT_TIMEOUT)).unwrap();
    s
}

/// One keep-alive HTTP/1.1 GET on `s`: (status, body).
fn get(s: &mut TcpStream, addr: &str, target: &str) -> std::io::Result<(u16, Vec<u8>)> {
    s.write_all(format!("GET {target} HTTP/1.1\r\nHost: {addr}\r\n\r\n").as_bytes())?;
    read_answer(s)
}

/// Read one answer (head, then `Content-Length` bytes of body).
fn read_answer(s: &mut TcpStream) -> std::io::Result<(u16, Vec<u8>)> {
    let mut head = Vec::new();
    let mut byte = [0u8; 1];
    while !head.ends_with(b"\r\n\r\n") {
        if s.read(&mut byte)? == 0 {
            return Err(std::io::ErrorKind::UnexpectedEof.into());
        }
        head.push(byte[0]);
    }
    let head = String::from_utf8_lossy(&head).to_string();
    let status = head.split(' ').nth(1).and_then(|c| c.parse().ok()).unwrap_or(0);
    let length: usize = head
        .lines()
        .find_map(|l| l.strip_prefix("Content-Length: "))
        .and_then(|n| n.trim().parse().ok())
        .unwrap_or(0);
    let mut body = vec![0u8; length];
    s.read_exact(&mut body)?;
    Ok((status, body))
}

/// `GET /api/fk` on a new connection, timed.
fn timed_fk(addr: &str) -> (u16, Duration) {
    let t = Instant::now();
    let mut s = connect(addr);
    let (status, _) = get(&mut s, addr, "/api/fk?q=0.4,-0.3,1.1").unwrap();
    (status, t.elapsed())
}

/// The resident memory of process `pid`, KiB (Linux).
fn rss_kib(pid: u32) -> u64 {
    let status = std::fs::read_to_string(format!("/proc/{pid}/status")).unwrap();
    status
        .lines()
        .find_map(|l| l.strip_prefix("VmRSS:"))
        .and_then(|v| v.trim().trim_end_matches("kB").trim().parse().ok())
        .unwrap()
}

#[test]
fn a_client_that_pipelines_large_answers_and_never_reads_them_does_not_stall_the_others() {
    let s = Server::start(&[]);
    let hogs: Vec<TcpStream> = (0..4).map(|_| connect(&s.addr)).collect();
    for hog in &hogs {
        let mut w = hog.try_clone().unwrap();
        let requests = format!("GET /assets/three.module.min.js HTTP/1.1\r\nHost: {}\r\n\r\n", s.addr).repeat(100);
        thread::spawn(move || {
            let _ = w.write_all(requests.as_bytes()); // blocks once the buffers are full
        });
    }
    thread::sleep(Duration::from_millis(500));
    for _ in 0..3 {
        let (status, took) = timed_fk(&s.addr);
        assert_eq!(status, 200);
        assert!(took < ANSWER_WITHIN, "answered in {took:?} while clients did not read");
    }
    drop(hogs);
}

#[test]
fn half_open_connections_are_closed_by_timeout() {
    let s = Server::start(&[]);
    let silent = connect(&s.addr);
    let mut partial = connect(&s.addr);
    partial
        .write_all(b"GET /api/model HTTP/1.1\r\nHost: 127.0.0.1")
        .unwrap();
    let t = Instant::now();
    for (what, mut c) in [("silent", silent), ("partial head", partial)] {
        let mut rest = Vec::new();
        let _ = c.read_to_end(&mut rest); // EOF (or a 408) once the server gives up
        assert!(t.elapsed() < CLOSE_WITHIN, "{what}: still open after {:?}", t.elapsed());
        let text = String::from_utf8_lossy(&rest);
        assert!(rest.is_empty() || text.starts_with("HTTP/1.1 408"), "{what}: {text}");
    }
    assert_eq!(timed_fk(&s.addr).0, 200);
}

#[test]
fn at_the_descriptor_limit_the_server_says_so_and_keeps_serving() {
    // The server under a limit of 48 descriptors, stderr kept.
    let mut child = Command::new("sh")
        .args(["-c", "ulimit -n 48 && exec \"$0\" view --port 0"])
        .arg(env!("CARGO_BIN_EXE_hexabot"))
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut banner = String::new();
    std::io::BufRead::read_line(&mut std::io::BufReader::new(child.stdout.take().unwrap()), &mut banner).unwrap();
    let addr = banner
        .split("http://")
        .nth(1)
        .and_then(|r| r.split('/').next())
        .unwrap()
        .to_string();
    let held: Vec<TcpStream> = (0..80).map(|_| connect(&addr)).collect();
    thread::sleep(Duration::from_millis(500));
    let alive = matches!(child.try_wait(), Ok(None));
    drop(held);
    // Once the descriptors are free again, it answers.
    let deadline = Instant::now() + CLOSE_WITHIN;
    let mut answered = false;
    while alive && !answered && Instant::now() < deadline {
        let mut c = connect(&addr);
        answered = get(&mut c, &addr, "/api/model").is_ok_and(|(status, _)| status == 200);
        thread::sleep(Duration::from_millis(100));
    }
    let status = child.try_wait().unwrap();
    let _ = child.kill();
    let _ = child.wait();
    let mut stderr = String::new();
    child.stderr.take().unwrap().read_to_string(&mut stderr).unwrap();
    assert!(
        alive && status.is_none(),
        "the server ended ({status:?}) at the descriptor limit: {stderr}"
    );
    assert!(answered, "no answer once descriptors were free: {stderr}");
    assert!(
        stderr.contains("cannot take a connection") && stderr.contains("open-file limit"),
        "the limit is not reported: {stderr}"
    );
}

/// Send `start` then `FLOOD_BYTES` of `a` without a line end; the server's answer and its
/// memory growth while the flood arrives, KiB.
fn flood(s: &Server, start: &str) -> (String, u64) {
    let before = rss_kib(s.pid());
    let mut c = connect(&s.addr);
    let mut w = c.try_clone().unwrap();
    let start = start.to_string();
    let writer = thread::spawn(move || {
        let chunk = vec![b'a'; 64 * 1024];
        let _ = w.write_all(start.as_bytes());
        for _ in 0..FLOOD_BYTES / chunk.len() {
            if w.write_all(&chunk).is_err() {
                return; // the server closed: the flood is over
            }
        }
    });
    let mut answer = Vec::new();
    let _ = c.read_to_end(&mut answer);
    let after = rss_kib(s.pid());
    writer.join().unwrap();
    (
        String::from_utf8_lossy(&answer).to_string(),
        after.saturating_sub(before),
    )
}

#[test]
fn a_request_line_or_header_without_an_end_is_refused_as_it_arrives_not_buffered() {
    let s = Server::start(&[]);
    let (answer, grew) = flood(&s, "GET /api/fk?q=");
    assert!(answer.starts_with("HTTP/1.1 414"), "{answer}");
    assert!(answer.contains("uri_too_long"), "{answer}");
    assert!(grew < FLOOD_RSS_KIB, "the server grew by {grew} KiB during the flood");
    let (answer, grew) = flood(&s, "GET / HTTP/1.1\r\nX-Flood: ");
    assert!(answer.starts_with("HTTP/1.1 431"), "{answer}");
    assert!(grew < FLOOD_RSS_KIB, "the server grew by {grew} KiB during the flood");
    assert_eq!(timed_fk(&s.addr).0, 200);
}

#[test]
fn connections_past_the_cap_get_a_clear_503_and_are_served_again_once_others_close() {
    let s = Server::start(&[]);
    let held: Vec<TcpStream> = (0..MAX_CONNECTIONS).map(|_| connect(&s.addr)).collect();
    thread::sleep(Duration::from_millis(500));
    let (status, _, body) = s.request("GET", "/api/model");
    assert_eq!(status, 503, "{}", String::from_utf8_lossy(&body));
    let v: serde_json::Value = serde_json::from_slice(&body).unwrap();
    assert_eq!(v["error"]["kind"], "busy");
    assert!(
        v["error"]["message"].as_str().unwrap().contains("512 connections"),
        "{v}"
    );
    drop(held);
    let deadline = Instant::now() + ANSWER_WITHIN;
    while s.request("GET", "/api/model").0 != 200 {
        assert!(Instant::now() < deadline, "still refused after the others closed");
        thread::sleep(Duration::from_millis(50));
    }
}

#[test]
fn a_request_whose_computation_does_not_end_does_not_stop_the_server() {
    let s = Server::start(&[]);
    let addr = s.addr.clone();
    let extreme = thread::spawn(move || {
        let mut c = connect(&addr);
        get(&mut c, &addr, "/api/fk?q=1e308,1e308,1e308").map(|(status, _)| status)
    });
    thread::sleep(Duration::from_millis(200));
    for _ in 0..3 {
        let (status, took) = timed_fk(&s.addr);
        assert_eq!(status, 200);
        assert!(
            took < ANSWER_WITHIN,
            "answered in {took:?} beside an endless computation"
        );
    }
    // Refused as bad input, or cut at the server's time budget: answered either way.
    let status = extreme.join().unwrap().unwrap();
    assert!(status == 400 || status == 503, "{status}");
}

#[test]
fn a_pipelined_keep_alive_connection_gets_every_answer_in_order() {
    let s = Server::start(&[]);
    let mut c = connect(&s.addr);
    let targets = ["/api/fk?q=0.1,0.2,0.3", "/api/model", "/nope", "/api/fk?q=0.4,-0.3,1.1"];
    let mut requests = String::new();
    for t in targets {
        requests.push_str(&format!("GET {t} HTTP/1.1\r\nHost: {}\r\n\r\n", s.addr));
    }
    c.write_all(requests.as_bytes()).unwrap();
    let statuses: Vec<u16> = targets.iter().map(|_| read_answer(&mut c).unwrap().0).collect();
    assert_eq!(statuses, [200, 200, 404, 200]);
    let (_, body) = get(&mut c, &s.addr, "/api/fk?q=0.4,-0.3,1.1").unwrap();
    let v: serde_json::Value = serde_json::from_slice(&body).unwrap();
    let want = foot_closed_form([0.4, -0.3, 1.1]);
    assert!((v["foot"][0].as_f64().unwrap() - want[0]).abs() < 1e-9, "{v}");
}

/// 200 keep-alive clients asking `/api/fk` as fast as they are answered for `run`: the
/// latencies sorted (a new connection's first request includes connecting), and the
/// count of failed requests.
fn measure_fk(addr: &str, run: Duration) -> (Vec<Duration>, u64) {
    let errors = Arc::new(AtomicU64::new(0));
    let clients: Vec<_> = (0..200)
        .map(|k| {
            let (addr, errors) = (addr.to_string(), errors.clone());
            thread::spawn(move || {
                let mut latencies = Vec::new();
                let end = Instant::now() + run;
                let mut c: Option<TcpStream> = None;
                while Instant::now() < end {
                    let q = 0.001 * (k as f64);
                    let t = Instant::now();
                    let conn = c.get_or_insert_with(|| connect(&addr));
                    match get(conn, &addr, &format!("/api/fk?q={q},0.2,-1.1")) {
                        Ok((200, _)) => latencies.push(t.elapsed()),
                        _ => {
                            errors.fetch_add(1, Ordering::Relaxed);
                            c = None;
                        }
                    }
                }
                latencies
            })
        })
        .collect();
    let mut latencies: Vec<Duration> = clients.into_iter().flat_map(|c| c.join().unwrap()).collect();
    latencies.sort();
    (latencies, errors.load(Ordering::Relaxed))
}

/// The figures for the docs: p50/p99 latency of `/api/fk` from 200 concurrent clients
/// while 50 slow clients trickle their heads and 50 clients pipeline large answers and
/// never read, and the same clients alone (the peer, in the same run), then the server's
/// memory with 1 000 half-open connections. Bounded: about 25 s, loopback only.
#[test]
#[ignore = "load figures: cargo test -p hexabot-cli --release --test view_server -- --ignored --nocapture"]
fn load_figures() {
    /// How long the 200 clients measure.
    const RUN: Duration = Duration::from_secs(5);
    let s = Server::start(&[]);
    let stop = Arc::new(AtomicBool::new(false));
    let mut abusers = Vec::new();
    // 50 slow clients: one byte of a well-formed request every 100 ms, reconnecting when
    // the server gives up on them.
    for _ in 0..50 {
        let (addr, stop) = (s.addr.clone(), stop.clone());
        abusers.push(thread::spawn(move || {
            let request = format!("GET /api/fk?q=0.1,0.2,0.3 HTTP/1.1\r\nHost: {addr}\r\n\r\n");
            while !stop.load(Ordering::Relaxed) {
                let Ok(mut c) = TcpStream::connect(&addr) else { continue };
                for b in request.bytes() {
                    if stop.load(Ordering::Relaxed) || c.write_all(&[b]).is_err() {
                        break;
                    }
                    thread::sleep(Duration::from_millis(100));
                }
            }
        }));
    }
    // 50 clients that pipeline 50 requests for three.js (~700 KB each) and never read.
    for _ in 0..50 {
        let (addr, stop) = (s.addr.clone(), stop.clone());
        abusers.push(thread::spawn(move || {
            let requests = format!("GET /assets/three.module.min.js HTTP/1.1\r\nHost: {addr}\r\n\r\n").repeat(50);
            let Ok(mut c) = TcpStream::connect(&addr) else { return };
            c.set_write_timeout(Some(Duration::from_millis(200))).unwrap();
            let _ = c.write_all(requests.as_bytes());
            while !stop.load(Ordering::Relaxed) {
                thread::sleep(Duration::from_millis(50));
            }
        }));
    }
    thread::sleep(Duration::from_millis(500));
    let (with_abuse, errors) = measure_fk(&s.addr, RUN);
    stop.store(true, Ordering::Relaxed);
    for a in abusers {
        a.join().unwrap();
    }
    thread::sleep(Duration::from_secs(6)); // the abusers' connections time out
    let (alone, errors_alone) = measure_fk(&s.addr, RUN);
    for (what, latencies, errors) in [
        ("200 clients + 50 slow + 50 non-reading", &with_abuse, errors),
        ("the same 200 clients alone", &alone, errors_alone),
    ] {
        let at = |p: f64| latencies[((latencies.len() - 1) as f64 * p) as usize];
        println!(
            "/api/fk, {what}, {} s: {} answers ({:.0}/s), {errors} errors; p50 {:.2} ms, p99 {:.2} ms, max {:.2} ms",
            RUN.as_secs(),
            latencies.len(),
            latencies.len() as f64 / RUN.as_secs_f64(),
            at(0.5).as_secs_f64() * 1e3,
            at(0.99).as_secs_f64() * 1e3,
            latencies.last().unwrap().as_secs_f64() * 1e3,
        );
    }
    // 1 000 half-open connections: a partial head each, then nothing.
    let idle = rss_kib(s.pid());
    let half_open: Vec<TcpStream> = (0..1000)
        .map(|_| {
            let mut c = connect(&s.addr);
            let _ = c.write_all(b"GET /api/fk?q=0.1");
            c
        })
        .collect();
    thread::sleep(Duration::from_secs(1));
    let held = rss_kib(s.pid());
    let t = Instant::now();
    let mut c = connect(&s.addr);
    let status = get(&mut c, &s.addr, "/api/fk?q=0.4,-0.3,1.1").map_or(0, |(status, _)| status);
    let took = t.elapsed();
    println!(
        "RSS: {idle} KiB idle, {held} KiB with 1000 half-open connections ({} past the cap of {MAX_CONNECTIONS} refused); \
         a new /api/fk meanwhile: {status} in {:.2} ms",
        1000 - MAX_CONNECTIONS,
        took.as_secs_f64() * 1e3
    );
    drop(half_open);
}
