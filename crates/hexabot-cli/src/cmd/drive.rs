//! `hexabot drive`: run the walk of a scenario on the servos — a PCA9685 pair over I2C,
//! an SSC-32 over a serial port, or a dry run to a CSV file — at the output rate, safely
//! (`hexabot_hw::drive`): a start ramp to standing at a limited joint speed, every frame
//! checked before it is sent (a failing frame stops the robot in its last good pose and
//! says why, exit 2), Ctrl-C, SIGTERM or SIGHUP walks the robot to standing then releases
//! the servos. With `--keyboard` the frames come from the live gait engine on the
//! terminal's keys (`crate::keyboard`), with `--gamepad` on a gamepad's sticks and buttons
//! (`crate::gamepad`, the `gamepad` feature; the mapping is `hexabot_hw::drive::gamepad`),
//! both with a watchdog (`--watchdog-ms`).

use crate::failure::Failure;
use crate::joints;
use crate::keyboard::{Keyboard, RawMode};
use crate::output::AtomicFile;
use crate::robot_file::{self, LoadedRobot};
use crate::servo_file::{self, LoadedServos};
use crate::stderr::note;
use crate::walk_scenario_file::{self, positive, GaitWord, SwingWord};
use anyhow::Result;
use clap::Args;
use hexabot::hexapod::live::{self, LiveLimits};
use hexabot::hexapod::walk::MIN_TICK;
use hexabot::{HexapodState, PerLeg};
use hexabot_hw::drive::{
    self, CommandInput, DriveReport, DriveSettings, End, LiveSource, MotionSource, Pacer, RealTime, ScenarioSource,
    Unpaced,
};
use hexabot_hw::output::{dry_run::DryRun, ServoOutput};
use nalgebra::Vector3;
use serde::Serialize;
use serde_json::json;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, AtomicU32, Ordering};

