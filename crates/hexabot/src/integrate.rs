//! Fixed-step integrators, the crate's one home of them: for a first-order system
//! q̇ = f(t, q) explicit Euler and the classical Runge–Kutta 4 ([`Integrator`], [`step`]),
//! and for a second-order one q̈ = a(t, q, q̇) semi-implicit Euler and the same RK4 on the
//! phase state (q, q̇) ([`SecondOrderIntegrator`], [`step_second_order`]).
//!
//! * [`Integrator::Euler`]: q_{k+1} = q_k + dt·f(t_k, q_k), as a fixed-step Simulink run
//!   (the seed's set-up); global error O(dt).
//! * [`Integrator::Rk4`]: the classical fourth-order Runge–Kutta method,
//!   k1 = f(t, q), k2 = f(t + dt/2, q + dt/2·k1), k3 = f(t + dt/2, q + dt/2·k2),
//!   k4 = f(t + dt, q + dt·k3), q_{k+1} = q_k + dt/6·(k1 + 2k2 + 2k3 + k4); global error O(dt⁴).
//!
//! * [`SecondOrderIntegrator::SemiImplicitEuler`]: q̇⁺ = q̇ + dt·q̈(q, q̇), q⁺ = q + dt·q̇⁺
//!   (symplectic: velocity first, then position with the new velocity); first order.
//! * [`SecondOrderIntegrator::Rk4`]: RK4 above on y = (q, q̇), f(t, y) = (q̇, a(t, q, q̇)).
//!
//! They work on any [`State`] (a fixed-size vector `SVector<f64, N>`, a [`Phase`]) and
//! never allocate.

use core::ops::{Add, Mul};
use nalgebra::SVector;

/// What a fixed-step method can advance: a value that adds and scales by a step (s).
pub trait State: Copy + Add<Output = Self> + Mul<f64, Output = Self> {}

impl<T: Copy + Add<Output = T> + Mul<f64, Output = T>> State for T {}

/// The phase state (q, q̇) of a second-order system, SI units of the coordinates.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Phase<const N: usize> {
    /// Positions, rad or m.
    pub q: SVector<f64, N>,
    /// Velocities, rad/s or m/s.
    pub qd: SVector<f64, N>,
}

impl<const N: usize> Add for Phase<N> {
    type Output = Self;
    #[inline(always)]
    fn add(self, other: Self) -> Self {
        Phase {
            q: self.q + other.q,
            qd: self.qd + other.qd,
        }
    }
}

impl<const N: usize> Mul<f64> for Phase<N> {
    type Output = Self;
    #[inline(always)]
    fn mul(self, s: f64) -> Self {
        Phase {
            q: self.q * s,
            qd: self.qd * s,
        }
    }
}

/// Which fixed-step method advances the state.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum Integrator {
    /// Explicit forward Euler, first order.
    #[default]
    Euler,
    /// Classical fourth-order Runge–Kutta.
    Rk4,
}

impl Integrator {
    /// Stable identifier: `euler`, `rk4`.
    pub fn as_str(self) -> &'static str {
        match self {
            Integrator::Euler => "euler",
            Integrator::Rk4 => "rk4",
        }
    }

    /// Order of the global error in dt (1 for Euler, 4 for RK4).
    pub fn order(self) -> u32 {
        match self {
            Integrator::Euler => 1,
            Integrator::Rk4 => 4,
        }
    }

    /// Evaluations of `f` per step (1 for Euler, 4 for RK4).
    pub fn stages(self) -> usize {
        match self {
            Integrator::Euler => 1,
            Integrator::Rk4 => 4,
        }
    }
}

