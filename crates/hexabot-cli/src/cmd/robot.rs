//! `hexabot robot show`, `hexabot robot pose` and `hexabot robot settle`: the robot's legs,
//! mounts and standing pose; the 18 joint angles for a body pose with the feet planted;
//! how the robot rests on flat ground for 18 joint angles (`hexapod::settle`).

use crate::failure::Failure;
use crate::report::body_pose::{pose_error_message, PoseErrorLeg};
use crate::robot_file::LoadedRobot;
use crate::{joints, robot_file};
use anyhow::Result;
use clap::{Args, Subcommand};
use hexabot::hexapod::body_pose::{solve_body_pose, BodyPose};
use hexabot::hexapod::robot::feet_in_world;
use hexabot::hexapod::settle::SettleError;
use hexabot::{HexapodState, LegId};
use nalgebra::Vector3;
use serde::Serialize;
use serde_json::json;
use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::PathBuf;

/// The whole robot.
#[derive(Debug, Subcommand)]
pub enum RobotCmd {
    /// Print the body, the six legs' mount poses and models, the standing pose and limits.
    Show(ShowArgs),
    /// Joint angles of all six legs for a body pose (translation, roll/pitch/yaw) with the feet planted.
    Pose(PoseArgs),
    /// Every leg's frames in the world, and the whole robot's mass and centre of mass, for 18 joint angles and a body pose.
    Fk(FkArgs),
    /// How the robot rests on flat ground for 18 joint angles: the body pose, the feet down, or the side it tips to.
    Settle(SettleArgs),
}

/// Options of `hexabot robot fk`.
#[derive(Debug, Args)]
pub struct FkArgs {
    /// Robot file (TOML); the embedded default robot when omitted.
    pub robot: Option<PathBuf>,
    /// 18 joint angles, rad (deg with --deg): q1,q2,q3 of lf, lm, lr, rf, rm, rr in turn
    /// [default: the standing pose].
    #[arg(long, value_name = "Q1,...,Q18", allow_hyphen_values = true)]
    pub q: Option<String>,
    /// The body frame's origin in the world, X,Y,Z in the robot file's length unit
    /// [default: 0,0,body_height].
    #[arg(long, value_name = "X,Y,Z", allow_hyphen_values = true)]
    pub base: Option<String>,
    /// The body's roll, pitch, yaw in the world (R = Rz·Ry·Rx), rad (deg with --deg).
    #[arg(
        long,
        value_name = "ROLL,PITCH,YAW",
        allow_hyphen_values = true,
        default_value = "0,0,0"
    )]
    pub rpy: String,
    /// 18 joint rates, rad/s (deg/s with --deg), for the torques [default: zeros].
    #[arg(long, value_name = "QD1,...,QD18", allow_hyphen_values = true)]
    pub qd: Option<String>,
    /// 18 joint accelerations, rad/s² (deg/s² with --deg), for the torques [default: zeros].
    #[arg(long, value_name = "QDD1,...,QDD18", allow_hyphen_values = true)]
    pub qdd: Option<String>,
    /// The stance feet that carry the weight, e.g. lf,lr,rm [default: all six].
    #[arg(long, value_name = "LEGS", default_value = "lf,lm,lr,rf,rm,rr")]
    pub stance: String,
    /// --q, --qd, --qdd and --rpy are in degrees.
    #[arg(long)]
    pub deg: bool,
    /// Print JSON (lengths in the robot file's unit).
    #[arg(long)]
    pub json: bool,
}

/// Options of `hexabot robot settle`.
#[derive(Debug, Args)]
pub struct SettleArgs {
    /// Robot file (TOML); the embedded default robot when omitted.
    pub robot: Option<PathBuf>,
    /// The 18 joint angles, lf q1,q2,q3 then lm, lr, rf, rm, rr; rad (deg with --deg).
    #[arg(long, value_name = "Q1,…,Q18", allow_hyphen_values = true)]
    pub q: String,
    /// --q is in degrees.
    #[arg(long)]
    pub deg: bool,
    /// Print JSON (lengths in the robot file's unit, angles in rad).
    #[arg(long)]
    pub json: bool,
}

