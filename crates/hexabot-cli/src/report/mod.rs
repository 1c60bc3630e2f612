//! What several commands print: one rendering of each shared result, as JSON (serde) and
//! as text, so the commands and the 3D view cannot drift apart.
//!
//! - `singularity.rs`: a configuration's singularity classification (`jacobian`,
//!   `singularity --q`, the view's `/api/fk`);
//! - `body_pose.rs`: the legs that cannot take a body pose (`robot pose`, the robot view);
//! - `view_model.rs`: what the leg's and the robot's model JSON share (poses, three.js).

pub mod body_pose;
pub mod singularity;
pub mod view_model;

/// 4×4 homogeneous matrix as rows, translation converted by `scale` (m → output unit).
pub fn matrix_rows(t: &nalgebra::IsometryMatrix3<f64>, scale: f64) -> Vec<[f64; 4]> {
    let m = t.to_homogeneous();
    (0..4)
        .map(|i| {
            let s = if i < 3 { scale } else { 1.0 };
            [m[(i, 0)], m[(i, 1)], m[(i, 2)], m[(i, 3)] * s]
        })
        .collect()
}
