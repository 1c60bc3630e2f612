//! Hostile input to the `hexabot` binary: inputs that are endless or huge, names that
//! could drive a terminal or inject XML. Each case states what a user must see: exit
//! code 2, a message naming the file and the rule, a bounded message, no output file.

use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::atomic::{AtomicUsize, Ordering};

/// The longest message a refusal may print, bytes: a few quoted lines, never the input.
const MAX_MESSAGE_BYTES: usize = 4096;

fn models() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../models")
}

fn scratch() -> PathBuf {
    static N: AtomicUsize = AtomicUsize::new(0);
    let d = std::env::temp_dir().join(format!(
        "hexabot-hostile-{}-{}",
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

/// The seed leg's text with `from` replaced by `to` (once, required to be present).
fn seed_leg_with(from: &str, to: &str) -> String {
    let text = std::fs::read_to_string(models().join("seed-leg.toml")).unwrap();
    assert!(text.contains(from), "seed-leg.toml has no {from:?}");
    text.replacen(from, to, 1)
}

#[test]
fn endless_leg_file_is_refused_with_the_cap() {
    let out = hexabot(&["leg", "show", "--leg", "/dev/zero"]);
    assert_eq!(out.code, 2, "{}", out.stderr);
    assert!(
        out.stderr.contains("/dev/zero") && out.stderr.contains("4 MiB"),
        "{}",
        out.stderr
    );
}

#[test]
fn endless_leg_in_a_scenario_and_endless_targets_are_refused() {
    let dir = scratch();
    let sc = dir.join("sc.toml");
    let text =
        std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/seed-a70.toml")).unwrap();
    std::fs::write(&sc, format!("leg = \"/dev/zero\"\n{text}")).unwrap();
    let out_dir = dir.join("out");
    let out = hexabot(&["simulate", sc.to_str().unwrap(), "--out", out_dir.to_str().unwrap()]);
    assert_eq!(out.code, 2, "{}", out.stderr);
    assert!(out.stderr.contains("/dev/zero"), "{}", out.stderr);
    assert!(!out_dir.exists(), "a refused run wrote {}", out_dir.display());

    let out = hexabot(&["ik", "--input", "/dev/zero"]);
    assert_eq!(out.code, 2, "{}", out.stderr);
    assert!(
        out.stderr.contains("/dev/zero") && out.stderr.contains("GiB"),
        "{}",
        out.stderr
    );
}

#[test]
fn a_one_line_garbage_file_gives_a_short_message() {
    let dir = scratch();
    let p = dir.join("garbage.toml");
    std::fs::write(&p, "x".repeat(3 << 20)).unwrap(); // 3 MiB on one line, under the cap
    let out = hexabot(&["leg", "show", "--leg", p.to_str().unwrap()]);
    assert_eq!(out.code, 2, "{}", &out.stderr[..out.stderr.len().min(500)]);
    assert!(out.stderr.contains("garbage.toml"));
    assert!(
        out.stderr.len() <= MAX_MESSAGE_BYTES,
        "message of {} bytes",
        out.stderr.len()
    );
}

#[test]
fn names_with_control_characters_are_refused_and_never_echoed_raw() {
    let dir = scratch();
    let p = dir.join("ansi.toml");
    std::fs::write(&p, seed_leg_with("name = \"seed-leg\"", "name = \"evil\\u001b[2J\"")).unwrap();
    let out = hexabot(&["leg", "show", "--leg", p.to_str().unwrap()]);
    assert_eq!(out.code, 2, "{}", out.stderr);
    assert!(
        out.stderr.contains("U+001B") && out.stderr.contains("name"),
        "{}",
        out.stderr
    );
    assert!(!out.stderr.contains('\u{1b}') && !out.stdout.contains('\u{1b}'));

    std::fs::write(&p, seed_leg_with("name = \"coxa\"", "name = \"co\\u0007xa\"")).unwrap();
    let out = hexabot(&["leg", "show", "--leg", p.to_str().unwrap()]);
    assert_eq!(out.code, 2, "{}", out.stderr);
    assert!(
        out.stderr.contains("frame 1") && out.stderr.contains("U+0007"),
        "{}",
        out.stderr
    );
}

#[test]
fn names_with_xml_characters_export_as_valid_urdf_and_mjcf() {
    let dir = scratch();
    let p = dir.join("xml.toml");
    let evil_frame = r#"a"&<b/>'--"#;
    let text = seed_leg_with("name = \"seed-leg\"", r#"name = "leg\"><inject/><x y=\"--""#).replacen(
        "name = \"coxa\"",
        &format!("name = {}", toml_string(evil_frame)),
        1,
    );
    std::fs::write(&p, text).unwrap();
    for format in ["urdf", "mjcf"] {
        let out_file = dir.join(format!("leg.{format}"));
        let out = hexabot(&[
            "export",
            "--leg",
            p.to_str().unwrap(),
            "--format",
            format,
            "--out",
            out_file.to_str().unwrap(),
        ]);
        assert_eq!(out.code, 0, "{}", out.stderr);
        let xml = std::fs::read_to_string(&out_file).unwrap();
        let outside_comments: String = xml
            .split("<!--")
            .enumerate()
            .map(|(i, part)| {
                if i == 0 {
                    part
                } else {
                    part.split_once("-->").map_or("", |(_, rest)| rest)
                }
            })
            .collect();
        assert!(
            !outside_comments.contains("<inject"),
            "{format}: a name injected an element"
        );
        if format == "urdf" {
            let robot = urdf_rs::read_from_string(&xml).expect("valid URDF");
            assert!(
                robot.links.iter().any(|l| l.name == evil_frame),
                "{format}: the frame's name did not round-trip"
            );
            assert_eq!(robot.name, r#"leg"><inject/><x y="--"#);
        }
        // Every comment is well formed: no "--" inside one.
        for c in xml.split("<!--").skip(1) {
            let body = c.split("-->").next().unwrap();
            assert!(!body.contains("--"), "{format}: comment holds --: {body}");
        }
    }
}

fn toml_string(s: &str) -> String {
    format!("\"{}\"", s.replace('\\', "\\\\").replace('"', "\\\""))
}

/// The default robot file's text with `from` replaced by `to` (once, required present).
fn robot_with(from: &str, to: &str) -> String {
    let text = std::fs::read_to_string(models().join("hexabot.toml")).unwrap();
    assert!(text.contains(from), "hexabot.toml has no {from:?}");
    text.replacen(from, to, 1)
}

#[test]
fn extra_array_elements_are_refused_with_the_count() {
    let dir = scratch();
    let leg = dir.join("leg.toml");
    for (from, to) in [
        ("gravity = [0.0, 0.0, -9.81]", "gravity = [0.0, 0.0, -9.81, 5.0]"),
        ("com = [45.0, 0.0, 0.0]", "com = [45.0, 0.0, 0.0, 9.0]"),
    ] {
        std::fs::write(&leg, seed_leg_with(from, to)).unwrap();
        let out = hexabot(&["leg", "show", "--leg", leg.to_str().unwrap()]);
        assert_eq!(out.code, 2, "{to}: {}", out.stderr);
        assert!(
            out.stderr.contains("exactly 3") && out.stderr.contains("found 4"),
            "{to}: {}",
            out.stderr
        );
    }
    let robot = dir.join("robot.toml");
    std::fs::write(
        &robot,
        robot_with("mount = [100.0, 50.0, 0.0]", "mount = [100.0, 50.0, 0.0, 5.0]"),
    )
    .unwrap();
    let out = hexabot(&["robot", "show", robot.to_str().unwrap()]);
    assert_eq!(out.code, 2, "{}", out.stderr);
    assert!(out.stderr.contains("found 4"), "{}", out.stderr);
    let limited = std::fs::read_to_string(models().join("long-leg.toml")).unwrap();
    let first = limited.find("limits = [").expect("long-leg.toml has limits");
    let end = first + limited[first..].find(']').unwrap();
    let bad = format!("{}, 3.0{}", &limited[..end], &limited[end..]);
    std::fs::write(&leg, bad).unwrap();
    let out = hexabot(&["leg", "show", "--leg", leg.to_str().unwrap()]);
    assert_eq!(out.code, 2, "{}", out.stderr);
    assert!(
        out.stderr.contains("exactly 2") && out.stderr.contains("found 3"),
        "{}",
        out.stderr
    );
}

#[test]
fn unknown_keys_in_a_zero_profile_are_refused() {
    let dir = scratch();
    let text = std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/seed-a70.toml"))
        .unwrap()
        .replacen(
            "y = { profile = \"zero\" }",
            "y = { profile = \"zero\", amplitude = 70.0 }",
            1,
        );
    let sc = dir.join("sc.toml");
    std::fs::write(&sc, text).unwrap();
    let out_dir = dir.join("out");
    let out = hexabot(&["simulate", sc.to_str().unwrap(), "--out", out_dir.to_str().unwrap()]);
    assert_eq!(out.code, 2, "{}", out.stderr);
    assert!(out.stderr.contains("unknown field `amplitude`"), "{}", out.stderr);
    assert!(!out_dir.exists());
}

#[test]
fn singularity_margins_outside_their_range_name_the_field() {
    let dir = scratch();
    let robot = dir.join("robot.toml");
    for value in ["-10.0", "200.0", "90.0"] {
        std::fs::write(
            &robot,
            robot_with(
                "singularity_knee_angle = 10.0",
                &format!("singularity_knee_angle = {value}"),
            ),
        )
        .unwrap();
        let out = hexabot(&["robot", "show", robot.to_str().unwrap()]);
        assert_eq!(out.code, 2, "{value}: {}", out.stderr);
        assert!(
            out.stderr.contains("limits.singularity_knee_angle") && out.stderr.contains(value.trim_end_matches(".0")),
            "{value}: {}",
            out.stderr
        );
    }
}

#[test]
fn negative_counts_name_the_flag() {
    for args in [
        &["singularity", "--grid", "-1", "--out", "/tmp/never.csv"][..],
        &["simulate", "--decimation", "-5"][..],
    ] {
        let out = hexabot(args);
        assert_eq!(out.code, 2, "{args:?}: {}", out.stderr);
        assert!(
            out.stderr.contains(args[1]) && out.stderr.contains(args[2]),
            "{args:?}: {}",
            out.stderr
        );
        assert!(!out.stderr.contains("unexpected argument"), "{args:?}: {}", out.stderr);
    }
}

#[test]
fn walk_flags_beyond_the_domain_are_refused_before_any_work_naming_the_flag() {
    let dir = scratch();
    let out_dir = dir.join("w");
    for (args, flag) in [
        (&["--speed", "1e308"][..], "--speed"),
        (&["--lateral", "1e308", "--allow-infeasible"][..], "--lateral"),
        (&["--duration", "1e9"][..], "--duration"),
        (&["--rate", "1e9"][..], "--rate"),
        (&["--step-height", "1e308"][..], "--step-height"),
        (&["--cycle-time", "1e-9"][..], "--cycle-time"),
        (&["--duration", "86000", "--output-rate", "1000"][..], "--output-rate"),
    ] {
        let mut all = vec!["walk", "--out", out_dir.to_str().unwrap()];
        all.extend_from_slice(args);
        let start = std::time::Instant::now();
        let out = hexabot(&all);
        assert_eq!(out.code, 2, "{args:?}: {}", out.stderr);
        assert!(out.stderr.contains(flag), "{args:?}: {}", out.stderr);
        assert!(
            start.elapsed() < std::time::Duration::from_secs(5),
            "{args:?}: refused only after {:?}",
            start.elapsed()
        );
        assert!(!out_dir.exists());
    }
}

#[test]
fn masses_and_gravity_beyond_the_domain_are_refused_not_printed_as_inf() {
    let dir = scratch();
    let leg = dir.join("leg.toml");
    for (from, to, word) in [
        ("mass = 80.0", "mass = 1.7976931348623157e308", "mass"),
        ("gravity = [0.0, 0.0, -9.81]", "gravity = [0.0, 0.0, -1e300]", "gravity"),
    ] {
        std::fs::write(&leg, seed_leg_with(from, to)).unwrap();
        let out = hexabot(&["leg", "show", "--leg", leg.to_str().unwrap()]);
        assert_eq!(out.code, 2, "{to}: {}", out.stderr);
        assert!(
            out.stderr.contains(word) && out.stderr.contains("domain"),
            "{to}: {}",
            out.stderr
        );
        assert!(!out.stdout.contains("inf"), "{to}: {}", out.stdout);
    }
}

#[test]
fn a_full_standard_output_is_an_error_with_a_message_not_a_panic() {
    for args in [
        &["leg", "show"][..],
        &["fk", "--q", "0.1,0.2,0.3"][..],
        &["robot", "show", "--json"][..],
    ] {
        let full = std::fs::OpenOptions::new().write(true).open("/dev/full").unwrap();
        let o = Command::new(env!("CARGO_BIN_EXE_hexabot"))
            .args(args)
            .stdout(full)
            .output()
            .unwrap();
        let stderr = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(1), "{args:?}: {stderr}");
        assert!(stderr.contains("cannot write to standard output"), "{args:?}: {stderr}");
        assert!(!stderr.contains("panicked"), "{args:?}: {stderr}");
    }
}

#[test]
fn a_scenario_at_the_step_cap_is_refused_before_any_work_naming_decimation() {
    let dir = scratch();
    let base =
        std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/seed-a70.toml")).unwrap();
    // 10⁸ steps of 40 ns: at the library's step cap, every step recorded
    let text = base.replacen("dt = 0.001 ", "dt = 0.00000004 ", 1);
    assert_ne!(text, base, "seed-a70.toml's dt line changed");
    let sc = dir.join("cap.toml");
    std::fs::write(&sc, &text).unwrap();
    let out_dir = dir.join("out");
    let start = std::time::Instant::now();
    let out = hexabot(&["simulate", sc.to_str().unwrap(), "--out", out_dir.to_str().unwrap()]);
    assert_eq!(out.code, 2, "{}", out.stderr);
    assert!(
        out.stderr.contains("decimation") && out.stderr.contains("100000000"),
        "{}",
        out.stderr
    );
    assert!(
        start.elapsed() < std::time::Duration::from_secs(5),
        "refused only after {:?}",
        start.elapsed()
    );
    assert!(!out_dir.exists());
    // the servo scenario at 10⁷ steps: refused for its [dynamics] table even when decimated
    let servo =
        std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/seed-a70-servo.toml"))
            .unwrap();
    let dt_line = servo.lines().find(|l| l.starts_with("dt = ")).unwrap();
    let servo = servo.replacen(dt_line, "dt = 0.0000004\ndecimation = 1000", 1);
    std::fs::write(&sc, servo).unwrap();
    let out = hexabot(&["simulate", sc.to_str().unwrap(), "--out", out_dir.to_str().unwrap()]);
    assert_eq!(out.code, 2, "{}", out.stderr);
    assert!(out.stderr.contains("[dynamics]"), "{}", out.stderr);
}

#[test]
fn plot_refuses_samples_whose_time_goes_back() {
    let dir = scratch();
    let run = dir.join("run");
    let out = hexabot(&["simulate", "--out", run.to_str().unwrap()]);
    assert_eq!(out.code, 0, "{}", out.stderr);
    let text = std::fs::read_to_string(run.join("samples.csv")).unwrap();
    let mut lines: Vec<&str> = text.lines().collect();
    lines.swap(6, 7); // rows 6 and 7 (file lines 7 and 8): t = 0.005 and 0.006 s
    let bad = dir.join("bad.csv");
    std::fs::write(&bad, lines.join("\n") + "\n").unwrap();
    let figs = dir.join("figs");
    let out = hexabot(&["plot", bad.to_str().unwrap(), "--out", figs.to_str().unwrap()]);
    assert_eq!(out.code, 2, "{}", out.stderr);
    assert!(
        out.stderr.contains("line 8") && out.stderr.contains("before the previous"),
        "{}",
        out.stderr
    );
    assert!(!figs.exists());
}

#[test]
fn a_tolerance_beyond_the_numeric_domain_is_refused_naming_the_flag_and_bound() {
    // 1e308 mm: finite, but the gradient's ½·tol² overflows; the domain's longest length is
    // 1e6 m = 1e9 mm (the seed leg's unit is mm)
    for method in ["gradient", "lm", "newton"] {
        let out = hexabot(&[
            "ik",
            "--target",
            "100,50,-50",
            "--method",
            method,
            "--tolerance",
            "1e308",
            "--json",
        ]);
        assert_eq!(out.code, 2, "{method}: {}", out.stderr);
        for s in [&out.stdout, &out.stderr] {
            assert!(!s.contains("inf") && !s.contains("NaN"), "{method}: {s}");
        }
        assert!(
            out.stderr.contains("--tolerance") && out.stderr.contains("1e9 mm"),
            "{method}: {}",
            out.stderr
        );
    }
    // the bound itself is a valid tolerance
    let out = hexabot(&["ik", "--target", "100,50,-50", "--method", "lm", "--tolerance", "1e9"]);
    assert_eq!(out.code, 0, "{}", out.stderr);
}

#[test]
fn iteration_caps_beyond_the_commands_limits_are_refused_before_any_work() {
    // one solve: an unreachable target would run to the cap (hours at usize::MAX)
    let out = hexabot(&[
        "ik",
        "--target",
        "350,0,0",
        "--method",
        "gradient",
        "--max-iterations",
        "18446744073709551615",
    ]);
    assert_eq!(out.code, 2, "{}", out.stderr);
    assert!(
        out.stderr.contains("--max-iterations") && out.stderr.contains("10000000"),
        "{}",
        out.stderr
    );
    // a batch: 20 000 targets × the gradient's default 200 000 iterations = 4e9 is allowed;
    // × 1 000 000 = 2e10 is beyond the 1e10 in all
    let dir = scratch();
    let input = dir.join("targets.csv");
    let mut text = String::from("x [mm],y [mm],z [mm]\n");
    for _ in 0..20_000 {
        text.push_str("350,0,0\n");
    }
    std::fs::write(&input, text).unwrap();
    let out_csv = dir.join("out.csv");
    let out = hexabot(&[
        "ik",
        "--input",
        input.to_str().unwrap(),
        "--method",
        "gradient",
        "--max-iterations",
        "1000000",
        "--out",
        out_csv.to_str().unwrap(),
    ]);
    assert_eq!(out.code, 2, "{}", out.stderr);
    assert!(
        out.stderr.contains("targets.csv") && out.stderr.contains("--max-iterations") && out.stderr.contains("1e10"),
        "{}",
        out.stderr
    );
    assert!(!out_csv.exists(), "a refused run wrote its output");
    let _ = std::fs::remove_dir_all(&dir);
}

/// Standard error closed by its reader (a pipe into a program that exited): the command
/// never panics over the message it cannot write (exit code 101). It ends as Unix tools
/// do with a closed pipe (SIGPIPE, the default action it restores), or with its own code.
#[test]
fn a_closed_standard_error_never_turns_an_exit_into_a_panic() {
    use std::os::unix::process::ExitStatusExt;
    use std::process::Stdio;
    let run = |args: &[&str]| {
        let mut child = Command::new(env!("CARGO_BIN_EXE_hexabot"))
            .args(args)
            .stdout(Stdio::null())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        drop(child.stderr.take()); // the reader goes away before the command writes
        child.wait().unwrap()
    };
    for args in [
        &["fk", "--q", "1e308,0,0"][..],     // refused: an error message
        &["ik", "--target", "5000,0,0"][..], // out of reach: an error message
    ] {
        let status = run(args);
        let ok = status.code() == Some(2) || status.signal() == Some(libc_sigpipe());
        assert!(ok, "{args:?} ended with {status:?}");
    }
}

/// SIGPIPE's number on Linux and the BSDs.
fn libc_sigpipe() -> i32 {
    13
}
