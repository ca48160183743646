//! `ava_control._native`: the Python bindings of `ava-control` (PyO3, numpy arrays in and out).
//!
//! Everything here binds the crate's public API: the checks, the numbers and the errors are the
//! crate's own. Errors cross into Python as the exceptions of `ava_control.errors` (a small
//! hierarchy under `AvaError`, carrying the parameter, joint and inequality); a panic in the
//! crate is caught and raised as `ava_control.errors.InternalError`, never unwound across the
//! FFI. The Python layer (`python/ava_control/`) re-exports this module.

use ava_control::app::Scenario;
use ava_control::app::campaign_report::write_campaign;
use ava_control::app::output::OutputDir;
use ava_control::app::scenario::ScenarioError;
use ava_control::controller::MAX_TIME_STEP;
use ava_control::design::{DesignTargets, design_gains};
use ava_control::dynamics::{TreeModel, TreeWorkspace, UrdfError};
use ava_control::error::{DofMismatch, ParamError, StateError};
use ava_control::global::{GlobalRole, GlobalSpec};
use ava_control::model::ConstantInertia;
use ava_control::verification::campaign::{self, CampaignReport, Family, Sampler};
use ava_control::verification::report::CheckOptions;
use ava_control::{ControlError, ControlOutput, Desired, GainSpec, RobotModel, UnitingController};
use nalgebra::DMatrix;
use numpy::ndarray::Array2;
use numpy::{
    AllowTypeChange, IntoPyArray, PyArray1, PyArray2, PyArrayLike1, PyArrayLike2, PyArrayMethods,
    PyReadwriteArray1, PyUntypedArrayMethods,
};
use pyo3::BoundObject;
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyList};
use std::panic::{AssertUnwindSafe, catch_unwind};

// ---------------------------------------------------------------------------------------------
// Errors: the crate's typed errors as the exceptions of `ava_control.errors`.

/// An instance of `ava_control.errors.<class>` with `message` and the attributes `attrs`.
fn raise(py: Python<'_>, class: &str, message: String, attrs: &[(&str, Py<PyAny>)]) -> PyErr {
    let make = || -> PyResult<PyErr> {
        let cls = PyModule::import(py, "ava_control.errors")?.getattr(class)?;
        let inst = cls.call1((message.clone(),))?;
        for (k, v) in attrs {
            inst.setattr(*k, v.bind(py))?;
        }
        Ok(PyErr::from_value(inst))
    };
    make().unwrap_or_else(|e| e)
}

fn obj<'py, T: IntoPyObject<'py>>(py: Python<'py>, x: T) -> Py<PyAny> {
    x.into_pyobject(py)
        .map(|b| b.into_any().unbind())
        .unwrap_or_else(|_| py.None())
}

/// The inequality (hypothesis) a parameter error violates, as text over the parameters' keys.
fn param_inequality(e: &ParamError) -> String {
    match e {
        ParamError::WrongLength {
            parameter,
            expected,
            ..
        } => format!("len({}) in (1, {expected})", parameter.symbol()),
        ParamError::NotFinite { parameter, .. } => format!("{} finite", parameter.symbol()),
        ParamError::NotPositive { parameter, .. } => format!("{} > 0", parameter.symbol()),
        ParamError::Negative { parameter, .. } => format!("{} >= 0", parameter.symbol()),
        ParamError::NotGreater {
            larger, smaller, ..
        } => format!("{} > {}", larger.symbol(), smaller.symbol()),
    }
}

fn param_err(py: Python<'_>, e: &ParamError) -> PyErr {
    let value = match e {
        ParamError::WrongLength { found, .. } => obj(py, *found),
        ParamError::NotFinite { value, .. }
        | ParamError::NotPositive { value, .. }
        | ParamError::Negative { value, .. } => obj(py, *value),
        ParamError::NotGreater { larger_value, .. } => obj(py, *larger_value),
    };
    raise(
        py,
        "ParameterError",
        e.to_string(),
        &[
            ("parameter", obj(py, e.parameter().symbol())),
            ("joint", obj(py, e.joint())),
            ("inequality", obj(py, param_inequality(e))),
            ("value", value),
        ],
    )
}

fn state_err(py: Python<'_>, e: &StateError) -> PyErr {
    let condition = match e {
        StateError::WrongLength { expected, .. } => format!("length {expected}"),
        StateError::NonFinite { .. } => "finite".to_string(),
        StateError::OutOfDomain { condition, .. } => (*condition).to_string(),
        StateError::ExceedsLimit { limit, .. } => format!("<= {limit}"),
    };
    raise(
        py,
        "StateError",
        e.to_string(),
        &[
            ("input", obj(py, e.input().symbol())),
            ("joint", obj(py, e.joint())),
            ("condition", obj(py, condition)),
        ],
    )
}

fn dof_err(py: Python<'_>, e: &DofMismatch) -> PyErr {
    raise(
        py,
        "DofMismatchError",
        e.to_string(),
        &[
            ("what", obj(py, e.what)),
            ("expected", obj(py, e.expected)),
            ("found", obj(py, e.found)),
        ],
    )
}

fn control_err(py: Python<'_>, e: &ControlError) -> PyErr {
    match e {
        ControlError::Param(p) => param_err(py, p),
        ControlError::DofMismatch(d) => dof_err(py, d),
        ControlError::State(s) => state_err(py, s),
        ControlError::NonFiniteOutput { quantity, joint } => raise(
            py,
            "NonFiniteOutputError",
            e.to_string(),
            &[
                ("quantity", obj(py, quantity.symbol())),
                ("joint", obj(py, *joint)),
            ],
        ),
    }
}