/// The report of `hexabot robot settle`: printed as JSON (`--json`) or as text.
#[derive(Debug, Serialize)]
struct SettleReport {
    length_unit: &'static str,
    angle_unit: &'static str,
    /// Body frame origin above the ground.
    height: f64,
    roll: f64,
    pitch: f64,
    /// `world_from_body` as a row-major 4×4 matrix (translation in the length unit).
    world_from_body: [[f64; 4]; 4],
    /// The feet on the ground, by leg.
    contact: BTreeMap<&'static str, bool>,
    /// Static stability margin, length unit.
    margin: f64,
}

/// Options of `hexabot robot show`.
#[derive(Debug, Args)]
pub struct ShowArgs {
    /// Robot file (TOML); the embedded default robot (models/hexabot.toml) when omitted.
    pub robot: Option<PathBuf>,
    /// Print JSON (lengths in the robot file's unit, angles in rad).
    #[arg(long)]
    pub json: bool,
}

/// Options of `hexabot robot pose`.
#[derive(Debug, Args)]
pub struct PoseArgs {
    /// Robot file (TOML); the embedded default robot when omitted.
    pub robot: Option<PathBuf>,
    /// Body translation from the standing pose, X,Y,Z in the robot file's length unit.
    #[arg(long, value_name = "X,Y,Z", allow_hyphen_values = true, default_value = "0,0,0")]
    pub translate: String,
    /// Body roll, pitch, yaw about its own axes (R = Rz·Ry·Rx), rad (deg with --deg).
    #[arg(
        long,
        value_name = "ROLL,PITCH,YAW",
        allow_hyphen_values = true,
        default_value = "0,0,0"
    )]
    pub rpy: String,
    /// --rpy is in degrees.
    #[arg(long)]
    pub deg: bool,
    /// Print JSON (angles in rad).
    #[arg(long)]
    pub json: bool,
}

impl RobotCmd {
    /// Did the user ask for JSON?
    pub fn json(&self) -> bool {
        match self {
            RobotCmd::Show(a) => a.json,
            RobotCmd::Pose(a) => a.json,
            RobotCmd::Fk(a) => a.json,
            RobotCmd::Settle(a) => a.json,
        }
    }
}

/// Run `hexabot robot ...`.
pub fn run(cmd: &RobotCmd) -> Result<()> {
    match cmd {
        RobotCmd::Show(a) => show(a),
        RobotCmd::Pose(a) => pose(a),
        RobotCmd::Fk(a) => fk(a),
        RobotCmd::Settle(a) => settle(a),
    }
}

fn show(args: &ShowArgs) -> Result<()> {
    let robot = robot_file::load(args.robot.as_deref())?;
    let report = RobotReport::new(&robot);
    if args.json {
        outln!("{}", serde_json::to_string_pretty(&report)?);
    } else {
        out!("{}", report.text());
    }
    Ok(())
}

/// One leg of [`RobotReport`]: lengths in the robot file's unit, angles in rad.
#[derive(Debug, Serialize)]
struct LegReport {
    id: &'static str,
    name: String,
    model_source: String,
    mount: [f64; 3],
    mount_rpy: [f64; 3],
    neutral_foot_in_body: [f64; 3],
    standing_q: [f64; 3],
    standing_foot_in_world: [f64; 3],
    lengths: LegLengths,
    limits: Vec<Option<[f64; 2]>>,
}

/// The leg's closed-form lengths (report's structure), length unit.
#[derive(Debug, Serialize)]
struct LegLengths {
    r0: f64,
    l1: f64,
    l2: f64,
    l3: f64,
}

/// The body of [`RobotReport`].
#[derive(Debug, Serialize)]
struct BodyReport {
    /// kg.
    mass: f64,
    com: [f64; 3],
    /// Outline vertices (x, y), length unit.
    outline: Vec<[f64; 2]>,
}

#[derive(Debug, Serialize)]
struct StandingReport {
    body_height: f64,
}

#[derive(Debug, Serialize)]
struct LimitsReport {
    joint_rate: [f64; 3],
    joint_rate_unit: &'static str,
    singularity_knee_angle: f64,
    singularity_coxa_distance: f64,
}

/// The report of `hexabot robot show`: printed as JSON (`--json`) or as text.
#[derive(Debug, Serialize)]
struct RobotReport {
    name: String,
    source: String,
    length_unit: &'static str,
    angle_unit: &'static str,
    mass_unit: &'static str,
    file_angle_unit: &'static str,
    body: BodyReport,
    standing: StandingReport,
    limits: LimitsReport,
    legs: Vec<LegReport>,
}

