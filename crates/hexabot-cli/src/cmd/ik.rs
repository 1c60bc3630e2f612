//! `hexabot ik`: inverse kinematics of the foot position, one target or a CSV of many.
//!
//! Targets are in the leg file's length unit, in the leg's base frame 0. The analytic
//! method lists every closed-form branch; numeric methods return one solution from the
//! seed. An unreachable or not-converged single target is exit code 2 with the numbers
//! (and `{"error": {...}}` with `--json`); in a batch (`--input`) each row carries its
//! own status and the batch goes on.

use crate::args::LegArg;
use crate::failure::Failure;
use crate::leg_file::{self, LoadedLeg};
use crate::{joints, units::LengthUnit};
use anyhow::{Context, Result};
use clap::{Args, ValueEnum};
use hexabot::ik::{
    analytic, GradientDescent, IkError, IkSolution, IkSolver, LevenbergMarquardt, LimitViolation, Newton,
};
use nalgebra::Vector3;
use serde::Serialize;
use serde_json::json;
use std::fmt::Write as _;
use std::io::{IsTerminal, Write};
use std::path::{Path, PathBuf};

/// Which solver `--method` selects.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum Method {
    /// Closed form, every branch (legs of the report's structure only).
    Analytic,
    /// The seed report's gradient descent (slow baseline).
    Gradient,
    /// Newton–Raphson with J⁻¹ / pseudo-inverse.
    Newton,
    /// Levenberg–Marquardt (damped least squares).
    Lm,
}

impl Method {
    fn as_str(self) -> &'static str {
        match self {
            Method::Analytic => "analytic",
            Method::Gradient => "gradient",
            Method::Newton => "newton",
            Method::Lm => "lm",
        }
    }
}

/// Inverse kinematics: joint values that put the foot at a target.
#[derive(Debug, Args)]
pub struct IkArgs {
    #[command(flatten)]
    leg: LegArg,
    /// Target foot position X,Y,Z in frame 0, in the leg file's length unit; negative
    /// values work as typed: --target -100,50,-80.
    #[arg(
        long,
        value_name = "X,Y,Z",
        allow_hyphen_values = true,
        required_unless_present = "input",
        conflicts_with = "input"
    )]
    target: Option<String>,
    /// Solve every row of a CSV file with header x,y,z (optionally "x [mm]" etc.); writes
    /// CSV, one row per solution, with a status column per target.
    #[arg(long, value_name = "FILE")]
    input: Option<PathBuf>,
    /// With --input: write the CSV here (atomically) instead of stdout.
    #[arg(long, value_name = "FILE", requires = "input")]
    out: Option<PathBuf>,
    /// Solver; default analytic when the leg has the report's structure, else lm.
    #[arg(long, value_enum)]
    method: Option<Method>,
    /// Seed for numeric methods (default: the standing pose 30,20,-110 deg for a
    /// three-revolute leg, zeros otherwise, inside the limits); for analytic, q1 when the
    /// target is on the coxa axis (so 30 deg by default).
    #[arg(long, value_name = "Q1,Q2,...", allow_hyphen_values = true)]
    seed: Option<String>,
    /// Seed values are in degrees (JSON output stays in radians).
    #[arg(long)]
    deg: bool,
    /// Numeric methods: position tolerance in the leg file's length unit (default 1e-9 m,
    /// i.e. 1e-6 for a leg in mm).
    #[arg(long, value_name = "LENGTH", allow_hyphen_values = true)]
    tolerance: Option<f64>,
    /// Numeric methods: iteration cap (defaults: lm and newton 100, gradient 200000; at
    /// most 10000000).
    #[arg(long, value_name = "N")]
    max_iterations: Option<usize>,
    /// Print JSON: {"method", "solutions": [{"q", "branch", "residual", "within_limits", "iterations"}], "length_unit"}.
    #[arg(long)]
    pub json: bool,
}

/// The solver chosen, with its options, behind the library trait.
enum Chosen {
    Analytic,
    /// A numeric solver and its iteration cap.
    Numeric(Box<dyn IkSolver>, usize),
}

/// The largest `--max-iterations` accepted: ten million iterations of one solve (about a
/// second of gradient descent), so that no single target can run for hours.
const MAX_ITERATIONS: usize = 10_000_000;

/// The most iterations a `--input` run may ask for in all (targets × the cap): about ten
/// minutes of gradient descent; beyond it the command refuses before solving.
const MAX_BATCH_ITERATIONS: f64 = 1e10;

