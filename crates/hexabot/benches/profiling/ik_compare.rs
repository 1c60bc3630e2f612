//! Compare the inverse-kinematics solvers on random reachable targets of the default leg.
//!
//! `cargo run --release --example ik_compare -p hexabot [-- TARGETS [GRADIENT_TARGETS]]`
//!
//! Targets are FK of joint angles drawn uniformly in [−π, π]³ (so every one is
//! reachable), by a fixed xorshift (the table is reproducible). Two seed scenarios: the
//! standing pose (30°, 20°, −110°), and a random seed per target. A solve succeeds when
//! the foot, by the generic product of DH matrices (std sin/cos, independent of the
//! closed forms), lies within 1e-6 mm of the target. Each solve is timed on its own
//! (`Instant`, ~20–40 ns of overhead included). The peer is the `k` crate's
//! `JacobianIkSolver` (position-only constraints, step multiplier 0.5 as documented and
//! 1.0, 100 tries, 1e-9 m) on a `k::Chain` of the same DH table. Prints a Markdown table.

use hexabot::ik::{self, GradientDescent, IkSolver, LevenbergMarquardt, Newton};
use hexabot::{kinematics::fk, LegModel};
use nalgebra::Vector3;
use std::f64::consts::PI;
use std::time::Instant;

#[path = "../k_leg.rs"]
mod k_leg;

/// Success: FK of the answer within this distance of the target, m (1e-6 mm).
const SUCCESS_TOL_M: f64 = 1e-9;

struct Rng(u64);

impl Rng {
    fn angle(&mut self) -> f64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        ((self.0 >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0) * PI
    }
    fn q(&mut self) -> [f64; 3] {
        [self.angle(), self.angle(), self.angle()]
    }
}

#[derive(Default)]
struct Stats {
    ok: usize,
    runs: usize,
    iterations: Vec<usize>,
    nanos: Vec<f64>,
    /// A timing reference that solves nothing checked: no success column.
    reference: bool,
}

impl Stats {
    fn row(&mut self, method: &str, seeds: &str) -> String {
        self.iterations.sort_unstable();
        self.nanos.sort_by(f64::total_cmp);
        let median = |v: &[f64]| v.get(v.len() / 2).copied().unwrap_or(f64::NAN);
        let it_med = self.iterations.get(self.iterations.len() / 2).copied().unwrap_or(0);
        let it_max = self.iterations.last().copied().unwrap_or(0);
        let t = median(&self.nanos);
        let time = if t >= 1e6 {
            format!("{:.2} ms", t / 1e6)
        } else if t >= 1e3 {
            format!("{:.2} µs", t / 1e3)
        } else {
            format!("{t:.0} ns")
        };
        let success = if self.reference {
            "–".to_string()
        } else {
            format!("{:.2} %", 100.0 * self.ok as f64 / self.runs.max(1) as f64)
        };
        format!(
            "| {method} | {seeds} | {} | {success} | {it_med} | {it_max} | {time} |",
            self.runs
        )
    }
}

fn reached(generic: &LegModel, q: &[f64], target: &Vector3<f64>) -> bool {
    let p = fk::foot_position(generic, q).expect("q from a solver fits the chain");
    (p - target).norm() < SUCCESS_TOL_M
}

/// The same chain with an extra zero-length frame, so FK goes through the DH product.
fn generic_twin() -> LegModel {
    let mut spec = hexabot::model::seed_spec(0.02, 0.05, 0.09, 0.14);
    spec.frames.push(hexabot::DhFrame {
        name: "tip".into(),
        ..Default::default()
    });
    LegModel::new(spec).expect("valid")
}

