//! `hexabot.Leg`: one leg's model and every per-configuration call on it, for one
//! configuration (shape (n,)) or a batch (shape (N, n)), in SI units.

use crate::array::{array, array_from_slice, bool_array, one_row, out_shape, rows, values_mut, zeros, Rows};
use crate::error::{bad_input, ik_error, model_error, raise};
use crate::threads;
use hexabot::dynamics::{aba, forward_dynamics, inverse_dynamics, rnea, terms, AnyMultibody, Terms};
use hexabot::export::{leg_mjcf, leg_urdf, ExportError, ServoGains};
use hexabot::ik::{analytic, Analytic, Branch, GradientDescent, IkError, IkSolver, LevenbergMarquardt, Newton};
use hexabot::kinematics::batch::{foot_and_jacobians_rows, FootJacobianRows, RowCountMismatch, CHUNK};
use hexabot::kinematics::{fk, jacobian, singularity};
use hexabot::{DhFrame, Inertial, JointFriction, JointKind, JointLimits, LegGeometry, LegModel, LegSpec, ModelError};
use nalgebra::{IsometryMatrix3, Matrix3, Vector3};
use numpy::{PyArrayDyn, PyArrayMethods, PyUntypedArrayMethods};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};

/// A validated leg: a modified-DH table with joint kinds, limits and inertias (SI).
#[pyclass(frozen, module = "hexabot", name = "Leg")]
pub struct Leg {
    pub(crate) model: LegModel,
    /// The multibody, built once (its closed form is fitted at construction), for every
    /// `None` for other chains or without inertia, which take the library's generic path.
    multibody: Option<AnyMultibody>,
}

impl Leg {
    fn new(model: LegModel) -> Self {
        let multibody = AnyMultibody::new(&model).ok();
        Leg { model, multibody }
    }
}

/// Rows of a batch below which a per-row call stays on one thread: starting one costs
/// tens of µs, the calls a few hundred ns or less each.
const MIN_ROWS_PER_THREAD: usize = 4096;

/// Rows of a batch below which the kinematics batch path stays on one thread (a row
/// costs a few ns there).
const MIN_BATCH_ROWS_PER_THREAD: usize = 32 * 1024;

/// Run `f` on every row of `rows` (each `width` values in, `out_width` values out),
/// the GIL released for a batch; an error names its row.
fn map_rows<E: Send>(
    py: Python<'_>,
    rows: &Rows<'_>,
    width: usize,
    out_width: usize,
    f: impl Fn(&[f64], &mut [f64]) -> Result<(), E> + Send + Sync,
) -> Result<Vec<f64>, (Option<usize>, E)> {
    let view = rows.view();
    map_index(py, view.len(width), rows.batch, out_width, |i, o| {
        f(view.row(i, width), o)
    })
}

/// Run `f(i, out_i)` for rows `i` in `0..count` (`out_width` values out each), the GIL
/// released and large batches split over the cores (`threads.rs`: the same bits); the
/// error of the first failing row, named when `batch` is a batch.
fn map_index<E: Send>(
    py: Python<'_>,
    count: usize,
    batch: Option<usize>,
    out_width: usize,
    f: impl Fn(usize, &mut [f64]) -> Result<(), E> + Send + Sync,
) -> Result<Vec<f64>, (Option<usize>, E)> {
    let run = || {
        let mut out = vec![0.0; count * out_width];
        let ranges = threads::ranges(count, MIN_ROWS_PER_THREAD, 1);
        let pieces: Vec<_> = ranges
            .iter()
            .cloned()
            .zip(threads::split_mut(&mut out, &ranges, out_width))
            .collect();
        threads::run(pieces, |(range, out)| {
            let first = range.start;
            for i in range {
                let k = i - first;
                f(i, &mut out[k * out_width..(k + 1) * out_width]).map_err(|e| (i, e))?;
            }
            Ok(())
        })?;
        Ok(out)
    };
    match batch {
        None => run().map_err(|(_, e)| (None, e)),
        Some(_) => py.detach(run).map_err(|(i, e)| (Some(i), e)),
    }
}

/// A 4×4 homogeneous transform, row-major, into `out`.
fn write_transform(t: &IsometryMatrix3<f64>, out: &mut [f64]) {
    let h = t.to_homogeneous();
    for r in 0..4 {
        for c in 0..4 {
            out[4 * r + c] = h[(r, c)];
        }
    }
}

fn joint_kind(py: Python<'_>, word: &str) -> PyResult<JointKind> {
    match word {
        "revolute" => Ok(JointKind::Revolute),
        "prismatic" => Ok(JointKind::Prismatic),
        "fixed" => Ok(JointKind::Fixed),
        other => Err(raise(
            py,
            "BadInput",
            format!("joint kind '{other}' is not one of revolute, prismatic, fixed"),
            |d| d.set_item("value", other),
        )),
    }
}

