//! The leg model: a validated, immutable serial chain of modified-DH rows.
//!
//! A [`LegSpec`] is plain data as a user or a file gives it (SI units already: the
//! command-line crate converts mm and degrees at its boundary). [`LegModel::new`] checks
//! it once; after that every kinematic function on the model is total for finite joint
//! values. When the chain has the report's structure (revolute hip about the base z axis,
//! femur and tibia in the vertical plane, a fixed foot), the model also carries a
//! [`LegGeometry`] so the closed forms of `docs/conventions.md` apply.

use crate::kinematics::geometry::LegGeometry;
use crate::model::dh::JointKind;
use crate::model::domain;
use crate::model::error::ModelError;
use crate::model::inertia::{Inertial, JointFriction};
use alloc::{string::String, string::ToString, vec, vec::Vec};
use core::f64::consts::FRAC_PI_2;
use nalgebra::Vector3;

/// Inclusive range of a joint variable: rad for revolute joints, m for prismatic ones.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JointLimits {
    /// Smallest allowed value (rad or m).
    pub lower: f64,
    /// Largest allowed value (rad or m).
    pub upper: f64,
}

impl JointLimits {
    /// Does `value` lie in `[lower, upper]` (inclusive)?
    pub fn contains(&self, value: f64) -> bool {
        value >= self.lower && value <= self.upper
    }
}

/// One row of the DH table, as given: lengths in m, angles in rad.
///
/// `T_i^{i-1} = RotX(alpha) · TransX(d) · RotZ(theta + q) · TransZ(r)` for a revolute
/// row, `… RotZ(theta) · TransZ(r + q)` for a prismatic one.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct DhFrame {
    /// Frame name (unique in the table), e.g. `coxa`.
    pub name: String,
    /// The row's joint.
    pub joint: JointKind,
    /// Distance along x_{i-1} from z_{i-1} to z_i, m.
    pub d: f64,
    /// Angle about x_{i-1} from z_{i-1} to z_i, rad.
    pub alpha: f64,
    /// Distance along z_i from x_{i-1} to x_i, m (offset for a prismatic joint).
    pub r: f64,
    /// Angle about z_i from x_{i-1} to x_i, rad (offset for a revolute joint).
    pub theta: f64,
    /// Optional joint limits (rad or m), inclusive.
    pub limits: Option<JointLimits>,
    /// Mass, centre of mass and inertia of the link rigidly attached to this frame, in
    /// this frame (kg, m, kg·m²); `None` for a massless frame.
    pub inertial: Option<Inertial>,
    /// Joint friction (zero for fixed rows).
    pub friction: JointFriction,
    /// Rotor inertia reflected to the joint (armature): kg·m² (revolute) or kg
    /// (prismatic), added to the mass matrix's diagonal; zero for fixed rows.
    pub armature: f64,
}

/// Standard gravity in frame 0 with z0 up: (0, 0, −9.81) m/s².
pub const STANDARD_GRAVITY: Vector3<f64> = Vector3::new(0.0, 0.0, -9.81);

/// A leg as plain data: name, DH rows and gravity, SI units.
#[derive(Debug, Clone, PartialEq)]
pub struct LegSpec {
    /// Leg name, e.g. `seed-leg`.
    pub name: String,
    /// DH rows, frame 1 first.
    pub frames: Vec<DhFrame>,
    /// Gravitational acceleration in frame 0, m/s² ([`STANDARD_GRAVITY`] by default).
    pub gravity: Vector3<f64>,
}

impl Default for LegSpec {
    fn default() -> Self {
        LegSpec {
            name: String::new(),
            frames: Vec::new(),
            gravity: STANDARD_GRAVITY,
        }
    }
}

/// A validated leg model. Construct with [`LegModel::new`]; never mutated afterwards.
#[derive(Debug, Clone, PartialEq)]
pub struct LegModel {
    name: String,
    frames: Vec<DhFrame>,
    /// Index in `frames` of each joint's row, in joint order.
    joint_frames: Vec<usize>,
    geometry: Option<LegGeometry>,
    gravity: Vector3<f64>,
}

