//! Closed-form dynamics of a leg with the report's structure (hip about z0, femur and
//! tibia in one vertical plane, a fixed foot), for the hot paths. SI throughout: angles
//! in rad, M in kg·m², torques in N·m, energies in J.
//!
//! With a_i = q_i + θ_i, M(q) does not depend on a1 (turning the whole leg about the
//! vertical hip axis changes no kinetic energy). Body velocities are linear in the sines
//! and cosines of a2 and a2 + a3, so M_HH (the hip's diagonal entry) is a fixed
//! combination of the 13 functions
//!
//! ```text
//! φ = (1, c2, s2, c23, s23, c2², c2 s2, c23², c23 s23, c2 c23, c2 s23, s2 c23, s2 s23)
//! ```
//!
//! (s² = 1 − c² removes the dependent squares); the coxa–femur and coxa–tibia couplings
//! M_HK, M_HA of u = (1, c2, s2, c23, s23) (the hip axis is perpendicular to the others,
//! so only one factor of the planar motion remains); and the planar block M_KK, M_KA,
//! M_AA, the inertia of the femur–tibia pair about its own axes, of e = (1, c3, s3). The
//! potential energy is a combination of the 15 functions ψ = (1, c1, s1) ⊗ u (the centres
//! of mass are linear in u, gravity is any fixed vector in frame 0; when gravity lies along
//! the hip axis V depends on u alone, and the fit says so). [`ClosedForm::fit`]
//! finds the coefficients once, at model construction, by least squares on CRBA and the
//! potential energy at 40 fixed configurations, and keeps them only if they reproduce
//! those values to rounding (otherwise the model has no closed form and the recursive
//! algorithms run). The fit also turns the coefficients of M_HH into those of
//! ∂M_HH/∂a2 and ∂M_HH/∂a3 on the same basis (∂φ/∂a is linear in φ), so every derivative
//! is one more dot product. Then, per call:
//!
//! ```text
//! M_ij = Σ_k C_ijk b_k (b = φ, u or e)    g_i = ∂V/∂a_i = Σ_k P_k ∂ψ_k/∂a_i
//! C q̇ = Ṁ q̇ − ½ (q̇ᵀ ∂M/∂a_i q̇)_i     (Christoffel symbols), which with ∂M/∂a1 = 0,
//!       ∂M_KK/∂a2 = ∂M_KA/∂a2 = ∂M_AA/∂a2 = 0 and χ = ∂M_HK/∂a3 − ∂M_HA/∂a2 is
//! (C q̇)_H = Ṁ_HH q̇_H + Ṁ_HK q̇_K + Ṁ_HA q̇_A
//! (C q̇)_K = χ q̇_H q̇_A + (∂M_KK/∂a3 q̇_K + ∂M_KA/∂a3 q̇_A) q̇_A − ½ ∂M_HH/∂a2 q̇_H²
//! (C q̇)_A = −χ q̇_H q̇_K − ½ ∂M_HH/∂a3 q̇_H² − ½ ∂M_KK/∂a3 q̇_K² + ½ ∂M_AA/∂a3 q̇_A²
//! ```
//!
//! (H, K, A: the coxa, femur and tibia joints). Inverse dynamics contracts M q̈ + C q̇ + g directly;
//! forward dynamics solves M q̈ = τ − C q̇ − g by the adjugate (one division). Every
//! evaluation takes its sines and cosines of (a1, a2, a3, a2 + a3) in one call of the
//! four-lane `trig` kernel and runs through the crate's one dispatch
//! (`kernels::dispatch`), like the kinematic closed forms of `geometry.rs`: the same bits
//! on every path.
//!
//! Tests check every term against the recursive algorithms on a twin model without the
//! closed forms (`tests/dynamics.rs`, and this file's unit tests).

use crate::kernels::trig::{madd, sin_cos_lanes};
use crate::math;
use alloc::vec::Vec;
use nalgebra::{DMatrix, Matrix3, Vector3};

const NM: usize = 13;
const NV: usize = 15;
/// Configurations used by the fit (more than the 15 unknowns per entry).
const FIT_SAMPLES: usize = 40;
/// Largest residual of the fit, relative to the largest fitted value: rounding only.
const FIT_RTOL: f64 = 1e-11;

/// Coefficients of M(q) and V(q) on the bases φ, u, e and ψ (SI), and the joint offsets.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ClosedForm {
    /// M_HH, ∂M_HH/∂a2 on φ, kg·m² (armature included).
    hh: [[f64; NM]; 2],
    /// ∂M_HH/∂a3 on the φ entries that depend on a3:
    /// (1, c23, s23, c23², c23 s23, c2 c23, c2 s23, s2 c23, s2 s23).
    hh_a3: [f64; 9],
    /// M_HK, M_HA on u = (1, c2, s2, c23, s23).
    hk: [f64; 5],
    ha: [f64; 5],
    /// M_KK, M_KA, M_AA on e = (1, c3, s3) (armature included).
    kk: [f64; 3],
    ka: [f64; 3],
    aa: [f64; 3],
    /// V on ψ = (1, c1, s1) ⊗ u (index 5a + b), J.
    v: [f64; NV],
    /// V does not depend on a1 (gravity along the hip axis): then the c1, s1 rows of `v`
    /// are exactly zero and g_H = 0 without evaluating them.
    level: bool,
    /// θ offsets of the three joints, rad.
    offsets: [f64; 3],
}

