//! `hexabot simulate`: run a scenario (file or embedded) and write `samples.csv`,
//! `summary.json`, the scenario, and the figures into an output directory, atomically.

use crate::figures::{DynTrace, Trace};
use crate::formats::leg_samples;
use crate::output::StagedDir;
use crate::scenario_file::{self, IntegratorWord, LoadedScenario, PolicyWord, EMBEDDED};
use anyhow::Result;
use clap::Args;
use hexabot::control::experiment::{simulate_with, AtTime, Episode, Moment, Sample, Summary};
use hexabot::control::resolved_rate::{Controller, SingularityPolicy};
use nalgebra::Vector3;
use serde::Serialize;
use serde_json::Value;
use std::fmt::Write as _;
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
    pub integrator: Option<IntegratorWord>,
    /// Override the scenario's singularity policy (damp and scale use the file's
    /// max_damping / approach_time, or 20 mm/rad and 0.05 s).
    #[arg(long, value_enum)]
    pub policy: Option<PolicyWord>,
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
        sc.scenario.integrator = i.into();
    }
    if let Some(p) = args.policy {
        sc.scenario.control.policy = scenario_file::policy_of(p, sc.max_damping, sc.approach_time);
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

/// Most rows one `simulate` writes to samples.csv and draws (each held in memory, about
/// 300 bytes with its figure data).
pub const MAX_ROWS: u64 = 1_000_000;
/// Most steps of a run with `[dynamics]` (every step is held for the multibody run).
pub const MAX_DYNAMICS_STEPS: u64 = 1_000_000;

/// Simulate `sc` and write the output directory `out` (staged, then moved into place).
pub fn simulate_to_dir(sc: &LoadedScenario, out: &Path) -> Result<Written> {
    let g = *sc.leg.model.geometry().expect("scenario_file checks the structure");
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
    // Bound the work before doing it: the rows held for samples.csv and the figures, and
    // with [dynamics] every step (the multibody run tracks each one).
    let rows = n / s.decimation as u64 + 1;
    if rows > MAX_ROWS {
        crate::bad_input!(
            "{}: {n} steps recorded every {} step(s) are {rows} rows of samples.csv, more than the limit of {MAX_ROWS}: raise `decimation` (or --decimation), or lengthen dt / shorten duration",
            sc.source,
            s.decimation
        );
    }
    if sc.dynamics.is_some() && n > MAX_DYNAMICS_STEPS {
        crate::bad_input!(
            "{}: a [dynamics] run tracks every step and holds it: {n} steps is more than the limit of {MAX_DYNAMICS_STEPS}: lengthen dt or shorten duration",
            sc.source
        );
    }
    let mut csv = String::with_capacity(256 * rows.min(1 << 16) as usize);
    let lu = sc.length_unit;
    let k = 1.0 / lu.metres();
    let th_out = s.control.threshold.det * k.powi(3);
    csv.push_str(&leg_samples::header(lu.as_str(), sc.dynamics.is_some()));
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
    let sim_failure = |e: hexabot::control::experiment::ScenarioError| {
        crate::failure::Failure::bad_input(format!("{}: {e} (SI units)", sc.source))
    };
    let (summary, dynamics) = match &sc.dynamics {
        None => {
            let summary = simulate_with(
                &g,
                s,
                |smp| {
                    leg_samples::write_row(&mut csv, smp, None, k, th_out);
                    push_trace(&mut trace, smp, k);
                },
                progress,
            )
            .map_err(sim_failure)?;
            (summary, None)
        }
        Some(setup) => {
            // the multibody run needs the reference at every step; rows are decimated here
            let mut every_step = *s;
            every_step.decimation = 1;
            let mut reference = Vec::with_capacity(n as usize + 1); // n ≤ MAX_DYNAMICS_STEPS
            let mut summary =
                simulate_with(&g, &every_step, |smp| reference.push(*smp), progress).map_err(sim_failure)?;
            let run = crate::multibody_run::run(&sc.leg, setup, s, &reference, &sc.source, lu)?;
            let last = reference.len() - 1;
            let mut recorded = 0;
            for (i, smp) in reference.iter().enumerate() {
                if i % s.decimation == 0 || i == last {
                    leg_samples::write_row(&mut csv, smp, Some(&run.tracking.samples[i]), k, th_out);
                    push_trace(&mut trace, smp, k);
                    recorded += 1;
                }
            }
            summary.recorded = recorded;
            (summary, Some(run))
        }
    };
    if let Some(b) = bar {
        b.finish_and_clear();
    }
    let mut report = SimSummary::new(sc, &summary);
    if let Some(run) = &dynamics {
        report.dynamics = Some(crate::multibody_run::DynamicsSummary::new(run, &sc.leg, lu.as_str(), k));
        report.verdict = report.text();
    }
    let text = report.verdict.clone();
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
    if let Some(run) = &dynamics {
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

/// A value and when it occurs.
#[derive(Debug, Clone, Copy, Serialize)]
struct AtOut {
    value: f64,
    t: f64,
}

fn at(a: &AtTime, k: f64) -> AtOut {
    AtOut {
        value: a.value * k,
        t: a.t,
    }
}

/// The leg at one instant: lengths in the length unit, det J in its cube.
#[derive(Debug, Serialize)]
struct MomentOut {
    t: f64,
    q: [f64; 3],
    foot: [f64; 3],
    commanded: [f64; 3],
    det_j: f64,
}

fn vec3(v: &Vector3<f64>, k: f64) -> [f64; 3] {
    [v.x * k, v.y * k, v.z * k]
}

fn moment(m: &Moment, k: f64) -> MomentOut {
    MomentOut {
        t: m.t,
        q: [m.q.x, m.q.y, m.q.z],
        foot: vec3(&m.foot, k),
        commanded: vec3(&m.commanded, k),
        det_j: m.det * k * k * k,
    }
}

/// A near-singular episode.
#[derive(Debug, Serialize)]
struct EpisodeOut {
    start: MomentOut,
    end: MomentOut,
    open_at_end_of_run: bool,
    duration: f64,
    steps: u64,
    min_abs_det_j: AtOut,
    loci: Vec<&'static str>,
    closest_locus: &'static str,
    joint_rate_at_start: f64,
    max_joint_rate: AtOut,
    det_j_sign_changes: usize,
}

fn episode(e: &Episode, k: f64) -> EpisodeOut {
    EpisodeOut {
        start: moment(&e.start, k),
        end: moment(&e.end, k),
        open_at_end_of_run: e.open,
        duration: e.end.t - e.start.t,
        steps: e.steps,
        min_abs_det_j: at(&e.min_abs_det, k * k * k),
        loci: e.loci.iter().map(|l| l.as_str()).collect(),
        closest_locus: e.closest_locus.as_str(),
        joint_rate_at_start: e.joint_rate_at_start,
        max_joint_rate: at(&e.max_joint_rate, 1.0),
        det_j_sign_changes: e.det_sign_changes,
    }
}

/// A named option and its numbers (the controller, the singularity policy).
#[derive(Debug, Serialize)]
struct NamedOut {
    name: &'static str,
    #[serde(skip_serializing_if = "Option::is_none")]
    max_damping: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    approach_time: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    damping: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    gain: Option<f64>,
}

impl NamedOut {
    fn name(name: &'static str) -> Self {
        NamedOut {
            name,
            max_damping: None,
            approach_time: None,
            damping: None,
            gain: None,
        }
    }
}

fn policy_out(p: &SingularityPolicy, k: f64) -> NamedOut {
    let mut o = NamedOut::name(p.as_str());
    match p {
        SingularityPolicy::None | SingularityPolicy::Stop => {}
        SingularityPolicy::Damp { max_damping } => o.max_damping = Some(max_damping * k),
        SingularityPolicy::Scale { approach_time } => o.approach_time = Some(*approach_time),
    }
    o
}

fn controller_out(c: &Controller, k: f64) -> NamedOut {
    let mut o = NamedOut::name(c.as_str());
    match c {
        Controller::OpenLoop => {}
        Controller::ClosedLoop { gain } => o.gain = Some(*gain),
        Controller::DampedLeastSquares { damping, gain } => {
            o.damping = Some(damping * k);
            o.gain = Some(*gain);
        }
    }
    o
}

/// The leg of the run.
#[derive(Debug, Serialize)]
struct LegOut {
    name: String,
    source: String,
}

/// The units summary.json states.
#[derive(Debug, Serialize)]
struct UnitsOut {
    length: &'static str,
    angle: &'static str,
    time: &'static str,
    velocity: String,
    joint_rate: &'static str,
    det_j: String,
    sigma_min: String,
    damping: String,
}

/// The near-singularity thresholds, output units.
#[derive(Debug, Serialize)]
struct ThresholdOut {
    det_j: f64,
    sigma_min: Option<f64>,
}

/// The start configuration, rad.
#[derive(Debug, Serialize)]
struct StartOut {
    q: [f64; 3],
}

/// When det J changed sign.
#[derive(Debug, Serialize)]
struct SignChangesOut {
    count: usize,
    t: Vec<f64>,
}

/// The largest joint rate, its joint (1-based) and time.
#[derive(Debug, Serialize)]
struct MaxJointRateOut {
    value: f64,
    t: f64,
    joint: usize,
}

/// What the singularity policy did.
#[derive(Debug, Serialize)]
struct PolicyReportOut {
    active_steps: u64,
    first_active: Option<MomentOut>,
    min_scale: f64,
    max_damping: f64,
    stopped: Option<MomentOut>,
    pseudo_inverse_evaluations: u64,
    first_pseudo_inverse_t: Option<f64>,
    rate_limited_steps: u64,
}

/// summary.json (and `simulate --json`): units stated, angles in rad, lengths in the
/// scenario's length unit; `verdict` is the text summary.
#[derive(Debug, Serialize)]
pub struct SimSummary {
    scenario: String,
    description: String,
    source: String,
    leg: LegOut,
    mode: &'static str,
    units: UnitsOut,
    length_unit: &'static str,
    integrator: &'static str,
    dt: f64,
    duration: f64,
    steps: u64,
    decimation: usize,
    samples_recorded: usize,
    command: &'static str,
    controller: NamedOut,
    policy: NamedOut,
    threshold: ThresholdOut,
    max_joint_rate_limit: Option<f64>,
    start: StartOut,
    threshold_crossed: bool,
    min_abs_det_j: AtOut,
    min_sigma_min: AtOut,
    episodes: Vec<EpisodeOut>,
    det_j_sign_changes: SignChangesOut,
    max_joint_rate: MaxJointRateOut,
    max_path_deviation: AtOut,
    max_off_axis_deviation: AtOut,
    departure_tolerance: f64,
    departed_from_command: Option<MomentOut>,
    final_position_error: f64,
    #[serde(rename = "final")]
    last: MomentOut,
    policy_report: PolicyReportOut,
    /// The multibody run's summary, with `[dynamics]`.
    #[serde(skip_serializing_if = "Option::is_none")]
    dynamics: Option<crate::multibody_run::DynamicsSummary>,
    verdict: String,
    /// The policy is damping (the text says how much it damped).
    #[serde(skip)]
    damp_policy: bool,
}

impl SimSummary {
    /// The summary of a kinematic run (`dynamics` added by the caller).
    pub fn new(sc: &LoadedScenario, s: &Summary) -> Self {
        let u = sc.length_unit.as_str();
        let k = 1.0 / sc.length_unit.metres();
        let k3 = k * k * k;
        let c = &sc.scenario.control;
        let p = &s.policy;
        let mut out = SimSummary {
            scenario: sc.name.clone(),
            description: sc.description.clone(),
            source: sc.source.to_string(),
            leg: LegOut {
                name: sc.leg.model.name().to_string(),
                source: sc.leg.source.to_string(),
            },
            mode: sc.scenario.mode.as_str(),
            units: UnitsOut {
                length: u,
                angle: "rad",
                time: "s",
                velocity: format!("{u}/s"),
                joint_rate: "rad/s",
                det_j: format!("{u}^3"),
                sigma_min: format!("{u}/rad"),
                damping: format!("{u}/rad"),
            },
            length_unit: u,
            integrator: sc.scenario.integrator.as_str(),
            dt: sc.scenario.dt,
            duration: sc.scenario.duration,
            steps: s.steps,
            decimation: sc.scenario.decimation,
            samples_recorded: s.recorded,
            command: sc.scenario.command.kind(),
            controller: controller_out(&c.controller, k),
            policy: policy_out(&c.policy, k),
            threshold: ThresholdOut {
                det_j: c.threshold.det * k3,
                sigma_min: c.threshold.sigma_min.map(|v| v * k),
            },
            max_joint_rate_limit: c.max_joint_rate,
            start: StartOut {
                q: [sc.scenario.q0.x, sc.scenario.q0.y, sc.scenario.q0.z],
            },
            threshold_crossed: !s.episodes.is_empty(),
            min_abs_det_j: at(&s.min_abs_det, k3),
            min_sigma_min: at(&s.min_sigma_min, k),
            episodes: s.episodes.iter().map(|e| episode(e, k)).collect(),
            det_j_sign_changes: SignChangesOut {
                count: s.det_sign_changes.len(),
                t: s.det_sign_changes.clone(),
            },
            max_joint_rate: MaxJointRateOut {
                value: s.max_joint_rate.value,
                t: s.max_joint_rate.t,
                joint: s.max_joint_rate_joint,
            },
            max_path_deviation: at(&s.max_path_deviation, k),
            max_off_axis_deviation: at(&s.max_off_axis, k),
            departure_tolerance: sc.scenario.departure_tolerance * k,
            departed_from_command: s.departed.as_ref().map(|m| moment(m, k)),
            final_position_error: s.final_position_error * k,
            last: moment(&s.last, k),
            policy_report: PolicyReportOut {
                active_steps: p.active_steps,
                first_active: p.first_active.as_ref().map(|m| moment(m, k)),
                min_scale: p.min_scale,
                max_damping: p.max_damping * k,
                stopped: p.stopped.as_ref().map(|m| moment(m, k)),
                pseudo_inverse_evaluations: p.pseudo_inverse_steps,
                first_pseudo_inverse_t: p.first_pseudo_inverse,
                rate_limited_steps: p.rate_limited_steps,
            },
            dynamics: None,
            verdict: String::new(),
            damp_policy: matches!(c.policy, SingularityPolicy::Damp { .. }),
        };
        out.verdict = out.text();
        out
    }

    /// A few honest lines: what happened near singularities, what the policy did, the errors.
    pub fn text(&self) -> String {
        let u = self.length_unit;
        let th = self.threshold.det_j;
        let mut out = format!(
            "{} ({}, {}, {}, policy {}): {} steps of {} s.",
            self.scenario, self.integrator, self.command, self.controller.name, self.policy.name, self.steps, self.dt
        );
        let _ = write!(
            out,
            " min |det J| = {:.4e} {u}^3 at t = {:.3} s (threshold {th:e} {u}^3).",
            self.min_abs_det_j.value, self.min_abs_det_j.t
        );
        match self.episodes.first() {
            None => out.push_str(" No near-singular configuration."),
            Some(e) => {
                let f = e.start.foot;
                let peak = self
                    .episodes
                    .iter()
                    .map(|e| e.max_joint_rate)
                    .fold(e.max_joint_rate, |a, b| if b.value > a.value { b } else { a });
                let _ = write!(
                    out,
                    " {} near-singular episode(s), {:.3} s in all; the threshold was first crossed at t = {:.3} s with the \
                     foot at ({:.1}, {:.1}, {:.1}) {u}, closest locus {}; the largest joint rate was {:.3} rad/s then and \
                     {:.4e} rad/s at most inside the episodes (t = {:.3} s).",
                    self.episodes.len(),
                    self.episodes.iter().map(|e| e.duration).sum::<f64>(),
                    e.start.t,
                    f[0],
                    f[1],
                    f[2],
                    e.closest_locus,
                    e.joint_rate_at_start,
                    peak.value,
                    peak.t
                );
            }
        }
        if let Some(first) = self.det_j_sign_changes.t.first() {
            let _ = write!(
                out,
                " det J changed sign {} time(s) (the leg went through a singular locus), first at t = {:.3} s.",
                self.det_j_sign_changes.count, first
            );
        }
        let p = &self.policy_report;
        if p.pseudo_inverse_evaluations > 0 {
            let _ = write!(
                out,
                " J was numerically singular in {} evaluation(s) (first at t = {:.3} s): the minimum-norm solution J+v was used.",
                p.pseudo_inverse_evaluations,
                p.first_pseudo_inverse_t.unwrap_or(0.0)
            );
        }
        if let Some(m) = &p.stopped {
            let _ = write!(out, " The stop policy halted the leg at t = {:.3} s.", m.t);
        }
        if p.min_scale < 1.0 {
            let _ = write!(out, " The command was slowed down to {:.3e} of its speed.", p.min_scale);
        }
        if self.damp_policy && p.active_steps > 0 {
            let _ = write!(
                out,
                " Damping was used in {} step(s), up to {:.3} {u}/rad.",
                p.active_steps, p.max_damping
            );
        }
        if let Some(d) = &self.departed_from_command {
            let _ = write!(
                out,
                " The foot departed from the command (|x - x_d| > {} {u}) at t = {:.3} s.",
                self.departure_tolerance, d.t
            );
        }
        let _ = write!(
            out,
            " Largest joint rate {:.4e} rad/s (q{}, t = {:.3} s); largest deviation from the commanded path {:.4e} {u} \
             (t = {:.3} s), off the commanded axis {:.4e} {u}; final position error {:.4e} {u}.",
            self.max_joint_rate.value,
            self.max_joint_rate.joint,
            self.max_joint_rate.t,
            self.max_path_deviation.value,
            self.max_path_deviation.t,
            self.max_off_axis_deviation.value,
            self.final_position_error
        );
        if let Some(d) = &self.dynamics {
            out.push_str(&d.text());
        }
        out
    }
}
