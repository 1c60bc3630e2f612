//! Spatial (6-D) algebra in the 3 + 3 split, after Featherstone, "Rigid Body Dynamics
//! Algorithms" (2008), ch. 2.
//!
//! A motion vector is (ω, v): angular velocity and the linear velocity of the point at
//! the frame's origin; a force vector is (n, f): moment about the origin and force. Both
//! are expressed in one body frame. A [`Transform`] is `parent_from_child`: the child's
//! axes (rotation R) and origin (p) in the parent. With p̂ the cross-product matrix:
//!
//! ```text
//! motion parent → child:  ω_c = Rᵀ ω_p,          v_c = Rᵀ (v_p + ω_p × p)
//! force  child → parent:  f_p = R f_c,           n_p = R n_c + p × f_p
//! v ×m m  = (ω × ω',  ω × v' + v × ω')           (motion cross product)
//! v ×* f  = (ω × n + v × f,  ω × f)              (force cross product)
//! ```
//!
//! A rigid body's inertia about the frame origin is kept as (m, h = m c, I_o) with
//! I_o = I_c − m ĉ ĉ; applied to a motion it gives n = I_o ω + h × v, f = m v − h × ω.
//! An articulated inertia is the general symmetric 6×6 [[A, B], [Bᵀ, C]].

use nalgebra::{Matrix3, Vector3};

/// A spatial motion vector (ω in rad/s, v in m/s; or accelerations) in one body frame.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Motion {
    /// Angular part ω.
    pub angular: Vector3<f64>,
    /// Linear part: the velocity of the point at the frame origin.
    pub linear: Vector3<f64>,
}

/// A spatial force vector (n in N·m about the frame origin, f in N) in one body frame.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Force {
    /// Moment about the frame origin.
    pub angular: Vector3<f64>,
    /// Force.
    pub linear: Vector3<f64>,
}

impl Motion {
    /// The zero motion.
    #[inline(always)]
    pub fn zero() -> Self {
        Self::default()
    }

    /// `self ×m other`: the rate of change of `other` carried by a frame moving with `self`.
    #[inline(always)]
    pub fn cross_motion(&self, other: &Motion) -> Motion {
        Motion {
            angular: self.angular.cross(&other.angular),
            linear: self.angular.cross(&other.linear) + self.linear.cross(&other.angular),
        }
    }

    /// `self ×* f`: the force cross product (the dual of [`cross_motion`](Self::cross_motion)).
    #[inline(always)]
    pub fn cross_force(&self, f: &Force) -> Force {
        Force {
            angular: self.angular.cross(&f.angular) + self.linear.cross(&f.linear),
            linear: self.angular.cross(&f.linear),
        }
    }

    /// Power pairing `m · f` = ω·n + v·f (W when a velocity meets a force).
    #[inline(always)]
    pub fn dot(&self, f: &Force) -> f64 {
        self.angular.dot(&f.angular) + self.linear.dot(&f.linear)
    }
}

impl core::ops::Add for Motion {
    type Output = Motion;
    #[inline(always)]
    fn add(self, o: Motion) -> Motion {
        Motion {
            angular: self.angular + o.angular,
            linear: self.linear + o.linear,
        }
    }
}

impl core::ops::Add for Force {
    type Output = Force;
    #[inline(always)]
    fn add(self, o: Force) -> Force {
        Force {
            angular: self.angular + o.angular,
            linear: self.linear + o.linear,
        }
    }
}

impl core::ops::Sub for Force {
    type Output = Force;
    #[inline(always)]
    fn sub(self, o: Force) -> Force {
        Force {
            angular: self.angular - o.angular,
            linear: self.linear - o.linear,
        }
    }
}

impl core::ops::Mul<f64> for Force {
    type Output = Force;
    #[inline(always)]
    fn mul(self, k: f64) -> Force {
        Force {
            angular: self.angular * k,
            linear: self.linear * k,
        }
    }
}

