//! The resolved-rate experiment of one leg: a [`Scenario`] in, [`Sample`]s and a
//! [`Summary`] out.
//!
//! * [`scenario`]: what to run, validated once ([`Scenario::validate`]);
//! * [`run`]: the loop, one composition of the public pieces per evaluation
//!   (kinematics, command target, joint rates, integrator): [`simulate`], [`step`];
//! * [`sample`]: one recorded instant;
//! * [`summary`]: what the run found over every step (episodes near a singularity, sign
//!   changes of det J, deviations, what the policy did).
//!
//! [`Mode`] names the physics: the kinematic (resolved-rate) mode is the one here; a
//! dynamic mode (servo-driven multibody) can be added as another variant.

pub mod run;
pub mod sample;
pub mod scenario;
pub mod summary;

pub use run::{simulate, simulate_with, step, Run};
pub use sample::Sample;
pub use scenario::{Mode, Scenario, ScenarioError, MAX_STEPS};
pub use summary::{AtTime, Episode, Moment, PolicyReport, Summary};
