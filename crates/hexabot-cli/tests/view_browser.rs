//! The browser test of `hexabot view`: headless Debian chromium driven by playwright-core
//! (`tests/browser/view_test.mjs`) against the built binary, on a replay generated here
//! from a known joint trajectory. It moves sliders and compares the readout with
//! `hexabot fk --json`, plays the replay to its end (checking the last foot against the
//! closed form written in `view_fixture`), saves screenshots and checks they are not
//! blank, opens the exported HTML from disk, and reports frames per second and load time.
//! The same for the robot's view on a walk (`robot_view_test.mjs`) and for a multibody
//! replay (`dynamics_view_test.mjs`: the simulated leg, the reference as a ghost, the
//! torques and the foot tracking error), and for the robot driven live from the keyboard
//! (`live_view_test.mjs`: the right way for each key, the delay from a key to the first
//! changed pose and the update rate). `tests/browser/driver.mjs` is their shared setup.
//!
//! `scripts/test.sh` installs chromium, node and the driver and sets
//! `HEXABOT_BROWSER_TEST=required`, so in CI a missing piece fails the test. Elsewhere,
//! without node the test is skipped with a message on stderr that `cargo test` shows.

mod view_fixture;

use std::path::{Path, PathBuf};
use std::process::Command;
use view_fixture::*;

fn browser_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/browser")
}

/// Why the browser test cannot run here, if it cannot.
fn missing_piece(chromium: &Path) -> Option<String> {
    if Command::new("node").arg("--version").output().is_err() {
        return Some("node is not installed".into());
    }
    if !browser_dir().join("node_modules/playwright-core").is_dir() {
        return Some(format!(
            "playwright-core is not installed: run `npm ci --prefix {}` (scripts/test.sh does)",
            browser_dir().display()
        ));
    }
    if !chromium.exists() {
        return Some(format!(
            "{} is missing: `apt-get install -y chromium` (scripts/test.sh does)",
            chromium.display()
        ));
    }
    None
}

/// One browser at a time: the two tests share the machine's two cores, and each reports
/// frames per second.
static ONE_BROWSER: std::sync::Mutex<()> = std::sync::Mutex::new(());

/// chromium's path, or `None` when the test must be skipped (panics when it is required).
fn chromium_or_skip() -> Option<PathBuf> {
    let chromium = PathBuf::from(std::env::var("CHROMIUM").unwrap_or_else(|_| "/usr/bin/chromium".into()));
    let required = std::env::var("HEXABOT_BROWSER_TEST").is_ok_and(|v| v == "required");
    if let Some(why) = missing_piece(&chromium) {
        if required {
            panic!("HEXABOT_BROWSER_TEST=required but {why}");
        }
        // Written to the process's stderr, not through `eprintln!`, which the test
        // harness captures: a plain `cargo test` shows the skip beside its "ok".
        use std::io::Write;
        let _ = writeln!(
            std::io::stderr(),
            "\n*** SKIPPED the browser test of `hexabot view`: {why}. ***\n\
             *** Run `bash scripts/test.sh` to install everything and run it. ***\n"
        );
        return None;
    }
    Some(chromium)
}

/// What a browser test needs before it starts: chromium's path, the one-browser lock
/// (held until the test ends) and a fresh `target/tmp/NAME`; `None` when it is skipped.
fn setup(name: &str) -> Option<(PathBuf, std::sync::MutexGuard<'static, ()>, PathBuf)> {
    let chromium = chromium_or_skip()?;
    let one = ONE_BROWSER.lock().unwrap_or_else(|e| e.into_inner());
    Some((chromium, one, fresh_dir(name)))
}

/// `dir/replay`, written by `write` (a fixture of `view_fixture`).
fn replay_dir(dir: &Path, write: fn(&Path)) -> PathBuf {
    let replay = dir.join("replay");
    std::fs::create_dir_all(&replay).unwrap();
    write(&replay);
    replay
}