/// Options of `hexabot drive`.
#[derive(Debug, Args)]
#[command(group(clap::ArgGroup::new("output").required(true).args(["i2c", "ssc32", "dry_run"])))]
#[command(group(clap::ArgGroup::new("motion").required(true).args(["scenario", "keyboard", "gamepad"])))]
pub struct DriveArgs {
    /// Robot file (TOML); the embedded default robot when omitted.
    #[arg(long, value_name = "FILE")]
    pub robot: Option<PathBuf>,
    /// Servo calibration file (TOML); the embedded default (models/hexabot-servos.toml) when omitted.
    #[arg(long, value_name = "FILE")]
    pub servos: Option<PathBuf>,
    /// Two PCA9685 boards on this Linux I2C bus (addresses and oscillator from the calibration file).
    #[arg(long, value_name = "DEV")]
    pub i2c: Option<PathBuf>,
    /// An SSC-32 / SSC-32U on this serial port (baud from --baud or the calibration file).
    #[arg(long, value_name = "DEV")]
    pub ssc32: Option<PathBuf>,
    /// No device: write every frame to this CSV file (docs/formats/drive-log.md).
    #[arg(long, value_name = "FILE")]
    pub dry_run: Option<PathBuf>,
    /// Walk scenario file (TOML, as `hexabot walk --scenario`).
    #[arg(long, value_name = "FILE")]
    pub scenario: Option<PathBuf>,
    /// Walk on the terminal's keys (the live view's: W/S, A/D, Q/E, R/F, arrows, 1–4,
    /// space stops, Esc or Ctrl-C walks to standing and releases), always in real time.
    #[arg(long)]
    pub keyboard: bool,
    /// Walk on a gamepad (the first connected, or gilrs's pad ID), always in real time:
    /// left stick walks (up forward, left to the left), right stick x turns; A/B/X/Y
    /// (South/East/West/North) tripod/ripple/wave/tetrapod; D-pad up/down body up/down
    /// 2 mm, left/right roll 1 deg; LB/RB pitch nose up/down 1 deg; Start stops (the
    /// sticks then count once centred again); Select walks to standing and releases
    /// (a second press releases at once). A disconnect stops and holds. Needs a build with
    /// `--features gamepad`.
    #[arg(long, value_name = "ID", num_args = 0..=1)]
    pub gamepad: Option<Option<usize>>,
    /// With --gamepad: each stick axis reads 0 within this fraction of its travel from
    /// centre, then rises linearly to 1 at its end.
    #[arg(long, value_name = "FRACTION", allow_hyphen_values = true, default_value_t = hexabot_hw::drive::gamepad::DEAD_ZONE)]
    pub dead_zone: f64,
    /// With --keyboard or --gamepad: the velocity goes to zero when the command has not
    /// been refreshed for this long, ms (with --keyboard: no walking key; longer than the
    /// terminal's key-repeat delay; a connected gamepad refreshes it every frame).
    #[arg(long, value_name = "MS", allow_hyphen_values = true, default_value_t = 500.0)]
    pub watchdog_ms: f64,
    /// Output rate: frames per second, Hz.
    #[arg(long, value_name = "HZ", allow_hyphen_values = true, default_value_t = 50.0)]
    pub rate: f64,
    /// Control rate of the walk, Hz (a multiple of --rate).
    #[arg(long, value_name = "HZ", allow_hyphen_values = true, default_value_t = 1000.0)]
    pub control_rate: f64,
    /// Cap on the body speed, mm/s: faster segments of the scenario are slowed to it
    /// (with --keyboard: the walking keys' speed, with --gamepad a full stick's, at most
    /// the live engine's 100 mm/s).
    #[arg(long, value_name = "MM_PER_S", allow_hyphen_values = true)]
    pub max_speed: Option<f64>,
    /// Largest joint speed of the start and stop ramps, deg/s.
    #[arg(long, value_name = "DEG_PER_S", allow_hyphen_values = true, default_value_t = 30.0)]
    pub ramp_speed: f64,
    /// The robot's pose before the start ramp: 18 angles (lf lm lr rf rm rr, q1,q2,q3
    /// each), rad (deg with --deg) [default: every joint at the middle of its limits].
    #[arg(long, value_name = "Q1,...,Q18", allow_hyphen_values = true)]
    pub start_q: Option<String>,
    /// --start-q is in degrees.
    #[arg(long)]
    pub deg: bool,
    /// SSC-32 baud rate [default: the calibration file's, else 115200].
    #[arg(long, value_name = "BAUD")]
    pub baud: Option<u32>,
    /// Send a dry run's frames at their times (a device's frames always are).
    #[arg(long)]
    pub real_time: bool,
    /// Print the summary as JSON on stdout.
    #[arg(long)]
    pub json: bool,
}

/// Stop requests so far: Ctrl-C (SIGINT), SIGTERM, a stop key or button; counted by the
/// signal handler and the inputs. The first walks to standing, the second releases at once.
static STOPS: AtomicU32 = AtomicU32::new(0);
/// The terminal hung up: SIGHUP, or the keyboard's terminal closed (read fails). Both may
/// come for one hang-up, so together they are one stop request.
static HANGUP: AtomicBool = AtomicBool::new(false);

/// The stop requests so far (a hang-up counts once).
fn stops() -> u32 {
    STOPS.load(Ordering::SeqCst) + u32::from(HANGUP.load(Ordering::SeqCst))
}

#[cfg(unix)]
extern "C" fn on_stop_signal(signal: libc::c_int) {
    // async-signal-safe: one atomic operation
    if signal == libc::SIGHUP {
        HANGUP.store(true, Ordering::SeqCst);
    } else {
        STOPS.fetch_add(1, Ordering::SeqCst);
    }
}

/// SIGINT, SIGTERM and SIGHUP become stop requests (a kill or a closed terminal stops
/// the robot as Ctrl-C does, and the terminal leaves raw mode as the drive returns); and
/// SIGPIPE is ignored, which the other commands leave at its default: a note written to a
/// pipe whose reader went away must not end the process with the servos in mid-walk (the
/// write fails instead, and the note is dropped).
fn catch_stop_signals() {
    #[cfg(unix)]
    for signal in [libc::SIGINT, libc::SIGTERM, libc::SIGHUP] {
        // SAFETY: the handler only does one atomic operation, which is async-signal-safe.
        unsafe {
            libc::signal(
                signal,
                on_stop_signal as extern "C" fn(libc::c_int) as libc::sighandler_t,
            );
        }
    }
    // SAFETY: SIG_IGN is a valid disposition for SIGPIPE; set before the drive's threads start.
    #[cfg(unix)]
    unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_IGN);
    }
}

