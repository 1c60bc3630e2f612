//! Library errors as `hexabot.errors` exceptions: the class of the command's `--json`
//! kind, the library's message, and its numbers (SI) as attributes.

use hexabot::ik::IkError;
use hexabot::ModelError;
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// An exception of class `class` (in `hexabot.errors`) with `message` and the attributes
/// `fill` sets. Should the class itself fail to load, that failure is raised instead.
pub fn raise(
    py: Python<'_>,
    class: &str,
    message: impl Into<String>,
    fill: impl FnOnce(&Bound<'_, PyDict>) -> PyResult<()>,
) -> PyErr {
    let message = message.into();
    let make = || -> PyResult<PyErr> {
        let cls = py.import("hexabot.errors")?.getattr(class)?;
        let details = PyDict::new(py);
        fill(&details)?;
        Ok(PyErr::from_value(cls.call((message,), Some(&details))?))
    };
    make().unwrap_or_else(|e| e)
}

/// A `BadInput` error with only a message.
pub fn bad_input(py: Python<'_>, message: impl Into<String>) -> PyErr {
    raise(py, "BadInput", message, |_| Ok(()))
}

/// The message of an error in row `row` of a batch.
fn in_row(row: Option<usize>, message: String) -> String {
    match row {
        Some(i) => format!("row {i}: {message}"),
        None => message,
    }
}

/// A model error (joint count, values, domain, limits, construction) as an exception;
/// `row` is the batch row it came from.
pub fn model_error(py: Python<'_>, e: &ModelError, row: Option<usize>) -> PyErr {
    let class = match e {
        ModelError::OutsideLimits { .. } => "OutsideLimits",
        _ => "BadInput",
    };
    raise(py, class, in_row(row, e.to_string()), |d| {
        if let Some(i) = row {
            d.set_item("row", i)?;
        }
        match e {
            ModelError::JointCount { expected, got } => {
                d.set_item("expected", expected)?;
                d.set_item("got", got)?;
            }
            ModelError::NonFiniteJoint { joint, name, value } => {
                d.set_item("joint", joint)?;
                d.set_item("name", name)?;
                d.set_item("value", value)?;
            }
            ModelError::JointOutOfDomain {
                joint,
                name,
                value,
                bound,
                unit,
            } => {
                d.set_item("joint", joint)?;
                d.set_item("name", name)?;
                d.set_item("value", value)?;
                d.set_item("bound", bound)?;
                d.set_item("unit", unit)?;
            }
            ModelError::JointInputOutOfDomain {
                quantity,
                joint,
                name,
                value,
                bound,
            } => {
                d.set_item("quantity", quantity)?;
                d.set_item("joint", joint)?;
                d.set_item("name", name)?;
                d.set_item("value", value)?;
                d.set_item("bound", bound)?;
            }
            ModelError::OutsideLimits {
                joint,
                name,
                value,
                lower,
                upper,
            } => {
                d.set_item("joint", joint)?;
                d.set_item("name", name)?;
                d.set_item("value", value)?;
                d.set_item("lower", lower)?;
                d.set_item("upper", upper)?;
            }
            ModelError::NonFiniteParameter {
                frame,
                name,
                field,
                value,
            } => {
                d.set_item("frame", frame)?;
                d.set_item("name", name)?;
                d.set_item("field", field)?;
                d.set_item("value", value)?;
            }
            ModelError::ParameterOutOfDomain {
                frame,
                name,
                field,
                value,
                bound,
                unit,
            } => {
                d.set_item("frame", frame)?;
                d.set_item("name", name)?;
                d.set_item("field", field)?;
                d.set_item("value", value)?;
                d.set_item("bound", bound)?;
                d.set_item("unit", unit)?;
            }
            ModelError::InvertedLimits {
                frame,
                name,
                lower,
                upper,
            } => {
                d.set_item("frame", frame)?;
                d.set_item("name", name)?;
                d.set_item("lower", lower)?;
                d.set_item("upper", upper)?;
            }
            ModelError::NoInertia { joint, name, inertia } => {
                d.set_item("joint", joint)?;
                d.set_item("name", name)?;
                d.set_item("inertia", inertia)?;
            }
            ModelError::NonFiniteResult { quantity } => d.set_item("quantity", quantity)?,
            ModelError::TooManyJoints { dof, max } => {
                d.set_item("dof", dof)?;
                d.set_item("max", max)?;
            }
            ModelError::OverCapacity {
                frames,
                joints,
                max_frames,
                max_joints,
            } => {
                d.set_item("frames", frames)?;
                d.set_item("joints", joints)?;
                d.set_item("max_frames", max_frames)?;
                d.set_item("max_joints", max_joints)?;
            }
            ModelError::NonFiniteGravity { gravity } => d.set_item("gravity", gravity.to_vec())?,
            ModelError::EmptyTable
            | ModelError::LimitsOnFixed { .. }
            | ModelError::DuplicateName { .. }
            | ModelError::EmptyName { .. }
            | ModelError::Inertial { .. }
            | ModelError::NegativeJointParameter { .. }
            | ModelError::JointParameterOnFixed { .. }
            | ModelError::SingularValues { .. } => {}
        }
        Ok(())
    })
}

/// An IK error as an exception, `row` its batch row.
pub fn ik_error(py: Python<'_>, e: &IkError, row: Option<usize>) -> PyErr {
    if let IkError::Seed(m) = e {
        return model_error(py, m, row);
    }
    let class = match e {
        IkError::Unreachable { .. } => "Unreachable",
        IkError::NotConverged { .. } => "NotConverged",
        IkError::OutsideLimits { .. } => "OutsideLimits",
        IkError::NoClosedForm { .. } => "NoClosedForm",
        _ => "BadInput",
    };
    raise(py, class, in_row(row, e.to_string()), |d| {
        if let Some(i) = row {
            d.set_item("row", i)?;
        }
        match e {
            IkError::Unreachable {
                distance,
                min_reach,
                max_reach,
                coxa,
            } => {
                d.set_item("distance", distance)?;
                d.set_item("min_reach", min_reach)?;
                d.set_item("max_reach", max_reach)?;
                d.set_item("coxa", coxa.as_str())?;
            }
            IkError::NotConverged {
                residual,
                iterations,
                tolerance,
                q,
            } => {
                d.set_item("residual", residual)?;
                d.set_item("iterations", iterations)?;
                d.set_item("tolerance", tolerance)?;
                d.set_item("q", q.clone())?;
            }
            IkError::OutsideLimits { branch, violation } => {
                d.set_item("branch", branch.as_str())?;
                d.set_item("joint", violation.joint + 1)?;
                d.set_item("value", violation.value)?;
                d.set_item("bound", violation.bound)?;
            }
            IkError::NoClosedForm { reason } => d.set_item("reason", reason)?,
            IkError::NonFiniteTarget { axis, value } => {
                d.set_item("axis", axis.to_string())?;
                d.set_item("value", value)?;
            }
            IkError::TargetOutOfDomain { axis, value, bound } => {
                d.set_item("axis", axis.to_string())?;
                d.set_item("value", value)?;
                d.set_item("bound", bound)?;
            }
            IkError::InvalidOption { name, value, expected } => {
                d.set_item("option", name)?;
                d.set_item("value", value)?;
                d.set_item("expected", expected)?;
            }
            IkError::Seed(_) => {}
        }
        Ok(())
    })
}
