//! `springnet.Scene`: a scene as the command line layers it (the embedded default scene with
//! keys over it, or a scene file), checked when made.

use crate::errors::bad_input;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyInt, PyString};
use springnet::scene::Scene as CoreScene;

/// A scene: the network, the physics and the protocol of a run, in reduced LJ units.
///
/// Scene(**keys) is the embedded default scene (the paper's figure 1(b): size = 128, p = 0.65,
/// tstar = 1e-4, lambda = 0.03, to failure) with `keys` laid over it as command-line flags are.
/// The keys are those of a scene file: size (int, nodes per side L, even >= 4), p (bond
/// probability), tstar (T* = kT / (mu l0^2)), lambda or lambda_ (rupture stretch, l0: bonds
/// break beyond l0 + lambda), unbreakable (bool), erate (engineering strain rate, 1/tau),
/// max_strain (the last strain (Ly - Ly0) / Ly0, dimensionless), equilibrate (tau), dt (tau), damp (Langevin damping time m/gamma, tau), mu
/// (spring constant, energy/l0^2; the unit of stress and of T*), bond_coeff (LAMMPS's K of the
/// scene's spring, E = K (r - r0)^2, energy/l0^2; default mu / 2), break_interval and thermo_interval (tau),
/// break_every and thermo (steps), scheme ("paper" or "fast"), seed (network seed), noise_seed (the
/// thermal-noise seed, 1 ... 900000000; derived from seed when not set), noise ("fast" or "lammps"), until_failure (bool), break_during_equilibration (bool: rupture
/// checks in the equilibration too), threads (int), integrator ("lammps",
/// "gjf", "baoab", "bd"), break_stretch_by_type ({bond type: lambda}), rest_length ("coeffs" or
/// "initial"), protocol ("dynamics" or "aqs": athermal quasi-static, T* = 0 only),
/// aqs_strain_step (strain per step, default 1e-3), fire_force_tolerance (energy/l0, default 1e-4). A key set to None is left unset. Bad keys or values raise ValueError with the
/// command line's message.
#[pyclass(module = "springnet", frozen, eq)]
#[derive(Clone, PartialEq)]
pub struct Scene {
    pub inner: CoreScene,
}

impl Scene {
    /// The scene, validated (errors are ValueError).
    pub fn validated(&self) -> PyResult<springnet::scene::RunConfig> {
        self.inner.validate().map_err(bad_input)
    }
}

/// Python keyword arguments as scene-file keys (`lambda_` is `lambda`; None leaves a key
/// unset).
fn keys_of(keys: Option<&Bound<'_, PyDict>>) -> PyResult<toml::Table> {
    let mut table = toml::Table::new();
    let Some(keys) = keys else {
        return Ok(table);
    };
    for (key, value) in keys.iter() {
        let key: String = key.extract()?;
        let key = if key == "lambda_" {
            "lambda".to_string()
        } else {
            key
        };
        if value.is_none() {
            continue;
        }
        let value = toml_value(&key, &value)?;
        if table.insert(key.clone(), value).is_some() {
            return Err(PyValueError::new_err(
                "springnet.Scene: lambda and lambda_ set the same thing; keep one of them",
            ));
        }
    }
    // As --lambda and --unbreakable on one command line.
    if table.contains_key("lambda") && table.get("unbreakable") == Some(&toml::Value::Boolean(true))
    {
        return Err(PyValueError::new_err(
            "springnet.Scene: lambda and unbreakable = True set the same thing; keep one of them",
        ));
    }
    Ok(table)
}

fn toml_value(key: &str, value: &Bound<'_, PyAny>) -> PyResult<toml::Value> {
    let numpy_bool = value.py().import("numpy")?.getattr("bool_")?;
    if value.is_instance_of::<PyBool>() || value.is_instance(&numpy_bool)? {
        return Ok(toml::Value::Boolean(value.is_truthy()?));
    }
    // Python ints, and numpy's integer scalars (anything with __index__).
    let value = &match value.hasattr("__index__")? && !value.is_instance_of::<PyInt>() {
        true => value
            .py()
            .import("operator")?
            .call_method1("index", (value,))?,
        false => value.clone(),
    };
    if value.is_instance_of::<PyInt>() {
        return Ok(toml::Value::Integer(value.extract().map_err(|_| {
            PyValueError::new_err(format!("springnet.Scene: {key} = {value}: out of range"))
        })?));
    }
    if value.is_instance_of::<PyFloat>() {
        return Ok(toml::Value::Float(value.extract()?));
    }
    if value.is_instance_of::<PyString>() {
        return Ok(toml::Value::String(value.extract()?));
    }
    if let Ok(dict) = value.cast::<PyDict>() {
        let mut table = toml::Table::new();
        for (k, v) in dict.iter() {
            let k = k.str()?.to_string();
            table.insert(k.clone(), toml_value(&format!("{key}.{k}"), &v)?);
        }
        return Ok(toml::Value::Table(table));
    }
    // numpy scalars and other numbers
    if let Ok(v) = value.extract::<f64>() {
        return Ok(toml::Value::Float(v));
    }
    Err(PyValueError::new_err(format!(
        "springnet.Scene: {key} = {}: not a number, string, bool or table",
        value.repr()?
    )))
}

