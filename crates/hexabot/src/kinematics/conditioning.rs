//! Cheap conditioning measures of the report's leg Jacobian: its singular values from
//! the structure, and the gradient of det J, without an SVD.
//!
//! For the report's leg the first column of J, rho·(−s1, c1, 0), is the foot's velocity
//! when the hip turns: it is horizontal and perpendicular to the leg's vertical plane,
//! which holds the other two columns (the femur and tibia move the foot in that plane).
//! So JᵀJ is block diagonal: one singular value is |rho| and the other two are those of
//! the 2×2 planar block, from the closed form of a symmetric 2×2 eigenproblem:
//! λ = tr/2 ± sqrt((tr/2)² − det), with the smaller taken as det/λ_max for accuracy.
//!
//! det J = −L2·L3·sin a3·rho (conventions.md), so its gradient is
//! ∂det/∂q1 = 0, ∂det/∂q2 = −L2 L3 s3 ∂rho/∂q2 = L2 L3 s3 (L2 s2 + L3 s23),
//! ∂det/∂q3 = −L2 L3 (c3 rho − s3 L3 s23).

use crate::kernels::trig::sin_cos3;
use crate::math;
use crate::LegGeometry;
use nalgebra::{Matrix3, Vector3};

/// Singular values (largest first) of a position Jacobian `j` of the report's leg
/// (as from [`LegGeometry::foot_and_jacobian`]), m/rad. Uses the orthogonality of the
/// hip column to the other two (module docs); not valid for an arbitrary 3×3 matrix.
///
/// ```
/// use nalgebra::Vector3;
/// let g = hexabot::LegGeometry::new(0.02, 0.05, 0.09, 0.14);
/// let j = g.position_jacobian(&Vector3::new(0.3, 0.4, -1.2));
/// let s = hexabot::kinematics::conditioning::leg_singular_values(&j);
/// let svd = j.svd(false, false).singular_values;
/// assert!((s[2] - svd.min()).abs() < 1e-12);
/// ```
#[inline]
pub fn leg_singular_values(j: &Matrix3<f64>) -> [f64; 3] {
    let hip = j.column(0).norm(); // |rho|
    let (a, b) = (j.column(1), j.column(2));
    let (g11, g12, g22) = (a.dot(&a), a.dot(&b), b.dot(&b));
    let half_tr = 0.5 * (g11 + g22);
    let det = (g11 * g22 - g12 * g12).max(0.0);
    let lmax = half_tr + math::sqrt((half_tr * half_tr - det).max(0.0));
    let lmin = if lmax > 0.0 { det / lmax } else { 0.0 };
    let (p, q) = (math::sqrt(lmax), math::sqrt(lmin));
    // Sort the three: p ≥ q, hip anywhere.
    if hip >= p {
        [hip, p, q]
    } else if hip >= q {
        [p, hip, q]
    } else {
        [p, q, hip]
    }
}

/// The smallest singular value of a position Jacobian `j` of the report's leg, m/rad:
/// the same closed form as [`leg_singular_values`] with two square roots instead of four
/// (the hot path of the simulation records it every step).
///
/// ```
/// use nalgebra::Vector3;
/// let g = hexabot::LegGeometry::new(0.02, 0.05, 0.09, 0.14);
/// let j = g.position_jacobian(&Vector3::new(0.3, 0.4, -1.2));
/// let s = hexabot::kinematics::conditioning::leg_singular_values(&j);
/// assert!((hexabot::kinematics::conditioning::leg_sigma_min(&j) - s[2]).abs() < 1e-15);
/// ```
#[inline]
pub fn leg_sigma_min(j: &Matrix3<f64>) -> f64 {
    let hip2 = j.column(0).norm_squared(); // rho²
    let (a, b) = (j.column(1), j.column(2));
    let (g11, g12, g22) = (a.dot(&a), a.dot(&b), b.dot(&b));
    let half_tr = 0.5 * (g11 + g22);
    let det = (g11 * g22 - g12 * g12).max(0.0);
    let lmax = half_tr + math::sqrt((half_tr * half_tr - det).max(0.0));
    let lmin = if lmax > 0.0 { det / lmax } else { 0.0 };
    math::sqrt(hip2.min(lmin))
}

/// Gradient of det J with respect to q, m³/rad (closed form of the module docs).
///
/// ```
/// use nalgebra::Vector3;
/// let g = hexabot::LegGeometry::new(0.02, 0.05, 0.09, 0.14);
/// let q = Vector3::new(0.1, 0.3, -1.0);
/// let h = 1e-6;
/// let fd = (g.det_jacobian(&(q + Vector3::z() * h)) - g.det_jacobian(&(q - Vector3::z() * h))) / (2.0 * h);
/// assert!((hexabot::kinematics::conditioning::det_gradient(&g, &q).z - fd).abs() < 1e-9);
/// ```
pub fn det_gradient(g: &LegGeometry, q: &Vector3<f64>) -> Vector3<f64> {
    let (s, c) = sin_cos3([q.x + g.offsets[0], q.y + g.offsets[1], q.z + g.offsets[2]]);
    let (s2, c2, s3, c3) = (s[1], c[1], s[2], c[2]);
    let s23 = s2 * c3 + c2 * s3;
    let c23 = c2 * c3 - s2 * s3;
    let rho = g.l1 + g.l2 * c2 + g.l3 * c23;
    let k = g.l2 * g.l3;
    Vector3::new(
        0.0,
        k * s3 * (g.l2 * s2 + g.l3 * s23),
        -k * (c3 * rho - s3 * g.l3 * s23),
    )
}