/// Sines and cosines of a1, a2, a3 and a2 + a3 (the last in a lane of its own).
#[derive(Debug, Clone, Copy)]
struct Trig {
    c1: f64,
    s1: f64,
    c2: f64,
    s2: f64,
    c3: f64,
    s3: f64,
    c23: f64,
    s23: f64,
}

impl Trig {
    #[inline(always)]
    fn of(q: &Vector3<f64>, offsets: &[f64; 3]) -> Self {
        let (a2, a3) = (q.y + offsets[1], q.z + offsets[2]);
        let (s, c) = sin_cos_lanes([q.x + offsets[0], a2, a3, a2 + a3]);
        Trig {
            c1: c[0],
            s1: s[0],
            c2: c[1],
            s2: s[1],
            c3: c[2],
            s3: s[2],
            c23: c[3],
            s23: s[3],
        }
    }

    /// φ (see the module).
    #[inline(always)]
    fn phi(&self) -> [f64; NM] {
        let Trig { c2, s2, c23, s23, .. } = *self;
        [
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
        ]
    }

    /// u = (1, c2, s2, c23, s23).
    #[inline(always)]
    fn u(&self) -> [f64; 5] {
        [1.0, self.c2, self.s2, self.c23, self.s23]
    }

    /// ψ = (1, c1, s1) ⊗ u.
    #[inline(always)]
    fn psi(&self) -> [f64; NV] {
        let (u, w) = (self.u(), [1.0, self.c1, self.s1]);
        core::array::from_fn(|k| w[k / 5] * u[k % 5])
    }
}

/// Σ k_i p_i over φ in three short chains (the products arrive after the plain sines).
#[inline(always)]
fn dot_phi(k: &[f64; NM], p: &[f64; NM]) -> f64 {
    let a = madd(k[4], p[4], madd(k[3], p[3], madd(k[2], p[2], madd(k[1], p[1], k[0]))));
    let b = madd(k[8], p[8], madd(k[7], p[7], madd(k[6], p[6], k[5] * p[5])));
    let c = madd(k[12], p[12], madd(k[11], p[11], madd(k[10], p[10], k[9] * p[9])));
    a + (b + c)
}

/// ∂M_HH/∂a3 from its 9 coefficients (`hh_a3`) and φ.
#[inline(always)]
fn dot_phi_a3(k: &[f64; 9], p: &[f64; NM]) -> f64 {
    let a = madd(k[2], p[4], madd(k[1], p[3], k[0]));
    let b = madd(k[4], p[8], madd(k[3], p[7], k[5] * p[9]));
    let c = madd(k[8], p[12], madd(k[7], p[11], k[6] * p[10]));
    a + (b + c)
}

/// M(q) as (HH, HK, HA, KK, KA, AA), kg·m².
type Sym = [f64; 6];

/// M and its nonzero derivatives at one configuration.
#[derive(Debug, Clone, Copy)]
struct MassDerivs {
    m: Sym,
    /// ∂/∂a2 of M_HH, M_HK, M_HA (the planar block does not depend on a2).
    d2: [f64; 3],
    /// ∂/∂a3 of every entry, in `Sym` order.
    d3: Sym,
}

#[inline(always)]
fn sym_matrix(m: &Sym) -> Matrix3<f64> {
    Matrix3::new(m[0], m[1], m[2], m[1], m[3], m[4], m[2], m[4], m[5])
}

/// M x for the symmetric M stored as `Sym`.
#[inline(always)]
fn sym_mul(m: &Sym, x: &Vector3<f64>) -> Vector3<f64> {
    Vector3::new(
        madd(m[0], x.x, madd(m[1], x.y, m[2] * x.z)),
        madd(m[1], x.x, madd(m[3], x.y, m[4] * x.z)),
        madd(m[2], x.x, madd(m[4], x.y, m[5] * x.z)),
    )
}

