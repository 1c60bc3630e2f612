//! `hexabot walk`: plan a walk, check every sample, then write samples, summary and plots.
//!
//! The walk is planned in memory at the control rate (the library's resolved-rate
//! walker, `hexabot::hexapod::walk`); every tick is checked for reach, joint limits, joint rates
//! and the singularity margins. Any violation is reported with its time and leg and the
//! command exits 2 with nothing written (unless `--allow-infeasible`). Otherwise the
//! output directory is staged and moved into place whole: `samples.csv` (at the output
//! rate), `summary.json`, and the plots (PNG + SVG).
//!
//! Scenario files: `hexabot_formats::walk_scenario_file`.

use crate::args::{GaitFlag, SwingFlag};
use crate::failure::Failure;
use crate::formats::walk_samples;
use crate::output::{write_atomic, StagedDir};
use crate::plot::{LineChart, Panels, Series, Timeline};
use crate::robot_file::{self, LoadedRobot};
use crate::units::{AngleUnit, LengthUnit};
use crate::walk_scenario_file::{self, finite, positive, GaitWord, SwingWord, TypedBody};
use anyhow::Result;
use clap::Args;
use hexabot::hexapod::body_trajectory::{self as walk_domain, BodyCommand, Scenario, Segment};
use hexabot::hexapod::walk::{self, TickData, WalkParamError, WalkParams};
use hexabot::LegId;
use hexabot_formats::walk_summary::{self, ViolationOut, WalkRun, WalkSummary};
use serde_json::json;
use std::path::{Path, PathBuf};

/// The files a walk's output directory holds (named in its summary.json).
const FILES: [&str; 10] = [
    "samples.csv",
    "summary.json",
    "gait_diagram.png",
    "gait_diagram.svg",
    "margin.png",
    "margin.svg",
    "top_view.png",
    "top_view.svg",
    "joint_angles.png",
    "joint_angles.svg",
];

/// Options of `hexabot walk`.
#[derive(Debug, Args)]
pub struct WalkArgs {
    /// Robot file (TOML); the embedded default robot (models/hexabot.toml) when omitted.
    pub robot: Option<PathBuf>,
    /// Gait [default: tripod, or the scenario's].
    #[arg(long, value_enum)]
    pub gait: Option<GaitFlag>,
    /// Swing path [default: ellipse, or the scenario's].
    #[arg(long, value_enum)]
    pub swing: Option<SwingFlag>,
    /// Forward speed, mm/s [default: 50].
    #[arg(
        long,
        value_name = "MM_PER_S",
        allow_hyphen_values = true,
        conflicts_with = "scenario"
    )]
    pub speed: Option<f64>,
    /// Lateral speed (to the left), mm/s [default: 0].
    #[arg(
        long,
        value_name = "MM_PER_S",
        allow_hyphen_values = true,
        conflicts_with = "scenario"
    )]
    pub lateral: Option<f64>,
    /// Yaw rate (counter-clockwise), deg/s [default: 0].
    #[arg(
        long,
        value_name = "DEG_PER_S",
        allow_hyphen_values = true,
        conflicts_with = "scenario"
    )]
    pub yaw_rate: Option<f64>,
    /// Duration, s [default: 10].
    #[arg(long, value_name = "S", allow_hyphen_values = true, conflicts_with = "scenario")]
    pub duration: Option<f64>,
    /// Body height offset from standing while walking, mm (negative lowers) [default: 0].
    #[arg(long, value_name = "MM", allow_hyphen_values = true, conflicts_with = "scenario")]
    pub body_height: Option<f64>,
    /// Body shift forward of the heading frame while walking, mm [default: 0].
    #[arg(long, value_name = "MM", allow_hyphen_values = true, conflicts_with = "scenario")]
    pub body_forward: Option<f64>,
    /// Body shift to the left of the heading frame while walking, mm [default: 0].
    #[arg(long, value_name = "MM", allow_hyphen_values = true, conflicts_with = "scenario")]
    pub body_lateral: Option<f64>,
    /// Body roll while walking, deg (positive: left side up) [default: 0].
    #[arg(long, value_name = "DEG", allow_hyphen_values = true, conflicts_with = "scenario")]
    pub body_roll: Option<f64>,
    /// Body pitch while walking, deg (positive: nose down) [default: 0].
    #[arg(long, value_name = "DEG", allow_hyphen_values = true, conflicts_with = "scenario")]
    pub body_pitch: Option<f64>,
    /// Body yaw relative to the heading while walking, deg (counter-clockwise) [default: 0].
    #[arg(long, value_name = "DEG", allow_hyphen_values = true, conflicts_with = "scenario")]
    pub body_yaw: Option<f64>,
    /// Time to ramp the body from standing to its offset, s [default: the whole walk].
    #[arg(long, value_name = "S", allow_hyphen_values = true, conflicts_with = "scenario")]
    pub body_ramp: Option<f64>,
    /// Scenario file (TOML): command segments over time and gait settings.
    #[arg(long, value_name = "FILE")]
    pub scenario: Option<PathBuf>,
    /// Swing height, mm [default: 30, or the scenario's].
    #[arg(long, value_name = "MM", allow_hyphen_values = true)]
    pub step_height: Option<f64>,
    /// Gait cycle time, s [default: a 50 mm step at the fastest commanded speed, within 0.5–4 s].
    #[arg(long, value_name = "S", allow_hyphen_values = true)]
    pub cycle_time: Option<f64>,
    /// Control rate, Hz.
    #[arg(long, value_name = "HZ", allow_hyphen_values = true, default_value_t = 1000.0)]
    pub rate: f64,
    /// Rate of the rows in samples.csv, Hz (a divisor of the control rate).
    #[arg(long, value_name = "HZ", allow_hyphen_values = true, default_value_t = 100.0)]
    pub output_rate: f64,
    /// Output directory (replaced whole when the walk is feasible).
    #[arg(long, value_name = "DIR", default_value = "walk-out")]
    pub out: PathBuf,
    /// Write the outputs even when samples are infeasible (listed in summary.json; exit 0).
    #[arg(long)]
    pub allow_infeasible: bool,
    /// Print the summary as JSON on stdout.
    #[arg(long)]
    pub json: bool,
}

