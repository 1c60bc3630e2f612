//! `hexabot singularity`: the factorized det J of the loaded leg and its singular loci in
//! words, the classification of a configuration (`--q`), and a CSV map of |det J| over
//! joint space (`--grid N`).
//!
//! For a leg of the report's structure det J = −L2·L3·sin a3·(L1 + L2 cos a2 + L3 cos(a2+a3))
//! (a_i = q_i + theta_i) does not depend on q1, so the map covers q2 × q3. Other chains
//! have no factorized form: the command says so, classifies by numeric rank and smallest
//! singular value, and maps |det J| (n = 3 joints) or Yoshikawa's sqrt(det(J Jᵀ)) over all
//! joints, refusing grids above [`MAX_GRID_POINTS`].

use crate::args::LegArg;
use crate::failure::Failure;
use crate::formats::batch::{RowWriter, Sink};
use crate::leg_file::LoadedLeg;
use crate::report::singularity::{position_jacobian_out, Singularity};
use crate::{joints, leg_file};
use anyhow::Result;
use clap::Args;
use hexabot::kinematics::det_map::JointGridMap;
use hexabot::kinematics::jacobian::{manipulability, position_jacobian};
use hexabot::kinematics::singularity::{classify, Locus, Tolerance};
use hexabot::JointKind;
use nalgebra::DMatrix;
use serde::Serialize;
use std::fmt::Write as _;
use std::path::PathBuf;

/// Largest grid (points in all) the command computes.
pub const MAX_GRID_POINTS: u64 = 10_000_000;

/// The factorized det J, its singular loci, a configuration's classification, a map.
#[derive(Debug, Args)]
pub struct SingularityArgs {
    #[command(flatten)]
    leg: LegArg,
    /// Classify this configuration: rad (deg with --deg) for revolute joints, the leg
    /// file's length unit for prismatic ones. Negative values work: --q 0,-30,0 --deg.
    #[arg(long, value_name = "Q1,Q2,...", allow_hyphen_values = true)]
    q: Option<String>,
    /// Revolute joint values of --q are in degrees (JSON output stays in radians).
    #[arg(long, requires = "q")]
    deg: bool,
    /// Write a CSV map of |det J| with N points per joint over each joint's limits (or
    /// [−π, π] for a revolute joint without limits), ends included; with --out FILE and a
    /// leg of the report's structure, also a heat map FILE.png and FILE.svg.
    #[arg(long, value_name = "N")]
    grid: Option<u64>,
    /// With --grid: write the map to this file (atomically) instead of stdout.
    #[arg(long, value_name = "FILE", requires = "grid")]
    out: Option<PathBuf>,
    /// Print JSON: {"structure", "det_formula", "loci", "classification", "grid", ...}.
    #[arg(long)]
    pub json: bool,
}

/// Range of joint j for the map (SI), or an error naming the joint.
fn joint_range(leg: &LoadedLeg, j: usize) -> Result<(f64, f64)> {
    let f = leg.model.joint(j);
    match leg.model.joint_range(j) {
        Some(l) => Ok((l.lower, l.upper)),
        None => crate::bad_input!(
            "--grid: joint {} ('{}') is prismatic and has no limits in {}: a map needs its range (add limits = [lower, upper])",
            j + 1,
            f.name,
            leg.source
        ),
    }
}

