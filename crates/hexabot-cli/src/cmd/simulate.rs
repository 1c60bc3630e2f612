//! `hexabot simulate`: run a scenario (file or embedded) and write `samples.csv`,
//! `summary.json`, the scenario, and the figures into an output directory, atomically.

use crate::args::{IntegratorFlag, PolicyFlag};
use crate::figures::{DynTrace, Trace};
use crate::formats::leg_samples;
use crate::output::StagedDir;
use crate::scenario_file::{self, LoadedScenario, EMBEDDED};
use anyhow::Result;
use clap::Args;
use hexabot::control::experiment::Sample;
use hexabot_formats::leg_summary::SimSummary;
use serde_json::Value;
use std::io::IsTerminal;
use std::path::{Path, PathBuf};

/// Run a resolved-rate simulation and write samples.csv, summary.json and the figures.
#[derive(Debug, Args)]
pub struct SimulateArgs {
    /// Scenario file (TOML); the embedded scenario `seed-a70` when omitted.
    #[arg(value_name = "SCENARIO_FILE", conflicts_with = "scenario")]
    pub file: Option<PathBuf>,
    /// An embedded scenario by name: seed-a70, seed-a150, a150-damped, a150-scale, ellipse-step, line,
    /// seed-a70-servo, seed-a150-servo (the multibody leg on position servos tracking the
    /// resolved-rate run), ellipse-step-servo (position servos tracking the IK of the ellipse).
    #[arg(long, value_name = "NAME")]
    pub scenario: Option<String>,
    /// Output directory (replaced whole, atomically); default out/NAME, NAME the
    /// scenario's name, so that runs of different scenarios do not replace each other.
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Override the scenario's integrator.
    #[arg(long, value_enum)]
    pub integrator: Option<IntegratorFlag>,
    /// Override the scenario's singularity policy (damp and scale use the file's
    /// max_damping / approach_time, or 20 mm/rad and 0.05 s).
    #[arg(long, value_enum)]
    pub policy: Option<PolicyFlag>,
    /// Override the scenario's decimation: record every N-th step in samples.csv.
    #[arg(long, value_name = "N")]
    pub decimation: Option<usize>,
    /// List the embedded scenarios and exit.
    #[arg(long)]
    pub list: bool,
    /// Print summary.json on stdout instead of the text summary.
    #[arg(long)]
    pub json: bool,
}

/// Steps from which a progress bar is shown (when stderr is a terminal).
const PROGRESS_FROM_STEPS: u64 = 200_000;

/// Run `hexabot simulate`.
pub fn run(args: &SimulateArgs) -> Result<()> {
    if args.list {
        for (name, text) in EMBEDDED {
            let desc = scenario_file::parse(text, name, None)
                .map(|s| s.description)
                .unwrap_or_default();
            outln!("{name:18} {desc}");
        }
        return Ok(());
    }
    let mut sc = scenario_file::load(args.file.as_deref(), args.scenario.as_deref())?;
    if let Some(i) = args.integrator {
        sc.scenario.integrator = i.0.into();
    }
    if let Some(p) = args.policy {
        sc.scenario.control.policy = scenario_file::policy_of(p.0, sc.max_damping, sc.approach_time);
    }
    if let Some(d) = args.decimation {
        if d == 0 {
            crate::bad_input!("--decimation 0: must be an integer >= 1");
        }
        sc.scenario.decimation = d;
    }
    if let Err(e) = sc.scenario.validate() {
        crate::bad_input!("{}: {e} (SI units)", sc.source);
    }
    let dir = match &args.out {
        Some(d) => d.clone(),
        None => default_out_dir(&sc, args.file.as_deref()),
    };
    let inputs: Vec<&Path> = [args.file.as_deref(), sc.leg_path.as_deref()]
        .into_iter()
        .flatten()
        .collect();
    crate::output::check_out_dir("--out", &dir, &inputs)?;
    let out = simulate_to_dir(&sc, &dir)?;
    if args.json {
        outln!("{}", serde_json::to_string_pretty(&out.summary_json)?);
    } else {
        outln!("{}", out.text);
        outln!("wrote {}", out.dir.display());
    }
    Ok(())
}

