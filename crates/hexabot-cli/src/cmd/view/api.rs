//! The view's JSON: the model (`/api/model`), one configuration (`/api/fk`) and a whole
//! replay (`/api/replay`, also inlined by `--export`), all computed by the library.
//!
//! Lengths are in the leg file's unit (`length_unit`), angles in rad, time in s. A
//! configuration carries every frame's pose (origin and rotation rows in frame 0), the
//! foot, det J, the singularity object of `hexabot jacobian --json` and `nearness` in
//! [0, 1]: 1 − (distance to the nearest named locus ÷ its "near" tolerance), clamped,
//! which the page maps to the leg's colour.

use super::replay::{Dynamics, Replay};
use crate::leg_file::LoadedLeg;
use crate::report::singularity::{position_jacobian_out, Singularity};
use crate::report::view_model::{pose12, THREE_VERSION};
use anyhow::Result;
use hexabot::kinematics::jacobian::{manipulability, position_jacobian};
use hexabot::kinematics::singularity::{classify, Classification, Locus, Tolerance};
use hexabot::JointKind;
use nalgebra::DMatrix;
use serde_json::{json, Value};

/// Decimals kept for replay poses (lengths in the output unit, rotation entries): 1e-9 mm
/// or 1e-9 of a rotation entry is far below anything drawn, and cuts the JSON by a third
/// (`/api/fk` sends full precision).
const REPLAY_DECIMALS: i32 = 9;

/// `v` rounded to `REPLAY_DECIMALS` decimals, as the nearest f64 to that decimal (so JSON
/// prints it short); values too large to scale are left as they are.
fn round_decimals(v: f64) -> f64 {
    let scale = 10f64.powi(REPLAY_DECIMALS);
    if (v * scale).abs() < 1e15 {
        (v * scale).round() / scale
    } else {
        v
    }
}

/// Slider range of joint `j` in output units: its limits, else ±π for a revolute joint
/// and ± the sum of the link offsets for a prismatic one.
fn slider_range(leg: &LoadedLeg, j: usize) -> ([f64; 2], bool) {
    let from_limits = leg.model.joint(j).limits.is_some();
    match leg.model.joint_range(j) {
        Some(l) => (
            [leg.joint_from_si(j, l.lower), leg.joint_from_si(j, l.upper)],
            from_limits,
        ),
        None => {
            let reach: f64 = leg.model.frames().iter().map(|f| f.d.abs() + f.r.abs()).sum();
            let r = leg.length_unit.si_to_unit(reach);
            ([-r, r], false)
        }
    }
}

/// A start configuration inside the slider ranges
/// ([`hexabot::LegModel::standing_configuration`]).
pub fn default_q(leg: &LoadedLeg) -> Vec<f64> {
    leg.model.standing_configuration()
}

/// `/api/model`: the leg, its joints and slider ranges, the tolerances, whether a replay
/// is loaded, and a length scale for the camera.
pub fn model_json(leg: &LoadedLeg, q0: &[f64], has_replay: bool) -> Value {
    let m = &leg.model;
    let lu = leg.length_unit;
    let tol = Tolerance::default();
    let joints: Vec<_> = (0..m.dof())
        .map(|j| {
            let (range, from_file) = slider_range(leg, j);
            json!({"name": m.joint(j).name, "kind": m.joint(j).joint.as_str(), "range": range,
                   "range_from_limits": from_file, "unit": leg.joint_unit(j), "q0": leg.joint_from_si(j, q0[j])})
        })
        .collect();
    let reach: f64 = m.frames().iter().map(|f| f.d.abs() + f.r.abs()).sum();
    json!({
        "name": m.name(),
        "source": leg.source,
        "length_unit": lu.as_str(),
        "det_unit": det_unit(leg),
        "frames": m.frames().iter().map(|f| json!({"name": f.name, "joint": f.joint.as_str()})).collect::<Vec<_>>(),
        "joints": joints,
        "reach": lu.si_to_unit(reach),
        "tolerance": {"knee_angle": tol.knee_angle, "knee_angle_unit": "rad",
                      "coxa_distance": lu.si_to_unit(tol.coxa_distance), "coxa_distance_unit": lu.as_str()},
        "replay": has_replay,
        "three_version": THREE_VERSION,
    })
}

