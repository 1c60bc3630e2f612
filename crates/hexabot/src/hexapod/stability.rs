//! The static stability of a robot for a given contact set: the support polygon of the
//! feet in contact (world x-y), the centre of mass projected on the ground, and the
//! margin, the projection's signed distance to the polygon's boundary
//! ([`SupportPolygon::margin`], `docs/conventions.md`, "Stability margin").
//!
//! [`support_margin`] is the one law, from feet and centre of mass already in the world
//! (the walk's tick calls it with the feet it has just computed); [`static_margin`] takes
//! them from a robot state. Neither allocates.

use crate::hexapod::robot::{feet_in_world, HexapodModel, HexapodState, LegId, PerLeg};
use crate::hexapod::support_polygon::SupportPolygon;
use nalgebra::{Point3, Vector2, Vector3};

/// The support polygon, the projected centre of mass and the margin, m.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StaticStability {
    /// Convex hull of the feet in contact, world x-y, m.
    pub support: SupportPolygon,
    /// The centre of mass projected on the ground, world x-y, m.
    pub com_xy: Vector2<f64>,
    /// Signed distance of `com_xy` to the polygon's boundary, m (positive inside); `None`
    /// with no foot in contact.
    pub margin: Option<f64>,
}

/// The static stability of the feet flagged in `contact` ([`LegId`] order kept) with the
/// centre of mass at `com_in_world`, all in the world frame, m.
///
/// ```
/// use hexabot::hexapod::stability::support_margin;
/// use hexabot::PerLeg;
/// use nalgebra::Vector3;
/// let feet = PerLeg([
///     Vector3::new(1.0, 1.0, 0.0), Vector3::new(-1.0, 1.0, 0.0), Vector3::new(-1.0, -1.0, 0.0),
///     Vector3::new(1.0, -1.0, 0.0), Vector3::new(9.0, 9.0, 0.5), Vector3::new(9.0, -9.0, 0.5),
/// ]);
/// let contact = PerLeg([true, true, true, true, false, false]);
/// let s = support_margin(&feet, &contact, &Vector3::new(0.5, 0.0, 0.3));
/// assert!((s.margin.unwrap() - 0.5).abs() < 1e-15); // 0.5 m from the edge x = 1
/// ```
#[inline]
pub fn support_margin(
    feet_in_world: &PerLeg<Vector3<f64>>,
    contact: &PerLeg<bool>,
    com_in_world: &Vector3<f64>,
) -> StaticStability {
    let mut stance_xy = [Vector2::zeros(); 6];
    let mut n = 0;
    for id in LegId::ALL {
        if contact[id] {
            stance_xy[n] = feet_in_world[id].xy();
            n += 1;
        }
    }
    let support = SupportPolygon::hull(&stance_xy[..n]);
    let com_xy = com_in_world.xy();
    StaticStability {
        support,
        com_xy,
        margin: support.margin(&com_xy),
    }
}

/// The static stability of a robot state for the contact set `contact`: the feet by
/// [`feet_in_world`], the centre of mass through the body's pose.
///
/// ```
/// use hexabot::hexapod::stability::static_margin;
/// let robot = hexabot::HexapodModel::default_robot();
/// let all = hexabot::PerLeg([true; 6]);
/// assert!(static_margin(&robot, &robot.standing_state(), &all).margin.unwrap() > 0.0);
/// ```
pub fn static_margin(model: &HexapodModel, state: &HexapodState, contact: &PerLeg<bool>) -> StaticStability {
    let feet = feet_in_world(model, state);
    let com = (state.world_from_body * Point3::from(model.body().com_in_body)).coords;
    support_margin(&feet, contact, &com)
}
