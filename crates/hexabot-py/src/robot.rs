//! `hexabot.Robot`: the six-legged robot, its body poses and its walk (SI units).

use crate::array::array;
use crate::error::{bad_input, ik_error, raise};
use crate::formats::{columns_to_numpy, format_error};
use hexabot::export::{robot_mjcf, robot_urdf, RobotExport, ServoGains};
use hexabot::hexapod::body_pose::{solve_body_pose, BodyPose, LegPoseError};
use hexabot::hexapod::body_trajectory::{BodyCommand, Scenario};
use hexabot::hexapod::walk::run;
use hexabot::{HexapodModel, LegId};
use hexabot_formats::units::LengthUnit;
use hexabot_formats::walk_samples;
use hexabot_formats::walk_scenario_file::{self, GaitWord, SwingWord, WalkScenarioFile};
use hexabot_formats::walk_summary::{WalkRun, WalkSummary};
use nalgebra::Vector3;
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// The walk's control tick, s (1 kHz: the command's default `--rate`).
const TICK: f64 = 1e-3;

/// How a dict walk scenario is named in messages.
const DICT_SOURCE: &str = "walk scenario dict";

/// The walk scenario `scenario` names: a path (str or os.PathLike) or a dict of the
/// file's keys, read by the command's reader.
fn walk_scenario(py: Python<'_>, scenario: &Bound<'_, PyAny>) -> PyResult<WalkScenarioFile> {
    if let Ok(dict) = scenario.cast::<PyDict>() {
        let table = crate::formats::toml_table(py, dict, "")?;
        let text = toml::to_string(&table).map_err(|e| {
            raise(py, "BadInput", format!("{DICT_SOURCE}: {e}"), |d| {
                d.set_item("file", DICT_SOURCE)
            })
        })?;
        return walk_scenario_file::parse(&text, DICT_SOURCE).map_err(|e| format_error(py, &e));
    }
    let path: std::path::PathBuf = scenario.extract().map_err(|_| {
        raise(
            py,
            "BadInput",
            format!("walk scenario {scenario}: expected a path or a dict"),
            |d| d.set_item("value", scenario.to_string()),
        )
    })?;
    walk_scenario_file::read(&path).map_err(|e| format_error(py, &e))
}

/// A validated robot: six legs mounted on a body.
#[pyclass(frozen, module = "hexabot", name = "Robot")]
pub struct Robot {
    model: HexapodModel,
    /// Where it came from (a path, or the embedded default's name), for summaries.
    source: String,
}

fn gait_word(py: Python<'_>, word: &str) -> PyResult<GaitWord> {
    GaitWord::ALL.into_iter().find(|w| w.as_str() == word).ok_or_else(|| {
        let names: Vec<&str> = GaitWord::ALL.iter().map(|w| w.as_str()).collect();
        raise(
            py,
            "BadInput",
            format!("gait '{word}' is not one of {}", names.join(", ")),
            |d| d.set_item("value", word),
        )
    })
}

fn swing_word(py: Python<'_>, word: &str) -> PyResult<SwingWord> {
    SwingWord::ALL.into_iter().find(|w| w.as_str() == word).ok_or_else(|| {
        let names: Vec<&str> = SwingWord::ALL.iter().map(|w| w.as_str()).collect();
        raise(
            py,
            "BadInput",
            format!("swing '{word}' is not one of {}", names.join(", ")),
            |d| d.set_item("value", word),
        )
    })
}

#[pymethods]
impl Robot {
    /// The embedded default robot (models/hexabot.toml): six seed legs.
    #[staticmethod]
    fn default() -> Self {
        Robot {
            model: HexapodModel::default_robot(),
            source: hexabot_formats::robot_file::DEFAULT_ROBOT_SOURCE.to_string(),
        }
    }

    /// A robot from a robot file (TOML, `docs/formats/robot-file.md`; leg files relative
    /// to it): the command's reader, its units converted to SI. Raises `BadInput` (with
    /// `file`, `field`, `value`) or `FileNotFoundError`/`OSError`.
    #[staticmethod]
    fn from_toml(py: Python<'_>, path: std::path::PathBuf) -> PyResult<Self> {
        let loaded =
            hexabot_formats::robot_file::load(Some(&path)).map_err(|e| crate::formats::format_error(py, &e))?;
        Ok(Robot {
            model: loaded.model,
            source: loaded.source,
        })
    }

    /// The robot's name.
    #[getter]
    fn name(&self) -> &str {
        self.model.name()
    }

