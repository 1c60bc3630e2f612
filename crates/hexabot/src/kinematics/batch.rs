//! Batch kinematics: many configurations of a leg with the report's structure at once.
//!
//! Configurations are stored as **structure of arrays** ([`JointBatch`]: one `Vec` per
//! joint), results likewise ([`FootBatch`], [`FootJacobianBatch`]), so the loops run the
//! same straight-line code over consecutive elements, SIMD across configurations: the
//! branch-free sines and cosines of `trig.rs`, then the closed forms of [`LegGeometry`]
//! (`docs/conventions.md`; s23 and c23 by the angle-sum formulas). The loops run in
//! chunks of [`CHUNK`] configurations: sines and cosines eight at a time
//! ([`sin_cos_lanes`]) into arrays on the stack, then the closed forms in loops the
//! compiler vectorizes, for the instruction set chosen once per process
//! ([`dispatch`](crate::kernels::dispatch)); every path gives the same bits. The results
//! equal the scalar closed forms of [`LegGeometry`] to rounding (`tests/batch.rs`). A
//! group of lanes holding an angle beyond the trigonometric fast path
//! ([`FAST_PATH_BOUND`]) goes to [`math::sin_cos`](crate::math::sin_cos), lane by lane.
//!
//! [`FAST_PATH_BOUND`]: crate::kernels::trig::FAST_PATH_BOUND
//!
//! Units: q in rad; positions in m; Jacobian entries in m/rad; det J in m³.

use crate::kernels::dispatch::dispatch;
use crate::kernels::trig::sin_cos_lanes;
use crate::kinematics::geometry::LegGeometry;
use alloc::vec::Vec;

/// Configurations per inner chunk (the sines and cosines of a chunk live on the stack).
pub const CHUNK: usize = 256;

/// Angles per trigonometric group: one 512-bit register on the AVX-512 path, two 256-bit
/// ones on the AVX2 path ([`sin_cos_lanes`]).
const LANES: usize = 8;

/// Joint values of many configurations of a three-joint leg, one column per joint (rad).
///
/// ```
/// use hexabot::kinematics::batch::JointBatch;
/// let mut q = JointBatch::default();
/// q.push([0.1, 0.2, -1.0]);
/// q.push([0.0, 0.5, -2.0]);
/// assert_eq!(q.len(), 2);
/// assert_eq!(q.get(1), Some([0.0, 0.5, -2.0]));
/// ```
#[derive(Debug, Clone, Default, PartialEq)]
pub struct JointBatch {
    q: [Vec<f64>; 3],
}

impl JointBatch {
    /// An empty batch with room for `n` configurations.
    pub fn with_capacity(n: usize) -> Self {
        JointBatch {
            q: [Vec::with_capacity(n), Vec::with_capacity(n), Vec::with_capacity(n)],
        }
    }

    /// A batch from rows `[q1, q2, q3]` (rad).
    pub fn from_rows(rows: &[[f64; 3]]) -> Self {
        let mut b = Self::with_capacity(rows.len());
        for r in rows {
            b.push(*r);
        }
        b
    }

    /// Append one configuration `[q1, q2, q3]` (rad).
    #[inline]
    pub fn push(&mut self, q: [f64; 3]) {
        for (col, v) in self.q.iter_mut().zip(q) {
            col.push(v);
        }
    }

    /// Number of configurations.
    pub fn len(&self) -> usize {
        self.q[0].len()
    }

    /// No configurations?
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Remove every configuration, keeping the allocation.
    pub fn clear(&mut self) {
        self.q.iter_mut().for_each(Vec::clear);
    }

    /// Configuration `i` as `[q1, q2, q3]` (rad).
    pub fn get(&self, i: usize) -> Option<[f64; 3]> {
        Some([*self.q[0].get(i)?, self.q[1][i], self.q[2][i]])
    }

    /// The columns q1, q2, q3 (rad), all of length [`len`](Self::len).
    pub fn columns(&self) -> [&[f64]; 3] {
        [&self.q[0], &self.q[1], &self.q[2]]
    }
}

/// Foot positions in frame 0 (m), one column per coordinate.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct FootBatch {
    /// x of the foot in frame 0, m.
    pub x: Vec<f64>,
    /// y of the foot in frame 0, m.
    pub y: Vec<f64>,
    /// z of the foot in frame 0, m.
    pub z: Vec<f64>,
}

