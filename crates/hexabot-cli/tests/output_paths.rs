//! Output paths never lose a file: a failed write leaves no temporary behind, an output
//! directory is replaced only when hexabot wrote it (its marker file) and never when it
//! holds an input, and a bad `--out` is refused (exit 2, naming the flag) before any work.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn fresh_dir(name: &str) -> PathBuf {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(name);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn hexabot(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_hexabot")).args(args).output().unwrap()
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).to_string()
}

fn names(dir: &Path) -> Vec<String> {
    let mut n: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    n.sort();
    n
}

/// A batch input of `rows` seed-leg configurations, degrees.
fn write_batch_input(path: &Path, rows: usize) {
    let mut csv = String::from("q1 [deg],q2 [deg],q3 [deg]\n");
    for k in 0..rows {
        csv.push_str(&format!("{},{},-90\n", k % 90, (k * 7) % 60));
    }
    std::fs::write(path, csv).unwrap();
}

#[test]
fn a_failed_final_flush_leaves_no_temporary_behind() {
    let dir = fresh_dir("output-flush");
    let input = dir.join("in.csv");
    write_batch_input(&input, 2000); // ~100 KB of output, written at the final flush
    let out = dir.join("out.csv");
    // A file-size limit of a few KiB; SIGXFSZ ignored so the write fails with EFBIG.
    let o = Command::new("sh")
        .args([
            "-c",
            "trap '' XFSZ; ulimit -f 8 && exec \"$0\" fk --input \"$1\" --out \"$2\"",
        ])
        .arg(env!("CARGO_BIN_EXE_hexabot"))
        .arg(&input)
        .arg(&out)
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    assert!(stderr(&o).contains("write failed"), "{}", stderr(&o));
    assert_eq!(names(&dir), ["in.csv"], "only the input is left");
}

#[test]
fn an_unrelated_directory_is_never_replaced() {
    let dir = fresh_dir("output-photos");
    let photos = dir.join("photos");
    std::fs::create_dir(&photos).unwrap();
    std::fs::write(photos.join("holiday.jpg"), "not a hexabot output").unwrap();
    for args in [vec!["simulate", "--out"], vec!["walk", "--duration", "1", "--out"]] {
        let mut args = args.clone();
        args.push(photos.to_str().unwrap());
        let o = hexabot(&args);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", stderr(&o));
        assert!(
            stderr(&o).contains("--out") && stderr(&o).contains("photos"),
            "{}",
            stderr(&o)
        );
        assert_eq!(names(&photos), ["holiday.jpg"], "{args:?}");
    }
    // An empty directory may be filled.
    let empty = dir.join("empty");
    std::fs::create_dir(&empty).unwrap();
    let o = hexabot(&["simulate", "--out", empty.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
}

#[test]
fn a_previous_output_is_replaced_and_one_that_holds_the_input_is_not() {
    let dir = fresh_dir("output-replace");
    let out = dir.join("out");
    let o = hexabot(&["simulate", "--out", out.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(out.join(".hexabot-output").is_file());
    // hexabot's own output: replaced whole by the next run.
    std::fs::write(out.join("stale.txt"), "from an earlier run").unwrap();
    let o = hexabot(&["simulate", "--out", out.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(!out.join("stale.txt").exists());
    // plot of out/samples.csv into out would delete its own input.
    let samples = out.join("samples.csv");
    let before = std::fs::read(&samples).unwrap();
    for target in [out.clone(), dir.clone()] {
        let o = hexabot(&["plot", samples.to_str().unwrap(), "--out", target.to_str().unwrap()]);
        assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
        assert!(
            stderr(&o).contains("--out") && stderr(&o).contains("holds the input"),
            "{}",
            stderr(&o)
        );
    }
    assert_eq!(std::fs::read(&samples).unwrap(), before);
    let o = hexabot(&[
        "plot",
        samples.to_str().unwrap(),
        "--out",
        dir.join("plots").to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
}

#[test]
fn bad_output_paths_are_refused_with_exit_2_naming_the_flag_before_any_work() {
    let dir = fresh_dir("output-paths");
    let input = dir.join("in.csv");
    write_batch_input(&input, 3);
    let file = dir.join("a-file");
    std::fs::write(&file, "x").unwrap();
    let (d, f, i) = (dir.to_str().unwrap(), file.to_str().unwrap(), input.to_str().unwrap());
    let cases: Vec<(&str, Vec<&str>)> = vec![
        // A directory for a file output.
        ("--out", vec!["fk", "--input", i, "--out", d]),
        ("--out", vec!["jacobian", "--input", i, "--out", d]),
        ("--out", vec!["export", "--format", "urdf", "--out", d]),
        ("--out", vec!["singularity", "--grid", "4", "--out", d]),
        ("--export", vec!["view", "--export", d]),
        // A file for a directory output.
        ("--out", vec!["simulate", "--out", f]),
        ("--out", vec!["walk", "--duration", "1", "--out", f]),
        ("--out", vec!["plot", i, "--out", f]),
        // The current directory.
        ("--out", vec!["simulate", "--out", "."]),
        ("--out", vec!["walk", "--duration", "1", "--out", "."]),
    ];
    for (flag, args) in cases {
        let o = hexabot(&args);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", stderr(&o));
        assert!(stderr(&o).contains(flag), "{args:?}: {}", stderr(&o));
    }
    assert_eq!(names(&dir), ["a-file", "in.csv"], "nothing written");
}
