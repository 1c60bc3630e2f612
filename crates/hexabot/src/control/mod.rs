//! Control of one leg's foot: commanded foot motion, resolved-rate control with its
//! singularity policies, and the leg experiment of the report (a scenario in, samples and
//! a summary out), and the servo tracking of that experiment by the multibody leg.

pub mod command;
pub mod experiment;
pub mod resolved_rate;
pub mod servo_tracking;
