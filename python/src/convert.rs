//! Values between the library and Python: JSON records to dicts, dicts to JSON (scene
//! tables), the CLI's CSV tables to dicts of numpy columns, and the long call run off
//! the interpreter with Ctrl-C checked.

use granlat::io::Csv;
use numpy::PyArray1;
use pyo3::exceptions::{
    PyFileNotFoundError, PyOSError, PyPermissionError, PyRuntimeError, PyValueError,
};
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyInt, PyList, PyString, PyTuple};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::RecvTimeoutError;
use std::sync::Arc;
use std::time::Duration;

/// How often a long call checks for Ctrl-C.
const POLL: Duration = Duration::from_millis(20);

/// A failed read of `path` as Python's own class for it: `FileNotFoundError`,
/// `PermissionError`, else `OSError` — (errno, message, path), as `open` raises them.
pub fn os_error(path: &std::path::Path, e: std::io::Error) -> PyErr {
    let args = (
        e.raw_os_error().unwrap_or(0),
        e.to_string(),
        path.display().to_string(),
    );
    match e.kind() {
        std::io::ErrorKind::NotFound => PyFileNotFoundError::new_err(args),
        std::io::ErrorKind::PermissionDenied => PyPermissionError::new_err(args),
        _ => PyOSError::new_err(args),
    }
}

/// `FileNotFoundError` for an input path that is not there (before the library reads
/// it, so Python users get the class they expect rather than the library's message).
pub fn existing(path: &std::path::Path) -> PyResult<()> {
    match std::fs::metadata(path) {
        Ok(_) => Ok(()),
        Err(e) => Err(os_error(path, e)),
    }
}

/// A one-line message of the library as Python's `ValueError`.
pub fn value_error(e: impl std::fmt::Display) -> PyErr {
    PyValueError::new_err(e.to_string())
}

/// A library error with its remedy and options in Python's words ([`WORDS`]) as a
/// ValueError.
pub fn remedied(e: impl granlat::remedy::Remedied) -> PyErr {
    PyValueError::new_err(e.said(&WORDS))
}

/// The Python package's words for the library's remedies and options: its keywords
/// (an option is its keyword as the library names it).
pub const WORDS: granlat::remedy::Words = granlat::remedy::Words {
    remedy: remedy_words,
    option: str::to_string,
};

/// A library remedy ([`granlat::remedy`]) in the Python package's words: its keywords.
fn remedy_words(r: &granlat::remedy::Remedy) -> String {
    use granlat::remedy::Remedy;
    match r {
        Remedy::NewOutputOrOverwrite => {
            "give out= a new folder, or overwrite=True to replace it".into()
        }
        Remedy::OwnOutput => "give out= a folder of its own".into(),
        Remedy::OutputFolder => "give out= a folder".into(),
        Remedy::ContinueEndOrRestart => {
            "give resume=True to continue it, or overwrite=True to start again".into()
        }
        Remedy::Continue => "resume=True continues it from its last checkpoint".into(),
        Remedy::StartAfresh => {
            "there is no interrupted run here to continue: call without resume=True to start".into()
        }
        Remedy::DeleteAndStartAfresh => "delete it and call without resume=True".into(),
        Remedy::FreeBoundary => {
            "track these frames with boundary=\"free\" (the largest block of sites the frames show)"
                .into()
        }
        Remedy::MapColumn(role) => format!("map the column by columns={{\"{role}\": NAME}}"),
        Remedy::RadiusColumn => "name the dump's radius column: radius_column=NAME".into(),
    }
}

/// A serializable record (a summary.json, fit.json) as Python values: objects to dicts,
/// arrays to lists, numbers to int or float.
pub fn record<'py, T: serde::Serialize>(py: Python<'py>, v: &T) -> PyResult<Bound<'py, PyAny>> {
    let value = serde_json::to_value(v).map_err(|e| PyRuntimeError::new_err(e.to_string()))?;
    json(py, &value)
}

