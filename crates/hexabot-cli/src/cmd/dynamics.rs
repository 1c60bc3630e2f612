//! `hexabot dynamics`: inverse (`--qdd`) or forward (`--tau`) dynamics at one state, with
//! the mass matrix, gravity and Coriolis torques, in SI units.

use crate::args::LegArg;
use crate::leg_file::LoadedLeg;
use crate::{joints, leg_file};
use anyhow::Result;
use clap::{ArgGroup, Args};
use hexabot::JointKind;
use serde::Serialize;
use std::fmt::Write as _;

/// Inverse or forward dynamics of the leg at one state (SI: N·m, kg·m², rad/s²).
#[derive(Debug, Args)]
#[command(group(ArgGroup::new("mode").required(true).args(["qdd", "tau"])))]
pub struct DynamicsArgs {
    #[command(flatten)]
    leg: LegArg,
    /// Joint positions: rad (deg with --deg) for revolute joints, the leg file's length unit
    /// for prismatic ones.
    #[arg(long, value_name = "Q1,Q2,...", allow_hyphen_values = true)]
    q: String,
    /// Joint speeds: rad/s (deg/s with --deg), or the length unit per second.
    #[arg(long, value_name = "QD1,QD2,...", allow_hyphen_values = true)]
    qd: String,
    /// Joint accelerations for inverse dynamics: rad/s² (deg/s² with --deg), or length unit/s².
    #[arg(long, value_name = "QDD1,...", allow_hyphen_values = true)]
    qdd: Option<String>,
    /// Joint torques for forward dynamics: N·m (N for prismatic joints); never scaled by --deg.
    #[arg(long, value_name = "TAU1,...", allow_hyphen_values = true)]
    tau: Option<String>,
    /// --q, --qd and --qdd of revolute joints are in degrees (JSON output stays in SI).
    #[arg(long)]
    deg: bool,
    /// Print JSON: {"tau", "qdd", "mass_matrix", "gravity", "coriolis", ...} in SI.
    #[arg(long)]
    pub json: bool,
}

/// A rate or torque list → SI, checking the count and the numeric domain (limits apply
/// to positions only). `unit` gives a joint's unit as typed (e.g. `deg/s`, `N·m`).
fn rates_to_si(
    leg: &LoadedLeg,
    text: &str,
    flag: &str,
    scale_deg: bool,
    lengths: bool,
    unit: impl Fn(JointKind) -> String,
) -> Result<Vec<f64>> {
    let values = joints::parse_list(text, flag)?;
    joints::check_count(leg, &values, flag)?;
    let model = &leg.model;
    let mut out = Vec::with_capacity(values.len());
    for (j, &v) in values.iter().enumerate() {
        let kind = model.joint(j).joint;
        let si = match kind {
            JointKind::Prismatic if lengths => leg.length_unit.unit_to_si(v),
            JointKind::Prismatic => v,
            _ if scale_deg => v.to_radians(),
            _ => v,
        };
        joints::check_input_domain(leg, j, si, v, &unit(kind), flag)?;
        out.push(si);
    }
    Ok(out)
}

/// The unit of a rate (`/s`) or acceleration (`/s²`) of a joint as typed.
fn rate_unit<'a>(leg: &'a LoadedLeg, deg: bool, per: &'static str) -> impl Fn(JointKind) -> String + 'a {
    move |kind| match kind {
        JointKind::Prismatic => format!("{}{per}", leg.length_unit.as_str()),
        _ if deg => format!("deg{per}"),
        _ => format!("rad{per}"),
    }
}

fn dynamics_failure(leg: &LoadedLeg, e: hexabot::ModelError) -> anyhow::Error {
    crate::failure::Failure::bad_input(format!("leg '{}' ({}): {e}", leg.model.name(), leg.source)).into()
}

/// Run `hexabot dynamics`.
pub fn run(args: &DynamicsArgs) -> Result<()> {
    let leg = leg_file::load(args.leg.leg.as_deref())?;
    let typed = joints::parse_list(&args.q, "--q")?;
    let q = joints::typed_to_si(&leg, &typed, args.deg, "--q")?;
    let qd = rates_to_si(&leg, &args.qd, "--qd", args.deg, true, rate_unit(&leg, args.deg, "/s"))?;
    let model = &leg.model;
    let terms = hexabot::dynamics::terms(model, &q, &qd).map_err(|e| dynamics_failure(&leg, e))?;
    let (mode, tau, qdd) = match (&args.qdd, &args.tau) {
        (Some(text), _) => {
            let qdd = rates_to_si(&leg, text, "--qdd", args.deg, true, rate_unit(&leg, args.deg, "/s²"))?;
            let tau =
                hexabot::dynamics::inverse_dynamics(model, &q, &qd, &qdd).map_err(|e| dynamics_failure(&leg, e))?;
            ("inverse", tau.as_slice().to_vec(), qdd)
        }
        (None, Some(text)) => {
            let effort = |kind| match kind {
                JointKind::Prismatic => "N".to_string(),
                _ => "N·m".to_string(),
            };
            let tau = rates_to_si(&leg, text, "--tau", false, false, effort)?;
            let qdd =
                hexabot::dynamics::forward_dynamics(model, &q, &qd, &tau).map_err(|e| dynamics_failure(&leg, e))?;
            ("forward", tau, qdd.as_slice().to_vec())
        }
        (None, None) => crate::bad_input!("give --qdd (inverse dynamics) or --tau (forward dynamics)"),
    };
    let report = DynamicsReport::new(&leg, mode, &q, &qd, &qdd, &tau, &terms);
    if args.json {
        outln!("{}", serde_json::to_string_pretty(&report)?);
    } else {
        out!("{}", report.text(&leg));
    }
    Ok(())
}