fn scenario_err(py: Python<'_>, e: &ScenarioError) -> PyErr {
    raise(py, "ScenarioError", e.to_string(), &[])
}

fn urdf_err(py: Python<'_>, e: &UrdfError) -> PyErr {
    raise(py, "UrdfError", e.to_string(), &[])
}

fn spec_err(py: Python<'_>, what: &str, e: impl std::fmt::Display) -> PyErr {
    raise(
        py,
        "SpecError",
        format!("{what}: {e}"),
        &[("what", obj(py, what))],
    )
}

/// Runs `f`, turning a panic into `InternalError` (a bug of the crate: please report it).
fn guarded<T>(py: Python<'_>, f: impl FnOnce() -> PyResult<T>) -> PyResult<T> {
    match catch_unwind(AssertUnwindSafe(f)) {
        Ok(r) => r,
        Err(payload) => {
            let msg = payload
                .downcast_ref::<&str>()
                .map(|s| s.to_string())
                .or_else(|| payload.downcast_ref::<String>().cloned())
                .unwrap_or_else(|| "unknown panic".to_string());
            Err(raise(
                py,
                "InternalError",
                format!("ava-control panicked: {msg}"),
                &[],
            ))
        }
    }
}

// ---------------------------------------------------------------------------------------------
// Python values to the crate's serde types (dicts and keyword arguments in, validated by the
// crate's own code).

fn to_json(v: &Bound<'_, PyAny>) -> PyResult<serde_json::Value> {
    use serde_json::Value;
    if v.is_none() {
        return Ok(Value::Null);
    }
    if v.is_instance_of::<PyBool>() {
        return Ok(Value::Bool(v.extract()?));
    }
    if let Ok(i) = v.extract::<i64>() {
        return Ok(Value::from(i));
    }
    if let Ok(x) = v.extract::<f64>() {
        // serde_json has no NaN or infinity: keep them as numbers through a string the
        // crate's PerJoint does not accept, so that the crate's check names the parameter.
        return Ok(serde_json::Number::from_f64(x)
            .map(Value::Number)
            .unwrap_or_else(|| Value::String(format!("{x}"))));
    }
    if let Ok(s) = v.extract::<String>() {
        return Ok(Value::String(s));
    }
    if let Ok(d) = v.extract::<Bound<'_, PyDict>>() {
        let mut map = serde_json::Map::new();
        for (k, x) in d.iter() {
            map.insert(k.extract::<String>()?, to_json(&x)?);
        }
        return Ok(Value::Object(map));
    }
    if v.hasattr("tolist")? {
        return to_json(&v.call_method0("tolist")?);
    }
    if let Ok(items) = v.extract::<Vec<Bound<'_, PyAny>>>() {
        return items
            .iter()
            .map(to_json)
            .collect::<PyResult<Vec<_>>>()
            .map(Value::Array);
    }
    Err(pyo3::exceptions::PyTypeError::new_err(format!(
        "cannot read a {} as a number, list or dict",
        v.get_type().name()?
    )))
}

/// A per-joint value whose entries are not finite cannot go through JSON; this finds them first
/// and raises the crate's own error for them (the parameter, the joint, "finite").
fn reject_non_finite(py: Python<'_>, what: &str, v: &serde_json::Value) -> PyResult<()> {
    // Strings stand for NaN or ±inf (see `to_json`); the crate would see a type error.
    fn walk(v: &serde_json::Value, path: &str, out: &mut Option<(String, Option<usize>, String)>) {
        match v {
            serde_json::Value::String(s) if (s == "NaN" || s.ends_with("inf")) && out.is_none() => {
                *out = Some((path.to_string(), None, s.clone()));
            }
            serde_json::Value::Array(items) => {
                for (j, x) in items.iter().enumerate() {
                    if let serde_json::Value::String(s) = x
                        && (s == "NaN" || s.ends_with("inf"))
                        && out.is_none()
                    {
                        *out = Some((path.to_string(), Some(j), s.clone()));
                    }
                }
            }
            serde_json::Value::Object(m) => {
                for (k, x) in m {
                    let p = if path.is_empty() {
                        k.clone()
                    } else {
                        format!("{path}.{k}")
                    };
                    walk(x, &p, out);
                }
            }
            _ => {}
        }
    }
    let mut found = None;
    walk(v, "", &mut found);
    match found {
        None => Ok(()),
        Some((key, joint, value)) => {
            let key = if key.is_empty() {
                what.to_string()
            } else {
                key
            };
            let at = joint.map(|j| format!(" at joint {j}")).unwrap_or_default();
            Err(raise(
                py,
                "ParameterError",
                format!("{key}{at} is {value}, not finite"),
                &[
                    ("parameter", obj(py, key.clone())),
                    ("joint", obj(py, joint)),
                    ("inequality", obj(py, format!("{key} finite"))),
                    ("value", obj(py, value.parse::<f64>().unwrap_or(f64::NAN))),
                ],
            ))
        }
    }
}

fn from_py<T: serde::de::DeserializeOwned>(
    py: Python<'_>,
    what: &str,
    v: &Bound<'_, PyAny>,
) -> PyResult<T> {
    let json = to_json(v)?;
    reject_non_finite(py, what, &json)?;
    serde_json::from_value(json).map_err(|e| spec_err(py, what, e))
}

fn json_to_py<'py>(py: Python<'py>, v: &impl serde::Serialize) -> PyResult<Bound<'py, PyAny>> {
    let text =
        serde_json::to_string(v).map_err(|e| raise(py, "InternalError", e.to_string(), &[]))?;
    PyModule::import(py, "json")?.call_method1("loads", (text,))
}