/// One DH row from a dict: name, joint, d, alpha, r, theta (m, rad), optional limits
/// (lower, upper), mass (kg), com (m), inertia (3×3 about the com, kg·m²), armature,
/// friction_viscous, friction_coulomb.
fn frame_from_dict(py: Python<'_>, i: usize, row: &Bound<'_, PyDict>) -> PyResult<DhFrame> {
    const KEYS: [&str; 13] = [
        "name",
        "joint",
        "d",
        "alpha",
        "r",
        "theta",
        "limits",
        "mass",
        "com",
        "inertia",
        "armature",
        "friction_viscous",
        "friction_coulomb",
    ];
    for key in row.keys() {
        let key: String = key.extract()?;
        if !KEYS.contains(&key.as_str()) {
            return Err(raise(
                py,
                "BadInput",
                format!("row {i}: unknown key '{key}' (expected {})", KEYS.join(", ")),
                |d| {
                    d.set_item("row", i)?;
                    d.set_item("key", &key)
                },
            ));
        }
    }
    let number = |key: &str| -> PyResult<f64> {
        match row.get_item(key)? {
            Some(v) => v.extract::<f64>().map_err(|_| {
                raise(py, "BadInput", format!("row {i}: {key} must be a number (SI)"), |d| {
                    d.set_item("row", i)?;
                    d.set_item("key", key)
                })
            }),
            None => Ok(0.0),
        }
    };
    let name = match row.get_item("name")? {
        Some(v) => v.extract::<String>()?,
        None => format!("frame{}", i + 1),
    };
    let joint = match row.get_item("joint")? {
        Some(v) => joint_kind(py, &v.extract::<String>()?)?,
        None => JointKind::Revolute,
    };
    let limits = match row.get_item("limits")? {
        Some(v) if !v.is_none() => {
            let [lower, upper]: [f64; 2] = v
                .extract()
                .map_err(|_| bad_input(py, format!("row {i}: limits must be (lower, upper), rad or m")))?;
            Some(JointLimits { lower, upper })
        }
        _ => None,
    };
    let inertial = match row.get_item("mass")? {
        Some(m) => {
            let mass: f64 = m.extract()?;
            let com: [f64; 3] = match row.get_item("com")? {
                Some(c) => c.extract()?,
                None => [0.0; 3],
            };
            let inertia: [[f64; 3]; 3] = match row.get_item("inertia")? {
                Some(c) => c.extract()?,
                None => [[0.0; 3]; 3],
            };
            let inertia = Matrix3::from_fn(|r, c| inertia[r][c]);
            let inertial = Inertial::new(mass, Vector3::from(com), inertia).map_err(|e| {
                raise(py, "BadInput", format!("row {i} ('{name}'): {e}"), |d| {
                    d.set_item("row", i)
                })
            })?;
            Some(inertial)
        }
        None => None,
    };
    Ok(DhFrame {
        name,
        joint,
        d: number("d")?,
        alpha: number("alpha")?,
        r: number("r")?,
        theta: number("theta")?,
        limits,
        inertial,
        friction: JointFriction {
            viscous: number("friction_viscous")?,
            coulomb: number("friction_coulomb")?,
        },
        armature: number("armature")?,
    })
}

impl Leg {
    fn dof(&self) -> usize {
        self.model.dof()
    }

    /// The dynamic terms at (q, q̇) on the multibody built once (the library's own call
    /// builds one, or names why it cannot).
    fn terms(&self, q: &[f64], qd: &[f64]) -> Result<Terms, ModelError> {
        match &self.multibody {
            Some(mb) => mb.terms(&self.model, q, qd),
            None => terms(&self.model, q, qd),
        }
    }

    /// The joint values of a three-joint leg's one configuration given as a float64 array,
    /// read in place ([`one_row`]); `None` for other legs and every other input.
    fn one_configuration(&self, py: Python<'_>, q: &Bound<'_, PyAny>) -> Option<[f64; 3]> {
        if self.dof() == 3 {
            one_row::<3>(py, q)
        } else {
            None
        }
    }

    fn q_rows<'py>(&self, py: Python<'py>, q: &Bound<'py, PyAny>) -> PyResult<Rows<'py>> {
        rows(py, q, self.dof(), "q")
    }

