//! Inertial parameters of one link: mass, centre of mass and the inertia tensor about it.
//!
//! An [`Inertial`] belongs to one DH row and is written in that row's frame (frame i is
//! link i's body frame in modified DH): mass m in kg, the centre of mass c in m, and the
//! inertia tensor about the centre of mass I_c in kg·m², axes parallel to frame i.
//! [`Inertial::new`] checks m ≥ 0, finite numbers, I_c symmetric positive semi-definite
//! and its principal moments obeying the triangle inequalities (I_a + I_b ≥ I_c for every
//! pair), the conditions for the tensor to belong to some real body.

use crate::math;
use crate::model::error::InertialProblem;
use nalgebra::{Matrix3, Vector3};

/// Relative tolerance on the PSD and triangle checks: inertias computed from a box or a
/// CAD export carry rounding of a few ulps of the largest moment.
const INERTIA_RTOL: f64 = 1e-9;

/// Mass (kg), centre of mass (m, in the link's frame) and inertia about the centre of
/// mass (kg·m², axes of the link's frame). Construct with [`Inertial::new`] or
/// [`Inertial::solid_box`]; the latter also keeps the box ([`Inertial::solid_box_shape`]),
/// which the exports draw and collide with.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Inertial {
    mass: f64,
    com: Vector3<f64>,
    inertia_com: Matrix3<f64>,
    shape: Option<SolidBox>,
}

/// The uniform solid box an [`Inertial`] was computed from: its extents along the link
/// frame's x, y, z axes and its centre (also the centre of mass), m.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SolidBox {
    /// Full extents along x, y, z of the link's frame, m (each ≥ 0).
    pub extents: Vector3<f64>,
    /// Centre of the box in the link's frame, m.
    pub centre: Vector3<f64>,
}

impl Inertial {
    /// Validate mass (kg), centre of mass (m) and the inertia about the centre of mass
    /// (kg·m²; symmetrised: the upper triangle is used).
    ///
    /// ```
    /// use hexabot::Inertial;
    /// use nalgebra::{Matrix3, Vector3};
    /// let ok = Inertial::new(0.1, Vector3::new(0.05, 0.0, 0.0), Matrix3::from_diagonal(&Vector3::new(1e-5, 2e-5, 2e-5)));
    /// assert!(ok.is_ok());
    /// // I_xx > I_yy + I_zz is no real body
    /// let bad = Inertial::new(0.1, Vector3::zeros(), Matrix3::from_diagonal(&Vector3::new(5e-5, 2e-5, 2e-5)));
    /// assert!(bad.is_err());
    /// ```
    pub fn new(mass: f64, com: Vector3<f64>, inertia_com: Matrix3<f64>) -> Result<Self, InertialProblem> {
        if !mass.is_finite() || mass < 0.0 {
            return Err(InertialProblem::Mass { mass });
        }
        if com.iter().any(|v| !v.is_finite()) {
            return Err(InertialProblem::NonFiniteCom { com: com.into() });
        }
        use crate::model::domain::{MAX_LENGTH, MAX_MASS};
        if mass > MAX_MASS {
            return Err(InertialProblem::OutOfDomain {
                what: "mass",
                value: mass,
                bound: MAX_MASS,
                unit: "kg",
            });
        }
        let far = com.amax();
        if far > MAX_LENGTH {
            return Err(InertialProblem::OutOfDomain {
                what: "com",
                value: far,
                bound: MAX_LENGTH,
                unit: "m",
            });
        }
        // with the mass and the lengths bounded, a real body's moments are ≤ m·L²
        let max_moment = MAX_MASS * MAX_LENGTH * MAX_LENGTH;
        if inertia_com.iter().any(|v| v.abs() > max_moment) {
            return Err(InertialProblem::NonFiniteInertia);
        }
        if inertia_com.iter().any(|v| !v.is_finite()) {
            return Err(InertialProblem::NonFiniteInertia);
        }
        let i = Matrix3::new(
            inertia_com[(0, 0)],
            inertia_com[(0, 1)],
            inertia_com[(0, 2)],
            inertia_com[(0, 1)],
            inertia_com[(1, 1)],
            inertia_com[(1, 2)],
            inertia_com[(0, 2)],
            inertia_com[(1, 2)],
            inertia_com[(2, 2)],
        );
        let scale = i.abs().max();
        let tol = INERTIA_RTOL * scale;
        let eig = i.symmetric_eigenvalues();
        let mut moments = [eig[0], eig[1], eig[2]];
        moments.sort_by(f64::total_cmp);
        if moments[0] < -tol {
            return Err(InertialProblem::NotPositive { eigenvalue: moments[0] });
        }
        // sorted ascending: the only inequality that can fail is I_0 + I_1 ≥ I_2
        if moments[0] + moments[1] < moments[2] - tol {
            return Err(InertialProblem::Triangle { moments });
        }
        Ok(Inertial {
            mass,
            com,
            inertia_com: i,
            shape: None,
        })
    }

