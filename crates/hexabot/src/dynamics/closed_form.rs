//! Closed-form dynamics of a leg with the report's structure (hip about z0, femur and
//! tibia in one vertical plane, a fixed foot), for the hot paths.
//!
//! With a_i = q_i + θ_i, M(q) does not depend on a1 (turning the whole leg about the
//! vertical hip axis changes no kinetic energy). Body velocities are linear in the sines
//! and cosines of a2 and a2 + a3, so M_00 (the hip) is a fixed combination of the 13
//! functions
//!
//! ```text
//! φ = (1, c2, s2, c23, s23, c2², c2 s2, c23², c23 s23, c2 c23, c2 s23, s2 c23, s2 s23)
//! ```
//!
//! (s² = 1 − c² removes the dependent squares); the hip–knee and hip–ankle couplings
//! M_01, M_02 of u = (1, c2, s2, c23, s23) (the hip axis is perpendicular to the others,
//! so only one factor of the planar motion remains); and the planar block M_11, M_12,
//! M_22, the inertia of the femur–tibia pair about its own axes, of e = (1, c3, s3). The potential
//! energy is a combination of the 15 functions ψ = (1, c1, s1) ⊗ (1, c2, s2, c23, s23)
//! (the centres of mass are linear in those, gravity is any fixed vector in frame 0).
//! [`ClosedForm::fit`] finds the coefficients once, at model construction, by least
//! squares on CRBA and the potential energy at 40 fixed configurations, and keeps them
//! only if they reproduce those values to rounding (otherwise the model has no closed
//! form and the recursive algorithms run). Then, with the bases' derivatives in closed
//! form:
//!
//! ```text
//! M_ij = Σ_k C_ijk b_k (b = φ, u or e)    g_i = ∂V/∂a_i = Σ_k P_k ∂ψ_k/∂a_i
//! (C q̇)_i = Σ_jk (∂M_ij/∂a_k − ½ ∂M_jk/∂a_i) q̇_j q̇_k   (Christoffel symbols)
//! ```
//!
//! Tests check every term against the recursive algorithms on a twin model without the
//! structure (`tests/dynamics.rs`).

use super::crba::crba_with;
use super::energy::potential_energy;
use super::multibody::Multibody;
use crate::trig::sin_cos3;
use nalgebra::{DMatrix, Matrix3, Vector3};

const NM: usize = 13;
const NV: usize = 15;
/// Configurations used by the fit (more than the 15 unknowns per entry).
const FIT_SAMPLES: usize = 40;
/// Largest residual of the fit, relative to the largest fitted value: rounding only.
const FIT_RTOL: f64 = 1e-11;

/// Coefficients of M(q) and V(q) on the bases φ and ψ (SI), and the joint offsets.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ClosedForm {
    /// M_00 on φ, kg·m² (armature included).
    m00: [f64; NM],
    /// M_01, M_02 on u = (1, c2, s2, c23, s23).
    m0k: [[f64; 5]; 2],
    /// M_11, M_12, M_22 on e = (1, c3, s3).
    mkl: [[f64; 3]; 3],
    /// V on ψ, J.
    v: [f64; NV],
    /// θ offsets of the three joints, rad.
    offsets: [f64; 3],
}

/// Sines and cosines of a1, a2, a2 + a3.
#[derive(Debug, Clone, Copy)]
struct Angles {
    c1: f64,
    s1: f64,
    c2: f64,
    s2: f64,
    c3: f64,
    s3: f64,
    c23: f64,
    s23: f64,
}

impl Angles {
    #[inline(always)]
    fn of(q: &Vector3<f64>, offsets: &[f64; 3]) -> Self {
        let (s, c) = sin_cos3([q.x + offsets[0], q.y + offsets[1], q.z + offsets[2]]);
        Angles {
            c1: c[0],
            s1: s[0],
            c2: c[1],
            s2: s[1],
            c3: c[2],
            s3: s[2],
            c23: c[1] * c[2] - s[1] * s[2],
            s23: s[1] * c[2] + c[1] * s[2],
        }
    }