/// Run `hexabot ik`.
pub fn run(args: &IkArgs) -> Result<()> {
    let leg = leg_file::load(args.leg.leg.as_deref())?;
    let method = args.method.unwrap_or(if leg.model.geometry().is_some() {
        Method::Analytic
    } else {
        Method::Lm
    });
    if method == Method::Analytic && leg.model.geometry().is_none() {
        return Err(Failure::new(
            "no_closed_form",
            format!(
                "leg '{}' ({}): --method analytic needs the report's structure (docs/conventions.md); use --method lm",
                leg.model.name(),
                leg.source
            ),
        )
        .into());
    }
    let seed = seed_si(&leg, args)?;
    let chosen = solver(&leg, method, args)?;
    if let Some(input) = &args.input {
        return run_batch(&leg, method, &chosen, &seed, input, args);
    }
    let text = args.target.as_deref().unwrap_or_default();
    let target = parse_target(&leg, text)?;
    let rows = solve_one(&leg, &chosen, &target, &seed).map_err(|e| failure(&leg, &e))?;
    let report = IkReport::new(&leg, method, &target, &rows);
    if args.json {
        outln!("{}", serde_json::to_string_pretty(&report)?);
        return Ok(());
    }
    out!("{}", report.text(&leg, args));
    if report.solutions.iter().all(|s| !s.within_limits) {
        crate::stderr::noteln!("warning: no solution lies within the joint limits");
    }
    Ok(())
}

/// The joint limit a solution lies beyond, in output units.
#[derive(Debug, Serialize)]
struct BindingOut {
    bound: f64,
    /// 1-based joint number.
    joint: usize,
    name: String,
    side: &'static str,
    unit: &'static str,
    value: f64,
}

/// One solution of the report (fields in the JSON's key order).
#[derive(Debug, Serialize)]
struct SolutionOut {
    binding_limit: Option<BindingOut>,
    branch: Option<String>,
    iterations: usize,
    /// Joint values, output units.
    q: Vec<f64>,
    /// Position residual, length unit.
    residual: f64,
    within_limits: bool,
}

/// The report of `hexabot ik` for one target: printed as JSON (`--json`) or as text.
/// Fields in the JSON's key order.
#[derive(Debug, Serialize)]
struct IkReport {
    leg: String,
    length_unit: &'static str,
    method: &'static str,
    q1_free: bool,
    q_units: Vec<&'static str>,
    solutions: Vec<SolutionOut>,
    /// The target in frame 0, length unit.
    target: [f64; 3],
}

impl IkReport {
    fn new(leg: &LoadedLeg, method: Method, target: &Vector3<f64>, rows: &[Row]) -> Self {
        let lu = leg.length_unit;
        let solutions = rows
            .iter()
            .map(|s| SolutionOut {
                binding_limit: s.binding_limit.map(|v| BindingOut {
                    bound: leg.joint_from_si(v.joint, v.bound),
                    joint: v.joint + 1,
                    name: leg.model.joint(v.joint).name.clone(),
                    side: v.side.as_str(),
                    unit: leg.joint_unit(v.joint),
                    value: leg.joint_from_si(v.joint, v.value),
                }),
                branch: s.branch.clone(),
                iterations: s.iterations,
                q: s.q.clone(),
                residual: lu.si_to_unit(s.residual),
                within_limits: s.within_limits,
            })
            .collect();
        IkReport {
            leg: leg.model.name().to_string(),
            length_unit: lu.as_str(),
            method: method.as_str(),
            q1_free: rows.first().map(|r| r.q1_free).unwrap_or(false),
            q_units: (0..leg.model.dof()).map(|j| leg.joint_unit(j)).collect(),
            solutions,
            target: [
                lu.si_to_unit(target.x),
                lu.si_to_unit(target.y),
                lu.si_to_unit(target.z),
            ],
        }
    }