/// Run `hexabot singularity`.
pub fn run(args: &SingularityArgs) -> Result<()> {
    let leg = leg_file::load(args.leg.leg.as_deref())?;
    let lu = leg.length_unit;
    let model = &leg.model;
    if let (Some(_), Some(out)) = (args.grid, &args.out) {
        crate::output::check_out_file("--out", out)?;
    }
    if args.json && args.grid.is_some() && args.out.is_none() {
        crate::bad_input!("--grid with --json needs --out FILE: the JSON goes to stdout, the map to the file");
    }
    if let Some(n) = args.grid {
        if n < 2 {
            crate::bad_input!("--grid: {n} points per joint; a map needs at least 2 (both ends of each range)");
        }
    }

    // classification of --q
    let classification = match &args.q {
        None => None,
        Some(text) => {
            let typed = joints::parse_list(text, "--q")?;
            let q = joints::typed_to_si(&leg, &typed, args.deg, "--q")?;
            let c = classify(model, &q, &Tolerance::default())?;
            let n = q.len();
            let jac = position_jacobian(model, &q)?;
            let jout = position_jacobian_out(&leg, &DMatrix::from_column_slice(3, n, jac.as_slice()));
            let meas = manipulability(&jout)?;
            let all_revolute = (0..n).all(|j| model.joint(j).joint == JointKind::Revolute);
            let det = match (c.det, all_revolute) {
                (Some(d), true) => Some(d / lu.metres().powi(3)),
                _ => (n == 3).then(|| jout.determinant()),
            };
            Some(ClassificationOut {
                det,
                q: (0..n).map(|j| leg.joint_from_si(j, q[j])).collect(),
                q_units: (0..n).map(|j| leg.joint_unit(j)).collect(),
                singularity: Singularity::new(&leg, &c, meas.sigma_min),
            })
        }
    };

    // the map
    let grid = match args.grid {
        None => None,
        Some(n) => Some(write_grid(&leg, n, args.out.as_ref())?),
    };

    let report = SingularityReport::new(&leg, classification, grid);
    if args.json {
        // through a JSON value: every object's keys sorted, as the contract has them
        outln!("{}", serde_json::to_string_pretty(&serde_json::to_value(&report)?)?);
    } else {
        out!("{}", report.text(&leg, args.out.as_ref()));
    }
    Ok(())
}

/// The leg's lengths of the report's structure, length unit.
#[derive(Debug, Serialize)]
struct Lengths {
    r0: f64,
    l1: f64,
    l2: f64,
    l3: f64,
}

/// A named singular locus.
#[derive(Debug, Serialize)]
struct LocusOut {
    locus: &'static str,
    description: &'static str,
}

/// The classification of `--q`, output units.
#[derive(Debug, Serialize)]
struct ClassificationOut {
    /// det J in the length unit to the number of revolute joints (None when J is not square).
    det: Option<f64>,
    q: Vec<f64>,
    q_units: Vec<&'static str>,
    singularity: Singularity,
}

/// The summary of the written map.
#[derive(Debug, Serialize)]
struct GridSummary {
    /// The CSV file, if not stdout.
    file: Option<String>,
    /// The heat map pictures (PNG, SVG): present for a leg of the report's structure only.
    #[serde(skip_serializing_if = "Option::is_none")]
    picture: Option<Option<[String; 2]>>,
    points_per_joint: u64,
    rows: u64,
    columns: Vec<String>,
    note: &'static str,
}

/// The report of `hexabot singularity`: printed as JSON (`--json`) or as text.
#[derive(Debug, Serialize)]
struct SingularityReport {
    leg: String,
    source: String,
    length_unit: &'static str,
    /// "report" (the factorized det J) or "generic".
    structure: &'static str,
    det_formula: Option<&'static str>,
    lengths: Option<Lengths>,
    /// theta offsets, rad.
    offsets: Option<Vec<f64>>,
    det_factor_l2_l3: Option<f64>,
    det_factor_unit: Option<String>,
    det_unit: Option<String>,
    independent_of: Vec<&'static str>,
    loci: Vec<LocusOut>,
    classification: Option<ClassificationOut>,
    grid: Option<GridSummary>,
}

