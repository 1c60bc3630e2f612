//! Fixed-step integrators for q̇ = f(t, q): explicit Euler and classical Runge–Kutta 4.
//!
//! * [`Integrator::Euler`]: q_{k+1} = q_k + dt·f(t_k, q_k), as a fixed-step Simulink run
//!   (the seed's set-up); global error O(dt).
//! * [`Integrator::Rk4`]: the classical fourth-order Runge–Kutta method,
//!   k1 = f(t, q), k2 = f(t + dt/2, q + dt/2·k1), k3 = f(t + dt/2, q + dt/2·k2),
//!   k4 = f(t + dt, q + dt·k3), q_{k+1} = q_k + dt/6·(k1 + 2k2 + 2k3 + k4); global error O(dt⁴).
//!
//! Both work on any fixed-size vector (`SVector<f64, N>`) and never allocate.

use nalgebra::SVector;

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
pub fn step<const N: usize, F>(
    integrator: Integrator,
    t: f64,
    y: &SVector<f64, N>,
    dt: f64,
    mut f: F,
) -> SVector<f64, N>
where
    F: FnMut(f64, &SVector<f64, N>) -> SVector<f64, N>,
{
    let k1 = f(t, y);
    step_from(integrator, t, y, dt, &k1, f)
}

/// [`step`] when the caller already has k1 = f(t, y) (a simulation evaluates it anyway
/// to record the sample at t): Euler then needs no further evaluation, RK4 three more.
#[inline]
pub fn step_from<const N: usize, F>(
    integrator: Integrator,
    t: f64,
    y: &SVector<f64, N>,
    dt: f64,
    k1: &SVector<f64, N>,
    mut f: F,
) -> SVector<f64, N>
where
    F: FnMut(f64, &SVector<f64, N>) -> SVector<f64, N>,
{
    match integrator {
        Integrator::Euler => y + k1 * dt,
        Integrator::Rk4 => {
            let h = 0.5 * dt;
            let k2 = f(t + h, &(y + k1 * h));
            let k3 = f(t + h, &(y + k2 * h));
            let k4 = f(t + dt, &(y + k3 * dt));
            rk4_update(y, dt, k1, &k2, &k3, &k4)
        }
    }
}

/// The classical Runge–Kutta combination y + dt/6·(k1 + 2k2 + 2k3 + k4) of the four stage
/// slopes (dt in s), for a caller that evaluates the stages itself (the simulation's loop,
/// where a closure would be compiled without its target features); [`step_from`] uses it.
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
pub fn rk4_update<const N: usize>(
    y: &SVector<f64, N>,
    dt: f64,
    k1: &SVector<f64, N>,
    k2: &SVector<f64, N>,
    k3: &SVector<f64, N>,
    k4: &SVector<f64, N>,
) -> SVector<f64, N> {
    y + (k1 + (k2 + k3) * 2.0 + k4) * (dt / 6.0)
}