/// `parent_from_child`: the child frame's axes (`rotation`) and origin (`translation`, m)
/// in the parent frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Transform {
    /// Columns: the child's x, y, z axes in the parent.
    pub rotation: Matrix3<f64>,
    /// The child's origin in the parent, m.
    pub translation: Vector3<f64>,
}

impl Default for Transform {
    fn default() -> Self {
        Transform {
            rotation: Matrix3::identity(),
            translation: Vector3::zeros(),
        }
    }
}

/// R S Rᵀ for a symmetric S, computed as a symmetric result (6 of 9 entries).
#[inline(always)]
pub fn sandwich(r: &Matrix3<f64>, s: &Matrix3<f64>) -> Matrix3<f64> {
    let t = r * s;
    let e = |i: usize, j: usize| t[(i, 0)] * r[(j, 0)] + t[(i, 1)] * r[(j, 1)] + t[(i, 2)] * r[(j, 2)];
    let (xx, xy, xz, yy, yz, zz) = (e(0, 0), e(0, 1), e(0, 2), e(1, 1), e(1, 2), e(2, 2));
    Matrix3::new(xx, xy, xz, xy, yy, yz, xz, yz, zz)
}

/// p̂ M without forming p̂: column by column p × m_j.
#[inline(always)]
pub fn hat_mul(p: &Vector3<f64>, m: &Matrix3<f64>) -> Matrix3<f64> {
    Matrix3::from_columns(&[
        p.cross(&m.column(0).into_owned()),
        p.cross(&m.column(1).into_owned()),
        p.cross(&m.column(2).into_owned()),
    ])
}

/// The cross-product matrix p̂ (p̂ x = p × x).
#[inline(always)]
pub fn hat(p: &Vector3<f64>) -> Matrix3<f64> {
    Matrix3::new(0.0, -p.z, p.y, p.z, 0.0, -p.x, -p.y, p.x, 0.0)
}

impl Transform {
    /// `self · other` (both `a_from_b`, `b_from_c` → `a_from_c`).
    #[inline(always)]
    pub fn compose(&self, other: &Transform) -> Transform {
        Transform {
            rotation: self.rotation * other.rotation,
            translation: self.translation + self.rotation * other.translation,
        }
    }

    /// A point in the child frame → the parent frame, m.
    #[inline(always)]
    pub fn point_to_parent(&self, p: &Vector3<f64>) -> Vector3<f64> {
        self.translation + self.rotation * p
    }

    /// A motion vector in the parent frame → the child frame.
    #[inline(always)]
    pub fn motion_to_child(&self, m: &Motion) -> Motion {
        Motion {
            angular: self.rotation.tr_mul(&m.angular),
            linear: self.rotation.tr_mul(&(m.linear + m.angular.cross(&self.translation))),
        }
    }

    /// A force vector in the child frame → the parent frame.
    #[inline(always)]
    pub fn force_to_parent(&self, f: &Force) -> Force {
        let linear = self.rotation * f.linear;
        Force {
            angular: self.rotation * f.angular + self.translation.cross(&linear),
            linear,
        }
    }

    /// A rigid-body inertia about the child origin → about the parent origin, parent axes:
    /// h' = R h + m p, I' = R I Rᵀ − (ĥ₁ p̂ + p̂ ĥ₁) − m p̂ p̂ with h₁ = R h.
    #[inline(always)]
    pub fn inertia_to_parent(&self, i: &RigidInertia) -> RigidInertia {
        let r = &self.rotation;
        let p = &self.translation;
        let h1 = r * i.h;
        // â b̂ = b aᵀ − (a·b) 1, so ĥp̂ + p̂ĥ = p hᵀ + h pᵀ − 2 (h·p) 1 and p̂p̂ = p pᵀ − |p|² 1
        let hp = p * h1.transpose();
        let diag = 2.0 * h1.dot(p) + i.mass * p.norm_squared();
        let rot = sandwich(r, &i.rot) - hp - hp.transpose() - p * p.transpose() * i.mass
            + Matrix3::from_diagonal_element(diag);
        RigidInertia {
            mass: i.mass,
            h: h1 + self.translation * i.mass,
            rot,
        }
    }

