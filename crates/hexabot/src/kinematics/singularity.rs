//! Singular configurations, named.
//!
//! For the report's leg, det J = −L2·L3·sin a3·rho (a_i = q_i + theta_i,
//! rho = L1 + L2 cos a2 + L3 cos(a2 + a3)), so J loses rank on exactly two loci:
//!
//! * [`Locus::KneeStraightOrFolded`]: sin a3 = 0, the tibia in line with the femur
//!   (stretched, a3 = 0, or folded back, a3 = π), for any q1 and q2;
//! * [`Locus::FootOnCoxaAxis`]: rho = 0, the foot on the hip's (coxa) z axis, where
//!   turning q1 does not move it.
//!
//! q1 never matters and q2 alone does nothing: the report's "singular when
//! (q1, q2, q3) = 0 or π" is imprecise and misses the second family
//! (`docs/conventions.md`, errata). For other chains only the numeric rank and the
//! smallest singular value are reported.

use crate::kinematics::jacobian::{numeric_rank, position_jacobian, position_singular_values};
use crate::math;
use crate::model::error::ModelError;
use crate::model::LegModel;
use core::f64::consts::PI;
use core::ops::Deref;
use nalgebra::Vector3;

/// A named singular locus of the report's leg.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Locus {
    /// sin q3 = 0: knee stretched (q3 = 0) or folded (q3 = π).
    KneeStraightOrFolded,
    /// rho = 0: the foot lies on the coxa (hip) axis.
    FootOnCoxaAxis,
}

impl Locus {
    /// Stable identifier, as in JSON output: `knee_straight_or_folded`, `foot_on_coxa_axis`.
    pub fn as_str(self) -> &'static str {
        match self {
            Locus::KneeStraightOrFolded => "knee_straight_or_folded",
            Locus::FootOnCoxaAxis => "foot_on_coxa_axis",
        }
    }

    /// The locus in words.
    pub fn describe(self) -> &'static str {
        match self {
            Locus::KneeStraightOrFolded => {
                "sin q3 = 0: the tibia is in line with the femur (knee stretched at q3 = 0 or folded at q3 = π), for any q1, q2"
            }
            Locus::FootOnCoxaAxis => {
                "rho = L1 + L2 cos q2 + L3 cos(q2+q3) = 0: the foot lies on the coxa (hip) axis, so q1 does not move it"
            }
        }
    }

    /// Unit of [`LocusDistance::distance`] for this locus: `rad` or `m`.
    pub fn distance_unit(self) -> &'static str {
        match self {
            Locus::KneeStraightOrFolded => "rad",
            Locus::FootOnCoxaAxis => "m",
        }
    }
}

/// How close a configuration is to one locus.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LocusDistance {
    /// The locus.
    pub locus: Locus,
    /// Distance to it: for the knee, the angle |a3 − nearest of {0, π}| in rad; for the
    /// coxa axis, |rho| in m.
    pub distance: f64,
    /// On the locus, to [`ON_LOCUS_ANGLE`] or [`ON_LOCUS_DISTANCE`].
    pub on: bool,
    /// Within the tolerance of [`Tolerance`].
    pub near: bool,
}

/// Distance below which a configuration counts as *on* the knee locus, rad.
pub const ON_LOCUS_ANGLE: f64 = 1e-9;
/// Distance below which the foot counts as *on* the coxa axis, m.
pub const ON_LOCUS_DISTANCE: f64 = 1e-9;

/// What counts as *near* a locus.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Tolerance {
    /// Angle of a3 from 0 or π below which the knee locus is near, rad.
    pub knee_angle: f64,
    /// |rho| below which the coxa-axis locus is near, m.
    pub coxa_distance: f64,
}

impl Default for Tolerance {
    /// 5° and 5 mm.
    fn default() -> Self {
        Tolerance {
            knee_angle: 5f64.to_radians(),
            coxa_distance: 0.005,
        }
    }
}

/// The distances to the named loci: both for a chain with the report's structure, none
/// otherwise. Reads as a slice of [`LocusDistance`]; held inline (no allocation).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Loci(Option<[LocusDistance; 2]>);

impl Deref for Loci {
    type Target = [LocusDistance];
    fn deref(&self) -> &[LocusDistance] {
        match &self.0 {
            Some(both) => both,
            None => &[],
        }
    }
}

impl<'a> IntoIterator for &'a Loci {
    type Item = &'a LocusDistance;
    type IntoIter = core::slice::Iter<'a, LocusDistance>;
    fn into_iter(self) -> Self::IntoIter {
        self.deref().iter()
    }
}

/// A configuration's singularity classification.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Classification {
    /// det of the 3×3 position Jacobian, m³ (`None` when J is not square).
    pub det: Option<f64>,
    /// Distances to the named loci (empty for chains without the report's structure).
    pub loci: Loci,
    /// Numeric rank of the position Jacobian.
    pub rank: usize,
    /// Smallest singular value of the position Jacobian (m/rad).
    pub sigma_min: f64,
    /// Rank-deficient, or on a named locus.
    pub singular: bool,
}

impl Classification {
    /// The loci the configuration is on or near.
    pub fn approached(&self) -> impl Iterator<Item = &LocusDistance> {
        self.loci.iter().filter(|l| l.near || l.on)
    }
}

/// Angle of `a` from the nearest multiple of π, rad, in [0, π/2].
fn angle_from_zero_or_pi(a: f64) -> f64 {
    let m = math::rem_euclid(a, PI); // [0, π)
    m.min(PI - m)
}

/// Distances of a three-revolute leg configuration to the two loci.
pub fn loci_distances(g: &crate::LegGeometry, q: &Vector3<f64>, tol: &Tolerance) -> [LocusDistance; 2] {
    let knee = angle_from_zero_or_pi(q.z + g.offsets[2]);
    let rho = g.rho(q).abs();
    [
        LocusDistance {
            locus: Locus::KneeStraightOrFolded,
            distance: knee,
            on: knee <= ON_LOCUS_ANGLE,
            near: knee <= tol.knee_angle,
        },
        LocusDistance {
            locus: Locus::FootOnCoxaAxis,
            distance: rho,
            on: rho <= ON_LOCUS_DISTANCE,
            near: rho <= tol.coxa_distance,
        },
    ]
}

/// Classify a configuration of any chain: numeric rank and smallest singular value of
/// the position Jacobian, and for the report's structure the distances to both loci.
///
/// ```
/// use hexabot::kinematics::singularity::{classify, Locus, Tolerance};
/// let leg = hexabot::LegModel::seed_default();
/// let c = classify(&leg, &[0.5, 0.2, 0.0], &Tolerance::default()).unwrap();
/// assert!(c.singular);
/// assert_eq!(c.approached().next().unwrap().locus, Locus::KneeStraightOrFolded);
/// ```
pub fn classify(model: &LegModel, q: &[f64], tol: &Tolerance) -> Result<Classification, ModelError> {
    let jac = position_jacobian(model, q)?;
    let (sv, count) = position_singular_values(&jac)?;
    let rank = numeric_rank(&sv[..count]);
    let sigma_min = if count == 0 { 0.0 } else { sv[count - 1] };
    let (det, loci) = match model.geometry() {
        Some(g) => {
            let qv = crate::kinematics::fk::first_three(q);
            (Some(g.det_jacobian(&qv)), Loci(Some(loci_distances(g, &qv, tol))))
        }
        None => (jac.square().map(|j3| j3.determinant()), Loci(None)),
    };
    let singular = rank < count || loci.iter().any(|l| l.on);
    Ok(Classification {
        det,
        loci,
        rank,
        sigma_min,
        singular,
    })
}