/// One step of `integrator` from (t, y) with step `dt` (s) for ẏ = f(t, y); returns y(t + dt).
///
/// ```
/// use hexabot::integrate::{step, Integrator};
/// use nalgebra::Vector1;
/// // ẏ = y, y(0) = 1: one RK4 step of 0.1 s is e^0.1 to 1e-7.
/// let y = step(Integrator::Rk4, 0.0, &Vector1::new(1.0), 0.1, |_, y| *y);
/// assert!((y.x - 0.1f64.exp()).abs() < 1e-7);
/// ```
#[inline]
pub fn step<Y: State, F>(integrator: Integrator, t: f64, y: &Y, dt: f64, mut f: F) -> Y
where
    F: FnMut(f64, &Y) -> Y,
{
    let k1 = f(t, y);
    step_from(integrator, t, y, dt, &k1, f)
}

/// [`step`] when the caller already has k1 = f(t, y) (a simulation evaluates it anyway
/// to record the sample at t): Euler then needs no further evaluation, RK4 three more.
#[inline(always)]
pub fn step_from<Y: State, F>(integrator: Integrator, t: f64, y: &Y, dt: f64, k1: &Y, mut f: F) -> Y
where
    F: FnMut(f64, &Y) -> Y,
{
    match integrator {
        Integrator::Euler => *y + *k1 * dt,
        Integrator::Rk4 => {
            let k2 = f(t + RK4_NODES[1] * dt, &rk4_stage(y, dt, 1, k1));
            let k3 = f(t + RK4_NODES[2] * dt, &rk4_stage(y, dt, 2, &k2));
            let k4 = f(t + RK4_NODES[3] * dt, &rk4_stage(y, dt, 3, &k3));
            rk4_update(y, dt, k1, &k2, &k3, &k4)
        }
    }
}

/// RK4's nodes c_i: stage i (0-based) is evaluated at t + c_i·dt.
pub const RK4_NODES: [f64; 4] = [0.0, 0.5, 0.5, 1.0];

/// The state at which RK4 evaluates its stage `stage` (1, 2 or 3, 0-based: the second to
/// fourth), y + c_i·dt·k_{i−1} from the previous stage's slope `k_prev` (dt in s). For a
/// caller that evaluates the stages in its own function instead of through a closure
/// (the servo simulation, whose forward dynamics run in code compiled for the
/// processor's instruction set); [`step_from`] is made of it and [`rk4_update`].
///
/// ```
/// use hexabot::integrate::{rk4_stage, rk4_update, step, Integrator};
/// use nalgebra::Vector1;
/// // ẏ = y from y = 1 with dt = 0.1, the stages written out
/// let (y, dt) = (Vector1::new(1.0), 0.1);
/// let k1 = y;
/// let k2 = rk4_stage(&y, dt, 1, &k1);
/// let k3 = rk4_stage(&y, dt, 2, &k2);
/// let k4 = rk4_stage(&y, dt, 3, &k3);
/// assert_eq!(k2, y + k1 * 0.05);
/// assert_eq!(rk4_update(&y, dt, &k1, &k2, &k3, &k4), step(Integrator::Rk4, 0.0, &y, dt, |_, y| *y));
/// ```
#[inline(always)]
pub fn rk4_stage<Y: State>(y: &Y, dt: f64, stage: usize, k_prev: &Y) -> Y {
    *y + rk4_increment(dt, stage, k_prev)
}

/// The increment c_i·dt·k_{i−1} of RK4's stage `stage` over the step's start
/// ([`rk4_stage`] is y plus it), for a caller whose evaluation uses it directly.
#[inline(always)]
pub fn rk4_increment<Y: State>(dt: f64, stage: usize, k_prev: &Y) -> Y {
    *k_prev * (RK4_NODES[stage] * dt)
}

/// The classical Runge–Kutta combination y + dt/6·(k1 + 2k2 + 2k3 + k4) of the four stage
/// slopes (dt in s); [`step_from`] uses it.
///
/// ```
/// use hexabot::integrate::{rk4_update, step, Integrator};
/// use nalgebra::Vector1;
/// // ẏ = y from y = 1 with dt = 0.1: the stage slopes by hand.
/// let (y, dt) = (Vector1::new(1.0), 0.1);
/// let k1 = y;
/// let k2 = y + k1 * 0.05;
/// let k3 = y + k2 * 0.05;
/// let k4 = y + k3 * 0.1;
/// assert_eq!(rk4_update(&y, dt, &k1, &k2, &k3, &k4), step(Integrator::Rk4, 0.0, &y, dt, |_, y| *y));
/// ```
#[inline(always)]
pub fn rk4_update<Y: State>(y: &Y, dt: f64, k1: &Y, k2: &Y, k3: &Y, k4: &Y) -> Y {
    *y + (*k1 + (*k2 + *k3) * 2.0 + *k4) * (dt / 6.0)
}