/// The report's lengths for the embedded default leg, m.
pub mod seed_lengths {
    /// Height of the coxa joint's x axis above frame 0, m (r0).
    pub const R0: f64 = 0.020;
    /// Coxa length, m (L1).
    pub const L1: f64 = 0.050;
    /// Femur length, m (L2).
    pub const L2: f64 = 0.090;
    /// Tibia length, m (L3).
    pub const L3: f64 = 0.140;
}

impl LegModel {
    /// Validate a spec: one to [`domain::MAX_FRAMES`] rows with at most
    /// [`domain::MAX_JOINTS`] joints, parameters within the numeric [`domain`], unique
    /// non-empty names, ordered limits, no limits on fixed rows.
    ///
    /// ```
    /// use hexabot::{LegModel, LegSpec};
    /// assert!(LegModel::new(LegSpec::default()).is_err()); // empty table
    /// ```
    pub fn new(spec: LegSpec) -> Result<Self, ModelError> {
        if spec.frames.is_empty() {
            return Err(ModelError::EmptyTable);
        }
        let joints = spec.frames.iter().filter(|f| f.joint.is_joint()).count();
        if spec.frames.len() > domain::MAX_FRAMES || joints > domain::MAX_JOINTS {
            return Err(ModelError::OverCapacity {
                frames: spec.frames.len(),
                joints,
                max_frames: domain::MAX_FRAMES,
                max_joints: domain::MAX_JOINTS,
            });
        }
        let mut joint_frames = Vec::new();
        for (i, f) in spec.frames.iter().enumerate() {
            let frame = i + 1;
            if f.name.trim().is_empty() {
                return Err(ModelError::EmptyName { frame });
            }
            if spec.frames[..i].iter().any(|g| g.name == f.name) {
                return Err(ModelError::DuplicateName {
                    frame,
                    name: f.name.clone(),
                });
            }
            for (field, value, bound, unit) in [
                ("d", f.d, domain::MAX_LENGTH, "m"),
                ("alpha", f.alpha, domain::MAX_ANGLE, "rad"),
                ("r", f.r, domain::MAX_LENGTH, "m"),
                ("theta", f.theta, domain::MAX_ANGLE, "rad"),
            ] {
                if !value.is_finite() {
                    return Err(ModelError::NonFiniteParameter {
                        frame,
                        name: f.name.clone(),
                        field,
                        value,
                    });
                }
                if value.abs() > bound {
                    return Err(ModelError::ParameterOutOfDomain {
                        frame,
                        name: f.name.clone(),
                        field,
                        value,
                        bound,
                        unit,
                    });
                }
            }
            if let Some(l) = f.limits {
                for value in [l.lower, l.upper] {
                    if !value.is_finite() {
                        return Err(ModelError::NonFiniteParameter {
                            frame,
                            name: f.name.clone(),
                            field: "limits",
                            value,
                        });
                    }
                }
                if l.lower > l.upper {
                    return Err(ModelError::InvertedLimits {
                        frame,
                        name: f.name.clone(),
                        lower: l.lower,
                        upper: l.upper,
                    });
                }
                if !f.joint.is_joint() {
                    return Err(ModelError::LimitsOnFixed {
                        frame,
                        name: f.name.clone(),
                    });
                }
            }
            if let Some(inertial) = f.inertial {
                // re-validate: an Inertial is valid by construction, but a spec is plain data
                Inertial::new(inertial.mass(), inertial.com(), inertial.inertia_com()).map_err(|problem| {
                    ModelError::Inertial {
                        frame,
                        name: f.name.clone(),
                        problem,
                    }
                })?;
            }
            for (field, value) in [
                ("friction_viscous", f.friction.viscous),
                ("friction_coulomb", f.friction.coulomb),
                ("armature", f.armature),
            ] {
                if !value.is_finite() || value < 0.0 {
                    return Err(ModelError::NegativeJointParameter {
                        frame,
                        name: f.name.clone(),
                        field,
                        value,
                    });
                }
                if value != 0.0 && !f.joint.is_joint() {
                    return Err(ModelError::JointParameterOnFixed {
                        frame,
                        name: f.name.clone(),
                        field,
                    });
                }
            }
            if f.joint.is_joint() {
                joint_frames.push(i);
            }
        }
        if spec
            .gravity
            .iter()
            .any(|g| !g.is_finite() || g.abs() > domain::MAX_GRAVITY)
        {
            return Err(ModelError::NonFiniteGravity {
                gravity: spec.gravity.into(),
            });
        }
        let geometry = detect_geometry(&spec.frames);
        Ok(LegModel {
            name: spec.name,
            frames: spec.frames,
            joint_frames,
            geometry,
            gravity: spec.gravity,
        })
    }

