//! The robot view's data: the robot's model (`/api/model`), one state by FK
//! (`/api/robot/fk`), a body pose by the library's body-pose IK (`/api/robot/pose`), and
//! the replay of a `hexabot walk` output directory (`/api/replay`, also inlined by
//! `--export`). Everything is computed by the library; the page only draws.
//!
//! Lengths are in the robot file's unit (`length_unit`), angles in rad, time in s. A pose
//! is 12 numbers: the origin, then the rotation's rows, in the world frame (z up, ground at
//! z = 0). A leg's frames are `world_from_body · body_from_leg_base · (DH frame i in the
//! leg's frame 0)`, from `fk::frame_poses`; its foot is `robot::feet_in_world` (the closed
//! form through the mount). The live stability margin takes as support the feet within
//! [`GROUND_TOL`] of the ground; a replay plots the CSV's `margin` column (or, without one,
//! the margin computed from its contact flags).
//!
//! The replay reads `DIR/samples.csv` by header name (`docs/conventions.md`, "Replay
//! files", robot part): `t [s]`; the 18 joints `<leg>_q<j>` (rad or deg; or `q1 … q18` in
//! `LegId` order); optional `body_x/y/z` (mm or m), `body_roll/pitch/yaw` (rad or deg),
//! `<leg>_contact` (1 stance, 0 swing) and `margin` (plotted).

use crate::failure::Failure;
pub use crate::formats::walk_samples::{load_replay, RobotReplay};
use crate::report::body_pose::{pose_error_message, PoseErrorLeg};
use crate::report::view_model::{pose12, THREE_VERSION};
use crate::robot_file::LoadedRobot;
use anyhow::Result;
use hexabot::hexapod::body_pose::{solve_body_pose, BodyPose};
use hexabot::hexapod::robot::{feet_in_world, leg_frames_in_world};
use hexabot::hexapod::stability::{static_margin, StaticStability};
use hexabot::{HexapodState, LegId, PerLeg};
use nalgebra::{IsometryMatrix3, Vector3};
use serde_json::{json, Value};

/// A foot this close to the ground (|z| in the world, m) counts as support in the live
/// view's margin: 1 mm, far above FK rounding and below any visible lift.
pub const GROUND_TOL: f64 = 1e-3;

/// Most samples the page receives for a robot replay (a sample is ~300 numbers, 25× a
/// leg's): 4000 is 40 s at walk's 100 Hz, ~13 MB of JSON.
pub const MAX_ROBOT_VIEW_SAMPLES: usize = 4_000;

/// Decimals kept for replay poses: 1e-6 of a length unit or of a rotation entry is far
/// below anything drawn and keeps the JSON small (`/api/robot/*` send full precision).
const REPLAY_DECIMALS: i32 = 6;

fn round6(v: f64) -> f64 {
    let s = 10f64.powi(REPLAY_DECIMALS);
    if (v * s).abs() < 1e15 {
        (v * s).round() / s
    } else {
        v
    }
}

/// Slider range of joint `j` of a leg, rad ([`hexabot::LegModel::joint_range`]), and
/// whether it comes from the limits.
fn joint_range(robot: &LoadedRobot, id: LegId, j: usize) -> ([f64; 2], bool) {
    let model = &robot.model.leg(id).model;
    let r = model.joint_range(j).unwrap_or(hexabot::model::FULL_TURN); // a robot's joints are revolute
    ([r.lower, r.upper], model.joint(j).limits.is_some())
}