    /// A uniform solid box of `mass` (kg) and `extents` (m, along x, y, z of the frame)
    /// centred at `centre` (m): I = m/12 · diag(ly² + lz², lx² + lz², lx² + ly²).
    ///
    /// ```
    /// use nalgebra::Vector3;
    /// // the seed's femur: 80 g, 90 × 20 × 30 mm, centre at (45 mm, 0, 0)
    /// let femur = hexabot::Inertial::solid_box(0.080, Vector3::new(0.09, 0.02, 0.03), Vector3::new(0.045, 0.0, 0.0)).unwrap();
    /// assert!((femur.inertia_com()[(0, 0)] - 0.080 / 12.0 * (0.02f64.powi(2) + 0.03f64.powi(2))).abs() < 1e-15);
    /// ```
    pub fn solid_box(mass: f64, extents: Vector3<f64>, centre: Vector3<f64>) -> Result<Self, InertialProblem> {
        if extents.iter().any(|v| !v.is_finite() || *v < 0.0) {
            return Err(InertialProblem::BoxExtents {
                extents: extents.into(),
            });
        }
        let (far, bound) = (extents.amax(), crate::model::domain::MAX_LENGTH);
        if far > bound {
            return Err(InertialProblem::OutOfDomain {
                what: "box",
                value: far,
                bound,
                unit: "m",
            });
        }
        let max_mass = crate::model::domain::MAX_MASS;
        if mass.is_finite() && mass > max_mass {
            return Err(InertialProblem::OutOfDomain {
                what: "mass",
                value: mass,
                bound: max_mass,
                unit: "kg",
            });
        }
        let [x2, y2, z2] = [
            math::powi(extents.x, 2),
            math::powi(extents.y, 2),
            math::powi(extents.z, 2),
        ];
        let k = mass / 12.0;
        let inertial = Self::new(
            mass,
            centre,
            Matrix3::from_diagonal(&Vector3::new(k * (y2 + z2), k * (x2 + z2), k * (x2 + y2))),
        )?;
        Ok(Inertial {
            shape: Some(SolidBox { extents, centre }),
            ..inertial
        })
    }

    /// The box this inertial was computed from ([`Inertial::solid_box`]); `None` for one
    /// given as a tensor ([`Inertial::new`]).
    ///
    /// ```
    /// use nalgebra::Vector3;
    /// let femur = hexabot::Inertial::solid_box(0.080, Vector3::new(0.09, 0.02, 0.03), Vector3::new(0.045, 0.0, 0.0)).unwrap();
    /// assert_eq!(femur.solid_box_shape().unwrap().extents, Vector3::new(0.09, 0.02, 0.03));
    /// ```
    pub fn solid_box_shape(&self) -> Option<SolidBox> {
        self.shape
    }

    /// Mass, kg.
    pub fn mass(&self) -> f64 {
        self.mass
    }

    /// Centre of mass in the link's frame, m.
    pub fn com(&self) -> Vector3<f64> {
        self.com
    }

    /// Inertia tensor about the centre of mass, axes of the link's frame, kg·m² (symmetric).
    pub fn inertia_com(&self) -> Matrix3<f64> {
        self.inertia_com
    }
}

/// Viscous and Coulomb friction of one joint, acting against its velocity.
///
/// τ_friction = −viscous·q̇ − coulomb·tanh(q̇ / [`COULOMB_SMOOTHING`]): N·m·s/rad and
/// N·m for revolute joints, N·s/m and N for prismatic ones. The tanh replaces sign(q̇) so
/// the equations of motion stay smooth for the integrators (`docs/conventions.md`).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct JointFriction {
    /// Viscous coefficient b ≥ 0: N·m·s/rad (revolute) or N·s/m (prismatic).
    pub viscous: f64,
    /// Coulomb level c ≥ 0: N·m (revolute) or N (prismatic).
    pub coulomb: f64,
}

/// Joint speed (rad/s or m/s) over which Coulomb friction rises to 76 % (tanh 1) of its
/// level: small against the seed's joint speeds (~1 rad/s), large enough for a 1 ms step.
pub const COULOMB_SMOOTHING: f64 = 1e-2;

impl JointFriction {
    /// Friction torque (N·m) or force (N) at joint speed `qd` (rad/s or m/s).
    ///
    /// ```
    /// let f = hexabot::JointFriction { viscous: 0.01, coulomb: 0.0 };
    /// assert_eq!(f.torque(2.0), -0.02);
    /// ```
    #[inline]
    pub fn torque(&self, qd: f64) -> f64 {
        let coulomb = if self.coulomb == 0.0 {
            0.0
        } else {
            self.coulomb * math::tanh(qd / COULOMB_SMOOTHING)
        };
        -self.viscous * qd - coulomb
    }
}
