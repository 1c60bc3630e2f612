//! `hexabot fk`: forward kinematics of one configuration.

use crate::args::{JointsOrBatch, LegArg};
use crate::report::matrix_rows;
use crate::{joints, leg_file};
use anyhow::Result;
use clap::Args;
use serde_json::json;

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
    let leg = leg_file::load(args.leg.leg.as_deref())?;
    if let Some(input) = &args.joints.input {
        return crate::batch_run::run(
            &leg,
            input,
            args.joints.out.as_ref(),
            crate::formats::batch::BatchKind::Foot,
        );
    }
    let q_text = args.joints.q.as_deref().unwrap_or_default(); // clap requires --q without --input
    let typed = joints::parse_list(q_text, "--q")?;
    let q = joints::typed_to_si(&leg, &typed, args.joints.deg, "--q")?;
    let lu = leg.length_unit;
    let scale = 1.0 / lu.metres();
    let poses = hexabot::kinematics::fk::frame_poses(&leg.model, &q)?;
    let foot_tf = hexabot::kinematics::fk::foot_transform(&leg.model, &q)?;
    let foot = foot_tf.translation.vector * scale;
    if args.json {
        let frames: Vec<_> = leg
            .model
            .frames()
            .iter()
            .zip(&poses)
            .map(|(f, t)| {
                let o = t.translation.vector * scale;
                json!({"name": f.name, "origin": [o.x, o.y, o.z], "transform": matrix_rows(t, scale)})
            })
            .collect();
        let out = json!({
            "q": (0..q.len()).map(|j| leg.joint_from_si(j, q[j])).collect::<Vec<_>>(),
            "q_units": (0..q.len()).map(|j| leg.joint_unit(j)).collect::<Vec<_>>(),
            "foot": [foot.x, foot.y, foot.z],
            "transform": matrix_rows(&foot_tf, scale),
            "frames": frames,
            "length_unit": lu.as_str(),
        });
        println!("{}", serde_json::to_string_pretty(&out)?);
        return Ok(());
    }
    let u = lu.as_str();
    println!("leg '{}' ({})", leg.model.name(), leg.source);
    println!("frame origins in frame 0 [{u}]:");
    println!("  {:<12} {:>12} {:>12} {:>12}", "frame", "x", "y", "z");
    for (f, t) in leg.model.frames().iter().zip(&poses) {
        let o = t.translation.vector * scale;
        println!("  {:<12} {:>12.4} {:>12.4} {:>12.4}", f.name, o.x, o.y, o.z);
    }
    println!("foot [{u}]: ({:.4}, {:.4}, {:.4})", foot.x, foot.y, foot.z);
    println!("T_{}^0 (rotation; translation in {u}):", leg.model.frames().len());
    for row in matrix_rows(&foot_tf, scale) {
        println!(
            "  [{:>10.6} {:>10.6} {:>10.6} {:>12.4}]",
            row[0], row[1], row[2], row[3]
        );
    }
    Ok(())
}
