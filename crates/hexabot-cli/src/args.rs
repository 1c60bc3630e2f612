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

/// A flag taking one of a file format's words (`--integrator rk4`, `--gait wave`): the
/// words are the reader's (`hexabot_formats`), the help beside each is the command's.
macro_rules! word_flag {
    ($(#[$doc:meta])* $flag:ident($word:ty) { $($variant:ident: $help:literal),+ $(,)? }) => {
        $(#[$doc])*
        #[derive(Debug, Clone, Copy, PartialEq, Eq)]
        pub struct $flag(pub $word);

        impl clap::ValueEnum for $flag {
            fn value_variants<'a>() -> &'a [Self] {
                &[$($flag(<$word>::$variant)),+]
            }
            fn to_possible_value(&self) -> Option<clap::builder::PossibleValue> {
                let help = match self.0 {
                    $(<$word>::$variant => $help),+
                };
                Some(clap::builder::PossibleValue::new(self.0.as_str()).help(help))
            }
        }
    };
}

word_flag! {
    /// `--integrator`: `euler` or `rk4`.
    IntegratorFlag(hexabot_formats::scenario_file::IntegratorWord) {
        Euler: "Explicit forward Euler",
        Rk4: "Classical fourth-order Runge–Kutta",
    }
}

word_flag! {
    /// `--policy`: `none`, `stop`, `damp` or `scale`.
    PolicyFlag(hexabot_formats::scenario_file::PolicyWord) {
        None: "Detect and report only (the seed's behaviour)",
        Stop: "Halt the leg at the first near-singular sample",
        Damp: "Damped least squares inside the threshold",
        Scale: "Slow the command down while approaching the singularity",
    }
}

word_flag! {
    /// `--gait`: `tripod`, `ripple`, `wave` or `tetrapod`.
    GaitFlag(hexabot_formats::walk_scenario_file::GaitWord) {
        Tripod: "Two alternating tripods, duty factor 1/2",
        Ripple: "One leg per side, sides half a cycle apart, duty factor 3/4",
        Wave: "One leg at a time, duty factor 5/6",
        Tetrapod: "Diagonal pairs in turn, duty factor 2/3",
    }
}

word_flag! {
    /// `--swing`: `ellipse`, `bezier` or `cycloid`.
    SwingFlag(hexabot_formats::walk_scenario_file::SwingWord) {
        Ellipse: "Half an ellipse (the seed report's elliptic step)",
        Bezier: "Cubic Bézier",
        Cycloid: "Cycloid",
    }
}