const BODY_FLAGS: [&str; 7] = [
    "--body-forward",
    "--body-lateral",
    "--body-height",
    "--body-roll",
    "--body-pitch",
    "--body-yaw",
    "--body-ramp",
];

struct Plan {
    scenario: Scenario,
    params: WalkParams,
    gait_name: &'static str,
    source: String,
}

/// Most control ticks one `hexabot walk` runs (about two minutes of computing).
pub const MAX_WALK_TICKS: f64 = 1e8;
/// Most rows one `hexabot walk` writes and plots (each row is held in memory, ~1.2 kB).
pub const MAX_WALK_ROWS: f64 = 2e5;

fn plan(args: &WalkArgs) -> Result<Plan> {
    let mm = LengthUnit::Mm;
    let (segments, body, file_gait, file_swing, file_height, file_cycle, source) = match &args.scenario {
        Some(path) => {
            let f = walk_scenario_file::read(path)?;
            (
                f.segments,
                f.body,
                f.gait,
                f.swing,
                f.step_height,
                f.cycle_time,
                f.source,
            )
        }
        None => {
            let speed = finite(args.speed.unwrap_or(50.0), "--speed", "mm/s")?;
            let lateral = finite(args.lateral.unwrap_or(0.0), "--lateral", "mm/s")?;
            let yaw = finite(args.yaw_rate.unwrap_or(0.0), "--yaw-rate", "deg/s")?;
            let duration = positive(args.duration.unwrap_or(10.0), "--duration", "s")?;
            let max_speed = mm.si_to_unit(walk_domain::MAX_BODY_SPEED);
            if hexabot::math::hypot(speed, lateral) > max_speed {
                crate::bad_input!(
                    "--speed {speed:e} and --lateral {lateral:e} mm/s make a body speed above the walk's limit of {max_speed} mm/s"
                );
            }
            let max_yaw = walk_domain::MAX_YAW_RATE.to_degrees();
            if yaw.abs() > max_yaw {
                crate::bad_input!("--yaw-rate {yaw:e} deg/s is above the walk's limit of {max_yaw:.1} deg/s");
            }
            if duration > walk_domain::MAX_DURATION {
                crate::bad_input!(
                    "--duration {duration:e} s is above the walk's limit of {} s",
                    walk_domain::MAX_DURATION
                );
            }
            let seg = Segment {
                duration,
                command: BodyCommand {
                    forward: mm.unit_to_si(speed),
                    lateral: mm.unit_to_si(lateral),
                    yaw_rate: yaw.to_radians(),
                },
            };
            let typed = TypedBody {
                forward: args.body_forward.unwrap_or(0.0),
                lateral: args.body_lateral.unwrap_or(0.0),
                height: args.body_height.unwrap_or(0.0),
                roll: args.body_roll.unwrap_or(0.0),
                pitch: args.body_pitch.unwrap_or(0.0),
                yaw: args.body_yaw.unwrap_or(0.0),
                ramp: args.body_ramp,
            };
            let body = typed.target("", BODY_FLAGS, mm, AngleUnit::Deg, duration)?;
            (
                vec![seg],
                vec![body],
                None,
                None,
                None,
                None,
                "command line".to_string(),
            )
        }
    };
    let scenario = walk_scenario_file::body_scenario(segments, body, &source)?;
    let gait_arg = args.gait.map(|g| g.0).or(file_gait).unwrap_or(GaitWord::Tripod);
    let swing = args.swing.map(|s| s.0).or(file_swing).unwrap_or(SwingWord::Ellipse);
    let step_height = match args.step_height {
        Some(h) => {
            let max = mm.si_to_unit(hexabot::hexapod::walk::MAX_STEP_HEIGHT);
            if positive(h, "--step-height", "mm")? > max {
                crate::bad_input!("--step-height {h:e} mm is above the walk's limit of {max} mm");
            }
            Some(mm.unit_to_si(h))
        }
        None => file_height,
    };
    let cycle_time = match args.cycle_time {
        Some(c) => {
            let max = hexabot::hexapod::walk::MAX_CYCLE_TIME;
            if positive(c, "--cycle-time", "s")? > max {
                crate::bad_input!("--cycle-time {c:e} s is above the walk's limit of {max} s");
            }
            Some(c)
        }
        None => file_cycle,
    };
    let max_rate = 1.0 / hexabot::hexapod::walk::MIN_TICK;
    if positive(args.rate, "--rate", "Hz")? > max_rate {
        crate::bad_input!("--rate {:e} Hz is above the walk's limit of {max_rate:e} Hz", args.rate);
    }
    let params = walk_scenario_file::walk_params(&scenario, gait_arg, swing, step_height, cycle_time, 1.0 / args.rate);
    params.validate().map_err(|e| match e {
        WalkParamError::TickTooCoarse { tick, swing } => Failure::bad_input(format!(
            "the swing lasts {swing:e} s (--cycle-time {} s, {} gait), shorter than 10 control ticks of {tick:e} s (--rate {} Hz): lengthen --cycle-time or raise --rate",
            params.cycle_time,
            gait_arg.kind().as_str(),
            args.rate
        )),
        e => Failure::bad_input(format!("walk parameters ({source}): {e}")),
    })?;
    Ok(Plan {
        scenario,
        params,
        gait_name: gait_arg.kind().as_str(),
        source,
    })
}

