//! Plain data between Python and mend: JSON values both ways (the robot
//! protocol's dicts, log events), and the ways a user writes a set of true
//! propositions (a set or list of names, or a dict of name -> bool).

use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyInt, PyList, PySet, PyString, PyTuple};
use serde_json::{Map, Number, Value};

/// A JSON value as Python objects (dict, list, str, int, float, bool, None).
pub fn json_to_py<'py>(py: Python<'py>, v: &Value) -> PyResult<Bound<'py, PyAny>> {
    Ok(match v {
        Value::Null => py.None().into_bound(py),
        Value::Bool(b) => PyBool::new(py, *b).to_owned().into_any(),
        Value::Number(n) => match (n.as_i64(), n.as_u64()) {
            (Some(i), _) => i.into_pyobject(py)?.into_any(),
            (None, Some(u)) => u.into_pyobject(py)?.into_any(),
            _ => n.as_f64().unwrap_or(f64::NAN).into_pyobject(py)?.into_any(),
        },
        Value::String(s) => PyString::new(py, s).into_any(),
        Value::Array(a) => {
            let items = a.iter().map(|x| json_to_py(py, x)).collect::<PyResult<Vec<_>>>()?;
            PyList::new(py, items)?.into_any()
        }
        Value::Object(o) => {
            let d = PyDict::new(py);
            for (k, x) in o {
                d.set_item(k, json_to_py(py, x)?)?;
            }
            d.into_any()
        }
    })
}

/// A Python object as JSON: dicts with string keys, lists, tuples, sets
/// (as lists), str, int, float (finite), bool and None; `what` names the
/// value in the error for anything else.
pub fn py_to_json(v: &Bound<'_, PyAny>, what: &str) -> PyResult<Value> {
    if v.is_none() {
        return Ok(Value::Null);
    }
    // bool before int: Python's bool is an int.
    if let Ok(b) = v.cast::<PyBool>() {
        return Ok(Value::Bool(b.is_true()));
    }
    if let Ok(i) = v.cast::<PyInt>() {
        if let Ok(n) = i.extract::<i64>() {
            return Ok(Value::from(n));
        }
        return Err(PyValueError::new_err(format!("{what}: the integer {i} is too large")));
    }
    if let Ok(f) = v.cast::<PyFloat>() {
        let x = f.value();
        return Number::from_f64(x)
            .map(Value::Number)
            .ok_or_else(|| PyValueError::new_err(format!("{what}: {x} is not a finite number")));
    }
    if let Ok(s) = v.cast::<PyString>() {
        return Ok(Value::String(s.extract::<String>()?));
    }
    if let Ok(d) = v.cast::<PyDict>() {
        let mut map = Map::new();
        for (k, x) in d.iter() {
            let key = k
                .cast::<PyString>()
                .map_err(|_| PyTypeError::new_err(format!("{what}: a dict key is not a string: {k}")))?
                .extract::<String>()?;
            let value = py_to_json(&x, &format!("{what}[{key:?}]"))?;
            map.insert(key, value);
        }
        return Ok(Value::Object(map));
    }
    if v.cast::<PyList>().is_ok() || v.cast::<PyTuple>().is_ok() || v.cast::<PySet>().is_ok() {
        let mut items = Vec::new();
        for (i, x) in v.try_iter()?.enumerate() {
            items.push(py_to_json(&x?, &format!("{what}[{i}]"))?);
        }
        return Ok(Value::Array(items));
    }
    Err(PyTypeError::new_err(format!(
        "{what}: expected JSON-like data (dict, list, str, number, bool, None), got {}",
        v.get_type().name()?
    )))
}

/// The true propositions of `v`: a set, list or tuple of names, or a dict
/// from names to bools (a name mapped to false is left out).
pub fn true_names(v: &Bound<'_, PyAny>, what: &str) -> PyResult<Vec<String>> {
    if let Ok(d) = v.cast::<PyDict>() {
        let mut out = Vec::new();
        for (k, x) in d.iter() {
            let name: String = k
                .extract()
                .map_err(|_| PyTypeError::new_err(format!("{what}: a key is not a proposition name: {k}")))?;
            let value = x
                .extract::<bool>()
                .map_err(|_| PyTypeError::new_err(format!("{what}[{name:?}]: expected True or False, got {x}")))?;
            if value {
                out.push(name);
            }
        }
        return Ok(out);
    }
    if v.cast::<PyString>().is_ok() {
        return Err(PyTypeError::new_err(format!(
            "{what}: expected a set or list of proposition names, or a dict name -> bool, got the string {v}"
        )));
    }
    let mut out = Vec::new();
    let items = v.try_iter().map_err(|_| {
        PyTypeError::new_err(format!("{what}: expected a set or list of proposition names, or a dict name -> bool"))
    })?;
    for x in items {
        let x = x?;
        out.push(
            x.extract::<String>()
                .map_err(|_| PyTypeError::new_err(format!("{what}: expected proposition names (str), got {x}")))?,
        );
    }
    Ok(out)
}
