//! The leg with mass on hobby position servos, tracking the seed's experiment: the
//! resolved-rate run gives the joint reference, the multibody leg (RK4 at 1 ms, gravity)
//! follows it through servos of 8 N·m/rad, 0.15 N·m·s/rad, |τ| ≤ 1.5 N·m.
//!
//! `cargo run --release -p hexabot --example servo_run`
//!
//! The same set-up as `hexabot simulate --scenario seed-a70-servo`.

use hexabot::control::experiment::{simulate as resolved_rate_run, Scenario};
use hexabot::dynamics::{simulate, Actuator, Integrator as DynIntegrator, JointTarget, Multibody, SimSettings};
use hexabot::integrate::Integrator;
use hexabot::LegModel;

pub fn main() {
    let leg = LegModel::seed_default(); // links are uniform boxes: 60, 80, 40 g
    let geometry = *leg.geometry().expect("the report's structure");
    let dt = 1e-3; // s
    let kinematic = resolved_rate_run(&geometry, &Scenario::seed(0.07, Integrator::Rk4)).expect("a valid scenario");

    // The reference: q and q̇ of the kinematic run, q̈ by central differences of q̇.
    let s = &kinematic.samples;
    let reference: Vec<JointTarget<3>> = (0..s.len())
        .map(|k| {
            let (a, b) = (s[k.saturating_sub(1)], s[(k + 1).min(s.len() - 1)]);
            let qdd = (b.qd - a.qd) / (b.t - a.t);
            JointTarget {
                q: s[k].q,
                qd: s[k].qd,
                qdd,
            }
        })
        .collect();

    let mb = Multibody::<3>::new(&leg).expect("valid inertias");
    let settings = SimSettings {
        dt,
        integrator: DynIntegrator::Rk4,
        actuator: Actuator::PositionServo {
            stiffness: 8.0,    // N·m/rad
            damping: 0.15,     // N·m·s/rad
            torque_limit: 1.5, // N·m
        },
    };
    let (samples, summary) =
        simulate(&leg, &mb, &settings, &reference, &reference[0].q, &reference[0].qd).expect("a finite reference");
    println!(
        "{} samples: peak torque ({:.3}, {:.3}, {:.3}) N·m, foot tracking error max {:.2} mm, RMS {:.2} mm, saturated {:.3} s",
        samples.len(),
        summary.peak_torque[0],
        summary.peak_torque[1],
        summary.peak_torque[2],
        summary.max_foot_error * 1e3,
        summary.rms_foot_error * 1e3,
        summary.time_saturated
    );
    assert_eq!(samples.len(), reference.len());
    assert!(
        summary.peak_torque.iter().all(|&t| t <= 1.5),
        "within the servo's limit"
    );
    assert!(summary.max_foot_error < 0.01, "the servos follow within a centimetre");
}
