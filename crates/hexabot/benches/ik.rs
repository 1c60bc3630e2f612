//! Inverse kinematics benchmarks on the default leg, all in one run:
//! `cargo bench -p hexabot --bench ik`.
//!
//! Every benchmark solves the same fixed set of `N_TARGETS` reachable targets (FK of
//! joint angles drawn uniformly in [−π, π]³ by a fixed xorshift), so divan's time per
//! item is the mean time per target. Baselines in the same run: the closed form written
//! plainly with std's atan2 / hypot / acos / sin / cos, std's atan2 against
//! `hexabot::kernels::trig::atan2`, and the `k` crate's Jacobian IK solver (position-only
//! constraints) on a `k::Chain` of the same leg from the same standing seed.

use divan::counter::ItemsCount;
use divan::{black_box, Bencher};
use hexabot::ik::{self, GradientDescent, IkSolver, LevenbergMarquardt, Newton};
use hexabot::{LegGeometry, LegModel};
use nalgebra::Vector3;
use std::f64::consts::PI;

mod k_leg;

fn main() {
    divan::main();
}

const N_TARGETS: usize = 512;
/// The gradient baseline is thousands of times slower: a prefix of the target set.
const N_GRADIENT: usize = 16;

fn standing_seed() -> [f64; 3] {
    [30f64.to_radians(), 20f64.to_radians(), -110f64.to_radians()]
}

fn targets() -> Vec<Vector3<f64>> {
    let g = geometry();
    let mut state = 0x2545_f491_4f6c_dd1du64;
    let mut next = move || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        ((state >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0) * PI
    };
    (0..N_TARGETS)
        .map(|_| g.foot_position(&Vector3::new(next(), next(), next())))
        .collect()
}

fn geometry() -> LegGeometry {
    *LegModel::seed_default().geometry().expect("seed structure")
}

#[divan::bench]
fn analytic_all_branches(b: Bencher) {
    let g = geometry();
    let ts = targets();
    b.counter(ItemsCount::new(ts.len())).bench_local(|| {
        for t in &ts {
            black_box(ik::solve_all(&g, &[None; 3], black_box(t), 0.0).ok());
        }
    });
}

/// The same four branches written plainly: std atan2, hypot, acos, sin and cos.
#[inline(never)]
fn plain_std_all_branches(g: &LegGeometry, t: &Vector3<f64>) -> [Option<[f64; 3]>; 4] {
    let mut out = [None; 4];
    let phi = t.y.atan2(t.x);
    let r = t.x.hypot(t.y);
    let h = t.z - g.r0;
    for (k, (q1, rho)) in [(phi, r), (phi + PI, -r)].into_iter().enumerate() {
        let u = rho - g.l1;
        let d = u.hypot(h);
        let c3 = (d * d - g.l2 * g.l2 - g.l3 * g.l3) / (2.0 * g.l2 * g.l3);
        if !(-1.0..=1.0).contains(&c3) {
            continue;
        }
        for (m, sign) in [-1.0, 1.0].into_iter().enumerate() {
            let q3 = sign * c3.acos();
            let q2 = h.atan2(u) - (g.l3 * q3.sin()).atan2(g.l2 + g.l3 * q3.cos());
            out[2 * k + m] = Some([q1, q2, q3]);
        }
    }
    out
}

#[divan::bench]
fn analytic_plain_std_baseline(b: Bencher) {
    let g = geometry();
    let ts = targets();
    b.counter(ItemsCount::new(ts.len())).bench_local(|| {
        for t in &ts {
            black_box(plain_std_all_branches(&g, black_box(t)));
        }
    });
}

#[divan::bench(args = ["std", "hexabot"])]
fn atan2_7_per_target(b: Bencher, which: &str) {
    let ts = targets();
    let fast = which == "hexabot";
    b.counter(ItemsCount::new(ts.len())).bench_local(|| {
        let mut acc = 0.0;
        for t in &ts {
            let t = black_box(t);
            for k in 0..7 {
                let y = t.y + k as f64 * 1e-3;
                acc += if fast {
                    hexabot::kernels::trig::atan2(y, t.x)
                } else {
                    y.atan2(t.x)
                };
            }
        }
        acc
    });
}

#[divan::bench]
fn fk_and_jacobian_closed_form(b: Bencher) {
    let g = geometry();
    let ts = targets();
    b.counter(ItemsCount::new(ts.len())).bench_local(|| {
        for t in &ts {
            black_box(g.foot_and_jacobian(black_box(t)));
        }
    });
}

fn bench_solver<S: IkSolver>(b: Bencher, solver: &S, n: usize) {
    let leg = LegModel::seed_default();
    let ts = targets();
    let seed = standing_seed();
    b.counter(ItemsCount::new(n)).bench_local(|| {
        for t in &ts[..n] {
            black_box(solver.solve(&leg, black_box(t), &seed).ok());
        }
    });
}

#[divan::bench]
fn lm_standing_seed(b: Bencher) {
    bench_solver(b, &LevenbergMarquardt::default(), N_TARGETS);
}

#[divan::bench]
fn newton_standing_seed(b: Bencher) {
    bench_solver(b, &Newton::default(), N_TARGETS);
}

#[divan::bench(sample_count = 5, sample_size = 1)]
fn gradient_standing_seed(b: Bencher) {
    bench_solver(b, &GradientDescent::default(), N_GRADIENT);
}

/// The seed leg as a `k` chain, built from k's own joints (`benches/k_leg.rs`).
fn k_chain() -> k::SerialChain<f64> {
    k_leg::k_chain(&k_leg::SEED_ROWS)
}

#[divan::bench]
fn k_jacobian_ik_standing_seed(b: Bencher) {
    use k::InverseKinematicsSolver;
    let chain = k_chain();
    let solver = k::JacobianIkSolver::new(1e-9, PI, 0.5, 100);
    let constraints = k::Constraints {
        rotation_x: false,
        rotation_y: false,
        rotation_z: false,
        ..Default::default()
    };
    let ts = targets();
    let seed = standing_seed();
    // the chain's foot must match hexabot's FK before the timing means anything
    chain.set_joint_positions_clamped(&seed);
    chain.update_transforms();
    let p = chain.end_transform().translation.vector;
    let expect = geometry().foot_position(&Vector3::from(seed));
    assert!(
        (Vector3::new(p.x, p.y, p.z) - expect).norm() < 1e-12,
        "k chain differs from the DH table"
    );
    b.counter(ItemsCount::new(ts.len())).bench_local(|| {
        for t in &ts {
            chain.set_joint_positions_clamped(&seed);
            let pose = k::nalgebra::Isometry3::translation(t.x, t.y, t.z);
            black_box(solver.solve_with_constraints(&chain, &pose, &constraints).ok());
        }
    });
}