// ---------------------------------------------------------------------------------------------
// Arrays.

type Vec1<'py> = PyArrayLike1<'py, f64, AllowTypeChange>;

/// The entries of a 1-D array (borrowed when C-contiguous float64, copied otherwise).
fn with_slice<R>(a: &Vec1<'_>, f: impl FnOnce(&[f64]) -> R) -> R {
    match a.as_slice() {
        Ok(s) => f(s),
        Err(_) => f(&a.as_array().to_vec()),
    }
}

fn vec1<'py>(py: Python<'py>, x: &[f64]) -> Bound<'py, PyArray1<f64>> {
    PyArray1::from_slice(py, x)
}

fn mat<'py>(py: Python<'py>, m: &DMatrix<f64>) -> Bound<'py, PyArray2<f64>> {
    Array2::from_shape_fn((m.nrows(), m.ncols()), |(i, j)| m[(i, j)]).into_pyarray(py)
}

fn to_vec(a: &Vec1<'_>) -> Vec<f64> {
    a.as_array().to_vec()
}

// ---------------------------------------------------------------------------------------------
// Robots.

/// A kinematic tree from a URDF (the crate's `TreeModel`): fixed base, gravity (0, 0, −9.81),
/// one coordinate per moving joint in the URDF's depth-first order (as Pinocchio's
/// `buildModelFromUrdf`). Every dynamics call checks lengths and finiteness and raises
/// `StateError` naming the input and joint.
#[pyclass(module = "ava_control._native", name = "Robot", frozen)]
struct PyRobot {
    model: TreeModel,
    ws: std::sync::Mutex<TreeWorkspace<f64>>,
}

impl PyRobot {
    fn new(model: TreeModel) -> Self {
        let ws = model.new_workspace();
        Self {
            model,
            ws: std::sync::Mutex::new(ws),
        }
    }

    fn ws(&self) -> std::sync::MutexGuard<'_, TreeWorkspace<f64>> {
        self.ws.lock().unwrap_or_else(|e| e.into_inner())
    }
}

#[pymethods]
impl PyRobot {
    /// Loads a URDF file. Raises `UrdfError` for a file that cannot be read or used.
    #[staticmethod]
    fn from_urdf(py: Python<'_>, path: std::path::PathBuf) -> PyResult<Self> {
        guarded(py, || {
            TreeModel::from_urdf_file(&path)
                .map(Self::new)
                .map_err(|e| urdf_err(py, &e))
        })
    }

    /// Parses URDF text. Raises `UrdfError`.
    #[staticmethod]
    fn from_urdf_string(py: Python<'_>, text: &str) -> PyResult<Self> {
        guarded(py, || {
            TreeModel::from_urdf_str(text)
                .map(Self::new)
                .map_err(|e| urdf_err(py, &e))
        })
    }

    /// A robot shipped with the crate: `"ur5"`, `"panda"`, `"double_pendulum"`.
    #[staticmethod]
    fn shipped(py: Python<'_>, name: &str) -> PyResult<Self> {
        guarded(py, || {
            ava_control::app::shipped_robot(name)
                .map(Self::new)
                .map_err(|e| raise(py, "UrdfError", e.to_string(), &[]))
        })
    }

    /// Degrees of freedom (Pinocchio's `nv`).
    #[getter]
    fn nv(&self) -> usize {
        self.model.dof()
    }

    /// The robot's name (the URDF's `<robot name>`).
    #[getter]
    fn name(&self) -> String {
        self.model.name().to_string()
    }

    /// The moving joints' names, in the order of q.
    #[getter]
    fn joint_names(&self) -> Vec<String> {
        self.model.joint_names().map(str::to_string).collect()
    }

    /// The URDF limits per joint: dicts with `position` ((lower, upper) or None), `velocity`
    /// and `effort` (None where the URDF gives none).
    #[getter]
    fn joint_limits<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyList>> {
        let list = PyList::empty(py);
        for j in self.model.joints() {
            let l = j.limits();
            let d = PyDict::new(py);
            d.set_item("position", l.position)?;
            d.set_item("velocity", l.velocity)?;
            d.set_item("effort", l.effort)?;
            list.append(d)?;
        }
        Ok(list)
    }