/// The four branches written plainly with std functions (the timing reference only).
#[inline(never)]
fn plain_std_all_branches(g: &hexabot::LegGeometry, t: &Vector3<f64>) -> [Option<[f64; 3]>; 4] {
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

fn main() {
    let mut args = std::env::args().skip(1);
    let n: usize = args.next().and_then(|s| s.parse().ok()).unwrap_or(5000);
    let n_gradient: usize = args.next().and_then(|s| s.parse().ok()).unwrap_or(200);
    let leg = LegModel::seed_default();
    let generic = generic_twin();
    let g = *leg.geometry().expect("seed structure");
    let mut rng = Rng(0x2545_f491_4f6c_dd1d);
    let targets: Vec<Vector3<f64>> = (0..n).map(|_| g.foot_position(&Vector3::from(rng.q()))).collect();
    let random_seeds: Vec<[f64; 3]> = (0..n).map(|_| rng.q()).collect();
    let standing = [30f64.to_radians(), 20f64.to_radians(), -110f64.to_radians()];

    println!("Solver comparison on the default leg, {n} random reachable targets (gradient: first {n_gradient});");
    println!("success = FK (DH product, std trig) within 1e-6 mm of the target; time = median per solve.\n");
    println!("| method | seed | solves | success | median iterations | worst iterations | median time |");
    println!("|---|---|---|---|---|---|---|");

    // closed form: every branch; success = every returned branch reaches
    let mut st = Stats::default();
    for t in &targets {
        let t0 = Instant::now();
        let set = ik::solve_all(&g, &[None; 3], std::hint::black_box(t), 0.0);
        st.nanos.push(t0.elapsed().as_nanos() as f64);
        st.runs += 1;
        if let Ok(set) = set {
            if set.as_slice().iter().all(|s| reached(&generic, s.q.as_slice(), t)) {
                st.ok += 1;
            }
        }
        st.iterations.push(0);
    }
    println!("{}", st.row("analytic (all branches)", "-"));

    // the scale reference: the closed form written plainly with std's atan2, hypot, acos,
    // sin and cos (about 115 ns on a quiet machine), timed the same way
    let mut st = Stats {
        reference: true,
        ..Default::default()
    };
    for t in &targets {
        let t0 = Instant::now();
        std::hint::black_box(plain_std_all_branches(&g, std::hint::black_box(t)));
        st.nanos.push(t0.elapsed().as_nanos() as f64);
        st.runs += 1;
        st.iterations.push(0);
    }
    println!("{}", st.row("plain-std closed form (time reference)", "-"));

    let solvers: [(&str, Box<dyn IkSolver>, usize); 3] = [
        ("lm", Box::new(LevenbergMarquardt::default()), n),
        ("newton", Box::new(Newton::default()), n),
        (
            "gradient (seed report)",
            Box::new(GradientDescent::default()),
            n_gradient.min(n),
        ),
    ];
    for (name, solver, count) in &solvers {
        for (label, random) in [("standing", false), ("random", true)] {
            let mut st = Stats::default();
            for (i, t) in targets.iter().take(*count).enumerate() {
                let seed = if random { random_seeds[i] } else { standing };
                let t0 = Instant::now();
                let r = solver.solve(&leg, std::hint::black_box(t), &seed);
                st.nanos.push(t0.elapsed().as_nanos() as f64);
                st.runs += 1;
                match r {
                    Ok(s) => {
                        st.iterations.push(s.iterations);
                        if reached(&generic, &s.q, t) {
                            st.ok += 1;
                        }
                    }
                    Err(ik::IkError::NotConverged { iterations, .. }) => st.iterations.push(iterations),
                    Err(_) => {}
                }
            }
            println!("{}", st.row(name, label));
        }
    }

    // the peer
    use k::InverseKinematicsSolver;
    let chain = k_leg::k_chain(&k_leg::SEED_ROWS); // the seed leg, k's own joints
    let constraints = k::Constraints {
        rotation_x: false,
        rotation_y: false,
        rotation_z: false,
        ..Default::default()
    };
    // k's documented step multiplier 0.5, and 1.0 (full Newton steps)
    for multiplier in [0.5, 1.0] {
        let solver = k::JacobianIkSolver::new(1e-9, PI, multiplier, 100);
        for (label, random) in [("standing", false), ("random", true)] {
            let mut st = Stats::default();
            for (i, t) in targets.iter().enumerate() {
                let seed = if random { random_seeds[i] } else { standing };
                chain.set_joint_positions_clamped(&seed);
                let pose = k::nalgebra::Isometry3::translation(t.x, t.y, t.z);
                let t0 = Instant::now();
                let r = solver.solve_with_constraints(&chain, &pose, &constraints);
                st.nanos.push(t0.elapsed().as_nanos() as f64);
                st.runs += 1;
                if r.is_ok() {
                    let q = chain.joint_positions();
                    if reached(&generic, &q, t) {
                        st.ok += 1;
                    }
                }
                st.iterations.push(0);
            }
            println!(
                "{}",
                st.row(
                    &format!("k 0.32 JacobianIkSolver, multiplier {multiplier} (peer)"),
                    label
                )
            );
        }
    }
    println!("\n(k does not report its iteration count: its columns show 0.)");
}
