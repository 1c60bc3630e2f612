//! `hexabot export`: the leg as a URDF or a MuJoCo MJCF file.
//!
//! Both describe the same chain as the DH table. Row i's transform at q = 0,
//! `T_i^{i-1}(0) = RotX(alpha)·TransX(d)·RotZ(theta)·TransZ(r)`, becomes the joint origin
//! (URDF: xyz + roll-pitch-yaw, R = Rz(yaw)·Ry(pitch)·Rx(roll)) or the body's pos + quat
//! (MJCF), and the joint turns about (revolute) or slides along (prismatic) the child
//! frame's z axis, since `T_i^{i-1}(q) = T_i^{i-1}(0)·RotZ(q)` (or `·TransZ(q)`). Link i's
//! frame is DH frame i, so inertials keep their centre of mass and tensor unchanged.
//! Lengths in m, angles in rad, masses in kg, inertias in kg·m² (both formats are SI).

use crate::args::LegArg;
use crate::{leg_file, output};
use anyhow::Result;
use clap::{Args, ValueEnum};
use hexabot::{dh_transform, DhFrame, JointKind, LegModel};
use nalgebra::{Matrix3, UnitQuaternion};
use std::fmt::Write as _;
use std::path::PathBuf;

/// Output format.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum Format {
    /// URDF (ROS): links, joints, inertials, joint damping and friction.
    Urdf,
    /// MuJoCo MJCF: nested bodies, joints, inertials, gravity and position servos.
    Mjcf,
}

/// Export the leg's kinematics and inertias as URDF or MJCF.
#[derive(Debug, Args)]
pub struct ExportArgs {
    #[command(flatten)]
    leg: LegArg,
    /// File format.
    #[arg(long, value_enum)]
    format: Format,
    /// Output file (written atomically); standard output when omitted.
    #[arg(long, value_name = "FILE")]
    out: Option<PathBuf>,
    /// Servo stiffness k_p for the MJCF position actuators and URDF effort notes, N·m/rad.
    #[arg(long, default_value_t = 8.0)]
    stiffness: f64,
    /// Servo damping k_d (MJCF actuator kv), N·m·s/rad.
    #[arg(long, default_value_t = 0.15)]
    damping: f64,
    /// Servo torque limit |τ| ≤ this (MJCF forcerange, URDF effort), N·m.
    #[arg(long, default_value_t = 1.5)]
    torque_limit: f64,
}

/// Roll, pitch, yaw (rad) with R = Rz(yaw)·Ry(pitch)·Rx(roll), the URDF convention.
pub fn rpy(r: &Matrix3<f64>) -> [f64; 3] {
    let pitch = (-r[(2, 0)]).atan2((r[(0, 0)].powi(2) + r[(1, 0)].powi(2)).sqrt());
    if pitch.cos().abs() < 1e-9 {
        // gimbal lock: only roll ± yaw is defined; put it all in yaw
        let yaw = (-r[(0, 1)]).atan2(r[(1, 1)]);
        return [0.0, pitch, yaw];
    }
    [r[(2, 1)].atan2(r[(2, 2)]), pitch, r[(1, 0)].atan2(r[(0, 0)])]
}

/// `T_i^{i-1}` at q = 0 of a row: its (translation m, rotation).
fn origin(f: &DhFrame) -> ([f64; 3], Matrix3<f64>) {
    let t = dh_transform(f.d, f.alpha, f.r, f.theta);
    let p = t.translation.vector;
    ([p.x, p.y, p.z], *t.rotation.matrix())
}

/// `s` as the value of a double-quoted XML attribute: `&`, `<`, `>`, `"` and `'` as
/// entities (names come from the user's leg file and may hold any of them).
pub fn xml_attr(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&apos;"),
            c => out.push(c),
        }
    }
    out
}

/// `s` inside an XML comment, which may not hold `--` nor end in `-`.
fn xml_comment(s: &str) -> String {
    let mut out = s.replace("--", "- -");
    if out.ends_with('-') {
        out.push(' ');
    }
    out
}

/// Print a number in full precision but without noise such as `-0`.
fn n(v: f64) -> String {
    let v = if v.abs() < 1e-15 { 0.0 } else { v };
    format!("{v}")
}

fn v3(a: [f64; 3]) -> String {
    format!("{} {} {}", n(a[0]), n(a[1]), n(a[2]))
}

