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
use serde::Serialize;
use std::fmt::Write as _;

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
    let report = LegReport::new(&leg);
    if args.json {
        // through a JSON value: every object's keys sorted, as the contract has them
        outln!("{}", serde_json::to_string_pretty(&serde_json::to_value(&report)?)?);
    } else {
        out!("{}", report.text(&leg));
    }
    Ok(())
}

/// One DH row, lengths in the length unit, angles in the angle unit.
#[derive(Debug, Serialize)]
struct FrameRow {
    name: String,
    joint: &'static str,
    #[serde(skip)]
    kind: JointKind,
    d: f64,
    alpha: f64,
    r: f64,
    theta: f64,
    /// Joint limits in `limits_unit`.
    limits: Option<[f64; 2]>,
    limits_unit: &'static str,
}

/// Grübler's count for the spatial chain.
#[derive(Debug, Serialize)]
struct Gruebler {
    links_including_ground: usize,
    joints: usize,
    dof: i64,
}

/// The reach of a leg of the report's structure, length unit.
#[derive(Debug, Serialize)]
struct Reach {
    max_horizontal_from_coxa_axis: f64,
    femur_joint_to_foot: [f64; 2],
}

/// One frame's inertial parameters: mass in kg, com in the length unit, inertia in kg·m².
#[derive(Debug, Serialize)]
struct InertialOut {
    frame: String,
    mass: f64,
    com: [f64; 3],
    inertia: Vec<[f64; 3]>,
}

/// A joint's friction and armature, SI.
#[derive(Debug, Serialize)]
struct JointDynamics {
    frame: String,
    joint: String,
    friction_viscous: f64,
    friction_viscous_unit: &'static str,
    friction_coulomb: f64,
    friction_coulomb_unit: &'static str,
    armature: f64,
    armature_unit: &'static str,
}

/// The `dynamics` object (module docs for the units).
#[derive(Debug, Serialize)]
struct Dynamics {
    /// Gravity in frame 0, m/s².
    gravity: [f64; 3],
    gravity_unit: &'static str,
    gravity_frame: &'static str,
    mass_unit: &'static str,
    com_unit: &'static str,
    inertia_unit: &'static str,
    inertia_about: &'static str,
    /// kg.
    total_mass: f64,
    inertial: Vec<InertialOut>,
    joints: Vec<JointDynamics>,
}

/// The report of `hexabot leg show`: printed as JSON (`--json`) or as text; masses and
/// inertias SI, the text converts them to the file's mass unit.
#[derive(Debug, Serialize)]
struct LegReport {
    name: String,
    source: String,
    length_unit: &'static str,
    angle_unit: &'static str,
    frames: Vec<FrameRow>,
    joints: usize,
    gruebler: Gruebler,
    reach: Option<Reach>,
    /// None when a prismatic joint has no limits.
    reach_upper_bound: Option<f64>,
    closed_form: bool,
    dynamics: Dynamics,
}

impl LegReport {
    fn new(leg: &LoadedLeg) -> Self {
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
        let frames = m
            .frames()
            .iter()
            .map(|f| {
                let prismatic = f.joint == JointKind::Prismatic;
                FrameRow {
                    name: f.name.clone(),
                    joint: f.joint.as_str(),
                    kind: f.joint,
                    d: lu.si_to_unit(f.d),
                    alpha: au.si_to_unit(f.alpha),
                    r: lu.si_to_unit(f.r),
                    theta: au.si_to_unit(f.theta),
                    limits: f.limits.map(|l| {
                        if prismatic {
                            [lu.si_to_unit(l.lower), lu.si_to_unit(l.upper)]
                        } else {
                            [au.si_to_unit(l.lower), au.si_to_unit(l.upper)]
                        }
                    }),
                    limits_unit: if prismatic { lu.as_str() } else { au.as_str() },
                }
            })
            .collect();
        LegReport {
            name: m.name().to_string(),
            source: leg.source.to_string(),
            length_unit: lu.as_str(),
            angle_unit: au.as_str(),
            frames,
            joints,
            gruebler: Gruebler {
                links_including_ground: links,
                joints,
                dof,
            },
            reach: g.map(|g| Reach {
                max_horizontal_from_coxa_axis: lu.si_to_unit(g.max_reach()),
                femur_joint_to_foot: [lu.si_to_unit(g.femur_reach().0), lu.si_to_unit(g.femur_reach().1)],
            }),
            reach_upper_bound: if prismatic_unbounded {
                None
            } else {
                Some(lu.si_to_unit(bound_m))
            },
            closed_form: g.is_some(),
            dynamics: Dynamics::new(leg),
        }
    }

