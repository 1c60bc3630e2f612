//! Ground settling: how the robot rests on flat ground for given joint angles.
//!
//! With the 18 joint angles fixed, the feet are fixed in the body frame (`f_i`, FK through
//! the mounts) and so is the centre of mass `c`. The robot rests on a plane that touches
//! three or more feet with every other foot above it — a face of the feet's convex hull —
//! and is statically stable there when `c`, projected along the plane's normal, lies inside
//! the polygon of the feet on it (the support polygon's margin > 0, [`SupportPolygon`]).
//!
//! [`settle`] tries every plane through three feet (twenty triples): the normal `n` (body
//! frame) is oriented towards the body (`n·ẑ > 0`, the body above its feet) and the plane
//! kept when no foot lies more than [`CONTACT_TOL`] under it and `c` is above it. The
//! feet within [`CONTACT_TOL`] of it are the contact set; `c` and those feet, in the
//! plane's own coordinates, give the margin. Of the stable planes the one nearest the
//! body's level (largest `n·ẑ`, the lowest feet seen from a level body) is the resting
//! one. The body's pose then turns `n` onto the world's vertical, R = Rz(yaw)·Ry(pitch)·
//! Rx(roll) with roll = atan2(n_y, n_z), pitch = atan2(−n_x, √(n_y² + n_z²)) (so
//! Ry(pitch)·Rx(roll)·n = ẑ), and lifts it until the contact feet are at z = 0; the
//! heading (yaw) and the body's x, y are the caller's, since flat ground does not fix them.
//!
//! No stable plane: the robot tips ([`SettleError::Tips`]), over the edge of the nearest-
//! level plane's support polygon that the centre of mass falls beyond, towards the side
//! named in the body frame.

use crate::hexapod::body_trajectory::PlanarPose;
use crate::hexapod::robot::{HexapodModel, LegId, PerLeg};
use crate::hexapod::support_polygon::SupportPolygon;
use crate::math;
use alloc::{string::String, vec::Vec};
use nalgebra::{IsometryMatrix3, Point3, Rotation3, Translation3, Vector2, Vector3};
use thiserror::Error;

/// How far from the resting plane (m) a foot still counts as on the ground: 1e-9 m, far
/// above the rounding of feet computed by FK (~1e-16 m) and far below any physical gap.
pub const CONTACT_TOL: f64 = 1e-9;

/// How the robot rests on the ground.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Settled {
    /// The body's pose in the world with the contact feet on the ground (z = 0), m.
    pub world_from_body: IsometryMatrix3<f64>,
    /// The feet on the ground (three or more).
    pub contact: PerLeg<bool>,
    /// Static stability margin of the centre of mass in the contact feet's polygon, m (> 0).
    pub margin: f64,
    /// Roll of the body (about its x), rad.
    pub roll: f64,
    /// Pitch of the body (about its y, positive nose down), rad.
    pub pitch: f64,
    /// Height of the body frame's origin above the ground, m.
    pub height: f64,
}

/// Why the robot does not rest on the ground.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum SettleError {
    /// No plane through three feet has every other foot above it and the body above it
    /// (fewer than three feet below the body, or all in a line).
    #[error("no three feet span a plane under the body: the robot cannot stand on them")]
    NoSupport,
    /// Every resting plane leaves the centre of mass outside its support polygon: the
    /// robot tips over.
    #[error("the robot tips over towards its {side} (the centre of mass is {distance:.4} m outside the support of {legs})", legs = describe(.legs))]
    Tips {
        /// The side it falls to, in the body frame: `front`, `front left`, `left`, …
        side: &'static str,
        /// Direction it falls to in the body's x-y plane, rad (0 forward, π/2 left).
        direction: f64,
        /// How far outside the support polygon the centre of mass is, m (> 0).
        distance: f64,
        /// The feet of the nearest-level plane it tips from.
        legs: PerLeg<bool>,
    },
}

fn describe(legs: &PerLeg<bool>) -> String {
    let names: Vec<&str> = legs.iter().filter(|(_, &c)| c).map(|(id, _)| id.short()).collect();
    names.join(", ")
}

/// The side of the body a direction (rad, 0 forward, π/2 left) points to, in eighths.
fn side_of(direction: f64) -> &'static str {
    const SIDES: [&str; 8] = [
        "front",
        "front left",
        "left",
        "rear left",
        "rear",
        "rear right",
        "right",
        "front right",
    ];
    let eighth = math::rem_euclid(math::round(direction / core::f64::consts::FRAC_PI_4), 8.0) as usize;
    SIDES[eighth.min(7)]
}

