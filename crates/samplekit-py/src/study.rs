//! The study's spec from a Python dict (the TOML's keys), and its chunks run with the GIL
//! released. The driver (local or Dask) is python/samplekit/study.py.

use crate::to_py_err;
use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyInt, PyList, PyString, PyTuple};
use samplekit::study::{self, Item, Parts, Spec};
use std::collections::BTreeMap;

/// A Python value as a study description item.
fn item(v: &Bound<'_, PyAny>) -> PyResult<Item> {
    if v.is_instance_of::<PyBool>() {
        return Ok(Item::Bool(v.extract()?));
    }
    if v.is_instance_of::<PyInt>() {
        return v
            .extract::<i64>()
            .map(Item::Int)
            .map_err(|_| PyValueError::new_err(format!("{v} is out of range: a 64-bit integer")));
    }
    if v.is_instance_of::<PyFloat>() {
        return Ok(Item::Float(v.extract()?));
    }
    if v.is_instance_of::<PyString>() {
        return Ok(Item::Str(v.extract()?));
    }
    if let Ok(d) = v.downcast::<PyDict>() {
        return Ok(Item::Table(table(d)?));
    }
    if v.is_instance_of::<PyList>() || v.is_instance_of::<PyTuple>() || v.hasattr("ndim")? {
        let list = if v.hasattr("tolist")? {
            v.call_method0("tolist")?
        } else {
            v.clone()
        };
        if !(list.is_instance_of::<PyList>() || list.is_instance_of::<PyTuple>()) {
            return item(&list); // a numpy scalar
        }
        return Ok(Item::List(
            list.try_iter()?
                .map(|x| item(&x?))
                .collect::<PyResult<_>>()?,
        ));
    }
    // other numbers (numpy scalars): integers first, then floats
    if let Ok(i) = v.call_method0("__index__").and_then(|x| x.extract::<i64>()) {
        return Ok(Item::Int(i));
    }
    if let Ok(x) = v.extract::<f64>() {
        return Ok(Item::Float(x));
    }
    Err(PyTypeError::new_err(format!(
        "a study value must be a number, string, list or dict, got {}",
        v.get_type().name()?
    )))
}

fn table(d: &Bound<'_, PyDict>) -> PyResult<Vec<(String, Item)>> {
    d.iter()
        .map(|(k, v)| {
            let key: String = k
                .extract()
                .map_err(|_| PyTypeError::new_err(format!("a study key must be a str, got {k}")))?;
            Ok((key, item(&v)?))
        })
        .collect()
}

/// A study's spec from a dict with the keys of the TOML description (the core's validator).
fn spec_of(d: &Bound<'_, PyDict>) -> PyResult<Spec> {
    Spec::from_items(&table(d)?).map_err(|e| to_py_err(*e.error))
}

fn parts(spec: &Spec, out: &str) -> PyResult<Parts> {
    Parts::open(spec, std::path::Path::new(out)).map_err(to_py_err)
}

/// A validated study.
#[pyclass(name = "StudySpec", module = "samplekit._samplekit", frozen)]
struct PyStudySpec {
    inner: Spec,
}

#[pymethods]
impl PyStudySpec {
    #[new]
    fn new(spec: &Bound<'_, PyDict>) -> PyResult<Self> {
        Ok(PyStudySpec {
            inner: spec_of(spec)?,
        })
    }
    /// The estimated seconds of all tasks on one core (the metrics' registry costs).
    #[getter]
    fn estimated_seconds(&self) -> f64 {
        self.inner.estimated_seconds()
    }
    #[getter]
    fn task_count(&self) -> u64 {
        self.inner.task_count()
    }
    #[getter]
    fn chunk_count(&self) -> u64 {
        self.inner.chunk_count()
    }
    #[getter]
    fn tasks_per_chunk(&self) -> u64 {
        self.inner.tasks_per_chunk()
    }
    /// The canonical description that names the study in a parts directory.
    fn describe(&self) -> String {
        self.inner.describe()
    }
    fn chunk_tasks(&self, k: u64) -> PyResult<Vec<u64>> {
        self.inner.chunk_tasks(k).map_err(to_py_err)
    }
    /// The rows of chunk k as CSV lines (no header), each task timed by this process.
    fn run_chunk(&self, py: Python<'_>, k: u64) -> PyResult<String> {
        let start = std::time::Instant::now();
        let clock = || start.elapsed().as_secs_f64();
        let rows = crate::released(py, || study::run_chunk(&self.inner, k, &clock))?;
        Ok(study::rows_csv(&self.inner, &rows))
    }
    /// The rows of chunk k recording that it could not run (`message` in every task).
    fn failed_chunk(&self, k: u64, message: &str) -> PyResult<String> {
        let rows = study::failed_chunk(&self.inner, k, message).map_err(to_py_err)?;
        Ok(study::rows_csv(&self.inner, &rows))
    }
    /// The chunks stored for output `out` (its `.parts` directory, created or checked to be
    /// this study's), as ({chunk: CSV rows}, [a line per damaged part, removed so its chunk
    /// runs again]).
    #[allow(clippy::type_complexity)] // the Python tuple, spelt out
    fn load_parts(
        &self,
        py: Python<'_>,
        out: &str,
    ) -> PyResult<(BTreeMap<u64, String>, Vec<String>)> {
        let p = parts(&self.inner, out)?;
        let loaded = crate::released(py, || p.load(&self.inner))?;
        let chunks = loaded
            .chunks
            .into_iter()
            .enumerate()
            .filter_map(|(k, r)| Some((k as u64, study::rows_csv(&self.inner, &r?))))
            .collect();
        Ok((chunks, loaded.discarded))
    }
    /// Stores chunk k's CSV rows (checked against this study) for output `out`.
    fn save_part(&self, out: &str, k: u64, text: &str) -> PyResult<()> {
        let rows = study::parse_rows(&self.inner, text).map_err(to_py_err)?;
        parts(&self.inner, out)?
            .save(&self.inner, k, &rows)
            .map_err(to_py_err)
    }
    /// (all rows in task order as CSV text with the header, the summary CSV text, the
    /// number of tasks with no row); a task stored twice raises ValueError.
    fn merge(&self, py: Python<'_>, text: &str) -> PyResult<(String, String, u64)> {
        let m = crate::released(py, || {
            study::merge(&self.inner, study::parse_rows(&self.inner, text)?)
        })?;
        Ok((m.csv, study::summary_csv(&m.summary), m.missing))
    }
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyStudySpec>()?;
    m.add("STUDY_METRICS", study::metric_names())?;
    Ok(())
}
