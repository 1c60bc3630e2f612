//! Option groups that several subcommands flatten into their arguments.

use clap::Args;
use std::path::PathBuf;

/// `--leg FILE`: a leg file (TOML); the embedded default leg when omitted.
#[derive(Debug, Clone, Args)]
pub struct LegArg {
    /// Leg file (TOML, modified-DH table); the embedded default leg (models/seed-leg.toml) when omitted.
    #[arg(long, value_name = "FILE")]
    pub leg: Option<PathBuf>,
}

/// `--q Q1,Q2,...` and `--deg`.
#[derive(Debug, Clone, Args)]
pub struct JointArg {
    /// Joint values, comma-separated: rad (deg with --deg) for revolute joints, the leg
    /// file's length unit for prismatic ones. Negative values work: --q -30,20,-110.
    #[arg(long, value_name = "Q1,Q2,...", allow_hyphen_values = true)]
    pub q: String,
    /// Revolute joint values are in degrees (JSON output stays in radians).
    #[arg(long)]
    pub deg: bool,
}

/// `--q Q1,Q2,...` and `--deg` for one configuration, or `--input FILE.csv` [`--out FILE`]
/// for a batch (`formats/batch.rs`: a header `q1 [rad],q2 [deg],...` names each column's unit).
#[derive(Debug, Clone, Args)]
pub struct JointsOrBatch {
    /// Joint values, comma-separated: rad (deg with --deg) for revolute joints, the leg
    /// file's length unit for prismatic ones. Negative values work: --q -30,20,-110.
    #[arg(
        long,
        value_name = "Q1,Q2,...",
        allow_hyphen_values = true,
        required_unless_present = "input"
    )]
    pub q: Option<String>,
    /// Revolute joint values are in degrees (JSON output stays in radians).
    #[arg(long, conflicts_with = "input")]
    pub deg: bool,
    /// Batch: a CSV of configurations, one per line, under a header naming each column's
    /// unit, e.g. `q1 [deg],q2 [deg],q3 [deg]` (revolute: rad|deg; prismatic: mm|m).
    /// Writes one CSV row per configuration.
    #[arg(long, value_name = "FILE.csv", conflicts_with = "q")]
    pub input: Option<PathBuf>,
    /// With --input: write the CSV here (atomically) instead of to stdout.
    #[arg(long, value_name = "FILE", requires = "input")]
    pub out: Option<PathBuf>,
}