    /// M(q) (CRBA), the full symmetric (nv, nv) matrix (Pinocchio's `crba` fills only the
    /// upper triangle).
    fn mass_matrix<'py>(
        &self,
        py: Python<'py>,
        q: Vec1<'py>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let n = self.model.dof();
        let mut m = DMatrix::zeros(n, n);
        with_slice(&q, |q| self.model.mass_matrix(&mut self.ws(), q, &mut m))
            .map_err(|e| state_err(py, &e))?;
        Ok(mat(py, &m))
    }

    /// C(q, v), the Christoffel-consistent Coriolis matrix: Ṁ = C + Cᵀ (paper, (10a); Lemma 4).
    fn coriolis_matrix<'py>(
        &self,
        py: Python<'py>,
        q: Vec1<'py>,
        v: Vec1<'py>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let n = self.model.dof();
        let mut c = DMatrix::zeros(n, n);
        let (q, v) = (to_vec(&q), to_vec(&v));
        self.model
            .coriolis_matrix(&mut self.ws(), &q, &v, &mut c)
            .map_err(|e| state_err(py, &e))?;
        Ok(mat(py, &c))
    }

    /// g(q), the gravity torque.
    fn gravity<'py>(&self, py: Python<'py>, q: Vec1<'py>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let mut g = vec![0.0; self.model.dof()];
        with_slice(&q, |q| self.model.gravity(&mut self.ws(), q, &mut g))
            .map_err(|e| state_err(py, &e))?;
        Ok(vec1(py, &g))
    }

    /// Inverse dynamics τ = M(q) a + C(q, v) v + g(q) (RNEA).
    fn rnea<'py>(
        &self,
        py: Python<'py>,
        q: Vec1<'py>,
        v: Vec1<'py>,
        a: Vec1<'py>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let mut tau = vec![0.0; self.model.dof()];
        let (q, v, a) = (to_vec(&q), to_vec(&v), to_vec(&a));
        self.model
            .inverse_dynamics(&mut self.ws(), &q, &v, &a, &mut tau)
            .map_err(|e| state_err(py, &e))?;
        Ok(vec1(py, &tau))
    }

    /// Forward dynamics: a with M(q) a + C(q, v) v + g(q) = τ (ABA).
    fn aba<'py>(
        &self,
        py: Python<'py>,
        q: Vec1<'py>,
        v: Vec1<'py>,
        tau: Vec1<'py>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let mut a = vec![0.0; self.model.dof()];
        let (q, v, tau) = (to_vec(&q), to_vec(&v), to_vec(&tau));
        self.model
            .forward_dynamics(&mut self.ws(), &q, &v, &tau, &mut a)
            .map_err(|e| state_err(py, &e))?;
        Ok(vec1(py, &a))
    }

    /// The passivity torque M(q) a_r + C(q, v) v_r + g(q), the model term of (8), in one fused
    /// O(n) pass; equals `rnea(q, v, a)` when v_r = v and a_r = a.
    fn passivity_torque<'py>(
        &self,
        py: Python<'py>,
        q: Vec1<'py>,
        v: Vec1<'py>,
        v_r: Vec1<'py>,
        a_r: Vec1<'py>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let mut tau = vec![0.0; self.model.dof()];
        let (q, v, v_r, a_r) = (to_vec(&q), to_vec(&v), to_vec(&v_r), to_vec(&a_r));
        self.model
            .passivity_torque(&mut self.ws(), &q, &v, &v_r, &a_r, &mut tau)
            .map_err(|e| state_err(py, &e))?;
        Ok(vec1(py, &tau))
    }

    fn __repr__(&self) -> String {
        format!(
            "Robot(name={:?}, nv={})",
            self.model.name(),
            self.model.dof()
        )
    }
}

/// A plant with constant inertia M and constant gravity torque g (C = 0): the crate's
/// `ConstantInertia`. Raises `ModelError` unless M is square, symmetric positive definite and
/// finite and g has one finite entry per row.
#[pyclass(module = "ava_control._native", name = "ConstantInertia", frozen)]
struct PyConstantInertia {
    model: ConstantInertia,
}

#[pymethods]
impl PyConstantInertia {
    #[new]
    fn new(
        py: Python<'_>,
        mass_matrix: PyArrayLike2<'_, f64, AllowTypeChange>,
        gravity: Vec1<'_>,
    ) -> PyResult<Self> {
        let a = mass_matrix.as_array();
        let rows: Vec<Vec<f64>> = a.rows().into_iter().map(|r| r.to_vec()).collect();
        ConstantInertia::from_rows(&rows, to_vec(&gravity))
            .map(|model| Self { model })
            .map_err(|e| raise(py, "ModelError", e.to_string(), &[]))
    }

    /// Degrees of freedom.
    #[getter]
    fn nv(&self) -> usize {
        self.model.dof()
    }

    /// M.
    #[getter]
    fn mass_matrix<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        mat(py, self.model.mass())
    }

    /// g.
    #[getter]
    fn gravity<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        vec1(py, self.model.gravity_torque())
    }
}

// ---------------------------------------------------------------------------------------------
// The controller.

enum Inner {
    Tree(Box<UnitingController<TreeModel>>),
    Constant(Box<UnitingController<ConstantInertia>>),
}

macro_rules! with_ctrl {
    ($inner:expr, $c:ident => $body:expr) => {
        match $inner {
            Inner::Tree($c) => $body,
            Inner::Constant($c) => $body,
        }
    };
}

/// The uniting controller (6)–(9) with its state (σ, ρ) (the crate's `UnitingController`).
#[pyclass(module = "ava_control._native", name = "UnitingController")]
struct PyController {
    inner: Inner,
    zeros: Vec<f64>,
}

fn output_dict<'py>(py: Python<'py>, o: &ControlOutput) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    for (k, x) in [
        ("xi_tilde", &o.xi_tilde),
        ("e_sigma", &o.e_sigma),
        ("e_rho", &o.e_rho),
        ("v_g1", &o.v_g1),
        ("v_g2", &o.v_g2),
        ("s", &o.s),
        ("v_r", &o.v_r),
        ("a_r", &o.a_r),
        ("model_torque", &o.model_torque),
        ("feedback", &o.feedback),
        ("torque", &o.torque),
        ("sigma_dot", &o.sigma_dot),
        ("rho_dot", &o.rho_dot),
    ] {
        d.set_item(k, vec1(py, x))?;
    }
    Ok(d)
}

const GAIN_KEYS: [&str; 8] = ["k1", "k2", "k3", "h1", "h2", "h3", "sigma_bar", "rho_bar"];