/// `/api/model` of the robot view: body outline, legs (mounts, frames, joints and their
/// slider ranges, standing angles), limits, a length scale for the camera, and whether
/// a replay is loaded.
pub fn model_json(robot: &LoadedRobot, has_replay: bool) -> Value {
    let m = &robot.model;
    let lu = robot.length_unit;
    let s = |v: f64| lu.si_to_unit(v);
    let standing = m.standing_state();
    let legs: Vec<_> = LegId::ALL
        .iter()
        .map(|&id| {
            let leg = m.leg(id);
            let joints: Vec<_> = (0..3)
                .map(|j| {
                    let (range, from_limits) = joint_range(robot, id, j);
                    json!({"name": leg.model.joint(j).name, "range": range, "range_from_limits": from_limits,
                           "unit": "rad", "q0": standing.q[id][j]})
                })
                .collect();
            json!({
                "id": id.short(), "describe": id.describe(), "name": leg.name,
                "body_from_leg_base": pose12(&leg.body_from_leg_base, 1.0 / lu.metres()),
                "frames": leg.model.frames().iter().map(|f| json!({"name": f.name, "joint": f.joint.as_str()})).collect::<Vec<_>>(),
                "joints": joints,
            })
        })
        .collect();
    let g = &m.leg(LegId::LeftFront).geometry;
    let outline = &m.body().outline_in_body;
    let body_size = outline.iter().map(|p| p.norm()).fold(0.0, f64::max);
    let reach = body_size + g.l1 + g.l2 + g.l3;
    json!({
        "kind": "robot",
        "name": m.name(),
        "source": robot.source,
        "length_unit": lu.as_str(),
        "angle_unit": "rad",
        "body": {
            "outline": outline.iter().map(|p| [s(p.x), s(p.y)]).collect::<Vec<_>>(),
            "com": [s(m.body().com_in_body.x), s(m.body().com_in_body.y), s(m.body().com_in_body.z)],
            "height": s(m.body_height()),
        },
        "legs": legs,
        "ground_tol": s(GROUND_TOL),
        "reach": s(reach),
        "replay": has_replay,
        "three_version": THREE_VERSION,
    })
}

/// [`state_json`] of `state` with the body resting on the ground (`hexapod::settle`) at
/// `translate`'s x, y and `rpy`'s yaw, and `"settle": {"resting", "message"}`; when the
/// robot tips, the body where `state` has it and the reason.
pub fn settled_json(robot: &LoadedRobot, mut state: HexapodState, translate: [f64; 3], rpy: [f64; 3]) -> Result<Value> {
    let lu = robot.length_unit;
    let place = hexabot::hexapod::body_trajectory::PlanarPose {
        x: lu.unit_to_si(translate[0]),
        y: lu.unit_to_si(translate[1]),
        yaw: rpy[2],
    };
    let settled = hexabot::hexapod::settle::settle(&robot.model, &state.q, &place);
    if let Ok(rest) = &settled {
        state.world_from_body = rest.world_from_body;
    }
    let mut v = state_json(robot, &state)?;
    v["settle"] = match settled {
        Ok(_) => serde_json::json!({"resting": true, "message": "resting on the ground"}),
        Err(e) => serde_json::json!({"resting": false, "message": e.to_string()}),
    };
    Ok(v)
}

/// Body pose from `translate` (output unit, from standing) and roll, pitch, yaw (rad).
pub fn body_pose(robot: &LoadedRobot, translate: [f64; 3], rpy: [f64; 3]) -> BodyPose {
    BodyPose {
        translation: Vector3::from(translate.map(|v| robot.length_unit.unit_to_si(v))),
        roll: rpy[0],
        pitch: rpy[1],
        yaw: rpy[2],
    }
}

/// 18 joint values (rad, `LegId` order, q1..q3 per leg) as a state with the body at
/// `world_from_body`, checked against the legs' limits
/// ([`HexapodState::from_joints`]).
pub fn check_q(robot: &LoadedRobot, q: &[f64], world_from_body: IsometryMatrix3<f64>) -> Result<HexapodState> {
    let Ok(q) = <&[f64; 18]>::try_from(q) else {
        crate::bad_input!(
            "q: expected 18 joint values (rad; q1 q2 q3 of lf lm lr rf rm rr), got {}",
            q.len()
        );
    };
    HexapodState::from_joints(&robot.model, world_from_body, q)
        .map_err(|e| Failure::bad_input(format!("q: {e} ({})", robot.source)).into())
}

/// Poses of every leg's base (DH frame 0) and then its DH frames 1..N in the world, 12
/// numbers each in the length unit (see the module comment).
fn leg_frames(robot: &LoadedRobot, state: &HexapodState) -> Result<PerLeg<Vec<[f64; 12]>>> {
    let scale = 1.0 / robot.length_unit.metres();
    let frames = leg_frames_in_world(&robot.model, state)?;
    Ok(frames.map(|_, poses| poses.iter().map(|t| pose12(t, scale)).collect()))
}

