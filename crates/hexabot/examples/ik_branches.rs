//! Inverse kinematics of one leg: every closed-form branch for a target, then one
//! numeric solution (Levenberg–Marquardt) from the standing seed, each checked by FK.
//!
//! `cargo run --release -p hexabot --example ik_branches`
//!
//! A target in front of the leg has two branches, the coxa pointing at it (`front`) with
//! the knee above or below the femur–foot line; a target near the femur joint is reached
//! only by turning the coxa away (`back`). Same as `hexabot ik --target 150,50,-80`.

use hexabot::ik::{analytic, IkSolver, LevenbergMarquardt};
use hexabot::kinematics::fk;
use hexabot::LegModel;
use nalgebra::Vector3;

/// FK of a solution against its target, m.
const ROUND_TRIP_TOL: f64 = 1e-9;

pub fn main() {
    let leg = LegModel::seed_default();
    let target = Vector3::new(0.150, 0.050, -0.080); // m, the leg's base frame
                                                     // q1 used only when the target is on the coxa axis (q1 is then free)
    let q1_if_free = 30f64.to_radians();
    let all = analytic::solve_all_model(&leg, &target, q1_if_free).expect("reachable");
    println!(
        "target ({:.0}, {:.0}, {:.0}) mm:",
        target.x * 1e3,
        target.y * 1e3,
        target.z * 1e3
    );
    for s in all.as_slice() {
        let foot = fk::foot_position(&leg, s.q.as_slice()).expect("three joints");
        let q = s.q.map(f64::to_degrees);
        println!(
            "  {:<16} q = ({:8.3}, {:8.3}, {:8.3}) deg, |FK(q) − target| = {:.1e} m",
            s.branch.as_str(),
            q.x,
            q.y,
            q.z,
            (foot - target).norm()
        );
        assert!((foot - target).norm() < ROUND_TRIP_TOL);
    }

    let seed = [30f64.to_radians(), 20f64.to_radians(), -110f64.to_radians()]; // standing
    let one = LevenbergMarquardt::default()
        .solve(&leg, &target, &seed)
        .expect("converges");
    println!(
        "  lm from the standing seed: {} iterations, residual {:.1e} m",
        one.iterations, one.residual
    );
    let foot = fk::foot_position(&leg, &one.q).expect("three joints");
    assert!((foot - target).norm() < ROUND_TRIP_TOL);
}
