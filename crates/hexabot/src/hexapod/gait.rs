//! Gaits as plain data: a duty factor and one phase offset per leg.
//!
//! The gait cycle lasts `T` seconds; the cycle phase is `φ(t) = t / T`. Leg i's phase
//! is `p_i = frac(φ + offset_i)`: the leg is in **stance** for `p_i ∈ [0, β)` and in
//! **swing** for `p_i ∈ [β, 1)`, where β is the duty factor (the fraction of the cycle
//! a foot is on the ground). The stance progress is `p_i / β`, the swing progress
//! `(p_i − β) / (1 − β)`, both in [0, 1) (`docs/conventions.md`, "Gaits"). Phases within
//! [`PHASE_EPS`] of a boundary count as the later phase's start for a touch-down and as
//! stance for a lift-off, so that when one leg lands as another lifts (tripod, tetrapod)
//! rounding never leaves both in the air.
//!
//! | gait | β | legs swinging together |
//! |---|---|---|
//! | tripod | 1/2 | {LF, RM, LR} then {RF, LM, RR} |
//! | tetrapod | 2/3 | {LF, RR}, {LM, RF}, {LR, RM}: four feet always down |
//! | ripple | 2/3 | one leg per side, rear to front; the right side half a cycle after the left, each right swing starting half-way through a left one (Ferrell 1995) |
//! | wave | 5/6 | one leg at a time: LR, LM, LF, RR, RM, RF |

use crate::hexapod::robot::{LegId, PerLeg};
use crate::math;
use thiserror::Error;

/// Width of the phase boundaries, fraction of a cycle (1e-9: far above the rounding of
/// t/T, ~1e-16 relative, and far below one tick, 1e-4 of a cycle or more).
pub const PHASE_EPS: f64 = 1e-9;

/// The four named gaits.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum GaitKind {
    /// Two alternating tripods; β = 1/2.
    Tripod,
    /// One leg per side at a time, rear to front, the sides half a cycle apart; β = 2/3
    /// (Ferrell 1995, "A comparison of three insect-inspired locomotion controllers").
    Ripple,
    /// One leg at a time; β = 5/6.
    Wave,
    /// Three diagonal pairs in turn; β = 2/3.
    Tetrapod,
}

impl GaitKind {
    /// All named gaits.
    pub const ALL: [GaitKind; 4] = [GaitKind::Tripod, GaitKind::Ripple, GaitKind::Wave, GaitKind::Tetrapod];

    /// `tripod`, `ripple`, `wave`, `tetrapod`.
    pub fn as_str(self) -> &'static str {
        match self {
            GaitKind::Tripod => "tripod",
            GaitKind::Ripple => "ripple",
            GaitKind::Wave => "wave",
            GaitKind::Tetrapod => "tetrapod",
        }
    }
}

/// A gait: duty factor β and the phase offset of every leg (fractions of a cycle).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Gait {
    /// Fraction of the cycle each foot is on the ground, in (0, 1).
    pub duty_factor: f64,
    /// Phase offset of each leg, in [0, 1): leg i starts its stance when
    /// `frac(t / T + offset_i) = 0`.
    pub phase_offsets: PerLeg<f64>,
}

/// Where a leg is in its cycle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum LegPhase {
    /// Foot on the ground; progress through the stance in [0, 1).
    Stance(f64),
    /// Foot in the air; progress through the swing in [0, 1).
    Swing(f64),
}

impl LegPhase {
    /// Is the foot on the ground?
    pub fn is_stance(self) -> bool {
        matches!(self, LegPhase::Stance(_))
    }
}

/// Why gait data is not a gait.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum GaitError {
    /// β outside (0, 1).
    #[error("duty factor {0} must lie strictly between 0 and 1")]
    DutyFactor(f64),
    /// An offset outside [0, 1) or not finite.
    #[error("phase offset of leg {leg} = {value} must lie in [0, 1)")]
    PhaseOffset {
        /// Which leg.
        leg: LegId,
        /// The value given (fraction of a cycle).
        value: f64,
    },
}