impl RobotReport {
    fn new(robot: &LoadedRobot) -> Self {
        let m = &robot.model;
        let lu = robot.length_unit;
        let s = |v: f64| lu.si_to_unit(v);
        let standing = m.standing_state();
        let feet = feet_in_world(m, &standing);
        let legs = LegId::ALL
            .iter()
            .map(|&id| {
                let leg = m.leg(id);
                let t = leg.body_from_leg_base.translation.vector;
                let (roll, pitch, yaw) = leg.body_from_leg_base.rotation.euler_angles();
                let n = leg.neutral_foot_in_body;
                let q = standing.q[id];
                let g = &leg.geometry;
                LegReport {
                    id: id.short(),
                    name: leg.name.clone(),
                    model_source: robot.leg_sources[id.index()].clone(),
                    mount: [s(t.x), s(t.y), s(t.z)],
                    mount_rpy: [roll, pitch, yaw],
                    neutral_foot_in_body: [s(n.x), s(n.y), s(n.z)],
                    standing_q: [q.x, q.y, q.z],
                    standing_foot_in_world: [s(feet[id].x), s(feet[id].y), s(feet[id].z)],
                    lengths: LegLengths {
                        r0: s(g.r0),
                        l1: s(g.l1),
                        l2: s(g.l2),
                        l3: s(g.l3),
                    },
                    limits: (0..3)
                        .map(|j| leg.model.joint(j).limits.map(|lim| [lim.lower, lim.upper]))
                        .collect(),
                }
            })
            .collect();
        let b = m.body();
        let lim = m.limits();
        RobotReport {
            name: m.name().to_string(),
            source: robot.source.clone(),
            length_unit: lu.as_str(),
            angle_unit: "rad",
            mass_unit: "kg",
            file_angle_unit: robot.angle_unit.as_str(),
            body: BodyReport {
                mass: b.mass,
                com: [s(b.com_in_body.x), s(b.com_in_body.y), s(b.com_in_body.z)],
                outline: b.outline_in_body.iter().map(|p| [s(p.x), s(p.y)]).collect(),
            },
            standing: StandingReport {
                body_height: s(m.body_height()),
            },
            limits: LimitsReport {
                joint_rate: [lim.joint_rate.x, lim.joint_rate.y, lim.joint_rate.z],
                joint_rate_unit: "rad/s",
                singularity_knee_angle: lim.singularity.knee_angle,
                singularity_coxa_distance: s(lim.singularity.coxa_distance),
            },
            legs,
        }
    }

    /// The report for people (angles in degrees).
    fn text(&self) -> String {
        let l = self.length_unit;
        // Lengths with the precision of their unit: 0.1 mm, or 0.0001 m.
        let d = if l == "m" { 4 } else { 1 };
        let b = &self.body;
        let mut out = format!("robot '{}' ({})\n", self.name, self.source);
        out.push_str("body frame: x forward, y left, z up; origin at the middle of the body at hip height\n");
        let _ = writeln!(
            out,
            "body: mass {} kg, centre of mass ({:.d$}, {:.d$}, {:.d$}) {l}, outline of {} vertices",
            b.mass,
            b.com[0],
            b.com[1],
            b.com[2],
            b.outline.len()
        );
        let _ = writeln!(
            out,
            "standing: body {:.d$} {l} above the ground",
            self.standing.body_height
        );
        let lim = &self.limits;
        let _ = writeln!(
            out,
            "limits: joint rates ({:.2}, {:.2}, {:.2}) rad/s; singularity margins {:.1} deg (knee), {:.d$} {l} (hip axis)",
            lim.joint_rate[0],
            lim.joint_rate[1],
            lim.joint_rate[2],
            lim.singularity_knee_angle.to_degrees(),
            lim.singularity_coxa_distance
        );
        let _ = writeln!(
            out,
            "  {:<3} {:<14} {:>26} {:>9} {:>20} {:>24}  model",
            "leg",
            "name",
            format!("mount xyz [{l}]"),
            "yaw [deg]",
            format!("neutral foot [{l}]"),
            "standing q [deg]"
        );
        for leg in &self.legs {
            let (t, n) = (leg.mount, leg.neutral_foot_in_body);
            let q = leg.standing_q.map(f64::to_degrees);
            let _ = writeln!(
                out,
                "  {:<3} {:<14} {:>26} {:>9.1} {:>20} {:>24}  {}",
                leg.id,
                leg.name,
                format!("({:.d$}, {:.d$}, {:.d$})", t[0], t[1], t[2]),
                leg.mount_rpy[2].to_degrees(),
                format!("({:.d$}, {:.d$})", n[0], n[1]),
                format!("({:.1}, {:.1}, {:.1})", q[0], q[1], q[2]),
                leg.model_source
            );
        }
        out
    }
}