    /// The report for people: the target, the free q1 if any, one line per solution.
    fn text(&self, leg: &LoadedLeg, args: &IkArgs) -> String {
        let u = self.length_unit;
        let t = self.target;
        let mut out = format!(
            "leg '{}' ({}), method {}: target ({}, {}, {}) {u}\n",
            self.leg, leg.source, self.method, t[0], t[1], t[2]
        );
        if self.q1_free {
            let q1 = self
                .solutions
                .first()
                .and_then(|r| r.q.first().copied())
                .unwrap_or_default();
            let (q1_text, from) = match args.seed {
                Some(_) => (q1_as_typed(q1, args.deg), "from --seed"),
                None => (q1_as_typed(q1, true), "the standing pose's, the default of --seed"),
            };
            let _ = writeln!(
                out,
                "the target is on the coxa axis: q1 is free (singular); the solutions use q1 = {q1_text} ({from})"
            );
        }
        let _ = writeln!(
            out,
            "  {:<16} {:>40}  {:>12}  {:>6}  iterations",
            "branch",
            format!("q [{}]", self.q_units.join(", ")),
            format!("residual [{u}]"),
            "limits"
        );
        for s in &self.solutions {
            let q: Vec<String> = s.q.iter().map(|v| format!("{v:>12.8}")).collect();
            let limits = match &s.binding_limit {
                None => "ok".to_string(),
                Some(v) => format!("joint {} {} {}", v.joint, v.side, "limit"),
            };
            let _ = writeln!(
                out,
                "  {:<16} {:>40}  {:>12.3e}  {:>6}  {}",
                s.branch.as_deref().unwrap_or("-"),
                q.join(" "),
                s.residual,
                limits,
                s.iterations
            );
        }
        out
    }
}

/// One solution in output form (joint values in output units, residual in m).
struct Row {
    q: Vec<f64>,
    branch: Option<String>,
    residual: f64,
    within_limits: bool,
    binding_limit: Option<LimitViolation>,
    iterations: usize,
    q1_free: bool,
}

fn solve_one(leg: &LoadedLeg, chosen: &Chosen, target: &Vector3<f64>, seed: &[f64]) -> Result<Vec<Row>, IkError> {
    let model = &leg.model;
    match chosen {
        Chosen::Analytic => {
            let set = analytic::solve_all_model(model, target, seed.first().copied().unwrap_or(0.0))?;
            Ok(set
                .as_slice()
                .iter()
                .map(|s| Row {
                    q: (0..3).map(|j| leg.joint_from_si(j, s.q[j])).collect(),
                    branch: Some(s.branch.as_str().to_string()),
                    residual: s.residual,
                    within_limits: s.within_limits,
                    binding_limit: s.binding_limit,
                    iterations: 0,
                    q1_free: set.q1_free,
                })
                .collect())
        }
        Chosen::Numeric(solver, _) => {
            let s: IkSolution = solver.solve(model, target, seed)?;
            Ok(vec![Row {
                q: s.q.iter().enumerate().map(|(j, &v)| leg.joint_from_si(j, v)).collect(),
                branch: s.branch.map(|b| b.as_str().to_string()),
                residual: s.residual,
                within_limits: s.within_limits,
                binding_limit: s.binding_limit,
                iterations: s.iterations,
                q1_free: false,
            }])
        }
    }
}

/// A library IK error as a user-facing failure: the numbers in the leg file's unit.
fn failure(leg: &LoadedLeg, e: &IkError) -> anyhow::Error {
    let lu = leg.length_unit;
    let u = lu.as_str();
    let f = match e {
        IkError::Unreachable {
            distance,
            min_reach,
            max_reach,
            coxa,
        } => Failure::new(
            "unreachable",
            format!(
                "target out of reach: its distance from the femur joint is {} {u} ({} coxa branch, the nearest), outside the reach [{}, {}] {u} = [|L2 - L3|, L2 + L3] of leg '{}'",
                short(lu.si_to_unit(*distance)),
                coxa.as_str(),
                short(lu.si_to_unit(*min_reach)),
                short(lu.si_to_unit(*max_reach)),
                leg.model.name()
            ),
        )
        .with_details(json!({"distance": lu.si_to_unit(*distance), "min_reach": lu.si_to_unit(*min_reach),
                             "max_reach": lu.si_to_unit(*max_reach), "coxa": coxa.as_str(), "length_unit": u})),
        IkError::NotConverged {
            residual,
            iterations,
            tolerance,
            q,
        } => Failure::new(
            "not_converged",
            format!(
                "not converged: residual {} {u} after {iterations} iterations (tolerance {} {u}); the target may be out of reach or outside the joint limits",
                short(lu.si_to_unit(*residual)),
                short(lu.si_to_unit(*tolerance))
            ),
        )
        .with_details(json!({"residual": lu.si_to_unit(*residual), "iterations": iterations,
                             "tolerance": lu.si_to_unit(*tolerance), "length_unit": u,
                             "q": q.iter().enumerate().map(|(j, &v)| leg.joint_from_si(j, v)).collect::<Vec<_>>()})),
        IkError::OutsideLimits { branch, violation } => Failure::new("outside_limits", format!("{e}"))
            .with_details(json!({"branch": branch.as_str(), "joint": violation.joint + 1})),
        IkError::NoClosedForm { .. } => Failure::new("no_closed_form", format!("{e}")),
        IkError::NonFiniteTarget { .. }
        | IkError::TargetOutOfDomain { .. }
        | IkError::InvalidOption { .. }
        | IkError::Seed(_) => {
            Failure::bad_input(format!("{e}"))
        }
    };
    f.into()
}