/// Where a run goes without `--out`: `out/NAME`, NAME the scenario's name when it is a
/// plain file name (letters, digits, `-`, `_`, `.`), else the scenario file's stem.
pub fn default_out_dir(sc: &LoadedScenario, file: Option<&Path>) -> PathBuf {
    let plain = |n: &str| {
        !n.is_empty()
            && !n.starts_with('.')
            && n.chars()
                .all(|c| c.is_ascii_alphanumeric() || matches!(c, '-' | '_' | '.'))
    };
    let stem = file
        .and_then(Path::file_stem)
        .and_then(|s| s.to_str())
        .filter(|s| plain(s));
    let name = if plain(&sc.name) {
        sc.name.as_str()
    } else {
        stem.unwrap_or("scenario")
    };
    Path::new("out").join(name)
}

/// What a run wrote.
pub struct Written {
    /// The output directory.
    pub dir: PathBuf,
    /// summary.json's content.
    pub summary_json: Value,
    /// A few lines for people.
    pub text: String,
}

/// Simulate `sc` and write the output directory `out` (staged, then moved into place).
pub fn simulate_to_dir(sc: &LoadedScenario, out: &Path) -> Result<Written> {
    let s = &sc.scenario;
    let n = s.steps();
    let bar = (n >= PROGRESS_FROM_STEPS && std::io::stderr().is_terminal()).then(|| {
        let b = indicatif::ProgressBar::new(n);
        b.set_style(
            indicatif::ProgressStyle::with_template("simulating {bar:40} {pos}/{len} steps ({eta})")
                .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
        );
        b
    });
    let rows = n / s.decimation as u64 + 1;
    let lu = sc.length_unit;
    let k = 1.0 / lu.metres();
    let th_out = s.control.threshold.det * k.powi(3);
    let columns = hexabot_formats::leg_samples::columns(lu.as_str(), sc.dynamics.is_some());
    let mut csv = String::with_capacity(256 * rows.min(1 << 16) as usize);
    csv.push_str(&leg_samples::header(&columns));
    let mut values = Vec::with_capacity(columns.len());
    let mut trace = Trace {
        scenario: Some(sc.name.clone()),
        length_unit: lu.as_str().to_string(),
        det_threshold: Some(th_out),
        cmd: Some(Default::default()),
        cmd_v: Some(Default::default()),
        near: Some(Vec::new()),
        ..Default::default()
    };
    let progress = |i, _| {
        if let Some(b) = &bar {
            b.set_position(i);
        }
    };
    // the run and its bounds are the shared ones (hexabot_formats::experiment)
    let run = hexabot_formats::experiment::run(
        sc,
        |smp, d| {
            leg_samples::write_row(&mut csv, &columns, &mut values, smp, d, k, th_out);
            push_trace(&mut trace, smp, k);
        },
        progress,
    )?;
    if let Some(b) = bar {
        b.finish_and_clear();
    }
    let report = SimSummary::new(sc, &run);
    let text = report.verdict().to_string();
    // through a JSON value: every object's keys sorted, as the contract has them
    let summary_json = serde_json::to_value(&report)?;
    let staged = StagedDir::new(out)?;
    crate::output::write_atomic(&staged.file(leg_samples::FILE_NAME), csv.as_bytes())?;
    crate::output::write_atomic(
        &staged.file("summary.json"),
        (serde_json::to_string_pretty(&summary_json)? + "\n").as_bytes(),
    )?;
    crate::output::write_atomic(&staged.file("scenario.toml"), sc.text.as_bytes())?;
    if let Some(p) = &sc.leg_path {
        let leg_text = crate::input::read_bytes(p, "leg file", crate::input::MAX_TOML_BYTES)?;
        crate::output::write_atomic(&staged.file("leg.toml"), &leg_text)?;
    }
    trace.render_all(staged.path())?;
    if let Some(run) = &run.dynamics {
        let figures = DynTrace {
            scenario: Some(sc.name.clone()),
            ..DynTrace::from_run(run, s.decimation, lu.as_str(), k)
        };
        figures.render(staged.path())?;
    }
    let dir = staged.commit()?;
    Ok(Written {
        dir,
        summary_json,
        text,
    })
}

fn push_trace(tr: &mut Trace, s: &Sample, k: f64) {
    tr.t.push(s.t);
    for i in 0..3 {
        tr.q[i].push(s.q[i]);
        tr.qd[i].push(s.qd[i]);
        tr.foot[i].push(s.foot[i] * k);
        tr.foot_v[i].push(s.foot_velocity[i] * k);
        if let Some(c) = &mut tr.cmd {
            c[i].push(s.target.position[i] * k);
        }
        if let Some(c) = &mut tr.cmd_v {
            c[i].push(s.target.velocity[i] * k);
        }
    }
    tr.det.push(s.det * k * k * k);
    if let Some(n) = &mut tr.near {
        n.push(s.near);
    }
}