/// Three numbers of `flag`, which takes `expected` (for messages).
fn parse3(text: &str, flag: &str, expected: &str) -> Result<[f64; 3]> {
    let v = joints::parse_numbers(text, flag, expected)?;
    match v[..] {
        [a, b, c] => Ok([a, b, c]),
        _ => crate::bad_input!("{flag}: expected 3 comma-separated values, got {}", v.len()),
    }
}

fn pose(args: &PoseArgs) -> Result<()> {
    let robot = robot_file::load(args.robot.as_deref())?;
    let m = &robot.model;
    let lu = robot.length_unit;
    let t_typed = parse3(
        &args.translate,
        "--translate",
        &format!(
            "the body's translation X,Y,Z in {} from standing, such as 0,0,10",
            lu.as_str()
        ),
    )?;
    let t = t_typed.map(|v| lu.unit_to_si(v));
    let (angle, example) = if args.deg { ("deg", "0,5,0") } else { ("rad", "0,0.1,0") };
    let rpy_typed = parse3(
        &args.rpy,
        "--rpy",
        &format!("the body's roll,pitch,yaw in {angle}, such as {example}"),
    )?;
    let rpy = rpy_typed.map(|v| if args.deg { v.to_radians() } else { v });
    let body_pose = BodyPose {
        translation: Vector3::from(t),
        roll: rpy[0],
        pitch: rpy[1],
        yaw: rpy[2],
    };
    // The pose as the user typed it: translation in the file's unit, angles in --rpy's.
    let typed = format!(
        "--translate {} {} --rpy {} {angle}",
        args.translate,
        lu.as_str(),
        rpy_typed.map(|v| v.to_string()).join(",")
    );
    let state = solve_body_pose(m, &body_pose).map_err(|e| {
        Failure::new(
            "unreachable",
            format!(
                "{}: body pose {typed}: {}",
                robot.source,
                pose_error_message(&robot, &e)
            ),
        )
        .with_details(json!({ "legs": PoseErrorLeg::all(&robot, &e) }))
    })?;
    if args.json {
        let legs: serde_json::Map<_, _> = LegId::ALL
            .iter()
            .map(|&id| (id.short().to_string(), json!(state.q[id].as_slice())))
            .collect();
        outln!(
            "{}",
            serde_json::to_string_pretty(
                &json!({"q": legs, "angle_unit": "rad", "translate": t_typed, "length_unit": lu.as_str(), "rpy": rpy})
            )?
        );
        return Ok(());
    }
    outln!(
        "body pose: translation {} {}, roll/pitch/yaw {} {angle}; feet planted",
        args.translate,
        lu.as_str(),
        rpy_typed.map(|v| v.to_string()).join(", ")
    );
    outln!("  {:<4} {:>10} {:>10} {:>10}   [deg]", "leg", "q1", "q2", "q3");
    for id in LegId::ALL {
        let q = state.q[id].map(f64::to_degrees);
        outln!("  {:<4} {:>10.3} {:>10.3} {:>10.3}", id.short(), q.x, q.y, q.z);
    }
    Ok(())
}

/// One frame of [`FkReport`]: its origin (length unit) and rotation (rows) in the world.
#[derive(Debug, Serialize)]
struct FrameReport {
    name: String,
    origin: [f64; 3],
    rotation: [[f64; 3]; 3],
}

/// The report of `hexabot robot fk`.
#[derive(Debug, Serialize)]
struct FkReport {
    length_unit: &'static str,
    angle_unit: &'static str,
    /// The whole robot, kg.
    mass: f64,
    com_in_world: [f64; 3],
    /// Per leg (lf … rr): its base (DH frame 0) then its DH frames, in the world.
    legs: std::collections::BTreeMap<&'static str, Vec<FrameReport>>,
    /// The ground's vertical push on each stance foot, N (`hexapod::statics`).
    foot_force: std::collections::BTreeMap<&'static str, f64>,
    /// Each leg's joint torques carrying its share, N·m.
    torque: std::collections::BTreeMap<&'static str, [f64; 3]>,
}