/// A length for a message: 9 significant digits, so unit conversions' last-bit noise
/// (50.000000000000014) does not show; JSON carries the full value.
/// q1 (given in rad) as a user reads it: degrees when `deg`, else radians, rounded.
fn q1_as_typed(q1_rad: f64, deg: bool) -> String {
    if deg {
        format!("{} deg", short(q1_rad.to_degrees()))
    } else {
        format!("{} rad", short(q1_rad))
    }
}

fn short(v: f64) -> String {
    let s = format!("{v:.9e}");
    s.parse::<f64>().map(|x| x.to_string()).unwrap_or(s)
}

/// `--target X,Y,Z`: the foot's target in frame 0, in the leg file's length unit.
fn parse_target(leg: &LoadedLeg, text: &str) -> Result<Vector3<f64>> {
    let lu = leg.length_unit;
    let point = format!(
        "the foot's target point X,Y,Z in {} (frame 0), such as 120,0,-80",
        lu.as_str()
    );
    let v = joints::parse_numbers(text, "--target", &point)?;
    if v.len() != 3 {
        crate::bad_input!(
            "--target: expected 3 values X,Y,Z in {}, got {} ('{text}')",
            lu.as_str(),
            v.len()
        );
    }
    let target = Vector3::new(lu.unit_to_si(v[0]), lu.unit_to_si(v[1]), lu.unit_to_si(v[2]));
    for (axis, &si) in ["X", "Y", "Z"].iter().zip(target.iter()) {
        joints::check_length_domain(leg, si, &format!("--target: {axis}"))?;
    }
    Ok(target)
}

fn seed_si(leg: &LoadedLeg, args: &IkArgs) -> Result<Vec<f64>> {
    match &args.seed {
        Some(text) => {
            let typed = joints::parse_list(text, "--seed")?;
            joints::typed_to_si(leg, &typed, args.deg, "--seed")
        }
        None => Ok(leg.model.standing_configuration()),
    }
}

fn solver(leg: &LoadedLeg, method: Method, args: &IkArgs) -> Result<Chosen> {
    let unit = leg.length_unit;
    let tolerance = match args.tolerance {
        None => None,
        // a length of the numeric domain (so that the gradient's ½·tol² stays finite too)
        Some(t) if t.is_finite() && t > 0.0 && unit.unit_to_si(t) <= hexabot::model::domain::MAX_LENGTH => {
            Some(unit.unit_to_si(t))
        }
        Some(t) if t.is_finite() && t > 0.0 => crate::bad_input!(
            "--tolerance: {t:e} {u} is beyond the numeric domain (at most {max:e} {u})",
            u = unit.as_str(),
            max = unit.si_to_unit(hexabot::model::domain::MAX_LENGTH)
        ),
        Some(t) => crate::bad_input!("--tolerance: {t} {} is not a positive finite length", unit.as_str()),
    };
    if let Some(n) = args.max_iterations {
        if n > MAX_ITERATIONS {
            crate::bad_input!("--max-iterations {n} is above the command's limit of {MAX_ITERATIONS}");
        }
    }
    Ok(match method {
        Method::Analytic => {
            if args.tolerance.is_some() || args.max_iterations.is_some() {
                crate::bad_input!("--tolerance and --max-iterations apply to numeric methods, not analytic");
            }
            Chosen::Analytic
        }
        Method::Lm => {
            let mut s = LevenbergMarquardt::default();
            s.tolerance = tolerance.unwrap_or(s.tolerance);
            s.max_iterations = args.max_iterations.unwrap_or(s.max_iterations);
            let cap = s.max_iterations;
            Chosen::Numeric(Box::new(s), cap)
        }
        Method::Newton => {
            let mut s = Newton::default();
            s.tolerance = tolerance.unwrap_or(s.tolerance);
            s.max_iterations = args.max_iterations.unwrap_or(s.max_iterations);
            let cap = s.max_iterations;
            Chosen::Numeric(Box::new(s), cap)
        }
        Method::Gradient => {
            let mut s = GradientDescent::default();
            if let Some(t) = tolerance {
                s.threshold = 0.5 * t * t; // C = ½‖f − X‖² < ½ tol²
            }
            s.max_iterations = args.max_iterations.unwrap_or(s.max_iterations);
            let cap = s.max_iterations;
            Chosen::Numeric(Box::new(s), cap)
        }
    })
}