#[pymethods]
impl PyController {
    /// `UnitingController(robot, gains=None, *, downstream_global, upstream_global, **kwargs)`.
    ///
    /// `gains` is a dict with k1 k2 k3 h1 h2 h3 sigma_bar rho_bar (each a number for every
    /// joint or one per joint), or these as keyword arguments; `downstream_global` (v_g1) and
    /// `upstream_global` (v_g2) are dicts `{"kind": "tanh", "bound": b, "gain": k}`,
    /// `{"kind": "linear", "gain": k}` or `{"kind": "none"}`. Validated by the crate
    /// (Theorem 2's hypotheses): `ParameterError`, `SpecError`, `DofMismatchError`.
    #[new]
    #[pyo3(signature = (robot, gains=None, *, downstream_global, upstream_global, **kwargs))]
    fn new(
        py: Python<'_>,
        robot: &Bound<'_, PyAny>,
        gains: Option<&Bound<'_, PyDict>>,
        downstream_global: &Bound<'_, PyAny>,
        upstream_global: &Bound<'_, PyAny>,
        kwargs: Option<&Bound<'_, PyDict>>,
    ) -> PyResult<Self> {
        let merged = PyDict::new(py);
        if let Some(g) = gains {
            merged.update(g.as_mapping())?;
        }
        if let Some(k) = kwargs {
            for (key, _) in k.iter() {
                let key: String = key.extract()?;
                if merged.contains(&key)? {
                    return Err(spec_err(
                        py,
                        "gains",
                        format!("{key} given both in gains and as a keyword"),
                    ));
                }
                if !GAIN_KEYS.contains(&key.as_str()) {
                    return Err(spec_err(
                        py,
                        "gains",
                        format!("unknown keyword {key:?}, expected one of {GAIN_KEYS:?}"),
                    ));
                }
            }
            merged.update(k.as_mapping())?;
        }
        let spec: GainSpec = from_py(py, "gains", merged.as_any())?;
        let g1: GlobalSpec = from_py(py, "downstream_global", downstream_global)?;
        let g2: GlobalSpec = from_py(py, "upstream_global", upstream_global)?;
        guarded(py, || {
            let (inner, n) = if let Ok(r) = robot.extract::<PyRef<'_, PyRobot>>() {
                let n = r.model.dof();
                let (gains, g1, g2) = build_parts(py, &spec, &g1, &g2, n)?;
                let c = UnitingController::new(r.model.clone(), &gains, g1, g2)
                    .map_err(|e| control_err(py, &e))?;
                (Inner::Tree(Box::new(c)), n)
            } else if let Ok(r) = robot.extract::<PyRef<'_, PyConstantInertia>>() {
                let n = r.model.dof();
                let (gains, g1, g2) = build_parts(py, &spec, &g1, &g2, n)?;
                let c = UnitingController::new(r.model.clone(), &gains, g1, g2)
                    .map_err(|e| control_err(py, &e))?;
                (Inner::Constant(Box::new(c)), n)
            } else {
                return Err(pyo3::exceptions::PyTypeError::new_err(
                    "robot must be an ava_control.Robot or ava_control.ConstantInertia",
                ));
            };
            Ok(Self {
                inner,
                zeros: vec![0.0; n],
            })
        })
    }

    /// Degrees of freedom.
    #[getter]
    fn nv(&self) -> usize {
        with_ctrl!(&self.inner, c => c.dof())
    }

    /// σ, the downstream window state (10d), as values (0 where exp(ln σ) underflows).
    #[getter]
    fn sigma<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        with_ctrl!(&self.inner, c => vec1(py, c.sigma()))
    }

    /// ρ, the upstream window state (10b), as values.
    #[getter]
    fn rho<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        with_ctrl!(&self.inner, c => vec1(py, c.rho()))
    }

    /// ln σ, the state the controller advances (−inf for σ = 0).
    #[getter]
    fn sigma_ln<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        with_ctrl!(&self.inner, c => vec1(py, c.sigma_ln()))
    }

    /// ln ρ.
    #[getter]
    fn rho_ln<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        with_ctrl!(&self.inner, c => vec1(py, c.rho_ln()))
    }

    /// Sets (σ, ρ): one finite, nonnegative value per joint each, else `ParameterError`
    /// (parameter `sigma0`/`rho0`) and the state is unchanged.
    fn set_state(&mut self, py: Python<'_>, sigma: Vec1<'_>, rho: Vec1<'_>) -> PyResult<()> {
        let (s, r) = (to_vec(&sigma), to_vec(&rho));
        with_ctrl!(&mut self.inner, c => c.set_state(&s, &r)).map_err(|e| control_err(py, &e))
    }

    /// Sets (ln σ, ln ρ) (−inf for 0): none NaN or above ln(f64::MAX), else `ParameterError`
    /// and the state is unchanged.
    fn set_ln_state(
        &mut self,
        py: Python<'_>,
        sigma_ln: Vec1<'_>,
        rho_ln: Vec1<'_>,
    ) -> PyResult<()> {
        let (s, r) = (to_vec(&sigma_ln), to_vec(&rho_ln));
        with_ctrl!(&mut self.inner, c => c.set_ln_state(&s, &r)).map_err(|e| control_err(py, &e))
    }

    /// The output terms of the last evaluation as a dict of arrays: xi_tilde, e_sigma (3),
    /// e_rho (5), v_g1, v_g2, s (6), v_r (7), a_r, model_torque (M a_r + C v_r + g), feedback
    /// (9), torque (8), sigma_dot (10d), rho_dot (10b).
    #[getter]
    fn output<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        with_ctrl!(&self.inner, c => output_dict(py, c.output()))
    }

    /// Evaluates the law (6)–(9) at (q, v) and the desired (q_d, v_d, a_d) without changing
    /// (σ, ρ); returns the output terms (see `output`). v_d, a_d default to zero.
    #[pyo3(signature = (q, v, q_d, v_d=None, a_d=None))]
    fn evaluate<'py>(
        &mut self,
        py: Python<'py>,
        q: Vec1<'py>,
        v: Vec1<'py>,
        q_d: Vec1<'py>,
        v_d: Option<Vec1<'py>>,
        a_d: Option<Vec1<'py>>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let zeros = self.zeros.clone();
        let (q, v, q_d) = (to_vec(&q), to_vec(&v), to_vec(&q_d));
        let v_d = v_d.map(|x| to_vec(&x)).unwrap_or_else(|| zeros.clone());
        let a_d = a_d.map(|x| to_vec(&x)).unwrap_or(zeros);
        let desired = Desired {
            position: &q_d,
            velocity: &v_d,
            acceleration: &a_d,
        };
        with_ctrl!(&mut self.inner, c => {
            let o = c.evaluate(&q, &v, desired).map_err(|e| control_err(py, &e))?;
            output_dict(py, o)
        })
    }

    /// One control period: evaluates the law, then advances ln σ, ln ρ over dt (0 < dt ≤ 1 s)
    /// with the windows frozen at this sample (exact update). Returns the torque u (8): a new
    /// array, or `out` (a float64 array of shape (nv,)) written in place, so that a loop that
    /// passes float64 arrays allocates nothing per step on the Rust side. On any error (σ, ρ)
    /// and `out` are unchanged.
    #[pyo3(signature = (q, v, q_d, v_d=None, a_d=None, *, dt, out=None))]
    #[allow(clippy::too_many_arguments)]
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        q: Vec1<'py>,
        v: Vec1<'py>,
        q_d: Vec1<'py>,
        v_d: Option<Vec1<'py>>,
        a_d: Option<Vec1<'py>>,
        dt: f64,
        out: Option<Bound<'py, PyArray1<f64>>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let n = self.zeros.len();
        if let Some(o) = &out
            && o.len() != n
        {
            return Err(state_err(
                py,
                &StateError::WrongLength {
                    input: ava_control::error::Input::Output,
                    expected: n,
                    found: o.len(),
                },
            ));
        }
        let zeros = &self.zeros;
        let inner = &mut self.inner;
        let torque: PyResult<Option<Vec<f64>>> = with_slice(&q, |q| {
            with_slice(&v, |v| {
                with_slice(&q_d, |q_d| {
                    let mut run = |v_d: &[f64], a_d: &[f64]| -> PyResult<Option<Vec<f64>>> {
                        let desired = Desired {
                            position: q_d,
                            velocity: v_d,
                            acceleration: a_d,
                        };
                        with_ctrl!(inner, c => {
                            let o = c.step(q, v, desired, dt).map_err(|e| control_err(py, &e))?;
                            match &out {
                                Some(arr) => {
                                    let mut rw: PyReadwriteArray1<'_, f64> = arr.readwrite();
                                    match rw.as_slice_mut() {
                                        Ok(s) => s.copy_from_slice(&o.torque),
                                        Err(_) => {
                                            let mut a = rw.as_array_mut();
                                            for (x, t) in a.iter_mut().zip(&o.torque) {
                                                *x = *t;
                                            }
                                        }
                                    }
                                    Ok(None)
                                }
                                None => Ok(Some(o.torque.clone())),
                            }
                        })
                    };
                    match (&v_d, &a_d) {
                        (Some(vd), Some(ad)) => {
                            with_slice(vd, |vd| with_slice(ad, |ad| run(vd, ad)))
                        }
                        (Some(vd), None) => with_slice(vd, |vd| run(vd, zeros)),
                        (None, Some(ad)) => with_slice(ad, |ad| run(zeros, ad)),
                        (None, None) => run(zeros, zeros),
                    }
                })
            })
        });
        match torque? {
            Some(t) => Ok(vec1(py, &t).into_any()),
            None => Ok(out
                .map(|o| o.into_any())
                .unwrap_or_else(|| py.None().into_bound(py))),
        }
    }

    /// Lemma 4's pointwise inequality (17) on the last output at the measured `q` (call it
    /// right after `step` or `evaluate` at the same q): U = ½ sᵀ M(q) s (16), its rate
    /// U̇ = sᵀ v, the bound −sᵀ E_ρ H1 s, margin = bound − rate, the rounding tolerance, and
    /// `holds` (margin ≥ −tolerance). The crate's `lyapunov::upstream_report`. `rel_tol`
    /// defaults to the crate's `POINTWISE_REL_TOL`.
    #[pyo3(signature = (q, rel_tol=None))]
    // The macro's ConstantInertia arm binds a `()` workspace.
    #[allow(clippy::let_unit_value)]
    fn upstream_report<'py>(
        &self,
        py: Python<'py>,
        q: Vec1<'py>,
        rel_tol: Option<f64>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let q = to_vec(&q);
        let rel_tol = rel_tol.unwrap_or(ava_control::lyapunov::POINTWISE_REL_TOL);
        let report = with_ctrl!(&self.inner, c => {
            let model = c.model();
            let n = model.dof();
            let mut ws = model.workspace();
            let mut mass = DMatrix::zeros(n, n);
            model
                .mass_matrix(&mut ws, &q, &mut mass)
                .map_err(|e| state_err(py, &e))?;
            ava_control::lyapunov::upstream_report(
                &mass,
                c.output(),
                c.upstream().damping(),
                rel_tol,
            )
            .map_err(|e| state_err(py, &e))?
        });
        let d = PyDict::new(py);
        d.set_item("value", report.value)?;
        d.set_item("rate", report.rate)?;
        d.set_item("bound", report.bound)?;
        d.set_item("margin", report.margin)?;
        d.set_item("tolerance", report.tolerance)?;
        d.set_item("scale", report.scale)?;
        d.set_item("holds", report.holds())?;
        Ok(d)
    }

    fn __repr__(&self) -> String {
        format!("UnitingController(nv={})", self.nv())
    }
}

