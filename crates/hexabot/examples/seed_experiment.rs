//! The seed report's experiment: resolved-rate control of the foot, q̇ = J⁻¹ẋ with
//! v_x = A sin(πt/2), from q0 = (30°, 20°, −110°), 4 s at 1 ms, for A = 70 and 150 mm/s.
//!
//! `cargo run --release -p hexabot --example seed_experiment`
//!
//! At A = 70 mm/s the leg never comes near a singularity; at 150 mm/s the commanded
//! line leaves the workspace and the leg reaches the knee singularity (sin q3 = 0) at
//! t ≈ 1.2 s. The same runs as `hexabot simulate --scenario seed-a70` / `seed-a150`.

use hexabot::control::experiment::{simulate, Scenario};
use hexabot::integrate::Integrator;
use hexabot::LegModel;

pub fn main() {
    let leg = LegModel::seed_default();
    let geometry = *leg.geometry().expect("the seed leg has the report's structure");
    for amplitude in [0.07, 0.15] {
        // m/s
        let run = simulate(&geometry, &Scenario::seed(amplitude, Integrator::Euler)).expect("a valid scenario");
        let s = &run.summary;
        let last = run.samples.last().expect("4001 samples");
        println!(
            "A = {:.0} mm/s: {} samples, min |det J| = {:.3e} mm³ at t = {:.3} s, {} near-singular episode(s), foot at the end ({:.1}, {:.1}, {:.1}) mm",
            amplitude * 1e3,
            run.samples.len(),
            s.min_abs_det.value * 1e9,
            s.min_abs_det.t,
            s.episodes.len(),
            last.foot.x * 1e3,
            last.foot.y * 1e3,
            last.foot.z * 1e3
        );
        match s.episodes.first() {
            None => assert!(amplitude < 0.1, "only A = 70 mm/s stays clear of the singularity"),
            Some(first) => {
                let f = first.start.foot * 1e3;
                println!(
                    "  |det J| < 1e5 mm³ first at t = {:.3} s, foot at ({:.1}, {:.1}, {:.1}) mm",
                    first.start.t, f.x, f.y, f.z
                );
                // where the commanded line leaves the reach (t ≈ 1.2 s, docs/guide/simulate.md)
                assert!((1.1..1.3).contains(&first.start.t));
            }
        }
    }
}
