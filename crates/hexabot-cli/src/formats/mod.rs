//! One home per file format the command reads or writes: its columns, its writer and its
//! reader, so that the commands that write a file and those that read it back agree.
//!
//! The `NAME [UNIT]` grammar of every header cell, the columns of both `samples.csv`
//! files and the summary structures live in `hexabot_formats`, shared with the Python
//! package; here are the command's writers and readers of them:
//!
//! - `batch.rs`: the batch CSV of joint configurations (`fk`/`jacobian --input`) and its
//!   output rows.
//! - `leg_samples.rs`: the leg experiment's `samples.csv` (`simulate`; read by `plot` and
//!   `view --replay`), with the multibody columns of a `[dynamics]` run.
//! - `walk_samples.rs`: the walk's `samples.csv` (`walk`; read by `view --robot --replay`).

pub mod batch;
pub use hexabot_formats::header;
pub mod leg_samples;
pub mod table;
pub mod walk_samples;