/// The figures a replaying browser test reports (never asserted: the machine is shared
/// and noisy).
fn replay_figures(r: &serde_json::Value) -> String {
    format!(
        "replay {:.1} fps ({} frames in {:.0} ms, chromium CPU {:.1} ms/frame; load average {}), page load {:.0} ms (ready after navigation; {:.0} ms wall), export load {:.0} ms",
        r["replay_fps"].as_f64().unwrap_or(f64::NAN),
        r["replay_frames"],
        r["replay_wall_ms"].as_f64().unwrap_or(f64::NAN),
        r["replay_cpu_ms_per_frame"].as_f64().unwrap_or(f64::NAN),
        r["loadavg_1min"],
        r["load_ms_page"].as_f64().unwrap_or(f64::NAN),
        r["load_ms_wall"].as_f64().unwrap_or(f64::NAN),
        r["export_load_ms_wall"].as_f64().unwrap_or(f64::NAN),
    )
}

/// Run `tests/browser/SCRIPT` with node (HEXABOT_BIN, OUT_DIR, EXPORT_FILE, CHROMIUM and
/// `vars` set) and return the JSON of its `TAG {json}` line, checked ok.
fn run_browser_test(
    script: &str,
    tag: &str,
    chromium: &Path,
    dir: &Path,
    export: &Path,
    vars: &[(&str, &std::ffi::OsStr)],
) -> serde_json::Value {
    let out = Command::new("node")
        .arg(browser_dir().join(script))
        .env("HEXABOT_BIN", env!("CARGO_BIN_EXE_hexabot"))
        .env("OUT_DIR", dir)
        .env("EXPORT_FILE", export)
        .env("CHROMIUM", chromium)
        .envs(vars.iter().copied())
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{script} failed:\n{stdout}\n{stderr}");
    let line = stdout
        .lines()
        .find_map(|l| l.strip_prefix(&format!("{tag} ")))
        .unwrap_or_else(|| panic!("no {tag} line in:\n{stdout}\n{stderr}"));
    let r: serde_json::Value = serde_json::from_str(line).unwrap();
    assert_eq!(r["ok"], true);
    r
}

#[test]
fn view_in_headless_chromium_matches_fk_replays_to_the_end_and_draws() {
    let Some((chromium, _one, dir)) = setup("view-browser") else {
        return;
    };
    let replay = replay_dir(&dir, write_replay);
    let file = dir.join("replay.html");
    export(&["--replay", replay.to_str().unwrap()], &file);
    let end = foot_closed_form(q_of_t(DURATION));
    let end = format!("[{},{},{}]", end[0], end[1], end[2]);
    let r = run_browser_test(
        "view_test.mjs",
        "BROWSER_RESULT",
        &chromium,
        &dir,
        &file,
        &[("REPLAY_DIR", replay.as_os_str()), ("EXPECTED_END_FOOT", end.as_ref())],
    );
    assert_eq!(r["samples"].as_u64().unwrap() as usize, n_samples());
    // Figures for the README and the note, with the same run's peer page.
    eprintln!(
        "hexabot view in headless chromium: {}; peer one-box three.js page {:.1} fps, {:.1} ms/frame; screenshots in {}",
        replay_figures(&r),
        r["baseline_fps"].as_f64().unwrap_or(f64::NAN),
        r["baseline_cpu_ms_per_frame"].as_f64().unwrap_or(f64::NAN),
        dir.display()
    );
}

#[test]
fn robot_view_in_headless_chromium_poses_the_body_replays_a_walk_and_draws() {
    let Some((chromium, _one, dir)) = setup("view-browser-robot") else {
        return;
    };
    let walk = dir.join("walk");
    // 3 s of a tripod walk, turning a little: 301 samples at 100 Hz.
    run_walk(&walk, &["--duration", "3", "--speed", "50", "--yaw-rate", "5"]);
    let file = dir.join("walk.html");
    export(&["--robot", "--replay", walk.to_str().unwrap()], &file);
    let r = run_browser_test(
        "robot_view_test.mjs",
        "ROBOT_BROWSER_RESULT",
        &chromium,
        &dir,
        &file,
        &[("WALK_DIR", walk.as_os_str())],
    );
    assert_eq!(r["samples"].as_u64().unwrap() as usize, read_walk_csv(&walk).1.len());
    eprintln!(
        "hexabot view --robot in headless chromium: walk {}; screenshots in {}",
        replay_figures(&r),
        dir.display()
    );
}