    /// Three joint-sized inputs of one shape (q, and qd, qdd or tau).
    fn three_rows<'py>(
        &self,
        py: Python<'py>,
        inputs: [(&Bound<'py, PyAny>, &'static str); 3],
    ) -> PyResult<(Rows<'py>, Rows<'py>, Rows<'py>)> {
        let n = self.dof();
        let [a, b, c] = inputs.map(|(obj, what)| rows(py, obj, n, what));
        let (a, b, c) = (a?, b?, c?);
        if a.batch != b.batch || a.batch != c.batch {
            let count = |r: &Rows| r.batch.map_or(-1, |n| n as i64);
            return Err(raise(
                py,
                "BadInput",
                format!(
                    "{}, {} and {} must have the same shape: (n,) each, or (N, n) with the same N",
                    inputs[0].1, inputs[1].1, inputs[2].1
                ),
                |d| d.set_item("rows", (count(&a), count(&b), count(&c))),
            ));
        }
        Ok((a, b, c))
    }

    /// Foot (N, 3), J (N, 3, 3) and det J (N,) of the rows of `rows` on a leg with the
    /// report's structure `g`, through the library's row-wise batch path, written straight
    /// into the numpy arrays asked for (`want`: foot, J, det J): every row's joints checked
    /// first (the first failing row named), the GIL released for a batch, a large batch
    /// split over the cores at chunk boundaries (`threads.rs`: the same bits).
    fn kinematics_batch<'py>(
        &self,
        py: Python<'py>,
        g: &LegGeometry,
        rows: &Rows<'_>,
        want: [bool; 3],
    ) -> PyResult<[Option<Bound<'py, PyArrayDyn<f64>>>; 3]> {
        let [foot, jacobian, det] = [(want[0], &[3][..]), (want[1], &[3, 3][..]), (want[2], &[][..])]
            .map(|(on, per_row)| on.then(|| zeros(py, &out_shape(rows, per_row))));
        // SAFETY (each `values_mut`): arrays made just above, seen by nothing else until
        // this returns
        let slices = [&foot, &jacobian, &det].map(|a| a.as_ref().map(|a| unsafe { values_mut(a) }));
        self.kinematics_batch_into(py, g, rows, slices)?;
        Ok([foot, jacobian, det])
    }

    /// [`Self::kinematics_batch`] into the caller's slices (row-major: 3, 9 and 1 values a
    /// row), each `None` or as long as that.
    fn kinematics_batch_into(
        &self,
        py: Python<'_>,
        g: &LegGeometry,
        rows: &Rows<'_>,
        [foot, jacobian, det]: [Option<&mut [f64]>; 3],
    ) -> PyResult<()> {
        let q: &[[f64; 3]] = rows.data().as_chunks::<3>().0;
        let count = q.len();
        let ranges = threads::ranges(count, MIN_BATCH_ROWS_PER_THREAD, CHUNK);
        let mut foot_parts = foot.map(|s| threads::split_mut(s.as_chunks_mut::<3>().0, &ranges, 1));
        let mut jacobian_parts =
            jacobian.map(|s| threads::split_mut(s.as_chunks_mut::<3>().0.as_chunks_mut::<3>().0, &ranges, 1));
        let mut det_parts = det.map(|s| threads::split_mut(s, &ranges, 1));
        let pieces: Vec<_> = ranges
            .iter()
            .enumerate()
            .map(|(k, r)| {
                let out = FootJacobianRows {
                    foot: foot_parts.as_mut().map(|p| std::mem::take(&mut p[k])),
                    jacobian: jacobian_parts.as_mut().map(|p| std::mem::take(&mut p[k])),
                    det: det_parts.as_mut().map(|p| std::mem::take(&mut p[k])),
                };
                (r.start, &q[r.clone()], out)
            })
            .collect();
        enum Failure {
            Joints(usize, ModelError),
            Outputs(RowCountMismatch),
        }
        let model = &self.model;
        let run = || {
            threads::run(pieces, |(first, q, out)| {
                for (i, r) in q.iter().enumerate() {
                    model
                        .check_joints(r, false)
                        .map_err(|e| Failure::Joints(first + i, e))?;
                }
                foot_and_jacobians_rows(g, q, out).map_err(Failure::Outputs)
            })
        };
        let result = match rows.batch {
            None => run(),
            Some(_) => py.detach(run),
        };
        match result {
            Ok(()) => Ok(()),
            Err(Failure::Joints(i, e)) => Err(model_error(py, &e, rows.batch.map(|_| i))),
            Err(Failure::Outputs(e)) => Err(pyo3::exceptions::PyRuntimeError::new_err(format!("internal: {e}"))),
        }
    }

    /// `foot_jacobian(q, out=(foot, jacobian, det))`: the batch written into the caller's
    /// arrays and returned as that tuple. Each is checked first: a float64 array of its
    /// shape, writeable and C-contiguous, sharing memory neither with `q` nor with another
    /// (the numpy crate's borrow check refuses an overlap).
    fn foot_jacobian_into<'py>(
        &self,
        py: Python<'py>,
        g: &LegGeometry,
        rows: &Rows<'py>,
        out: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let Some(n) = rows.batch else {
            return Err(bad_input(py, "out= needs a batch: q of shape (N, 3)"));
        };
        let Ok((foot, jacobian, det)) = out.extract::<(Bound<'py, PyAny>, Bound<'py, PyAny>, Bound<'py, PyAny>)>()
        else {
            return Err(bad_input(
                py,
                "out must be a tuple of three arrays (foot, jacobian, det)",
            ));
        };
        let wanted: [(&str, Vec<usize>); 3] = [("foot", vec![n, 3]), ("jacobian", vec![n, 3, 3]), ("det", vec![n])];
        let mut arrays = Vec::with_capacity(3);
        for (obj, (name, shape)) in [&foot, &jacobian, &det].into_iter().zip(&wanted) {
            let refuse = |what: String| {
                bad_input(
                    py,
                    format!(
                        "out {name}: {what}; it must be a float64 array of shape {shape:?}, writeable and C-contiguous"
                    ),
                )
            };
            let a = obj.cast::<PyArrayDyn<f64>>().map_err(|_| {
                refuse(format!(
                    "a {} is not a float64 array",
                    obj.get_type().name().map_or_else(|_| "value".into(), |n| n.to_string())
                ))
            })?;
            if a.shape() != shape.as_slice() {
                return Err(refuse(format!("its shape is {:?}", a.shape())));
            }
            if !a.is_c_contiguous() {
                // (a Fortran-ordered array is contiguous too, but not row-major)
                return Err(refuse("it is not C-contiguous".into()));
            }
            arrays.push(a.clone());
        }
        let borrow = |k: usize| {
            arrays[k].try_readwrite().map_err(|e| {
                let name = wanted[k].0;
                bad_input(py, format!("out {name} cannot be written ({e}): it must be writeable and share no memory with q or the other outputs"))
            })
        };
        let (mut f, mut j, mut d) = (borrow(0)?, borrow(1)?, borrow(2)?);
        // each C-contiguous (checked above), so each is its slice
        let slices = [&mut f, &mut j, &mut d].map(|w| w.as_slice_mut().ok());
        if slices.iter().any(Option::is_none) {
            return Err(pyo3::exceptions::PyRuntimeError::new_err(
                "internal: a checked out array has no slice",
            ));
        }
        self.kinematics_batch_into(py, g, rows, slices)?;
        Ok((foot, jacobian, det).into_pyobject(py)?.into_any())
    }
}

/// The singularity classification of one configuration as the `singularity` object of
/// `--json` (SI: the coxa-axis distance in m).
fn singularity_dict<'py>(py: Python<'py>, c: &singularity::Classification) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("singular", c.singular)?;
    d.set_item("rank", c.rank)?;
    d.set_item("sigma_min", c.sigma_min)?;
    d.set_item("det", c.det)?;
    let loci: Vec<&str> = c.approached().map(|l| l.locus.as_str()).collect();
    d.set_item("loci", loci)?;
    let distances = PyList::empty(py);
    for l in &c.loci {
        let e = PyDict::new(py);
        e.set_item("locus", l.locus.as_str())?;
        e.set_item("distance", l.distance)?;
        e.set_item("distance_unit", l.locus.distance_unit())?;
        e.set_item("on", l.on)?;
        e.set_item("near", l.near)?;
        distances.append(e)?;
    }
    d.set_item("distances", distances)?;
    Ok(d)
}

pub(crate) fn export_error(py: Python<'_>, e: &ExportError) -> PyErr {
    match e {
        ExportError::Dynamics(m) => raise(py, "BadInput", e.to_string(), |d| {
            if let ModelError::NoInertia { joint, .. } = m {
                d.set_item("joint", joint)?;
            }
            Ok(())
        }),
        ExportError::BadGain { name, value, .. } => raise(py, "BadInput", e.to_string(), |d| {
            d.set_item("gain", name)?;
            d.set_item("value", value)
        }),
        ExportError::GravityDisagrees { leg, gravity, first } => raise(py, "BadInput", e.to_string(), |d| {
            d.set_item("leg", leg)?;
            d.set_item("gravity", gravity.to_vec())?;
            d.set_item("first", first.to_vec())
        }),
    }
}

#[pymethods]
impl Leg {
    /// The report's leg (models/seed-leg.toml): r0 = 20 mm, L1 = 50, L2 = 90, L3 = 140 mm.
    #[staticmethod]
    fn default() -> Self {
        Leg::new(LegModel::seed_default())
    }

    /// A leg from a leg file (TOML, `docs/formats/leg-file.md`): the command's reader,
    /// its units converted to SI. Raises `BadInput` (with `file`, `field`, `value`) or
    /// `FileNotFoundError`/`OSError`.
    #[staticmethod]
    fn from_toml(py: Python<'_>, path: std::path::PathBuf) -> PyResult<Self> {
        let loaded = hexabot_formats::leg_file::load(Some(&path)).map_err(|e| crate::formats::format_error(py, &e))?;
        Ok(Leg::new(loaded.model))
    }

