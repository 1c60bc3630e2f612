//! Kinematics benchmarks on the default leg, with the `k` crate and a plain closed form
//! on `f64::sin_cos` as peers in the same run:
//!
//! ```sh
//! cargo bench -p hexabot --bench kinematics
//! ```
//!
//! Single calls at one configuration (q = (0.5, 0.35, −1.9) rad, also asserted equal to k's
//! result in `tests/k_peer.rs`), and batch loops over [`N_BATCH`] random configurations
//! (divan's `items` counter gives the time per configuration).
//! `baseline` times the harness itself and `trig::sin_cos3` alone.

use divan::counter::ItemsCount;
use divan::{black_box, Bencher};
use hexabot::kinematics::batch::{foot_and_jacobians, foot_positions, FootBatch, FootJacobianBatch, JointBatch};
use hexabot::{kinematics::fk, kinematics::jacobian, LegGeometry, LegModel};
use nalgebra::{Matrix3, Vector3};

mod k_leg;

fn main() {
    divan::main();
}

/// The benchmark configuration, rad.
const Q: [f64; 3] = [0.5, 0.35, -1.9];
/// Configurations in a batch loop: 10⁴, so inputs and results (≤ 1.3 MB) stay in the
/// processor's L2 cache and the loops, not memory bandwidth, are timed.
const N_BATCH: usize = 10_000;

fn seed() -> LegGeometry {
    *LegModel::seed_default().geometry().expect("seed structure")
}

/// Deterministic configurations spread over [−π, π]³ (xorshift; no RNG dependency).
fn configurations(n: usize) -> Vec<[f64; 3]> {
    let mut state = 0x9e37_79b9_7f4a_7c15u64;
    let mut next = move || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        ((state >> 11) as f64 / (1u64 << 53) as f64 - 0.5) * 2.0 * std::f64::consts::PI
    };
    (0..n).map(|_| [next(), next(), next()]).collect()
}

/// The peer closed form: the same formulas with six calls of `f64::sin_cos`.
#[inline]
fn foot_and_jacobian_std_trig(g: &LegGeometry, q: &Vector3<f64>) -> (Vector3<f64>, Matrix3<f64>) {
    let (s1, c1) = q.x.sin_cos();
    let (s2, c2) = q.y.sin_cos();
    let (s23, c23) = (q.y + q.z).sin_cos();
    let rho = g.l1 + g.l2 * c2 + g.l3 * c23;
    let h = g.l2 * s2 + g.l3 * s23;
    let p = Vector3::new(c1 * rho, s1 * rho, g.r0 + h);
    #[rustfmt::skip]
    let j = Matrix3::new(
        -s1 * rho, -c1 * h, -c1 * g.l3 * s23,
         c1 * rho, -s1 * h, -s1 * g.l3 * s23,
         0.0, g.l2 * c2 + g.l3 * c23, g.l3 * c23,
    );
    (p, j)
}

mod single {
    use super::*;

    #[divan::bench(sample_size = 5000)]
    fn foot_fk(b: Bencher) {
        let g = seed();
        let q = Vector3::from(Q);
        b.bench(|| g.foot_position(black_box(&q)));
    }

    #[divan::bench(sample_size = 5000)]
    fn foot_fk_model_api(b: Bencher) {
        let leg = LegModel::seed_default();
        // `.ok()`: an output without drop glue, so divan does not defer drops (its cost
        // would be timed otherwise: a `Result` holding `ModelError` has a `String`)
        b.bench(|| fk::foot_position(&leg, black_box(&Q)).ok());
    }

    #[divan::bench(sample_size = 5000)]
    fn all_frames_fk(b: Bencher) {
        let leg = LegModel::seed_default();
        b.bench(|| fk::frame_poses(&leg, black_box(&Q)));
    }

    #[divan::bench(sample_size = 5000)]
    fn position_jacobian(b: Bencher) {
        let g = seed();
        let q = Vector3::from(Q);
        b.bench(|| g.position_jacobian(black_box(&q)));
    }

    #[divan::bench(sample_size = 5000)]
    fn geometric_jacobian_6xn(b: Bencher) {
        let leg = LegModel::seed_default();
        b.bench(|| jacobian::geometric_jacobian(&leg, black_box(&Q)));
    }

    #[divan::bench(sample_size = 5000)]
    fn det_jacobian(b: Bencher) {
        let g = seed();
        let q = Vector3::from(Q);
        b.bench(|| g.det_jacobian(black_box(&q)));
    }

    #[divan::bench(sample_size = 5000)]
    fn foot_and_jacobian(b: Bencher) {
        let g = seed();
        let q = Vector3::from(Q);
        b.bench(|| g.foot_and_jacobian(black_box(&q)));
    }

    #[divan::bench(sample_size = 5000)]
    fn peer_foot_and_jacobian_std_sin_cos(b: Bencher) {
        let g = seed();
        let q = Vector3::from(Q);
        b.bench(|| foot_and_jacobian_std_trig(&g, black_box(&q)));
    }

    #[divan::bench(sample_size = 200)]
    fn peer_k_fk(b: Bencher) {
        let chain = k_leg::k_chain(&k_leg::SEED_ROWS);
        b.bench(|| {
            chain.set_joint_positions_unchecked(black_box(&Q));
            chain.end_transform()
        });
    }