impl Gait {
    /// A gait from data, checked: 0 < β < 1, every offset in [0, 1).
    ///
    /// ```
    /// use hexabot::{hexapod::gait::Gait, PerLeg};
    /// assert!(Gait::new(1.2, PerLeg([0.0; 6])).is_err());
    /// ```
    pub fn new(duty_factor: f64, phase_offsets: PerLeg<f64>) -> Result<Self, GaitError> {
        if !(duty_factor > 0.0 && duty_factor < 1.0) {
            return Err(GaitError::DutyFactor(duty_factor));
        }
        for (leg, &value) in phase_offsets.iter() {
            if !(0.0..1.0).contains(&value) {
                return Err(GaitError::PhaseOffset { leg, value });
            }
        }
        Ok(Gait {
            duty_factor,
            phase_offsets,
        })
    }

    /// The data of a named gait (table in the module documentation).
    ///
    /// ```
    /// use hexabot::hexapod::gait::{Gait, GaitKind};
    /// let g = Gait::of(GaitKind::Tripod);
    /// assert_eq!(g.duty_factor, 0.5);
    /// ```
    pub fn of(kind: GaitKind) -> Gait {
        // Offsets in LegId order: LF, LM, LR, RF, RM, RR.
        let (duty_factor, offsets) = match kind {
            GaitKind::Tripod => (0.5, [0.0, 0.5, 0.0, 0.5, 0.0, 0.5]),
            // A leg swings during p ∈ [β, 1), i.e. from t/T = β − offset (mod 1).
            // Wave: swings start at LR 0, LM 1/6, LF 2/6, RR 3/6, RM 4/6, RF 5/6.
            GaitKind::Wave => {
                let start = [2.0, 1.0, 0.0, 5.0, 4.0, 3.0];
                (
                    5.0 / 6.0,
                    start.map(|s: f64| math::rem_euclid(5.0 / 6.0 - s / 6.0, 1.0)),
                )
            }
            // Ripple (Ferrell 1995; mithi/hexapod): each side a rear-to-front wave of
            // swings a third of a cycle long, back to back; the right side half a cycle
            // after the left, so each right swing starts half-way through a left one.
            // Swing starts: LR 0, LM 1/3, LF 2/3; RR 1/2, RM 5/6, RF 1/6.
            GaitKind::Ripple => {
                let start = [2.0 / 3.0, 1.0 / 3.0, 0.0, 1.0 / 6.0, 5.0 / 6.0, 0.5];
                (2.0 / 3.0, start.map(|s: f64| math::rem_euclid(2.0 / 3.0 - s, 1.0)))
            }
            // Tetrapod: pairs {LR, RM}, {LM, RF}, {LF, RR} swing at 0, 1/3, 2/3.
            GaitKind::Tetrapod => {
                let start = [2.0 / 3.0, 1.0 / 3.0, 0.0, 1.0 / 3.0, 0.0, 2.0 / 3.0];
                (2.0 / 3.0, start.map(|s: f64| math::rem_euclid(2.0 / 3.0 - s, 1.0)))
            }
        };
        Gait {
            duty_factor,
            phase_offsets: PerLeg(offsets.map(|o: f64| if o >= 1.0 - 1e-12 { 0.0 } else { o })),
        }
    }

    /// Phase of `leg` at cycle phase `cycle_phase` (= t / T, any real number).
    ///
    /// ```
    /// use hexabot::hexapod::gait::{Gait, GaitKind, LegPhase};
    /// use hexabot::LegId;
    /// let g = Gait::of(GaitKind::Tripod);
    /// assert_eq!(g.leg_phase(LegId::LeftFront, 0.25), LegPhase::Stance(0.5));
    /// assert_eq!(g.leg_phase(LegId::RightFront, 0.25), LegPhase::Swing(0.5));
    /// ```
    #[inline]
    pub fn leg_phase(&self, leg: LegId, cycle_phase: f64) -> LegPhase {
        // frac(cycle_phase + offset) with one floor (offsets lie in [0, 1)).
        let mut p = cycle_phase - math::floor(cycle_phase) + self.phase_offsets[leg];
        if p >= 1.0 {
            p -= 1.0;
        }
        if p > 1.0 - PHASE_EPS {
            p = 0.0; // touching down
        }
        let beta = self.duty_factor;
        if p < beta + PHASE_EPS {
            LegPhase::Stance((p / beta).min(1.0))
        } else {
            LegPhase::Swing(((p - beta) / (1.0 - beta)).clamp(0.0, 1.0))
        }
    }

    /// Fraction of the cycle each foot is in the air: 1 − β.
    pub fn swing_fraction(&self) -> f64 {
        1.0 - self.duty_factor
    }
}
