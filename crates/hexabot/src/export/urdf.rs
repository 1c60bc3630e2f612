//! URDF export of a leg (ROS, Pinocchio, RViz).

use super::xml::{n, origin, rpy_from_rotation, v3, xml_attr, xml_comment};
use super::{ExportError, ServoGains};
use crate::model::{JointKind, LegModel};
use std::fmt::Write as _;

/// The URDF text of the leg: a `base` link, one link per DH row with its inertial, one
/// joint per row (revolute with limits, continuous without, prismatic, fixed) with the
/// servo's torque limit as `effort`, and the joint friction as `<dynamics>`.
///
/// Refused: a servo gain out of range ([`ServoGains::validate`]).
pub fn leg_urdf(model: &LegModel, gains: &ServoGains) -> Result<String, ExportError> {
    gains.validate()?;
    let torque_limit = gains.torque_limit;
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
        let _ = writeln!(
            s,
            r#"    <origin xyz="{}" rpy="{}"/>"#,
            v3(xyz),
            v3(rpy_from_rotation(&rot))
        );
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
    Ok(s)
}