fn fk(args: &FkArgs) -> Result<()> {
    use hexabot::hexapod::mass::centre_of_mass;
    use hexabot::hexapod::robot::{leg_frames_in_world, mount_pose};
    use hexabot::HexapodState;
    let robot = robot_file::load(args.robot.as_deref())?;
    let m = &robot.model;
    let lu = robot.length_unit;
    let angle = |v: f64| if args.deg { v.to_radians() } else { v };
    let standing = m.standing_state();
    let q: [f64; 18] = match &args.q {
        None => std::array::from_fn(|k| standing.q.0[k / 3][k % 3]),
        Some(text) => {
            let v = joints::parse_numbers(text, "--q", "18 joint angles, q1,q2,q3 of lf lm lr rf rm rr")?;
            match <[f64; 18]>::try_from(v.as_slice()) {
                Ok(a) => a.map(angle),
                Err(_) => crate::bad_input!("--q: expected 18 comma-separated joint angles, got {}", v.len()),
            }
        }
    };
    let base = match &args.base {
        None => [0.0, 0.0, m.body_height()],
        Some(text) => {
            parse3(text, "--base", &format!("the body origin X,Y,Z in {}", lu.as_str()))?.map(|v| lu.unit_to_si(v))
        }
    };
    let rpy = parse3(&args.rpy, "--rpy", "the body's roll,pitch,yaw")?.map(angle);
    let rates = |text: &Option<String>, flag: &str| -> Result<hexabot::PerLeg<nalgebra::Vector3<f64>>> {
        let Some(text) = text else {
            return Ok(hexabot::PerLeg::from_fn(|_| Vector3::zeros()));
        };
        let v = joints::parse_numbers(text, flag, "18 values, three per leg: lf lm lr rf rm rr")?;
        if v.len() != 18 {
            crate::bad_input!("{flag}: expected 18 comma-separated values, got {}", v.len());
        }
        let v: Vec<f64> = v.into_iter().map(angle).collect();
        Ok(hexabot::PerLeg::from_fn(|id| {
            let k = 3 * id.index();
            Vector3::new(v[k], v[k + 1], v[k + 2])
        }))
    };
    let qd = rates(&args.qd, "--qd")?;
    let qdd = rates(&args.qdd, "--qdd")?;
    let mut stance = hexabot::PerLeg::from_fn(|_| false);
    for name in args.stance.split(',').map(str::trim).filter(|n| !n.is_empty()) {
        let Some(id) = LegId::from_short(name) else {
            crate::bad_input!("--stance: '{name}' is not a leg; expected some of lf lm lr rf rm rr, comma-separated");
        };
        stance[id] = true;
    }
    let state = HexapodState::from_joints(m, mount_pose(base, rpy), &q)
        .map_err(|e| Failure::bad_input(format!("{}: --q: {e}", robot.source)))?;
    let frames = leg_frames_in_world(m, &state).map_err(|e| Failure::bad_input(format!("--q: {e}")))?;
    let mass = centre_of_mass(m, &state).map_err(|e| Failure::bad_input(format!("--q: {e}")))?;
    let loads = hexabot::hexapod::statics::stance_loads(m, &state, &qd, &qdd, &stance)
        .map_err(|e| Failure::bad_input(format!("--stance {}: {e}", args.stance)))?;
    let s = |v: f64| lu.si_to_unit(v);
    let legs = frames
        .iter()
        .map(|(id, poses)| {
            let names =
                std::iter::once("base".to_string()).chain(m.leg(id).model.frames().iter().map(|f| f.name.clone()));
            let list = names
                .zip(poses)
                .map(|(name, p)| {
                    let t = p.translation.vector;
                    let r = p.rotation.matrix();
                    FrameReport {
                        name,
                        origin: [s(t.x), s(t.y), s(t.z)],
                        rotation: std::array::from_fn(|i| std::array::from_fn(|j| r[(i, j)])),
                    }
                })
                .collect();
            (id.short(), list)
        })
        .collect();
    let c = mass.com_in_world;
    let report = FkReport {
        length_unit: lu.as_str(),
        angle_unit: "rad",
        mass: mass.mass,
        com_in_world: [s(c.x), s(c.y), s(c.z)],
        legs,
        foot_force: LegId::ALL
            .iter()
            .map(|&id| (id.short(), loads.foot_force[id]))
            .collect(),
        torque: LegId::ALL
            .iter()
            .map(|&id| (id.short(), loads.torque[id].into()))
            .collect(),
    };
    if args.json {
        outln!("{}", serde_json::to_string_pretty(&report)?);
        return Ok(());
    }
    let l = report.length_unit;
    outln!(
        "robot '{}': mass {} kg, centre of mass ({:.3}, {:.3}, {:.3}) {l} in the world",
        m.name(),
        report.mass,
        report.com_in_world[0],
        report.com_in_world[1],
        report.com_in_world[2]
    );
    for (id, list) in &report.legs {
        for f in list {
            outln!(
                "  {id} {:<8} ({:.3}, {:.3}, {:.3}) {l}",
                f.name,
                f.origin[0],
                f.origin[1],
                f.origin[2]
            );
        }
    }
    Ok(())
}