/// Solve M x = b for a symmetric M by its adjugate (one division); `None` unless det M is
/// positive and the solution finite.
#[inline(always)]
fn sym_solve(m: &Sym, b: &Vector3<f64>) -> Option<Vector3<f64>> {
    let [a, bb, c, d, e, f] = *m;
    // cofactors of [[a, bb, c], [bb, d, e], [c, e, f]]
    let k00 = madd(d, f, -(e * e));
    let k01 = madd(c, e, -(bb * f));
    let k02 = madd(bb, e, -(c * d));
    let k11 = madd(a, f, -(c * c));
    let k12 = madd(bb, c, -(a * e));
    let k22 = madd(a, d, -(bb * bb));
    let det = madd(a, k00, madd(bb, k01, c * k02));
    if det.is_nan() || det <= 0.0 {
        return None;
    }
    let inv = 1.0 / det;
    let x = Vector3::new(
        madd(k00, b.x, madd(k01, b.y, k02 * b.z)) * inv,
        madd(k01, b.x, madd(k11, b.y, k12 * b.z)) * inv,
        madd(k02, b.x, madd(k12, b.y, k22 * b.z)) * inv,
    );
    x.iter().all(|v| v.is_finite()).then_some(x)
}

/// Least squares `A x = b` for every column of `b`, by Householder QR (the bases are well
/// conditioned over the fixed samples, cond(A) ≈ 5); `None` unless the fit is exact to
/// rounding relative to `scale` (the largest value of the whole fitted quantity). (An SVD
/// solve, used before, left residuals up to 1e-11 of the scale on some legs and so
/// refused valid structures now and then.)
fn fit_columns(a: &DMatrix<f64>, b: &DMatrix<f64>, scale: f64) -> Option<DMatrix<f64>> {
    let qr = a.clone().qr();
    let x = qr.r().solve_upper_triangular(&(qr.q().transpose() * b))?;
    let residual = (a * &x - b).abs().max();
    let scale = scale.max(f64::MIN_POSITIVE);
    (residual <= FIT_RTOL * scale).then_some(x)
}

/// The coefficients on φ of ∂(α·φ)/∂a2, from those of α·φ: with c2' = −s2, s2' = c2,
/// c23' = −s23, s23' = c23, each ∂φ_k/∂a2 is a combination of φ (c² − s² = 2c² − 1).
fn phi_d2(al: &[f64; NM]) -> [f64; NM] {
    [
        -al[6] - al[8],   // 1: from c2 s2 → 2c2² − 1 and c23 s23 → 2c23² − 1
        al[2],            // c2: from s2 → c2
        -al[1],           // s2: from c2 → −s2
        al[4],            // c23: from s23 → c23
        -al[3],           // s23: from c23 → −s23
        2.0 * al[6],      // c2²: from c2 s2
        -2.0 * al[5],     // c2 s2: from c2² → −2 c2 s2
        2.0 * al[8],      // c23²: from c23 s23
        -2.0 * al[7],     // c23 s23: from c23² → −2 c23 s23
        al[10] + al[11],  // c2 c23: from c2 s23 → c2 c23 − s2 s23 and s2 c23 → c2 c23 − s2 s23
        -al[9] + al[12],  // c2 s23: from c2 c23 → −s2 c23 − c2 s23 and s2 s23 → c2 s23 + s2 c23
        -al[9] + al[12],  // s2 c23: the same two
        -al[10] - al[11], // s2 s23: from c2 s23 and s2 c23
    ]
}

/// The coefficients of ∂(α·φ)/∂a3 on (1, c23, s23, c23², c23 s23, c2 c23, c2 s23, s2 c23,
/// s2 s23): only c23 and s23 move (c23' = −s23, s23' = c23).
fn phi_d3(al: &[f64; NM]) -> [f64; 9] {
    [
        -al[8],       // 1: from c23 s23 → 2c23² − 1
        al[4],        // c23: from s23
        -al[3],       // s23: from c23
        2.0 * al[8],  // c23²: from c23 s23
        -2.0 * al[7], // c23 s23: from c23²
        al[10],       // c2 c23: from c2 s23
        -al[9],       // c2 s23: from c2 c23
        al[12],       // s2 c23: from s2 s23
        -al[11],      // s2 s23: from s2 c23
    ]
}