/// A JSON value as Python values.
pub fn json<'py>(py: Python<'py>, v: &serde_json::Value) -> PyResult<Bound<'py, PyAny>> {
    use serde_json::Value;
    Ok(match v {
        Value::Null => py.None().into_bound(py),
        Value::Bool(b) => PyBool::new(py, *b).to_owned().into_any(),
        Value::Number(n) => match (n.as_i64(), n.as_u64()) {
            (Some(i), _) => i.into_pyobject(py)?.into_any(),
            (None, Some(u)) => u.into_pyobject(py)?.into_any(),
            _ => PyFloat::new(py, n.as_f64().unwrap_or(f64::NAN)).into_any(),
        },
        Value::String(s) => PyString::new(py, s).into_any(),
        Value::Array(a) => {
            let items = a
                .iter()
                .map(|x| json(py, x))
                .collect::<PyResult<Vec<_>>>()?;
            PyList::new(py, items)?.into_any()
        }
        Value::Object(m) => {
            let d = PyDict::new(py);
            for (k, x) in m {
                d.set_item(k, json(py, x)?)?;
            }
            d.into_any()
        }
    })
}

/// Python values (a scene's tables: dicts of str, int, float, bool, lists) as JSON;
/// `at` names the key for the message of a value that has no TOML form.
pub fn to_json(v: &Bound<'_, PyAny>, at: &str) -> PyResult<serde_json::Value> {
    use serde_json::Value;
    if v.is_instance_of::<PyBool>() {
        return Ok(Value::Bool(v.extract()?));
    }
    if v.is_instance_of::<PyInt>() {
        let i: i64 = v
            .extract()
            .map_err(|_| value_error(format!("{at}: an integer beyond 64 bits")))?;
        return Ok(Value::from(i));
    }
    if v.is_instance_of::<PyFloat>() {
        let x: f64 = v.extract()?;
        return serde_json::Number::from_f64(x)
            .map(Value::Number)
            .ok_or_else(|| value_error(format!("{at} = {x}: give a finite number")));
    }
    if v.is_instance_of::<PyString>() {
        return Ok(Value::String(v.extract()?));
    }
    if let Ok(d) = v.cast::<PyDict>() {
        let mut m = serde_json::Map::new();
        for (k, x) in d.iter() {
            let key: String = k
                .extract()
                .map_err(|_| value_error(format!("{at}: keys must be strings")))?;
            let inner = if at.is_empty() {
                key.clone()
            } else {
                format!("{at}.{key}")
            };
            m.insert(key, to_json(&x, &inner)?);
        }
        return Ok(Value::Object(m));
    }
    if v.is_instance_of::<PyList>() || v.is_instance_of::<PyTuple>() {
        let items = v
            .try_iter()?
            .enumerate()
            .map(|(i, x)| to_json(&x?, &format!("{at}[{i}]")))
            .collect::<PyResult<Vec<_>>>()?;
        return Ok(Value::Array(items));
    }
    // numpy scalars and arrays as the Python values they hold (`tolist`): np.int64(8) is
    // the integer 8, np.bool_ a bool, np.float32 a float, an array a list.
    if v.hasattr("dtype")? && v.hasattr("tolist")? {
        let plain = v.call_method0("tolist")?;
        if !plain.hasattr("dtype")? {
            return to_json(&plain, at);
        }
    }
    // Anything else float-like.
    if let Ok(x) = v.extract::<f64>() {
        return to_json(&PyFloat::new(v.py(), x), at);
    }
    Err(value_error(format!(
        "{at}: a {} has no TOML form: give a number, string, bool, list or dict",
        v.get_type().name()?
    )))
}

