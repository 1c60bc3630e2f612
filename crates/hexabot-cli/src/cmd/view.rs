//! `hexabot view`: a 3D view of the leg (or, with `--robot`, the six-legged robot) in the
//! browser, served on loopback, and the replay of a `simulate` (or `walk`) output
//! directory; `--export` writes one self-contained HTML file.
//!
//! Everything the page shows is computed here by the library (FK, det J, singular loci)
//! and sent as JSON; the page only draws. The replay is read once at startup; the server
//! never reads a path from a request. See `docs/conventions.md` ("3D view", "Replay
//! files") for the routes and the CSV headers the replay needs.

mod api;
mod csp;
mod feed;
mod http;
mod live;
mod page;
mod replay;
mod robot;
mod server;

use crate::{leg_file, robot_file};
use anyhow::Result;
use clap::Args;
use std::net::IpAddr;
use std::path::PathBuf;

/// Serve a 3D view of the leg (sliders per joint, live FK, det J and singularities) and
/// the replay of an output directory; or export a replay to one HTML file.
#[derive(Debug, Args)]
pub struct ViewArgs {
    /// Leg file (TOML); default: DIR/leg.toml when --replay DIR has one, else the
    /// embedded default leg (models/seed-leg.toml).
    #[arg(long, value_name = "FILE")]
    leg: Option<PathBuf>,
    /// Show the six-legged robot instead of a leg: a robot file (TOML), or the embedded
    /// default robot (models/hexabot.toml) when FILE is omitted. With --replay DIR, DIR is
    /// a `hexabot walk` output directory.
    #[arg(long, value_name = "FILE", num_args = 0..=1, conflicts_with = "leg")]
    robot: Option<Option<PathBuf>>,
    /// An output directory to replay (reads DIR/samples.csv and, if present,
    /// DIR/summary.json once at startup).
    #[arg(long, value_name = "DIR")]
    replay: Option<PathBuf>,
    /// With --robot: drive the robot live from the page (keyboard or gamepad); the server
    /// runs the library's live gait engine at 100 ticks/s and streams every pose.
    #[arg(long, requires = "robot", conflicts_with_all = ["replay", "export"])]
    live: bool,
    /// TCP port; 0 picks any free port (the address printed is the real one).
    #[arg(long, default_value_t = 7878, value_name = "N")]
    port: u16,
    /// Interface to listen on. The default, 127.0.0.1, is reachable from this machine
    /// only; another address (e.g. 0.0.0.0) exposes the page to the network on purpose.
    #[arg(long, default_value = "127.0.0.1", value_name = "ADDR")]
    bind: IpAddr,
    /// Write one self-contained HTML file of the replay (three.js, data and FK inlined)
    /// instead of serving; needs --replay. Written atomically.
    #[arg(long, value_name = "FILE.html")]
    export: Option<PathBuf>,
}

/// Run `hexabot view`.
pub fn run(args: &ViewArgs) -> Result<()> {
    if let Some(out) = &args.export {
        crate::output::check_out_file("--export", out)?;
    }
    if let Some(robot_path) = &args.robot {
        return run_robot(args, robot_path.as_deref());
    }
    let leg_path = match (&args.leg, &args.replay) {
        (Some(p), _) => Some(p.clone()),
        (None, Some(dir)) if dir.join("leg.toml").is_file() => Some(dir.join("leg.toml")),
        _ => None,
    };
    let leg = leg_file::load(leg_path.as_deref())?;
    let replay = match &args.replay {
        Some(dir) => Some(replay::load(dir, &leg)?.thinned(replay::MAX_VIEW_SAMPLES)),
        None => None,
    };
    if let Some(out) = &args.export {
        let Some(replay) = &replay else {
            crate::bad_input!(
                "--export {}: needs --replay DIR (the export is a replay of an output directory)",
                out.display()
            );
        };
        let html = page::export_html(&leg, replay)?;
        return write_export(out, &html, replay.t.len(), replay.samples_in_file);
    }
    let app = server::App::new(leg, replay)?;
    server::serve(app, args.bind, args.port)
}

/// `hexabot view --robot [FILE]`.
fn run_robot(args: &ViewArgs, path: Option<&std::path::Path>) -> Result<()> {
    let robot = robot_file::load(path)?;
    if args.live {
        let app = server::App::new_live(robot)?;
        return server::serve(app, args.bind, args.port);
    }
    let replay = match &args.replay {
        Some(dir) => Some(robot::load_replay(dir, &robot)?.thinned(robot::MAX_ROBOT_VIEW_SAMPLES)),
        None => None,
    };
    if let Some(out) = &args.export {
        let Some(replay) = &replay else {
            crate::bad_input!(
                "--export {}: needs --replay DIR (the export is a replay of a `hexabot walk` output directory)",
                out.display()
            );
        };
        let html = page::export_robot_html(&robot, replay)?;
        return write_export(out, &html, replay.t.len(), replay.samples_in_file);
    }
    let app = server::App::new_robot(robot, replay)?;
    server::serve(app, args.bind, args.port)
}

/// Write the export `html` atomically and say so (`shown` of `in_file` samples).
fn write_export(out: &std::path::Path, html: &str, shown: usize, in_file: usize) -> Result<()> {
    page::write_atomically(out, html)?;
    outln!(
        "hexabot view: wrote {} ({shown} of {in_file} samples, {:.1} MB)",
        out.display(),
        html.len() as f64 / 1e6
    );
    Ok(())
}
