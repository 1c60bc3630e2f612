//! `hexabot.simulate_seed`: the report's leg experiment (`Scenario::seed`, the embedded
//! `seed-a70` and `seed-a150` with Euler) on numpy arrays, SI units.

use crate::array::{array, bool_array};
use crate::error::raise;
use hexabot::control::experiment::{simulate, Sample, Scenario, Summary};
use hexabot::control::resolved_rate::Solve;
use hexabot::integrate::Integrator;
use hexabot::LegModel;
use pyo3::prelude::*;
use pyo3::types::PyDict;

fn moment<'py>(py: Python<'py>, m: &hexabot::control::experiment::Moment) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("t", m.t)?;
    d.set_item("q", m.q.as_slice().to_vec())?;
    d.set_item("foot", m.foot.as_slice().to_vec())?;
    d.set_item("commanded", m.commanded.as_slice().to_vec())?;
    d.set_item("det_j", m.det)?;
    Ok(d)
}

fn summary<'py>(py: Python<'py>, s: &Summary) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("steps", s.steps)?;
    d.set_item("recorded", s.recorded)?;
    let episodes = pyo3::types::PyList::empty(py);
    for e in &s.episodes {
        let x = PyDict::new(py);
        x.set_item("start", moment(py, &e.start)?)?;
        x.set_item("end", moment(py, &e.end)?)?;
        x.set_item("open", e.open)?;
        x.set_item("min_abs_det_j", (e.min_abs_det.value, e.min_abs_det.t))?;
        x.set_item("loci", e.loci.iter().map(|l| l.as_str()).collect::<Vec<_>>())?;
        x.set_item("closest_locus", e.closest_locus.as_str())?;
        x.set_item("joint_rate_at_start", e.joint_rate_at_start)?;
        x.set_item("max_joint_rate", (e.max_joint_rate.value, e.max_joint_rate.t))?;
        x.set_item("det_sign_changes", e.det_sign_changes)?;
        x.set_item("steps", e.steps)?;
        episodes.append(x)?;
    }
    d.set_item("episodes", episodes)?;
    Ok(d)
}

/// The report's experiment on the default leg: v_x = amplitude·sin(πt/2) (m/s), v_y =
/// v_z = 0 for 4 s at 1 ms, open-loop resolved rate from (30°, 20°, −110°).
#[pyfunction]
#[pyo3(signature = (amplitude=0.07, integrator="euler"))]
pub fn simulate_seed<'py>(py: Python<'py>, amplitude: f64, integrator: &str) -> PyResult<Bound<'py, PyAny>> {
    let integrator = match integrator {
        "euler" => Integrator::Euler,
        "rk4" => Integrator::Rk4,
        other => {
            return Err(raise(
                py,
                "BadInput",
                format!("integrator '{other}' is not one of euler, rk4"),
                |d| d.set_item("value", other),
            ))
        }
    };
    let scenario = Scenario::seed(amplitude, integrator);
    let model = LegModel::seed_default();
    let Some(g) = model.geometry() else {
        return Err(raise(py, "NoClosedForm", "the default leg has no closed form", |_| {
            Ok(())
        }));
    };
    let run = py.detach(|| simulate(g, &scenario)).map_err(|e| {
        raise(py, "BadInput", format!("seed scenario: {e}"), |d| {
            d.set_item("amplitude", amplitude)
        })
    })?;
    let s: &[Sample] = &run.samples;
    let n = s.len();
    let samples = PyDict::new(py);
    let units = PyDict::new(py);
    let column = |name: &str, unit: &str, f: &dyn Fn(&Sample) -> f64| -> PyResult<()> {
        units.set_item(name, unit)?;
        samples.set_item(name, array(py, &[n], s.iter().map(f).collect())?)
    };
    let flag = |name: &str, f: &dyn Fn(&Sample) -> bool| -> PyResult<()> {
        units.set_item(name, "1 true, 0 false")?;
        samples.set_item(name, bool_array(py, &[n], s.iter().map(f).collect())?)
    };
    column("t", "s", &|x| x.t)?;
    for j in 0..3 {
        column(&format!("q{}", j + 1), "rad", &|x| x.q[j])?;
    }
    for j in 0..3 {
        column(&format!("qd{}", j + 1), "rad/s", &|x| x.qd[j])?;
    }
    for (j, a) in ["x", "y", "z"].iter().enumerate() {
        column(&format!("foot_{a}"), "m", &|x| x.foot[j])?;
    }
    for (j, a) in ["x", "y", "z"].iter().enumerate() {
        column(&format!("foot_v{a}"), "m/s", &|x| x.foot_velocity[j])?;
    }
    for (j, a) in ["x", "y", "z"].iter().enumerate() {
        column(&format!("cmd_{a}"), "m", &|x| x.target.position[j])?;
    }
    for (j, a) in ["x", "y", "z"].iter().enumerate() {
        column(&format!("cmd_v{a}"), "m/s", &|x| x.target.velocity[j])?;
    }
    column("det_j", "m^3", &|x| x.det)?;
    column("sigma_min", "m/rad", &|x| x.sigma_min)?;
    column("manipulability", "m^3", &|x| x.manipulability)?;
    let threshold = scenario.control.threshold.det;
    column("det_threshold", "m^3", &|_| threshold)?;
    flag("near_singular", &|x| x.near)?;
    flag("pseudo_inverse", &|x| x.solve == Solve::PseudoInverse)?;
    flag("policy_active", &|x| x.policy_active)?;
    column("scale", "1", &|x| x.scale)?;
    column("damping", "m/rad", &|x| x.damping)?;
    flag("stopped", &|x| x.stopped)?;
    flag("rate_limited", &|x| x.rate_limited)?;
    let out = PyDict::new(py);
    out.set_item("samples", samples)?;
    out.set_item("units", units)?;
    out.set_item("summary", summary(py, &run.summary)?)?;
    Ok(out.into_any())
}
