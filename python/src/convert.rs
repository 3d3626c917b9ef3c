//! Values between Python and the crates: a JSON value (a summary) to Python objects with the
//! same `f64` bits, and a Python value to a TOML value (for `Scenario.set` and sweep specs).

use pyo3::exceptions::PyTypeError;
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyInt, PyList, PyString, PyTuple};
use serde_json::Value as Json;
use toml::Value as Toml;

/// A JSON value as Python: objects become dicts (in key order), numbers keep their exact
/// `f64` or integer value.
pub fn json_to_py(py: Python<'_>, v: &Json) -> PyResult<Py<PyAny>> {
    Ok(match v {
        Json::Null => py.None(),
        Json::Bool(b) => PyBool::new(py, *b).to_owned().into_any().unbind(),
        Json::Number(n) => {
            if let Some(i) = n.as_u64() {
                i.into_pyobject(py)?.into_any().unbind()
            } else if let Some(i) = n.as_i64() {
                i.into_pyobject(py)?.into_any().unbind()
            } else {
                PyFloat::new(py, n.as_f64().unwrap_or(f64::NAN))
                    .into_any()
                    .unbind()
            }
        }
        Json::String(s) => PyString::new(py, s).into_any().unbind(),
        Json::Array(a) => {
            let items = a
                .iter()
                .map(|x| json_to_py(py, x))
                .collect::<PyResult<Vec<_>>>()?;
            PyList::new(py, items)?.into_any().unbind()
        }
        Json::Object(o) => {
            let d = PyDict::new(py);
            for (k, x) in o {
                d.set_item(k, json_to_py(py, x)?)?;
            }
            d.into_any().unbind()
        }
    })
}

/// A Python value as TOML: bool, int, float, str, list or tuple, dict with str keys.
pub fn py_to_toml(v: &Bound<'_, PyAny>) -> PyResult<Toml> {
    if v.is_instance_of::<PyBool>() {
        return Ok(Toml::Boolean(v.extract()?));
    }
    if v.is_instance_of::<PyInt>() {
        return Ok(Toml::Integer(v.extract()?));
    }
    if v.is_instance_of::<PyFloat>() {
        return Ok(Toml::Float(v.extract()?));
    }
    if v.is_instance_of::<PyString>() {
        return Ok(Toml::String(v.extract()?));
    }
    if v.is_instance_of::<PyList>() || v.is_instance_of::<PyTuple>() {
        let mut out = Vec::new();
        for x in v.try_iter()? {
            out.push(py_to_toml(&x?)?);
        }
        return Ok(Toml::Array(out));
    }
    if let Ok(d) = v.cast::<PyDict>() {
        let mut t = toml::Table::new();
        for (k, x) in d.iter() {
            let key: String = k.extract().map_err(|_| {
                PyTypeError::new_err(format!("a TOML table needs str keys, not {k:?}"))
            })?;
            t.insert(key, py_to_toml(&x)?);
        }
        return Ok(Toml::Table(t));
    }
    // numpy scalars and other numbers: through float() or int().
    if let Ok(i) = v.extract::<i64>() {
        return Ok(Toml::Integer(i));
    }
    if let Ok(x) = v.extract::<f64>() {
        return Ok(Toml::Float(x));
    }
    Err(PyTypeError::new_err(format!(
        "cannot write a {} as a TOML value: use bool, int, float, str, list or dict",
        v.get_type().name()?
    )))
}

/// A Python dict as TOML text (a sweep or scenario written as a mapping).
#[pyfunction]
pub fn to_toml(value: &Bound<'_, PyAny>) -> PyResult<String> {
    match py_to_toml(value)? {
        Toml::Table(t) => {
            toml::to_string(&t).map_err(|e| pyo3::exceptions::PyValueError::new_err(e.to_string()))
        }
        _ => Err(PyTypeError::new_err("a TOML document is a dict")),
    }
}
