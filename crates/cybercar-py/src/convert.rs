//! Rust data to Python: a [`RunLog`] as plain dicts of numpy arrays (picklable, so results
//! cross process boundaries), and Python scenario dicts to JSON values.

use cybercar_sim::{RunLog, VehicleKind};
use numpy::{IntoPyArray, PyArray1, PyArrayMethods};
use pyo3::prelude::*;
use pyo3::types::{
    PyBool, PyDict, PyFloat, PyInt, PyList, PyMapping, PySequence, PyString, PyTuple,
};

/// An `(n, k)` float64 array from rows (copies once into one contiguous block).
pub fn rows_to_array<'py, const K: usize>(
    py: Python<'py>,
    rows: &[[f64; K]],
) -> PyResult<Bound<'py, PyAny>> {
    let flat: Vec<f64> = rows.iter().flatten().copied().collect();
    let arr = PyArray1::from_vec(py, flat);
    Ok(arr.reshape([rows.len(), K])?.into_any())
}

/// The run as `{"scenario", "vehicle", "time", "channels": {topic: {field: array}},
/// "planned_path", "waypoints", "metrics", "comfort_class", "legs"}` (`comfort_class`: the ISO
/// 2631-1 Annex C labels, `{"unweighted": .., "weighted": ..}`; `legs`: a dict per leg of the
/// planned route with `start_s`, `end_s`, `reverse`, `final_position_error_m`,
/// `final_heading_error_rad`, as `cybercar run --json`); columns move into numpy without a copy.
pub fn runlog_to_dict(py: Python<'_>, log: RunLog) -> PyResult<Bound<'_, PyDict>> {
    let out = PyDict::new(py);
    out.set_item("scenario", &log.scenario)?;
    out.set_item(
        "vehicle",
        match log.vehicle {
            VehicleKind::Car => "car",
            VehicleKind::Agv => "agv",
        },
    )?;
    out.set_item("planned_path", rows_to_array(py, &log.planned_path)?)?;
    out.set_item("waypoints", rows_to_array(py, &log.waypoints)?)?;
    let metrics = PyDict::new(py);
    for (k, v) in &log.metrics {
        metrics.set_item(k, *v)?;
    }
    out.set_item("metrics", metrics)?;
    let classes = PyDict::new(py);
    for (axis, label) in cybercar_sim::iso2631::comfort_classes(&log.metrics) {
        classes.set_item(axis, label)?;
    }
    out.set_item("comfort_class", classes)?;
    let legs = pyo3::types::PyList::empty(py);
    for l in &log.legs {
        let d = PyDict::new(py);
        d.set_item("start_s", l.start_s)?;
        d.set_item("end_s", l.end_s)?;
        d.set_item("reverse", l.reverse)?;
        d.set_item("final_position_error_m", l.final_position_error_m)?;
        d.set_item("final_heading_error_rad", l.final_heading_error_rad)?;
        legs.append(d)?;
    }
    out.set_item("legs", legs)?;
    out.set_item("time", log.time.into_pyarray(py))?;
    let channels = PyDict::new(py);
    for channel in log.channels {
        let fields = PyDict::new(py);
        for (name, column) in channel.fields.into_iter().zip(channel.data) {
            fields.set_item(name, column.into_pyarray(py))?;
        }
        channels.set_item(channel.topic, fields)?;
    }
    out.set_item("channels", channels)?;
    Ok(out)
}

/// A Python value of a scenario dict (dict, list, tuple, str, bool, int, float) as JSON, or a
/// message naming the dotted key that has an unsupported type.
pub fn py_to_json(value: &Bound<'_, PyAny>, at: &str) -> Result<serde_json::Value, String> {
    use serde_json::Value;
    let here = || {
        if at.is_empty() {
            "scenario".to_owned()
        } else {
            at.to_owned()
        }
    };
    if value.is_none() {
        // serde reads null as an absent `Option`; elsewhere it names the field in its error.
        return Ok(Value::Null);
    }
    if value.is_instance_of::<PyBool>() {
        return Ok(Value::Bool(
            value.extract::<bool>().map_err(|e| e.to_string())?,
        ));
    }
    if value.is_instance_of::<PyInt>() {
        if let Ok(i) = value.extract::<i64>() {
            return Ok(Value::from(i));
        }
        if let Ok(u) = value.extract::<u64>() {
            return Ok(Value::from(u));
        }
        return Err(format!("`{}`: integer out of range", here()));
    }
    if value.is_instance_of::<PyFloat>() {
        let f = value.extract::<f64>().map_err(|e| e.to_string())?;
        return serde_json::Number::from_f64(f)
            .map(Value::Number)
            .ok_or_else(|| format!("`{}`: must be finite, got {f}", here()));
    }
    if value.is_instance_of::<PyString>() {
        return Ok(Value::String(
            value.extract::<String>().map_err(|e| e.to_string())?,
        ));
    }
    if let Ok(map) = value.cast::<PyMapping>() {
        let mut out = serde_json::Map::new();
        let items = map.items().map_err(|e| e.to_string())?;
        for item in items.iter() {
            let (k, v) = item
                .extract::<(Bound<'_, PyAny>, Bound<'_, PyAny>)>()
                .map_err(|e| e.to_string())?;
            let key: String = k
                .extract()
                .map_err(|_| format!("`{}`: keys must be strings", here()))?;
            let path = if at.is_empty() {
                key.clone()
            } else {
                format!("{at}.{key}")
            };
            out.insert(key, py_to_json(&v, &path)?);
        }
        return Ok(Value::Object(out));
    }
    if value.is_instance_of::<PyList>() || value.is_instance_of::<PyTuple>() {
        let seq = value.cast::<PySequence>().map_err(|e| e.to_string())?;
        let mut out = Vec::new();
        for (i, item) in seq.try_iter().map_err(|e| e.to_string())?.enumerate() {
            let item = item.map_err(|e| e.to_string())?;
            out.push(py_to_json(&item, &format!("{}[{i}]", here()))?);
        }
        return Ok(Value::Array(out));
    }
    // numpy scalars and anything else float-like.
    if let Ok(f) = value.extract::<f64>() {
        return serde_json::Number::from_f64(f)
            .map(Value::Number)
            .ok_or_else(|| format!("`{}`: must be finite, got {f}", here()));
    }
    let type_name = value
        .get_type()
        .name()
        .map(|n| n.to_string())
        .unwrap_or_else(|_| "?".to_owned());
    Err(format!("`{}`: unsupported type {type_name}", here()))
}

/// A JSON value as the plain Python value (dict, list, str, bool, int, float, None).
pub fn json_to_py<'py>(py: Python<'py>, v: &serde_json::Value) -> PyResult<Bound<'py, PyAny>> {
    use pyo3::IntoPyObjectExt;
    use serde_json::Value;
    Ok(match v {
        Value::Null => py.None().into_bound(py),
        Value::Bool(b) => b.into_bound_py_any(py)?,
        Value::Number(n) => {
            if let Some(i) = n.as_i64() {
                i.into_bound_py_any(py)?
            } else if let Some(u) = n.as_u64() {
                u.into_bound_py_any(py)?
            } else {
                n.as_f64().unwrap_or(f64::NAN).into_bound_py_any(py)?
            }
        }
        Value::String(s) => s.into_bound_py_any(py)?,
        Value::Array(a) => {
            let items = a
                .iter()
                .map(|x| json_to_py(py, x))
                .collect::<PyResult<Vec<_>>>()?;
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

/// A config struct from keyword arguments: each keyword a field of the Rust struct (nested
/// structs and enums as dicts and strings, as in a scenario file); fields left out keep the
/// struct's `Default`. The error names the field.
pub fn config_from_kwargs<T: serde::de::DeserializeOwned>(
    kwargs: Option<&Bound<'_, PyDict>>,
) -> Result<T, String> {
    let mut map = serde_json::Map::new();
    if let Some(kwargs) = kwargs {
        for (k, v) in kwargs.iter() {
            let key = k.extract::<String>().map_err(|e| e.to_string())?;
            let value = py_to_json(&v, &key)?;
            map.insert(key, value);
        }
    }
    serde_json::from_value(serde_json::Value::Object(map)).map_err(|e| e.to_string())
}