/// A TOML value as a Python object.
fn py_value(py: Python<'_>, value: &toml::Value) -> PyResult<Py<PyAny>> {
    Ok(match value {
        toml::Value::Boolean(b) => b.into_pyobject(py)?.to_owned().into_any().unbind(),
        toml::Value::Integer(i) => i.into_pyobject(py)?.into_any().unbind(),
        toml::Value::Float(f) => f.into_pyobject(py)?.into_any().unbind(),
        toml::Value::String(s) => s.into_pyobject(py)?.into_any().unbind(),
        toml::Value::Table(t) => {
            let d = PyDict::new(py);
            for (k, v) in t {
                d.set_item(k, py_value(py, v)?)?;
            }
            d.into_any().unbind()
        }
        other => other.to_string().into_pyobject(py)?.into_any().unbind(),
    })
}

#[pymethods]
impl Scene {
    #[new]
    #[pyo3(signature = (**keys))]
    fn new(keys: Option<&Bound<'_, PyDict>>) -> PyResult<Scene> {
        let over = CoreScene::from_keys(keys_of(keys)?, "springnet.Scene").map_err(bad_input)?;
        let scene = Scene {
            inner: CoreScene::default_scene().overlay(&over),
        };
        scene.validated()?;
        Ok(scene)
    }

    /// A scene file (TOML), read as `--scene FILE` reads it; errors name the file and line.
    #[staticmethod]
    fn from_toml(path: std::path::PathBuf) -> PyResult<Scene> {
        let scene = Scene {
            inner: CoreScene::from_file(&path).map_err(bad_input)?,
        };
        scene.validated()?;
        Ok(scene)
    }

    /// The scene as a scene file: every key set, so that Scene.from_toml of it is this scene.
    fn to_toml(&self) -> PyResult<String> {
        toml::to_string(&self.inner).map_err(|e| PyValueError::new_err(e.to_string()))
    }

    /// A new scene: these keys laid over this one, as flags over a scene file.
    #[pyo3(signature = (**keys))]
    fn replace(&self, keys: Option<&Bound<'_, PyDict>>) -> PyResult<Scene> {
        let over = CoreScene::from_keys(keys_of(keys)?, "springnet.Scene").map_err(bad_input)?;
        let scene = Scene {
            inner: self.inner.clone().overlay(&over),
        };
        scene.validated()?;
        Ok(scene)
    }

    /// The keys set, as a dict.
    fn as_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let value =
            toml::Value::try_from(&self.inner).map_err(|e| PyValueError::new_err(e.to_string()))?;
        let d = PyDict::new(py);
        if let toml::Value::Table(t) = value {
            for (k, v) in &t {
                d.set_item(k, py_value(py, v)?)?;
            }
        }
        Ok(d)
    }

    /// The validated run configuration, every default filled in (steps, seeds, the integrator),
    /// as a dict; raises ValueError as a run would.
    fn validate<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let cfg = self.validated()?;
        let text = serde_json_text(&cfg)?;
        py.import("json")?.call_method1("loads", (text,))
    }

    /// A scene from the text of a scene file (what pickling a scene stores).
    #[staticmethod]
    fn _from_toml_text(text: &str) -> PyResult<Scene> {
        let scene = Scene {
            inner: CoreScene::from_toml(text, "springnet.Scene").map_err(bad_input)?,
        };
        scene.validated()?;
        Ok(scene)
    }

    /// Pickling (multiprocessing, concurrent.futures): the scene as its scene-file text.
    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<(Bound<'py, PyAny>, (String,))> {
        let rebuild = slf.get_type().getattr("_from_toml_text")?;
        Ok((rebuild, (slf.get().to_toml()?,)))
    }

    fn __repr__(&self) -> PyResult<String> {
        let value =
            toml::Value::try_from(&self.inner).map_err(|e| PyValueError::new_err(e.to_string()))?;
        let items: Vec<String> = match value {
            toml::Value::Table(t) => t.iter().map(|(k, v)| format!("{k}={v}")).collect(),
            _ => Vec::new(),
        };
        Ok(format!("springnet.Scene({})", items.join(", ")))
    }
}

fn serde_json_text<T: serde::Serialize>(value: &T) -> PyResult<String> {
    serde_json::to_string(value).map_err(|e| PyValueError::new_err(e.to_string()))
}
