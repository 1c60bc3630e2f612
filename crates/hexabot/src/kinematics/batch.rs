//! Batch kinematics: many configurations of a leg with the report's structure at once.
//!
//! Configurations are stored as **structure of arrays** ([`JointBatch`]: one `Vec` per
//! joint), results likewise ([`FootBatch`], [`FootJacobianBatch`]), so the loops run the
//! same straight-line code over consecutive elements, SIMD across configurations: the
//! branch-free sines and cosines of `trig.rs` ([`sin_cos_lane`]), then the closed forms of
//! [`LegGeometry`] (`docs/conventions.md`; s23 and c23 by the angle-sum formulas), in one
//! loop per chunk of [`CHUNK`] configurations that the compiler vectorizes for the
//! instruction set chosen once per process ([`dispatch`](crate::kernels::dispatch)), every
//! intermediate in registers (a loop that stored the chunk's sines and cosines first and
//! read them back, after a pre-pass over the angles, took 2.5 times as long on the AVX-512
//! path). Every path gives the same bits. The results equal the scalar closed forms of
//! [`LegGeometry`] to rounding (`tests/batch.rs`). A chunk holding an angle beyond the
//! trigonometric fast path ([`FAST_PATH_BOUND`]) is evaluated again through [`sin_cos`]
//! (libm for that angle), so every angle gets the bits of [`sin_cos`].
//!
//! [`sin_cos_lane`]: crate::kernels::trig::sin_cos_lane
//! [`sin_cos`]: crate::kernels::trig::sin_cos
//! [`FAST_PATH_BOUND`]: crate::kernels::trig::FAST_PATH_BOUND
//!
//! Units: q in rad; positions in m; Jacobian entries in m/rad; det J in m³.

use crate::kernels::dispatch::dispatch;
use crate::kernels::trig::{sin_cos, sin_cos_lane, FAST_PATH_BOUND};
use crate::kinematics::geometry::LegGeometry;
use alloc::vec::Vec;
use thiserror::Error;

/// Configurations per inner chunk: a chunk with an angle beyond the trigonometric fast
/// path is evaluated twice; the row-wise forms hold a chunk's columns on the stack.
pub const CHUNK: usize = 256;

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

/// Is the angle (rad) on the trigonometric fast path ([`FAST_PATH_BOUND`])? A NaN is not.
#[inline(always)]
fn on_fast_path(a: f64) -> bool {
    a.abs() <= FAST_PATH_BOUND
}

/// The foot positions of one chunk (`q[j]`: joint j's values) into `x`, `y`, `z` (one
/// entry per configuration): [`foot_lanes`] with the branch-free [`sin_cos_lane`], and
/// again with [`sin_cos`] (the fast path or libm, angle by angle) when an angle of the
/// chunk was beyond the fast path. Either way, the bits of [`sin_cos`] of every angle.
#[inline(always)]
fn foot_chunk(g: &LegGeometry, q: [&[f64]; 3], mut out: [&mut [f64]; 3]) {
    if !foot_lanes(g, q, &mut out, sin_cos_lane) {
        foot_lanes(g, q, &mut out, sin_cos);
    }
}

/// The foot positions of one chunk, sines and cosines and closed form in one loop (the
/// compiler runs it across configurations, every intermediate in registers); whether
/// every angle was on the fast path.
#[inline(always)]
fn foot_lanes(g: &LegGeometry, q: [&[f64]; 3], out: &mut [&mut [f64]; 3], sin_cos: impl Fn(f64) -> (f64, f64)) -> bool {
    let [x, y, z] = out;
    let n = x.len();
    let (x, y, z) = (&mut x[..n], &mut y[..n], &mut z[..n]);
    let (q1, q2, q3) = (&q[0][..n], &q[1][..n], &q[2][..n]);
    let [o1, o2, o3] = g.offsets;
    let mut fast = true;
    for i in 0..n {
        let (a1, a2, a3) = (q1[i] + o1, q2[i] + o2, q3[i] + o3);
        // `&`, not `&&`: no branch per configuration
        fast = fast & on_fast_path(a1) & on_fast_path(a2) & on_fast_path(a3);
        let ((s1, c1), (s2, c2), (s3, c3)) = (sin_cos(a1), sin_cos(a2), sin_cos(a3));
        let s23 = s2 * c3 + c2 * s3;
        let c23 = c2 * c3 - s2 * s3;
        let rho = g.l1 + g.l2 * c2 + g.l3 * c23; // foot's distance from the coxa axis
        x[i] = c1 * rho;
        y[i] = s1 * rho;
        z[i] = g.r0 + g.l2 * s2 + g.l3 * s23;
    }
    fast
}