/// The URDF text of the leg.
pub fn urdf(model: &LegModel, torque_limit: f64) -> String {
    let mut s = String::new();
    let _ = writeln!(s, r#"<?xml version="1.0"?>"#);
    let _ = writeln!(
        s,
        "<!-- {}: exported by hexabot from the modified-DH table; SI units (m, rad, kg, kg·m²).\n     Gravity in the base frame: [{}] m/s². -->",
        xml_comment(model.name()),
        v3(model.gravity().into())
    );
    let _ = writeln!(s, r#"<robot name="{}">"#, xml_attr(model.name()));
    let _ = writeln!(s, r#"  <link name="base"/>"#);
    let mut parent = "base".to_string();
    for f in model.frames() {
        let (xyz, rot) = origin(f);
        let _ = writeln!(s, r#"  <link name="{}">"#, xml_attr(&f.name));
        if let Some(i) = f.inertial {
            let c = i.com();
            let t = i.inertia_com();
            let _ = writeln!(s, "    <inertial>");
            let _ = writeln!(s, r#"      <origin xyz="{}" rpy="0 0 0"/>"#, v3(c.into()));
            let _ = writeln!(s, r#"      <mass value="{}"/>"#, n(i.mass()));
            let _ = writeln!(
                s,
                r#"      <inertia ixx="{}" ixy="{}" ixz="{}" iyy="{}" iyz="{}" izz="{}"/>"#,
                n(t[(0, 0)]),
                n(t[(0, 1)]),
                n(t[(0, 2)]),
                n(t[(1, 1)]),
                n(t[(1, 2)]),
                n(t[(2, 2)])
            );
            let _ = writeln!(s, "    </inertial>");
        }
        let _ = writeln!(s, "  </link>");
        let kind = match (f.joint, f.limits) {
            (JointKind::Revolute, Some(_)) => "revolute",
            (JointKind::Revolute, None) => "continuous",
            (JointKind::Prismatic, _) => "prismatic",
            (JointKind::Fixed, _) => "fixed",
        };
        let _ = writeln!(s, r#"  <joint name="{}_joint" type="{kind}">"#, xml_attr(&f.name));
        let _ = writeln!(s, r#"    <parent link="{}"/>"#, xml_attr(&parent));
        let _ = writeln!(s, r#"    <child link="{}"/>"#, xml_attr(&f.name));
        let _ = writeln!(s, r#"    <origin xyz="{}" rpy="{}"/>"#, v3(xyz), v3(rpy(&rot)));
        if f.joint.is_joint() {
            let _ = writeln!(s, r#"    <axis xyz="0 0 1"/>"#);
            // URDF requires a velocity limit; hexabot models none, so it is left very large
            let (lo, hi) = match (f.joint, f.limits) {
                (_, Some(l)) => (l.lower, l.upper),
                (JointKind::Prismatic, None) => (-1e3, 1e3), // m: no limit in the leg file
                _ => (0.0, 0.0),
            };
            if kind == "continuous" {
                let _ = writeln!(s, r#"    <limit effort="{}" velocity="1e3"/>"#, n(torque_limit));
            } else {
                let _ = writeln!(
                    s,
                    r#"    <limit lower="{}" upper="{}" effort="{}" velocity="1e3"/>"#,
                    n(lo),
                    n(hi),
                    n(torque_limit)
                );
            }
            let _ = writeln!(
                s,
                r#"    <dynamics damping="{}" friction="{}"/>"#,
                n(f.friction.viscous),
                n(f.friction.coulomb)
            );
        }
        let _ = writeln!(s, "  </joint>");
        parent = f.name.clone();
    }
    let _ = writeln!(s, "</robot>");
    s
}

/// The MJCF text of the leg, with one position servo per joint.
pub fn mjcf(model: &LegModel, stiffness: f64, damping: f64, torque_limit: f64) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "<!-- {}: exported by hexabot from the modified-DH table; SI units (m, rad, kg, kg·m²).\n     Body i is DH frame i; each servo: force = clip(kp·(ctrl − q) − kv·q̇, forcerange). -->",
        xml_comment(model.name())
    );
    let _ = writeln!(s, r#"<mujoco model="{}">"#, xml_attr(model.name()));
    let _ = writeln!(s, r#"  <compiler angle="radian" autolimits="true"/>"#);
    let _ = writeln!(
        s,
        r#"  <option gravity="{}" timestep="0.001" integrator="RK4"/>"#,
        v3(model.gravity().into())
    );
    let _ = writeln!(s, "  <worldbody>");
    let mut depth = 2;
    for f in model.frames() {
        let (xyz, rot) = origin(f);
        let q = UnitQuaternion::from_matrix(&rot);
        let pad = "  ".repeat(depth);
        let _ = writeln!(
            s,
            r#"{pad}<body name="{}" pos="{}" quat="{} {} {} {}">"#,
            xml_attr(&f.name),
            v3(xyz),
            n(q.w),
            n(q.i),
            n(q.j),
            n(q.k)
        );
        if f.joint.is_joint() {
            let kind = if f.joint == JointKind::Prismatic {
                "slide"
            } else {
                "hinge"
            };
            let range = f
                .limits
                .map(|l| format!(r#" range="{} {}""#, n(l.lower), n(l.upper)))
                .unwrap_or_default();
            let _ = writeln!(
                s,
                r#"{pad}  <joint name="{}" type="{kind}" axis="0 0 1"{range} damping="{}" frictionloss="{}" armature="{}"/>"#,
                xml_attr(&f.name),
                n(f.friction.viscous),
                n(f.friction.coulomb),
                n(f.armature)
            );
        }
        if let Some(i) = f.inertial {
            let t = i.inertia_com();
            let _ = writeln!(
                s,
                r#"{pad}  <inertial pos="{}" mass="{}" fullinertia="{} {} {} {} {} {}"/>"#,
                v3(i.com().into()),
                n(i.mass()),
                n(t[(0, 0)]),
                n(t[(1, 1)]),
                n(t[(2, 2)]),
                n(t[(0, 1)]),
                n(t[(0, 2)]),
                n(t[(1, 2)])
            );
        }
        let _ = writeln!(
            s,
            r#"{pad}  <site name="{}_origin" pos="0 0 0" size="0.002"/>"#,
            xml_attr(&f.name)
        );
        depth += 1;
    }
    for d in (2..depth).rev() {
        let _ = writeln!(s, "{}</body>", "  ".repeat(d));
    }
    let _ = writeln!(s, "  </worldbody>");
    let _ = writeln!(s, "  <actuator>");
    for j in 0..model.dof() {
        let f = model.joint(j);
        let ctrl = f
            .limits
            .map(|l| format!(r#" ctrlrange="{} {}""#, n(l.lower), n(l.upper)))
            .unwrap_or_default();
        let _ = writeln!(
            s,
            r#"    <position name="{}_servo" joint="{}" kp="{}" kv="{}" forcerange="{} {}"{ctrl}/>"#,
            xml_attr(&f.name),
            xml_attr(&f.name),
            n(stiffness),
            n(damping),
            n(-torque_limit),
            n(torque_limit)
        );
    }
    let _ = writeln!(s, "  </actuator>");
    let _ = writeln!(s, "</mujoco>");
    s
}

/// Run `hexabot export`.
pub fn run(args: &ExportArgs) -> Result<()> {
    if let Some(out) = &args.out {
        crate::output::check_out_file("--out", out)?;
    }
    for (flag, v, strict) in [
        ("--stiffness", args.stiffness, false),
        ("--damping", args.damping, false),
        ("--torque-limit", args.torque_limit, true),
    ] {
        if !v.is_finite() || v < 0.0 || (strict && v == 0.0) {
            crate::bad_input!(
                "{flag} = {v} must be a finite number {}",
                if strict { "> 0" } else { "≥ 0" }
            );
        }
    }
    let leg = leg_file::load(args.leg.leg.as_deref())?;
    if args.format == Format::Mjcf {
        // MuJoCo rejects moving bodies without mass: the same check as the dynamics
        let zeros = vec![0.0; leg.model.dof()];
        if let Err(e) = hexabot::dynamics::terms(&leg.model, &zeros, &zeros) {
            crate::bad_input!(
                "leg '{}' ({}): {e}; MuJoCo needs every moving body to have mass and inertia",
                leg.model.name(),
                leg.source
            );
        }
    }
    let text = match args.format {
        Format::Urdf => urdf(&leg.model, args.torque_limit),
        Format::Mjcf => mjcf(&leg.model, args.stiffness, args.damping, args.torque_limit),
    };
    match &args.out {
        None => out!("{text}"),
        Some(path) => {
            output::write_atomic(path, text.as_bytes())?;
            eprintln!(
                "wrote {} ({:?} of leg '{}')",
                path.display(),
                args.format,
                leg.model.name()
            );
        }
    }
    Ok(())
}