    /// An articulated inertia in the child frame → the parent frame (Xᵀ I X):
    /// rotate each block (R · Rᵀ), then shift by p:
    /// A' = A + p̂ Bᵀ − B p̂ − p̂ C p̂, B' = B + p̂ C, C' = C.
    #[inline(always)]
    pub fn articulated_to_parent(&self, i: &ArticulatedInertia) -> ArticulatedInertia {
        let r = &self.rotation;
        let a = sandwich(r, &i.a);
        let b = r * i.b * r.transpose();
        let c = sandwich(r, &i.c);
        let p = &self.translation;
        let pc = hat_mul(p, &c); // p̂ C
        let k = hat_mul(p, &b.transpose()); // p̂ Bᵀ; − B p̂ = (p̂ Bᵀ)ᵀ
        let pcp = -hat_mul(p, &pc.transpose()); // p̂ C p̂ = −p̂ (p̂ C)ᵀ for symmetric C
        ArticulatedInertia {
            a: a + k + k.transpose() - pcp,
            b: b + pc,
            c,
        }
    }
}

/// A rigid body's spatial inertia about a frame's origin, in that frame: mass m (kg), first
/// moment h = m c (kg·m), rotational inertia about the origin I_o (kg·m²).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RigidInertia {
    /// Mass, kg.
    pub mass: f64,
    /// First moment of mass m·c, kg·m.
    pub h: Vector3<f64>,
    /// Rotational inertia about the frame origin, kg·m² (symmetric).
    pub rot: Matrix3<f64>,
}

impl RigidInertia {
    /// No mass.
    pub fn zero() -> Self {
        RigidInertia {
            mass: 0.0,
            h: Vector3::zeros(),
            rot: Matrix3::zeros(),
        }
    }

    /// From mass (kg), centre of mass (m) and inertia about the centre of mass (kg·m²):
    /// I_o = I_c + m (|c|² 1 − c cᵀ) (parallel axes).
    pub fn from_com(mass: f64, com: &Vector3<f64>, inertia_com: &Matrix3<f64>) -> Self {
        let c = hat(com);
        RigidInertia {
            mass,
            h: com * mass,
            rot: inertia_com - c * c * mass,
        }
    }

    /// Momentum `I · v`: n = I_o ω + h × v, f = m v − h × ω.
    #[inline(always)]
    pub fn apply(&self, v: &Motion) -> Force {
        Force {
            angular: self.rot * v.angular + self.h.cross(&v.linear),
            linear: v.linear * self.mass - self.h.cross(&v.angular),
        }
    }

    /// `I · S` for the joint axis z: revolute (e_z, 0) → (I_o e_z, −h × e_z); prismatic
    /// (0, e_z) → (h × e_z, m e_z).
    #[inline(always)]
    pub fn apply_axis(&self, axis: JointAxis) -> Force {
        let h = &self.h;
        if axis == JointAxis::Prismatic {
            Force {
                angular: Vector3::new(h.y, -h.x, 0.0),
                linear: Vector3::new(0.0, 0.0, self.mass),
            }
        } else {
            Force {
                angular: self.rot.column(2).into_owned(),
                linear: Vector3::new(-h.y, h.x, 0.0),
            }
        }
    }

    /// The same inertia as a general articulated inertia [[I_o, ĥ], [ĥᵀ, m 1]].
    #[inline(always)]
    pub fn to_articulated(&self) -> ArticulatedInertia {
        let hh = hat(&self.h);
        ArticulatedInertia {
            a: self.rot,
            b: hh,
            c: Matrix3::from_diagonal_element(self.mass),
        }
    }
}