/// One state, full precision: the body's pose, every leg's q, base and frames (`frames[0]`
/// is the base), foot, which feet
/// are on the ground (|z| ≤ [`GROUND_TOL`]), the support polygon and the margin.
pub fn state_json(robot: &LoadedRobot, state: &HexapodState) -> Result<Value> {
    let lu = robot.length_unit;
    let s = |v: f64| lu.si_to_unit(v);
    let frames = leg_frames(robot, state)?;
    let feet = feet_in_world(&robot.model, state);
    let on_ground = feet.map(|_, f| f.z.abs() <= GROUND_TOL);
    let StaticStability {
        support: hull,
        com_xy: com,
        margin,
    } = static_margin(&robot.model, state, &on_ground);
    let (roll, pitch, yaw) = state.world_from_body.rotation.euler_angles();
    let legs: Vec<_> = LegId::ALL
        .iter()
        .map(|&id| {
            let f = feet[id];
            json!({"id": id.short(), "q": state.q[id].as_slice(), "frames": frames[id],
                   "foot": [s(f.x), s(f.y), s(f.z)], "on_ground": on_ground[id]})
        })
        .collect();
    Ok(json!({
        "body": pose12(&state.world_from_body, 1.0 / lu.metres()),
        "body_rpy": [roll, pitch, yaw],
        "legs": legs,
        "margin": margin.map(s),
        "margin_unit": lu.as_str(),
        "margin_support": "feet within ground_tol of the ground",
        "support": hull.vertices().iter().map(|p| [s(p.x), s(p.y)]).collect::<Vec<_>>(),
        "com": [s(com.x), s(com.y)],
        "length_unit": lu.as_str(),
        "angle_unit": "rad",
    }))
}

/// `/api/robot/pose`: the body pose solved with the feet planted, or a `Failure` of kind
/// `unreachable` whose `details.legs` names each leg that cannot, and why.
pub fn pose_json(robot: &LoadedRobot, translate: [f64; 3], rpy: [f64; 3]) -> Result<Value> {
    let pose = body_pose(robot, translate, rpy);
    let state = solve_body_pose(&robot.model, &pose).map_err(|e| {
        Failure::new(
            "unreachable",
            format!(
                "body pose translate ({}, {}, {}) {} rpy ({}, {}, {}) rad: {}",
                translate[0],
                translate[1],
                translate[2],
                robot.length_unit.as_str(),
                rpy[0],
                rpy[1],
                rpy[2],
                pose_error_message(robot, &e)
            ),
        )
        .with_details(json!({ "legs": PoseErrorLeg::all(robot, &e) }))
    })?;
    state_json(robot, &state)
}

/// The body's pose in the world for a body pose relative to standing.
pub fn world_from_body(robot: &LoadedRobot, translate: [f64; 3], rpy: [f64; 3]) -> IsometryMatrix3<f64> {
    body_pose(robot, translate, rpy).world_from_body(robot.model.body_height())
}

impl RobotReplay {
    /// At most `max` samples: every k-th (k = ⌈n / (max − 1)⌉) and always the last.
    pub fn thinned(mut self, max: usize) -> RobotReplay {
        let (n, max) = (self.t.len(), max.max(2));
        if n <= max {
            return self;
        }
        let k = n.div_ceil(max - 1);
        let mut idx: Vec<usize> = (0..n).step_by(k).collect();
        if idx.last() != Some(&(n - 1)) {
            idx.push(n - 1);
        }
        self.t = idx.iter().map(|&i| self.t[i]).collect();
        self.states = idx.iter().map(|&i| self.states[i]).collect();
        self.contact = self.contact.map(|c| idx.iter().map(|&i| c[i]).collect());
        self.margin = self.margin.map(|(n, u, v)| (n, u, idx.iter().map(|&i| v[i]).collect()));
        self
    }
}

