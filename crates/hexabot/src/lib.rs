//! # hexabot
//!
//! Modeling, control and simulation of a six-legged robot and of its legs, after the
//! report "Modeling & Control of a Hexabot leg" (M. M. Atta, Université de Toulon, 2024).
//! A leg is a Khalil / modified DH table; the report's three-revolute leg also gets closed
//! forms for everything. The frames, units, symbols and the report's errata are in
//! `docs/conventions.md`, the derivations in `docs/theory/`.
//!
//! The library is pure computation: no files, no printing, no flags. Everything inside
//! is SI: metres, radians, seconds, kilograms, newton-metres. As in Pinocchio and MuJoCo,
//! a validated, immutable **model** ([`LegModel`], [`HexapodModel`]) is borrowed by free
//! functions that take the **state** (joint values) and return derived **data**. Errors
//! are typed and carry numbers; nothing panics on user input or returns NaN.
//!
//! ## A tour of the modules
//!
//! **[`model`]**: a [`LegSpec`] (plain data: DH rows, joint kinds and limits, inertias)
//! becomes a [`LegModel`], validated once. The embedded default is the report's leg:
//!
//! ```
//! use hexabot::LegModel;
//! let leg = LegModel::seed_default(); // r0 = 20 mm, L1 = 50, L2 = 90, L3 = 140 mm
//! assert_eq!(leg.dof(), 3);
//! let g = leg.geometry().expect("the report's structure: closed forms available");
//! assert!((g.max_reach() - 0.280).abs() < 1e-12); // L1 + L2 + L3, m
//! ```
//!
//! **[`kinematics`]**: forward kinematics (`fk`), Jacobians and manipulability
//! (`jacobian`), the named singular loci (`singularity`), σ_min without an SVD
//! (`conditioning`), many configurations at once (`batch`), and the closed forms of the
//! report's leg ([`LegGeometry`]). det J = −L2·L3·sin q3·ρ, with ρ the foot's distance
//! from the coxa axis:
//!
//! ```
//! use hexabot::kinematics::{fk, singularity};
//! use hexabot::LegModel;
//! use nalgebra::Vector3;
//! let leg = LegModel::seed_default();
//! let q = [0.0, 0.0, 0.0]; // rad: the leg stretched out
//! let foot_in_base = fk::foot_position(&leg, &q).unwrap(); // m, frame 0
//! assert!((foot_in_base - Vector3::new(0.280, 0.0, 0.020)).norm() < 1e-12); // (L1 + L2 + L3, 0, r0)
//! let g = leg.geometry().unwrap();
//! assert_eq!(g.det_jacobian(&Vector3::new(0.3, 0.2, 0.0)), 0.0); // sin q3 = 0: singular
//! let c = singularity::classify(&leg, &q, &singularity::Tolerance::default()).unwrap();
//! assert_eq!(c.approached().next().unwrap().locus, singularity::Locus::KneeStraightOrFolded);
//! ```
//!
//! **[`ik`]**: inverse kinematics. `ik::analytic` lists every closed-form branch (coxa
//! `front`/`back` × knee `up`/`down`); the numeric solvers (Levenberg–Marquardt, Newton,
//! the report's gradient descent) sit behind the [`ik::IkSolver`] trait and work on any
//! chain; `ik::reference` turns a foot path into a joint reference.
//!
//! ```
//! use hexabot::ik::{analytic, IkSolver, LevenbergMarquardt};
//! use hexabot::LegModel;
//! use nalgebra::Vector3;
//! let leg = LegModel::seed_default();
//! let target = Vector3::new(0.15, 0.05, -0.08); // m, frame 0
//! let all = analytic::solve_all_model(&leg, &target, 0.0).unwrap();
//! assert_eq!(all.len(), 2); // front_knee_up, front_knee_down
//! let seed = [30f64.to_radians(), 20f64.to_radians(), -110f64.to_radians()];
//! let one = LevenbergMarquardt::default().solve(&leg, &target, &seed).unwrap();
//! assert!(one.residual < 1e-9); // m
//! ```
//!
//! **[`control`]**: commanded foot motions (`command`), resolved-rate control q̇ = J⁻¹v
//! with its singularity policies (`resolved_rate`), and the report's experiment
//! (`experiment`); [`integrate`] holds the fixed-step integrators.
//!
//! ```
//! use hexabot::control::experiment::{simulate, Scenario};
//! use hexabot::integrate::Integrator;
//! let g = *hexabot::LegModel::seed_default().geometry().unwrap();
//! let run = simulate(&g, &Scenario::seed(0.15, Integrator::Euler)).unwrap(); // A = 150 mm/s
//! let first = &run.summary.episodes[0]; // the knee singularity, where the line leaves the reach
//! assert!((1.1..1.3).contains(&first.start.t)); // s
//! ```
//!
//! **[`dynamics`]**: rigid-body dynamics of a leg with mass (`rnea`, `crba`, `aba`,
//! gravity, Coriolis, energies; closed forms for the report's leg), actuators (servos,
//! computed torque) and their simulation.
//!
//! ```
//! use hexabot::dynamics::{aba, rnea, Multibody};
//! use nalgebra::Vector3;
//! let mb = Multibody::<3>::new(&hexabot::LegModel::seed_default()).unwrap();
//! let (q, qd) = (Vector3::new(0.5, 0.35, -1.9), Vector3::zeros());
//! let tau = rnea(&mb, &q, &qd, &Vector3::zeros()); // N·m that hold the leg still
//! assert!(aba(&mb, &q, &qd, &tau).norm() < 1e-9); // and then it does not move
//! ```
//!
//! **[`hexapod`]**: the robot ([`HexapodModel`]: six legs mounted on a body, [`LegId`],
//! [`PerLeg`]), body poses with the feet planted (`body_pose`), gaits as data (`gait`),
//! swing paths (`swing`), the body's path (`body_trajectory`), the support polygon and
//! static stability margin (`support_polygon`), and the walking tick (`walk`).
//!
//! ```
//! use hexabot::hexapod::body_trajectory::{BodyCommand, Scenario};
//! use hexabot::hexapod::gait::{Gait, GaitKind};
//! use hexabot::hexapod::walk::{run, WalkParams};
//! let robot = hexabot::HexapodModel::default_robot();
//! let forward = BodyCommand { forward: 0.05, ..Default::default() }; // m/s
//! let scenario = Scenario::constant(forward, 2.0).unwrap(); // s
//! let params = WalkParams::for_speed(Gait::of(GaitKind::Tripod), 0.05);
//! let report = run(&robot, params, &scenario, 10, |_tick| {}).unwrap();
//! assert!(report.violation_count == 0 && report.min_margin.0 > 0.0);
//! ```
//!
//! **[`export`]**: the leg as URDF (ROS, Pinocchio) or MuJoCo MJCF text, with position
//! servos ([`export::leg_urdf`], [`export::leg_mjcf`]).
//!
//! **[`kernels`]**: lane arithmetic (sines, cosines, arctangents several at a time) and
//! the choice of instruction set at run time, the one home of speed code; the rest of
//! the crate calls plain functions.
//!
//! **[`math`]**: the float functions (sin, cos, atan2, sqrt, exp, rounding …) the
//! library calls, from the `libm` crate in every build, never the C library's, so that
//! the same input gives the same bits on every machine.
//!
//! ## Without the standard library
//!
//! With `default-features = false` the crate is `no_std` and needs only `alloc` (a global
//! allocator), so the same engine runs on a microcontroller: every module is there, and
//! gives the bits of the standard build (`tests/no_std_bits.rs`). Only the run-time
//! choice of instruction set needs `std` (the feature `std`, on by default): without it
//! [`kernels::dispatch`] reads no environment and detects no CPU, and uses the fastest
//! path the build enables (the baseline on a microcontroller), which gives the same bits
//! as every other path. `docs/guide/microcontroller.md` has the details.
//!
//! Longer tasks to copy are in `examples/` (the seed's experiment, a tripod walk, IK
//! branches, a servo run); the command `hexabot` (crate `hexabot-cli`) is built on this
//! library alone.

#![cfg_attr(not(feature = "std"), no_std)]

extern crate alloc;
// the unit tests run on the host, with std, in both builds
#[cfg(all(test, not(feature = "std")))]
extern crate std;

pub mod control;
pub mod dynamics;
pub mod export;
pub mod hexapod;
pub mod ik;
pub mod integrate;
pub mod kernels;
pub mod kinematics;
pub mod math;
pub mod model;

pub use hexapod::{HexapodModel, HexapodSpec, HexapodState, LegId, PerLeg};
pub use kinematics::LegGeometry;
pub use model::{
    dh_transform, DhFrame, Inertial, InertialProblem, JointFriction, JointKind, JointLimits, LegModel, LegSpec,
    ModelError, STANDARD_GRAVITY,
};