/// The drive's summary: `--json`, and the text line.
#[derive(Debug, Serialize)]
struct DriveSummary {
    robot_source: String,
    servos_source: String,
    scenario_source: String,
    output: String,
    frame_rate_hz: f64,
    control_rate_hz: f64,
    frames: u64,
    start_ramp_frames: u64,
    motion_frames: u64,
    end_ramp_frames: u64,
    start_ramp_duration: f64,
    duration: f64,
    time_unit: &'static str,
    /// `finished`, `stopped`, `stopped_at_once` or `refused`.
    end: &'static str,
    capped_segments: usize,
}

/// Run `hexabot drive`.
pub fn run(args: &DriveArgs) -> Result<()> {
    // From here on Ctrl-C, SIGTERM and SIGHUP are stop requests: no temporary log is left
    // behind by a kill, and a request that comes before the first frame still ends
    // standing, released.
    catch_stop_signals();
    let robot = robot_file::load(args.robot.as_deref())?;
    let servos = servo_file::load(args.servos.as_deref(), &robot)?;
    // The frame rate and the walk's control ticks per frame.
    let rate = positive(args.rate, "--rate", "Hz")?;
    let control = positive(args.control_rate, "--control-rate", "Hz")?;
    let max_rate = 1.0 / MIN_TICK;
    if control > max_rate {
        crate::bad_input!("--control-rate {control:e} Hz is above the walk's limit of {max_rate:e} Hz");
    }
    let ratio = control / rate;
    if (ratio - ratio.round()).abs() > 1e-9 || ratio < 1.0 {
        crate::bad_input!("--rate {rate} Hz must divide --control-rate {control} Hz");
    }
    let ticks_per_frame = ratio.round() as u64;
    let settings = drive_settings(args, &robot, rate)?;
    let Some(scenario_path) = &args.scenario else {
        let live = LiveRun {
            args,
            robot: &robot,
            servos: &servos,
            settings: &settings,
            rate,
            control,
            ticks_per_frame,
        };
        return if args.keyboard {
            run_keyboard(&live)
        } else {
            run_gamepad(&live)
        };
    };
    let file = walk_scenario_file::read(scenario_path)?;
    let source_name = file.source.clone();
    // --max-speed caps each segment's body speed.
    let mut segments = file.segments.clone();
    let mut capped = 0;
    if let Some(cap) = args.max_speed {
        let cap = positive(cap, "--max-speed", "mm/s")? * 1e-3; // m/s
        for s in &mut segments {
            let v = s.command.speed();
            if v > cap {
                let k = cap / v;
                s.command.forward *= k;
                s.command.lateral *= k;
                capped += 1;
            }
        }
    }
    // the body's offset and attitude per segment and the walker's parameters, as `hexabot
    // walk` plans them
    let scenario = walk_scenario_file::body_scenario(segments.clone(), file.body.clone(), &source_name)?;
    let params = walk_scenario_file::walk_params(
        &scenario,
        file.gait.unwrap_or(GaitWord::Tripod),
        file.swing.unwrap_or(SwingWord::Ellipse),
        file.step_height,
        file.cycle_time,
        1.0 / control,
    );
    params
        .validate()
        .map_err(|e| Failure::bad_input(format!("walk parameters ({source_name}): {e}")))?;
    let mut source = ScenarioSource::new(&robot.model, params, &scenario, ticks_per_frame)
        .map_err(|e| Failure::bad_input(format!("walk parameters ({source_name}): {e}")))?;
    let (output_name, report) = run_output(args, &robot, &servos, &mut source, &settings, rate, args.real_time)?;
    finish(
        args,
        &robot,
        &servos,
        source_name,
        output_name,
        rate,
        control,
        &report,
        capped,
    )
}