    /// The legs' short names in the library's order (the rows of every (6, …) result).
    #[getter]
    fn legs(&self) -> Vec<&'static str> {
        LegId::ALL.iter().map(|id| id.short()).collect()
    }

    fn __repr__(&self) -> String {
        format!("Robot(name={:?})", self.model.name())
    }

    /// The 18 joint angles (rad), shape (6, 3), that hold the feet where they stand while
    /// the body moves by `translate` (m) and turns by `rpy` (roll, pitch, yaw; rad).
    /// Raises `Unreachable` listing each failing leg's reason in `legs`.
    #[pyo3(signature = (translate=[0.0, 0.0, 0.0], rpy=[0.0, 0.0, 0.0]))]
    fn pose<'py>(&self, py: Python<'py>, translate: [f64; 3], rpy: [f64; 3]) -> PyResult<Bound<'py, PyAny>> {
        if let Some(v) = translate.iter().chain(&rpy).find(|v| !v.is_finite()) {
            return Err(bad_input(py, format!("body pose: {v} is not a finite number")));
        }
        let pose = BodyPose {
            translation: Vector3::from(translate),
            roll: rpy[0],
            pitch: rpy[1],
            yaw: rpy[2],
        };
        match solve_body_pose(&self.model, &pose) {
            Ok(state) => {
                let q: Vec<f64> = state.q.0.iter().flat_map(|q| q.iter().copied()).collect();
                array(py, &[6, 3], q)
            }
            Err(e) => {
                if let Some(LegPoseError::Ik(ik)) = e.legs.0.iter().flatten().next() {
                    if !matches!(
                        ik,
                        hexabot::ik::IkError::Unreachable { .. } | hexabot::ik::IkError::OutsideLimits { .. }
                    ) {
                        return Err(ik_error(py, ik, None));
                    }
                }
                Err(raise(py, "Unreachable", e.to_string(), |d| {
                    let legs = PyDict::new(py);
                    for (id, err) in e.legs.iter() {
                        if let Some(err) = err {
                            legs.set_item(id.short(), err.to_string())?;
                        }
                    }
                    d.set_item("legs", legs)
                }))
            }
        }
    }

    /// The robot as URDF text (body as the root link, six legs at their mounts), the same
    /// as `hexabot export --robot --format urdf` with the same gains.
    #[pyo3(signature = (kp=8.0, kv=0.15, torque_limit=1.5, friction=1.0, link_contacts=false))]
    fn to_urdf(
        &self,
        py: Python<'_>,
        kp: f64,
        kv: f64,
        torque_limit: f64,
        friction: f64,
        link_contacts: bool,
    ) -> PyResult<String> {
        let options = export_options(kp, kv, torque_limit, friction, link_contacts);
        robot_urdf(&self.model, &options).map_err(|e| crate::leg::export_error(py, &e))
    }

    /// The robot as MuJoCo MJCF text (floating base, 18 position servos, floor, feet–floor
    /// contacts, a `standing` keyframe), the same as `hexabot export --robot --format mjcf`
    /// with the same gains; what `hexabot.physics.walk` runs.
    #[pyo3(signature = (kp=8.0, kv=0.15, torque_limit=1.5, friction=1.0, link_contacts=false))]
    fn to_mjcf(
        &self,
        py: Python<'_>,
        kp: f64,
        kv: f64,
        torque_limit: f64,
        friction: f64,
        link_contacts: bool,
    ) -> PyResult<String> {
        let options = export_options(kp, kv, torque_limit, friction, link_contacts);
        robot_mjcf(&self.model, &options).map_err(|e| crate::leg::export_error(py, &e))
    }

    /// Walk at `speed` (m/s) forward, `lateral` (m/s) and `yaw_rate` (rad/s) for
    /// `duration` s with `gait` and `swing` paths (default tripod, ellipse), or as a walk
    /// scenario file says (`scenario`: a path, or a dict of the file's keys; `gait` and
    /// `swing` override the file's, as the command's flags do), at 1 kHz; every `keep`-th
    /// tick is sampled. Returns a dict: `samples` (numpy arrays keyed by the walk's
    /// samples.csv column names, lengths in m), `units`, and `summary`.
    #[pyo3(signature = (gait=None, swing=None, speed=None, lateral=None, yaw_rate=None, duration=None, keep=10, *, scenario=None))]
    #[allow(clippy::too_many_arguments)] // the Python signature: keywords with defaults
    fn walk<'py>(
        &self,
        py: Python<'py>,
        gait: Option<&str>,
        swing: Option<&str>,
        speed: Option<f64>,
        lateral: Option<f64>,
        yaw_rate: Option<f64>,
        duration: Option<f64>,
        keep: usize,
        scenario: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let gait = gait.map(|g| gait_word(py, g)).transpose()?;
        let swing = swing.map(|s| swing_word(py, s)).transpose()?;
        let (scenario, params, word, source) = match scenario {
            Some(file) => {
                let given = [
                    ("speed", speed),
                    ("lateral", lateral),
                    ("yaw_rate", yaw_rate),
                    ("duration", duration),
                ];
                if let Some((name, _)) = given.into_iter().find(|(_, v)| v.is_some()) {
                    return Err(raise(
                        py,
                        "BadInput",
                        format!("walk: {name} is the scenario's (its segments), not an argument beside it"),
                        |d| d.set_item("input", name),
                    ));
                }
                let mut f = walk_scenario(py, file)?;
                // `gait` and `swing` over the file's, as the command's --gait and --swing
                f.gait = gait.or(f.gait);
                f.swing = swing.or(f.swing);
                let (scenario, params, word) = f.plan(TICK).map_err(|e| format_error(py, &e))?;
                (scenario, params, word, f.source)
            }
            None => {
                let command = BodyCommand {
                    forward: speed.unwrap_or(0.05),
                    lateral: lateral.unwrap_or(0.0),
                    yaw_rate: yaw_rate.unwrap_or(0.0),
                };
                let duration = duration.unwrap_or(4.0);
                let scenario = Scenario::constant(command, duration).map_err(|e| {
                    raise(py, "BadInput", format!("walk: {e}"), |d| {
                        d.set_item("duration", duration)
                    })
                })?;
                let word = gait.unwrap_or(GaitWord::Tripod);
                let swing = swing.unwrap_or(SwingWord::Ellipse);
                let params = walk_scenario_file::walk_params(&scenario, word, swing, None, None, TICK);
                (scenario, params, word, "Robot.walk".to_string())
            }
        };
        let kind = word.kind();
        let keep = keep.max(1);
        let model = &self.model;
        let result = py.detach(|| {
            let mut ticks = Vec::new();
            let report = run(model, params, &scenario, 100, |tick| ticks.push(*tick));
            report.map(|r| (r, ticks))
        });
        let (report, ticks) = result.map_err(|e| raise(py, "BadInput", format!("walk parameters: {e}"), |_| Ok(())))?;
        if report.infeasible_samples > 0 {
            let first: Vec<String> = report
                .violations
                .iter()
                .take(10)
                .map(|v| format!("t = {} s, {}: {}", v.t, v.leg.short(), v.kind.as_str()))
                .collect();
            return Err(raise(
                py,
                "Infeasible",
                format!(
                    "infeasible walk: {} of {} samples violate reach, joint limits, joint rates or the singularity margins ({} violations). First: {}",
                    report.infeasible_samples,
                    report.ticks,
                    report.violation_count,
                    first.join("; ")
                ),
                |d| {
                    d.set_item("infeasible_samples", report.infeasible_samples)?;
                    d.set_item("violation_count", report.violation_count)
                },
            ));
        }
        // the walk's samples.csv columns (hexabot_formats::walk_samples), lengths in m
        let columns = walk_samples::columns(LengthUnit::M);
        let mut values = Vec::with_capacity(columns.len() * ticks.len().div_ceil(keep));
        for tick in ticks.iter().step_by(keep) {
            walk_samples::values(&mut values, tick, LengthUnit::M);
        }
        let (samples, units) = columns_to_numpy(py, &columns, &values)?;
        // the walk's summary.json (hexabot_formats::walk_summary), lengths in m
        let control_rate_hz = 1.0 / params.tick;
        let summary = WalkSummary::new(&WalkRun {
            robot_name: self.model.name(),
            robot_source: &self.source,
            length_unit: LengthUnit::M,
            scenario: &scenario,
            params: &params,
            gait_name: kind.as_str(),
            scenario_source: &source,
            report: &report,
            samples: values.len() / columns.len(),
            control_rate_hz,
            output_rate_hz: control_rate_hz / keep as f64,
            files: &[],
        });
        let summary = serde_json::to_value(&summary)
            .map_err(|e| raise(py, "HexabotError", format!("summary: {e}"), |_| Ok(())))?;
        let summary = crate::formats::to_python(py, &summary)?;
        let out = PyDict::new(py);
        out.set_item("samples", samples)?;
        out.set_item("units", units)?;
        out.set_item("summary", summary)?;
        Ok(out.into_any())
    }
}

/// The robot exports' options from the Python keywords (checked by the export itself).
fn export_options(kp: f64, kv: f64, torque_limit: f64, friction: f64, link_contacts: bool) -> RobotExport {
    RobotExport {
        servo: ServoGains { kp, kv, torque_limit },
        friction,
        link_contacts,
    }
}