impl SingularityReport {
    fn new(leg: &LoadedLeg, classification: Option<ClassificationOut>, grid: Option<GridSummary>) -> Self {
        let lu = leg.length_unit;
        let u = lu.as_str();
        let geometry = leg.model.geometry().copied();
        let has_offsets = geometry.is_some_and(|g| g.offsets.iter().any(|&o| o != 0.0));
        SingularityReport {
            leg: leg.model.name().to_string(),
            source: leg.source.to_string(),
            length_unit: u,
            structure: if geometry.is_some() { "report" } else { "generic" },
            det_formula: geometry.map(|_| {
                if has_offsets {
                    "det J = -L2*L3*sin(a3)*(L1 + L2*cos(a2) + L3*cos(a2+a3)), a_i = q_i + theta_i"
                } else {
                    "det J = -L2*L3*sin(q3)*(L1 + L2*cos(q2) + L3*cos(q2+q3))"
                }
            }),
            lengths: geometry.map(|g| Lengths {
                r0: lu.si_to_unit(g.r0),
                l1: lu.si_to_unit(g.l1),
                l2: lu.si_to_unit(g.l2),
                l3: lu.si_to_unit(g.l3),
            }),
            offsets: geometry.map(|g| g.offsets.to_vec()),
            det_factor_l2_l3: geometry.map(|g| lu.si_to_unit(g.l2) * lu.si_to_unit(g.l3)),
            det_factor_unit: geometry.map(|_| format!("{u}^2")),
            det_unit: geometry.map(|_| format!("{u}^3")),
            independent_of: if geometry.is_some() { vec!["q1"] } else { vec![] },
            loci: match geometry {
                Some(_) => [Locus::KneeStraightOrFolded, Locus::FootOnCoxaAxis]
                    .iter()
                    .map(|l| LocusOut {
                        locus: l.as_str(),
                        description: l.describe(),
                    })
                    .collect(),
                None => vec![],
            },
            classification,
            grid,
        }
    }

    /// The report for people: det J factorized (or why not), the classification, the map.
    fn text(&self, leg: &LoadedLeg, out_path: Option<&PathBuf>) -> String {
        let model = &leg.model;
        let u = self.length_unit;
        let mut out = format!("leg '{}' ({})\n", self.leg, self.source);
        match &self.lengths {
            Some(g) => {
                let offsets = self.offsets.as_deref().unwrap_or_default();
                let has_offsets = offsets.iter().any(|&o| o != 0.0);
                let a = |i: usize| if has_offsets { format!("a{i}") } else { format!("q{i}") };
                let _ = writeln!(
                    out,
                    "det J = -L2·L3·sin {a3}·(L1 + L2 cos {a2} + L3 cos({a2}+{a3}))",
                    a2 = a(2),
                    a3 = a(3)
                );
                let _ = writeln!(
                    out,
                    "      = -({} {u})·({} {u})·sin {a3}·({} {u} + {} {u}·cos {a2} + {} {u}·cos({a2}+{a3}))",
                    g.l2,
                    g.l3,
                    g.l1,
                    g.l2,
                    g.l3,
                    a2 = a(2),
                    a3 = a(3)
                );
                let _ = writeln!(
                    out,
                    "      = -{} {u}^2 · sin {a3} · rho   [{u}^3], rho = the foot's distance from the coxa axis",
                    self.det_factor_l2_l3.unwrap_or_default(),
                    a3 = a(3)
                );
                if has_offsets {
                    let _ = writeln!(
                        out,
                        "  with a_i = q_i + theta_i, theta offsets [deg]: {:.6}, {:.6}, {:.6}",
                        offsets[0].to_degrees(),
                        offsets[1].to_degrees(),
                        offsets[2].to_degrees()
                    );
                }
                let _ = writeln!(
                    out,
                    "det J does not depend on q1 (turning the hip does not change the leg's shape)."
                );
                let _ = writeln!(out, "singular loci (det J = 0):");
                for l in &self.loci {
                    let _ = writeln!(out, "  {}: {}", l.locus, l.description);
                }
            }
            None => {
                let _ = writeln!(
                    out,
                    "this chain does not have the report's structure (revolute hip about z0, then two revolute joints with \
                     alpha = 90° and 0, then a fixed foot): there is no factorized det J and no named loci."
                );
                let _ = writeln!(
                    out,
                    "singularity is judged numerically: the rank of the 3×{} position Jacobian (singular values above {:e}·σ_max) \
                     and its smallest singular value.",
                    model.dof(),
                    hexabot::kinematics::jacobian::RANK_RTOL
                );
            }
        }
        if let Some(c) = &self.classification {
            let qs: Vec<String> =
                c.q.iter()
                    .zip(&c.q_units)
                    .map(|(v, unit)| format!("{v} {unit}"))
                    .collect();
            let _ = writeln!(out, "configuration q = ({}):", qs.join(", "));
            let revolute = (0..c.q.len())
                .filter(|&j| model.joint(j).joint != JointKind::Prismatic)
                .count();
            if let Some(d) = c.det {
                let _ = writeln!(out, "  det J = {:.6e} {u}^{revolute}", d + 0.0);
                // + 0.0: no "-0"
            }
            let sigma_unit = if revolute == c.q.len() {
                format!("{u}/rad")
            } else {
                format!("(columns in {u}/rad and 1)")
            };
            let s = &c.singularity;
            let _ = writeln!(
                out,
                "  rank {} of {}, smallest singular value {:.6e} {sigma_unit}, singular: {}",
                s.rank,
                3.min(c.q.len()),
                s.sigma_min,
                if s.singular { "yes" } else { "no" }
            );
            out.push_str(&s.loci_text(6));
        }
        if let (Some(summary), Some(path)) = (&self.grid, out_path) {
            let _ = writeln!(
                out,
                "map: {} rows of {} written to {}",
                summary.rows,
                summary.columns.join(", "),
                path.display()
            );
            let _ = writeln!(out, "     ({})", summary.note);
        }
        out
    }
}