/// Run `hexabot walk`.
pub fn run(args: &WalkArgs) -> Result<()> {
    let inputs: Vec<&Path> = [args.robot.as_deref(), args.scenario.as_deref()]
        .into_iter()
        .flatten()
        .collect();
    crate::output::check_out_dir("--out", &args.out, &inputs)?;
    let robot = robot_file::load(args.robot.as_deref())?;
    let plan = plan(args)?;
    let every = positive(args.output_rate, "--output-rate", "Hz")?;
    let ratio = args.rate / every;
    if (ratio - ratio.round()).abs() > 1e-9 || ratio < 1.0 {
        crate::bad_input!(
            "--output-rate {} Hz must divide the control rate --rate {} Hz",
            args.output_rate,
            args.rate
        );
    }
    let every = ratio.round() as u64;
    // Bound the work before doing it: control ticks, and the rows held for the plots.
    let ticks = plan.scenario.duration() * args.rate;
    let rows = ticks / every as f64;
    if ticks > MAX_WALK_TICKS || rows > MAX_WALK_ROWS {
        crate::bad_input!(
            "a walk of {} s at --rate {} Hz is {ticks:.3e} control ticks and {rows:.3e} rows at --output-rate {} Hz; the limits are {MAX_WALK_TICKS:.0e} ticks and {MAX_WALK_ROWS:.0e} rows: shorten --duration (or the scenario) or lower --rate / --output-rate",
            plan.scenario.duration(),
            args.rate,
            args.output_rate
        );
    }
    let lu = robot.length_unit;
    let mut samples: Vec<TickData> = Vec::new();
    let mut k = 0u64;
    let report = walk::run(&robot.model, plan.params, &plan.scenario, 1000, |d| {
        if k.is_multiple_of(every) {
            samples.push(*d);
        }
        k += 1;
    })
    .map_err(|e| Failure::bad_input(format!("walk parameters: {e}")))?;
    if report.violation_count > 0 && !args.allow_infeasible {
        let shown: Vec<String> = report
            .violations
            .iter()
            .take(10)
            .map(|v| walk_summary::describe(v, lu))
            .collect();
        let message = format!(
            "infeasible walk ({}): {} of {} samples violate reach, joint limits, joint rates or the singularity margins ({} violations); nothing written. First: {}{}",
            plan.source,
            report.infeasible_samples,
            report.ticks,
            report.violation_count,
            shown.join("; "),
            if report.violation_count > 10 { "; …" } else { "" }
        );
        let details = json!({
            "infeasible_samples": report.infeasible_samples,
            "violations": report.violations.iter().take(100).map(|v| ViolationOut::new(v, lu)).collect::<Vec<_>>(),
            "length_unit": lu.as_str(), "angle_unit": "rad", "time_unit": "s",
        });
        return Err(Failure::new("infeasible", message).with_details(details).into());
    }
    let summary = WalkSummary::new(&WalkRun {
        robot_name: robot.model.name(),
        robot_source: &robot.source,
        length_unit: lu,
        scenario: &plan.scenario,
        params: &plan.params,
        gait_name: plan.gait_name,
        scenario_source: &plan.source,
        report: &report,
        samples: samples.len(),
        control_rate_hz: args.rate,
        output_rate_hz: args.output_rate,
        files: &FILES,
    });
    // through a JSON value: every object's keys sorted, as the contract has them
    let summary_text = serde_json::to_string_pretty(&serde_json::to_value(&summary)?)?;
    let staged = StagedDir::new(&args.out)?;
    walk_samples::write(&staged.file(walk_samples::FILE_NAME), &samples, lu)?;
    write_atomic(&staged.file("summary.json"), summary_text.as_bytes())?;
    draw_plots(staged.path(), &robot, &plan, &samples)?;
    let out = staged.commit()?;
    if args.json {
        outln!("{summary_text}");
    } else {
        out!("{}", summary.text(&out.display().to_string()));
    }
    Ok(())
}

