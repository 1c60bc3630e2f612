//! Swing paths: how a foot travels through the air from lift-off to touch-down.
//!
//! A swing goes from `start` to `end` (both on the ground, world frame, m) over the swing
//! progress s ∈ [0, 1], rising to `height` above the straight line between them. Each
//! path is `p(s) = start + u(s)·(end − start) + w(s)·height·ẑ` with (`docs/conventions.md`,
//! "Swing paths"):
//!
//! | path | u(s) (along the step) | w(s) (up) |
//! |---|---|---|
//! | half-ellipse (the seed's "elliptic path") | (1 − cos πs) / 2 | sin πs |
//! | cubic Bézier, controls P0, P0 + 4h/3·ẑ, P1 + 4h/3·ẑ, P1 | 3s² − 2s³ | 4 s (1 − s) |
//! | cycloid | s − sin(2πs) / 2π | (1 − cos 2πs) / 2 |
//!
//! The half-ellipse is the point (a cos θ, h sin θ), θ = π(1 − s), of an ellipse with
//! semi-axes a = |end − start| / 2 and h about the step's middle: the foot lifts and lands
//! vertically. The Bézier and the cycloid leave and land with zero horizontal velocity;
//! the cycloid also with zero vertical velocity (a soft touch-down).

use crate::kernels::trig::sin_cos;
use core::f64::consts::PI;
use nalgebra::Vector3;

/// The shape of a swing.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum SwingPath {
    /// Half an ellipse over the step (the seed report's elliptic foot path).
    #[default]
    Ellipse,
    /// Cubic Bézier with both inner control points 4/3·height above the ends.
    Bezier,
    /// Cycloid: a rolling circle's point; zero velocity at both ends.
    Cycloid,
}

impl SwingPath {
    /// All paths.
    pub const ALL: [SwingPath; 3] = [SwingPath::Ellipse, SwingPath::Bezier, SwingPath::Cycloid];

    /// `ellipse`, `bezier`, `cycloid`.
    pub fn as_str(self) -> &'static str {
        match self {
            SwingPath::Ellipse => "ellipse",
            SwingPath::Bezier => "bezier",
            SwingPath::Cycloid => "cycloid",
        }
    }

    /// The profile (u, w) at progress s and its derivatives (du/ds, dw/ds).
    ///
    /// ```
    /// use hexabot::hexapod::swing::SwingPath;
    /// for path in SwingPath::ALL {
    ///     let ((u0, w0), _) = path.profile(0.0);
    ///     let ((u1, w1), _) = path.profile(1.0);
    ///     let ((_, wm), _) = path.profile(0.5);
    ///     assert!(u0.abs() < 1e-15 && w0.abs() < 1e-15);
    ///     assert!((u1 - 1.0).abs() < 1e-15 && w1.abs() < 1e-15);
    ///     assert!((wm - 1.0).abs() < 1e-15); // apex at mid-swing
    /// }
    /// ```
    #[inline]
    pub fn profile(self, s: f64) -> ((f64, f64), (f64, f64)) {
        let s = s.clamp(0.0, 1.0);
        match self {
            SwingPath::Ellipse => {
                let (sn, cs) = sin_cos(PI * s);
                (((1.0 - cs) / 2.0, sn), (PI * sn / 2.0, PI * cs))
            }
            SwingPath::Bezier => (
                (3.0 * s * s - 2.0 * s * s * s, 4.0 * s * (1.0 - s)),
                (6.0 * s * (1.0 - s), 4.0 - 8.0 * s),
            ),
            SwingPath::Cycloid => {
                let (sn, cs) = sin_cos(2.0 * PI * s);
                ((s - sn / (2.0 * PI), (1.0 - cs) / 2.0), (1.0 - cs, PI * sn))
            }
        }
    }

    /// Foot position (m) and velocity with respect to s (m per unit progress) at swing
    /// progress `s` from `start` to `end`, `height` m above the straight step.
    ///
    /// ```
    /// use hexabot::hexapod::swing::SwingPath;
    /// use nalgebra::Vector3;
    /// let (a, b) = (Vector3::new(0.0, 0.0, 0.0), Vector3::new(0.06, 0.0, 0.0));
    /// let (p, _) = SwingPath::Ellipse.point(&a, &b, 0.03, 0.5);
    /// assert!((p - Vector3::new(0.03, 0.0, 0.03)).norm() < 1e-15);
    /// ```
    #[inline]
    pub fn point(self, start: &Vector3<f64>, end: &Vector3<f64>, height: f64, s: f64) -> (Vector3<f64>, Vector3<f64>) {
        let ((u, w), (du, dw)) = self.profile(s);
        let step = end - start;
        let up = Vector3::z() * height;
        (start + step * u + up * w, step * du + up * dw)
    }
}
