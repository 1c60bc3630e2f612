//! The embedded scenarios and a walk give byte-identical output files on every code path
//! this processor can run (`HEXABOT_KERNEL=baseline|avx2|avx512`), and a path it cannot
//! run is refused with a message and exit code 2.
//!
//! The runs are chosen to be sharp: seed-a150 (policy `none`) crosses the knee
//! singularity and is chaotic after it, so one different last bit anywhere before the
//! crossing shows in the samples; its RK4 twin exercises the stage arithmetic; the servo
//! scenario runs the closed-form forward dynamics; the walk runs the robot's IK and tick.

use hexabot::kernels::dispatch::{Path, KERNEL_ENV};
use std::path::PathBuf;
use std::process::{Command, Output};

const BIN: &str = env!("CARGO_BIN_EXE_hexabot");
const SEED_A150: &str = include_str!("../../../scenarios/seed-a150.toml");

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("hexabot-kernel-paths-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn run(path: &str, args: &[&str]) -> Output {
    Command::new(BIN)
        .env(KERNEL_ENV, path)
        .args(args)
        .output()
        .expect("run hexabot")
}

/// The runs compared: a name and the arguments before `--out DIR`.
fn runs(dir: &std::path::Path) -> Vec<(&'static str, Vec<String>)> {
    let rk4 = dir.join("seed-a150-rk4.toml");
    std::fs::write(
        &rk4,
        SEED_A150.replace("integrator = \"euler\"", "integrator = \"rk4\""),
    )
    .unwrap();
    let s = |v: &[&str]| v.iter().map(|a| a.to_string()).collect::<Vec<_>>();
    vec![
        ("seed-a70", s(&["simulate", "--scenario", "seed-a70"])),
        ("seed-a150", s(&["simulate", "--scenario", "seed-a150"])),
        ("seed-a150-rk4", s(&["simulate", rk4.to_str().unwrap()])),
        ("a150-damped", s(&["simulate", "--scenario", "a150-damped"])),
        (
            "ellipse-step-servo",
            s(&["simulate", "--scenario", "ellipse-step-servo"]),
        ),
        ("walk", s(&["walk", "--duration", "4"])),
    ]
}

/// Every file the run wrote, by name, with its bytes.
fn outputs(path: Path, name: &str, args: &[String], dir: &std::path::Path) -> Vec<(String, Vec<u8>)> {
    let out = dir.join(format!("{name}-{path}"));
    let mut all: Vec<&str> = args.iter().map(String::as_str).collect();
    all.extend(["--out", out.to_str().unwrap()]);
    let o = run(path.name(), &all);
    assert!(
        o.status.success(),
        "{name} on {path}: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    let mut files: Vec<(String, Vec<u8>)> = std::fs::read_dir(&out)
        .unwrap()
        .map(|e| {
            let e = e.unwrap();
            (
                e.file_name().to_string_lossy().into_owned(),
                std::fs::read(e.path()).unwrap(),
            )
        })
        .collect();
    files.sort();
    assert!(files.iter().any(|(f, _)| f == "samples.csv"), "{name}: no samples.csv");
    files
}

#[test]
fn every_path_writes_the_same_bytes() {
    let dir = tmp("runs");
    let paths = Path::supported();
    for (name, args) in runs(&dir) {
        let baseline = outputs(Path::Baseline, name, &args, &dir);
        for &p in &paths[1..] {
            let other = outputs(p, name, &args, &dir);
            assert_eq!(
                baseline.iter().map(|f| &f.0).collect::<Vec<_>>(),
                other.iter().map(|f| &f.0).collect::<Vec<_>>(),
                "{name}: other files on {p}"
            );
            for ((file, a), (_, b)) in baseline.iter().zip(&other) {
                if a != b {
                    let first = String::from_utf8_lossy(a)
                        .lines()
                        .zip(String::from_utf8_lossy(b).lines())
                        .position(|(x, y)| x != y);
                    panic!("{name}: {file} differs between baseline and {p} (first line: {first:?})");
                }
            }
        }
    }
    let names: Vec<&str> = paths.iter().map(|p| p.name()).collect();
    eprintln!("kernel paths compared through the command: {}", names.join(", "));
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn a_path_the_processor_cannot_run_is_refused() {
    let dir = tmp("refused");
    let out = dir.join("out");
    let mut asks = vec![("sse9".to_string(), "names no code path")];
    if let Some(p) = Path::ALL.into_iter().find(|p| !p.is_supported()) {
        asks.push((p.name().to_string(), "cannot run that path"));
    }
    for (value, needle) in asks {
        let o = run(
            &value,
            &["simulate", "--scenario", "seed-a70", "--out", out.to_str().unwrap()],
        );
        assert_eq!(o.status.code(), Some(2), "{KERNEL_ENV}={value}");
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(err.contains(needle) && err.contains(KERNEL_ENV), "{err}");
        assert!(!out.exists(), "{KERNEL_ENV}={value}: something was written");
    }
    std::fs::remove_dir_all(&dir).ok();
}
