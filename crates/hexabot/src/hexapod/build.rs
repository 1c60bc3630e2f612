//! From a [`HexapodSpec`] to a [`HexapodModel`]: every check of the spec, done once
//! ([`HexapodModel::new`]). Every leg present once, three revolute joints of the report's
//! structure, finite numbers inside the numeric domain, a positive mass that the legs'
//! links do not outweigh ([`crate::hexapod::mass`]), an outline polygon, and a standing
//! pose that the legs reach inside their limits and away from singularities.
//!
//! The model's types and queries are in [`crate::hexapod::robot`]; this file only builds
//! them, so the mass rules can read a built model without a circle of imports.

use crate::hexapod::mass;
use crate::hexapod::robot::{finite, polygon_area, HexapodModel, HexapodSpec, LegId, PerLeg, RobotError, RobotLeg};
use crate::kinematics::singularity::loci_distances;
use alloc::{format, string::String, string::ToString, vec::Vec};
use nalgebra::Vector3;

impl HexapodModel {
    /// Validate a spec. The standing pose is checked against each leg's reach, joint
    /// limits and the singularity margins by the leg's closed-form inverse kinematics.
    pub fn new(spec: HexapodSpec) -> Result<Self, RobotError> {
        let HexapodSpec {
            name,
            body,
            legs,
            body_height,
            limits,
        } = spec;
        finite(|| "body mass [kg]".into(), body.mass)?;
        if body.mass <= 0.0 {
            return Err(RobotError::NonPositiveMass(body.mass));
        }
        for (i, c) in body.com_in_body.iter().enumerate() {
            finite(|| format!("centre of mass [{}] [m]", ["x", "y", "z"][i]), *c)?;
        }
        for (i, p) in body.outline_in_body.iter().enumerate() {
            finite(|| format!("outline vertex {} x [m]", i + 1), p.x)?;
            finite(|| format!("outline vertex {} y [m]", i + 1), p.y)?;
        }
        finite(|| "body thickness [m]".into(), body.thickness)?;
        if body.thickness <= 0.0 {
            return Err(RobotError::NonPositiveThickness(body.thickness));
        }
        let area = polygon_area(&body.outline_in_body).abs();
        if body.outline_in_body.len() < 3 || area <= 1e-12 {
            return Err(RobotError::DegenerateOutline {
                vertices: body.outline_in_body.len(),
                area_m2: area,
            });
        }
        finite(|| "body height [m]".into(), body_height)?;
        if body_height <= 0.0 {
            return Err(RobotError::NonPositiveHeight(body_height));
        }
        for (j, &r) in limits.joint_rate.iter().enumerate() {
            finite(|| format!("joint-rate limit {} [rad/s]", j + 1), r)?;
            if r <= 0.0 {
                return Err(RobotError::NonPositiveRate { joint: j + 1, value: r });
            }
        }
        finite(
            || "singularity knee-angle margin [rad]".into(),
            limits.singularity.knee_angle,
        )?;
        finite(
            || "singularity coxa-distance margin [m]".into(),
            limits.singularity.coxa_distance,
        )?;
        let knee = limits.singularity.knee_angle;
        if !(0.0..core::f64::consts::FRAC_PI_2).contains(&knee) {
            return Err(RobotError::SingularityMargin {
                what: "singularity knee-angle margin",
                value: knee,
                min: 0.0,
                max: core::f64::consts::FRAC_PI_2,
                unit: "rad",
            });
        }
        let coxa = limits.singularity.coxa_distance;
        if coxa < 0.0 {
            return Err(RobotError::SingularityMargin {
                what: "singularity coxa-distance margin",
                value: coxa,
                min: 0.0,
                max: f64::INFINITY,
                unit: "m",
            });
        }
        let mut slots: [Option<RobotLeg>; 6] = Default::default();
        for leg in legs {
            let id = leg.id;
            if slots[id.index()].is_some() {
                return Err(RobotError::DuplicateLeg(id));
            }
            let geometry = match (leg.model.dof(), leg.model.geometry()) {
                (3, Some(g)) => *g,
                _ => {
                    return Err(RobotError::NotReportStructure {
                        leg: id,
                        model: leg.model.name().to_string(),
                    })
                }
            };
            let m = leg.body_from_leg_base.to_homogeneous();
            for v in m.iter() {
                finite(|| format!("leg {id}: mount pose entry [m or 1]"), *v)?;
            }
            finite(
                || format!("leg {id}: neutral foot x [m]"),
                leg.neutral_foot_xy_in_body.x,
            )?;
            finite(
                || format!("leg {id}: neutral foot y [m]"),
                leg.neutral_foot_xy_in_body.y,
            )?;
            let neutral_foot_in_body = Vector3::new(
                leg.neutral_foot_xy_in_body.x,
                leg.neutral_foot_xy_in_body.y,
                -body_height,
            );
            slots[id.index()] = Some(RobotLeg {
                id,
                name: leg.name,
                model: leg.model,
                geometry,
                body_from_leg_base: leg.body_from_leg_base,
                leg_base_from_body: leg.body_from_leg_base.inverse(),
                neutral_foot_in_body,
            });
        }
        let mut out = Vec::with_capacity(6);
        for (i, slot) in slots.into_iter().enumerate() {
            out.push(slot.ok_or(RobotError::MissingLeg(LegId::ALL[i]))?);
        }
        let legs: [RobotLeg; 6] = out.try_into().expect("six legs");
        let model = HexapodModel {
            name,
            body,
            legs: PerLeg(legs),
            body_height,
            limits,
        };
        for leg in &model.legs.0 {
            model.check_standing(leg)?;
        }
        mass::body_share(&model)?;
        Ok(model)
    }

    fn check_standing(&self, leg: &RobotLeg) -> Result<(), RobotError> {
        let p = leg.neutral_foot_in_body;
        let bad = |reason: String| RobotError::BadStandingPose {
            leg: leg.id,
            x_m: p.x,
            y_m: p.y,
            z_m: p.z,
            reason,
        };
        let q = leg
            .ik(&(leg.leg_base_from_body * nalgebra::Point3::from(p)).coords)
            .map_err(|e| bad(e.to_string()))?;
        for l in loci_distances(&leg.geometry, &q, &self.limits.singularity) {
            if l.near {
                return Err(bad(format!(
                    "{} {:.4} {} from the singular locus '{}' (margin {:.4})",
                    "it is",
                    l.distance,
                    l.locus.distance_unit(),
                    l.locus.as_str(),
                    match l.locus {
                        crate::kinematics::singularity::Locus::KneeStraightOrFolded =>
                            self.limits.singularity.knee_angle,
                        crate::kinematics::singularity::Locus::FootOnCoxaAxis => self.limits.singularity.coxa_distance,
                    }
                )));
            }
        }
        Ok(())
    }
}
