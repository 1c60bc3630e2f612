//! A configuration's singularity classification in output units: the `singularity`
//! object of the JSON contract (`jacobian --json`, `singularity --q --json`, the view's
//! `/api/fk`) and its text lines.

use crate::leg_file::LoadedLeg;
use hexabot::kinematics::singularity::Classification;
use hexabot::JointKind;
use nalgebra::DMatrix;
use serde::Serialize;

/// The `singularity` object: singular, rank, sigma_min, the loci approached, every
/// locus's distance.
#[derive(Debug, Clone, Serialize)]
pub struct Singularity {
    /// Numerically singular.
    pub singular: bool,
    /// Rank of the position Jacobian.
    pub rank: usize,
    /// Smallest singular value, output units.
    pub sigma_min: f64,
    /// The loci the configuration is on or near (`knee_straight_or_folded`, ...).
    pub loci: Vec<&'static str>,
    /// Every locus with its distance.
    pub distances: Vec<LocusDistance>,
}

/// One locus and how far the configuration is from it.
#[derive(Debug, Clone, Serialize)]
pub struct LocusDistance {
    /// Stable identifier of the locus.
    pub locus: &'static str,
    /// Distance, in `distance_unit`.
    pub distance: f64,
    /// The leg's length unit for the coxa axis, else the library's unit (rad).
    pub distance_unit: &'static str,
    /// On the locus.
    pub on: bool,
    /// Within the tolerance of the locus.
    pub near: bool,
}

impl Singularity {
    /// The classification `c` with lengths in `leg`'s unit; `sigma_min_out` is already in
    /// output units.
    pub fn new(leg: &LoadedLeg, c: &Classification, sigma_min_out: f64) -> Self {
        let lu = leg.length_unit;
        let distances = c
            .loci
            .iter()
            .map(|l| {
                let (distance, distance_unit) = match l.locus.distance_unit() {
                    "m" => (lu.si_to_unit(l.distance), lu.as_str()),
                    u => (l.distance, u),
                };
                LocusDistance {
                    locus: l.locus.as_str(),
                    distance,
                    distance_unit,
                    on: l.on,
                    near: l.near,
                }
            })
            .collect();
        Singularity {
            singular: c.singular,
            rank: c.rank,
            sigma_min: sigma_min_out,
            loci: c.approached().map(|l| l.locus.as_str()).collect(),
            distances,
        }
    }
}

/// The SI position Jacobian (m/rad, m/m) converted to output units: revolute columns in
/// length_unit/rad, prismatic columns dimensionless.
pub fn position_jacobian_out(leg: &LoadedLeg, jac_si: &DMatrix<f64>) -> DMatrix<f64> {
    let scale = 1.0 / leg.length_unit.metres();
    let mut out = jac_si.clone();
    for j in 0..out.ncols() {
        if leg.model.joint(j).joint == JointKind::Revolute {
            out.column_mut(j).scale_mut(scale);
        }
    }
    out
}

impl Singularity {
    /// One line per named locus: on / near / away, and the distance (deg for the knee,
    /// the leg's length unit for the coxa axis) with `decimals` digits.
    pub fn loci_text(&self, decimals: usize) -> String {
        let mut out = String::new();
        for l in &self.distances {
            let (d, du) = match l.distance_unit {
                "rad" => (l.distance.to_degrees(), "deg"),
                u => (l.distance, u),
            };
            let state = if l.on {
                "ON"
            } else if l.near {
                "near"
            } else {
                "away from"
            };
            out.push_str(&format!("  {state} {}: distance {d:.decimals$} {du}\n", l.locus));
        }
        out
    }
}