/// The start pose and ramp speed, checked.
fn drive_settings(args: &DriveArgs, robot: &LoadedRobot, rate: f64) -> Result<DriveSettings> {
    let ramp_limit = robot.model.limits().joint_rate.min();
    let ramp = positive(args.ramp_speed, "--ramp-speed", "deg/s")?;
    if ramp.to_radians() > ramp_limit {
        crate::bad_input!(
            "--ramp-speed {ramp} deg/s is above the robot's joint-rate limit {:.1} deg/s ({})",
            ramp_limit.to_degrees(),
            robot.source
        );
    }
    let start = start_pose(args, robot)?;
    Ok(DriveSettings {
        frame_period: 1.0 / rate,
        ramp_rate: ramp.to_radians(),
        start,
    })
}

/// A drive of the live engine (`--keyboard`, `--gamepad`): what both share.
struct LiveRun<'a> {
    args: &'a DriveArgs,
    robot: &'a LoadedRobot,
    servos: &'a LoadedServos,
    settings: &'a DriveSettings,
    rate: f64,
    control: f64,
    ticks_per_frame: u64,
}

impl LiveRun<'_> {
    /// The live engine's limits (--max-speed), its tick and the watchdog, checked; `flag`
    /// names the input in messages.
    fn limits(&self, flag: &str) -> Result<(LiveLimits, f64, f64)> {
        let args = self.args;
        let watchdog = positive(args.watchdog_ms, "--watchdog-ms", "ms")? * 1e-3; // s
        let mut limits = LiveLimits::default();
        if let Some(cap) = args.max_speed {
            let cap = positive(cap, "--max-speed", "mm/s")? * 1e-3; // m/s
            if cap > limits.max_speed {
                crate::bad_input!(
                    "--max-speed {} mm/s is above the live engine's {} mm/s",
                    cap * 1e3,
                    limits.max_speed * 1e3
                );
            }
            limits.max_speed = cap;
        }
        let tick = 1.0 / self.control;
        if !(live::MIN_STEP..=live::MAX_STEP).contains(&tick) {
            crate::bad_input!(
                "--control-rate {} Hz: with {flag} the live engine ticks between {} and {} Hz",
                self.control,
                1.0 / live::MAX_STEP,
                1.0 / live::MIN_STEP
            );
        }
        Ok((limits, tick, watchdog))
    }

    /// The live source on `input`.
    fn source<I: CommandInput>(
        &self,
        flag: &str,
        limits: LiveLimits,
        tick: f64,
        watchdog: f64,
        input: I,
    ) -> Result<LiveSource<'_, I>> {
        LiveSource::new(&self.robot.model, limits, tick, self.ticks_per_frame, watchdog, input)
            .map_err(|e| Failure::bad_input(format!("{flag}: {e}")).into())
    }

    /// Drive from `source` in real time (`around` wraps the drive: raw mode), then the
    /// counts and the summary.
    fn run<I: CommandInput>(
        &self,
        flag: &str,
        name: String,
        source: &mut LiveSource<'_, I>,
        around: impl FnOnce(&mut dyn FnMut() -> Result<(String, DriveReport)>) -> Result<(String, DriveReport)>,
    ) -> Result<()> {
        let (output_name, report) = around(&mut || {
            run_output(
                self.args,
                self.robot,
                self.servos,
                source,
                self.settings,
                self.rate,
                true,
            )
        })?;
        let c = source.counts();
        note!(
            "drive {flag}: the watchdog stopped the walk {} times; {} engine ticks slowed ({} halted); {} commands refused\n",
            c.watchdog_stops, c.slowed_ticks, c.halted_ticks, c.refused_commands
        );
        finish(
            self.args,
            self.robot,
            self.servos,
            name,
            output_name,
            self.rate,
            self.control,
            &report,
            0,
        )
    }
}

