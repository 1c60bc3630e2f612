//! MJCF export of the six-legged robot: the body on a free joint, six legs at their
//! mounts, 18 position servos, a floor with friction, a standing keyframe.

use super::mjcf::{assets, chain, header, quat, servos};
use super::xml::{n, v3, xml_attr, xml_comment};
use super::{ExportError, RobotExport, TORSIONAL_ROLLING_FRICTION};
use crate::hexapod::mass::{body_box, body_inertial};
use crate::hexapod::HexapodModel;
use alloc::{format, string::String, vec, vec::Vec};
use core::fmt::Write as _;
use nalgebra::Vector3;

/// The MJCF text of the robot.
///
/// - `body` (the body frame, on a `freejoint` named `root`) with the body's own inertial
///   ([`body_inertial`]) and its box; under it, for each leg `<id>_base` at its mount
///   (`body_from_leg_base`) and the leg's chain of bodies, joints, inertials and geometry
///   with every name prefixed `<id>_` (`lf_coxa`, the servo `lf_coxa_servo`, the foot
///   sphere `lf_foot`, the site `lf_coxa_origin`, …);
/// - gravity: the legs' (frame 0) turned into the body frame, level standing (all six
///   must agree);
/// - a floor plane at z = 0 (`floor`); contacts only in explicit pairs: each foot and the
///   body with the floor, and with [`RobotExport::link_contacts`] every link too, of
///   friction μ, [`TORSIONAL_ROLLING_FRICTION`], time constant [`CONTACT_TIME_CONSTANT`];
/// - the keyframe `standing`: the body level at the standing height plus the foot
///   sphere's radius (the feet's lowest points on the floor), the standing joint angles,
///   and the servos holding them.
///
/// Refused: a gain or μ out of range, a moving link without mass and inertia, legs whose
/// gravities disagree.
pub fn robot_mjcf(model: &HexapodModel, options: &RobotExport) -> Result<String, ExportError> {
    options.validate()?;
    let gravity = robot_gravity(model)?;
    for leg in model.legs().0.iter() {
        let zeros = vec![0.0; leg.model.dof()];
        crate::dynamics::terms(&leg.model, &zeros, &zeros).map_err(ExportError::Dynamics)?;
    }
    let lift = model
        .legs()
        .0
        .iter()
        .map(|leg| super::geometry::foot_radius(&leg.model))
        .fold(0.0, f64::max);
    let height = model.body_height() + lift;
    let body = body_inertial(model);
    let (extents, centre) = body_box(model.body());
    let mut s = String::new();
    let _ = writeln!(
        s,
        "<!-- {}: the six-legged robot, exported by hexabot; SI units (m, rad, kg, kg·m²).\n     Body frame: x forward, y left, z up, on a free joint; each leg's bodies are its DH frames.\n     Each servo: force = clip(kp·(ctrl − q) − kv·q̇, forcerange). Load the keyframe 'standing'. -->",
        xml_comment(model.name())
    );
    let _ = writeln!(s, r#"<mujoco model="{}">"#, xml_attr(model.name()));
    header(&mut s);
    let _ = writeln!(
        s,
        r#"  <option gravity="{}" timestep="0.001" integrator="implicitfast"/>"#,
        v3(gravity.into())
    );
    assets(&mut s, true);
    let _ = writeln!(s, "  <worldbody>");
    let _ = writeln!(
        s,
        r#"    <light name="sun" pos="0 0 3" dir="0 0 -1" directional="true"/>"#
    );
    let _ = writeln!(
        s,
        r#"    <geom name="floor" type="plane" size="0 0 0.05" material="hexabot_floor"/>"#
    );
    let _ = writeln!(s, r#"    <body name="body" pos="0 0 {}">"#, n(height));
    let _ = writeln!(s, r#"      <freejoint name="root"/>"#);
    super::mjcf::inertial_element(&mut s, "      ", &body);
    let _ = writeln!(
        s,
        r#"      <geom name="body" type="box" size="{}" pos="{}" material="hexabot_body"/>"#,
        v3((extents / 2.0).into()),
        v3(centre.into())
    );
    let _ = writeln!(s, r#"      <site name="body_origin" pos="0 0 0" size="0.004"/>"#);
    for (id, leg) in model.legs().iter() {
        let p = leg.body_from_leg_base.translation.vector;
        let _ = writeln!(
            s,
            r#"      <body name="{id}_base" pos="{}" quat="{}">"#,
            v3(p.into()),
            quat(leg.body_from_leg_base.rotation.matrix())
        );
        let _ = writeln!(s, r#"        <site name="{id}_base_origin" pos="0 0 0" size="0.002"/>"#);
        chain(&mut s, &leg.model, &format!("{id}_"), 4);
        let _ = writeln!(s, "      </body>");
    }
    let _ = writeln!(s, "    </body>");
    let _ = writeln!(s, "  </worldbody>");
    // contacts: the feet and the body with the floor, optionally every link
    let [torsion, roll1, roll2] = TORSIONAL_ROLLING_FRICTION;
    let mu = n(options.friction);
    let friction = format!("{mu} {mu} {} {} {}", n(torsion), n(roll1), n(roll2));
    let _ = writeln!(s, "  <contact>");
    let mut pair = |geom: &str| {
        let _ = writeln!(
            s,
            r#"    <pair name="{geom}_floor" geom1="{geom}" geom2="floor" condim="3" solref="{} 1" friction="{friction}"/>"#,
            n(CONTACT_TIME_CONSTANT)
        );
    };
    for (id, _) in model.legs().iter() {
        pair(&xml_attr(&format!("{id}_foot")));
    }
    pair("body");
    if options.link_contacts {
        for (id, leg) in model.legs().iter() {
            for (i, f) in leg.model.frames().iter().enumerate() {
                if super::geometry::link_shape(&leg.model, i).is_some() {
                    pair(&xml_attr(&format!("{id}_{}_link", f.name)));
                }
            }
        }
    }
    let _ = writeln!(s, "  </contact>");
    let _ = writeln!(s, "  <actuator>");
    for (id, leg) in model.legs().iter() {
        servos(&mut s, &leg.model, &format!("{id}_"), &options.servo);
    }
    let _ = writeln!(s, "  </actuator>");
    let standing = model.standing_state();
    let q: Vec<String> = standing.q.0.iter().flat_map(|q| q.iter().map(|v| n(*v))).collect();
    let q = q.join(" ");
    let _ = writeln!(s, "  <keyframe>");
    let _ = writeln!(
        s,
        r#"    <key name="standing" qpos="0 0 {} 1 0 0 0 {q}" ctrl="{q}"/>"#,
        n(height)
    );
    let _ = writeln!(s, "  </keyframe>");
    let _ = writeln!(s, "</mujoco>");
    Ok(s)
}

/// The contacts' time constant, s (MJCF `solref="0.004 1"`, critically damped): four
/// 1 ms steps, the least MuJoCo advises (≥ 2 steps) with a margin. MuJoCo's default, 20 ms,
/// is soft for a 1.5 kg robot on 7.5 mm feet: it lets each foot sink ~8 mm, its whole
/// radius, into the floor; at 4 ms ~0.5 mm.
pub const CONTACT_TIME_CONSTANT: f64 = 0.004;

/// Largest difference between two legs' gravities in the body frame that still counts
/// as one gravity, m/s²: rounding of the mount rotations, far below any real difference.
const GRAVITY_AGREEMENT: f64 = 1e-9;

/// The robot's gravity in the body frame (level standing, so also the world's): each
/// leg's gravity (its frame 0) turned by its mount; all six must agree.
pub(super) fn robot_gravity(model: &HexapodModel) -> Result<Vector3<f64>, ExportError> {
    let per_leg = model
        .legs()
        .map(|_, leg| leg.body_from_leg_base.rotation * leg.model.gravity());
    let first = per_leg.0[0];
    for (id, g) in per_leg.iter() {
        if (g - first).amax() > GRAVITY_AGREEMENT {
            return Err(ExportError::GravityDisagrees {
                leg: id.short(),
                gravity: (*g).into(),
                first: first.into(),
            });
        }
    }
    Ok(first)
}