/// Unit of det J: length_unit³ for an all-revolute leg, else `mixed` (as `hexabot jacobian`).
fn det_unit(leg: &LoadedLeg) -> String {
    let all_revolute = (0..leg.model.dof()).all(|j| leg.model.joint(j).joint == JointKind::Revolute);
    if all_revolute {
        format!("{}^3", leg.length_unit.as_str())
    } else {
        "mixed".into()
    }
}

/// Everything the page shows about one configuration `q` (SI).
pub struct StateData {
    /// Frame poses in frame 0: origin (output unit) then rotation rows, 12 numbers each.
    pub poses: Vec<[f64; 12]>,
    /// det J in output units (length_unit³), when defined.
    pub det: Option<f64>,
    /// The library's classification.
    pub class: Classification,
    /// Smallest singular value of the output-unit position Jacobian.
    pub sigma_min: f64,
    /// 0 far from the named loci, 1 on one (see the module comment).
    pub nearness: f64,
}

/// Compute [`StateData`] with the library. `q` must have been checked (count, finite).
pub fn state(leg: &LoadedLeg, q: &[f64]) -> Result<StateData> {
    let lu = leg.length_unit;
    let scale = 1.0 / lu.metres();
    let poses = hexabot::kinematics::fk::frame_poses(&leg.model, q)?
        .iter()
        .map(|t| pose12(t, scale))
        .collect();
    let tol = Tolerance::default();
    let class = classify(&leg.model, q, &tol)?;
    let n = q.len();
    let jpos_si = position_jacobian(&leg.model, q)?;
    let jpos = position_jacobian_out(leg, &DMatrix::from_column_slice(3, n, jpos_si.as_slice()));
    let sigma_min = manipulability(&jpos)?.sigma_min;
    let all_revolute = (0..n).all(|j| leg.model.joint(j).joint == JointKind::Revolute);
    // As `hexabot jacobian`: the factorized det (exact zero on a locus) when available.
    let det = match (class.det, all_revolute) {
        (Some(d_si), true) => Some(d_si / lu.metres().powi(3)),
        _ => (n == 3).then(|| jpos.determinant()),
    };
    let closest = class
        .loci
        .iter()
        .map(|l| match l.locus {
            Locus::KneeStraightOrFolded => l.distance / tol.knee_angle,
            Locus::FootOnCoxaAxis => l.distance / tol.coxa_distance,
        })
        .fold(f64::INFINITY, f64::min);
    let nearness = if class.singular {
        1.0
    } else if closest.is_finite() {
        (1.0 - closest).clamp(0.0, 1.0)
    } else {
        0.0
    };
    Ok(StateData {
        poses,
        det,
        class,
        sigma_min,
        nearness,
    })
}

/// `/api/fk?q=…`: one configuration, full precision. `foot` and `frames[].origin` are
/// the same numbers as `hexabot fk --json` prints.
pub fn fk_json(leg: &LoadedLeg, q: &[f64]) -> Result<Value> {
    let s = state(leg, q)?;
    let frames: Vec<_> = leg
        .model
        .frames()
        .iter()
        .zip(&s.poses)
        .map(|(f, p)| json!({"name": f.name, "origin": [p[0], p[1], p[2]], "rotation": [[p[3], p[4], p[5]], [p[6], p[7], p[8]], [p[9], p[10], p[11]]]}))
        .collect();
    // The foot exactly as `hexabot fk` computes it (the closed form when the leg has one).
    let foot = hexabot::kinematics::fk::foot_transform(&leg.model, q)?
        .translation
        .vector
        * (1.0 / leg.length_unit.metres());
    let foot = [foot.x, foot.y, foot.z];
    let lu = leg.length_unit.as_str();
    Ok(json!({
        "q": (0..q.len()).map(|j| leg.joint_from_si(j, q[j])).collect::<Vec<_>>(),
        "q_units": (0..q.len()).map(|j| leg.joint_unit(j)).collect::<Vec<_>>(),
        "foot": foot,
        "frames": frames,
        "det": s.det,
        "det_unit": det_unit(leg),
        "singularity": Singularity::new(leg, &s.class, s.sigma_min),
        "nearness": s.nearness,
        "length_unit": lu,
    }))
}