/// Header of the input CSV: x, y, z, each optionally with a unit in brackets.
fn input_units(leg: &LoadedLeg, header: &csv::StringRecord, path: &Path) -> Result<[LengthUnit; 3]> {
    let names = ["x", "y", "z"];
    if header.len() != 3 {
        crate::bad_input!(
            "{}: line 1: expected the header x,y,z (optionally 'x [mm]'), got {} columns: {:?}",
            path.display(),
            header.len(),
            header.iter().collect::<Vec<_>>()
        );
    }
    let mut out = [leg.length_unit; 3];
    for (i, field) in header.iter().enumerate() {
        let field = field.trim();
        let (name, unit) = match crate::formats::header::split(field) {
            (n, "") => (n, None),
            (n, u) => (n, Some(u)),
        };
        if !name.eq_ignore_ascii_case(names[i]) {
            crate::bad_input!(
                "{}: line 1, column {}: expected '{}' (header x,y,z), got '{field}'",
                path.display(),
                i + 1,
                names[i]
            );
        }
        out[i] = match unit {
            None => leg.length_unit,
            Some("mm") => LengthUnit::Mm,
            Some("m") => LengthUnit::M,
            Some(other) => crate::bad_input!(
                "{}: line 1, column {}: unit '{other}' in '{field}' is not mm or m",
                path.display(),
                i + 1
            ),
        };
    }
    Ok(out)
}

fn read_targets(leg: &LoadedLeg, path: &Path) -> Result<Vec<Vector3<f64>>> {
    let text = crate::input::read_text(path, "targets file", crate::input::MAX_CSV_BYTES)?;
    let mut reader = csv::ReaderBuilder::new()
        .has_headers(true)
        .trim(csv::Trim::All)
        .flexible(true)
        .comment(Some(b'#'))
        .from_reader(text.as_bytes());
    let header = reader
        .headers()
        .map_err(|e| Failure::bad_input(format!("{}: line 1: {e}", path.display())))?
        .clone();
    let units = input_units(leg, &header, path)?;
    let mut out = Vec::new();
    for record in reader.records() {
        let record = record.map_err(|e| Failure::bad_input(format!("{}: {e}", path.display())))?;
        let line = record.position().map(|p| p.line()).unwrap_or(0);
        if record.len() != 3 {
            crate::bad_input!(
                "{}: line {line}: expected 3 values x,y,z, got {}",
                path.display(),
                record.len()
            );
        }
        let mut v = [0.0; 3];
        for (i, field) in record.iter().enumerate() {
            let col = ["x", "y", "z"][i];
            v[i] = match field.parse::<f64>() {
                Ok(x) if x.is_finite() => units[i].unit_to_si(x),
                Ok(_) => crate::bad_input!(
                    "{}: line {line}, column {col}: '{field}' is not a finite number",
                    path.display()
                ),
                Err(_) => crate::bad_input!(
                    "{}: line {line}, column {col}: '{field}' is not a number",
                    path.display()
                ),
            };
        }
        for (col, &si) in ["x", "y", "z"].iter().zip(&v) {
            joints::check_length_domain(leg, si, &format!("{}: line {line}, column {col}", path.display()))?;
        }
        out.push(Vector3::new(v[0], v[1], v[2]));
    }
    if out.is_empty() {
        crate::bad_input!("{}: no targets after the header x,y,z", path.display());
    }
    Ok(out)
}

