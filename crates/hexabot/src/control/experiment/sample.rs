//! One recorded instant of a leg experiment ([`Sample`]), SI units, frame 0.

use crate::control::command::Target;
use crate::control::resolved_rate::Solve;
use nalgebra::Vector3;

/// One recorded instant, SI units (frame 0).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sample {
    /// t, s.
    pub t: f64,
    /// Joint angles, rad.
    pub q: Vector3<f64>,
    /// Joint rates applied at t, rad/s.
    pub qd: Vector3<f64>,
    /// Foot position, m.
    pub foot: Vector3<f64>,
    /// Foot velocity J q̇, m/s.
    pub foot_velocity: Vector3<f64>,
    /// Commanded position and velocity.
    pub target: Target,
    /// det J, m³.
    pub det: f64,
    /// σ_min(J), m/rad.
    pub sigma_min: f64,
    /// Yoshikawa manipulability sqrt(det(J Jᵀ)) = |det J| for a square J, m³.
    pub manipulability: f64,
    /// Below the singularity threshold.
    pub near: bool,
    /// How J⁻¹v was solved.
    pub solve: Solve,
    /// The policy changed q̇ (scaled, damped or stopped).
    pub policy_active: bool,
    /// Task-velocity scale of the `scale` policy (1 when not scaling).
    pub scale: f64,
    /// Damping λ used, m/rad.
    pub damping: f64,
    /// The leg is halted by the `stop` policy.
    pub stopped: bool,
    /// The joint-rate limit scaled q̇ down.
    pub rate_limited: bool,
}

impl Sample {
    /// The first quantity of the sample that is NaN or infinite, by name, if any: the run
    /// checks every step with it and stops with [`ScenarioError::Diverged`](super::ScenarioError::Diverged).
    #[inline(always)]
    pub fn non_finite(&self) -> Option<&'static str> {
        // the per-step fast test: a sum of finite numbers is finite unless it overflows,
        // and a sum with a NaN or an infinity among its terms is not finite, so a finite
        // sum clears every quantity at once (no branch per value; the pairs shorten the
        // chain of additions). When it is not finite — a quantity is, or the finite ones
        // overflowed together — the slow path looks at each.
        let v = (self.q + self.qd) + (self.foot + self.foot_velocity) + (self.target.position + self.target.velocity);
        let scalars = (self.det + self.sigma_min) + (self.manipulability + (self.scale + self.damping));
        if ((v.x + v.y) + (v.z + scalars)).is_finite() {
            return None;
        }
        self.first_non_finite()
    }

    /// The slow path of [`non_finite`](Self::non_finite): which quantity it is.
    #[cold]
    #[inline(never)]
    fn first_non_finite(&self) -> Option<&'static str> {
        let vectors = [
            ("q", &self.q),
            ("qd", &self.qd),
            ("foot", &self.foot),
            ("foot_velocity", &self.foot_velocity),
            ("target position", &self.target.position),
            ("target velocity", &self.target.velocity),
        ];
        if let Some((name, _)) = vectors.iter().find(|(_, v)| !v.iter().all(|x| x.is_finite())) {
            return Some(name);
        }
        [
            ("det J", self.det),
            ("sigma_min", self.sigma_min),
            ("manipulability", self.manipulability),
            ("scale", self.scale),
            ("damping", self.damping),
        ]
        .into_iter()
        .find(|(_, v)| !v.is_finite())
        .map(|(name, _)| name)
    }
}
