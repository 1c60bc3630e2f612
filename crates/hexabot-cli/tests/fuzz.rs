//! A seeded fuzz battery of the `hexabot` binary: random flags, leg files and scenario
//! files with values at the edge of the number range (±1e308, denormals, huge counts,
//! zero, negative), each run under a time limit. Whatever the input, the binary
//!
//! * exits 0 (the input is valid) or 2 (bad input, with a message) — never a panic (101),
//!   a crash or an internal error (1),
//! * prints no NaN or infinity in its standard output,
//! * leaves no output file or directory behind when it refuses, and no temporary file,
//! * finishes within [`CASE_TIME_LIMIT`] (a hang or unbounded work is a failure).
//!
//! And `hexabot view` (one leg server, one robot server, started once) answers random
//! query strings on its routes within [`ANSWER_WITHIN`] with 200 and JSON without NaN or
//! infinity, or with a 4xx and a JSON error, and keeps answering.
//!
//! The seed is fixed ([`FUZZ_SEED`]; proptest's regression file records any failure), so a
//! CI run is repeatable; `PROPTEST_CASES` raises the count and `PROPTEST_RNG_SEED` draws
//! other cases, for a longer local campaign.

mod view_fixture;

use proptest::prelude::*;
use proptest::test_runner::{Config, FileFailurePersistence};
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::{Duration, Instant};

/// The longest a single refused or accepted input may run, s: a valid run of the
/// defaults takes well under a second; anything close to this is unbounded work.
const CASE_TIME_LIMIT: Duration = Duration::from_secs(20);

/// Cases per property in CI; each case starts the binary once or twice (~10–50 ms).
const CASES: u32 = 48;

fn models() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../models")
}

fn scenarios() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios")
}