impl FootBatch {
    fn resize(&mut self, n: usize) {
        // every entry is overwritten: keep the contents when the length is already right
        for c in [&mut self.x, &mut self.y, &mut self.z] {
            c.resize(n, 0.0);
        }
    }
}

/// Foot positions, position Jacobians and their determinants for many configurations.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct FootJacobianBatch {
    /// Foot positions in frame 0, m.
    pub foot: FootBatch,
    /// Entries of J = ∂foot/∂q in frame 0, m/rad, row-major: `jacobian[3 * r + c]` is the
    /// column of J_(r+1)(c+1) over all configurations.
    pub jacobian: [Vec<f64>; 9],
    /// det J = −L2·L3·sin a3·rho, m³ (the factorized form).
    pub det: Vec<f64>,
}

impl FootJacobianBatch {
    fn resize(&mut self, n: usize) {
        self.foot.resize(n);
        for c in self.jacobian.iter_mut().chain([&mut self.det]) {
            c.resize(n, 0.0); // overwritten below, as for the foot
        }
    }
}

/// Sines and cosines of a chunk: `s[j][i]`, `c[j][i]` for joint j, configuration i.
struct ChunkTrig {
    s: [[f64; CHUNK]; 3],
    c: [[f64; CHUNK]; 3],
}

/// Fill the sines and cosines of `a_j = q_j + offset_j` for configurations `lo..lo+n`.
#[inline(always)]
fn chunk_trig(g: &LegGeometry, q: [&[f64]; 3], lo: usize, n: usize, t: &mut ChunkTrig) {
    for (j, column) in q.iter().enumerate() {
        let qj = &column[lo..lo + n];
        let (s, c) = (&mut t.s[j][..n], &mut t.c[j][..n]);
        // LANES at a time (one 512-bit or two 256-bit registers); each group falls
        // back to `trig::sin_cos` by itself when an angle is beyond the fast path
        let off = g.offsets[j];
        let mut i = 0;
        while i + LANES <= n {
            // a group's angles by one slice of known length: one vector load and add, no
            // bounds check per lane
            let mut x = [0.0; LANES];
            for (x, &v) in x.iter_mut().zip(&qj[i..i + LANES]) {
                *x = v + off;
            }
            let (sl, cl) = sin_cos_lanes(x);
            s[i..i + LANES].copy_from_slice(&sl);
            c[i..i + LANES].copy_from_slice(&cl);
            i += LANES;
        }
        if i < n {
            // the last, partial group, padded with zeros
            let mut x = [0.0; LANES];
            for l in 0..n - i {
                x[l] = qj[i + l] + off;
            }
            let (sl, cl) = sin_cos_lanes(x);
            s[i..n].copy_from_slice(&sl[..n - i]);
            c[i..n].copy_from_slice(&cl[..n - i]);
        }
    }
}

#[inline(always)]
fn foot_positions_kernel(g: &LegGeometry, q: [&[f64]; 3], out: &mut FootBatch) {
    let n_all = q[0].len();
    let mut t = ChunkTrig {
        s: [[0.0; CHUNK]; 3],
        c: [[0.0; CHUNK]; 3],
    };
    let mut lo = 0;
    while lo < n_all {
        let n = CHUNK.min(n_all - lo);
        chunk_trig(g, q, lo, n, &mut t);
        let (x, y, z) = (&mut out.x[lo..lo + n], &mut out.y[lo..lo + n], &mut out.z[lo..lo + n]);
        let ([s1, s2, s3], [c1, c2, c3]) = (&t.s, &t.c);
        for i in 0..n {
            let s23 = s2[i] * c3[i] + c2[i] * s3[i];
            let c23 = c2[i] * c3[i] - s2[i] * s3[i];
            let rho = g.l1 + g.l2 * c2[i] + g.l3 * c23; // foot's distance from the coxa axis
            x[i] = c1[i] * rho;
            y[i] = s1[i] * rho;
            z[i] = g.r0 + g.l2 * s2[i] + g.l3 * s23;
        }
        lo += n;
    }
}

