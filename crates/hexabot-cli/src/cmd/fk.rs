//! `hexabot fk`: forward kinematics of one configuration.

use crate::args::{JointsOrBatch, LegArg};
use crate::leg_file::LoadedLeg;
use crate::report::matrix_rows;
use anyhow::Result;
use clap::Args;
use serde::Serialize;
use std::fmt::Write as _;

/// Forward kinematics: every frame's pose in frame 0 and the foot position.
#[derive(Debug, Args)]
pub struct FkArgs {
    #[command(flatten)]
    leg: LegArg,
    #[command(flatten)]
    joints: JointsOrBatch,
    /// Print JSON: {"q", "foot", "transform", "frames", "length_unit"} (angles in rad).
    #[arg(long, conflicts_with = "input")]
    pub json: bool,
}

/// Run `hexabot fk`.
pub fn run(args: &FkArgs) -> Result<()> {
    crate::batch_run::one_or_batch(
        &args.leg,
        &args.joints,
        args.json,
        crate::formats::batch::BatchKind::Foot,
        FkReport::new,
        FkReport::text,
    )
}

/// One frame of the report: its name, origin and pose in frame 0.
#[derive(Debug, Serialize)]
struct FrameOut {
    name: String,
    /// Origin in frame 0, length unit.
    origin: [f64; 3],
    /// 4×4 pose, translation in the length unit.
    transform: Vec<[f64; 4]>,
}

/// The report of `hexabot fk`: printed as JSON (`--json`) or as text.
#[derive(Debug, Serialize)]
struct FkReport {
    /// Joint values, output units (`q_units`).
    q: Vec<f64>,
    q_units: Vec<&'static str>,
    /// The foot in frame 0, length unit.
    foot: [f64; 3],
    /// The foot frame's pose in frame 0.
    transform: Vec<[f64; 4]>,
    frames: Vec<FrameOut>,
    length_unit: &'static str,
}

impl FkReport {
    fn new(leg: &LoadedLeg, q: &[f64]) -> Result<Self> {
        let scale = 1.0 / leg.length_unit.metres();
        let poses = hexabot::kinematics::fk::frame_poses(&leg.model, q)?;
        let foot_tf = hexabot::kinematics::fk::foot_transform(&leg.model, q)?;
        let foot = foot_tf.translation.vector * scale;
        let frames = leg
            .model
            .frames()
            .iter()
            .zip(&poses)
            .map(|(f, t)| {
                let o = t.translation.vector * scale;
                FrameOut {
                    name: f.name.clone(),
                    origin: [o.x, o.y, o.z],
                    transform: matrix_rows(t, scale),
                }
            })
            .collect();
        Ok(FkReport {
            q: (0..q.len()).map(|j| leg.joint_from_si(j, q[j])).collect(),
            q_units: (0..q.len()).map(|j| leg.joint_unit(j)).collect(),
            foot: [foot.x, foot.y, foot.z],
            transform: matrix_rows(&foot_tf, scale),
            frames,
            length_unit: leg.length_unit.as_str(),
        })
    }

    /// The report for people: frame origins, the foot, the foot frame's pose.
    fn text(&self, leg: &LoadedLeg) -> String {
        let u = self.length_unit;
        let mut out = format!("leg '{}' ({})\n", leg.model.name(), leg.source);
        let _ = writeln!(out, "frame origins in frame 0 [{u}]:");
        let _ = writeln!(out, "  {:<12} {:>12} {:>12} {:>12}", "frame", "x", "y", "z");
        for f in &self.frames {
            let o = f.origin;
            let _ = writeln!(out, "  {:<12} {:>12.4} {:>12.4} {:>12.4}", f.name, o[0], o[1], o[2]);
        }
        let p = self.foot;
        let _ = writeln!(out, "foot [{u}]: ({:.4}, {:.4}, {:.4})", p[0], p[1], p[2]);
        let _ = writeln!(out, "T_{}^0 (rotation; translation in {u}):", self.frames.len());
        for row in &self.transform {
            let _ = writeln!(
                out,
                "  [{:>10.6} {:>10.6} {:>10.6} {:>12.4}]",
                row[0], row[1], row[2], row[3]
            );
        }
        out
    }
}
