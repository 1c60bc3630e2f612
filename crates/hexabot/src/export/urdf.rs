//! URDF export of a leg (ROS, Pinocchio, RViz); the chain of links the robot's export
//! mounts six times.

use super::geometry::{foot_radius, link_material, link_shape, LinkShape, MATERIALS};
use super::xml::{n, origin, rpy_from_rotation, v3, xml_attr, xml_comment};
use super::{ExportError, ServoGains};
use crate::model::{JointKind, LegModel};
use alloc::{format, string::String, string::ToString};
use core::fmt::Write as _;

/// The URDF text of the leg: a `base` link, one link per DH row with its inertial and its
/// geometry (visual and collision: each link's box, a sphere at the foot), one joint per
/// row (revolute with limits, continuous without, prismatic, fixed) with the servo's
/// torque limit as `effort`, and the joint friction as `<dynamics>`.
///
/// Refused: a servo gain out of range ([`ServoGains::validate`]).
pub fn leg_urdf(model: &LegModel, gains: &ServoGains) -> Result<String, ExportError> {
    gains.validate()?;
    let mut s = String::new();
    let _ = writeln!(s, r#"<?xml version="1.0"?>"#);
    let _ = writeln!(
        s,
        "<!-- {}: exported by hexabot from the modified-DH table; SI units (m, rad, kg, kg·m²).\n     Gravity in the base frame: [{}] m/s². -->",
        xml_comment(model.name()),
        v3(model.gravity().into())
    );
    let _ = writeln!(s, r#"<robot name="{}">"#, xml_attr(model.name()));
    materials(&mut s);
    let _ = writeln!(s, r#"  <link name="base"/>"#);
    // URDF requires a velocity limit; a leg file models none, so it is left very large
    chain(&mut s, model, "", "base", gains.torque_limit, |_| 1e3);
    let _ = writeln!(s, "</robot>");
    Ok(s)
}

/// The materials every visual names (`hexabot_<name>`).
pub(super) fn materials(s: &mut String) {
    for (name, c) in MATERIALS {
        let _ = writeln!(
            s,
            r#"  <material name="hexabot_{name}"><color rgba="{} {} {} {}"/></material>"#,
            n(c[0]),
            n(c[1]),
            n(c[2]),
            n(c[3])
        );
    }
}

/// A `<visual>` and a `<collision>` of one geometry element at (xyz, rpy).
pub(super) fn visual_and_collision(s: &mut String, xyz: [f64; 3], rpy: [f64; 3], geometry: &str, material: &str) {
    let at = format!(r#"<origin xyz="{}" rpy="{}"/>"#, v3(xyz), v3(rpy));
    let _ = writeln!(
        s,
        r#"    <visual>{at}<geometry>{geometry}</geometry><material name="{material}"/></visual>"#
    );
    let _ = writeln!(s, r#"    <collision>{at}<geometry>{geometry}</geometry></collision>"#);
}

/// The leg's links and joints under `parent`, names prefixed by `prefix`: link
/// `<prefix><frame>`, joint `<prefix><frame>_joint`; each joint's effort `effort` and
/// velocity limit `velocity(j)` (joint index j).
pub(super) fn chain(
    s: &mut String,
    model: &LegModel,
    prefix: &str,
    parent: &str,
    effort: f64,
    velocity: impl Fn(usize) -> f64,
) {
    let mut parent = parent.to_string();
    let mut joint = 0;
    let frames = model.frames();
    for (i, f) in frames.iter().enumerate() {
        let (xyz, rot) = origin(f);
        let link = format!("{prefix}{}", f.name);
        let _ = writeln!(s, r#"  <link name="{}">"#, xml_attr(&link));
        if let Some(inertial) = f.inertial {
            let c = inertial.com();
            let t = inertial.inertia_com();
            let _ = writeln!(s, "    <inertial>");
            let _ = writeln!(s, r#"      <origin xyz="{}" rpy="0 0 0"/>"#, v3(c.into()));
            let _ = writeln!(s, r#"      <mass value="{}"/>"#, n(inertial.mass()));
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
        if let Some(shape) = link_shape(model, i) {
            let (centre, rot) = shape.pose();
            let geometry = match shape {
                LinkShape::Box { extents, .. } => format!(r#"<box size="{}"/>"#, v3(extents.into())),
                LinkShape::Segment { from, to, radius } => format!(
                    r#"<cylinder radius="{}" length="{}"/>"#,
                    n(radius),
                    n((to - from).norm())
                ),
            };
            visual_and_collision(s, centre.into(), rpy_from_rotation(&rot), &geometry, link_material(i));
        }
        if i + 1 == frames.len() {
            let sphere = format!(r#"<sphere radius="{}"/>"#, n(foot_radius(model)));
            visual_and_collision(s, [0.0; 3], [0.0; 3], &sphere, "hexabot_foot");
        }
        let _ = writeln!(s, "  </link>");
        let kind = match (f.joint, f.limits) {
            (JointKind::Revolute, Some(_)) => "revolute",
            (JointKind::Revolute, None) => "continuous",
            (JointKind::Prismatic, _) => "prismatic",
            (JointKind::Fixed, _) => "fixed",
        };
        let _ = writeln!(s, r#"  <joint name="{}_joint" type="{kind}">"#, xml_attr(&link));
        let _ = writeln!(s, r#"    <parent link="{}"/>"#, xml_attr(&parent));
        let _ = writeln!(s, r#"    <child link="{}"/>"#, xml_attr(&link));
        let _ = writeln!(
            s,
            r#"    <origin xyz="{}" rpy="{}"/>"#,
            v3(xyz),
            v3(rpy_from_rotation(&rot))
        );
        if f.joint.is_joint() {
            let _ = writeln!(s, r#"    <axis xyz="0 0 1"/>"#);
            let (lo, hi) = match (f.joint, f.limits) {
                (_, Some(l)) => (l.lower, l.upper),
                (JointKind::Prismatic, None) => (-1e3, 1e3), // m: no limit in the leg file
                _ => (0.0, 0.0),
            };
            let v = n(velocity(joint));
            if kind == "continuous" {
                let _ = writeln!(s, r#"    <limit effort="{}" velocity="{v}"/>"#, n(effort));
            } else {
                let _ = writeln!(
                    s,
                    r#"    <limit lower="{}" upper="{}" effort="{}" velocity="{v}"/>"#,
                    n(lo),
                    n(hi),
                    n(effort)
                );
            }
            let _ = writeln!(
                s,
                r#"    <dynamics damping="{}" friction="{}"/>"#,
                n(f.friction.viscous),
                n(f.friction.coulomb)
            );
            joint += 1;
        }
        let _ = writeln!(s, "  </joint>");
        parent = link;
    }
}