#[test]
fn live_robot_view_in_headless_chromium_walks_from_the_keyboard_with_its_delay_and_rate_measured() {
    let Some((chromium, _one, dir)) = setup("view-browser-live") else {
        return;
    };
    let r = run_browser_test(
        "live_view_test.mjs",
        "LIVE_BROWSER_RESULT",
        &chromium,
        &dir,
        &dir.join("unused.html"),
        &[],
    );
    // Figures (not asserted: the machine is shared), with their goals.
    eprintln!(
        "hexabot view --robot --live in headless chromium: key to first changed pose {} ms (goal ≤ {} ms), {:.1} updates/s standing and {:.1} walking (goal ≥ {}), load average {}; screenshots in {}",
        r["key_to_pose_ms"],
        r["goal_key_to_pose_ms"],
        r["updates_per_s_standing"].as_f64().unwrap_or(f64::NAN),
        r["updates_per_s_walking"].as_f64().unwrap_or(f64::NAN),
        r["goal_updates_per_s"],
        r["loadavg_1min"],
        dir.display()
    );
}

#[test]
fn multibody_replay_in_headless_chromium_shows_the_simulated_leg_a_ghost_and_the_torques() {
    let Some((chromium, _one, dir)) = setup("view-browser-dynamics") else {
        return;
    };
    let replay = replay_dir(&dir, write_dynamics_replay);
    let file = dir.join("dynamics.html");
    export(&["--replay", replay.to_str().unwrap()], &file);
    // What the page must show at sample k, from the fixture's closed forms.
    let at = |k: usize| {
        let t = k as f64 * DYN_DT;
        serde_json::json!({
            "k": k,
            "q_dyn": q_dyn_of_t(t),
            "foot_dyn": foot_closed_form(q_dyn_of_t(t)),
            "foot_ref": foot_closed_form(q_of_t(t)),
            "tau": tau_of_t(t),
            "foot_error": foot_error_closed_form(t),
        })
    };
    let n = dyn_samples();
    let expected = serde_json::json!({"mid": at(n / 2), "end": at(n - 1)}).to_string();
    let r = run_browser_test(
        "dynamics_view_test.mjs",
        "DYNAMICS_BROWSER_RESULT",
        &chromium,
        &dir,
        &file,
        &[("REPLAY_DIR", replay.as_os_str()), ("EXPECTED", expected.as_ref())],
    );
    assert_eq!(r["samples"].as_u64().unwrap() as usize, n);
    eprintln!(
        "hexabot view of a multibody replay in headless chromium: page load {:.0} ms wall, export load {:.0} ms, ghost {} pixels; screenshots in {}",
        r["load_ms_wall"].as_f64().unwrap_or(f64::NAN),
        r["export_load_ms_wall"].as_f64().unwrap_or(f64::NAN),
        r["ghost_pixels"],
        dir.display()
    );
}

#[test]
fn names_from_a_leg_file_are_shown_as_text_and_run_nothing_in_the_page_or_the_export() {
    let Some((chromium, _one, dir)) = setup("view-browser-names") else {
        return;
    };
    let name = "<img src=x onerror=alert(1)>";
    let seed = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../../models/seed-leg.toml")).unwrap();
    let leg = dir.join("hostile-leg.toml");
    std::fs::write(&leg, seed.replacen("name = \"coxa\"", &format!("name = \"{name}\""), 1)).unwrap();
    let replay = replay_dir(&dir, write_replay);
    let file = dir.join("hostile.html");
    export(
        &["--leg", leg.to_str().unwrap(), "--replay", replay.to_str().unwrap()],
        &file,
    );
    run_browser_test(
        "names_view_test.mjs",
        "NAMES_BROWSER_RESULT",
        &chromium,
        &dir,
        &file,
        &[("LEG_FILE", leg.as_os_str()), ("HOSTILE_NAME", name.as_ref())],
    );
}