    /// φ and its derivatives with respect to a2 and a3.
    #[inline(always)]
    fn phi(&self) -> ([f64; NM], [f64; NM], [f64; NM]) {
        let Angles { c2, s2, c23, s23, .. } = *self;
        let phi = [
            1.0,
            c2,
            s2,
            c23,
            s23,
            c2 * c2,
            c2 * s2,
            c23 * c23,
            c23 * s23,
            c2 * c23,
            c2 * s23,
            s2 * c23,
            s2 * s23,
        ];
        // d/da3 acts on c23, s23 only: c23' = −s23, s23' = c23
        let d3 = [
            0.0,
            0.0,
            0.0,
            -s23,
            c23,
            0.0,
            0.0,
            -2.0 * c23 * s23,
            c23 * c23 - s23 * s23,
            -c2 * s23,
            c2 * c23,
            -s2 * s23,
            s2 * c23,
        ];
        // d/da2 = ∂/∂(c2, s2) part + d/da3 part
        let d2 = [
            0.0,
            -s2,
            c2,
            d3[3],
            d3[4],
            -2.0 * c2 * s2,
            c2 * c2 - s2 * s2,
            d3[7],
            d3[8],
            -s2 * c23 + d3[9],
            -s2 * s23 + d3[10],
            c2 * c23 + d3[11],
            c2 * s23 + d3[12],
        ];
        (phi, d2, d3)
    }

    /// u = (1, c2, s2, c23, s23) and its derivatives with respect to a2, a3.
    #[inline(always)]
    fn u(&self) -> ([f64; 5], [f64; 5], [f64; 5]) {
        let Angles { c2, s2, c23, s23, .. } = *self;
        (
            [1.0, c2, s2, c23, s23],
            [0.0, -s2, c2, -s23, c23],
            [0.0, 0.0, 0.0, -s23, c23],
        )
    }

    /// e = (1, c3, s3) and its derivative with respect to a3 (it does not depend on a2).
    #[inline(always)]
    fn e(&self) -> ([f64; 3], [f64; 3]) {
        let Angles { c3, s3, .. } = *self;
        ([1.0, c3, s3], [0.0, -s3, c3])
    }

    /// ψ = (1, c1, s1) ⊗ (1, c2, s2, c23, s23), and ∂ψ/∂a1, ∂ψ/∂a2, ∂ψ/∂a3.
    #[inline(always)]
    fn psi(&self) -> [[f64; NV]; 4] {
        let Angles {
            c1,
            s1,
            c2,
            s2,
            c23,
            s23,
            ..
        } = *self;
        let u = [1.0, c2, s2, c23, s23];
        let du2 = [0.0, -s2, c2, -s23, c23];
        let du3 = [0.0, 0.0, 0.0, -s23, c23];
        let w = [1.0, c1, s1];
        let dw1 = [0.0, -s1, c1];
        let mut out = [[0.0; NV]; 4];
        for a in 0..3 {
            for b in 0..5 {
                let k = a * 5 + b;
                out[0][k] = w[a] * u[b];
                out[1][k] = dw1[a] * u[b];
                out[2][k] = w[a] * du2[b];
                out[3][k] = w[a] * du3[b];
            }
        }
        out
    }
}

#[inline(always)]
fn dot<const K: usize>(a: &[f64; K], b: &[f64; K]) -> f64 {
    let mut s = 0.0;
    for k in 0..K {
        s += a[k] * b[k];
    }
    s
}

/// Least squares `A x = b` for every column of `b`; `None` unless the fit is exact to
/// rounding relative to `scale` (the largest value of the whole fitted quantity).
fn fit_columns(a: &DMatrix<f64>, b: &DMatrix<f64>, scale: f64) -> Option<DMatrix<f64>> {
    let svd = a.clone().svd(true, true);
    let x = svd.solve(b, 1e-12).ok()?;
    let residual = (a * &x - b).abs().max();
    let scale = scale.max(f64::MIN_POSITIVE);
    (residual <= FIT_RTOL * scale).then_some(x)
}