/// `--keyboard`: the live engine on the terminal's keys, in real time.
fn run_keyboard(live: &LiveRun<'_>) -> Result<()> {
    let (limits, tick, watchdog) = live.limits("--keyboard")?;
    if !std::io::IsTerminal::is_terminal(&std::io::stdin()) {
        crate::bad_input!("--keyboard needs a terminal on stdin (it reads the keys there)");
    }
    let keys = Keyboard::new(limits, &STOPS, &HANGUP);
    let mut source = live.source("--keyboard", limits, tick, watchdog, keys)?;
    note!(
        "drive --keyboard: W/S forward/back, A/D left/right, Q/E turn, R/F body up/down, arrows tilt, 1-4 gait, space stop; Esc or Ctrl-C walks to standing and releases; a walking key is held by its repeats, {} ms watchdog\n",
        live.args.watchdog_ms
    );
    live.run("--keyboard", "keyboard".into(), &mut source, |drive| {
        let raw = RawMode::enter()
            .map_err(|e| Failure::bad_input(format!("--keyboard: cannot set the terminal to raw mode: {e}")))?;
        let ran = drive();
        drop(raw);
        ran
    })
}

/// `--gamepad`: the live engine on a gamepad, in real time.
#[cfg(feature = "gamepad")]
fn run_gamepad(live: &LiveRun<'_>) -> Result<()> {
    use hexabot_hw::drive::{PadInput, PadMapping};
    let (limits, tick, watchdog) = live.limits("--gamepad")?;
    let mapping =
        PadMapping::new(limits, live.args.dead_zone).map_err(|e| Failure::bad_input(format!("--dead-zone: {e}")))?;
    let wanted = live.args.gamepad.flatten();
    let (pad, name) = crate::gamepad::open(wanted).map_err(|e| Failure::bad_input(format!("--gamepad: {e}")))?;
    let mut source = live.source("--gamepad", limits, tick, watchdog, PadInput::new(pad, mapping, &STOPS))?;
    note!(
        "drive --gamepad: pad {name}: left stick walks, right stick turns, A/B/X/Y gait, D-pad height and roll, LB/RB pitch, Start stops; Select or Ctrl-C walks to standing and releases; a disconnect stops and holds\n"
    );
    live.run("--gamepad", format!("gamepad {name}"), &mut source, |drive| drive())
}

/// `--gamepad` in a build without the `gamepad` feature: how to get one.
#[cfg(not(feature = "gamepad"))]
fn run_gamepad(_live: &LiveRun<'_>) -> Result<()> {
    crate::bad_input!(
        "--gamepad: this hexabot was built without gamepad support; build it with `cargo build --release -p hexabot-cli --features gamepad` (on Linux it needs libudev: Debian's libudev-dev and pkg-config)"
    )
}

/// Drive the output the flags name, from `source`.
fn run_output(
    args: &DriveArgs,
    robot: &LoadedRobot,
    servos: &LoadedServos,
    source: &mut impl MotionSource,
    settings: &DriveSettings,
    rate: f64,
    real_time_dry_run: bool,
) -> Result<(String, DriveReport)> {
    Ok(if let Some(path) = &args.dry_run {
        crate::output::check_out_file("--dry-run", path)?;
        let log = AtomicFile::create(path)?;
        let mut out = DryRun::new(AtomicWriter(log));
        let report = if real_time_dry_run {
            run_drive(robot, servos, &mut out, source, settings, &mut real_time())?
        } else {
            run_drive(robot, servos, &mut out, source, settings, &mut Unpaced)?
        };
        out.into_inner().0.commit()?; // the log of what was sent, also when a frame was refused
        (format!("dry run {}", path.display()), report)
    } else if let Some(dev) = &args.ssc32 {
        let baud = args.baud.unwrap_or(servos.baud);
        if !hexabot_hw::output::ssc32::BAUD_RATES.contains(&baud) {
            crate::bad_input!("--baud {baud} is not a baud rate the SSC-32 takes (9600, 38400, 115200, 230400)");
        }
        // The serial line must carry a frame's command within the frame: 10 bits per byte
        // (start, 8 data, stop), the longest line (four-digit pulses).
        let move_ms = (1e3 / rate).round() as u32;
        let probe = hexabot_hw::output::ssc32::Ssc32::new(std::io::sink(), &servos.calibration, move_ms);
        let bytes = probe.group_move(&hexabot_hw::calibration::Pulses([[2500; 3]; 6])).len();
        let wire = bytes as f64 * 10.0 / f64::from(baud);
        if wire >= 1.0 / rate {
            crate::bad_input!(
                "--rate {rate} Hz: an SSC-32 line of {bytes} bytes takes {:.1} ms at {baud} baud, longer than the {:.1} ms frame: lower --rate or raise --baud",
                wire * 1e3,
                1e3 / rate
            );
        }
        let port = hexabot_hw::output::ssc32::open_serial(&dev.display().to_string(), baud)
            .map_err(|e| Failure::bad_input(format!("--ssc32 {}: cannot open the serial port: {e}", dev.display())))?;
        let mut out = hexabot_hw::output::ssc32::Ssc32::new(port, &servos.calibration, move_ms);
        let report = run_drive(robot, servos, &mut out, source, settings, &mut real_time())?;
        (format!("SSC-32 on {} at {baud} baud", dev.display()), report)
    } else if let Some(dev) = &args.i2c {
        let report = drive_i2c(dev, robot, servos, source, settings)?;
        (format!("PCA9685 × 2 on {}", dev.display()), report)
    } else {
        unreachable!("clap requires one output");
    })
}

