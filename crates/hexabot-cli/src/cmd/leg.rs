//! `hexabot leg show`: the DH table, the foot's degrees of freedom and the reach.

use super::LegArg;
use crate::leg_file;
use anyhow::Result;
use clap::{Args, Subcommand};
use hexabot::JointKind;
use serde_json::json;

/// Leg models.
#[derive(Debug, Subcommand)]
pub enum LegCmd {
    /// Print the DH table, the foot's degrees of freedom (Grübler) and the leg's reach.
    Show(ShowArgs),
}

/// Options of `hexabot leg show`.
#[derive(Debug, Args)]
pub struct ShowArgs {
    #[command(flatten)]
    leg: LegArg,
    /// Print JSON instead of a table.
    #[arg(long)]
    pub json: bool,
}

impl LegCmd {
    /// Did the user ask for JSON?
    pub fn json(&self) -> bool {
        match self {
            LegCmd::Show(a) => a.json,
        }
    }
}

/// Run `hexabot leg ...`.
pub fn run(cmd: &LegCmd) -> Result<()> {
    match cmd {
        LegCmd::Show(args) => show(args),
    }
}

fn show(args: &ShowArgs) -> Result<()> {
    let leg = leg_file::load(args.leg.leg.as_deref())?;
    let m = &leg.model;
    let (lu, au) = (leg.length_unit, leg.angle_unit);
    // Grübler for spatial mechanisms: dof = 6(N − 1 − J) + Σ f_i, with N links including
    // the ground; in a serial chain every joint adds one link (fixed rows add none).
    let joints = m.dof();
    let links = joints + 1;
    let dof = 6 * (links as i64 - 1 - joints as i64) + joints as i64;
    // An upper bound on reach for any chain: the sum of the link offsets (and prismatic ranges).
    let bound_m: f64 = m
        .frames()
        .iter()
        .map(|f| {
            let stroke = match (f.joint, f.limits) {
                (JointKind::Prismatic, Some(l)) => l.lower.abs().max(l.upper.abs()),
                _ => 0.0,
            };
            f.d.abs() + f.r.abs() + stroke
        })
        .sum();
    let prismatic_unbounded = m
        .frames()
        .iter()
        .any(|f| f.joint == JointKind::Prismatic && f.limits.is_none());
    let g = m.geometry();
    if args.json {
        let rows: Vec<_> = m
            .frames()
            .iter()
            .map(|f| {
                let lim_unit = if f.joint == JointKind::Prismatic {
                    lu.as_str()
                } else {
                    au.as_str()
                };
                let lim = f.limits.map(|l| {
                    if f.joint == JointKind::Prismatic {
                        [lu.si_to_unit(l.lower), lu.si_to_unit(l.upper)]
                    } else {
                        [au.si_to_unit(l.lower), au.si_to_unit(l.upper)]
                    }
                });
                json!({"name": f.name, "joint": f.joint.as_str(), "d": lu.si_to_unit(f.d), "alpha": au.si_to_unit(f.alpha),
                       "r": lu.si_to_unit(f.r), "theta": au.si_to_unit(f.theta), "limits": lim, "limits_unit": lim_unit})
            })
            .collect();
        let out = json!({
            "name": m.name(), "source": leg.source, "length_unit": lu.as_str(), "angle_unit": au.as_str(),
            "frames": rows, "joints": joints,
            "gruebler": {"links_including_ground": links, "joints": joints, "dof": dof},
            "reach": g.map(|g| json!({
                "max_horizontal_from_coxa_axis": lu.si_to_unit(g.max_reach()),
                "femur_joint_to_foot": [lu.si_to_unit(g.femur_reach().0), lu.si_to_unit(g.femur_reach().1)],
            })),
            "reach_upper_bound": if prismatic_unbounded { None } else { Some(lu.si_to_unit(bound_m)) },
            "closed_form": g.is_some(),
        });
        println!("{}", serde_json::to_string_pretty(&out)?);
        return Ok(());
    }
    let (l, a) = (lu.as_str(), au.as_str());
    println!("leg '{}' ({})", m.name(), leg.source);
    println!("modified DH (Khalil): T_i^(i-1) = RotX(alpha) TransX(d) RotZ(theta) TransZ(r)");
    println!(
        "  {:>3} {:<10} {:<10} {:>10} {:>10} {:>10} {:>10}  limits",
        "i",
        "frame",
        "joint",
        format!("d [{l}]"),
        format!("alpha [{a}]"),
        format!("r [{l}]"),
        format!("theta [{a}]")
    );
    let mut j = 0;
    for (i, f) in m.frames().iter().enumerate() {
        let theta = match f.joint {
            JointKind::Revolute => {
                j += 1;
                format!("q{j}{:+}", au.si_to_unit(f.theta))
            }
            _ => format!("{}", au.si_to_unit(f.theta)),
        };
        let r = match f.joint {
            JointKind::Prismatic => {
                j += 1;
                format!("q{j}{:+}", lu.si_to_unit(f.r))
            }
            _ => format!("{}", lu.si_to_unit(f.r)),
        };
        let lim = match f.limits {
            None if f.joint.is_joint() => "none".to_string(),
            None => "-".to_string(),
            Some(lm) if f.joint == JointKind::Prismatic => {
                format!("[{}, {}] {l}", lu.si_to_unit(lm.lower), lu.si_to_unit(lm.upper))
            }
            Some(lm) => format!("[{}, {}] {a}", au.si_to_unit(lm.lower), au.si_to_unit(lm.upper)),
        };
        println!(
            "  {:>3} {:<10} {:<10} {:>10} {:>10} {:>10} {:>10}  {lim}",
            i + 1,
            f.name,
            f.joint.as_str(),
            lu.si_to_unit(f.d),
            au.si_to_unit(f.alpha),
            r,
            theta
        );
    }
    println!(
        "degrees of freedom of the foot (Grübler, spatial): dof = 6(N - 1 - J) + sum f_i = 6({links} - 1 - {joints}) + {joints} = {dof}"
    );
    match g {
        Some(g) => {
            let (lo, hi) = g.femur_reach();
            println!("report's structure: closed-form FK, Jacobian and det J apply");
            println!(
                "reach: foot up to {:.6} {l} from the coxa axis (|L1| + |L2| + |L3|);",
                lu.si_to_unit(g.max_reach())
            );
            println!(
                "       foot distance from the femur joint in [{:.6}, {:.6}] {l} (||L2| - |L3||, |L2| + |L3|)",
                lu.si_to_unit(lo),
                lu.si_to_unit(hi)
            );
        }
        None if prismatic_unbounded => println!("reach: unbounded (a prismatic joint has no limits)"),
        None => println!(
            "reach: at most {} {l} from frame 0's origin (sum of link offsets; an upper bound)",
            lu.si_to_unit(bound_m)
        ),
    }
    Ok(())
}
