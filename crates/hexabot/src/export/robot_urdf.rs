//! URDF export of the six-legged robot: the body as the root link (a floating base for
//! the reader to add, e.g. Pinocchio's `JointModelFreeFlyer`), six legs at their mounts.

use super::robot_mjcf::robot_gravity;
use super::urdf::{chain, materials, visual_and_collision};
use super::xml::{n, rpy_from_rotation, v3, xml_attr, xml_comment};
use super::{ExportError, RobotExport};
use crate::hexapod::mass::{body_box, body_inertial};
use crate::hexapod::HexapodModel;
use alloc::{format, string::String};
use core::fmt::Write as _;

/// The URDF text of the robot: the root link `body` with the body's own inertial
/// ([`body_inertial`]) and its box; for each leg a fixed joint `<id>_mount` to the link
/// `<id>_base` at `body_from_leg_base`, then the leg's links and joints with every name
/// prefixed `<id>_` (`lf_coxa`, `lf_coxa_joint`, …), the servo's torque limit as each
/// joint's `effort` and the robot's joint-rate limit as its `velocity`. URDF has no
/// floor, servo gains or gravity: the gravity (body frame) is written in a comment.
///
/// Refused: a gain or μ out of range, legs whose gravities disagree.
pub fn robot_urdf(model: &HexapodModel, options: &RobotExport) -> Result<String, ExportError> {
    options.validate()?;
    let gravity = robot_gravity(model)?;
    let body = body_inertial(model);
    let (extents, centre) = body_box(model.body());
    let mut s = String::new();
    let _ = writeln!(s, r#"<?xml version="1.0"?>"#);
    let _ = writeln!(
        s,
        "<!-- {}: the six-legged robot, exported by hexabot; SI units (m, rad, kg, kg·m²).\n     Root link: the body (x forward, y left, z up), a floating base. Gravity in the body frame standing level: [{}] m/s². -->",
        xml_comment(model.name()),
        v3(gravity.into())
    );
    let _ = writeln!(s, r#"<robot name="{}">"#, xml_attr(model.name()));
    materials(&mut s);
    let _ = writeln!(s, r#"  <link name="body">"#);
    let t = body.inertia_com();
    let _ = writeln!(s, "    <inertial>");
    let _ = writeln!(s, r#"      <origin xyz="{}" rpy="0 0 0"/>"#, v3(body.com().into()));
    let _ = writeln!(s, r#"      <mass value="{}"/>"#, n(body.mass()));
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
    let geometry = format!(r#"<box size="{}"/>"#, v3(extents.into()));
    visual_and_collision(&mut s, centre.into(), [0.0; 3], &geometry, "hexabot_body");
    let _ = writeln!(s, "  </link>");
    let rates = model.limits().joint_rate;
    for (id, leg) in model.legs().iter() {
        let base = format!("{id}_base");
        let p = leg.body_from_leg_base.translation.vector;
        let _ = writeln!(s, r#"  <link name="{base}"/>"#);
        let _ = writeln!(s, r#"  <joint name="{id}_mount" type="fixed">"#);
        let _ = writeln!(s, r#"    <parent link="body"/>"#);
        let _ = writeln!(s, r#"    <child link="{base}"/>"#);
        let _ = writeln!(
            s,
            r#"    <origin xyz="{}" rpy="{}"/>"#,
            v3(p.into()),
            v3(rpy_from_rotation(leg.body_from_leg_base.rotation.matrix()))
        );
        let _ = writeln!(s, "  </joint>");
        chain(
            &mut s,
            &leg.model,
            &format!("{id}_"),
            &base,
            options.servo.torque_limit,
            |j| rates[j.min(2)],
        );
    }
    let _ = writeln!(s, "</robot>");
    Ok(s)
}