/// The units of [`DynamicsReport`]'s fields (SI; the prismatic joint's in parentheses).
#[derive(Debug, Serialize)]
struct DynamicsUnits {
    q: &'static str,
    qd: &'static str,
    qdd: &'static str,
    tau: &'static str,
    mass_matrix: &'static str,
    gravity: &'static str,
    coriolis: &'static str,
    friction: &'static str,
    energy: &'static str,
}

const UNITS: DynamicsUnits = DynamicsUnits {
    q: "rad (m for prismatic joints)",
    qd: "rad/s (m/s)",
    qdd: "rad/s^2 (m/s^2)",
    tau: "N·m (N)",
    mass_matrix: "kg·m^2 (kg·m, kg with prismatic joints)",
    gravity: "N·m (N)",
    coriolis: "N·m (N)",
    friction: "N·m (N), acting on the joints",
    energy: "J",
};

/// The report of `hexabot dynamics`, SI: printed as JSON (`--json`) or as text.
#[derive(Debug, Serialize)]
struct DynamicsReport {
    /// `inverse` or `forward`.
    mode: &'static str,
    q: Vec<f64>,
    qd: Vec<f64>,
    qdd: Vec<f64>,
    tau: Vec<f64>,
    mass_matrix: Vec<Vec<f64>>,
    gravity: Vec<f64>,
    coriolis: Vec<f64>,
    friction: Vec<f64>,
    kinetic_energy: f64,
    potential_energy: f64,
    joints: Vec<String>,
    units: DynamicsUnits,
    equation: &'static str,
    length_unit: &'static str,
}

impl DynamicsReport {
    fn new(
        leg: &LoadedLeg,
        mode: &'static str,
        q: &[f64],
        qd: &[f64],
        qdd: &[f64],
        tau: &[f64],
        terms: &hexabot::dynamics::Terms,
    ) -> Self {
        let model = &leg.model;
        let n = model.dof();
        // −0.0 (e.g. friction −b·0) prints as 0
        let clean = |v: &[f64]| v.iter().map(|x| x + 0.0).collect::<Vec<f64>>();
        DynamicsReport {
            mode,
            q: q.to_vec(),
            qd: qd.to_vec(),
            qdd: clean(qdd),
            tau: clean(tau),
            mass_matrix: (0..n)
                .map(|i| (0..n).map(|j| terms.mass_matrix[(i, j)]).collect())
                .collect(),
            gravity: clean(terms.gravity.as_slice()),
            coriolis: clean(terms.coriolis.as_slice()),
            friction: clean(terms.friction.as_slice()),
            kinetic_energy: terms.kinetic_energy,
            potential_energy: terms.potential_energy,
            joints: (0..n).map(|j| model.joint(j).name.clone()).collect(),
            units: UNITS,
            equation: "mass_matrix·qdd + coriolis + gravity = tau + friction",
            length_unit: "m",
        }
    }

    /// The report for people.
    fn text(&self, leg: &LoadedLeg) -> String {
        let mut out = format!(
            "leg '{}' ({}), {} dynamics, SI units\n",
            leg.model.name(),
            leg.source,
            self.mode
        );
        out.push_str("  M q̈ + C q̇ + g = τ + τ_friction\n");
        let _ = writeln!(
            out,
            "  {:<12} {:>12} {:>12} {:>14} {:>12} {:>12}",
            "joint", "tau [N·m]", "qdd [rad/s²]", "gravity [N·m]", "C·q̇ [N·m]", "fric [N·m]"
        );
        for (j, name) in self.joints.iter().enumerate() {
            let _ = writeln!(
                out,
                "  {:<12} {:>12.6} {:>12.4} {:>14.6} {:>12.6} {:>12.6}",
                name, self.tau[j], self.qdd[j], self.gravity[j], self.coriolis[j], self.friction[j]
            );
        }
        out.push_str("mass matrix [kg·m²]:\n");
        for row in &self.mass_matrix {
            let cells: Vec<String> = row.iter().map(|v| format!("{v:>14.6e}")).collect();
            let _ = writeln!(out, "  [{}]", cells.join(" "));
        }
        let _ = writeln!(
            out,
            "kinetic energy {:.6e} J, potential energy {:.6e} J",
            self.kinetic_energy, self.potential_energy
        );
        out
    }
}