/// One plane through three feet under the body.
struct Plane {
    normal: Vector3<f64>,
    point: Vector3<f64>,
    contact: PerLeg<bool>,
    /// Margin of the centre of mass (m) and its direction out of the polygon (plane
    /// coordinates mapped to the body frame) when outside.
    margin: f64,
    outward: Vector3<f64>,
}

/// How the robot with joint angles `q` (rad, [`LegId`] order) rests on flat ground, the
/// body's x, y and heading taken from `place` (module documentation): the pose, the feet
/// on the ground and the margin, or why it does not rest.
///
/// ```
/// use hexabot::hexapod::settle::settle;
/// let robot = hexabot::HexapodModel::default_robot();
/// let standing = robot.standing_state();
/// let rest = settle(&robot, &standing.q, &Default::default()).unwrap();
/// assert!((rest.height - robot.body_height()).abs() < 1e-12); // all six feet down, level
/// assert!(rest.contact.0.iter().all(|&c| c) && rest.roll.abs() < 1e-12);
/// ```
pub fn settle(model: &HexapodModel, q: &PerLeg<Vector3<f64>>, place: &PlanarPose) -> Result<Settled, SettleError> {
    let feet = model
        .legs()
        .map(|id, leg| (leg.body_from_leg_base * Point3::from(leg.geometry.foot_position(&q[id]))).coords);
    let com = model.body().com_in_body;
    let mut best_stable: Option<Plane> = None;
    let mut best_any: Option<Plane> = None;
    for i in 0..6 {
        for j in i + 1..6 {
            for k in j + 1..6 {
                let Some(plane) = plane_through(&feet, &com, [i, j, k]) else {
                    continue;
                };
                let slot = if plane.margin > 0.0 {
                    &mut best_stable
                } else {
                    &mut best_any
                };
                if slot.as_ref().is_none_or(|b| plane.normal.z > b.normal.z) {
                    *slot = Some(plane);
                }
            }
        }
    }
    let Some(rest) = best_stable else {
        let plane = best_any.ok_or(SettleError::NoSupport)?;
        let direction = math::atan2(plane.outward.y, plane.outward.x);
        return Err(SettleError::Tips {
            side: side_of(direction),
            direction,
            distance: -plane.margin,
            legs: plane.contact,
        });
    };
    let n = rest.normal;
    let roll = math::atan2(n.y, n.z);
    let pitch = math::atan2(-n.x, math::hypot(n.y, n.z));
    let rotation = Rotation3::from_euler_angles(roll, pitch, place.yaw);
    let height = -(rotation * rest.point).z;
    Ok(Settled {
        world_from_body: IsometryMatrix3::from_parts(Translation3::new(place.x, place.y, height), rotation),
        contact: rest.contact,
        margin: rest.margin,
        roll,
        pitch,
        height,
    })
}

/// The plane through feet `idx` if it lies under the body with no foot below it.
fn plane_through(feet: &PerLeg<Vector3<f64>>, com: &Vector3<f64>, idx: [usize; 3]) -> Option<Plane> {
    let [a, b, c] = idx.map(|i| feet.0[i]);
    let cross = (b - a).cross(&(c - a));
    let len = cross.norm();
    if len.is_nan() || len <= 1e-12 {
        return None; // collinear (or coincident) feet
    }
    // Towards the body: the body's z points up from its feet.
    let normal = if cross.z >= 0.0 { cross / len } else { -cross / len };
    if normal.z <= 0.0 || normal.dot(&(com - a)) <= 0.0 {
        return None;
    }
    let height = |p: &Vector3<f64>| normal.dot(&(p - a));
    if feet.0.iter().any(|f| height(f) < -CONTACT_TOL) {
        return None;
    }
    let contact = PerLeg::from_fn(|id: LegId| height(&feet[id]).abs() <= CONTACT_TOL);
    // Plane coordinates: u along a → b, v = n × u.
    let u = (b - a).normalize();
    let v = normal.cross(&u);
    let in_plane = |p: &Vector3<f64>| Vector2::new(u.dot(&(p - a)), v.dot(&(p - a)));
    let mut pts = [Vector2::zeros(); 6];
    let mut n = 0;
    for (id, &on) in contact.iter() {
        if on {
            pts[n] = in_plane(&feet[id]);
            n += 1;
        }
    }
    let polygon = SupportPolygon::hull(&pts[..n]);
    let c2 = in_plane(com);
    let margin = polygon.margin(&c2)?;
    // Outward: from the polygon's centroid towards the centre of mass, back in the body.
    let centroid = pts[..n].iter().sum::<Vector2<f64>>() / n as f64;
    let out2 = c2 - centroid;
    Some(Plane {
        normal,
        point: a,
        contact,
        margin,
        outward: u * out2.x + v * out2.y,
    })
}
