//! A loaded scenario run as `hexabot simulate` runs it, for every front end: the
//! kinematic run (`hexabot::control::experiment::simulate_with`), then, with a
//! `[dynamics]` table, the multibody leg tracking it (`servo_tracking::track`, which needs
//! every step), the rows handed out decimated as the scenario says.
//!
//! The work is bounded before it is done: at most [`MAX_ROWS`] rows, and with
//! `[dynamics]` at most [`MAX_DYNAMICS_STEPS`] steps (each is held).

use crate::scenario_file::LoadedScenario;
use crate::FormatError;
use hexabot::control::experiment::{simulate_with, Sample, Summary};
use hexabot::control::servo_tracking::{track, ServoTracking, TrackingError, TrackingSettings};
use hexabot::dynamics::SimSample;
use hexabot::ik::reference::{IkReferenceError, PathProblem};

/// Most rows one run records (each is held by the front end, about 300 bytes with its
/// figure data).
pub const MAX_ROWS: u64 = 1_000_000;
/// Most steps of a run with `[dynamics]` (every step is held for the multibody run).
pub const MAX_DYNAMICS_STEPS: u64 = 1_000_000;

/// A finished multibody run.
pub struct DynamicsRun {
    /// Settings used.
    pub setup: TrackingSettings,
    /// The samples (one per kinematic step), the totals and the IK reference's report.
    pub tracking: ServoTracking,
}

/// A finished run: the kinematic summary (its `recorded` the rows handed out) and the
/// multibody run, with `[dynamics]`.
pub struct Run {
    /// The kinematic run's summary.
    pub summary: Summary,
    /// The multibody run.
    pub dynamics: Option<DynamicsRun>,
}

/// Why a loaded scenario does not run to its end.
#[derive(Debug, thiserror::Error)]
pub enum RunError {
    /// Refused before or while running (too many rows or steps, a state leaving the
    /// numeric domain, a leg without inertias): bad input naming the scenario.
    #[error(transparent)]
    Refused(#[from] FormatError),
    /// The IK reference of `[dynamics]` cannot follow the commanded foot path.
    #[error("{message}")]
    Reference {
        /// The command's stable kind: `unreachable`, `near_singular` or `outside_limits`.
        kind: &'static str,
        /// The message.
        message: String,
        /// When, s.
        t: f64,
        /// The foot target then, in the scenario's length unit.
        target: [f64; 3],
        /// The scenario's length unit.
        length_unit: &'static str,
        /// Why, SI units.
        reason: String,
    },
}

/// Run `sc`, handing each recorded row to `on_row` (the kinematic sample and, with
/// `[dynamics]`, the simulated one) and the progress (steps done, steps) to `progress`.
pub fn run(
    sc: &LoadedScenario,
    mut on_row: impl FnMut(&Sample, Option<&SimSample<3>>),
    progress: impl FnMut(u64, u64),
) -> Result<Run, RunError> {
    let g = *sc
        .leg
        .model
        .geometry()
        .expect("the scenario reader checks the report's structure");
    let s = &sc.scenario;
    let n = s.steps();
    let source = sc.source.as_str();
    let rows = n / s.decimation as u64 + 1;
    if rows > MAX_ROWS {
        let message = format!(
            "{source}: {n} steps recorded every {} step(s) are {rows} rows of samples.csv, more than the limit of {MAX_ROWS}: raise `decimation` (or --decimation), or lengthen dt / shorten duration",
            s.decimation
        );
        return Err(FormatError::bad(source, "decimation", s.decimation, message).into());
    }
    if sc.dynamics.is_some() && n > MAX_DYNAMICS_STEPS {
        let message = format!(
            "{source}: a [dynamics] run tracks every step and holds it: {n} steps is more than the limit of {MAX_DYNAMICS_STEPS}: lengthen dt or shorten duration"
        );
        return Err(FormatError::bad(source, "dt", s.dt, message).into());
    }
    let refused = |e: hexabot::control::experiment::ScenarioError| {
        RunError::Refused(FormatError::bad(source, "", "", format!("{source}: {e} (SI units)")))
    };
    let Some(setup) = &sc.dynamics else {
        let summary = simulate_with(&g, s, |smp| on_row(smp, None), progress).map_err(refused)?;
        return Ok(Run {
            summary,
            dynamics: None,
        });
    };
    // the multibody run needs the reference at every step; rows are decimated here
    let mut every_step = *s;
    every_step.decimation = 1;
    let mut reference = Vec::with_capacity(n as usize + 1); // n ≤ MAX_DYNAMICS_STEPS
    let mut summary = simulate_with(&g, &every_step, |smp| reference.push(*smp), progress).map_err(refused)?;
    let tracking = track(&sc.leg.model, s, &reference, setup).map_err(|e| match &e {
        TrackingError::Reference(e) => ik_refusal(e, sc),
        _ => RunError::Refused(FormatError::bad(
            source,
            "dynamics",
            "",
            format!(
                "{source}: dynamics with leg '{}' ({}): {e}",
                sc.leg.model.name(),
                sc.leg.source
            ),
        )),
    })?;
    let last = reference.len() - 1;
    let mut recorded = 0;
    for (i, smp) in reference.iter().enumerate() {
        if i % s.decimation == 0 || i == last {
            on_row(smp, Some(&tracking.samples[i]));
            recorded += 1;
        }
    }
    summary.recorded = recorded;
    Ok(Run {
        summary,
        dynamics: Some(DynamicsRun {
            setup: *setup,
            tracking,
        }),
    })
}

/// The refusal of an IK reference, in the scenario's length unit.
fn ik_refusal(e: &IkReferenceError, sc: &LoadedScenario) -> RunError {
    let (source, lu) = (sc.source.as_str(), sc.length_unit);
    let k = 1.0 / lu.metres();
    let u = lu.as_str();
    match e {
        IkReferenceError::AtTime { t, target, reason } => {
            let kind = match reason {
                PathProblem::Ik(_) => "unreachable",
                PathProblem::NearSingular { .. } | PathProblem::CrossedLocus { .. } => "near_singular",
                PathProblem::OutsideLimits { .. } => "outside_limits",
            };
            RunError::Reference {
                kind,
                message: format!(
                    "{source}: dynamics.reference = \"ik\": the commanded foot path cannot be followed by IK at \
                     t = {t} s, foot target ({:.6}, {:.6}, {:.6}) {u}: {reason} (SI units in the reason)",
                    target.x * k,
                    target.y * k,
                    target.z * k
                ),
                t: *t,
                target: [target.x * k, target.y * k, target.z * k],
                length_unit: u,
                reason: reason.to_string(),
            }
        }
        other => RunError::Refused(FormatError::bad(
            source,
            "dynamics.reference",
            "ik",
            format!("{source}: dynamics.reference = \"ik\": {other}"),
        )),
    }
}
