//! Errors of model construction and of calls that take joint values from outside.
//!
//! Every variant carries the offending numbers (SI units: m, rad) and the name of the
//! frame or the index of the joint, so that a caller can print a message that says what
//! was wrong without guessing.

use thiserror::Error;

/// Why a leg model could not be built, or why a joint vector does not fit it.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum ModelError {
    /// The DH table has no rows.
    #[error("the DH table is empty: a leg needs at least one [[frame]]")]
    EmptyTable,
    /// A DH parameter is NaN or infinite.
    #[error("frame {frame} ('{name}'): {field} = {value} is not a finite number")]
    NonFiniteParameter {
        /// 1-based row index in the DH table.
        frame: usize,
        /// Frame name.
        name: String,
        /// Parameter name (`d`, `alpha`, `r`, `theta`, `limits`).
        field: &'static str,
        /// The value found.
        value: f64,
    },
    /// Joint limits with lower > upper.
    #[error("frame {frame} ('{name}'): limits [{lower}, {upper}] have lower > upper")]
    InvertedLimits {
        /// 1-based row index.
        frame: usize,
        /// Frame name.
        name: String,
        /// Lower limit (rad or m).
        lower: f64,
        /// Upper limit (rad or m).
        upper: f64,
    },
    /// Limits given on a fixed row, which has no joint variable.
    #[error("frame {frame} ('{name}'): a fixed frame has no joint, so it cannot have limits")]
    LimitsOnFixed {
        /// 1-based row index.
        frame: usize,
        /// Frame name.
        name: String,
    },
    /// Two frames share a name.
    #[error("frame {frame}: the name '{name}' is used by an earlier frame")]
    DuplicateName {
        /// 1-based row index.
        frame: usize,
        /// Repeated name.
        name: String,
    },
    /// A frame name is empty.
    #[error("frame {frame}: the name is empty")]
    EmptyName {
        /// 1-based row index.
        frame: usize,
    },
    /// A joint vector has the wrong length.
    #[error("expected {expected} joint values, got {got}")]
    JointCount {
        /// Number of joints in the model.
        expected: usize,
        /// Number of values given.
        got: usize,
    },
    /// A joint value is NaN or infinite.
    #[error("joint {joint} ('{name}'): value {value} is not a finite number")]
    NonFiniteJoint {
        /// 1-based joint index.
        joint: usize,
        /// Name of the joint's frame.
        name: String,
        /// The value found.
        value: f64,
    },
    /// A joint value lies outside its (inclusive) limits.
    #[error("joint {joint} ('{name}'): value {value} is outside the limits [{lower}, {upper}]")]
    OutsideLimits {
        /// 1-based joint index.
        joint: usize,
        /// Name of the joint's frame.
        name: String,
        /// The value found (rad or m).
        value: f64,
        /// Lower limit (rad or m).
        lower: f64,
        /// Upper limit (rad or m).
        upper: f64,
    },
}