fn settle(args: &SettleArgs) -> Result<()> {
    let robot = robot_file::load(args.robot.as_deref())?;
    let m = &robot.model;
    let lu = robot.length_unit;
    let angle = if args.deg { "deg" } else { "rad" };
    let typed = joints::parse_numbers(
        &args.q,
        "--q",
        &format!("18 joint angles in {angle}, q1,q2,q3 of lf, lm, lr, rf, rm, rr"),
    )?;
    let Ok(typed18) = <[f64; 18]>::try_from(typed.as_slice()) else {
        crate::bad_input!(
            "--q: expected 18 joint angles (q1,q2,q3 of lf, lm, lr, rf, rm, rr), got {}",
            typed.len()
        );
    };
    let q = typed18.map(|v| if args.deg { v.to_radians() } else { v });
    let state = HexapodState::from_joints(m, nalgebra::IsometryMatrix3::identity(), &q)
        .map_err(|e| Failure::bad_input(format!("--q: {e}")))?;
    let rest = hexabot::hexapod::settle::settle(m, &state.q, &Default::default()).map_err(|e| {
        let details = match &e {
            SettleError::Tips {
                side,
                direction,
                distance,
                legs,
            } => json!({"side": side, "direction": direction, "distance": lu.si_to_unit(*distance),
                        "length_unit": lu.as_str(), "legs": legs.iter().filter(|(_, c)| **c).map(|(id, _)| id.short()).collect::<Vec<_>>()}),
            SettleError::NoSupport => json!({}),
        };
        let message = match &e {
            SettleError::Tips { side, distance, legs, .. } => format!(
                "{}: the robot tips over towards its {side}: its centre of mass is {} outside the support of {}",
                robot.source,
                crate::report::body_pose::length_text(lu, *distance),
                legs.iter().filter(|(_, c)| **c).map(|(id, _)| id.short()).collect::<Vec<_>>().join(", ")
            ),
            SettleError::NoSupport => format!("{}: {e}", robot.source),
        };
        Failure::new("tips", message).with_details(details)
    })?;
    let h = rest.world_from_body.to_homogeneous();
    let mut matrix = [[0.0; 4]; 4];
    for (r, row) in matrix.iter_mut().enumerate() {
        for (c, v) in row.iter_mut().enumerate() {
            *v = if c == 3 && r < 3 {
                lu.si_to_unit(h[(r, c)])
            } else {
                h[(r, c)]
            };
        }
    }
    let report = SettleReport {
        length_unit: lu.as_str(),
        angle_unit: "rad",
        height: lu.si_to_unit(rest.height),
        roll: rest.roll,
        pitch: rest.pitch,
        world_from_body: matrix,
        contact: LegId::ALL.iter().map(|&id| (id.short(), rest.contact[id])).collect(),
        margin: lu.si_to_unit(rest.margin),
    };
    if args.json {
        outln!("{}", serde_json::to_string_pretty(&report)?);
        return Ok(());
    }
    let down: Vec<&str> = LegId::ALL
        .iter()
        .filter(|&&id| rest.contact[id])
        .map(|id| id.short())
        .collect();
    outln!(
        "resting on {} feet ({}): body {} above the ground, roll {} deg, pitch {} deg; stability margin {}",
        down.len(),
        down.join(", "),
        crate::report::body_pose::length_text(lu, rest.height),
        deg3(rest.roll),
        deg3(rest.pitch),
        crate::report::body_pose::length_text(lu, rest.margin)
    );
    Ok(())
}

/// An angle (rad) in degrees to 0.001, without a "-0.000".
fn deg3(rad: f64) -> String {
    format!("{:.3}", (rad.to_degrees() * 1e3).round() / 1e3 + 0.0)
}
