//! One home per file format the command reads or writes: its columns, its writer and its
//! reader, so that the commands that write a file and those that read it back agree.
//!
//! - `header.rs`: the `NAME [UNIT]` grammar of every header cell.
//! - `batch.rs`: the batch CSV of joint configurations (`fk`/`jacobian --input`) and its
//!   output rows.
//! - `leg_samples.rs`: the leg experiment's `samples.csv` (`simulate`; read by `plot` and
//!   `view --replay`), with the multibody columns of a `[dynamics]` run.
//! - `walk_samples.rs`: the walk's `samples.csv` (`walk`; read by `view --robot --replay`).

pub mod batch;
pub mod header;
pub mod leg_samples;
pub mod table;
pub mod walk_samples;