/// Compute and write the |det J| map; returns its summary.
fn write_grid(leg: &LoadedLeg, n: u64, out: Option<&PathBuf>) -> Result<GridSummary> {
    let model = &leg.model;
    let lu = leg.length_unit;
    let u = lu.as_str();
    let scale = 1.0 / lu.metres();
    let mut w = RowWriter::default();
    let progress = |total: u64| {
        let bar = indicatif::ProgressBar::new(total);
        if !std::io::IsTerminal::is_terminal(&std::io::stderr()) {
            bar.set_draw_target(indicatif::ProgressDrawTarget::hidden());
        }
        bar
    };
    match model.geometry() {
        Some(g) => {
            let total = n.checked_mul(n).filter(|&t| t <= MAX_GRID_POINTS).ok_or_else(|| {
                crate::failure::Failure::bad_input(format!(
                    "--grid {n}: {n}×{n} points exceed the limit of {MAX_GRID_POINTS}; use at most {} per joint",
                    (MAX_GRID_POINTS as f64).sqrt() as u64
                ))
            })?;
            for j in 0..3 {
                joint_range(leg, j)?;
            }
            let mut sink = Sink::open(out)?;
            w.text(&format!("q2 [rad],q3 [rad],abs_det_J [{u}^3]\n"));
            let bar = progress(total);
            let det_scale = scale * scale * scale;
            let map = hexabot::kinematics::det_map::det_map(model, n as usize)
                .into_iter()
                .flatten();
            // kept for the picture with --out: |det J| in unit³, and the grid's axes
            let mut values = Vec::with_capacity(if out.is_some() { total as usize } else { 0 });
            let (mut q2s, mut q3s, mut q1) = (Vec::new(), Vec::new(), 0.0);
            for (i, p) in map.enumerate() {
                let d = p.abs_det * det_scale;
                w.row(&[p.q[1], p.q[2], d]);
                w.drain_to(&mut sink, false)?;
                if out.is_some() {
                    values.push(d);
                    if (i as u64) < n {
                        q3s.push(p.q[2]);
                    }
                    if (i as u64).is_multiple_of(n) {
                        q2s.push(p.q[1]);
                        q1 = p.q[0];
                    }
                }
                if (i as u64 + 1).is_multiple_of(n) {
                    bar.inc(n);
                }
            }
            bar.finish_and_clear();
            w.drain_to(&mut sink, true)?;
            sink.finish()?;
            // the picture beside the CSV: FILE.png and FILE.svg
            let picture = match out {
                Some(p) => Some(crate::figures::det_j_map(g, leg, (q2s, q3s), values, q1, p)?),
                None => None,
            };
            Ok(GridSummary {
                file: out.map(|p| p.display().to_string()),
                picture: Some(
                    picture
                        .map(|p| [p.with_extension("png"), p.with_extension("svg")].map(|f| f.display().to_string())),
                ),
                points_per_joint: n,
                rows: total,
                columns: vec!["q2 [rad]".into(), "q3 [rad]".into(), format!("abs_det_J [{u}^3]")],
                note: "det J does not depend on q1: the map covers q2 x q3",
            })
        }
        None => {
            let dof = model.dof();
            let total = u32::try_from(dof)
                .ok()
                .and_then(|d| n.checked_pow(d))
                .filter(|&t| t <= MAX_GRID_POINTS)
                .ok_or_else(|| {
                    crate::failure::Failure::bad_input(format!(
                        "--grid {n}: {n}^{dof} points over the {dof} joints of '{}' exceed the limit of {MAX_GRID_POINTS}; \
                         use at most {} per joint",
                        model.name(),
                        (MAX_GRID_POINTS as f64).powf(1.0 / dof.max(1) as f64).floor() as u64
                    ))
                })?;
            if dof == 0 {
                crate::bad_input!(
                    "--grid: leg '{}' has no joints, so there is no joint space to map",
                    model.name()
                );
            }
            for j in 0..dof {
                joint_range(leg, j)?;
            }
            let map = JointGridMap::new(model, n as usize).map_err(|e| Failure::bad_input(format!("--grid: {e}")))?;
            let revolute = map.revolute_joints();
            let all_revolute = revolute == dof;
            let (name, unit) = if dof == 3 {
                (
                    "abs_det_J",
                    if revolute == 0 {
                        "1".to_string()
                    } else {
                        format!("{u}^{revolute}")
                    },
                )
            } else {
                (
                    "manipulability",
                    if all_revolute {
                        format!("{u}^{}", dof.min(3))
                    } else {
                        "mixed".to_string()
                    },
                )
            };
            let mut cols: Vec<String> = (0..dof)
                .map(|j| format!("q{} [{}]", j + 1, leg.joint_unit(j)))
                .collect();
            cols.push(format!("{name} [{unit}]"));
            let mut sink = Sink::open(out)?;
            w.text(&(cols.join(",") + "\n"));
            let bar = progress(total);
            let mut row = vec![0.0; dof + 1];
            // the measure in output units: revolute columns scale by the length unit
            let measure_scale = scale.powi(if dof == 3 { revolute } else { dof.min(3) } as i32);
            for p in map {
                let p = p?;
                for (j, (cell, &q)) in row.iter_mut().zip(&p.q).enumerate() {
                    *cell = leg.joint_from_si(j, q);
                }
                row[dof] = if dof == 3 || all_revolute {
                    p.measure * measure_scale
                } else {
                    // mixed columns (length unit/rad and 1): no common scale
                    manipulability(&position_jacobian_out(leg, &p.jacobian))?.yoshikawa
                };
                w.row(&row);
                w.drain_to(&mut sink, false)?;
                bar.inc(1);
            }
            bar.finish_and_clear();
            w.drain_to(&mut sink, true)?;
            sink.finish()?;
            Ok(GridSummary {
                file: out.map(|p| p.display().to_string()),
                picture: None,
                points_per_joint: n,
                rows: total,
                columns: cols,
                note: if dof == 3 {
                    "no factorized form for this chain: |det J| of the position Jacobian over all joints"
                } else {
                    "J is not square: Yoshikawa's manipulability (product of the singular values) over all joints"
                },
            })
        }
    }
}