/// The summary, or the refusal's error.
#[allow(clippy::too_many_arguments)]
fn finish(
    args: &DriveArgs,
    robot: &LoadedRobot,
    servos: &LoadedServos,
    source_name: String,
    output_name: String,
    rate: f64,
    control: f64,
    report: &DriveReport,
    capped: usize,
) -> Result<()> {
    let summary = DriveSummary {
        robot_source: robot.source.clone(),
        servos_source: servos.source.clone(),
        scenario_source: source_name,
        output: output_name,
        frame_rate_hz: rate,
        control_rate_hz: control,
        frames: report.frames,
        start_ramp_frames: report.phase_frames[0],
        motion_frames: report.phase_frames[1],
        end_ramp_frames: report.phase_frames[2],
        start_ramp_duration: report.start_ramp,
        duration: report.t_last,
        time_unit: "s",
        end: match report.end {
            End::Finished => "finished",
            End::Stopped => "stopped",
            End::StoppedAtOnce => "stopped_at_once",
            End::Refused { .. } => "refused",
        },
        capped_segments: capped,
    };
    if let End::Refused { t, phase, fault } = report.end {
        let message = format!(
            "frame at t = {t:.3} s ({phase}) refused, not sent: {fault}; the servos hold the last good pose (t = {:.3} s, {} frames sent to {})",
            report.t_last, report.frames, summary.output
        );
        return Err(Failure::new("refused_frame", message)
            .with_details(json!({ "t": t, "phase": phase, "frames_sent": report.frames, "time_unit": "s" }))
            .into());
    }
    if args.json {
        outln!("{}", serde_json::to_string_pretty(&summary)?);
    } else {
        outln!(
            "drive: {} frames at {} Hz to {} ({} s): start ramp {:.2} s, {} walk frames, {} end ramp frames; {}",
            summary.frames,
            rate,
            summary.output,
            summary.duration,
            summary.start_ramp_duration,
            summary.motion_frames,
            summary.end_ramp_frames,
            match report.end {
                End::Finished => "finished standing (servos held)",
                End::Stopped => "stopped (Ctrl-C, SIGTERM, SIGHUP, Esc or Select): walked to standing, servos released",
                _ => "stopped by a second stop request: servos released at once",
            }
        );
        if capped > 0 {
            outln!("--max-speed slowed {capped} of the scenario's segments");
        }
    }
    Ok(())
}

fn real_time() -> RealTime {
    RealTime(std::time::Instant::now())
}

