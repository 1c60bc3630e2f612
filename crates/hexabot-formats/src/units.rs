//! Units at the boundary: the one place where file and flag units become SI and back.
//!
//! The library works in m and rad. Leg files say `length_unit = "mm" | "m"` and
//! `angle_unit = "deg" | "rad"`; outputs state their unit next to every number.

use serde::Deserialize;

/// Unit of lengths in a file or an output.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Default)]
#[serde(rename_all = "lowercase")]
pub enum LengthUnit {
    /// Millimetres.
    #[default]
    Mm,
    /// Metres.
    M,
}

impl LengthUnit {
    /// Metres per one of this unit.
    pub fn metres(self) -> f64 {
        match self {
            LengthUnit::Mm => 1e-3,
            LengthUnit::M => 1.0,
        }
    }
    /// A length in this unit → m.
    pub fn unit_to_si(self, v: f64) -> f64 {
        v * self.metres()
    }
    /// A length in m → this unit.
    pub fn si_to_unit(self, v_m: f64) -> f64 {
        v_m / self.metres()
    }
    /// `mm` or `m`.
    pub fn as_str(self) -> &'static str {
        match self {
            LengthUnit::Mm => "mm",
            LengthUnit::M => "m",
        }
    }
}

/// Unit of angles in a file or on the command line.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Default)]
#[serde(rename_all = "lowercase")]
pub enum AngleUnit {
    /// Degrees.
    #[default]
    Deg,
    /// Radians.
    Rad,
}

impl AngleUnit {
    /// An angle in this unit → rad.
    pub fn unit_to_si(self, v: f64) -> f64 {
        match self {
            AngleUnit::Deg => v.to_radians(),
            AngleUnit::Rad => v,
        }
    }
    /// An angle in rad → this unit.
    pub fn si_to_unit(self, v_rad: f64) -> f64 {
        match self {
            AngleUnit::Deg => v_rad.to_degrees(),
            AngleUnit::Rad => v_rad,
        }
    }
    /// `deg` or `rad`.
    pub fn as_str(self) -> &'static str {
        match self {
            AngleUnit::Deg => "deg",
            AngleUnit::Rad => "rad",
        }
    }
}

/// Unit of masses in a leg file (`mass_unit`); inertias are in mass_unit·length_unit².
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Default)]
#[serde(rename_all = "lowercase")]
pub enum MassUnit {
    /// Kilograms.
    #[default]
    Kg,
    /// Grams.
    G,
}

impl MassUnit {
    /// Kilograms per one of this unit.
    pub fn kilograms(self) -> f64 {
        match self {
            MassUnit::Kg => 1.0,
            MassUnit::G => 1e-3,
        }
    }
    /// A mass in this unit → kg.
    pub fn unit_to_si(self, v: f64) -> f64 {
        v * self.kilograms()
    }
    /// A mass in kg → this unit.
    pub fn si_to_unit(self, kg: f64) -> f64 {
        kg / self.kilograms()
    }
    /// `kg` or `g`.
    pub fn as_str(self) -> &'static str {
        match self {
            MassUnit::Kg => "kg",
            MassUnit::G => "g",
        }
    }
}

/// An inertia in mass_unit·length_unit² → kg·m².
pub fn inertia_to_si(v: f64, mass: MassUnit, length: LengthUnit) -> f64 {
    v * mass.kilograms() * length.metres() * length.metres()
}

/// An inertia in kg·m² → mass_unit·length_unit².
pub fn inertia_from_si(v: f64, mass: MassUnit, length: LengthUnit) -> f64 {
    v / (mass.kilograms() * length.metres() * length.metres())
}

/// A value converted back from SI for a message, rounded to 9 decimals so that a file's
/// `60` degrees reads `60`, not `59.99999999999999` (display only; never computed with).
pub fn for_message(v: f64) -> f64 {
    let r = (v * 1e9).round() / 1e9;
    if r.is_finite() {
        r + 0.0 // + 0.0: no "-0"
    } else {
        v
    }
}