    /// The embedded default leg: the report's table with r0 = 20 mm, L1 = 50 mm,
    /// L2 = 90 mm, L3 = 140 mm, joints without limits.
    ///
    /// ```
    /// let leg = hexabot::LegModel::seed_default();
    /// assert_eq!(leg.dof(), 3);
    /// assert!(leg.geometry().is_some());
    /// ```
    pub fn seed_default() -> Self {
        use seed_lengths::*;
        Self::new(seed_spec(R0, L1, L2, L3)).expect("the embedded default leg is valid")
    }

    /// Leg name.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// DH rows, frame 1 first (SI units).
    #[inline]
    pub fn frames(&self) -> &[DhFrame] {
        &self.frames
    }

    /// Number of joint variables (revolute and prismatic rows).
    #[inline]
    pub fn dof(&self) -> usize {
        self.joint_frames.len()
    }

    /// Index in [`frames`](Self::frames) of joint `j` (0-based joint index).
    pub fn joint_frame_index(&self, j: usize) -> usize {
        self.joint_frames[j]
    }

    /// The row of joint `j` (0-based joint index).
    pub fn joint(&self, j: usize) -> &DhFrame {
        &self.frames[self.joint_frames[j]]
    }

    /// Joint frames' indices in [`frames`](Self::frames), joint order.
    pub fn joint_frame_indices(&self) -> &[usize] {
        &self.joint_frames
    }

    /// Gravitational acceleration in frame 0, m/s².
    pub fn gravity(&self) -> Vector3<f64> {
        self.gravity
    }

    /// The closed-form geometry when the chain has the report's structure.
    #[inline]
    pub fn geometry(&self) -> Option<&LegGeometry> {
        self.geometry.as_ref()
    }

    /// Check a joint vector: its length, that each value is finite and within the
    /// numeric domain ([`domain::MAX_ANGLE`] rad for a revolute joint,
    /// [`domain::MAX_LENGTH`] m for a prismatic one), and (when `check_limits`) that each
    /// value lies within its inclusive limits.
    #[inline]
    pub fn check_joints(&self, q: &[f64], check_limits: bool) -> Result<(), ModelError> {
        // the common case first, branch-light: right length, all within the smaller bound
        // (false for NaN), no limits asked
        const BOTH: f64 = if domain::MAX_ANGLE < domain::MAX_LENGTH {
            domain::MAX_ANGLE
        } else {
            domain::MAX_LENGTH
        };
        if q.len() == self.dof() && q.iter().fold(true, |ok, v| ok & (v.abs() <= BOTH)) && !check_limits {
            return Ok(());
        }
        self.check_joints_slow(q, check_limits)
    }

    /// The domain bound of joint `j`'s value and its unit: ([`domain::MAX_ANGLE`], `rad`)
    /// for a revolute joint, ([`domain::MAX_LENGTH`], `m`) for a prismatic one.
    pub fn joint_bound(&self, j: usize) -> (f64, &'static str) {
        match self.joint(j).joint {
            JointKind::Prismatic => (domain::MAX_LENGTH, "m"),
            _ => (domain::MAX_ANGLE, "rad"),
        }
    }

    /// Check a vector of joint rates, accelerations or efforts (`quantity`: `qd`, `qdd`,
    /// `tau`, SI): its length, and that each value is finite and within
    /// [`domain::MAX_JOINT_INPUT`].
    pub fn check_joint_inputs(&self, quantity: &'static str, v: &[f64]) -> Result<(), ModelError> {
        if v.len() != self.dof() {
            return Err(ModelError::JointCount {
                expected: self.dof(),
                got: v.len(),
            });
        }
        for (j, &value) in v.iter().enumerate() {
            if !value.is_finite() || value.abs() > domain::MAX_JOINT_INPUT {
                return Err(ModelError::JointInputOutOfDomain {
                    quantity,
                    joint: j + 1,
                    name: self.joint(j).name.clone(),
                    value,
                    bound: domain::MAX_JOINT_INPUT,
                });
            }
        }
        Ok(())
    }