#[inline(always)]
fn foot_and_jacobians_kernel(g: &LegGeometry, q: [&[f64]; 3], out: &mut FootJacobianBatch) {
    let n_all = q[0].len();
    let mut t = ChunkTrig {
        s: [[0.0; CHUNK]; 3],
        c: [[0.0; CHUNK]; 3],
    };
    let mut lo = 0;
    while lo < n_all {
        let n = CHUNK.min(n_all - lo);
        chunk_trig(g, q, lo, n, &mut t);
        let ([s1, s2, s3], [c1, c2, c3]) = (&t.s, &t.c);
        let (x, y, z) = (
            &mut out.foot.x[lo..lo + n],
            &mut out.foot.y[lo..lo + n],
            &mut out.foot.z[lo..lo + n],
        );
        let [j11, j12, j13, j21, j22, j23, j31, j32, j33] = &mut out.jacobian;
        let (j11, j12, j13) = (&mut j11[lo..lo + n], &mut j12[lo..lo + n], &mut j13[lo..lo + n]);
        let (j21, j22, j23) = (&mut j21[lo..lo + n], &mut j22[lo..lo + n], &mut j23[lo..lo + n]);
        let (j31, j32, j33) = (&mut j31[lo..lo + n], &mut j32[lo..lo + n], &mut j33[lo..lo + n]);
        let det = &mut out.det[lo..lo + n];
        for i in 0..n {
            let s23 = s2[i] * c3[i] + c2[i] * s3[i];
            let c23 = c2[i] * c3[i] - s2[i] * s3[i];
            let rho = g.l1 + g.l2 * c2[i] + g.l3 * c23; // foot's distance from the coxa axis
            let h = g.l2 * s2[i] + g.l3 * s23; // foot height above the femur joint
            let l3s23 = g.l3 * s23;
            let l3c23 = g.l3 * c23;
            x[i] = c1[i] * rho;
            y[i] = s1[i] * rho;
            z[i] = g.r0 + g.l2 * s2[i] + g.l3 * s23; // as LegGeometry::foot_position
            j11[i] = -s1[i] * rho;
            j12[i] = -c1[i] * h;
            j13[i] = -c1[i] * l3s23;
            j21[i] = c1[i] * rho;
            j22[i] = -s1[i] * h;
            j23[i] = -s1[i] * l3s23;
            j31[i] = 0.0;
            j32[i] = g.l2 * c2[i] + l3c23;
            j33[i] = l3c23;
            det[i] = -g.l2 * g.l3 * s3[i] * rho; // det J, factorized (conventions.md)
        }
        lo += n;
    }
}

/// Foot positions (m) of every configuration in `q`, written to `out` (resized to
/// `q.len()`); equal, to rounding, to [`LegGeometry::foot_position`] of each row (which
/// takes sin and cos of a2 + a3 directly where the batch uses the angle-sum formulas).
///
/// ```
/// use hexabot::kinematics::batch::{foot_positions, FootBatch, JointBatch};
/// use nalgebra::Vector3;
/// let g = *hexabot::LegModel::seed_default().geometry().unwrap();
/// let q = JointBatch::from_rows(&[[0.0, 0.0, 0.0], [0.3, -0.2, 1.1]]);
/// let mut out = FootBatch::default();
/// foot_positions(&g, &q, &mut out);
/// assert!((out.x[0] - 0.28).abs() < 1e-15); // L1 + L2 + L3, m
/// let p = g.foot_position(&Vector3::new(0.3, -0.2, 1.1));
/// assert!((out.z[1] - p.z).abs() < 1e-15); // the scalar closed form, to rounding
/// ```
pub fn foot_positions(g: &LegGeometry, q: &JointBatch, out: &mut FootBatch) {
    out.resize(q.len());
    dispatch!(foot_positions_kernel(g, q.columns(), out))
}

/// Foot positions (m), position Jacobians (m/rad) and det J (m³) of every configuration
/// in `q`, written to `out` (resized to `q.len()`); equal, to rounding, to
/// [`LegGeometry::foot_and_jacobian`] and [`LegGeometry::det_jacobian`] of each row.
///
/// ```
/// use hexabot::kinematics::batch::{foot_and_jacobians, FootJacobianBatch, JointBatch};
/// let g = *hexabot::LegModel::seed_default().geometry().unwrap();
/// let q = JointBatch::from_rows(&[[0.2, 0.4, 0.0]]); // knee stretched: singular
/// let mut out = FootJacobianBatch::default();
/// foot_and_jacobians(&g, &q, &mut out);
/// assert_eq!(out.det[0], 0.0);
/// ```
pub fn foot_and_jacobians(g: &LegGeometry, q: &JointBatch, out: &mut FootJacobianBatch) {
    out.resize(q.len());
    dispatch!(foot_and_jacobians_kernel(g, q.columns(), out))
}