/// Foot, J (row-major) and det J of one chunk (`q[j]`: joint j's values): `out` is x, y,
/// z, J11, J12, ..., J33, det (one entry per configuration); the fast path or not as in
/// [`foot_chunk`].
#[inline(always)]
fn foot_jacobian_chunk(g: &LegGeometry, q: [&[f64]; 3], mut out: [&mut [f64]; 13]) {
    if !foot_jacobian_lanes(g, q, &mut out, sin_cos_lane) {
        foot_jacobian_lanes(g, q, &mut out, sin_cos);
    }
}

/// [`foot_jacobian_chunk`]'s one loop, as [`foot_lanes`].
#[inline(always)]
fn foot_jacobian_lanes(
    g: &LegGeometry,
    q: [&[f64]; 3],
    out: &mut [&mut [f64]; 13],
    sin_cos: impl Fn(f64) -> (f64, f64),
) -> bool {
    let [x, y, z, j11, j12, j13, j21, j22, j23, j31, j32, j33, det] = out;
    let n = x.len();
    let (x, y, z) = (&mut x[..n], &mut y[..n], &mut z[..n]);
    let (j11, j12, j13) = (&mut j11[..n], &mut j12[..n], &mut j13[..n]);
    let (j21, j22, j23) = (&mut j21[..n], &mut j22[..n], &mut j23[..n]);
    let (j31, j32, j33) = (&mut j31[..n], &mut j32[..n], &mut j33[..n]);
    let det = &mut det[..n];
    let (q1, q2, q3) = (&q[0][..n], &q[1][..n], &q[2][..n]);
    let [o1, o2, o3] = g.offsets;
    let mut fast = true;
    for i in 0..n {
        let (a1, a2, a3) = (q1[i] + o1, q2[i] + o2, q3[i] + o3);
        // `&`, not `&&`: no branch per configuration
        fast = fast & on_fast_path(a1) & on_fast_path(a2) & on_fast_path(a3);
        let ((s1, c1), (s2, c2), (s3, c3)) = (sin_cos(a1), sin_cos(a2), sin_cos(a3));
        let s23 = s2 * c3 + c2 * s3;
        let c23 = c2 * c3 - s2 * s3;
        let rho = g.l1 + g.l2 * c2 + g.l3 * c23; // foot's distance from the coxa axis
        let h = g.l2 * s2 + g.l3 * s23; // foot height above the femur joint
        let l3s23 = g.l3 * s23;
        let l3c23 = g.l3 * c23;
        x[i] = c1 * rho;
        y[i] = s1 * rho;
        z[i] = g.r0 + g.l2 * s2 + g.l3 * s23; // as LegGeometry::foot_position
        j11[i] = -s1 * rho;
        j12[i] = -c1 * h;
        j13[i] = -c1 * l3s23;
        j21[i] = c1 * rho;
        j22[i] = -s1 * h;
        j23[i] = -s1 * l3s23;
        j31[i] = 0.0;
        j32[i] = g.l2 * c2 + l3c23;
        j33[i] = l3c23;
        det[i] = -g.l2 * g.l3 * s3 * rho; // det J, factorized (conventions.md)
    }
    fast
}