/// Which fixed-step method advances a second-order system q̈ = a(t, q, q̇).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "snake_case"))]
pub enum SecondOrderIntegrator {
    /// Symplectic (semi-implicit) Euler: velocity first, then position with the new velocity.
    #[default]
    SemiImplicitEuler,
    /// Classic Runge–Kutta, fourth order, on the phase state (q, q̇).
    Rk4,
}

impl SecondOrderIntegrator {
    /// Evaluations of the acceleration per step (1 for semi-implicit Euler, 4 for RK4).
    pub fn stages(self) -> usize {
        match self {
            SecondOrderIntegrator::SemiImplicitEuler => 1,
            SecondOrderIntegrator::Rk4 => 4,
        }
    }
}

/// One step of `integrator` of length `dt` (s) from (t, `y`) for q̈ = `accel`(t, q, q̇),
/// given the acceleration `qdd0` at the step's start (a simulation evaluates it anyway
/// for its sample): semi-implicit Euler needs no further evaluation, RK4 three more.
///
/// ```
/// use hexabot::integrate::{step_second_order, Phase, SecondOrderIntegrator};
/// use nalgebra::Vector1;
/// // q̈ = −q from (1, 0): one RK4 step of 0.1 s is (cos 0.1, −sin 0.1) to 1e-7.
/// let y = Phase { q: Vector1::new(1.0), qd: Vector1::new(0.0) };
/// let y1 = step_second_order(SecondOrderIntegrator::Rk4, 0.0, &y, 0.1, &(-y.q), |_, q, _| -q);
/// assert!((y1.q.x - 0.1f64.cos()).abs() < 1e-7 && (y1.qd.x + 0.1f64.sin()).abs() < 1e-7);
/// // semi-implicit Euler: q̇ first, then q with the new q̇
/// let y1 = step_second_order(SecondOrderIntegrator::SemiImplicitEuler, 0.0, &y, 0.1, &(-y.q), |_, q, _| -q);
/// assert_eq!((y1.qd.x, y1.q.x), (-0.1, 1.0 - 0.01));
/// ```
#[inline(always)]
pub fn step_second_order<const N: usize, F>(
    integrator: SecondOrderIntegrator,
    t: f64,
    y: &Phase<N>,
    dt: f64,
    qdd0: &SVector<f64, N>,
    mut accel: F,
) -> Phase<N>
where
    F: FnMut(f64, &SVector<f64, N>, &SVector<f64, N>) -> SVector<f64, N>,
{
    match integrator {
        SecondOrderIntegrator::SemiImplicitEuler => semi_implicit_euler(y, dt, qdd0),
        SecondOrderIntegrator::Rk4 => {
            let k1 = Phase { q: y.qd, qd: *qdd0 };
            step_from(Integrator::Rk4, t, y, dt, &k1, |t, s| Phase {
                q: s.qd,
                qd: accel(t, &s.q, &s.qd),
            })
        }
    }
}

/// One semi-implicit (symplectic) Euler step of length `dt` (s) from `y` with the
/// acceleration `qdd` at y: q̇⁺ = q̇ + dt·q̈, q⁺ = q + dt·q̇⁺.
#[inline(always)]
pub fn semi_implicit_euler<const N: usize>(y: &Phase<N>, dt: f64, qdd: &SVector<f64, N>) -> Phase<N> {
    let qd = y.qd + qdd * dt;
    Phase { q: y.q + qd * dt, qd }
}