fn draw_plots(dir: &Path, robot: &LoadedRobot, plan: &Plan, samples: &[TickData]) -> Result<()> {
    let lu = robot.length_unit;
    let l = lu.as_str();
    let s = |v: f64| lu.si_to_unit(v);
    let t: Vec<f64> = samples.iter().map(|d| d.t).collect();
    // Stability margin (1-pixel lines: wide strokes overshoot on the one-sample spikes
    // where all six feet are down).
    let margin: Vec<f64> = samples.iter().map(|d| s(d.margin)).collect();
    LineChart {
        title: format!(
            "Static stability margin ({} gait): CoM to the support polygon's edge",
            plan.gait_name
        ),
        x_label: "t [s]".into(),
        y_label: format!("margin [{l}]"),
        series: vec![Series::new("static stability margin", &t, &margin)],
        y_lines: vec![(0.0, "0: the edge of the support polygon".into())],
        thin: true,
        y_include: vec![0.0],
        ..Default::default()
    }
    .render(&dir.join("margin"))?;
    // Top view: body path, feet paths, the body outline at the start and the end.
    let mut series = vec![Series::new(
        "body origin",
        &samples.iter().map(|d| s(d.body.x)).collect::<Vec<_>>(),
        &samples.iter().map(|d| s(d.body.y)).collect::<Vec<_>>(),
    )];
    for id in LegId::ALL {
        series.push(Series::new(
            format!("{} foot", id.short()),
            &samples.iter().map(|d| s(d.feet_in_world[id].x)).collect::<Vec<_>>(),
            &samples.iter().map(|d| s(d.feet_in_world[id].y)).collect::<Vec<_>>(),
        ));
    }
    let outline = |d: &TickData| -> (Vec<f64>, Vec<f64>) {
        let w = d.body.world_from_body(d.body_height);
        let o = &robot.model.body().outline_in_body;
        o.iter()
            .chain(o.first())
            .map(|p| {
                let q = w * nalgebra::Point3::new(p.x, p.y, 0.0);
                (s(q.x), s(q.y))
            })
            .unzip()
    };
    if let (Some(first), Some(last)) = (samples.first(), samples.last()) {
        let (x0, y0) = outline(first);
        let (x1, y1) = outline(last);
        series.push(Series::new("body outline at the start", &x0, &y0).dashed());
        series.push(Series::new("body outline at the end", &x1, &y1).dashed());
    }
    LineChart {
        title: format!("Top view: body and feet ({} gait)", plan.gait_name),
        x_label: format!("world x [{l}]"),
        y_label: format!("world y [{l}]"),
        series,
        equal_aspect: true,
        ..Default::default()
    }
    .render(&dir.join("top_view"))?;
    gait_diagram(&dir.join("gait_diagram"), plan, samples)?;
    joint_angles(&dir.join("joint_angles"), samples)?;
    Ok(())
}