fn build_parts(
    py: Python<'_>,
    spec: &GainSpec,
    g1: &GlobalSpec,
    g2: &GlobalSpec,
    n: usize,
) -> PyResult<(
    ava_control::UnitingGains,
    ava_control::Global,
    ava_control::Global,
)> {
    let gains = spec.validate(n).map_err(|e| param_err(py, &e))?;
    let g1 = g1
        .build(GlobalRole::Downstream, n)
        .map_err(|e| param_err(py, &e))?;
    let g2 = g2
        .build(GlobalRole::Upstream, n)
        .map_err(|e| param_err(py, &e))?;
    Ok((gains, g1, g2))
}

// ---------------------------------------------------------------------------------------------
// Gain design, scenarios, campaigns.

/// The gain design for `robot` (the crate's `design_gains`): bandwidth f_b (Hz), torque limits
/// (None: the URDF effort limits), the control rate (Hz). Returns the design as a dict; its
/// `gains`, `downstream_global`, `upstream_global` are what `UnitingController` takes.
#[pyfunction]
#[pyo3(name = "design_gains", signature = (robot, *, bandwidth=3.0, torque_limit=None, control_rate=1000.0))]
fn design_gains_py<'py>(
    py: Python<'py>,
    robot: PyRef<'py, PyRobot>,
    bandwidth: f64,
    torque_limit: Option<Vec<f64>>,
    control_rate: f64,
) -> PyResult<Bound<'py, PyAny>> {
    let targets = DesignTargets {
        bandwidth,
        torque_limit,
        control_rate,
        ..DesignTargets::default()
    };
    let design = guarded(py, || {
        design_gains(&robot.model, &targets)
            .map_err(|e| raise(py, "DesignError", e.to_string(), &[]))
    })?;
    json_to_py(py, &design)
}

