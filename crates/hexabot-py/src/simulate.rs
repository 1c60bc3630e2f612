//! `hexabot.simulate`: the leg experiment of `hexabot simulate` from an embedded
//! scenario's name, a scenario file or a dict of the file's keys, through the same reader
//! and run (`hexabot_formats`), returning the samples.csv columns as numpy arrays and
//! summary.json as a dict.

use crate::formats::{columns_to_numpy, format_error, run_error, to_python, toml_table};
use hexabot_formats::scenario_file::{self, LoadedScenario, EMBEDDED};
use hexabot_formats::{experiment, leg_samples, leg_summary::SimSummary};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::path::PathBuf;

/// How a dict scenario is named in messages.
const DICT_SOURCE: &str = "scenario dict";

/// The scenario `scenario` names: an embedded name, a path (str or os.PathLike), or a
/// dict of the file's keys (its leg path relative to `base`, else the current directory).
fn load(py: Python<'_>, scenario: &Bound<'_, PyAny>, base: Option<PathBuf>) -> PyResult<LoadedScenario> {
    if let Ok(dict) = scenario.cast::<PyDict>() {
        let table = toml_table(py, dict, "")?;
        let text = toml::to_string(&table).map_err(|e| {
            crate::error::raise(py, "BadInput", format!("{DICT_SOURCE}: {e}"), |d| {
                d.set_item("file", DICT_SOURCE)
            })
        })?;
        return scenario_file::parse(&text, DICT_SOURCE, base.as_deref()).map_err(|e| format_error(py, &e));
    }
    if let Ok(name) = scenario.extract::<String>() {
        if EMBEDDED.iter().any(|(n, _)| *n == name) {
            return scenario_file::embedded(&name, "").map_err(|e| format_error(py, &e));
        }
    }
    let path: PathBuf = scenario.extract().map_err(|_| {
        crate::error::raise(
            py,
            "BadInput",
            format!(
                "scenario {scenario}: expected an embedded scenario's name ({}), a path or a dict",
                EMBEDDED.iter().map(|(n, _)| *n).collect::<Vec<_>>().join(", ")
            ),
            |d| d.set_item("value", scenario.to_string()),
        )
    })?;
    scenario_file::load_file(&path).map_err(|e| format_error(py, &e))
}

/// Run a scenario as `hexabot simulate` does; returns `samples`, `units` and `summary`.
#[pyfunction]
#[pyo3(signature = (scenario, *, base=None))]
pub fn simulate<'py>(
    py: Python<'py>,
    scenario: &Bound<'py, PyAny>,
    base: Option<PathBuf>,
) -> PyResult<Bound<'py, PyDict>> {
    let sc = load(py, scenario, base)?;
    let lu = sc.length_unit;
    let k = 1.0 / lu.metres();
    let threshold = sc.scenario.control.threshold.det * k.powi(3);
    let columns = leg_samples::columns(lu.as_str(), sc.dynamics.is_some());
    let (run, values) = py
        .detach(|| {
            let mut values = Vec::new();
            let run = experiment::run(
                &sc,
                |s, d| leg_samples::values(&mut values, s, d, k, threshold),
                |_, _| {},
            );
            run.map(|r| (r, values))
        })
        .map_err(|e| run_error(py, &e))?;
    let summary = serde_json::to_value(SimSummary::new(&sc, &run))
        .map_err(|e| crate::error::raise(py, "HexabotError", format!("summary: {e}"), |_| Ok(())))?;
    let (samples, units) = columns_to_numpy(py, &columns, &values)?;
    let out = PyDict::new(py);
    out.set_item("samples", samples)?;
    out.set_item("units", units)?;
    out.set_item("summary", to_python(py, &summary)?)?;
    out.set_item("name", &sc.name)?;
    Ok(out)
}