    #[divan::bench(sample_size = 200)]
    fn peer_k_fk_and_jacobian(b: Bencher) {
        let chain = k_leg::k_chain(&k_leg::SEED_ROWS);
        b.bench(|| {
            chain.set_joint_positions_unchecked(black_box(&Q));
            let p = chain.end_transform();
            (p, k::jacobian(&chain))
        });
    }
}

/// The model API a user calls first (`fk`, `jacobian`, `singularity` on a `LegModel`,
/// allocation-free) against the closed form of `LegGeometry` it dispatches to, in the
/// same run: `cargo bench -p hexabot --bench kinematics -- model_api`.
mod model_api {
    use super::*;
    use hexabot::kinematics::singularity::{classify, Tolerance};

    /// The peer: the closed forms on `LegGeometry`, foot then Jacobian (two calls).
    #[divan::bench(sample_size = 5000)]
    fn closed_form_foot_position_and_position_jacobian(b: Bencher) {
        let g = seed();
        let q = Vector3::from(Q);
        b.bench(|| {
            let q = black_box(&q);
            black_box(&g.foot_position(q));
            black_box(&g.position_jacobian(q));
        });
    }

    /// The peer fused: `LegGeometry::kinematics` (foot, Jacobian and det in one pass).
    #[divan::bench(sample_size = 5000)]
    fn closed_form_kinematics(b: Bencher) {
        let g = seed();
        let q = Vector3::from(Q);
        b.bench(|| g.kinematics(black_box(&q)));
    }

    /// `fk::foot_position` + `jacobian::position_jacobian` on the model (checks included).
    #[divan::bench(sample_size = 5000)]
    fn model_foot_position_and_position_jacobian(b: Bencher) {
        let leg = LegModel::seed_default();
        // the results are observed in place (`black_box(&…)`), as the peer's: no copy of
        // the Jacobian out of its `Result`, and no drop deferred into the timing
        b.bench(|| {
            let q = black_box(&Q);
            black_box(&fk::foot_position(&leg, q));
            black_box(&jacobian::position_jacobian(&leg, q));
        });
    }

    #[divan::bench(sample_size = 5000)]
    fn model_frame_poses(b: Bencher) {
        let leg = LegModel::seed_default();
        b.bench(|| fk::frame_poses(&leg, black_box(&Q)).ok());
    }

    #[divan::bench(sample_size = 5000)]
    fn model_geometric_jacobian(b: Bencher) {
        let leg = LegModel::seed_default();
        b.bench(|| jacobian::geometric_jacobian(&leg, black_box(&Q)).ok());
    }

    #[divan::bench(sample_size = 2000)]
    fn model_classify(b: Bencher) {
        let leg = LegModel::seed_default();
        let tol = Tolerance::default();
        b.bench(|| classify(&leg, black_box(&Q), &tol).ok());
    }
}

mod batch {
    use super::*;

    #[divan::bench]
    fn scalar_loop_foot_and_jacobian(b: Bencher) {
        let g = seed();
        let qs: Vec<Vector3<f64>> = configurations(N_BATCH).into_iter().map(Vector3::from).collect();
        let mut out = vec![(Vector3::zeros(), Matrix3::zeros()); N_BATCH];
        b.counter(ItemsCount::new(N_BATCH)).bench_local(|| {
            for (o, q) in out.iter_mut().zip(&qs) {
                *o = g.foot_and_jacobian(q);
            }
            black_box(&out);
        });
    }

    #[divan::bench]
    fn soa_foot_fk(b: Bencher) {
        let g = seed();
        let q = JointBatch::from_rows(&configurations(N_BATCH));
        let mut out = FootBatch::default();
        b.counter(ItemsCount::new(N_BATCH)).bench_local(|| {
            foot_positions(&g, black_box(&q), &mut out);
            black_box(&out);
        });
    }

    #[divan::bench]
    fn soa_foot_jacobian_det(b: Bencher) {
        let g = seed();
        let q = JointBatch::from_rows(&configurations(N_BATCH));
        let mut out = FootJacobianBatch::default();
        b.counter(ItemsCount::new(N_BATCH)).bench_local(|| {
            foot_and_jacobians(&g, black_box(&q), &mut out);
            black_box(&out);
        });
    }

    #[divan::bench(sample_count = 20)]
    fn peer_k_loop_fk_and_jacobian(b: Bencher) {
        const N_K: usize = 10_000; // k is ~1 µs per configuration
        let chain = k_leg::k_chain(&k_leg::SEED_ROWS);
        let qs = configurations(N_K);
        b.counter(ItemsCount::new(N_K)).bench_local(|| {
            for q in &qs {
                chain.set_joint_positions_unchecked(q);
                black_box((chain.end_transform(), k::jacobian(&chain)));
            }
        });
    }
}

mod baseline {
    use super::*;

    /// The harness's own cost per call (black_box in, a value out).
    #[divan::bench(sample_size = 5000)]
    fn empty_call(b: Bencher) {
        let q = Vector3::from(Q);
        b.bench(|| black_box(&q).x);
    }

    #[divan::bench(sample_size = 5000)]
    fn trig_sin_cos3(b: Bencher) {
        b.bench(|| hexabot::kernels::trig::sin_cos3(black_box(Q)));
    }
}