/// The ranges `lo..lo + n` of the chunks of `n_all` configurations.
fn chunks(n_all: usize) -> impl Iterator<Item = core::ops::Range<usize>> {
    (0..n_all).step_by(CHUNK).map(move |lo| lo..(lo + CHUNK).min(n_all))
}

/// Joint j's values of the configurations `rows` into `columns[j][..rows.len()]`.
#[inline(always)]
fn transpose_rows(rows: &[[f64; 3]], columns: &mut [[f64; CHUNK]; 3]) {
    for (i, r) in rows.iter().enumerate() {
        for j in 0..3 {
            columns[j][i] = r[j];
        }
    }
}

#[inline(always)]
fn foot_positions_kernel(g: &LegGeometry, q: [&[f64]; 3], out: &mut FootBatch) {
    for r in chunks(q[0].len()) {
        let (x, y, z) = (&mut out.x[r.clone()], &mut out.y[r.clone()], &mut out.z[r.clone()]);
        foot_chunk(g, q.map(|c| &c[r.clone()]), [x, y, z]);
    }
}

#[inline(always)]
fn foot_and_jacobians_kernel(g: &LegGeometry, q: [&[f64]; 3], out: &mut FootJacobianBatch) {
    for r in chunks(q[0].len()) {
        let [j11, j12, j13, j21, j22, j23, j31, j32, j33] = &mut out.jacobian;
        let columns = [
            &mut out.foot.x,
            &mut out.foot.y,
            &mut out.foot.z,
            j11,
            j12,
            j13,
            j21,
            j22,
            j23,
            j31,
            j32,
            j33,
            &mut out.det,
        ];
        foot_jacobian_chunk(g, q.map(|c| &c[r.clone()]), columns.map(|c| &mut c[r.clone()]));
    }
}

#[inline(always)]
fn foot_positions_rows_kernel(g: &LegGeometry, q: &[[f64; 3]], foot: &mut [[f64; 3]]) {
    let mut columns = [[0.0; CHUNK]; 3];
    let mut results = [[0.0; CHUNK]; 3];
    for r in chunks(q.len()) {
        let n = r.len();
        transpose_rows(&q[r.clone()], &mut columns);
        let [x, y, z] = &mut results;
        foot_chunk(
            g,
            columns.each_ref().map(|c| &c[..n]),
            [&mut x[..n], &mut y[..n], &mut z[..n]],
        );
        for (i, f) in foot[r].iter_mut().enumerate() {
            *f = [x[i], y[i], z[i]];
        }
    }
}

