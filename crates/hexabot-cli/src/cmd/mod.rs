//! One module per subcommand; shared option groups here.

pub mod fk;
pub mod jacobian;
pub mod leg;
pub mod view;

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

/// 4×4 homogeneous matrix as rows, translation converted by `scale` (m → output unit).
pub fn matrix_rows(t: &nalgebra::IsometryMatrix3<f64>, scale: f64) -> Vec<[f64; 4]> {
    let m = t.to_homogeneous();
    (0..4)
        .map(|i| {
            let s = if i < 3 { scale } else { 1.0 };
            [m[(i, 0)], m[(i, 1)], m[(i, 2)], m[(i, 3)] * s]
        })
        .collect()
}