/// Simulates a scenario (TOML text, or a file path when `path=True`) with the crate's engine;
/// returns (summary dict, trajectory dict of arrays: t (k,), q, v, q_d, sigma, rho, e_sigma,
/// e_rho, commanded, applied (k, nv), storage (k,)). Writes no files.
#[pyfunction]
#[pyo3(signature = (scenario, *, base_dir=None, path=false))]
fn simulate<'py>(
    py: Python<'py>,
    scenario: &str,
    base_dir: Option<std::path::PathBuf>,
    path: bool,
) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyDict>)> {
    let result = guarded(py, || {
        let s = if path {
            Scenario::load(scenario)
        } else {
            Scenario::from_toml(scenario, base_dir.clone().unwrap_or_default())
        }
        .map_err(|e| scenario_err(py, &e))?;
        s.run(None).map_err(|e| scenario_err(py, &e))
    })?;
    let summary = json_to_py(py, &result.summary)?;
    let samples = &result.samples;
    let k = samples.len();
    let n = samples.first().map_or(0, |s| s.q.len());
    let traj = PyDict::new(py);
    traj.set_item(
        "t",
        samples
            .iter()
            .map(|s| s.t)
            .collect::<Vec<_>>()
            .into_pyarray(py),
    )?;
    traj.set_item(
        "storage",
        samples
            .iter()
            .map(|s| s.storage)
            .collect::<Vec<_>>()
            .into_pyarray(py),
    )?;
    type Field = fn(&ava_control::sim::Sample) -> &Vec<f64>;
    let fields: [(&str, Field); 9] = [
        ("q", |s| &s.q),
        ("v", |s| &s.v),
        ("q_d", |s| &s.q_d),
        ("sigma", |s| &s.sigma),
        ("rho", |s| &s.rho),
        ("e_sigma", |s| &s.e_sigma),
        ("e_rho", |s| &s.e_rho),
        ("commanded", |s| &s.commanded),
        ("applied", |s| &s.applied),
    ];
    for (key, f) in fields {
        let a = Array2::from_shape_fn((k, n), |(i, j)| f(&samples[i])[j]);
        traj.set_item(key, a.into_pyarray(py))?;
    }
    Ok((summary, traj))
}

/// Runs the campaign cases `first..first + cases` of a family (dict: `{"kind": "constant",
/// "dof_min", "dof_max", "max_condition"}`, `{"kind": "trees", "dof_min", "dof_max"}` or
/// `{"kind": "robot", "source": "ur5"}`) with `seed` and simulation budget `budget` (s), on
/// the crate's rayon pool; returns the crate's `CampaignReport` as a dict. Shards of one seed
/// (consecutive ranges) together are exactly the whole campaign (`ava_control.campaign.merge`).
#[pyfunction]
#[pyo3(signature = (family, *, seed, first=0, cases, budget=None))]
fn campaign_run<'py>(
    py: Python<'py>,
    family: &Bound<'py, PyAny>,
    seed: u64,
    first: u64,
    cases: u64,
    budget: Option<f64>,
) -> PyResult<Bound<'py, PyAny>> {
    let family: Family = from_py(py, "family", family)?;
    let report = guarded(py, || {
        let sampler = sampler_of(py, &family)?;
        let mut options = CheckOptions::default();
        if let Some(b) = budget {
            campaign::check_budget(b)
                .map_err(|e| raise(py, "CampaignError", e.to_string(), &[]))?;
            options.max_time = b;
        }
        campaign::run(&sampler, seed, first, cases, None, &options, &|_, _| {})
            .map_err(|e| raise(py, "CampaignError", e.to_string(), &[]))
    })?;
    report_to_py(py, &report)
}