    /// The report for people, in the leg file's units (masses in its mass unit).
    fn text(&self, leg: &LoadedLeg) -> String {
        let (l, a) = (self.length_unit, self.angle_unit);
        let mut out = format!("leg '{}' ({})\n", self.name, self.source);
        out.push_str("modified DH (Khalil): T_i^(i-1) = RotX(alpha) TransX(d) RotZ(theta) TransZ(r)\n");
        let _ = writeln!(
            out,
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
        for (i, f) in self.frames.iter().enumerate() {
            let theta = match f.kind {
                JointKind::Revolute => {
                    j += 1;
                    format!("q{j}{:+}", f.theta)
                }
                _ => format!("{}", f.theta),
            };
            let r = match f.kind {
                JointKind::Prismatic => {
                    j += 1;
                    format!("q{j}{:+}", f.r)
                }
                _ => format!("{}", f.r),
            };
            let lim = match f.limits {
                None if f.kind.is_joint() => "none".to_string(),
                None => "-".to_string(),
                Some([lower, upper]) => format!("[{lower}, {upper}] {}", f.limits_unit),
            };
            let _ = writeln!(
                out,
                "  {:>3} {:<10} {:<10} {:>10} {:>10} {:>10} {:>10}  {lim}",
                i + 1,
                f.name,
                f.joint,
                f.d,
                f.alpha,
                r,
                theta
            );
        }
        let Gruebler {
            links_including_ground: links,
            joints,
            dof,
        } = self.gruebler;
        let _ = writeln!(
            out,
            "degrees of freedom of the foot (Grübler, spatial): dof = 6(N - 1 - J) + sum f_i = 6({links} - 1 - {joints}) + {joints} = {dof}"
        );
        match (&self.reach, self.reach_upper_bound) {
            (Some(reach), _) => {
                let [lo, hi] = reach.femur_joint_to_foot;
                out.push_str("report's structure: closed-form FK, Jacobian and det J apply\n");
                let _ = writeln!(
                    out,
                    "reach: foot up to {:.6} {l} from the coxa axis (|L1| + |L2| + |L3|);",
                    reach.max_horizontal_from_coxa_axis
                );
                let _ = writeln!(
                    out,
                    "       foot distance from the femur joint in [{lo:.6}, {hi:.6}] {l} (||L2| - |L3||, |L2| + |L3|)"
                );
            }
            (None, None) => out.push_str("reach: unbounded (a prismatic joint has no limits)\n"),
            (None, Some(bound)) => {
                let _ = writeln!(
                    out,
                    "reach: at most {bound} {l} from frame 0's origin (sum of link offsets; an upper bound)"
                );
            }
        }
        out.push_str(&self.dynamics.text(leg));
        out
    }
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

impl Dynamics {
    fn new(leg: &LoadedLeg) -> Self {
        let (m, lu) = (&leg.model, leg.length_unit);
        let names = joint_names(leg);
        let inertial = m
            .frames()
            .iter()
            .filter_map(|f| f.inertial.map(|i| (f, i)))
            .map(|(f, i)| {
                let c = i.com();
                let ic = i.inertia_com();
                InertialOut {
                    frame: f.name.clone(),
                    mass: i.mass(),
                    com: [lu.si_to_unit(c.x), lu.si_to_unit(c.y), lu.si_to_unit(c.z)],
                    inertia: (0..3).map(|r| [ic[(r, 0)], ic[(r, 1)], ic[(r, 2)]]).collect(),
                }
            })
            .collect();
        let joints = m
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
                JointDynamics {
                    frame: f.name.clone(),
                    joint: q.clone(),
                    friction_viscous: f.friction.viscous,
                    friction_viscous_unit: visc,
                    friction_coulomb: f.friction.coulomb,
                    friction_coulomb_unit: coul,
                    armature: f.armature,
                    armature_unit: arm,
                }
            })
            .collect();
        let g = m.gravity();
        Dynamics {
            gravity: [g.x, g.y, g.z],
            gravity_unit: "m/s^2",
            gravity_frame: "frame 0",
            mass_unit: "kg",
            com_unit: lu.as_str(),
            inertia_unit: "kg·m^2",
            inertia_about:
                "the centre of mass, axes of the frame (symmetric 3×3, products of inertia with the tensor's sign)",
            total_mass: m
                .frames()
                .iter()
                .filter_map(|f| f.inertial)
                .map(|i| i.mass())
                .sum::<f64>(),
            inertial,
            joints,
        }
    }