/// `/api/replay` of the robot view: per sample the body's pose (12 numbers), every leg's
/// base and frames (legs × (1 + frames) × 12, flattened), the feet (18 numbers), the joint angles (18),
/// the contact flags (`"110011"`, `LegId` order; from the file, else feet on the ground)
/// and the plotted margin.
pub fn replay_json(robot: &LoadedRobot, replay: &RobotReplay) -> Result<Value> {
    let lu = robot.length_unit;
    let scale = 1.0 / lu.metres();
    let n = replay.t.len();
    let (mut body, mut poses, mut feet, mut q, mut contact, mut computed) = (
        Vec::with_capacity(n),
        Vec::with_capacity(n),
        Vec::with_capacity(n),
        Vec::with_capacity(n),
        Vec::with_capacity(n),
        Vec::with_capacity(n),
    );
    for (k, st) in replay.states.iter().enumerate() {
        body.push(pose12(&st.world_from_body, scale).map(round6));
        let frames = leg_frames(robot, st)?;
        poses.push(
            frames
                .0
                .iter()
                .flat_map(|fs| fs.iter().flat_map(|p| p.iter().map(|&v| round6(v))))
                .collect::<Vec<f64>>(),
        );
        let f = feet_in_world(&robot.model, st);
        feet.push(
            f.0.iter()
                .flat_map(|v| v.iter().map(|&x| x * scale))
                .collect::<Vec<f64>>(),
        );
        q.push(st.q.0.iter().flat_map(|v| v.iter().copied()).collect::<Vec<f64>>());
        let flags = match &replay.contact {
            Some(c) => c[k],
            None => f.map(|_, p| p.z.abs() <= GROUND_TOL),
        };
        contact.push(flags.0.iter().map(|&b| if b { '1' } else { '0' }).collect::<String>());
        if replay.margin.is_none() {
            computed.push(static_margin(&robot.model, st, &flags).margin.map(|m| m * scale));
        }
    }
    let series = match &replay.margin {
        Some((name, unit, v)) => json!({"name": name, "unit": unit, "values": v, "from": "samples.csv"}),
        None => json!({"name": "margin", "unit": lu.as_str(), "values": computed,
                       "from": "computed by hexabot from q and the contact flags"}),
    };
    Ok(json!({
        "source": replay.source,
        "samples_in_file": replay.samples_in_file,
        "t": replay.t,
        "t_unit": "s",
        "q": q,
        "body": body,
        "poses": poses,
        "frames_per_leg": LegId::ALL.iter().map(|&id| robot.model.leg(id).model.frames().len() + 1).collect::<Vec<_>>(),
        "feet": feet,
        "contact": contact,
        "contact_from": if replay.contact.is_some() { "samples.csv" } else { "feet within ground_tol of the ground" },
        "series": series,
        "summary": replay.summary,
        "length_unit": lu.as_str(),
    }))
}

#[cfg(test)]
mod tests {
    use super::RobotReplay;
    use hexabot::HexapodModel;

    #[test]
    fn thinning_keeps_the_first_and_last_samples_and_every_series_in_step() {
        let n = 9_001;
        let st = HexapodModel::default_robot().standing_state();
        let r = RobotReplay {
            source: String::new(),
            t: (0..n).map(|i| i as f64).collect(),
            states: vec![st; n],
            contact: Some(vec![hexabot::PerLeg([true; 6]); n]),
            margin: Some(("margin".into(), "mm".into(), (0..n).map(|i| i as f64).collect())),
            summary: None,
            samples_in_file: n,
        };
        for max in [2, 3, 1000, 4000] {
            let th = r.clone().thinned(max);
            assert!(th.t.len() <= max, "{max}: {}", th.t.len());
            assert_eq!(th.t[0], 0.0);
            assert_eq!(*th.t.last().unwrap(), (n - 1) as f64);
            assert_eq!(th.states.len(), th.t.len());
            assert_eq!(th.contact.as_ref().unwrap().len(), th.t.len());
            // The margin stays attached to its sample (it equals t here).
            assert_eq!(th.margin.as_ref().unwrap().2, th.t);
        }
        assert_eq!(r.clone().thinned(n).t.len(), n);
    }
}