/// The start pose: --start-q, or every joint at the middle of its limits.
fn start_pose(args: &DriveArgs, robot: &LoadedRobot) -> Result<PerLeg<Vector3<f64>>> {
    let model = &robot.model;
    let Some(text) = &args.start_q else {
        return Ok(drive::mid_range_pose(model));
    };
    let angle = if args.deg { "deg" } else { "rad" };
    let v = joints::parse_numbers(
        text,
        "--start-q",
        &format!("18 joint angles in {angle}, legs lf lm lr rf rm rr, q1,q2,q3 each"),
    )?;
    let Ok(v18) = <[f64; 18]>::try_from(
        v.iter()
            .map(|&x| if args.deg { x.to_radians() } else { x })
            .collect::<Vec<_>>(),
    ) else {
        crate::bad_input!(
            "--start-q: expected 18 joint angles (6 legs × q1,q2,q3), got {}",
            v.len()
        );
    };
    let state = HexapodState::from_joints(model, model.standing_state().world_from_body, &v18)
        .map_err(|e| Failure::bad_input(format!("--start-q: {e} ({})", robot.source)))?;
    Ok(state.q)
}

/// The drive with the stop counter and the phase lines on stderr.
fn run_drive(
    robot: &LoadedRobot,
    servos: &LoadedServos,
    out: &mut impl ServoOutput,
    source: &mut impl MotionSource,
    settings: &DriveSettings,
    pacer: &mut impl Pacer,
) -> Result<DriveReport> {
    // \r\n: the terminal may be in raw mode (--keyboard), where \n does not return the carriage
    note!("drive: ramp to standing, then the walk; Ctrl-C (or SIGTERM, SIGHUP) walks to standing and releases the servos; a second one releases at once\r\n");
    let mut shown = Progress {
        inner: out,
        next: 0.0,
        tty: std::io::IsTerminal::is_terminal(&std::io::stderr()),
    };
    let report = drive::drive(
        &robot.model,
        &servos.calibration,
        &mut shown,
        source,
        settings,
        pacer,
        &stops,
    )
    .map_err(|e| anyhow::anyhow!("the servo output failed: {e}"));
    if shown.tty && shown.next > 0.0 {
        note!("\r\n");
    }
    report
}

/// The output with a progress line on a terminal's stderr: the time of the frame sent,
/// once a second.
struct Progress<'a, O: ServoOutput> {
    inner: &'a mut O,
    next: f64,
    tty: bool,
}

impl<O: ServoOutput> ServoOutput for Progress<'_, O> {
    fn write_frame(&mut self, frame: &hexabot_hw::output::Frame) -> std::io::Result<()> {
        self.inner.write_frame(frame)?;
        if self.tty && frame.t >= self.next {
            note!("\rdrive: t = {:.0} s", frame.t);
            self.next = frame.t.floor() + 1.0;
        }
        Ok(())
    }
    fn release(&mut self) -> std::io::Result<()> {
        self.inner.release()
    }
}

#[cfg(target_os = "linux")]
fn drive_i2c(
    dev: &Path,
    robot: &LoadedRobot,
    servos: &LoadedServos,
    source: &mut impl MotionSource,
    settings: &DriveSettings,
) -> Result<DriveReport> {
    let mut out =
        hexabot_hw::output::pca9685::open_linux(&dev.display().to_string(), &servos.calibration, &servos.pca9685)
            .map_err(|e| {
                Failure::bad_input(format!("--i2c {}: cannot start the PCA9685 boards: {e}", dev.display()))
            })?;
    run_drive(robot, servos, &mut out, source, settings, &mut real_time())
}

#[cfg(not(target_os = "linux"))]
fn drive_i2c(
    dev: &Path,
    _robot: &LoadedRobot,
    _servos: &LoadedServos,
    _source: &mut impl MotionSource,
    _settings: &DriveSettings,
) -> Result<DriveReport> {
    crate::bad_input!("--i2c {}: I2C is supported on Linux only", dev.display())
}

/// An [`AtomicFile`] as a `std::io::Write` for the dry run's log.
struct AtomicWriter(AtomicFile);

impl std::io::Write for AtomicWriter {
    fn write(&mut self, bytes: &[u8]) -> std::io::Result<usize> {
        self.0.write_all(bytes).map_err(std::io::Error::other)?;
        Ok(bytes.len())
    }
    fn flush(&mut self) -> std::io::Result<()> {
        Ok(())
    }
}