fn run_batch(
    leg: &LoadedLeg,
    method: Method,
    chosen: &Chosen,
    seed: &[f64],
    input: &Path,
    args: &IkArgs,
) -> Result<()> {
    if args.json && args.out.is_none() {
        crate::bad_input!("--json with --input needs --out FILE: stdout carries the CSV otherwise");
    }
    if let Some(out) = &args.out {
        crate::output::check_out_file("--out", out)?;
    }
    let targets = read_targets(leg, input)?;
    if let Chosen::Numeric(_, cap) = chosen {
        let work = targets.len() as f64 * *cap as f64;
        if work > MAX_BATCH_ITERATIONS {
            crate::bad_input!(
                "{}: {} targets × {cap} iterations (--max-iterations) exceed the command's limit of {MAX_BATCH_ITERATIONS:e} iterations in all: split the file or lower --max-iterations",
                input.display(),
                targets.len()
            );
        }
    }
    let lu = leg.length_unit;
    let u = lu.as_str();
    let n = leg.model.dof();
    let mut w = csv::Writer::from_writer(Vec::new());
    let mut header = vec![
        "target".to_string(),
        format!("x [{u}]"),
        format!("y [{u}]"),
        format!("z [{u}]"),
        "status".into(),
        "branch".into(),
    ];
    header.extend((0..n).map(|j| format!("q{} [{}]", j + 1, leg.joint_unit(j))));
    header.extend([
        format!("residual [{u}]"),
        "within_limits".into(),
        "iterations".into(),
        "message".into(),
    ]);
    w.write_record(&header)?;
    let bar = progress(targets.len());
    let (mut solved, mut unreachable, mut other) = (0usize, 0usize, 0usize);
    for (i, t) in targets.iter().enumerate() {
        let mut lead = vec![
            (i + 1).to_string(),
            lu.si_to_unit(t.x).to_string(),
            lu.si_to_unit(t.y).to_string(),
            lu.si_to_unit(t.z).to_string(),
        ];
        match solve_one(leg, chosen, t, seed) {
            Ok(rows) => {
                solved += 1;
                for s in rows {
                    let mut rec = lead.clone();
                    rec.push("ok".into());
                    rec.push(s.branch.clone().unwrap_or_default());
                    rec.extend(s.q.iter().map(|v| v.to_string()));
                    rec.push(lu.si_to_unit(s.residual).to_string());
                    rec.push(s.within_limits.to_string());
                    rec.push(s.iterations.to_string());
                    rec.push(match s.binding_limit {
                        Some(v) => format!(
                            "joint {} ({}) beyond its {} limit",
                            v.joint + 1,
                            leg.model.joint(v.joint).name,
                            v.side.as_str()
                        ),
                        None if s.q1_free => "on the coxa axis: q1 free, taken from the seed".into(),
                        None => String::new(),
                    });
                    w.write_record(&rec)?;
                }
            }
            Err(e) => {
                let (status, residual, iterations) = match &e {
                    IkError::Unreachable { .. } => {
                        unreachable += 1;
                        ("unreachable", String::new(), String::new())
                    }
                    IkError::NotConverged {
                        residual, iterations, ..
                    } => {
                        other += 1;
                        (
                            "not_converged",
                            lu.si_to_unit(*residual).to_string(),
                            iterations.to_string(),
                        )
                    }
                    _ => {
                        other += 1;
                        ("error", String::new(), String::new())
                    }
                };
                let message = failure(leg, &e).to_string();
                lead.push(status.into());
                lead.push(String::new());
                lead.extend((0..n).map(|_| String::new()));
                lead.extend([residual, String::new(), iterations, message]);
                w.write_record(&lead)?;
            }
        }
        bar.inc(1);
    }
    bar.finish_and_clear();
    let bytes = w.into_inner().context("CSV buffer")?;
    match &args.out {
        Some(path) => crate::output::write_atomic(path, &bytes)?,
        None => std::io::stdout().write_all(&bytes)?,
    }
    let summary = BatchSummary {
        length_unit: u,
        method: method.as_str(),
        not_solved_otherwise: other,
        out: args.out.as_ref().map(|p| p.display().to_string()),
        solved,
        targets: targets.len(),
        unreachable,
    };
    if args.json {
        outln!("{}", serde_json::to_string_pretty(&summary)?);
    } else {
        crate::stderr::noteln!("{}", summary.text());
    }
    Ok(())
}

/// The summary of a batch (`--input`): JSON on stdout with `--json`, else a line on
/// stderr. Fields in the JSON's key order.
#[derive(Debug, Serialize)]
struct BatchSummary {
    length_unit: &'static str,
    method: &'static str,
    not_solved_otherwise: usize,
    /// The CSV file written, if not stdout.
    out: Option<String>,
    solved: usize,
    targets: usize,
    unreachable: usize,
}

impl BatchSummary {
    fn text(&self) -> String {
        format!(
            "{} targets with method {}: {} solved, {} unreachable, {} not solved otherwise",
            self.targets, self.method, self.solved, self.unreachable, self.not_solved_otherwise
        )
    }
}

fn progress(n: usize) -> indicatif::ProgressBar {
    if std::io::stderr().is_terminal() && n > 1000 {
        indicatif::ProgressBar::new(n as u64)
    } else {
        indicatif::ProgressBar::hidden()
    }
}