impl core::ops::Add for RigidInertia {
    type Output = RigidInertia;
    #[inline(always)]
    fn add(self, o: RigidInertia) -> RigidInertia {
        RigidInertia {
            mass: self.mass + o.mass,
            h: self.h + o.h,
            rot: self.rot + o.rot,
        }
    }
}

/// A general symmetric spatial inertia [[A, B], [Bᵀ, C]] (articulated-body inertia):
/// n = A ω + B v, f = Bᵀ ω + C v.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ArticulatedInertia {
    /// Angular–angular block, kg·m².
    pub a: Matrix3<f64>,
    /// Angular–linear block, kg·m.
    pub b: Matrix3<f64>,
    /// Linear–linear block, kg.
    pub c: Matrix3<f64>,
}

impl ArticulatedInertia {
    /// `I · v`.
    #[inline(always)]
    pub fn apply(&self, v: &Motion) -> Force {
        Force {
            angular: self.a * v.angular + self.b * v.linear,
            linear: self.b.tr_mul(&v.angular) + self.c * v.linear,
        }
    }

    /// `I · S` for the joint axis z: revolute (e_z, 0) → (A e_z, Bᵀ e_z); prismatic
    /// (0, e_z) → (B e_z, C e_z).
    #[inline(always)]
    pub fn apply_axis(&self, axis: JointAxis) -> Force {
        if axis == JointAxis::Prismatic {
            Force {
                angular: self.b.column(2).into_owned(),
                linear: self.c.column(2).into_owned(),
            }
        } else {
            Force {
                angular: self.a.column(2).into_owned(),
                linear: self.b.row(2).transpose(),
            }
        }
    }

    /// `self − u uᵀ / d` for a force-like column u (the articulated-body projection).
    #[inline(always)]
    pub fn minus_outer(&self, u: &Force, inv_d: f64) -> ArticulatedInertia {
        let (n, f) = (u.angular * inv_d, u.linear);
        ArticulatedInertia {
            a: self.a - n * u.angular.transpose(),
            b: self.b - n * f.transpose(),
            c: self.c - f * inv_d * f.transpose(),
        }
    }
}

impl core::ops::AddAssign for ArticulatedInertia {
    #[inline(always)]
    fn add_assign(&mut self, o: ArticulatedInertia) {
        self.a += o.a;
        self.b += o.b;
        self.c += o.c;
    }
}

/// How a body moves relative to its parent: about or along its own frame's z axis.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum JointAxis {
    /// Rotation about z (S = (e_z, 0)).
    Revolute,
    /// Translation along z (S = (0, e_z)).
    Prismatic,
}

impl JointAxis {
    /// `S · x`: the joint's motion at rate `x` (rad/s or m/s, or their derivatives).
    #[inline(always)]
    pub fn motion(self, x: f64) -> Motion {
        let mut m = Motion::zero();
        match self {
            JointAxis::Revolute => m.angular.z = x,
            JointAxis::Prismatic => m.linear.z = x,
        }
        m
    }

    /// `m ×m (S x)`: the motion cross product with the joint's own motion, using S's zeros.
    #[inline(always)]
    pub fn cross_with(self, m: &Motion, x: f64) -> Motion {
        let w = &m.angular;
        let v = &m.linear;
        match self {
            // (ω × x e_z, v × x e_z)
            JointAxis::Revolute => Motion {
                angular: Vector3::new(w.y * x, -w.x * x, 0.0),
                linear: Vector3::new(v.y * x, -v.x * x, 0.0),
            },
            // (0, ω × x e_z)
            JointAxis::Prismatic => Motion {
                angular: Vector3::zeros(),
                linear: Vector3::new(w.y * x, -w.x * x, 0.0),
            },
        }
    }

    /// `Sᵀ f`: the part of a spatial force the joint transmits (N·m or N).
    #[inline(always)]
    pub fn project(self, f: &Force) -> f64 {
        match self {
            JointAxis::Revolute => f.angular.z,
            JointAxis::Prismatic => f.linear.z,
        }
    }
}
