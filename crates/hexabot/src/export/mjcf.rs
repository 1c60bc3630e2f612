//! MJCF export of a leg (MuJoCo), with a position servo per joint; the chain of bodies
//! the robot's export mounts six times.

use super::geometry::{foot_radius, link_material, link_shape, LinkShape, MATERIALS};
use super::xml::{n, origin, v3, xml_attr, xml_comment};
use super::{ExportError, ServoGains};
use crate::model::{JointKind, LegModel};
use alloc::{format, string::String, vec};
use core::fmt::Write as _;
use nalgebra::{Matrix3, UnitQuaternion};

/// The MJCF text of the leg: nested bodies (body i is DH frame i) with their joints,
/// inertials, geometry (each link's box, a sphere at the foot; visual only: the leg has
/// no floor) and a site at each frame's origin, the leg file's gravity, and one position
/// servo per joint with the given gains.
///
/// Refused: a servo gain out of range, or a moving body without mass and inertia (MuJoCo
/// rejects it; the same check as the dynamics, [`crate::dynamics::terms`]).
pub fn leg_mjcf(model: &LegModel, gains: &ServoGains) -> Result<String, ExportError> {
    gains.validate()?;
    let zeros = vec![0.0; model.dof()];
    crate::dynamics::terms(model, &zeros, &zeros).map_err(ExportError::Dynamics)?;
    let mut s = String::new();
    let _ = writeln!(
        s,
        "<!-- {}: exported by hexabot from the modified-DH table; SI units (m, rad, kg, kg·m²).\n     Body i is DH frame i; each servo: force = clip(kp·(ctrl − q) − kv·q̇, forcerange). -->",
        xml_comment(model.name())
    );
    let _ = writeln!(s, r#"<mujoco model="{}">"#, xml_attr(model.name()));
    header(&mut s);
    let _ = writeln!(
        s,
        r#"  <option gravity="{}" timestep="0.001" integrator="RK4"/>"#,
        v3(model.gravity().into())
    );
    assets(&mut s, false);
    let _ = writeln!(s, "  <worldbody>");
    chain(&mut s, model, "", 2);
    let _ = writeln!(s, "  </worldbody>");
    let _ = writeln!(s, "  <actuator>");
    servos(&mut s, model, "", gains);
    let _ = writeln!(s, "  </actuator>");
    let _ = writeln!(s, "</mujoco>");
    Ok(s)
}

/// The compiler settings and the geoms' default: angles in rad, masses only from the
/// inertials (a geom adds none), geoms colliding only in explicit `<pair>`s.
pub(super) fn header(s: &mut String) {
    let _ = writeln!(
        s,
        r#"  <compiler angle="radian" autolimits="true" inertiafromgeom="false"/>"#
    );
    let _ = writeln!(s, "  <default>");
    let _ = writeln!(s, r#"    <geom contype="0" conaffinity="0"/>"#);
    let _ = writeln!(s, "  </default>");
}

/// The materials, and with `floor` the floor's checker texture.
pub(super) fn assets(s: &mut String, floor: bool) {
    let _ = writeln!(s, "  <asset>");
    if floor {
        let _ = writeln!(
            s,
            r#"    <texture name="hexabot_grid" type="2d" builtin="checker" rgb1="0.32 0.36 0.40" rgb2="0.24 0.27 0.30" width="512" height="512"/>"#
        );
        let _ = writeln!(
            s,
            r#"    <material name="hexabot_floor" texture="hexabot_grid" texrepeat="10 10" reflectance="0.05"/>"#
        );
    }
    for (name, rgba) in MATERIALS {
        let _ = writeln!(
            s,
            r#"    <material name="hexabot_{name}" rgba="{} {} {} {}"/>"#,
            n(rgba[0]),
            n(rgba[1]),
            n(rgba[2]),
            n(rgba[3])
        );
    }
    let _ = writeln!(s, "  </asset>");
}

/// A quaternion attribute (w x y z) of a rotation.
pub(super) fn quat(rot: &Matrix3<f64>) -> String {
    let q = UnitQuaternion::from_matrix(rot);
    format!("{} {} {} {}", n(q.w), n(q.i), n(q.j), n(q.k))
}

/// The nested bodies of the leg's frames, names prefixed by `prefix`, indented `depth`
/// levels: each with its joint (named `<prefix><frame>`), inertial, link geom
/// (`<prefix><frame>_link`), site (`<prefix><frame>_origin`); the foot sphere
/// (`<prefix>foot`) on the last.
pub(super) fn chain(s: &mut String, model: &LegModel, prefix: &str, depth: usize) {
    let frames = model.frames();
    for (i, f) in frames.iter().enumerate() {
        let (xyz, rot) = origin(f);
        let pad = "  ".repeat(depth + i);
        let name = xml_attr(&format!("{prefix}{}", f.name));
        let _ = writeln!(
            s,
            r#"{pad}<body name="{name}" pos="{}" quat="{}">"#,
            v3(xyz),
            quat(&rot)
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
                r#"{pad}  <joint name="{name}" type="{kind}" axis="0 0 1"{range} damping="{}" frictionloss="{}" armature="{}"/>"#,
                n(f.friction.viscous),
                n(f.friction.coulomb),
                n(f.armature)
            );
        }
        if let Some(inertial) = f.inertial {
            inertial_element(s, &format!("{pad}  "), &inertial);
        }
        match link_shape(model, i) {
            Some(LinkShape::Box { extents, centre }) => {
                let _ = writeln!(
                    s,
                    r#"{pad}  <geom name="{name}_link" type="box" size="{}" pos="{}" material="{}"/>"#,
                    v3((extents / 2.0).into()),
                    v3(centre.into()),
                    link_material(i)
                );
            }
            Some(LinkShape::Segment { from, to, radius }) => {
                let _ = writeln!(
                    s,
                    r#"{pad}  <geom name="{name}_link" type="capsule" size="{}" fromto="{} {}" material="{}"/>"#,
                    n(radius),
                    v3(from.into()),
                    v3(to.into()),
                    link_material(i)
                );
            }
            None => {}
        }
        if i + 1 == frames.len() {
            let _ = writeln!(
                s,
                r#"{pad}  <geom name="{}" type="sphere" size="{}" material="hexabot_foot"/>"#,
                xml_attr(&format!("{prefix}foot")),
                n(foot_radius(model))
            );
        }
        let _ = writeln!(s, r#"{pad}  <site name="{name}_origin" pos="0 0 0" size="0.002"/>"#);
    }
    for i in (0..frames.len()).rev() {
        let _ = writeln!(s, "{}</body>", "  ".repeat(depth + i));
    }
}

/// One `<position>` servo per joint of the leg (`<prefix><frame>_servo`), its control
/// range the joint's limits.
pub(super) fn servos(s: &mut String, model: &LegModel, prefix: &str, gains: &ServoGains) {
    for j in 0..model.dof() {
        let f = model.joint(j);
        let name = xml_attr(&format!("{prefix}{}", f.name));
        let ctrl = f
            .limits
            .map(|l| format!(r#" ctrlrange="{} {}""#, n(l.lower), n(l.upper)))
            .unwrap_or_default();
        let _ = writeln!(
            s,
            r#"    <position name="{name}_servo" joint="{name}" kp="{}" kv="{}" forcerange="{} {}"{ctrl}/>"#,
            n(gains.kp),
            n(gains.kv),
            n(-gains.torque_limit),
            n(gains.torque_limit)
        );
    }
}

/// One `<inertial>` line at indentation `pad`: the centre of mass (m, body frame), the
/// mass (kg) and the inertia about the centre of mass (kg·m²) as MJCF's `fullinertia`
/// (xx yy zz xy xz yz).
pub(super) fn inertial_element(s: &mut String, pad: &str, inertial: &crate::model::Inertial) {
    let t = inertial.inertia_com();
    let _ = writeln!(
        s,
        r#"{pad}<inertial pos="{}" mass="{}" fullinertia="{} {} {} {} {} {}"/>"#,
        v3(inertial.com().into()),
        n(inertial.mass()),
        n(t[(0, 0)]),
        n(t[(1, 1)]),
        n(t[(2, 2)]),
        n(t[(0, 1)]),
        n(t[(0, 2)]),
        n(t[(1, 2)])
    );
}
