//! hexabot's file formats, in one home shared by the command (`hexabot-cli`) and the
//! Python package (`hexabot-py`): each file the project reads, from text (with a source
//! name for messages) to the library's specs and scenarios, and the columns and
//! structures of what it writes.
//!
//! This crate may read files (`load`) but writes none, prints nothing and knows no
//! flags. Values become SI (m, rad, s, kg, N·m) here, through [`units`]. Errors are
//! [`FormatError`]s naming the file, the field and the value; their text is the
//! command's message.
//!
//! - [`units`]: the unit words of files (`mm`, `deg`, `g`) and their conversions;
//! - [`input`]: files read with a size cap, messages cut and stripped of controls;
//! - [`fixed_len`]: fixed-length arrays in files refuse any other count;
//! - [`leg_file`], [`robot_file`], [`scenario_file`] (with its [`dynamics_table`]),
//!   [`walk_scenario_file`]: the TOML readers;
//! - [`header`]: the `NAME [UNIT]` grammar of every CSV header cell; [`mod@column`]: a
//!   column's name, unit and printing;
//! - [`leg_samples`], [`walk_samples`]: the columns of the leg experiment's and the
//!   walk's `samples.csv` (names, units, values per sample);
//! - [`experiment`]: a loaded scenario run as `hexabot simulate` runs it (the kinematic
//!   run, then the multibody run of `[dynamics]`), row by row;
//! - [`leg_summary`], [`walk_summary`]: the leg experiment's and the walk's `summary.json`
//!   (`#[derive(Serialize)]`).
//!
//! ```
//! let leg = hexabot_formats::leg_file::parse(hexabot_formats::leg_file::SEED_LEG_TOML, "seed")?;
//! assert_eq!(leg.model.dof(), 3);
//! let bad = hexabot_formats::leg_file::parse("name = 1", "x.toml").unwrap_err();
//! assert_eq!(bad.file(), "x.toml");
//! # Ok::<(), hexabot_formats::FormatError>(())
//! ```

pub mod column;
pub mod dynamics_table;
pub mod error;
pub mod experiment;
pub mod fixed_len;
pub mod header;
pub mod input;
pub mod leg_file;
pub mod leg_samples;
pub mod leg_summary;
pub mod robot_file;
pub mod scenario_file;
pub mod units;
pub mod walk_samples;
pub mod walk_scenario_file;
pub mod walk_summary;

pub use error::FormatError;

/// A reader's result.
pub type Result<T> = std::result::Result<T, FormatError>;