/// Define `pub fn name(&self, args) -> Ret` from the kernel `self.kernel(args)`, run
/// through the crate's one dispatch (`kernels::dispatch`).
macro_rules! dispatch {
    ($(#[$doc:meta])* pub fn $name:ident(&self $(, $arg:ident : $ty:ty)*) -> $ret:ty = $kernel:ident;) => {
        $(#[$doc])*
        #[inline]
        pub fn $name(&self $(, $arg: $ty)*) -> $ret {
            crate::kernels::dispatch::dispatch_serial!(self.$kernel($($arg),*))
        }
    };
}

impl ClosedForm {
    /// Fit the coefficients for a 3-joint model with the report's structure (`offsets` its
    /// θ's) to its mass matrix M(q) (kg·m²) and potential energy V(q) (J),
    /// `mass_and_potential(q)`, evaluated by the recursive algorithms at fixed
    /// configurations; `None` if they are not reproduced to rounding.
    pub fn fit(offsets: [f64; 3], mass_and_potential: impl Fn(&Vector3<f64>) -> (Matrix3<f64>, f64)) -> Option<Self> {
        // deterministic, well spread configurations (golden-ratio sequence)
        let qs: Vec<Vector3<f64>> = (0..FIT_SAMPLES)
            .map(|k| {
                let f = |m: f64| math::fract((k as f64 + 0.5) * m) * core::f64::consts::TAU - core::f64::consts::PI;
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
            let t = Trig::of(q, &offsets);
            let (phi, u, e, psi) = (t.phi(), t.u(), [1.0, t.c3, t.s3], t.psi());
            let (m, potential) = mass_and_potential(q);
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
            b_v[(r, 0)] = potential;
        }
        let m_scale = b_00.abs().max().max(b_0k.abs().max()).max(b_kl.abs().max());
        let x00 = fit_columns(&a_phi, &b_00, m_scale)?;
        let x0k = fit_columns(&a_u, &b_0k, m_scale)?;
        let xkl = fit_columns(&a_e, &b_kl, m_scale)?;
        let v_scale = b_v.abs().max();
        let xv = fit_columns(&a_v, &b_v, v_scale)?;
        // gravity along the hip axis: V on u alone reproduces the recursive V to rounding
        let level = fit_columns(&a_v.columns(0, 5).into_owned(), &b_v, v_scale);
        let v: [f64; NV] = match &level {
            Some(xu) => core::array::from_fn(|k| if k < 5 { xu[(k, 0)] } else { 0.0 }),
            None => core::array::from_fn(|k| xv[(k, 0)]),
        };
        let m00: [f64; NM] = core::array::from_fn(|k| x00[(k, 0)]);
        Some(ClosedForm {
            hh: [m00, phi_d2(&m00)],
            hh_a3: phi_d3(&m00),
            hk: core::array::from_fn(|k| x0k[(k, 0)]),
            ha: core::array::from_fn(|k| x0k[(k, 1)]),
            kk: core::array::from_fn(|k| xkl[(k, 0)]),
            ka: core::array::from_fn(|k| xkl[(k, 1)]),
            aa: core::array::from_fn(|k| xkl[(k, 2)]),
            v,
            level: level.is_some(),
            offsets,
        })
    }

    #[inline(always)]
    fn trig(&self, q: &Vector3<f64>) -> Trig {
        Trig::of(q, &self.offsets)
    }

    /// M on the bases (no derivatives).
    #[inline(always)]
    fn mass_of(&self, t: &Trig) -> Sym {
        let phi = t.phi();
        let on_u = |k: &[f64; 5]| madd(k[2], t.s2, madd(k[1], t.c2, k[0])) + madd(k[4], t.s23, k[3] * t.c23);
        let on_e = |k: &[f64; 3]| madd(k[2], t.s3, madd(k[1], t.c3, k[0]));
        [
            dot_phi(&self.hh[0], &phi),
            on_u(&self.hk),
            on_u(&self.ha),
            on_e(&self.kk),
            on_e(&self.ka),
            on_e(&self.aa),
        ]
    }

    /// M and its derivatives with respect to a2 and a3.
    #[inline(always)]
    fn mass_derivs_of(&self, t: &Trig) -> MassDerivs {
        let phi = t.phi();
        let Trig {
            c2,
            s2,
            c3,
            s3,
            c23,
            s23,
            ..
        } = *t;
        // on u: value, ∂/∂a3 (c23, s23 only) and ∂/∂a2 = the (c2, s2) part + ∂/∂a3
        let on_u = |k: &[f64; 5]| {
            let d3 = madd(k[4], c23, -(k[3] * s23));
            let d2 = madd(k[2], c2, -(k[1] * s2)) + d3;
            let m = madd(k[2], s2, madd(k[1], c2, k[0])) + madd(k[4], s23, k[3] * c23);
            (m, d2, d3)
        };
        let on_e = |k: &[f64; 3]| (madd(k[2], s3, madd(k[1], c3, k[0])), madd(k[2], c3, -(k[1] * s3)));
        let (hk, hk2, hk3) = on_u(&self.hk);
        let (ha, ha2, ha3) = on_u(&self.ha);
        let (kk, kk3) = on_e(&self.kk);
        let (ka, ka3) = on_e(&self.ka);
        let (aa, aa3) = on_e(&self.aa);
        MassDerivs {
            m: [dot_phi(&self.hh[0], &phi), hk, ha, kk, ka, aa],
            d2: [dot_phi(&self.hh[1], &phi), hk2, ha2],
            d3: [dot_phi_a3(&self.hh_a3, &phi), hk3, ha3, kk3, ka3, aa3],
        }
    }

    /// C(q, q̇) q̇ from the derivatives of M (the module's formulas).
    #[inline(always)]
    fn coriolis_of(d: &MassDerivs, qd: &Vector3<f64>) -> Vector3<f64> {
        let (h, k, a) = (qd.x, qd.y, qd.z);
        let [d2_hh, d2_hk, d2_ha] = d.d2;
        let [d3_hh, d3_hk, d3_ha, d3_kk, d3_ka, d3_aa] = d.d3;
        // Ṁ = ∂M/∂a2 q̇_K + ∂M/∂a3 q̇_A, first row
        let md_hh = madd(d2_hh, k, d3_hh * a);
        let md_hk = madd(d2_hk, k, d3_hk * a);
        let md_ha = madd(d2_ha, k, d3_ha * a);
        let chi = d3_hk - d2_ha;
        let (hh, kk) = (0.5 * h * h, 0.5 * k * k);
        let c_h = madd(md_hh, h, madd(md_hk, k, md_ha * a));
        let c_k = madd(chi * h, a, madd(madd(d3_kk, k, d3_ka * a), a, -(d2_hh * hh)));
        let c_a = madd(-chi * h, k, madd(0.5 * d3_aa * a, a, -madd(d3_hh, hh, d3_kk * kk)));
        Vector3::new(c_h, c_k, c_a)
    }

    /// g = ∂V/∂a with V = Σ_ab P_ab w_a u_b, w = (1, c1, s1), u = (1, c2, s2, c23, s23):
    /// sum over a first (t_b = Σ_a P_ab w_a, t'_b = Σ_a P_ab ∂w_a/∂a1), then against u
    /// and its derivatives.
    #[inline(always)]
    fn gravity_of<const LEVEL: bool>(&self, t: &Trig) -> Vector3<f64> {
        let Trig {
            c1,
            s1,
            c2,
            s2,
            c23,
            s23,
            ..
        } = *t;
        let p = &self.v;
        // (the c1, s1 rows are zero when level: skip them)
        let tb = |b: usize| {
            if LEVEL {
                p[b]
            } else {
                madd(s1, p[10 + b], madd(c1, p[5 + b], p[b]))
            }
        };
        let g_h = if LEVEL {
            0.0
        } else {
            let t1 = |b: usize| madd(c1, p[10 + b], -(s1 * p[5 + b]));
            madd(t1(2), s2, madd(t1(1), c2, t1(0))) + madd(t1(4), s23, t1(3) * c23)
        };
        let g_a = madd(tb(4), c23, -(tb(3) * s23));
        let g_k = madd(tb(2), c2, -(tb(1) * s2)) + g_a;
        Vector3::new(g_h, g_k, g_a)
    }

    #[inline(always)]
    pub(crate) fn mass_matrix_kernel(&self, q: &Vector3<f64>) -> Matrix3<f64> {
        sym_matrix(&self.mass_of(&self.trig(q)))
    }

    #[inline(always)]
    fn gravity_body<const LEVEL: bool>(&self, q: &Vector3<f64>) -> Vector3<f64> {
        self.gravity_of::<LEVEL>(&self.trig(q))
    }

    #[inline(always)]
    pub(crate) fn coriolis_kernel(&self, q: &Vector3<f64>, qd: &Vector3<f64>) -> Vector3<f64> {
        Self::coriolis_of(&self.mass_derivs_of(&self.trig(q)), qd)
    }

    #[inline(always)]
    fn terms_body<const LEVEL: bool>(
        &self,
        q: &Vector3<f64>,
        qd: &Vector3<f64>,
    ) -> (Matrix3<f64>, Vector3<f64>, Vector3<f64>) {
        let t = self.trig(q);
        let d = self.mass_derivs_of(&t);
        (
            sym_matrix(&d.m),
            Self::coriolis_of(&d, qd),
            self.gravity_of::<LEVEL>(&t),
        )
    }

    #[inline(always)]
    fn inverse_body<const LEVEL: bool>(&self, q: &Vector3<f64>, qd: &Vector3<f64>, qdd: &Vector3<f64>) -> Vector3<f64> {
        let t = self.trig(q);
        let d = self.mass_derivs_of(&t);
        sym_mul(&d.m, qdd) + Self::coriolis_of(&d, qd) + self.gravity_of::<LEVEL>(&t)
    }

    #[inline(always)]
    fn forward_body<const LEVEL: bool>(
        &self,
        q: &Vector3<f64>,
        qd: &Vector3<f64>,
        tau: &Vector3<f64>,
    ) -> Option<Vector3<f64>> {
        let t = self.trig(q);
        let d = self.mass_derivs_of(&t);
        let rhs = tau - Self::coriolis_of(&d, qd) - self.gravity_of::<LEVEL>(&t);
        sym_solve(&d.m, &rhs)
    }

    #[inline(always)]
    fn energies_body<const LEVEL: bool>(&self, q: &Vector3<f64>, qd: &Vector3<f64>) -> (f64, f64) {
        let t = self.trig(q);
        let m = self.mass_of(&t);
        let u = t.u();
        let p = &self.v;
        // V = Σ_a w_a (P_a · u)
        let row = |a: usize| {
            madd(p[5 * a + 2], u[2], madd(p[5 * a + 1], u[1], p[5 * a])) + madd(p[5 * a + 4], u[4], p[5 * a + 3] * u[3])
        };
        let v = if LEVEL {
            row(0)
        } else {
            madd(t.s1, row(2), madd(t.c1, row(1), row(0)))
        };
        (0.5 * qd.dot(&sym_mul(&m, qd)), v)
    }

    // the kernels: the branch on `level` outside each body
    #[inline(always)]
    pub(crate) fn gravity_kernel(&self, q: &Vector3<f64>) -> Vector3<f64> {
        if self.level {
            self.gravity_body::<true>(q)
        } else {
            self.gravity_body::<false>(q)
        }
    }

    #[inline(always)]
    pub(crate) fn terms_kernel(
        &self,
        q: &Vector3<f64>,
        qd: &Vector3<f64>,
    ) -> (Matrix3<f64>, Vector3<f64>, Vector3<f64>) {
        if self.level {
            self.terms_body::<true>(q, qd)
        } else {
            self.terms_body::<false>(q, qd)
        }
    }

    #[inline(always)]
    pub(crate) fn inverse_kernel(&self, q: &Vector3<f64>, qd: &Vector3<f64>, qdd: &Vector3<f64>) -> Vector3<f64> {
        if self.level {
            self.inverse_body::<true>(q, qd, qdd)
        } else {
            self.inverse_body::<false>(q, qd, qdd)
        }
    }

    /// Forward dynamics without a dispatch of its own, for callers already inside one;
    /// see [`ClosedForm::forward_dynamics`].
    #[inline(always)]
    pub(crate) fn forward_kernel(
        &self,
        q: &Vector3<f64>,
        qd: &Vector3<f64>,
        tau: &Vector3<f64>,
    ) -> Option<Vector3<f64>> {
        if self.level {
            self.forward_body::<true>(q, qd, tau)
        } else {
            self.forward_body::<false>(q, qd, tau)
        }
    }

    #[inline(always)]
    pub(crate) fn energies_kernel(&self, q: &Vector3<f64>, qd: &Vector3<f64>) -> (f64, f64) {
        if self.level {
            self.energies_body::<true>(q, qd)
        } else {
            self.energies_body::<false>(q, qd)
        }
    }

    dispatch! {
        /// M(q), kg·m² (armature included).
        pub fn mass_matrix(&self, q: &Vector3<f64>) -> Matrix3<f64> = mass_matrix_kernel;
    }

    dispatch! {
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
        pub fn terms(&self, q: &Vector3<f64>, qd: &Vector3<f64>) -> (Matrix3<f64>, Vector3<f64>, Vector3<f64>) = terms_kernel;
    }

    dispatch! {
        /// C(q, q̇) q̇, N·m.
        pub fn coriolis(&self, q: &Vector3<f64>, qd: &Vector3<f64>) -> Vector3<f64> = coriolis_kernel;
    }

    dispatch! {
        /// g(q), N·m.
        pub fn gravity(&self, q: &Vector3<f64>) -> Vector3<f64> = gravity_kernel;
    }

    dispatch! {
        /// Inverse dynamics without friction: M(q) q̈ + C(q, q̇) q̇ + g(q), N·m, contracted
        /// directly (M is never stored).
        ///
        /// ```
        /// use hexabot::dynamics::{rnea, Multibody};
        /// use nalgebra::Vector3;
        /// let mb = Multibody::<3>::new(&hexabot::LegModel::seed_default()).unwrap();
        /// let cf = mb.closed_form().unwrap();
        /// let (q, qd, qdd) = (Vector3::new(0.5, 0.35, -1.9), Vector3::new(1.0, -0.5, 2.0), Vector3::new(3.0, 1.0, -2.0));
        /// let recursive = rnea(&mb.recursive_only(), &q, &qd, &qdd); // the default leg has no friction
        /// assert!((cf.inverse_dynamics(&q, &qd, &qdd) - recursive).norm() < 1e-12);
        /// ```
        pub fn inverse_dynamics(&self, q: &Vector3<f64>, qd: &Vector3<f64>, qdd: &Vector3<f64>) -> Vector3<f64> = inverse_kernel;
    }

    dispatch! {
        /// Forward dynamics without friction: q̈ (rad/s²) solving M q̈ = τ − C q̇ − g by the
        /// adjugate; `None` if det M is not positive or q̈ not finite (then use the
        /// recursive ABA).
        ///
        /// ```
        /// use hexabot::dynamics::{aba, Multibody};
        /// use nalgebra::Vector3;
        /// let mb = Multibody::<3>::new(&hexabot::LegModel::seed_default()).unwrap();
        /// let cf = mb.closed_form().unwrap();
        /// let (q, qd, tau) = (Vector3::new(0.5, 0.35, -1.9), Vector3::new(1.0, -0.5, 2.0), Vector3::new(0.1, 0.5, -0.2));
        /// let recursive = aba(&mb.recursive_only(), &q, &qd, &tau);
        /// assert!((cf.forward_dynamics(&q, &qd, &tau).unwrap() - recursive).norm() < 1e-8 * recursive.norm());
        /// ```
        pub fn forward_dynamics(&self, q: &Vector3<f64>, qd: &Vector3<f64>, tau: &Vector3<f64>) -> Option<Vector3<f64>> = forward_kernel;
    }

    dispatch! {
        /// Kinetic energy ½ q̇ᵀ M q̇ (J) and potential energy V (J).
        pub fn energies(&self, q: &Vector3<f64>, qd: &Vector3<f64>) -> (f64, f64) = energies_kernel;
    }

    /// Solve M x = b for the symmetric positive definite 3×3 M by its adjugate (one
    /// division); `None` if det M is not positive.
    #[inline(always)]
    pub fn solve(m: &Matrix3<f64>, b: &Vector3<f64>) -> Option<Vector3<f64>> {
        sym_solve(&[m[(0, 0)], m[(0, 1)], m[(0, 2)], m[(1, 1)], m[(1, 2)], m[(2, 2)]], b)
    }
}

#[cfg(test)]
mod tests {
    //! The kernels against the recursive algorithms
    //! on the default leg and on random legs of the report's structure: full, rotated
    //! inertia tensors, off-axis centres of mass, a mass on the foot frame, θ offsets,
    //! armature and tilted gravity.

    use super::*;
    use crate::dynamics::{aba, crba, energies, gravity_torques, rnea, Multibody};
    use crate::model::inertia::Inertial;
    use crate::model::{seed_lengths, seed_spec, LegModel};
    use core::f64::consts::PI;
    use nalgebra::Rotation3;
    use proptest::prelude::*;

    /// Closed form against the recursive algorithms: rounding of sums of ~50 products of
    /// values ≤ 1 (N·m, kg·m²), relative to 1 + |value| (measured ≲ 1e-15).
    const RTOL: f64 = 1e-11;
    /// Forward dynamics: the adjugate solve amplifies rounding by cond(M) (≲ 1e4 for
    /// these random links).
    const FD_RTOL: f64 = 1e-8;

    /// Random link: mass (kg), box extents (m), centre of mass (m), tensor rotation (rad).
    type Link = (f64, [f64; 3], [f64; 3], [f64; 3]);

    fn link() -> impl Strategy<Value = Link> {
        (
            0.01..0.5f64,
            [0.005..0.15f64, 0.005..0.15f64, 0.005..0.15f64],
            [-0.08..0.08f64, -0.08..0.08f64, -0.08..0.08f64],
            [-PI..PI, -PI..PI, -PI..PI],
        )
    }

    fn inertial((mass, ext, com, rot): &Link) -> Inertial {
        let com = Vector3::from(*com);
        let boxed = Inertial::solid_box(*mass, Vector3::from(*ext), com).unwrap();
        let r = Rotation3::from_euler_angles(rot[0], rot[1], rot[2]).into_inner();
        Inertial::new(*mass, com, r * boxed.inertia_com() * r.transpose()).unwrap()
    }

    fn random_leg(links: &[Link; 4], offsets: [f64; 3], armature: [f64; 3], gravity: [f64; 3]) -> LegModel {
        use seed_lengths::*;
        let mut spec = seed_spec(R0, L1, L2, L3);
        for (i, f) in spec.frames.iter_mut().enumerate() {
            f.inertial = Some(inertial(&links[i]));
            if i < 3 {
                f.theta = offsets[i];
                f.armature = armature[i];
            }
        }
        spec.gravity = Vector3::from(gravity);
        LegModel::new(spec).unwrap()
    }

    fn check_path(leg: &LegModel, q: Vector3<f64>, qd: Vector3<f64>, qdd: Vector3<f64>) {
        let mb = Multibody::<3>::new(leg).unwrap();
        let cf = mb.closed_form().expect("report structure");
        let slow = mb.recursive_only();
        let close = |a: Vector3<f64>, b: Vector3<f64>, tol: f64, what: &str| {
            assert!((a - b).norm() <= tol * (1.0 + b.norm()), "{what}: {a} vs {b}");
        };
        let m = crba(&slow, &q);
        let mf = cf.mass_matrix_kernel(&q);
        assert!((mf - m).abs().max() <= RTOL * m.abs().max(), "M {mf} vs {m}");
        let zero = Vector3::zeros();
        let g = gravity_torques(&slow, &q);
        close(cf.gravity_kernel(&q), g, RTOL, "g");
        let c = rnea(&slow, &q, &qd, &zero) - g; // no friction on these legs
        close(cf.coriolis_kernel(&q, &qd), c, RTOL, "C q̇");
        let (mt, ct, gt) = cf.terms_kernel(&q, &qd);
        assert!((mt - m).abs().max() <= RTOL * m.abs().max());
        close(ct, c, RTOL, "terms C q̇");
        close(gt, g, RTOL, "terms g");
        let tau = rnea(&slow, &q, &qd, &qdd);
        close(cf.inverse_kernel(&q, &qd, &qdd), tau, RTOL, "inverse dynamics");
        let fd = cf.forward_kernel(&q, &qd, &tau).unwrap();
        close(fd, aba(&slow, &q, &qd, &tau), FD_RTOL, "forward dynamics");
        close(fd, qdd, FD_RTOL, "forward ∘ inverse");
        let (t, v) = cf.energies_kernel(&q, &qd);
        let (ts, vs) = energies(&slow, &q, &qd);
        assert!((t - ts).abs() <= RTOL * (1.0 + ts.abs()), "T {t} vs {ts}");
        assert!((v - vs).abs() <= RTOL * (1.0 + vs.abs()), "V {v} vs {vs}");
    }

    #[test]
    fn gravity_along_the_hip_axis_is_recognised() {
        let default = Multibody::<3>::new(&LegModel::seed_default()).unwrap();
        assert!(default.closed_form().unwrap().level);
        let links = [(0.1, [0.05, 0.02, 0.03], [0.02, 0.01, -0.01], [0.3, -0.2, 1.0]); 4];
        let tilted = random_leg(&links, [0.0; 3], [0.0; 3], [0.5, 0.0, -9.8]);
        assert!(!Multibody::<3>::new(&tilted).unwrap().closed_form().unwrap().level);
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(64))]

        #[test]
        fn both_instruction_set_paths_match_the_recursive_algorithms(
            links in [link(), link(), link(), link()],
            offsets in [-PI..PI, -PI..PI, -PI..PI],
            armature in [0.0..1e-3f64, 0.0..1e-3f64, 0.0..1e-3f64],
            gravity in [-5.0..5.0f64, -5.0..5.0f64, -12.0..12.0f64],
            q in [-PI..PI, -PI..PI, -PI..PI],
            qd in [-5.0..5.0f64, -5.0..5.0f64, -5.0..5.0f64],
            qdd in [-50.0..50.0f64, -50.0..50.0f64, -50.0..50.0f64],
        ) {
            let (q, qd, qdd) = (Vector3::from(q), Vector3::from(qd), Vector3::from(qdd));
            check_path(&LegModel::seed_default(), q, qd, qdd);
            let tilted = random_leg(&links, offsets, armature, gravity);
            check_path(&tilted, q, qd, qdd);
            // the same links under gravity along the hip axis: the level variant of g and V
            let level = random_leg(&links, offsets, armature, [0.0, 0.0, gravity[2]]);
            prop_assert!(Multibody::<3>::new(&level).unwrap().closed_form().unwrap().level);
            check_path(&level, q, qd, qdd);
        }

        #[test]
        fn derivative_coefficients_match_central_differences(
            links in [link(), link(), link(), link()],
            offsets in [-PI..PI, -PI..PI, -PI..PI],
            q in [-PI..PI, -PI..PI, -PI..PI],
        ) {
            // ∂M/∂a2, ∂M/∂a3 of the fitted forms against central differences of M itself
            const H: f64 = 1e-6; // rad
            // kg·m²: truncation ~h²|∂³M| ≈ 1e-14, rounding ~eps|M|/h ≈ 1e-12 for |M| ≲ 1e-2
            const DIFF_TOL: f64 = 1e-9;
            let leg = random_leg(&links, offsets, [0.0; 3], [0.0, 0.0, -9.81]);
            let mb = Multibody::<3>::new(&leg).unwrap();
            let cf = mb.closed_form().unwrap();
            let q = Vector3::from(q);
            let d = cf.mass_derivs_of(&cf.trig(&q));
            let m_at = |dq: Vector3<f64>| cf.mass_of(&cf.trig(&(q + dq)));
            let diff = |axis: Vector3<f64>| {
                let (p, m) = (m_at(axis * H), m_at(-axis * H));
                core::array::from_fn::<f64, 6, _>(|i| (p[i] - m[i]) / (2.0 * H))
            };
            let (n2, n3) = (diff(Vector3::y()), diff(Vector3::z()));
            for (i, (a, n)) in d.d2.iter().zip(&n2).enumerate() {
                prop_assert!((a - n).abs() <= DIFF_TOL, "∂M/∂a2 [{}] {} vs {}", i, a, n);
            }
            for (i, n) in n2.iter().enumerate().skip(3) {
                prop_assert!(n.abs() <= DIFF_TOL, "the planar block moves with a2: [{}] {}", i, n);
            }
            for (i, (a, n)) in d.d3.iter().zip(&n3).enumerate() {
                prop_assert!((a - n).abs() <= DIFF_TOL, "∂M/∂a3 [{}] {} vs {}", i, a, n);
            }
        }
    }
}
