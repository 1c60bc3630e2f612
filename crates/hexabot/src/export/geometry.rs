//! What each exported link looks like and collides with, from the model's own numbers.
//!
//! - A link whose inertial was given as a uniform box ([`Inertial::solid_box_shape`],
//!   the leg files' `box = [x, y, z]`) is that box, at its centre, axes of its frame.
//! - A link with an inertia tensor but no box, or without an inertial, is a capsule
//!   (MJCF) or cylinder (URDF) from its frame's origin to the next frame's origin, of
//!   radius [`SEGMENT_RADIUS_RATIO`] × its length; a link of zero length shows nothing.
//! - The last frame (the foot point) carries a sphere centred on it, of radius half the
//!   smaller cross-section extent (y, z) of the last link's box, else [`FOOT_RADIUS`].
//! - The body of the robot is the box of its outline's bounding rectangle and thickness.
//!
//! [`Inertial::solid_box_shape`]: crate::model::Inertial::solid_box_shape

use super::xml::origin;
use crate::model::LegModel;
use nalgebra::{Matrix3, Rotation3, Vector3};

/// A segment link's radius as a fraction of its length: a slender strut, seen but thin.
pub const SEGMENT_RADIUS_RATIO: f64 = 0.05;

/// The foot sphere's radius when the last link has no box, m (a hobby robot's rubber tip).
pub const FOOT_RADIUS: f64 = 0.010;

/// One link's shape in its own frame (m).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) enum LinkShape {
    /// A box of these full extents centred at `centre`, axes of the frame.
    Box {
        /// Full extents along x, y, z, m.
        extents: Vector3<f64>,
        /// Centre, m.
        centre: Vector3<f64>,
    },
    /// A capsule (cylinder in URDF) from `from` to `to` of this radius, m.
    Segment {
        /// One end (the frame's origin), m.
        from: Vector3<f64>,
        /// The other end (the next frame's origin), m.
        to: Vector3<f64>,
        /// Radius, m.
        radius: f64,
    },
}

impl LinkShape {
    /// The centre of the shape and the rotation that takes its local z axis (a cylinder's
    /// axis) to the frame's: identity for a box.
    pub(super) fn pose(&self) -> (Vector3<f64>, Matrix3<f64>) {
        match *self {
            LinkShape::Box { centre, .. } => (centre, Matrix3::identity()),
            LinkShape::Segment { from, to, .. } => {
                let d = to - from;
                let rot = Rotation3::rotation_between(&Vector3::z(), &d)
                    .unwrap_or_else(|| Rotation3::from_axis_angle(&Vector3::x_axis(), core::f64::consts::PI));
                ((from + to) / 2.0, *rot.matrix())
            }
        }
    }
}

/// The shape of the link of frame `i` (0-based row index), if it has any extent.
pub(super) fn link_shape(model: &LegModel, i: usize) -> Option<LinkShape> {
    let f = &model.frames()[i];
    if let Some(b) = f.inertial.and_then(|inertial| inertial.solid_box_shape()) {
        if b.extents.iter().all(|&e| e > 0.0) {
            return Some(LinkShape::Box {
                extents: b.extents,
                centre: b.centre,
            });
        }
    }
    let next = model.frames().get(i + 1)?;
    let (to, _) = origin(next);
    let to = Vector3::from(to);
    let length = to.norm();
    (length > 0.0).then(|| LinkShape::Segment {
        from: Vector3::zeros(),
        to,
        radius: SEGMENT_RADIUS_RATIO * length,
    })
}

/// The foot sphere's radius, m (see the module's text).
pub(super) fn foot_radius(model: &LegModel) -> f64 {
    let frames = model.frames();
    let last_link = frames.len().checked_sub(2).map(|i| &frames[i]);
    match last_link.and_then(|f| f.inertial).and_then(|i| i.solid_box_shape()) {
        Some(b) if b.extents.y > 0.0 && b.extents.z > 0.0 => b.extents.y.min(b.extents.z) / 2.0,
        _ => FOOT_RADIUS,
    }
}

/// The colours (RGBA) of the exports' materials, named `hexabot_<name>`.
pub(super) const MATERIALS: [(&str, [f64; 4]); 5] = [
    ("body", [0.25, 0.32, 0.42, 1.0]),
    ("link_a", [0.90, 0.55, 0.15, 1.0]),
    ("link_b", [0.85, 0.85, 0.82, 1.0]),
    ("link_c", [0.20, 0.55, 0.80, 1.0]),
    ("foot", [0.10, 0.10, 0.10, 1.0]),
];

/// The material of the link of row `i`: the three link colours in turn.
pub(super) fn link_material(i: usize) -> &'static str {
    ["hexabot_link_a", "hexabot_link_b", "hexabot_link_c"][i % 3]
}