    /// A leg from DH rows: a list of dicts, or an (F, 4) array of (d, alpha, r, theta)
    /// with `kinds` (one word per row).
    #[staticmethod]
    #[pyo3(signature = (rows, kinds=None, name="leg", gravity=None))]
    fn from_dh(
        py: Python<'_>,
        rows: &Bound<'_, PyAny>,
        kinds: Option<Vec<String>>,
        name: &str,
        gravity: Option<[f64; 3]>,
    ) -> PyResult<Self> {
        let mut frames = Vec::new();
        if let Ok(list) = rows.cast::<PyList>() {
            if list.iter().all(|r| r.is_instance_of::<PyDict>()) && kinds.is_none() {
                for (i, row) in list.iter().enumerate() {
                    frames.push(frame_from_dict(py, i, row.cast::<PyDict>()?)?);
                }
            }
        }
        if frames.is_empty() {
            let table = crate::array::rows(py, rows, 4, "rows")?;
            let n = table.len(4);
            let kinds = kinds.unwrap_or_else(|| vec!["revolute".to_string(); n]);
            if kinds.len() != n {
                return Err(raise(
                    py,
                    "BadInput",
                    format!("kinds: {} words for {n} DH rows", kinds.len()),
                    |d| {
                        d.set_item("expected", n)?;
                        d.set_item("got", kinds.len())
                    },
                ));
            }
            for (i, kind) in kinds.iter().enumerate() {
                let r = table.row(i, 4);
                frames.push(DhFrame {
                    name: format!("frame{}", i + 1),
                    joint: joint_kind(py, kind)?,
                    d: r[0],
                    alpha: r[1],
                    r: r[2],
                    theta: r[3],
                    ..Default::default()
                });
            }
        }
        let mut spec = LegSpec {
            name: name.to_string(),
            frames,
            ..Default::default()
        };
        if let Some(g) = gravity {
            spec.gravity = Vector3::from(g);
        }
        LegModel::new(spec).map(Leg::new).map_err(|e| model_error(py, &e, None))
    }

    /// The leg's name.
    #[getter]
    fn name(&self) -> &str {
        self.model.name()
    }

    /// Number of joints.
    #[getter]
    fn n(&self) -> usize {
        self.dof()
    }

    /// The joints' frame names, in joint order.
    #[getter]
    fn names(&self) -> Vec<String> {
        (0..self.dof()).map(|j| self.model.joint(j).name.clone()).collect()
    }

    /// Every DH frame's name (joints and fixed rows), in table order.
    #[getter]
    fn frame_names(&self) -> Vec<String> {
        self.model.frames().iter().map(|f| f.name.clone()).collect()
    }