fn scratch() -> PathBuf {
    static N: AtomicUsize = AtomicUsize::new(0);
    let d = std::env::temp_dir().join(format!(
        "hexabot-fuzz-{}-{}",
        std::process::id(),
        N.fetch_add(1, Ordering::SeqCst)
    ));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Numbers a fuzzer tries first: the edges of f64 and of the physics.
fn edge_number() -> impl Strategy<Value = f64> {
    prop_oneof![
        Just(0.0),
        Just(-0.0),
        Just(1e308),
        Just(-1e308),
        Just(f64::MAX),
        Just(f64::MIN_POSITIVE),
        Just(5e-324),
        Just(-5e-324),
        Just(1e20),
        Just(1e9),
        Just(-1.0),
        Just(1e-9),
        Just(1e-300),
        -1e3..1e3f64,
        any::<f64>().prop_filter("finite", |v| v.is_finite()),
    ]
}

fn fmt(v: f64) -> String {
    format!("{v:e}")
}

struct Run {
    code: Option<i32>,
    stdout: String,
    stderr: String,
    elapsed: Duration,
}

/// Run the binary in `dir` with a time limit; a run past the limit is killed and
/// reported with `code: None`.
fn run(dir: &Path, args: &[String]) -> Run {
    let start = Instant::now();
    let mut child = Command::new(env!("CARGO_BIN_EXE_hexabot"))
        .args(args)
        .current_dir(dir)
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let (mut so, mut se) = (child.stdout.take().unwrap(), child.stderr.take().unwrap());
    let out_t = std::thread::spawn(move || {
        let mut s = Vec::new();
        let _ = std::io::Read::read_to_end(&mut so, &mut s);
        s
    });
    let err_t = std::thread::spawn(move || {
        let mut s = Vec::new();
        let _ = std::io::Read::read_to_end(&mut se, &mut s);
        s
    });
    let code = loop {
        if let Some(status) = child.try_wait().unwrap() {
            break status.code();
        }
        if start.elapsed() > CASE_TIME_LIMIT {
            let _ = child.kill();
            let _ = child.wait();
            break None;
        }
        std::thread::sleep(Duration::from_millis(5));
    };
    let elapsed = start.elapsed();
    let stdout = String::from_utf8_lossy(&out_t.join().unwrap()).into_owned();
    let stderr = String::from_utf8_lossy(&err_t.join().unwrap()).into_owned();
    Run {
        code,
        stdout,
        stderr,
        elapsed,
    }
}

/// Words that mean a non-finite number in the binary's text, CSV or JSON output.
fn has_non_finite(s: &str) -> bool {
    s.split(|c: char| !(c.is_ascii_alphanumeric() || c == '.' || c == '-' || c == '+'))
        .any(|w| {
            matches!(
                w.trim_start_matches(['-', '+']),
                "NaN" | "nan" | "inf" | "Infinity" | "infinity" | "Inf"
            )
        })
}

/// The properties every run must have; `outputs` are the paths it was told to write.
fn check(args: &[String], dir: &Path, r: &Run, outputs: &[&str]) -> Result<(), TestCaseError> {
    let what = format!("hexabot {}", args.join(" "));
    let Some(code) = r.code else {
        return Err(TestCaseError::fail(format!(
            "{what}: no answer within {CASE_TIME_LIMIT:?}"
        )));
    };
    prop_assert!(
        code == 0 || code == 2,
        "{what}: exit {code} after {:?}\nstderr: {}",
        r.elapsed,
        &r.stderr[..r.stderr.len().min(2000)]
    );
    prop_assert!(
        !has_non_finite(&r.stdout),
        "{what}: non-finite number in the output:\n{}",
        &r.stdout[..r.stdout.len().min(2000)]
    );
    if code == 2 {
        prop_assert!(!r.stderr.trim().is_empty(), "{what}: refused without a message");
        for o in outputs {
            prop_assert!(!dir.join(o).exists(), "{what}: refused but left {o}");
        }
    }
    for entry in std::fs::read_dir(dir).unwrap() {
        let name = entry.unwrap().file_name().to_string_lossy().into_owned();
        prop_assert!(
            !name.contains(".tmp") && !name.starts_with(".hexabot"),
            "{what}: left the temporary {name}"
        );
    }
    if code == 0 {
        for o in outputs {
            let p = dir.join(o);
            if p.is_file() {
                let text = std::fs::read_to_string(&p).unwrap_or_default();
                prop_assert!(!has_non_finite(&text), "{what}: non-finite number in {o}");
            }
        }
    }
    Ok(())
}

/// The battery's seed (any u64; changing it draws other cases).
const FUZZ_SEED: u64 = 0x6865_7861_626f_7421;

/// [`FUZZ_SEED`], or `PROPTEST_RNG_SEED` when set.
fn seed() -> u64 {
    std::env::var("PROPTEST_RNG_SEED")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(FUZZ_SEED)
}

fn config() -> Config {
    Config {
        cases: std::env::var("PROPTEST_CASES")
            .ok()
            .and_then(|v| v.parse().ok())
            .unwrap_or(CASES),
        failure_persistence: Some(Box::new(FileFailurePersistence::WithSource("regressions"))),
        rng_algorithm: proptest::test_runner::RngAlgorithm::ChaCha,
        // proptest draws a random seed unless told: fixed here, PROPTEST_RNG_SEED for another
        rng_seed: proptest::test_runner::RngSeed::Fixed(seed()),
        ..Config::default()
    }
}

proptest! {
    #![proptest_config(config())]

    #[test]
    fn joint_value_flags(
        cmd in prop::sample::select(vec!["fk", "jacobian", "singularity", "dynamics"]),
        q in [edge_number(), edge_number(), edge_number()],
        qd in [edge_number(), edge_number(), edge_number()],
        deg in any::<bool>(),
        json in any::<bool>(),
    ) {
        let dir = scratch();
        let mut args = vec![cmd.to_string(), "--q".into(), format!("{},{},{}", fmt(q[0]), fmt(q[1]), fmt(q[2]))];
        if cmd == "dynamics" {
            args.extend(["--qd".into(), format!("{},{},{}", fmt(qd[0]), fmt(qd[1]), fmt(qd[2]))]);
            args.extend(["--tau".into(), format!("{},{},{}", fmt(qd[2]), fmt(qd[0]), fmt(q[1]))]);
        }
        if deg { args.push("--deg".into()); }
        if json { args.push("--json".into()); }
        let r = run(&dir, &args);
        let verdict = check(&args, &dir, &r, &[]);
        let _ = std::fs::remove_dir_all(&dir); // each case leaves nothing behind
        verdict?;
    }

    #[test]
    fn ik_flags(
        target in [edge_number(), edge_number(), edge_number()],
        seed in [edge_number(), edge_number(), edge_number()],
        method in prop::sample::select(vec!["analytic", "lm", "newton", "gradient"]),
        tolerance in edge_number(),
        // iteration caps at the edges (the largest accepted cap itself is left out: in a
        // debug build a gradient run to ten million iterations takes about the case's limit)
        iterations in prop::option::of(prop::sample::select(vec![
            "0", "1", "1000", "10000001", "18446744073709551615", "-1", "1e3", "abc",
        ])),
        json in any::<bool>(),
    ) {
        let dir = scratch();
        let mut args = vec![
            "ik".to_string(), "--target".into(), format!("{},{},{}", fmt(target[0]), fmt(target[1]), fmt(target[2])),
            "--method".into(), method.to_string(),
        ];
        if method != "analytic" {
            args.extend(["--seed".into(), format!("{},{},{}", fmt(seed[0]), fmt(seed[1]), fmt(seed[2]))]);
            args.extend(["--tolerance".into(), fmt(tolerance)]);
            if let Some(n) = iterations {
                args.extend(["--max-iterations".into(), n.to_string()]);
            }
        }
        if json { args.push("--json".into()); }
        let r = run(&dir, &args);
        let verdict = check(&args, &dir, &r, &[]);
        let _ = std::fs::remove_dir_all(&dir); // each case leaves nothing behind
        verdict?;
    }

    #[test]
    fn leg_file_values(
        field in prop::sample::select(vec!["d = 50.0", "d = 90.0", "r = 20.0", "alpha = 90.0", "theta = 0.0", "mass = 80.0"]),
        value in edge_number(),
        cmd in prop::sample::select(vec!["leg show", "fk", "jacobian", "singularity", "dynamics", "export urdf", "export mjcf"]),
    ) {
        let dir = scratch();
        let text = std::fs::read_to_string(models().join("seed-leg.toml")).unwrap();
        let key = field.split(" =").next().unwrap();
        let text = text.replacen(field, &format!("{key} = {}", fmt(value)), 1);
        std::fs::write(dir.join("leg.toml"), text).unwrap();
        let mut args: Vec<String> = cmd.split(' ').map(String::from).collect();
        let mut outputs = vec![];
        if args[0] == "export" {
            let format = args.pop().unwrap();
            args.extend(["--format".into(), format, "--out".into(), "leg.xml".into()]);
            outputs.push("leg.xml");
        }
        args.extend(["--leg".into(), "leg.toml".into()]);
        if matches!(args[0].as_str(), "fk" | "jacobian" | "dynamics") {
            args.extend(["--q".into(), "0.5,0.3,-1.2".into()]);
        }
        if args[0] == "dynamics" {
            args.extend(["--qd".into(), "0.1,0.2,0.3".into(), "--qdd".into(), "1,2,3".into()]);
        }
        let r = run(&dir, &args);
        let verdict = check(&args, &dir, &r, &outputs);
        let _ = std::fs::remove_dir_all(&dir); // each case leaves nothing behind
        verdict?;
    }

    #[test]
    fn scenario_values(
        base in prop::sample::select(vec!["seed-a70.toml", "ellipse-step.toml", "line.toml", "a150-damped.toml"]),
        key in prop::sample::select(vec!["duration", "dt", "amplitude", "omega", "period", "gain", "max_damping", "det_threshold", "decimation"]),
        value in edge_number(),
    ) {
        // legitimately long runs (10⁵ steps and more in a debug build) are not this test's
        // subject; the bounds on work are (tests/hostile_input.rs)
        prop_assume!(!(key == "duration" && value > 60.0 && value <= 1e6));
        prop_assume!(!(key == "dt" && value > 0.0 && value < 1e-4));
        let text = std::fs::read_to_string(scenarios().join(base)).unwrap();
        // Replace the first `key = number` (inline tables included) by the fuzzed value.
        let re_at = text.find(&format!("{key} = ")).or_else(|| text.find(&format!("{key}=")));
        prop_assume!(re_at.is_some());
        let at = re_at.unwrap() + key.len();
        let rest = &text[at..];
        let start = at + rest.find(|c: char| c == '-' || c.is_ascii_digit()).unwrap();
        let end = start + text[start..].find(|c: char| !(c.is_ascii_alphanumeric() || c == '.' || c == '-' || c == '+' || c == '_')).unwrap_or(text.len() - start);
        let value_text = if key == "decimation" { format!("{}", value.abs().min(1e18) as u64) } else { fmt(value) };
        let text = format!("{}{}{}", &text[..start], value_text, &text[end..]);
        let dir = scratch();
        std::fs::write(dir.join("sc.toml"), text).unwrap();
        let args: Vec<String> = vec!["simulate".into(), "sc.toml".into(), "--out".into(), "run".into()];
        let r = run(&dir, &args);
        let verdict = check(&args, &dir, &r, &["run"]);
        let _ = std::fs::remove_dir_all(&dir); // each case leaves nothing behind
        verdict?;
    }

    #[test]
    fn walk_flags(
        flag in prop::sample::select(vec!["--speed", "--lateral", "--yaw-rate", "--duration", "--step-height", "--cycle-time", "--rate", "--output-rate"]),
        value in edge_number(),
        allow in any::<bool>(),
    ) {
        // legitimately long walks (minutes of ticks in a debug build) are not this test's
        // subject; the bounds on work are (tests/hostile_input.rs)
        prop_assume!(!(flag == "--duration" && value > 60.0 && value <= 86_400.0));
        let dir = scratch();
        let mut args: Vec<String> = vec!["walk".into(), flag.to_string(), fmt(value), "--out".into(), "w".into()];
        if flag != "--duration" {
            args.extend(["--duration".into(), "2".into()]);
        }
        if allow { args.push("--allow-infeasible".into()); }
        let r = run(&dir, &args);
        let verdict = check(&args, &dir, &r, &["w"]);
        let _ = std::fs::remove_dir_all(&dir); // each case leaves nothing behind
        verdict?;
    }
}

/// How soon the view must answer a query (its slowest route answers in milliseconds).
const ANSWER_WITHIN: Duration = Duration::from_secs(5);

/// A query value: edge numbers in lists of 0–4, or text that is not a number.
fn query_value() -> impl Strategy<Value = String> {
    prop_oneof![
        prop::collection::vec(edge_number(), 0..5).prop_map(|v| v
            .iter()
            .map(|x| fmt(*x))
            .collect::<Vec<_>>()
            .join(",")),
        prop::sample::select(vec![
            "",
            ",",
            ",,,",
            "nan,0,0",
            "inf,0,0",
            "-inf,1,2",
            "1e309,0,0",
            "0x10,0,0",
            "%31,2,3",
            "1%2C2%2C3",
            "1;2;3",
            "\u{0}",
            "%00",
            "%ZZ",
            "0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0",
            "1e-400,0,0",
        ])
        .prop_map(str::to_string),
    ]
}

/// A query string: known and unknown names, repeated or missing values.
fn query_string() -> impl Strategy<Value = String> {
    let name = prop::sample::select(vec!["q", "translate", "rpy", "Q", "q[]", "", "x"]);
    prop::collection::vec((name, query_value(), any::<bool>()), 0..4).prop_map(|parts| {
        parts
            .into_iter()
            .map(|(n, v, eq)| if eq { format!("{n}={v}") } else { n.to_string() })
            .collect::<Vec<_>>()
            .join("&")
    })
}

/// One case: `GET route?query` on the leg's or the robot's server.
fn view_case(
    servers: (&view_fixture::Server, &view_fixture::Server),
    route: &str,
    robot: bool,
    query: &str,
) -> Result<(), TestCaseError> {
    let server = if robot { servers.1 } else { servers.0 };
    // percent-encode what a request line cannot carry raw (spaces, controls, non-ASCII)
    let target: String = format!("{route}?{query}")
        .bytes()
        .map(|b| {
            if b.is_ascii_graphic() {
                (b as char).to_string()
            } else {
                format!("%{b:02X}")
            }
        })
        .collect();
    let start = Instant::now();
    let (status, _, body) = server.request("GET", &target);
    let elapsed = start.elapsed();
    let text = String::from_utf8_lossy(&body).into_owned();
    prop_assert!(elapsed < ANSWER_WITHIN, "GET {target}: answered after {elapsed:?}");
    prop_assert!(
        status == 200 || (400..500).contains(&status),
        "GET {target}: status {status}: {text}"
    );
    prop_assert!(
        serde_json::from_str::<serde_json::Value>(&text).is_ok(),
        "GET {target}: not JSON: {text}"
    );
    // an answer's numbers are finite (a refusal's message may name the NaN it refuses)
    if status == 200 {
        prop_assert!(!has_non_finite(&text), "GET {target}: non-finite number: {text}");
    }
    // and the server still answers a well-formed request
    let (status, _, _) = server.request("GET", "/api/model");
    prop_assert_eq!(status, 200, "after GET {}", target);
    Ok(())
}

/// The view's routes under random query strings: the two servers live for the whole run
/// and are killed when it ends (a `proptest!` function could not own them).
#[test]
fn view_query_strings() {
    let leg = view_fixture::Server::start(&[]);
    let robot = view_fixture::Server::start(&["--robot"]);
    // config() carries the battery's fixed seed; no regression file for this runner
    let mut runner = proptest::test_runner::TestRunner::new(Config {
        failure_persistence: None,
        ..config()
    });
    let strategy = (
        prop::sample::select(vec!["/api/fk", "/api/robot/fk", "/api/robot/pose", "/api/model"]),
        any::<bool>(),
        query_string(),
    );
    let result = runner.run(&strategy, |(route, on_robot, query)| {
        view_case((&leg, &robot), route, on_robot, &query)
    });
    if let Err(e) = result {
        panic!("{e}");
    }
}