/// Stance (bar) and swing (gap) of every leg against time.
fn gait_diagram(stem: &Path, plan: &Plan, samples: &[TickData]) -> Result<()> {
    let t_end = samples.last().map(|d| d.t).unwrap_or(1.0).max(1e-9);
    // Stance intervals per leg.
    let mut bars: Vec<(usize, f64, f64)> = Vec::new();
    for (row, id) in LegId::ALL.iter().enumerate() {
        let mut start: Option<f64> = None;
        for d in samples {
            match (d.contact[*id], start) {
                (true, None) => start = Some(d.t),
                (false, Some(s0)) => {
                    bars.push((row, s0, d.t));
                    start = None;
                }
                _ => {}
            }
        }
        if let Some(s0) = start {
            bars.push((row, s0, t_end));
        }
    }
    Timeline {
        title: format!(
            "Gait diagram: {} (duty factor {:.3}, cycle {:.3} s); bars = stance, gaps = swing",
            plan.gait_name, plan.params.gait.duty_factor, plan.params.cycle_time
        ),
        x_label: "t [s]".into(),
        y_label: "leg".into(),
        rows: LegId::ALL.iter().map(|id| id.short().to_string()).collect(),
        bars,
        x_end: t_end,
    }
    .render(stem)
}

/// Joint angles of every leg: a 3 × 2 grid of panels, q1..q3 against time, deg.
fn joint_angles(stem: &Path, samples: &[TickData]) -> Result<()> {
    // Left legs in the left column, right legs in the right; front to rear downwards.
    let order = [
        LegId::LeftFront,
        LegId::RightFront,
        LegId::LeftMiddle,
        LegId::RightMiddle,
        LegId::LeftRear,
        LegId::RightRear,
    ];
    let t: Vec<f64> = samples.iter().map(|d| d.t).collect();
    let panels = order
        .iter()
        .map(|&id| LineChart {
            title: format!("{} ({})", id.short(), id.describe()),
            x_label: "t [s]".into(),
            y_label: "angle [deg]".into(),
            series: (0..3)
                .map(|j| {
                    let q: Vec<f64> = samples.iter().map(|d| d.q[id][j].to_degrees()).collect();
                    Series::new(format!("q{}", j + 1), &t, &q)
                })
                .collect(),
            ..Default::default()
        })
        .collect();
    Panels {
        title: "Joint angles per leg (q1 coxa, q2 femur, q3 tibia)".into(),
        panels,
        columns: 2,
        size: (1200, 900),
    }
    .render(stem)
}