/// Per-sample data of one joint trajectory, as the page draws it.
struct Track {
    /// Frame poses, 12 numbers per frame, flattened, rounded to `REPLAY_DECIMALS`.
    poses: Vec<Vec<f64>>,
    /// det J in output units, when defined.
    det: Vec<Option<f64>>,
    /// Nearness to a singular locus, 4 decimals.
    nearness: Vec<f64>,
    /// Loci approached, comma-separated.
    loci: Vec<String>,
}

/// [`state`] of every sample of `qs` (SI).
fn track(leg: &LoadedLeg, qs: &[Vec<f64>]) -> Result<Track> {
    let n = qs.len();
    let mut tr = Track {
        poses: Vec::with_capacity(n),
        det: Vec::with_capacity(n),
        nearness: Vec::with_capacity(n),
        loci: Vec::with_capacity(n),
    };
    for q in qs {
        let s = state(leg, q)?;
        tr.poses.push(
            s.poses
                .iter()
                .flat_map(|p| p.iter().map(|&v| round_decimals(v)))
                .collect(),
        );
        tr.det.push(s.det);
        tr.nearness.push((s.nearness * 1e4).round() / 1e4);
        tr.loci.push(
            s.class
                .approached()
                .map(|l| l.locus.as_str())
                .collect::<Vec<_>>()
                .join(","),
        );
    }
    Ok(tr)
}

/// Joint values per sample in output units (rad; prismatic: the length unit).
fn joints_out(leg: &LoadedLeg, qs: &[Vec<f64>]) -> Vec<Vec<f64>> {
    qs.iter()
        .map(|q| (0..q.len()).map(|j| leg.joint_from_si(j, q[j])).collect())
        .collect()
}

/// The `dynamics` object of `/api/replay` for a multibody run: the simulated leg
/// (`q_dyn`, its poses, det J, nearness, loci, as for `q`), the torques and the foot
/// tracking error (in the length unit).
fn dynamics_json(leg: &LoadedLeg, d: &Dynamics) -> Result<Value> {
    let tr = track(leg, &d.q)?;
    let lu = leg.length_unit;
    let tau_units: Vec<&str> = (0..leg.model.dof())
        .map(|j| match leg.model.joint(j).joint {
            JointKind::Prismatic => "N",
            _ => "N·m",
        })
        .collect();
    Ok(json!({
        "q": joints_out(leg, &d.q),
        "poses": tr.poses,
        "det": tr.det,
        "nearness": tr.nearness,
        "loci": tr.loci,
        "tau": d.tau,
        "tau_units": tau_units,
        "foot_error": d.foot_error.as_ref().map(|v| v.iter().map(|&e| lu.si_to_unit(e)).collect::<Vec<_>>()),
        "foot_error_unit": lu.as_str(),
    }))
}

/// `/api/replay`: every sample's frame poses (12 numbers per frame, flattened), det J,
/// nearness and loci approached, the plotted series and the summary; for a multibody run
/// also `dynamics` (see [`dynamics_json`]; else null).
pub fn replay_json(leg: &LoadedLeg, replay: &Replay) -> Result<Value> {
    let Track {
        poses,
        det,
        nearness,
        loci,
    } = track(leg, &replay.q)?;
    let dynamics = match &replay.dynamics {
        Some(d) => dynamics_json(leg, d)?,
        None => Value::Null,
    };
    let lu = leg.length_unit.as_str();
    let (series_name, series_unit, series, series_from) = match &replay.series {
        Some(s) => (
            s.name.clone(),
            s.unit.clone(),
            s.values.iter().map(|&v| Some(v)).collect(),
            "samples.csv",
        ),
        None => (
            "det_j".to_string(),
            det_unit(leg),
            det.clone(),
            "computed by hexabot from q",
        ),
    };
    let q_out = joints_out(leg, &replay.q);
    Ok(json!({
        "source": replay.source,
        "samples_in_file": replay.samples_in_file,
        "t": replay.t,
        "t_unit": "s",
        "q": q_out,
        "frames_per_sample": leg.model.frames().len(),
        "poses": poses,
        "det": det,
        "det_unit": det_unit(leg),
        "nearness": nearness,
        "loci": loci,
        "series": {"name": series_name, "unit": series_unit, "values": series, "from": series_from},
        "summary": replay.summary,
        "length_unit": lu,
        "dynamics": dynamics,
    }))
}
