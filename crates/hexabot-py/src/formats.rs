//! The file formats (`hexabot_formats`) from Python: the readers' errors as exceptions,
//! a dict as the TOML table a file would give, the `samples.csv` columns as numpy
//! arrays, and the `summary.json` structures as plain Python values.

use crate::array::{array, bool_array};
use crate::error::raise;
use hexabot_formats::column::{Column, Style};
use hexabot_formats::experiment::RunError;
use hexabot_formats::FormatError;
use pyo3::exceptions::{PyFileNotFoundError, PyOSError, PyPermissionError};
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyInt, PyList, PyString, PyTuple};

/// A reader's error: `BadInput` with `file`, `field`, `value`; a file that cannot be
/// read: `FileNotFoundError`, `PermissionError` or `OSError` with its path.
pub fn format_error(py: Python<'_>, e: &FormatError) -> PyErr {
    match e {
        FormatError::BadInput { file, field, value, .. } => raise(py, "BadInput", e.to_string(), |d| {
            d.set_item("file", file)?;
            d.set_item("field", field)?;
            d.set_item("value", value)
        }),
        FormatError::Read { file, source, .. } => {
            let args = (source.raw_os_error().unwrap_or(0), e.to_string(), file.clone());
            match source.kind() {
                std::io::ErrorKind::NotFound => PyFileNotFoundError::new_err(args),
                std::io::ErrorKind::PermissionDenied => PyPermissionError::new_err(args),
                _ => PyOSError::new_err(args),
            }
        }
    }
}

/// A run's error: the reader's kinds, or the IK reference's refusal (`Unreachable`,
/// `NearSingular`, `OutsideLimits`) with its time, target and reason.
pub fn run_error(py: Python<'_>, e: &RunError) -> PyErr {
    match e {
        RunError::Refused(f) => format_error(py, f),
        RunError::Reference {
            kind,
            message,
            t,
            target,
            length_unit,
            reason,
        } => {
            let class = match *kind {
                "unreachable" => "Unreachable",
                "outside_limits" => "OutsideLimits",
                _ => "NearSingular",
            };
            raise(py, class, message.clone(), |d| {
                d.set_item("t", t)?;
                d.set_item("target", target.to_vec())?;
                d.set_item("length_unit", length_unit)?;
                d.set_item("reason", reason)
            })
        }
    }
}

/// A Python dict (str keys; str, bool, int, float, list, tuple, dict values) as a TOML
/// table; `at` is the key path, for the message of a value TOML cannot hold.
pub fn toml_table(py: Python<'_>, dict: &Bound<'_, PyDict>, at: &str) -> PyResult<toml::Table> {
    let mut table = toml::Table::new();
    for (k, v) in dict.iter() {
        let Ok(key) = k.extract::<String>() else {
            return Err(raise(
                py,
                "BadInput",
                format!("scenario dict: {at}key {k:?} is not a string"),
                |d| d.set_item("field", format!("{at}{k}")),
            ));
        };
        let value = toml_value(py, &v, &format!("{at}{key}"))?;
        table.insert(key, value);
    }
    Ok(table)
}

fn toml_value(py: Python<'_>, v: &Bound<'_, PyAny>, at: &str) -> PyResult<toml::Value> {
    // bool before int: Python's True is an int
    if v.is_instance_of::<PyBool>() {
        return Ok(toml::Value::Boolean(v.extract()?));
    }
    if v.is_instance_of::<PyInt>() {
        return match v.extract::<i64>() {
            Ok(i) => Ok(toml::Value::Integer(i)),
            Err(_) => Err(raise(
                py,
                "BadInput",
                format!("scenario dict: {at} = {v} does not fit a 64-bit integer"),
                |d| {
                    d.set_item("field", at)?;
                    d.set_item("value", v.to_string())
                },
            )),
        };
    }
    if v.is_instance_of::<PyFloat>() {
        return Ok(toml::Value::Float(v.extract()?));
    }
    if v.is_instance_of::<PyString>() {
        return Ok(toml::Value::String(v.extract()?));
    }
    if let Ok(d) = v.cast::<PyDict>() {
        return Ok(toml::Value::Table(toml_table(py, d, &format!("{at}."))?));
    }
    if v.is_instance_of::<PyList>() || v.is_instance_of::<PyTuple>() {
        let mut items = Vec::new();
        for (i, item) in v.try_iter()?.enumerate() {
            items.push(toml_value(py, &item?, &format!("{at}[{}]", i + 1))?);
        }
        return Ok(toml::Value::Array(items));
    }
    // numpy scalars and other numbers
    if let Ok(x) = v.extract::<f64>() {
        return Ok(toml::Value::Float(x));
    }
    Err(raise(
        py,
        "BadInput",
        format!(
            "scenario dict: {at} = {v:?} ({}) is not a TOML value (str, bool, int, float, list, dict)",
            v.get_type().name()?
        ),
        |d| {
            d.set_item("field", at)?;
            d.set_item("value", v.to_string())
        },
    ))
}

/// A serde value (a summary structure) as plain Python values: dicts, lists, floats,
/// ints, strings, bools and None.
pub fn to_python<'py>(py: Python<'py>, v: &serde_json::Value) -> PyResult<Bound<'py, PyAny>> {
    use serde_json::Value;
    Ok(match v {
        Value::Null => py.None().into_bound(py),
        Value::Bool(b) => PyBool::new(py, *b).to_owned().into_any(),
        Value::Number(n) => match (n.as_i64(), n.as_u64(), n.as_f64()) {
            (Some(i), _, _) => i.into_pyobject(py)?.into_any(),
            (None, Some(u), _) => u.into_pyobject(py)?.into_any(),
            (None, None, Some(f)) => f.into_pyobject(py)?.into_any(),
            _ => py.None().into_bound(py),
        },
        Value::String(s) => PyString::new(py, s).into_any(),
        Value::Array(items) => {
            let list = PyList::empty(py);
            for item in items {
                list.append(to_python(py, item)?)?;
            }
            list.into_any()
        }
        Value::Object(map) => {
            let d = PyDict::new(py);
            for (k, item) in map {
                d.set_item(k, to_python(py, item)?)?;
            }
            d.into_any()
        }
    })
}

/// `samples` (one value per column and row, row after row) as a dict of numpy arrays keyed
/// by the column names, flags as booleans, and the `units` dict (a flag's unit says what
/// 1 means).
pub fn columns_to_numpy<'py>(
    py: Python<'py>,
    columns: &[Column],
    values: &[f64],
) -> PyResult<(Bound<'py, PyDict>, Bound<'py, PyDict>)> {
    let width = columns.len();
    let n = values.len().checked_div(width).unwrap_or(0);
    let samples = PyDict::new(py);
    let units = PyDict::new(py);
    for (c, column) in columns.iter().enumerate() {
        let cells = (0..n).map(|r| values[r * width + c]);
        match column.style {
            Style::Flag(meaning) => {
                units.set_item(&column.name, meaning)?;
                samples.set_item(&column.name, bool_array(py, &[n], cells.map(|v| v != 0.0).collect())?)?;
            }
            _ => {
                units.set_item(&column.name, &column.unit)?;
                samples.set_item(&column.name, array(py, &[n], cells.collect())?)?;
            }
        }
    }
    Ok((samples, units))
}