/// The campaign's sampler (the robot loaded for a `robot` family).
fn sampler_of(py: Python<'_>, family: &Family) -> PyResult<Sampler> {
    let robot = match family {
        Family::Robot { source } => Some(
            ava_control::app::shipped_robot(source)
                .map_err(|e| e.to_string())
                .or_else(|_| TreeModel::from_urdf_file(source).map_err(|e| e.to_string()))
                .map_err(|m| raise(py, "UrdfError", m, &[]))?,
        ),
        _ => None,
    };
    Sampler::new(family.clone(), robot).map_err(|e| raise(py, "CampaignError", e.to_string(), &[]))
}

/// The keys of a report that hold a float which may be ±inf or NaN (`json_float` in the crate).
const NON_FINITE_KEYS: [&str; 3] = ["worst_margin", "margin", "horizon"];

/// A report as a dict, its non-finite margins and horizons as Python floats (the crate's JSON
/// writes them `"inf"`, `"-inf"`, `"NaN"`; Python's `json` reads the tokens `Infinity`,
/// `-Infinity`, `NaN`).
fn report_to_py<'py>(py: Python<'py>, r: &CampaignReport) -> PyResult<Bound<'py, PyAny>> {
    let mut text =
        serde_json::to_string(r).map_err(|e| raise(py, "InternalError", e.to_string(), &[]))?;
    for key in NON_FINITE_KEYS {
        for (written, token) in [("inf", "Infinity"), ("-inf", "-Infinity"), ("NaN", "NaN")] {
            text = text.replace(
                &format!("\"{key}\":\"{written}\""),
                &format!("\"{key}\":{token}"),
            );
        }
    }
    PyModule::import(py, "json")?.call_method1("loads", (text,))
}

/// A report dict (of [`campaign_run`] or [`campaign_merge`]) as the crate's report; floats
/// ±inf and NaN go through `to_json` as the strings the crate reads.
fn report_from_py(py: Python<'_>, what: &str, v: &Bound<'_, PyAny>) -> PyResult<CampaignReport> {
    serde_json::from_value(to_json(v)?).map_err(|e| {
        raise(
            py,
            "CampaignError",
            format!("{what} is not a campaign report of this version: {e}"),
            &[],
        )
    })
}

/// The report of the whole campaign from its shards' reports (`CampaignReport::merge`): one
/// family, seed and budget, consecutive ranges without gap or overlap, in any order. Equal,
/// case for case, to the report of one run over the whole range; `elapsed` is the sum of the
/// shards' wall times. Raises `CampaignError` naming the shards that do not fit.
#[pyfunction]
fn campaign_merge<'py>(
    py: Python<'py>,
    reports: Vec<Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyAny>> {
    let parts = reports
        .iter()
        .enumerate()
        .map(|(i, r)| report_from_py(py, &format!("reports[{i}]"), r))
        .collect::<PyResult<Vec<_>>>()?;
    let merged =
        CampaignReport::merge(parts).map_err(|e| raise(py, "CampaignError", e.to_string(), &[]))?;
    report_to_py(py, &merged)
}

/// Writes a campaign's outputs into the folder `out`, as `ava campaign` does: `report.json`,
/// `report.md`, `convergence.svg` and `cases/case-INDEX.toml` for the flagged cases (which
/// `ava campaign --replay` runs again). `family` is the campaign's (the case files regenerate
/// each case from it). The folder follows the crate's output contract: staged, then put in
/// place whole; a folder holding files no ava run wrote is replaced only with `force=True`.
/// Raises `CampaignError` for a report of another family, `OSError` naming the path otherwise.
#[pyfunction]
#[pyo3(signature = (report, family, out, *, force=false))]
fn campaign_write<'py>(
    py: Python<'py>,
    report: &Bound<'py, PyAny>,
    family: &Bound<'py, PyAny>,
    out: std::path::PathBuf,
    force: bool,
) -> PyResult<()> {
    let report = report_from_py(py, "report", report)?;
    let family: Family = from_py(py, "family", family)?;
    guarded(py, || {
        let sampler = sampler_of(py, &family)?;
        let described = sampler.family().describe();
        if described != report.family {
            return Err(raise(
                py,
                "CampaignError",
                format!(
                    "the report is of the family {}, `family` is {described}: the case files \
                     would be of another campaign",
                    report.family
                ),
                &[],
            ));
        }
        let os =
            |e: ava_control::app::OutputError| pyo3::exceptions::PyOSError::new_err(e.to_string());
        let staged = OutputDir::prepare(&out, "campaign", force).map_err(os)?;
        write_campaign(&staged, &sampler, &report).map_err(os)?;
        staged.commit().map_err(os)?;
        Ok(())
    })
}

/// The module `ava_control._native`; `MAX_TIME_STEP` is the largest control period
/// `UnitingController.step` accepts (s).
#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyRobot>()?;
    m.add_class::<PyConstantInertia>()?;
    m.add_class::<PyController>()?;
    m.add_function(wrap_pyfunction!(design_gains_py, m)?)?;
    m.add_function(wrap_pyfunction!(simulate, m)?)?;
    m.add_function(wrap_pyfunction!(campaign_run, m)?)?;
    m.add_function(wrap_pyfunction!(campaign_merge, m)?)?;
    m.add_function(wrap_pyfunction!(campaign_write, m)?)?;
    m.add("MAX_TIME_STEP", MAX_TIME_STEP)?;
    Ok(())
}