#[inline(always)]
fn foot_and_jacobians_rows_kernel(g: &LegGeometry, q: &[[f64; 3]], out: &mut FootJacobianRows<'_>) {
    let mut columns = [[0.0; CHUNK]; 3];
    let mut results = [[0.0; CHUNK]; 13];
    for r in chunks(q.len()) {
        let n = r.len();
        transpose_rows(&q[r.clone()], &mut columns);
        foot_jacobian_chunk(
            g,
            columns.each_ref().map(|c| &c[..n]),
            results.each_mut().map(|c| &mut c[..n]),
        );
        let [x, y, z, j11, j12, j13, j21, j22, j23, j31, j32, j33, det] = &results;
        if let Some(foot) = out.foot.as_deref_mut() {
            for (i, f) in foot[r.clone()].iter_mut().enumerate() {
                *f = [x[i], y[i], z[i]];
            }
        }
        if let Some(jacobian) = out.jacobian.as_deref_mut() {
            for (i, j) in jacobian[r.clone()].iter_mut().enumerate() {
                *j = [
                    [j11[i], j12[i], j13[i]],
                    [j21[i], j22[i], j23[i]],
                    [j31[i], j32[i], j33[i]],
                ];
            }
        }
        if let Some(d) = out.det.as_deref_mut() {
            d[r].copy_from_slice(&det[..n]);
        }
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

/// An output slice of a row-wise batch call whose length is not the number of
/// configurations.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Error)]
#[error("batch output `{output}` has {rows} rows for {configurations} configurations")]
pub struct RowCountMismatch {
    /// The output: `foot`, `jacobian` or `det`.
    pub output: &'static str,
    /// Its length, rows.
    pub rows: usize,
    /// The number of configurations.
    pub configurations: usize,
}

fn check_rows(output: &'static str, rows: Option<usize>, configurations: usize) -> Result<(), RowCountMismatch> {
    match rows {
        Some(rows) if rows != configurations => Err(RowCountMismatch {
            output,
            rows,
            configurations,
        }),
        _ => Ok(()),
    }
}

/// Where [`foot_and_jacobians_rows`] writes, one row per configuration; an output left
/// `None` is not written.
#[derive(Debug, Default)]
pub struct FootJacobianRows<'a> {
    /// Foot positions `[x, y, z]` in frame 0, m.
    pub foot: Option<&'a mut [[f64; 3]]>,
    /// J = ∂foot/∂q in frame 0 by rows: `jacobian[i][r][c]` is J_(r+1)(c+1), m/rad.
    pub jacobian: Option<&'a mut [[[f64; 3]; 3]]>,
    /// det J, m³.
    pub det: Option<&'a mut [f64]>,
}

/// [`foot_positions`] for configurations given as rows `[q1, q2, q3]` (rad), written
/// row by row into `foot` (m, one row per configuration): the same kernel, so the same
/// bits, for callers whose data is row-major (numpy's (N, 3) arrays). The configurations
/// are read a chunk at a time into columns on the stack; the results leave the same way.
///
/// ```
/// use hexabot::kinematics::batch::foot_positions_rows;
/// let g = *hexabot::LegModel::seed_default().geometry().unwrap();
/// let mut foot = [[0.0; 3]; 2];
/// foot_positions_rows(&g, &[[0.0, 0.0, 0.0], [0.3, -0.2, 1.1]], &mut foot).unwrap();
/// assert!((foot[0][0] - 0.28).abs() < 1e-15); // L1 + L2 + L3, m
/// assert!(foot_positions_rows(&g, &[[0.0; 3]], &mut []).is_err()); // one row short
/// ```
pub fn foot_positions_rows(g: &LegGeometry, q: &[[f64; 3]], foot: &mut [[f64; 3]]) -> Result<(), RowCountMismatch> {
    check_rows("foot", Some(foot.len()), q.len())?;
    dispatch!(foot_positions_rows_kernel(g, q, foot));
    Ok(())
}

/// [`foot_and_jacobians`] for configurations given as rows `[q1, q2, q3]` (rad), written
/// row by row into the outputs of `out` that are given (the same kernel, so the same
/// bits; see [`foot_positions_rows`]).
///
/// ```
/// use hexabot::kinematics::batch::{foot_and_jacobians_rows, FootJacobianRows};
/// let g = *hexabot::LegModel::seed_default().geometry().unwrap();
/// let mut det = [1.0];
/// let out = FootJacobianRows { det: Some(&mut det), ..Default::default() };
/// foot_and_jacobians_rows(&g, &[[0.2, 0.4, 0.0]], out).unwrap(); // knee stretched
/// assert_eq!(det[0], 0.0);
/// ```
pub fn foot_and_jacobians_rows(
    g: &LegGeometry,
    q: &[[f64; 3]],
    mut out: FootJacobianRows<'_>,
) -> Result<(), RowCountMismatch> {
    check_rows("foot", out.foot.as_ref().map(|f| f.len()), q.len())?;
    check_rows("jacobian", out.jacobian.as_ref().map(|j| j.len()), q.len())?;
    check_rows("det", out.det.as_ref().map(|d| d.len()), q.len())?;
    dispatch!(foot_and_jacobians_rows_kernel(g, q, &mut out));
    Ok(())
}