    /// Each joint's kind: `revolute` or `prismatic`.
    #[getter]
    fn kinds(&self) -> Vec<&'static str> {
        (0..self.dof()).map(|j| self.model.joint(j).joint.as_str()).collect()
    }

    /// Each joint's (lower, upper) limits (rad or m), or None.
    #[getter]
    fn limits(&self) -> Vec<Option<(f64, f64)>> {
        (0..self.dof())
            .map(|j| self.model.joint(j).limits.map(|l| (l.lower, l.upper)))
            .collect()
    }

    /// The standing configuration (rad or m): the seed's (30°, 20°, −110°) when inside
    /// the limits, else the middle of each range.
    #[getter]
    fn standing(&self) -> Vec<f64> {
        self.model.standing_configuration()
    }

    /// The report's lengths (r0, L1, L2, L3) in m when the leg has its structure, else None.
    #[getter]
    fn lengths(&self) -> Option<(f64, f64, f64, f64)> {
        self.model.geometry().map(|g| (g.r0, g.l1, g.l2, g.l3))
    }

    fn __repr__(&self) -> String {
        format!("Leg(name={:?}, n={})", self.model.name(), self.dof())
    }

    /// The foot's pose in frame 0: (4, 4), or (N, 4, 4).
    fn fk<'py>(&self, py: Python<'py>, q: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>> {
        let rows = self.q_rows(py, q)?;
        let out = map_rows(py, &rows, self.dof(), 16, |q, o| {
            write_transform(&fk::foot_transform(&self.model, q)?, o);
            Ok(())
        })
        .map_err(|(row, e)| model_error(py, &e, row))?;
        array(py, &out_shape(&rows, &[4, 4]), out)
    }

    /// Every DH frame's pose in frame 0: (F, 4, 4), or (N, F, 4, 4); F = len(frame_names).
    fn frames<'py>(&self, py: Python<'py>, q: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>> {
        let rows = self.q_rows(py, q)?;
        let f = self.model.frames().len();
        let out = map_rows(py, &rows, self.dof(), 16 * f, |q, o| {
            let poses = fk::frame_poses(&self.model, q)?;
            for (pose, o) in poses.as_slice().iter().zip(o.chunks_exact_mut(16)) {
                write_transform(pose, o);
            }
            Ok(())
        })
        .map_err(|(row, e)| model_error(py, &e, row))?;
        array(py, &out_shape(&rows, &[f, 4, 4]), out)
    }

    /// The foot's position in frame 0, m: (3,), or (N, 3) (a batch of a leg with the
    /// report's structure goes through the library's SIMD batch path).
    fn foot<'py>(&self, py: Python<'py>, q: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>> {
        if let Some(q) = self.one_configuration(py, q) {
            let p = fk::foot_position(&self.model, &q).map_err(|e| model_error(py, &e, None))?;
            return array_from_slice(py, &[3], p.as_slice());
        }
        let rows = self.q_rows(py, q)?;
        if let (Some(g), Some(_)) = (self.model.geometry(), rows.batch) {
            let [foot, _, _] = self.kinematics_batch(py, g, &rows, [true, false, false])?;
            return Ok(foot.map(Bound::into_any).unwrap_or_else(|| py.None().into_bound(py)));
        }
        if rows.batch.is_none() {
            let p = fk::foot_position(&self.model, rows.data()).map_err(|e| model_error(py, &e, None))?;
            return array_from_slice(py, &[3], p.as_slice());
        }
        let out = map_rows(py, &rows, self.dof(), 3, |q, o| {
            o.copy_from_slice(fk::foot_position(&self.model, q)?.as_slice());
            Ok(())
        })
        .map_err(|(row, e)| model_error(py, &e, row))?;
        array(py, &out_shape(&rows, &[3]), out)
    }

    /// The position Jacobian ∂foot/∂q in frame 0 (m/rad; m/m for prismatic joints):
    /// (3, n), or (N, 3, n).
    fn jacobian<'py>(&self, py: Python<'py>, q: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>> {
        let n = self.dof();
        if let Some(q) = self.one_configuration(py, q) {
            let j = jacobian::position_jacobian(&self.model, &q).map_err(|e| model_error(py, &e, None))?;
            let v = j.view();
            let rows = [0, 1, 2].map(|r| [v[(r, 0)], v[(r, 1)], v[(r, 2)]]);
            return array_from_slice(py, &[3, 3], rows.as_flattened());
        }
        let rows = self.q_rows(py, q)?;
        if let (Some(g), Some(_)) = (self.model.geometry(), rows.batch) {
            let [_, jac, _] = self.kinematics_batch(py, g, &rows, [false, true, false])?;
            return Ok(jac.map(Bound::into_any).unwrap_or_else(|| py.None().into_bound(py)));
        }
        let write = |j: &jacobian::PositionJacobian, o: &mut [f64]| {
            let v = j.view();
            for r in 0..3 {
                for c in 0..n {
                    o[n * r + c] = v[(r, c)];
                }
            }
        };
        if rows.batch.is_none() {
            let j = jacobian::position_jacobian(&self.model, rows.data()).map_err(|e| model_error(py, &e, None))?;
            let mut o = [0.0; 3 * hexabot::model::domain::MAX_JOINTS];
            write(&j, &mut o);
            return array_from_slice(py, &[3, n], &o[..3 * n]);
        }
        let out = map_rows(py, &rows, n, 3 * n, |q, o| {
            write(&jacobian::position_jacobian(&self.model, q)?, o);
            Ok(())
        })
        .map_err(|(row, e)| model_error(py, &e, row))?;
        array(py, &out_shape(&rows, &[3, n]), out)
    }

    /// The geometric Jacobian (linear rows over angular rows, frame 0): (6, n), or (N, 6, n).
    fn geometric_jacobian<'py>(&self, py: Python<'py>, q: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>> {
        let rows = self.q_rows(py, q)?;
        let n = self.dof();
        let out = map_rows(py, &rows, n, 6 * n, |q, o| {
            let j = jacobian::geometric_jacobian(&self.model, q)?;
            let v = j.view();
            for r in 0..6 {
                for c in 0..n {
                    o[n * r + c] = v[(r, c)];
                }
            }
            Ok(())
        })
        .map_err(|(row, e)| model_error(py, &e, row))?;
        array(py, &out_shape(&rows, &[6, n]), out)
    }

    /// det J of the 3×3 position Jacobian, m³: a float, or (N,). Needs three joints.
    fn det_j<'py>(&self, py: Python<'py>, q: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>> {
        let rows = self.q_rows(py, q)?;
        if self.dof() != 3 {
            return Err(raise(
                py,
                "BadInput",
                format!(
                    "det J needs a square position Jacobian (3 joints); this leg has {}",
                    self.dof()
                ),
                |d| d.set_item("dof", self.dof()),
            ));
        }
        if let (Some(g), Some(_)) = (self.model.geometry(), rows.batch) {
            let [_, _, det] = self.kinematics_batch(py, g, &rows, [false, false, true])?;
            return Ok(det.map(Bound::into_any).unwrap_or_else(|| py.None().into_bound(py)));
        }
        let out = map_rows(py, &rows, 3, 1, |q, o| {
            o[0] = match self.model.geometry() {
                Some(g) => {
                    self.model.check_joints(q, false)?;
                    g.det_jacobian(&Vector3::new(q[0], q[1], q[2]))
                }
                None => jacobian::position_jacobian(&self.model, q)?
                    .square()
                    .map_or(0.0, |m| m.determinant()),
            };
            Ok(())
        })
        .map_err(|(row, e)| model_error(py, &e, row))?;
        match rows.batch {
            None => Ok(out[0].into_pyobject(py)?.into_any()),
            Some(_) => array(py, &out_shape(&rows, &[]), out),
        }
    }

    /// Foot (3,), position Jacobian (3, 3) and det J together, through the library's
    /// batch path: for (N, 3) input, arrays (N, 3), (N, 3, 3), (N,). Needs the report's
    /// structure. `out`: three float64 arrays of those shapes (C-contiguous, writeable,
    /// sharing no memory with `q` or each other) to write the batch into, returned.
    #[pyo3(signature = (q, out=None))]
    fn foot_jacobian<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        out: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let rows = self.q_rows(py, q)?;
        let Some(g) = self.model.geometry() else {
            return Err(raise(
                py,
                "NoClosedForm",
                "foot_jacobian needs the report's structure (docs/conventions.md); use foot and jacobian",
                |_| Ok(()),
            ));
        };
        if let Some(out) = out {
            return self.foot_jacobian_into(py, g, &rows, out);
        }
        let [foot, jac, det] = self
            .kinematics_batch(py, g, &rows, [true, true, true])?
            .map(|a| a.map(Bound::into_any).unwrap_or_else(|| py.None().into_bound(py)));
        let det = match rows.batch {
            None => det.call_method0("item")?, // a float for one configuration
            Some(_) => det,
        };
        Ok((foot, jac, det).into_pyobject(py)?.into_any())
    }

    /// The singularity classification as in `--json` (SI): a dict, or a list of dicts.
    /// `knee_angle` (rad) and `coxa_distance` (m) say what counts as near a locus.
    #[pyo3(signature = (q, knee_angle=None, coxa_distance=None))]
    fn singularity<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        knee_angle: Option<f64>,
        coxa_distance: Option<f64>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let mut tol = singularity::Tolerance::default();
        for (value, field, what) in [
            (knee_angle, &mut tol.knee_angle, "knee_angle"),
            (coxa_distance, &mut tol.coxa_distance, "coxa_distance"),
        ] {
            if let Some(v) = value {
                if !v.is_finite() || v < 0.0 {
                    return Err(raise(
                        py,
                        "BadInput",
                        format!("{what} = {v} must be a finite number ≥ 0 (SI)"),
                        |d| {
                            d.set_item("option", what)?;
                            d.set_item("value", v)
                        },
                    ));
                }
                *field = v;
            }
        }
        let rows = self.q_rows(py, q)?;
        let n = self.dof();
        let mut all = Vec::with_capacity(rows.len(n));
        for i in 0..rows.len(n) {
            let row = rows.batch.map(|_| i);
            let c = singularity::classify(&self.model, rows.row(i, n), &tol).map_err(|e| model_error(py, &e, row))?;
            all.push(singularity_dict(py, &c)?);
        }
        match rows.batch {
            None => Ok(all.remove(0).into_any()),
            Some(_) => Ok(PyList::new(py, all)?.into_any()),
        }
    }

    /// Inverse kinematics of the foot position `target` (m, frame 0): (3,) or (N, 3).
    #[pyo3(signature = (target, method="analytic", seed=None, q1_if_free=0.0, tolerance=None, max_iterations=None))]
    #[allow(clippy::too_many_arguments)] // the Python signature: keywords with defaults
    fn ik<'py>(
        &self,
        py: Python<'py>,
        target: &Bound<'py, PyAny>,
        method: &str,
        seed: Option<&Bound<'py, PyAny>>,
        q1_if_free: f64,
        tolerance: Option<f64>,
        max_iterations: Option<usize>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let targets = rows(py, target, 3, "target")?;
        if method == "analytic" && seed.is_none() {
            return self.ik_analytic(py, &targets, q1_if_free);
        }
        let mut lm = LevenbergMarquardt::default();
        let mut newton = Newton::default();
        let mut gradient = GradientDescent::default();
        if let Some(t) = tolerance {
            lm.tolerance = t;
            newton.tolerance = t;
            gradient.threshold = 0.5 * t * t; // its stop is on the cost ½‖f − X‖², m²
        }
        if let Some(m) = max_iterations {
            lm.max_iterations = m;
            newton.max_iterations = m;
            gradient.max_iterations = m;
        }
        let solver: &(dyn IkSolver + Sync) = match method {
            "analytic" => &Analytic,
            "lm" => &lm,
            "newton" => &newton,
            "gradient" => &gradient,
            other => {
                return Err(raise(
                    py,
                    "BadInput",
                    format!("method '{other}' is not one of analytic, lm, newton, gradient"),
                    |d| d.set_item("value", other),
                ))
            }
        };
        let n = self.dof();
        let seed = match seed {
            Some(s) => rows(py, s, n, "seed")?,
            None => Rows::owned(self.model.standing_configuration(), None),
        };
        if seed.batch.is_some() && seed.batch != targets.batch {
            return Err(bad_input(
                py,
                "seed: one seed (n,) for all targets, or (N, n) with one per target",
            ));
        }
        let count = targets.len(3);
        let (targets_view, seed) = (targets.view(), seed.view());
        let solve = || -> Result<Vec<_>, (Option<usize>, IkError)> {
            (0..count)
                .map(|i| {
                    let s = if seed.batch.is_some() {
                        seed.row(i, n)
                    } else {
                        seed.row(0, n)
                    };
                    let target = Vector3::from_column_slice(targets_view.row(i, 3));
                    solver
                        .solve(&self.model, &target, s)
                        .map_err(|e| (targets.batch.map(|_| i), e))
                })
                .collect()
        };
        let solutions = match targets.batch {
            None => solve(),
            Some(_) => py.detach(solve),
        }
        .map_err(|(row, e)| ik_error(py, &e, row))?;
        let d = PyDict::new(py);
        let q: Vec<f64> = solutions.iter().flat_map(|s| s.q.iter().copied()).collect();
        d.set_item("q", array(py, &out_shape(&targets, &[n]), q)?)?;
        let residual: Vec<f64> = solutions.iter().map(|s| s.residual).collect();
        let iterations: Vec<usize> = solutions.iter().map(|s| s.iterations).collect();
        let within: Vec<bool> = solutions.iter().map(|s| s.within_limits).collect();
        let branch: Vec<Option<&str>> = solutions.iter().map(|s| s.branch.map(Branch::as_str)).collect();
        match targets.batch {
            None => {
                d.set_item("residual", residual[0])?;
                d.set_item("iterations", iterations[0])?;
                d.set_item("within_limits", within[0])?;
                d.set_item("branch", branch[0])?;
            }
            Some(_) => {
                d.set_item("residual", array(py, &[count], residual)?)?;
                d.set_item("iterations", iterations)?;
                d.set_item("within_limits", bool_array(py, &[count], within)?)?;
                d.set_item("branch", branch)?;
            }
        }
        d.set_item("method", solver.name())?;
        Ok(d.into_any())
    }

    /// Inverse dynamics (RNEA): the joint torques (N·m; N for prismatic joints) that give
    /// accelerations `qdd` at (q, qd). (n,) or (N, n) each.
    fn rnea<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        qd: &Bound<'py, PyAny>,
        qdd: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyAny>> {
        if let Some(AnyMultibody::Three(mb)) = &self.multibody {
            // the common call: one configuration of float64 arrays, read in place
            if let (Some(q), Some(qd), Some(qdd)) = (one_row::<3>(py, q), one_row::<3>(py, qd), one_row::<3>(py, qdd)) {
                let r = self.dynamics3(&q, &qd, &qdd, ("qdd", "tau"), &|q, qd, qdd| rnea(mb, q, qd, qdd));
                return array_from_slice(py, &[3], r.map_err(|e| model_error(py, &e, None))?.as_slice());
            }
        }
        let (q, qd, qdd) = self.three_rows(py, [(q, "q"), (qd, "qd"), (qdd, "qdd")])?;
        match &self.multibody {
            Some(AnyMultibody::Three(mb)) => {
                self.dynamics_rows3(py, &q, &qd, &qdd, ("qdd", "tau"), &|q, qd, qdd| rnea(mb, q, qd, qdd))
            }
            Some(mb) => self.dynamics_rows(py, &q, &qd, &qdd, &|q, qd, qdd| {
                mb.inverse_dynamics(&self.model, q, qd, qdd)
            }),
            None => self.dynamics_rows(py, &q, &qd, &qdd, &|q, qd, qdd| {
                inverse_dynamics(&self.model, q, qd, qdd)
            }),
        }
    }

    /// Forward dynamics (ABA): the joint accelerations (rad/s²) under torques `tau`
    /// (N·m) at (q, qd). (n,) or (N, n) each.
    fn aba<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        qd: &Bound<'py, PyAny>,
        tau: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyAny>> {
        if let Some(AnyMultibody::Three(mb)) = &self.multibody {
            // the common call: one configuration of float64 arrays, read in place
            if let (Some(q), Some(qd), Some(tau)) = (one_row::<3>(py, q), one_row::<3>(py, qd), one_row::<3>(py, tau)) {
                let r = self.dynamics3(&q, &qd, &tau, ("tau", "qdd"), &|q, qd, tau| aba(mb, q, qd, tau));
                return array_from_slice(py, &[3], r.map_err(|e| model_error(py, &e, None))?.as_slice());
            }
        }
        let (q, qd, tau) = self.three_rows(py, [(q, "q"), (qd, "qd"), (tau, "tau")])?;
        match &self.multibody {
            Some(AnyMultibody::Three(mb)) => {
                self.dynamics_rows3(py, &q, &qd, &tau, ("tau", "qdd"), &|q, qd, tau| aba(mb, q, qd, tau))
            }
            Some(mb) => self.dynamics_rows(py, &q, &qd, &tau, &|q, qd, tau| {
                mb.forward_dynamics(&self.model, q, qd, tau)
            }),
            None => self.dynamics_rows(py, &q, &qd, &tau, &|q, qd, tau| {
                forward_dynamics(&self.model, q, qd, tau)
            }),
        }
    }

    /// The joint-space mass matrix M(q) (kg·m²): (n, n), or (N, n, n).
    fn mass_matrix<'py>(&self, py: Python<'py>, q: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>> {
        let rows = self.q_rows(py, q)?;
        let n = self.dof();
        let zeros = vec![0.0; n];
        let out = map_rows(py, &rows, n, n * n, |q, o| {
            let t = self.terms(q, &zeros)?;
            for r in 0..n {
                for c in 0..n {
                    o[n * r + c] = t.mass_matrix[(r, c)];
                }
            }
            Ok(())
        })
        .map_err(|(row, e)| model_error(py, &e, row))?;
        array(py, &out_shape(&rows, &[n, n]), out)
    }

    /// The gravity torques g(q) (N·m) in M q̈ + C q̇ + g = τ: (n,), or (N, n).
    fn gravity<'py>(&self, py: Python<'py>, q: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>> {
        let rows = self.q_rows(py, q)?;
        let n = self.dof();
        let zeros = vec![0.0; n];
        let out = map_rows(py, &rows, n, n, |q, o| {
            o.copy_from_slice(self.terms(q, &zeros)?.gravity.as_slice());
            Ok(())
        })
        .map_err(|(row, e)| model_error(py, &e, row))?;
        array(py, &out_shape(&rows, &[n]), out)
    }

    /// The Coriolis and centrifugal torques C(q, q̇) q̇ (N·m): (n,), or (N, n).
    fn coriolis<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        qd: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let (q, qd, _) = self.three_rows(py, [(q, "q"), (qd, "qd"), (qd, "qd")])?;
        let n = self.dof();
        let (qv, qdv) = (q.view(), qd.view());
        let out = map_index(py, q.len(n), q.batch, n, |i, o| {
            o.copy_from_slice(self.terms(qv.row(i, n), qdv.row(i, n))?.coriolis.as_slice());
            Ok(())
        })
        .map_err(|(row, e)| model_error(py, &e, row))?;
        array(py, &out_shape(&q, &[n]), out)
    }

    /// Kinetic and potential energy (J; potential zero at frame 0's origin): a tuple of
    /// floats, or two (N,) arrays.
    fn energies<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        qd: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let (q, qd, _) = self.three_rows(py, [(q, "q"), (qd, "qd"), (qd, "qd")])?;
        let n = self.dof();
        let (qv, qdv) = (q.view(), qd.view());
        let out = map_index(py, q.len(n), q.batch, 2, |i, o| {
            let t = self.terms(qv.row(i, n), qdv.row(i, n))?;
            o.copy_from_slice(&[t.kinetic_energy, t.potential_energy]);
            Ok(())
        })
        .map_err(|(row, e)| model_error(py, &e, row))?;
        match q.batch {
            None => Ok((out[0], out[1]).into_pyobject(py)?.into_any()),
            Some(count) => {
                let kinetic = out.iter().step_by(2).copied().collect();
                let potential = out.iter().skip(1).step_by(2).copied().collect();
                Ok((array(py, &[count], kinetic)?, array(py, &[count], potential)?)
                    .into_pyobject(py)?
                    .into_any())
            }
        }
    }

    /// The leg as URDF text (ROS, Pinocchio), the same as `hexabot export --format urdf`.
    #[pyo3(signature = (kp=8.0, kv=0.15, torque_limit=1.5))]
    fn to_urdf(&self, py: Python<'_>, kp: f64, kv: f64, torque_limit: f64) -> PyResult<String> {
        let gains = ServoGains { kp, kv, torque_limit };
        leg_urdf(&self.model, &gains).map_err(|e| export_error(py, &e))
    }

    /// The leg as MuJoCo MJCF text with position servos, as `hexabot export --format mjcf`.
    #[pyo3(signature = (kp=8.0, kv=0.15, torque_limit=1.5))]
    fn to_mjcf(&self, py: Python<'_>, kp: f64, kv: f64, torque_limit: f64) -> PyResult<String> {
        let gains = ServoGains { kp, kv, torque_limit };
        leg_mjcf(&self.model, &gains).map_err(|e| export_error(py, &e))
    }
}