    /// The full check of [`check_joints`](Self::check_joints), building the error.
    #[cold]
    #[inline(never)]
    fn check_joints_slow(&self, q: &[f64], check_limits: bool) -> Result<(), ModelError> {
        if q.len() != self.dof() {
            return Err(ModelError::JointCount {
                expected: self.dof(),
                got: q.len(),
            });
        }
        for (j, &value) in q.iter().enumerate() {
            let f = self.joint(j);
            if !value.is_finite() {
                return Err(ModelError::NonFiniteJoint {
                    joint: j + 1,
                    name: f.name.clone(),
                    value,
                });
            }
            let (bound, unit) = self.joint_bound(j);
            if value.abs() > bound {
                return Err(ModelError::JointOutOfDomain {
                    joint: j + 1,
                    name: f.name.clone(),
                    value,
                    bound,
                    unit,
                });
            }
            if check_limits {
                if let Some(l) = f.limits {
                    if !l.contains(value) {
                        return Err(ModelError::OutsideLimits {
                            joint: j + 1,
                            name: f.name.clone(),
                            value,
                            lower: l.lower,
                            upper: l.upper,
                        });
                    }
                }
            }
        }
        Ok(())
    }

    /// The range of joint `j` (0-based): its limits when the leg file gives them, else
    /// [`FULL_TURN`] (−π, π) rad for a revolute joint; `None` for a prismatic joint without
    /// limits (its travel is not bounded by the model).
    ///
    /// ```
    /// let leg = hexabot::LegModel::seed_default(); // no limits on the default leg
    /// let r = leg.joint_range(0).unwrap();
    /// assert_eq!((r.lower, r.upper), (-std::f64::consts::PI, std::f64::consts::PI));
    /// ```
    pub fn joint_range(&self, j: usize) -> Option<JointLimits> {
        let f = self.joint(j);
        match (f.limits, f.joint) {
            (Some(l), _) => Some(l),
            (None, JointKind::Prismatic) => None,
            (None, _) => Some(FULL_TURN),
        }
    }

    /// The standing configuration, rad: the seed's q0 = [`SEED_STANDING_DEG`] (30°, 20°,
    /// −110°) for a leg of three revolute joints, else zeros; each value clamped into its
    /// joint's limits.
    ///
    /// ```
    /// let q0 = hexabot::LegModel::seed_default().standing_configuration();
    /// assert!((q0[2] - (-110f64).to_radians()).abs() < 1e-15);
    /// ```
    pub fn standing_configuration(&self) -> Vec<f64> {
        let three_revolute = self.dof() == 3 && (0..3).all(|j| self.joint(j).joint == JointKind::Revolute);
        (0..self.dof())
            .map(|j| {
                let v = if three_revolute {
                    SEED_STANDING_DEG[j].to_radians()
                } else {
                    0.0
                };
                match self.joint(j).limits {
                    Some(l) => v.clamp(l.lower, l.upper),
                    None => v,
                }
            })
            .collect()
    }
}

/// The range of a revolute joint without limits: one full turn, (−π, π) rad.
pub const FULL_TURN: JointLimits = JointLimits {
    lower: -core::f64::consts::PI,
    upper: core::f64::consts::PI,
};

/// The seed's standing configuration of a three-revolute leg, degrees (q1, q2, q3).
pub const SEED_STANDING_DEG: [f64; 3] = [30.0, 20.0, -110.0];

