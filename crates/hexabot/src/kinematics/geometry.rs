//! Closed forms for the report's three-revolute leg (hip q1, knee q2, ankle q3).
//!
//! With a_i = q_i + theta_i (joint value plus the row's theta offset), c_i = cos a_i,
//! s_i = sin a_i, c23 = cos(a2 + a3), s23 = sin(a2 + a3):
//!
//! ```text
//! rho  = L1 + L2 c2 + L3 c23                    foot's distance from the coxa axis
//! foot = (c1 rho, s1 rho, r0 + L2 s2 + L3 s23)  (report, section 4: P_x, P_y, P_z)
//! R_4^0 = [[c1 c23, -c1 s23,  s1],
//!          [s1 c23, -s1 s23, -c1],              (the report prints -s1 c23 here: erratum)
//!          [  s23,     c23,    0]]
//! det J = -L2 L3 s3 rho
//! ```
//!
//! `docs/conventions.md` derives these and lists the report's errata.

use crate::kernels::dispatch::dispatch_serial;
use crate::kernels::trig::{sin_cos4_near, sin_cos_lanes};
use nalgebra::{IsometryMatrix3, Matrix3, Rotation3, Translation3, Vector3};

/// Lengths (m) and joint offsets (rad) of a leg with the report's structure.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LegGeometry {
    /// Height of the femur joint's plane above frame 0 along z0, m (r0).
    pub r0: f64,
    /// Coxa length, m (L1).
    pub l1: f64,
    /// Femur length, m (L2).
    pub l2: f64,
    /// Tibia length, m (L3).
    pub l3: f64,
    /// theta offsets of the three joints, rad (zero in the report).
    pub offsets: [f64; 3],
}

/// What resolved-rate control needs at one configuration, from one evaluation of
/// the trigonometry ([`LegGeometry::kinematics`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Kinematics {
    /// Foot position in frame 0, m.
    pub foot: Vector3<f64>,
    /// Position Jacobian ∂foot/∂q in frame 0, m/rad.
    pub jacobian: Matrix3<f64>,
    /// det J, m³: `jacobian.determinant()` (the same bits as calling it on the matrix).
    pub det: f64,
}

/// The trigonometry of one configuration, kept so that configurations near it can take
/// theirs by angle addition ([`LegGeometry::kinematics_anchored`],
/// [`LegGeometry::kinematics_near`]): the four angles a1, a2, a3, a2 + a3 (rad) and their
/// sines and cosines.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrigAnchor {
    angles: [f64; 4],
    sin: [f64; 4],
    cos: [f64; 4],
}

/// How far [`LegGeometry::kinematics_near`]'s sines and cosines may lie from those of
/// [`LegGeometry::kinematics`] at the same q, absolute: the angle-addition kernel is
/// within 2 ε of the sine and cosine of the exact sum of the anchor's angle and δ given
/// the anchor's values (`kernels::trig`, tested), the anchor's own values carry the fast
/// path's 2 ulp (≤ 2 ε for values ≤ 1), δ = a − a₀ is formed with one rounding (≤ ε·|δ|
/// ≤ ε/16), and the full evaluation it is compared with is within 2 ulp too:
/// 2 + 2 + 1/16 + 2 < 8 ε. The foot, J and det J then differ by at most a few lengths
/// times this (`tests/fast_path.rs`, `near_kinematics_are_the_full_ones_to_the_bound`).
pub const NEAR_TRIG_ABS_TOL: f64 = 8.0 * f64::EPSILON;

/// The sines and cosines of the anchor's four angles plus the increments `d` (rad), by
/// angle addition; `None` when an increment exceeds 1/16 rad or is not finite.
#[inline(always)]
fn trig_by(anchor: &TrigAnchor, d: [f64; 4]) -> Option<Trig> {
    sin_cos4_near(anchor.sin, anchor.cos, d).map(|(s, c)| Trig::of(&s, &c))
}

/// Sines and cosines a closed form needs, computed once per configuration.
#[derive(Debug, Clone, Copy)]
struct Trig {
    s1: f64,
    c1: f64,
    s2: f64,
    c2: f64,
    s3: f64,
    s23: f64,
    c23: f64,
}

impl Trig {
    #[inline(always)]
    fn of(s: &[f64; 4], c: &[f64; 4]) -> Trig {
        Trig {
            s1: s[0],
            c1: c[0],
            s2: s[1],
            c2: c[1],
            s3: s[2],
            s23: s[3],
            c23: c[3],
        }
    }
}