/// RNEA or ABA on the cached three-joint multibody: the library's checks of the inputs
/// (`check_joints`, `check_joint_inputs`) first, a non-finite result refused as the
/// library's generic path refuses it (`NonFiniteResult`).
type Dynamics3Fn<'a> = &'a (dyn Fn(&Vector3<f64>, &Vector3<f64>, &Vector3<f64>) -> Vector3<f64> + Sync);

/// Inverse or forward dynamics of any chain, on slices.
type DynamicsFn<'a> = &'a (dyn Fn(&[f64], &[f64], &[f64]) -> Result<nalgebra::DVector<f64>, ModelError> + Sync);

impl Leg {
    /// `f` at one configuration (q, qd and the third input `x`, named `input`), the
    /// library's checks of the inputs first, a non-finite result (named `output`) refused.
    fn dynamics3(
        &self,
        q: &[f64],
        qd: &[f64],
        x: &[f64],
        (input, output): (&'static str, &'static str),
        f: Dynamics3Fn<'_>,
    ) -> Result<Vector3<f64>, ModelError> {
        self.model.check_joints(q, false)?;
        self.model.check_joint_inputs("qd", qd)?;
        self.model.check_joint_inputs(input, x)?;
        let r = f(
            &Vector3::from_column_slice(q),
            &Vector3::from_column_slice(qd),
            &Vector3::from_column_slice(x),
        );
        if !r.iter().all(|x| x.is_finite()) {
            return Err(ModelError::NonFiniteResult { quantity: output });
        }
        Ok(r)
    }