impl ClosedForm {
    /// Fit the coefficients for a 3-joint model with the report's structure (`offsets` its
    /// θ's); `None` if the model's M or V are not reproduced to rounding.
    pub fn fit(mb: &Multibody<3>, offsets: [f64; 3]) -> Option<Self> {
        // deterministic, well spread configurations (golden-ratio sequence)
        let qs: Vec<Vector3<f64>> = (0..FIT_SAMPLES)
            .map(|k| {
                let f = |m: f64| ((k as f64 + 0.5) * m).fract() * std::f64::consts::TAU - std::f64::consts::PI;
                Vector3::new(
                    f(0.618_033_988_749_895),
                    f(0.754_877_666_246_693),
                    f(0.569_840_290_998_053),
                )
            })
            .collect();
        let mut a_phi = DMatrix::zeros(FIT_SAMPLES, NM);
        let mut a_u = DMatrix::zeros(FIT_SAMPLES, 5);
        let mut a_e = DMatrix::zeros(FIT_SAMPLES, 3);
        let mut b_00 = DMatrix::zeros(FIT_SAMPLES, 1);
        let mut b_0k = DMatrix::zeros(FIT_SAMPLES, 2);
        let mut b_kl = DMatrix::zeros(FIT_SAMPLES, 3);
        let mut a_v = DMatrix::zeros(FIT_SAMPLES, NV);
        let mut b_v = DMatrix::zeros(FIT_SAMPLES, 1);
        for (r, q) in qs.iter().enumerate() {
            let ang = Angles::of(q, &offsets);
            let (phi, _, _) = ang.phi();
            let (u, _, _) = ang.u();
            let (e, _) = ang.e();
            let psi = ang.psi()[0];
            let m = crba_with(mb, &mb.joint_transforms(q));
            b_00[(r, 0)] = m[(0, 0)];
            b_0k[(r, 0)] = m[(0, 1)];
            b_0k[(r, 1)] = m[(0, 2)];
            b_kl[(r, 0)] = m[(1, 1)];
            b_kl[(r, 1)] = m[(1, 2)];
            b_kl[(r, 2)] = m[(2, 2)];
            for k in 0..NM {
                a_phi[(r, k)] = phi[k];
            }
            for k in 0..5 {
                a_u[(r, k)] = u[k];
            }
            for k in 0..3 {
                a_e[(r, k)] = e[k];
            }
            for k in 0..NV {
                a_v[(r, k)] = psi[k];
            }
            b_v[(r, 0)] = potential_energy(mb, q);
        }
        let m_scale = b_00.abs().max().max(b_0k.abs().max()).max(b_kl.abs().max());
        let x00 = fit_columns(&a_phi, &b_00, m_scale)?;
        let x0k = fit_columns(&a_u, &b_0k, m_scale)?;
        let xkl = fit_columns(&a_e, &b_kl, m_scale)?;
        let xv = fit_columns(&a_v, &b_v, b_v.abs().max())?;
        let m00 = std::array::from_fn(|k| x00[(k, 0)]);
        let m0k = std::array::from_fn(|c| std::array::from_fn(|k| x0k[(k, c)]));
        let mkl = std::array::from_fn(|c| std::array::from_fn(|k| xkl[(k, c)]));
        let v = std::array::from_fn(|k| xv[(k, 0)]);
        Some(ClosedForm {
            m00,
            m0k,
            mkl,
            v,
            offsets,
        })
    }

    #[inline(always)]
    fn sym(u: [f64; 6]) -> Matrix3<f64> {
        Matrix3::new(u[0], u[1], u[2], u[1], u[3], u[4], u[2], u[4], u[5])
    }

    /// M(q), kg·m² (armature included).
    #[inline]
    pub fn mass_matrix(&self, q: &Vector3<f64>) -> Matrix3<f64> {
        self.mass_of(&Angles::of(q, &self.offsets))
    }

    #[inline(always)]
    fn mass_of(&self, ang: &Angles) -> Matrix3<f64> {
        let (phi, _, _) = ang.phi();
        let (u, _, _) = ang.u();
        let (e, _) = ang.e();
        Self::sym([
            dot(&self.m00, &phi),
            dot(&self.m0k[0], &u),
            dot(&self.m0k[1], &u),
            dot(&self.mkl[0], &e),
            dot(&self.mkl[1], &e),
            dot(&self.mkl[2], &e),
        ])
    }

