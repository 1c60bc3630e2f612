//! `hexabot leg show`: the DH table, the foot's degrees of freedom, the reach, and the
//! dynamics the file gives: per frame mass, centre of mass and inertia tensor about it
//! (in that frame), gravity in frame 0, and joint friction and armature when present.
//!
//! Units: the text uses the leg file's units (mass in `mass_unit`, com in
//! `length_unit`, inertia in mass_unit·length_unit²; friction and armature SI); JSON
//! gives lengths in `length_unit` as every command does, and masses, inertias,
//! friction and armature in SI (kg, kg·m², N·m·s/rad, N·m), each unit named beside it.

use crate::args::LegArg;
use crate::leg_file::{self, LoadedLeg};
use crate::units::inertia_from_si;
use anyhow::Result;
use clap::{Args, Subcommand};
use hexabot::JointKind;
use serde_json::{json, Value};

/// Leg models.
#[derive(Debug, Subcommand)]
pub enum LegCmd {
    /// Print the DH table, the foot's degrees of freedom (Grübler), the leg's reach, and its
    /// inertial parameters, gravity, friction and armature.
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
            "dynamics": dynamics_json(&leg),
        });
        outln!("{}", serde_json::to_string_pretty(&out)?);
        return Ok(());
    }
    let (l, a) = (lu.as_str(), au.as_str());
    outln!("leg '{}' ({})", m.name(), leg.source);
    outln!("modified DH (Khalil): T_i^(i-1) = RotX(alpha) TransX(d) RotZ(theta) TransZ(r)");
    outln!(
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
        outln!(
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
    outln!(
        "degrees of freedom of the foot (Grübler, spatial): dof = 6(N - 1 - J) + sum f_i = 6({links} - 1 - {joints}) + {joints} = {dof}"
    );
    match g {
        Some(g) => {
            let (lo, hi) = g.femur_reach();
            outln!("report's structure: closed-form FK, Jacobian and det J apply");
            outln!(
                "reach: foot up to {:.6} {l} from the coxa axis (|L1| + |L2| + |L3|);",
                lu.si_to_unit(g.max_reach())
            );
            outln!(
                "       foot distance from the femur joint in [{:.6}, {:.6}] {l} (||L2| - |L3||, |L2| + |L3|)",
                lu.si_to_unit(lo),
                lu.si_to_unit(hi)
            );
        }
        None if prismatic_unbounded => outln!("reach: unbounded (a prismatic joint has no limits)"),
        None => outln!(
            "reach: at most {} {l} from frame 0's origin (sum of link offsets; an upper bound)",
            lu.si_to_unit(bound_m)
        ),
    }
    print_dynamics(&leg)?;
    Ok(())
}

/// A number for the text table: six decimals (trailing zeros dropped) between 1e-3 and
/// 1e6, else six significant digits in exponent form.
fn num(v: f64) -> String {
    let v = crate::units::for_message(v);
    if v == 0.0 {
        "0".into()
    } else if (1e-3..1e6).contains(&v.abs()) {
        let s = format!("{v:.6}");
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        format!("{v:.5e}")
    }
}

/// Name of the joint variable of frame `i` (`q1`…) or `-` for a fixed row.
fn joint_names(leg: &LoadedLeg) -> Vec<String> {
    let mut j = 0;
    leg.model
        .frames()
        .iter()
        .map(|f| {
            if f.joint.is_joint() {
                j += 1;
                format!("q{j}")
            } else {
                "-".to_string()
            }
        })
        .collect()
}

/// The `dynamics` object of `leg show --json` (module docs for the units).
fn dynamics_json(leg: &LoadedLeg) -> Value {
    let (m, lu) = (&leg.model, leg.length_unit);
    let names = joint_names(leg);
    let inertial: Vec<Value> = m
        .frames()
        .iter()
        .filter_map(|f| f.inertial.map(|i| (f, i)))
        .map(|(f, i)| {
            let c = i.com();
            let ic = i.inertia_com();
            json!({
                "frame": f.name,
                "mass": i.mass(),
                "com": [lu.si_to_unit(c.x), lu.si_to_unit(c.y), lu.si_to_unit(c.z)],
                "inertia": (0..3).map(|r| [ic[(r, 0)], ic[(r, 1)], ic[(r, 2)]]).collect::<Vec<_>>(),
            })
        })
        .collect();
    let joints: Vec<Value> = m
        .frames()
        .iter()
        .zip(&names)
        .filter(|(f, _)| {
            f.joint.is_joint() && (f.friction.viscous != 0.0 || f.friction.coulomb != 0.0 || f.armature != 0.0)
        })
        .map(|(f, q)| {
            let (visc, coul, arm) = match f.joint {
                JointKind::Prismatic => ("N·s/m", "N", "kg"),
                _ => ("N·m·s/rad", "N·m", "kg·m^2"),
            };
            json!({
                "frame": f.name, "joint": q,
                "friction_viscous": f.friction.viscous, "friction_viscous_unit": visc,
                "friction_coulomb": f.friction.coulomb, "friction_coulomb_unit": coul,
                "armature": f.armature, "armature_unit": arm,
            })
        })
        .collect();
    let g = m.gravity();
    json!({
        "gravity": [g.x, g.y, g.z],
        "gravity_unit": "m/s^2",
        "gravity_frame": "frame 0",
        "mass_unit": "kg",
        "com_unit": lu.as_str(),
        "inertia_unit": "kg·m^2",
        "inertia_about": "the centre of mass, axes of the frame (symmetric 3×3, products of inertia with the tensor's sign)",
        "total_mass": m.frames().iter().filter_map(|f| f.inertial).map(|i| i.mass()).sum::<f64>(),
        "inertial": inertial,
        "joints": joints,
    })
}

/// The dynamics part of the text output (module docs for the units).
fn print_dynamics(leg: &LoadedLeg) -> anyhow::Result<()> {
    let (m, lu, mu) = (&leg.model, leg.length_unit, leg.mass_unit);
    let (l, mname) = (lu.as_str(), mu.as_str());
    let g = m.gravity();
    outln!("gravity: ({}, {}, {}) m/s^2 in frame 0", g.x, g.y, g.z);
    let with_inertia: Vec<_> = m.frames().iter().filter_map(|f| f.inertial.map(|i| (f, i))).collect();
    if with_inertia.is_empty() {
        outln!("inertial parameters: none (the file gives no masses; dynamics commands need them)");
    } else {
        outln!("inertial parameters (in each frame; inertia about the centre of mass, frame axes, {mname}·{l}^2):");
        let (mass_head, com_head) = (format!("mass [{mname}]"), format!("com [{l}]"));
        outln!(
            "  {:<10} {mass_head:>10} {com_head:>28}   inertia [{mname}·{l}^2]: [[ixx ixy ixz] [ixy iyy iyz] [ixz iyz izz]]",
            "frame"
        );
        let inertia = |v: f64| num(inertia_from_si(v, mu, lu));
        for (f, i) in &with_inertia {
            let c = i.com();
            let ic = i.inertia_com();
            let row = |r: usize| {
                format!(
                    "[{} {} {}]",
                    inertia(ic[(r, 0)]),
                    inertia(ic[(r, 1)]),
                    inertia(ic[(r, 2)])
                )
            };
            outln!(
                "  {:<10} {:>10} {:>28}   [{} {} {}]",
                f.name,
                num(mu.si_to_unit(i.mass())),
                format!(
                    "({}, {}, {})",
                    num(lu.si_to_unit(c.x)),
                    num(lu.si_to_unit(c.y)),
                    num(lu.si_to_unit(c.z))
                ),
                row(0),
                row(1),
                row(2)
            );
        }
        let total: f64 = with_inertia.iter().map(|(_, i)| i.mass()).sum();
        outln!("  total mass {} {mname}", num(mu.si_to_unit(total)));
    }
    let names = joint_names(leg);
    let extra: Vec<_> = m
        .frames()
        .iter()
        .zip(&names)
        .filter(|(f, _)| {
            f.joint.is_joint() && (f.friction.viscous != 0.0 || f.friction.coulomb != 0.0 || f.armature != 0.0)
        })
        .collect();
    if extra.is_empty() {
        outln!("joint friction and armature: none");
    } else {
        outln!("joint friction and armature (SI; N·s/m, N, kg for a prismatic joint):");
        outln!(
            "  {:<10} {:<5} {:>22} {:>22} {:>18}",
            "frame",
            "joint",
            "viscous [N·m·s/rad]",
            "Coulomb [N·m]",
            "armature [kg·m^2]"
        );
        for (f, q) in extra {
            outln!(
                "  {:<10} {:<5} {:>22} {:>22} {:>18}",
                f.name,
                q,
                f.friction.viscous,
                f.friction.coulomb,
                f.armature
            );
        }
    }
    Ok(())
}
