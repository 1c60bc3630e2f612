//! The seed leg as a `k::Chain` (the `k` crate, openrr), a peer for benchmarks and tests.
//!
//! k has URDF-like joints: each node has a fixed origin transform, then its joint's
//! motion. A modified-DH row `RotX(α)·TransX(d)·RotZ(θ + q)·TransZ(r)` becomes an origin
//! `RotX(α)·TransX(d)·RotZ(θ)·TransZ(r)` followed by a rotation q about z (rotation and
//! translation along the same axis commute); a prismatic row the same origin then a slide
//! along z; a fixed row the origin alone. Built here from k's own nalgebra (0.30), not from
//! hexabot's DH code, so comparisons are between independent implementations.

use k::nalgebra as kna;

/// One row: (name, joint kind "revolute" | "prismatic" | "fixed", d, alpha, r, theta), SI.
pub type Row<'a> = (&'a str, &'a str, f64, f64, f64, f64);

/// The seed leg: r0 = 20 mm, L1 = 50 mm, L2 = 90 mm, L3 = 140 mm (m, rad).
pub const SEED_ROWS: [Row<'static>; 4] = [
    ("coxa", "revolute", 0.0, 0.0, 0.020, 0.0),
    ("femur", "revolute", 0.050, std::f64::consts::FRAC_PI_2, 0.0, 0.0),
    ("tibia", "revolute", 0.090, 0.0, 0.0, 0.0),
    ("foot", "fixed", 0.140, 0.0, 0.0, 0.0),
];

/// A serial `k` chain of the given rows; its end is the last row's frame.
pub fn k_chain(rows: &[Row]) -> k::SerialChain<f64> {
    let mut nodes: Vec<k::Node<f64>> = Vec::new();
    for &(name, kind, d, alpha, r, theta) in rows {
        let origin = kna::Isometry3::rotation(kna::Vector3::x() * alpha)
            * kna::Translation3::new(d, 0.0, 0.0)
            * kna::Isometry3::rotation(kna::Vector3::z() * theta)
            * kna::Translation3::new(0.0, 0.0, r);
        let joint_type = match kind {
            "revolute" => k::JointType::Rotational {
                axis: kna::Vector3::z_axis(),
            },
            "prismatic" => k::JointType::Linear {
                axis: kna::Vector3::z_axis(),
            },
            _ => k::JointType::Fixed,
        };
        let node: k::Node<f64> = k::NodeBuilder::new()
            .name(name)
            .translation(origin.translation)
            .rotation(origin.rotation)
            .joint_type(joint_type)
            .finalize()
            .into();
        if let Some(parent) = nodes.last() {
            node.set_parent(parent);
        }
        nodes.push(node);
    }
    let end = nodes.last().expect("at least one row").clone();
    k::SerialChain::from_end(&end)
}

/// Foot position (m) and 3×dof position Jacobian (m/rad), column-major, from k.
#[allow(dead_code)] // the benchmark times the calls itself
pub fn k_foot_and_jacobian(chain: &k::SerialChain<f64>, q: &[f64]) -> ([f64; 3], Vec<f64>) {
    chain.set_joint_positions_unchecked(q);
    chain.update_transforms();
    let p = chain.end_transform().translation.vector;
    let j = k::jacobian(chain);
    let cols = (0..j.ncols())
        .flat_map(|c| (0..3).map(move |r| (r, c)))
        .map(|(r, c)| j[(r, c)])
        .collect();
    ([p.x, p.y, p.z], cols)
}
