//! The `hexabot` command: a thin layer over the `hexabot` library that reads leg files and
//! flags (converting their units to SI in `units.rs`), calls the library, and writes
//! tables, JSON, CSV and plots.

/// `println!` for the commands' output: a failed write (a full disk, `/dev/full`) is an
/// error of the command (exit 1, with a message), not a panic. A closed pipe ends the
/// process quietly (SIGPIPE, see `default_sigpipe`).
macro_rules! outln {
    ($($arg:tt)*) => {{
        use std::io::Write as _;
        writeln!(std::io::stdout().lock(), $($arg)*)
            .map_err(|e| anyhow::anyhow!("cannot write to standard output: {e}"))?;
    }};
}

/// `print!` for the commands' output, as [`outln!`].
macro_rules! out {
    ($($arg:tt)*) => {{
        use std::io::Write as _;
        write!(std::io::stdout().lock(), $($arg)*)
            .map_err(|e| anyhow::anyhow!("cannot write to standard output: {e}"))?;
    }};
}

mod args;
mod batch_run;
mod cmd;
mod failure;
mod figures;
mod formats;
#[cfg(feature = "gamepad")]
mod gamepad;
mod joints;
mod keyboard;
#[allow(dead_code)] // shared by the commands that write files (simulate, walk, export)
mod output;
mod plot;
mod report;
mod servo_file;
mod stderr;

use hexabot_formats::{input, leg_file, robot_file, scenario_file, units, walk_scenario_file};

use clap::{CommandFactory, FromArgMatches, Parser, Subcommand};
use failure::Failure;
use std::io::Write as _;
use std::process::ExitCode;

/// Modeling, control and simulation of a hexapod robot and of its legs.
#[derive(Debug, Parser)]
#[command(name = "hexabot", version, about, long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Leg models: show the DH table, degrees of freedom and reach.
    #[command(subcommand)]
    Leg(cmd::leg::LegCmd),
    /// Forward kinematics: frame poses and the foot position for joint values.
    Fk(cmd::fk::FkArgs),
    /// Jacobians, det J, singular values, manipulability and singularity for joint values.
    Jacobian(cmd::jacobian::JacobianArgs),
    /// Rigid-body dynamics at one state: inverse (--qdd) or forward (--tau), with M, g, C·q̇ (SI).
    Dynamics(cmd::dynamics::DynamicsArgs),
    /// Export the leg as URDF or MuJoCo MJCF (kinematics, inertias, position servos).
    Export(cmd::export::ExportArgs),
    /// Resolved-rate simulation of the foot (the seed's experiment): samples.csv, summary.json, figures.
    Simulate(cmd::simulate::SimulateArgs),
    /// Redraw a simulation's figures from its samples.csv.
    Plot(cmd::plot::PlotArgs),
    /// Singularities: the factorized det J and its loci in words, a configuration's
    /// classification (--q), a CSV map of |det J| over joint space (--grid N --out FILE).
    Singularity(cmd::singularity::SingularityArgs),
    /// Inverse kinematics: every closed-form branch, or a numeric solver from a seed.
    Ik(cmd::ik::IkArgs),
    /// The whole robot: body, six legs, mount poses, standing pose; body poses.
    #[command(subcommand)]
    Robot(cmd::robot::RobotCmd),
    /// Walk: gait, swing paths, stability margin; checked, then written to a directory.
    Walk(cmd::walk::WalkArgs),
    /// Drive the servos (PCA9685 over I2C, SSC-32, or a CSV dry run) from a walk scenario, the keyboard or a gamepad, safely.
    Drive(cmd::drive::DriveArgs),
    /// Servos: the 18 pulses of a pose through a calibration file (check it before driving).
    #[command(subcommand)]
    Servo(cmd::servo::ServoCmd),
    /// A 3D view of the leg (or, with --robot, the robot) in the browser (live sliders, replay of an output dir), or --export FILE.html.
    View(cmd::view::ViewArgs),
}

impl Command {
    fn json(&self) -> bool {
        match self {
            Command::Leg(c) => c.json(),
            Command::Fk(a) => a.json,
            Command::Jacobian(a) => a.json,
            Command::Dynamics(a) => a.json,
            Command::Export(_) => false,
            Command::Simulate(a) => a.json,
            Command::Plot(_) => false,
            Command::Singularity(a) => a.json,
            Command::Ik(a) => a.json,
            Command::Robot(c) => c.json(),
            Command::Walk(a) => a.json,
            Command::View(_) => false,
            Command::Servo(c) => c.json(),
            Command::Drive(a) => a.json,
        }
    }
}

fn run(command: &Command) -> anyhow::Result<()> {
    // a code path forced by HEXABOT_KERNEL that this processor cannot run: refuse, rather
    // than run on another path than the one asked for
    if let Err(e) = hexabot::kernels::dispatch::selection() {
        return Err(Failure::new("bad_input", e.to_string()).into());
    }
    match command {
        Command::Leg(c) => cmd::leg::run(c),
        Command::Fk(a) => cmd::fk::run(a),
        Command::Jacobian(a) => cmd::jacobian::run(a),
        Command::Dynamics(a) => cmd::dynamics::run(a),
        Command::Export(a) => cmd::export::run(a),
        Command::Simulate(a) => cmd::simulate::run(a),
        Command::Plot(a) => cmd::plot::run(a),
        Command::Singularity(a) => cmd::singularity::run(a),
        Command::Ik(a) => cmd::ik::run(a),
        Command::Robot(c) => cmd::robot::run(c),
        Command::Walk(a) => cmd::walk::run(a),
        Command::View(a) => cmd::view::run(a),
        Command::Servo(c) => cmd::servo::run(c),
        Command::Drive(a) => cmd::drive::run(a),
    }
}

/// Restore the default SIGPIPE action, so `hexabot fk ... | head` ends quietly when the
/// reader closes the pipe instead of panicking inside `println!` (Rust ignores SIGPIPE).
fn default_sigpipe() {
    #[cfg(unix)]
    // SAFETY: called once at the start of main, before any thread is spawned; SIG_DFL is a
    // valid disposition for SIGPIPE.
    unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_DFL);
    }
}

/// The command line, with negative numbers taken as values everywhere, so that
/// `--grid -1` is refused by the flag's own rule (naming the flag) instead of being read
/// as an unknown flag `-1`.
fn parse_args() -> Cli {
    fn negative_numbers(c: clap::Command) -> clap::Command {
        c.allow_negative_numbers(true).mut_subcommands(negative_numbers)
    }
    let matches = negative_numbers(Cli::command()).get_matches();
    Cli::from_arg_matches(&matches).unwrap_or_else(|e| e.exit())
}

fn main() -> ExitCode {
    default_sigpipe();
    let cli = parse_args();
    let json = cli.command.json();
    match run(&cli.command) {
        Ok(()) => ExitCode::SUCCESS,
        Err(err) => {
            let (failure, code) = match Failure::of(err) {
                Ok(f) => (f, 2),
                Err(other) => (Failure::new("error", format!("{other:#}")), 1),
            };
            if json {
                // the error itself cannot be reported if stdout is what failed
                let _ = writeln!(std::io::stdout(), "{}", failure.to_json());
            }
            crate::stderr::noteln!("error: {}", input::escape_controls(&failure.message));
            ExitCode::from(code)
        }
    }
}