/// Define a closed form `fn name(&self, q: &Vector3<f64>) -> Ret` from a body that uses the
/// sines and cosines `t` of the configuration, run through [`dispatch`] so that the four
/// trigonometric lanes share one register and the whole closed form stays in registers.
macro_rules! closed_form {
    ($(#[$doc:meta])* pub fn $name:ident(&self, q) -> $ret:ty { |$g:ident, $t:ident| $body:expr }) => {
        $(#[$doc])*
        #[inline]
        pub fn $name(&self, q: &Vector3<f64>) -> $ret {
            #[inline(always)]
            fn eval($g: &LegGeometry, q: &Vector3<f64>) -> $ret {
                let $t = $g.trig(q);
                $body
            }
            dispatch_serial!(eval(self, q))
        }
    };
}

impl LegGeometry {
    /// The report's structure with zero offsets; lengths in m.
    ///
    /// ```
    /// let g = hexabot::LegGeometry::new(0.02, 0.05, 0.09, 0.14);
    /// assert_eq!(g.max_reach(), 0.28);
    /// ```
    pub fn new(r0: f64, l1: f64, l2: f64, l3: f64) -> Self {
        Self::with_offsets(r0, l1, l2, l3, [0.0; 3])
    }

    /// The report's structure with theta offsets (rad) on the three joints.
    pub fn with_offsets(r0: f64, l1: f64, l2: f64, l3: f64, offsets: [f64; 3]) -> Self {
        LegGeometry {
            r0,
            l1,
            l2,
            l3,
            offsets,
        }
    }

    /// Largest distance of the foot from the coxa axis, |L1| + |L2| + |L3|, m: the largest
    /// |rho| = |L1 + L2 c2 + L3 c23| over all q (L1 + L2 + L3, the leg stretched, when the
    /// lengths are positive). A DH `d` may be negative (the link points along −x), so the
    /// lengths enter by their magnitudes.
    ///
    /// ```
    /// let g = hexabot::LegGeometry::new(0.02, 0.05, -0.09, 0.14);
    /// assert!((g.max_reach() - 0.28).abs() < 1e-15);
    /// ```
    pub fn max_reach(&self) -> f64 {
        self.l1.abs() + self.l2.abs() + self.l3.abs()
    }

    /// An upper bound on ‖J‖_F² (m²/rad²) of the position Jacobian over every configuration,
    /// as computed in floating point: ‖J‖_F² = rho² + (h² + (L2 c2 + L3 c23)²) + L3²
    /// ≤ (|L1| + |L2| + |L3|)² + (|L2| + |L3|)² + L3², with a relative margin of 1e-6
    /// for rounding (the sines and cosines are within a few ulp of [−1, 1]).
    ///
    /// ```
    /// use nalgebra::Vector3;
    /// let g = hexabot::LegGeometry::new(0.02, 0.05, 0.09, 0.14);
    /// let j = g.position_jacobian(&Vector3::new(0.0, 0.0, 0.0)); // stretched: the largest
    /// assert!(j.norm_squared() <= g.jacobian_norm_squared_bound());
    /// ```
    #[inline]
    pub fn jacobian_norm_squared_bound(&self) -> f64 {
        let (l1, l2, l3) = (self.l1.abs(), self.l2.abs(), self.l3.abs());
        let reach = l1 + l2 + l3;
        let femur = l2 + l3;
        (reach * reach + femur * femur + l3 * l3) * (1.0 + 1e-6)
    }

    /// Range of the foot's distance from the femur joint, `[||L2| − |L3||, |L2| + |L3|]`,
    /// m: the femur and tibia are two links of lengths |L2| and |L3| (a DH `d` may be
    /// negative), the foot nearest at the knee folded and farthest at it stretched.
    ///
    /// ```
    /// let g = hexabot::LegGeometry::new(0.02, 0.05, -0.09, 0.14);
    /// let (near, far) = g.femur_reach();
    /// assert!((near - 0.05).abs() < 1e-15 && (far - 0.23).abs() < 1e-15);
    /// ```
    pub fn femur_reach(&self) -> (f64, f64) {
        let (femur, tibia) = (self.l2.abs(), self.l3.abs());
        ((femur - tibia).abs(), femur + tibia)
    }

    /// The angles a1, a2, a3 and a2 + a3 (rad): the four trigonometric lanes.
    #[inline(always)]
    fn angles(&self, q: &Vector3<f64>) -> [f64; 4] {
        let (a1, a2, a3) = (q.x + self.offsets[0], q.y + self.offsets[1], q.z + self.offsets[2]);
        // sin/cos of a2 + a3 directly: a lane of its own is free and shortens the chain
        [a1, a2, a3, a2 + a3]
    }

    /// The sines and cosines of a1, a2, a3 and a2 + a3, four lanes side by side (`trig.rs`).
    #[inline(always)]
    fn trig(&self, q: &Vector3<f64>) -> Trig {
        let (s, c) = sin_cos_lanes(self.angles(q));
        Trig::of(&s, &c)
    }

    #[inline(always)]
    fn rho_of(&self, t: &Trig) -> f64 {
        self.l1 + self.l2 * t.c2 + self.l3 * t.c23 // foot's distance from the coxa axis
    }

    #[inline(always)]
    fn foot_of(&self, t: &Trig) -> Vector3<f64> {
        let rho = self.rho_of(t);
        Vector3::new(t.c1 * rho, t.s1 * rho, self.r0 + self.l2 * t.s2 + self.l3 * t.s23)
    }

    #[inline(always)]
    fn jacobian_of(&self, t: &Trig) -> Matrix3<f64> {
        let rho = self.rho_of(t);
        let h = self.l2 * t.s2 + self.l3 * t.s23; // foot height above the femur joint
        let l3s23 = self.l3 * t.s23;
        let l3c23 = self.l3 * t.c23;
        #[rustfmt::skip]
        let j = Matrix3::new(
            -t.s1 * rho, -t.c1 * h, -t.c1 * l3s23,
             t.c1 * rho, -t.s1 * h, -t.s1 * l3s23,
             0.0,        self.l2 * t.c2 + l3c23, l3c23,
        );
        j
    }

    #[inline(always)]
    fn foot_transform_of(&self, t: &Trig) -> IsometryMatrix3<f64> {
        let p = self.foot_of(t);
        #[rustfmt::skip]
        let rot = Matrix3::new(
            t.c1 * t.c23, -t.c1 * t.s23,  t.s1,
            t.s1 * t.c23, -t.s1 * t.s23, -t.c1,
            t.s23,         t.c23,         0.0,
        );
        IsometryMatrix3::from_parts(Translation3::from(p), Rotation3::from_matrix_unchecked(rot))
    }

    closed_form! {
        /// Foot position in frame 0, m.
        ///
        /// ```
        /// use nalgebra::Vector3;
        /// let g = hexabot::LegGeometry::new(0.02, 0.05, 0.09, 0.14);
        /// let p = g.foot_position(&Vector3::new(0.0, 0.0, 0.0));
        /// assert!((p - Vector3::new(0.28, 0.0, 0.02)).norm() < 1e-15);
        /// ```
        pub fn foot_position(&self, q) -> Vector3<f64> { |g, t| g.foot_of(&t) }
    }

    closed_form! {
        /// Foot position Jacobian ∂foot/∂q in frame 0, m/rad (report, section 4).
        pub fn position_jacobian(&self, q) -> Matrix3<f64> { |g, t| g.jacobian_of(&t) }
    }

    closed_form! {
        /// Foot position (m) and position Jacobian (m/rad) from one evaluation of the trigonometry.
        pub fn foot_and_jacobian(&self, q) -> (Vector3<f64>, Matrix3<f64>) {
            |g, t| (g.foot_of(&t), g.jacobian_of(&t))
        }
    }

    closed_form! {
        /// Foot (m), J (m/rad) and det J (m³) from one evaluation of the trigonometry, in
        /// registers: the simulation's hot path. det is computed from the matrix exactly as
        /// `J.determinant()` would (same bits).
        ///
        /// ```
        /// use nalgebra::Vector3;
        /// let g = hexabot::LegGeometry::new(0.02, 0.05, 0.09, 0.14);
        /// let q = Vector3::new(0.5, 0.35, -1.9);
        /// let k = g.kinematics(&q);
        /// assert_eq!(k.det, k.jacobian.determinant());
        /// assert!((k.det - g.det_jacobian(&q)).abs() < 1e-15);
        /// ```
        pub fn kinematics(&self, q) -> Kinematics { |g, t| g.kinematics_of(&t) }
    }

    /// Foot, J and det J at `q` without a dispatch of its own, for callers already inside
    /// [`dispatch`] (inlined there, so foot, J and det J stay in registers): the same bits
    /// as `kinematics`.
    #[inline(always)]
    pub(crate) fn kinematics_inline(&self, q: &Vector3<f64>) -> Kinematics {
        self.kinematics_of(&self.trig(q))
    }

    /// [`kinematics`](Self::kinematics) at `q` (the same bits) and its trigonometry, for
    /// evaluations near `q` by [`kinematics_near`](Self::kinematics_near).
    #[inline]
    pub fn kinematics_anchored(&self, q: &Vector3<f64>) -> (Kinematics, TrigAnchor) {
        dispatch_serial!(self.kinematics_anchored_inline(q))
    }

    /// [`kinematics_anchored`](Self::kinematics_anchored) inside the caller's dispatch.
    #[inline(always)]
    pub(crate) fn kinematics_anchored_inline(&self, q: &Vector3<f64>) -> (Kinematics, TrigAnchor) {
        let angles = self.angles(q);
        let (sin, cos) = sin_cos_lanes(angles);
        let anchor = TrigAnchor { angles, sin, cos };
        (self.kinematics_of(&Trig::of(&sin, &cos)), anchor)
    }

    /// Foot (m), J (m/rad) and det J (m³) at `q` (rad) near the configuration of `anchor`
    /// (from [`kinematics_anchored`](Self::kinematics_anchored)), the sines and cosines
    /// by angle addition from the anchor's: sin(a₀ + δ) = sin a₀ + (cos a₀ sin δ +
    /// sin a₀ (cos δ − 1)), and likewise the cosine, with δ = a − a₀ and sin δ, cos δ − 1
    /// by short series, no range reduction (for RK4's stages, whose q is the step's plus
    /// a small increment). Within [`NEAR_TRIG_ABS_TOL`] of the full evaluation's sines and
    /// cosines; when an angle has moved more than 1/16 rad from the anchor's (or is not
    /// finite) it is [`kinematics`](Self::kinematics), the same bits.
    ///
    /// ```
    /// use nalgebra::Vector3;
    /// let g = hexabot::LegGeometry::new(0.02, 0.05, 0.09, 0.14);
    /// let q0 = Vector3::new(0.5, 0.35, -1.9);
    /// let (k0, anchor) = g.kinematics_anchored(&q0);
    /// assert_eq!(k0, g.kinematics(&q0));
    /// let q = q0 + Vector3::new(1e-3, -2e-3, 5e-4);
    /// let (near, full) = (g.kinematics_near(&q, &anchor), g.kinematics(&q));
    /// // a few lengths times the trigonometric tolerance
    /// let tol = 4.0 * g.max_reach() * hexabot::kinematics::geometry::NEAR_TRIG_ABS_TOL;
    /// assert!((near.foot - full.foot).amax() <= tol);
    /// assert!((near.jacobian - full.jacobian).amax() <= tol);
    /// let far = q0 + Vector3::new(0.1, 0.0, 0.0); // beyond 1/16 rad: the full evaluation
    /// assert_eq!(g.kinematics_near(&far, &anchor), g.kinematics(&far));
    /// ```
    #[inline]
    pub fn kinematics_near(&self, q: &Vector3<f64>, anchor: &TrigAnchor) -> Kinematics {
        dispatch_serial!(self.kinematics_near_inline(q, anchor))
    }

    /// [`kinematics_near`](Self::kinematics_near) inside the caller's dispatch.
    #[inline(always)]
    pub(crate) fn kinematics_near_inline(&self, q: &Vector3<f64>, anchor: &TrigAnchor) -> Kinematics {
        match self.trig_near(q, anchor) {
            Some(t) => self.kinematics_of(&t),
            None => self.kinematics_inline(q),
        }
    }

    /// [`kinematics_near`](Self::kinematics_near) at `q` = the anchor's joints + `delta`
    /// (rad), the angle-addition increments taken as `delta` itself instead of as
    /// differences of angles: for RK4's stages, whose joints are the step's plus a slope
    /// times a time (`q` is that sum rounded, so the two differ by its rounding, ≤ ε·|q|
    /// per angle). Within [`NEAR_TRIG_ABS_TOL`] of the full evaluation's sines and cosines
    /// of the anchor's angles plus `delta`; when an increment exceeds 1/16 rad (or is not
    /// finite) it is [`kinematics`](Self::kinematics) at `q`, the same bits.
    ///
    /// ```
    /// use nalgebra::Vector3;
    /// let g = hexabot::LegGeometry::new(0.02, 0.05, 0.09, 0.14);
    /// let q0 = Vector3::new(0.5, 0.35, -1.9);
    /// let (_, anchor) = g.kinematics_anchored(&q0);
    /// let delta = Vector3::new(1e-3, -2e-3, 5e-4);
    /// let q = q0 + delta;
    /// let (by, full) = (g.kinematics_near_by(&q, &delta, &anchor), g.kinematics(&q));
    /// // a few lengths times the trigonometric tolerance, plus q's rounding
    /// let tol = 4.0 * g.max_reach() * (hexabot::kinematics::geometry::NEAR_TRIG_ABS_TOL + f64::EPSILON * 2.0);
    /// assert!((by.foot - full.foot).amax() <= tol);
    /// assert!((by.jacobian - full.jacobian).amax() <= tol);
    /// let far = Vector3::new(0.1, 0.0, 0.0); // beyond 1/16 rad: the full evaluation
    /// assert_eq!(g.kinematics_near_by(&(q0 + far), &far, &anchor), g.kinematics(&(q0 + far)));
    /// ```
    #[inline]
    pub fn kinematics_near_by(&self, q: &Vector3<f64>, delta: &Vector3<f64>, anchor: &TrigAnchor) -> Kinematics {
        dispatch_serial!(self.kinematics_near_by_inline(q, delta, anchor))
    }

    /// [`kinematics_near_by`](Self::kinematics_near_by) inside the caller's dispatch.
    #[inline(always)]
    pub(crate) fn kinematics_near_by_inline(
        &self,
        q: &Vector3<f64>,
        delta: &Vector3<f64>,
        anchor: &TrigAnchor,
    ) -> Kinematics {
        let d = [delta.x, delta.y, delta.z, delta.y + delta.z];
        match trig_by(anchor, d) {
            Some(t) => self.kinematics_of(&t),
            None => self.kinematics_inline(q),
        }
    }

    /// The sines and cosines at `q` by angle addition from `anchor`; `None` when an angle
    /// has moved more than 1/16 rad from the anchor's, or is not finite.
    #[inline(always)]
    fn trig_near(&self, q: &Vector3<f64>, anchor: &TrigAnchor) -> Option<Trig> {
        let a = self.angles(q);
        trig_by(anchor, core::array::from_fn(|k| a[k] - anchor.angles[k]))
    }

    /// [`kinematics_near`](Self::kinematics_near) from `anchor`, inside the caller's
    /// dispatch; when an angle has moved more than 1/16 rad from the anchor's (or is not
    /// finite), the full evaluation at `q`, which becomes the anchor. For a loop whose
    /// joints move a little at a time (the walk's legs): its evaluations stay within
    /// [`NEAR_TRIG_ABS_TOL`] of the full ones while it evaluates the trigonometry in full
    /// once per 1/16 rad of motion.
    #[inline(always)]
    pub(crate) fn kinematics_near_reanchored_inline(&self, q: &Vector3<f64>, anchor: &mut TrigAnchor) -> Kinematics {
        match self.trig_near(q, anchor) {
            Some(t) => self.kinematics_of(&t),
            None => {
                let (k, fresh) = self.kinematics_anchored_inline(q);
                *anchor = fresh;
                k
            }
        }
    }

    #[inline(always)]
    fn kinematics_of(&self, t: &Trig) -> Kinematics {
        let jacobian = self.jacobian_of(t);
        Kinematics {
            foot: self.foot_of(t),
            jacobian,
            det: jacobian.determinant(),
        }
    }

    closed_form! {
        /// det J = −L2·L3·sin a3·rho, m³ (factorized form; `docs/conventions.md`).
        ///
        /// ```
        /// use nalgebra::Vector3;
        /// let g = hexabot::LegGeometry::new(0.02, 0.05, 0.09, 0.14);
        /// assert_eq!(g.det_jacobian(&Vector3::new(0.3, 0.2, 0.0)), 0.0); // knee stretched
        /// ```
        pub fn det_jacobian(&self, q) -> f64 { |g, t| -g.l2 * g.l3 * t.s3 * g.rho_of(&t) }
    }

    closed_form! {
        /// Foot's signed distance from the coxa axis, rho = L1 + L2 c2 + L3 c23, m.
        pub fn rho(&self, q) -> f64 { |g, t| g.rho_of(&t) }
    }

    closed_form! {
        /// T_4^0: the foot frame's pose in frame 0 (closed form, with the `T[2,2]` erratum fixed).
        pub fn foot_transform(&self, q) -> IsometryMatrix3<f64> { |g, t| g.foot_transform_of(&t) }
    }
}
