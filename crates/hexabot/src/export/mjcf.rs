//! MJCF export of a leg (MuJoCo), with a position servo per joint.

use super::xml::{n, origin, v3, xml_attr, xml_comment};
use super::{ExportError, ServoGains};
use crate::model::{JointKind, LegModel};
use nalgebra::UnitQuaternion;
use std::fmt::Write as _;

/// The MJCF text of the leg: nested bodies (body i is DH frame i) with their joints,
/// inertials and a site at each frame's origin, the leg file's gravity, and one position
/// servo per joint with the given gains.
///
/// Refused: a servo gain out of range, or a moving body without mass and inertia (MuJoCo
/// rejects it; the same check as the dynamics, [`crate::dynamics::terms`]).
pub fn leg_mjcf(model: &LegModel, gains: &ServoGains) -> Result<String, ExportError> {
    gains.validate()?;
    let zeros = vec![0.0; model.dof()];
    crate::dynamics::terms(model, &zeros, &zeros).map_err(ExportError::Dynamics)?;
    let ServoGains {
        kp: stiffness,
        kv: damping,
        torque_limit,
    } = *gains;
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
    Ok(s)
}