    /// The dynamics part of the text output: masses and inertias in the file's mass unit.
    fn text(&self, leg: &LoadedLeg) -> String {
        let (lu, mu) = (leg.length_unit, leg.mass_unit);
        let (l, mname) = (lu.as_str(), mu.as_str());
        let g = self.gravity;
        let mut out = format!("gravity: ({}, {}, {}) m/s^2 in frame 0\n", g[0], g[1], g[2]);
        if self.inertial.is_empty() {
            out.push_str("inertial parameters: none (the file gives no masses; dynamics commands need them)\n");
        } else {
            let _ = writeln!(
                out,
                "inertial parameters (in each frame; inertia about the centre of mass, frame axes, {mname}·{l}^2):"
            );
            let (mass_head, com_head) = (format!("mass [{mname}]"), format!("com [{l}]"));
            let _ = writeln!(
                out,
                "  {:<10} {mass_head:>10} {com_head:>28}   inertia [{mname}·{l}^2]: [[ixx ixy ixz] [ixy iyy iyz] [ixz iyz izz]]",
                "frame"
            );
            let inertia = |v: f64| num(inertia_from_si(v, mu, lu));
            for i in &self.inertial {
                let c = i.com;
                let row = |r: usize| {
                    let ic = i.inertia[r];
                    format!("[{} {} {}]", inertia(ic[0]), inertia(ic[1]), inertia(ic[2]))
                };
                let _ = writeln!(
                    out,
                    "  {:<10} {:>10} {:>28}   [{} {} {}]",
                    i.frame,
                    num(mu.si_to_unit(i.mass)),
                    format!("({}, {}, {})", num(c[0]), num(c[1]), num(c[2])),
                    row(0),
                    row(1),
                    row(2)
                );
            }
            let _ = writeln!(out, "  total mass {} {mname}", num(mu.si_to_unit(self.total_mass)));
        }
        if self.joints.is_empty() {
            out.push_str("joint friction and armature: none\n");
        } else {
            out.push_str("joint friction and armature (SI; N·s/m, N, kg for a prismatic joint):\n");
            let _ = writeln!(
                out,
                "  {:<10} {:<5} {:>22} {:>22} {:>18}",
                "frame", "joint", "viscous [N·m·s/rad]", "Coulomb [N·m]", "armature [kg·m^2]"
            );
            for j in &self.joints {
                let _ = writeln!(
                    out,
                    "  {:<10} {:<5} {:>22} {:>22} {:>18}",
                    j.frame, j.joint, j.friction_viscous, j.friction_coulomb, j.armature
                );
            }
        }
        out
    }
}
