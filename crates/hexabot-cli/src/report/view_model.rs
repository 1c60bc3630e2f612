//! What the leg's and the robot's model JSON share (`/api/model` of `hexabot view`).

use nalgebra::IsometryMatrix3;

/// Version of the vendored three.js (`assets/three/README.md`), sent with the model.
pub const THREE_VERSION: &str = "0.170.0";

/// 12 numbers of a pose: origin (metres × `scale`, the output unit) then rotation rows.
pub fn pose12(t: &IsometryMatrix3<f64>, scale: f64) -> [f64; 12] {
    let o = t.translation.vector * scale;
    let r = t.rotation.matrix();
    [
        o.x,
        o.y,
        o.z,
        r[(0, 0)],
        r[(0, 1)],
        r[(0, 2)],
        r[(1, 0)],
        r[(1, 1)],
        r[(1, 2)],
        r[(2, 0)],
        r[(2, 1)],
        r[(2, 2)],
    ]
}
