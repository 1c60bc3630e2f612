//! `hexabot plot samples.csv`: redraw a simulation's figures from its CSV, and the
//! dynamics figures (torques, tracking error) when the CSV has the multibody columns
//! (`tau1..3`, `e_q1..3`, `foot_error`; read by `formats/leg_samples.rs`). The torque limit
//! and the reference's name come from a `summary.json` beside the CSV when there is one.

use crate::formats::leg_samples;
use crate::output::StagedDir;
use anyhow::Result;
use clap::Args;
use std::path::PathBuf;

/// Redraw the figures (PNG + SVG) from a samples.csv written by `simulate` (with the
/// torque and tracking-error figures when it has the multibody columns).
#[derive(Debug, Args)]
pub struct PlotArgs {
    /// The samples.csv to read.
    #[arg(value_name = "SAMPLES_CSV")]
    pub csv: PathBuf,
    /// Output directory for the figures (replaced whole, atomically).
    #[arg(long, value_name = "DIR", default_value = "out/plots")]
    pub out: PathBuf,
}

/// Run `hexabot plot`.
pub fn run(args: &PlotArgs) -> Result<()> {
    crate::output::check_out_dir("--out", &args.out, &[&args.csv])?;
    let (trace, dynamics) = leg_samples::read_figures(&args.csv)?;
    let staged = StagedDir::new(&args.out)?;
    trace.render_all(staged.path())?;
    let mut figures = crate::figures::FIGURES.len();
    if let Some(d) = &dynamics {
        d.render(staged.path())?;
        figures += crate::figures::DYN_FIGURES.len();
    }
    let dir = staged.commit()?;
    outln!(
        "wrote {figures} figures ({} samples{}) to {}",
        trace.t.len(),
        if dynamics.is_some() {
            ", with the dynamics columns"
        } else {
            ""
        },
        dir.display()
    );
    Ok(())
}