/// The default links' masses (kg) and box cross-sections (m, along y and z of the link
/// frame); each box runs along its frame's x axis from the joint to the next one.
pub mod seed_inertia {
    /// Coxa mass, kg (60 g).
    pub const COXA_KG: f64 = 0.060;
    /// Femur mass, kg (80 g).
    pub const FEMUR_KG: f64 = 0.080;
    /// Tibia mass, kg (40 g).
    pub const TIBIA_KG: f64 = 0.040;
    /// Coxa box extents along y1, z1, m (30 × 40 mm).
    pub const COXA_YZ: [f64; 2] = [0.030, 0.040];
    /// Femur box extents along y2, z2, m (20 × 30 mm).
    pub const FEMUR_YZ: [f64; 2] = [0.020, 0.030];
    /// Tibia box extents along y3, z3, m (15 × 20 mm).
    pub const TIBIA_YZ: [f64; 2] = [0.015, 0.020];
}

/// A uniform solid box of `mass` (kg) running along x from the frame origin for
/// `length` (m), with the cross-section `yz` (m): centre of mass at (length/2, 0, 0).
pub fn link_box(mass: f64, length: f64, yz: [f64; 2]) -> Option<Inertial> {
    Inertial::solid_box(
        mass,
        Vector3::new(length, yz[0], yz[1]),
        Vector3::new(length / 2.0, 0.0, 0.0),
    )
    .ok()
}

/// The report's DH table (section 3, table 1) for given lengths in m, no limits, with the
/// default links (uniform boxes, [`seed_inertia`]) and [`STANDARD_GRAVITY`].
///
/// ```
/// let spec = hexabot::model::seed_spec(0.02, 0.05, 0.09, 0.14);
/// assert_eq!(spec.frames.len(), 4);
/// assert_eq!(spec.frames[1].inertial.unwrap().mass(), 0.080); // femur, kg
/// ```
pub fn seed_spec(r0: f64, l1: f64, l2: f64, l3: f64) -> LegSpec {
    use seed_inertia::*;
    let row = |name: &str, joint, d, alpha, r, inertial| DhFrame {
        name: name.to_string(),
        joint,
        d,
        alpha,
        r,
        theta: 0.0,
        limits: None,
        inertial,
        friction: JointFriction::default(),
        armature: 0.0,
    };
    LegSpec {
        name: "seed-leg".to_string(),
        frames: vec![
            // link i is frame i: the coxa box runs along x1 to the femur joint (L1 = d_2), …
            row(
                "coxa",
                JointKind::Revolute,
                0.0,
                0.0,
                r0,
                link_box(COXA_KG, l1, COXA_YZ),
            ),
            row(
                "femur",
                JointKind::Revolute,
                l1,
                FRAC_PI_2,
                0.0,
                link_box(FEMUR_KG, l2, FEMUR_YZ),
            ),
            row(
                "tibia",
                JointKind::Revolute,
                l2,
                0.0,
                0.0,
                link_box(TIBIA_KG, l3, TIBIA_YZ),
            ),
            row("foot", JointKind::Fixed, l3, 0.0, 0.0, None),
        ],
        gravity: STANDARD_GRAVITY,
    }
}

/// Recognise the report's structure: R(d=0, alpha=0, r=r0), R(d=L1, alpha=+90°, r=0),
/// R(d=L2, alpha=0, r=0), fixed(d=L3, alpha=0, r=0, theta=0). Joint theta offsets are
/// allowed and carried.
fn detect_geometry(frames: &[DhFrame]) -> Option<LegGeometry> {
    const EXACT: f64 = 1e-12; // rad or m: the rows must match the structure to rounding
    let [f1, f2, f3, f4] = frames else { return None };
    let zero = |x: f64| x.abs() <= EXACT;
    let revolute = |f: &DhFrame| f.joint == JointKind::Revolute;
    let ok = revolute(f1)
        && zero(f1.d)
        && zero(f1.alpha)
        && revolute(f2)
        && (f2.alpha - FRAC_PI_2).abs() <= EXACT
        && zero(f2.r)
        && revolute(f3)
        && zero(f3.alpha)
        && zero(f3.r)
        && f4.joint == JointKind::Fixed
        && zero(f4.alpha)
        && zero(f4.r)
        && zero(f4.theta);
    ok.then(|| LegGeometry::with_offsets(f1.r, f2.d, f3.d, f4.d, [f1.theta, f2.theta, f3.theta]))
}