    fn dynamics_rows3<'py>(
        &self,
        py: Python<'py>,
        a: &Rows,
        b: &Rows,
        c: &Rows,
        (input, output): (&'static str, &'static str),
        f: Dynamics3Fn<'_>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let (av, bv, cv) = (a.view(), b.view(), c.view());
        let one = |i: usize| self.dynamics3(av.row(i, 3), bv.row(i, 3), cv.row(i, 3), (input, output), f);
        if a.batch.is_none() {
            let r = one(0).map_err(|e| model_error(py, &e, None))?;
            return array_from_slice(py, &[3], r.as_slice());
        }
        let out = map_index(py, a.len(3), a.batch, 3, |i, o| {
            o.copy_from_slice(one(i)?.as_slice());
            Ok(())
        })
        .map_err(|(row, e)| model_error(py, &e, row))?;
        array(py, &out_shape(a, &[3]), out)
    }

    fn dynamics_rows<'py>(
        &self,
        py: Python<'py>,
        a: &Rows,
        b: &Rows,
        c: &Rows,
        f: DynamicsFn<'_>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let n = self.dof();
        let (av, bv, cv) = (a.view(), b.view(), c.view());
        let out = map_index(py, a.len(n), a.batch, n, |i, o| {
            o.copy_from_slice(f(av.row(i, n), bv.row(i, n), cv.row(i, n))?.as_slice());
            Ok(())
        })
        .map_err(|(row, e)| model_error(py, &e, row))?;
        array(py, &out_shape(a, &[n]), out)
    }

    fn ik_analytic<'py>(&self, py: Python<'py>, targets: &Rows, q1_if_free: f64) -> PyResult<Bound<'py, PyAny>> {
        let d = PyDict::new(py);
        match targets.batch {
            None => {
                let target = Vector3::from_column_slice(targets.row(0, 3));
                let set =
                    analytic::solve_all_model(&self.model, &target, q1_if_free).map_err(|e| ik_error(py, &e, None))?;
                let s = set.as_slice();
                let q: Vec<f64> = s.iter().flat_map(|b| b.q.iter().copied()).collect();
                d.set_item("q", array(py, &[s.len(), 3], q)?)?;
                d.set_item("branches", s.iter().map(|b| b.branch.as_str()).collect::<Vec<_>>())?;
                d.set_item(
                    "within_limits",
                    bool_array(py, &[s.len()], s.iter().map(|b| b.within_limits).collect())?,
                )?;
                d.set_item(
                    "residual",
                    array(py, &[s.len()], s.iter().map(|b| b.residual).collect())?,
                )?;
                d.set_item("q1_free", set.q1_free)?;
            }
            Some(count) => {
                if self.model.geometry().is_none() {
                    let e = IkError::NoClosedForm {
                        reason: "the DH table does not have the report's structure (docs/conventions.md, the seed leg)",
                    };
                    return Err(ik_error(py, &e, None));
                }
                let targets = targets.view();
                let model = &self.model;
                let solved = py.detach(|| -> Result<_, (usize, IkError)> {
                    let mut q = vec![0.0; count * 12];
                    let mut valid = vec![false; count * 4];
                    let mut within = vec![false; count * 4];
                    let mut residual = vec![0.0; count * 4];
                    // large batches over the cores (`threads.rs`): each target's solution
                    // is its own, the same bits
                    let ranges = threads::ranges(count, MIN_ROWS_PER_THREAD, 1);
                    let pieces: Vec<_> = ranges
                        .iter()
                        .cloned()
                        .zip(threads::split_mut(&mut q, &ranges, 12))
                        .zip(threads::split_mut(&mut valid, &ranges, 4))
                        .zip(threads::split_mut(&mut within, &ranges, 4))
                        .zip(threads::split_mut(&mut residual, &ranges, 4))
                        .collect();
                    threads::run(pieces, |((((range, q), valid), within), residual)| {
                        let first = range.start;
                        for i in range {
                            let target = Vector3::from_column_slice(targets.row(i, 3));
                            let set = match analytic::solve_all_model(model, &target, q1_if_free) {
                                Ok(set) => set,
                                Err(IkError::Unreachable { .. }) => continue,
                                Err(e) => return Err((i, e)),
                            };
                            for s in set.as_slice() {
                                let k = Branch::ALL.iter().position(|b| *b == s.branch).unwrap_or(0);
                                let at = 4 * (i - first) + k;
                                q[3 * at..3 * at + 3].copy_from_slice(s.q.as_slice());
                                valid[at] = true;
                                within[at] = s.within_limits;
                                residual[at] = s.residual;
                            }
                        }
                        Ok(())
                    })?;
                    Ok((q, valid, within, residual))
                });
                let (q, valid, within, residual) = solved.map_err(|(i, e)| ik_error(py, &e, Some(i)))?;
                d.set_item("q", array(py, &[count, 4, 3], q)?)?;
                d.set_item("branches", Branch::ALL.iter().map(|b| b.as_str()).collect::<Vec<_>>())?;
                d.set_item("valid", bool_array(py, &[count, 4], valid)?)?;
                d.set_item("within_limits", bool_array(py, &[count, 4], within)?)?;
                d.set_item("residual", array(py, &[count, 4], residual)?)?;
            }
        }
        Ok(d.into_any())
    }
}