/// One of the CLI's CSV tables as a dict of numpy columns, by header: a column of
/// integers an int64 array, of numbers a float64 array (an empty cell NaN; a column
/// of empty cells all NaN), of
/// `true`/`false` a bool array, anything else a list of str. The cells are the
/// shortest digits that read back to the same f64, so the arrays hold the CLI's numbers
/// to the bit.
pub fn table<'py>(py: Python<'py>, csv: &Csv) -> PyResult<Bound<'py, PyDict>> {
    let mut lines = csv.as_str().lines();
    let header: Vec<&str> = lines.next().unwrap_or("").split(',').collect();
    let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
    let d = PyDict::new(py);
    for (c, name) in header.iter().enumerate() {
        let cells: Vec<&str> = rows
            .iter()
            .map(|r| r.get(c).copied().unwrap_or(""))
            .collect();
        let ints: Option<Vec<i64>> = cells.iter().map(|s| s.parse().ok()).collect();
        let floats: Option<Vec<f64>> = cells
            .iter()
            .map(|s| {
                if s.is_empty() {
                    Some(f64::NAN)
                } else {
                    s.parse().ok()
                }
            })
            .collect();
        let bools: Option<Vec<bool>> = cells.iter().map(|s| s.parse().ok()).collect();
        let column = if let (Some(v), false) = (ints, cells.is_empty()) {
            PyArray1::from_vec(py, v).into_any()
        } else if let (Some(v), false) = (bools, cells.is_empty()) {
            PyArray1::from_vec(py, v).into_any()
        } else if let Some(v) = floats {
            // (An empty table's columns, and a column of empty cells, are float too.)
            PyArray1::from_vec(py, v).into_any()
        } else {
            PyList::new(py, cells)?.into_any()
        };
        d.set_item(*name, column)?;
    }
    Ok(d)
}

/// Tables keyed by their file's stem (`growth.csv` → `growth`), into `d`.
pub fn tables_into(
    d: &Bound<'_, PyDict>,
    tables: impl IntoIterator<Item = (&'static str, Csv)>,
) -> PyResult<()> {
    for (file, csv) in tables {
        let stem = file.trim_end_matches(".csv");
        d.set_item(stem, table(d.py(), &csv)?)?;
    }
    Ok(())
}

/// Run `work` off the interpreter (the GIL released, other Python threads go on) on a
/// worker thread while this thread checks for signals every 20 ms (and returns as
/// soon as the work ends). On Ctrl-C (or any
/// signal handler that raises) `stop` is set — jobs that can stop (simulate, the DEM)
/// end at their next sample — and the handler's exception (`KeyboardInterrupt`) is
/// raised once the work has returned; its result is then discarded. A panic in the work
/// becomes a `RuntimeError`.
pub fn detached<R, F>(py: Python<'_>, work: F) -> PyResult<R>
where
    R: Send,
    F: FnOnce(Arc<AtomicBool>) -> R + Send,
{
    let stop = Arc::new(AtomicBool::new(false));
    let mut raised: Option<PyErr> = None;
    let joined = py.detach(|| {
        std::thread::scope(|s| {
            let (done, finished) = std::sync::mpsc::channel::<()>();
            let flag = stop.clone();
            let worker = s.spawn(move || {
                let r = work(flag);
                let _ = done.send(());
                r
            });
            // Woken at once when the work ends (or panics: the sender is dropped).
            while let Err(RecvTimeoutError::Timeout) = finished.recv_timeout(POLL) {
                if raised.is_none() {
                    if let Err(e) = Python::attach(|py| py.check_signals()) {
                        raised = Some(e);
                        stop.store(true, Ordering::Relaxed);
                    }
                }
            }
            worker.join()
        })
    });
    if let Some(e) = raised {
        return Err(e);
    }
    joined.map_err(|p| {
        let why = p
            .downcast_ref::<String>()
            .cloned()
            .or_else(|| p.downcast_ref::<&str>().map(|s| s.to_string()))
            .unwrap_or_default();
        PyRuntimeError::new_err(format!("granlat: internal error (a panic): {why}"))
    })
}