    /// M(q), C(q, q̇) q̇ and g(q) from one evaluation of the trigonometry (kg·m², N·m).
    ///
    /// ```
    /// use hexabot::dynamics::{crba, Multibody};
    /// use nalgebra::Vector3;
    /// let mb = Multibody::<3>::new(&hexabot::LegModel::seed_default()).unwrap();
    /// let cf = mb.closed_form().expect("the default leg has the report's structure");
    /// let q = Vector3::new(0.3, 0.5, -1.7);
    /// let (m, _c, _g) = cf.terms(&q, &Vector3::zeros());
    /// let recursive = crba(&mb.recursive_only(), &q);
    /// assert!((m - recursive).abs().max() < 1e-15);
    /// ```
    #[inline]
    pub fn terms(&self, q: &Vector3<f64>, qd: &Vector3<f64>) -> (Matrix3<f64>, Vector3<f64>, Vector3<f64>) {
        let ang = Angles::of(q, &self.offsets);
        let (phi, p2, p3) = ang.phi();
        let (u, u2, u3) = ang.u();
        let (e, e3) = ang.e();
        let (k0, k1) = (&self.m0k[0], &self.m0k[1]);
        let (l0, l1, l2) = (&self.mkl[0], &self.mkl[1], &self.mkl[2]);
        // M and ∂M/∂a2, ∂M/∂a3 (∂M/∂a1 = 0; the knee–ankle block does not depend on a2)
        let mu = [
            dot(&self.m00, &phi),
            dot(k0, &u),
            dot(k1, &u),
            dot(l0, &e),
            dot(l1, &e),
            dot(l2, &e),
        ];
        let d2u = [dot(&self.m00, &p2), dot(k0, &u2), dot(k1, &u2), 0.0, 0.0, 0.0];
        let d3u = [
            dot(&self.m00, &p3),
            dot(k0, &u3),
            dot(k1, &u3),
            dot(l0, &e3),
            dot(l1, &e3),
            dot(l2, &e3),
        ];
        let (m, dm2, dm3) = (Self::sym(mu), Self::sym(d2u), Self::sym(d3u));
        // (C q̇)_i = (Ṁ q̇)_i − ½ q̇ᵀ (∂M/∂a_i) q̇,  Ṁ = ∂M/∂a2 q̇2 + ∂M/∂a3 q̇3
        let mdot_qd = (dm2 * qd.y + dm3 * qd.z) * qd;
        let c = mdot_qd - Vector3::new(0.0, 0.5 * qd.dot(&(dm2 * qd)), 0.5 * qd.dot(&(dm3 * qd)));
        (m, c, self.gravity_of(&ang))
    }

    /// Kinetic energy ½ q̇ᵀ M q̇ (J) and potential energy V (J).
    #[inline]
    pub fn energies(&self, q: &Vector3<f64>, qd: &Vector3<f64>) -> (f64, f64) {
        let ang = Angles::of(q, &self.offsets);
        let m = self.mass_of(&ang);
        (0.5 * qd.dot(&(m * qd)), dot(&self.v, &ang.psi()[0]))
    }

    /// Solve M x = b for the symmetric positive definite 3×3 M by its adjugate (one
    /// division); `None` if det M is not positive.
    #[inline(always)]
    pub fn solve(m: &Matrix3<f64>, b: &Vector3<f64>) -> Option<Vector3<f64>> {
        let (a, bb, c, d, e, f) = (m[(0, 0)], m[(0, 1)], m[(0, 2)], m[(1, 1)], m[(1, 2)], m[(2, 2)]);
        // cofactors of [[a, bb, c], [bb, d, e], [c, e, f]]
        let (k00, k01, k02) = (d * f - e * e, c * e - bb * f, bb * e - c * d);
        let (k11, k12, k22) = (a * f - c * c, bb * c - a * e, a * d - bb * bb);
        let det = a * k00 + bb * k01 + c * k02;
        if det.is_nan() || det <= 0.0 {
            return None;
        }
        let inv = 1.0 / det;
        Some(Vector3::new(
            (k00 * b.x + k01 * b.y + k02 * b.z) * inv,
            (k01 * b.x + k11 * b.y + k12 * b.z) * inv,
            (k02 * b.x + k12 * b.y + k22 * b.z) * inv,
        ))
    }

    /// g(q), N·m.
    #[inline]
    pub fn gravity(&self, q: &Vector3<f64>) -> Vector3<f64> {
        self.gravity_of(&Angles::of(q, &self.offsets))
    }

    /// g = ∂V/∂a with V = Σ_ab P_ab w_a u_b, w = (1, c1, s1), u = (1, c2, s2, c23, s23):
    /// sum over a first (t_b = Σ_a P_ab w_a), then against u's derivatives.
    #[inline(always)]
    fn gravity_of(&self, ang: &Angles) -> Vector3<f64> {
        let Angles {
            c1,
            s1,
            c2,
            s2,
            c23,
            s23,
            ..
        } = *ang;
        let p = &self.v;
        let (mut t, mut t1) = ([0.0; 5], [0.0; 5]);
        for b in 0..5 {
            t[b] = p[b] + c1 * p[5 + b] + s1 * p[10 + b];
            t1[b] = -s1 * p[5 + b] + c1 * p[10 + b];
        }
        let u = [1.0, c2, s2, c23, s23];
        let g1 = t1[0] * u[0] + t1[1] * u[1] + t1[2] * u[2] + t1[3] * u[3] + t1[4] * u[4];
        let g3 = -t[3] * s23 + t[4] * c23;
        let g2 = -t[1] * s2 + t[2] * c2 + g3;
        Vector3::new(g1, g2, g3)
    }
}
