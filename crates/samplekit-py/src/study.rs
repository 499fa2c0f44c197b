//! The study's spec from a Python dict (the TOML's keys), and its chunks run with the GIL
//! released. The driver (local or Dask) is python/samplekit/study.py.

use crate::{options_from_dict, to_py_err};
use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyInt, PyList, PyString, PyTuple};
use samplekit::study::{self, Spec};
use samplekit::{points, Choice, Error};

const KEYS: &[&str] = &[
    "patterns",
    "dims",
    "log2_n",
    "n",
    "seeds",
    "integrands",
    "metrics",
    "chunk_size",
];

fn ints(key: &str, v: &Bound<'_, PyAny>, lo: i64) -> PyResult<Vec<i64>> {
    let bad = || {
        PyTypeError::new_err(format!(
            "{key} must be an integer or a list of integers, got {v}"
        ))
    };
    let one = |x: &Bound<'_, PyAny>| -> PyResult<i64> {
        if x.is_instance_of::<PyBool>() {
            return Err(bad());
        }
        x.call_method0("__index__")
            .and_then(|i| i.extract())
            .map_err(|_| bad())
    };
    let list = if v.is_instance_of::<PyList>() || v.is_instance_of::<PyTuple>() {
        v.try_iter()?
            .map(|x| one(&x?))
            .collect::<PyResult<Vec<i64>>>()?
    } else {
        vec![one(v)?]
    };
    if let Some(x) = list.iter().find(|&&x| x < lo) {
        return Err(PyValueError::new_err(format!(
            "{key}: {x} is out of range: at least {lo}"
        )));
    }
    Ok(list)
}

fn names(key: &str, v: &Bound<'_, PyAny>) -> PyResult<Vec<String>> {
    let err = || PyTypeError::new_err(format!("{key} must be a list of names, got {v}"));
    if v.is_instance_of::<PyString>() {
        return Ok(vec![v.extract()?]);
    }
    v.try_iter()
        .map_err(|_| err())?
        .map(|x| x?.extract::<String>().map_err(|_| err()))
        .collect()
}

fn pattern(item: &Bound<'_, PyAny>) -> PyResult<Choice> {
    if let Ok(name) = item.extract::<String>() {
        points::pattern(&name).map_err(to_py_err)?;
        return Ok(Choice::plain(&name));
    }
    let d = item.downcast::<PyDict>().map_err(|_| {
        PyTypeError::new_err(format!(
            "a pattern is a name or a dict with a 'name', got {item}"
        ))
    })?;
    let name: String = d
        .get_item("name")?
        .ok_or_else(|| PyValueError::new_err(format!("a pattern dict needs a 'name', got {item}")))?
        .extract()?;
    let info = points::pattern(&name).map_err(to_py_err)?;
    let options = d.copy()?;
    options.del_item("name")?;
    Ok(Choice::with_options(
        info.name,
        options_from_dict(info, &options)?,
    ))
}

/// A study's spec from a dict with the keys of the TOML description.
fn spec_of(d: &Bound<'_, PyDict>) -> PyResult<Spec> {
    for (k, _) in d.iter() {
        let key: String = k.extract()?;
        if !KEYS.contains(&key.as_str()) {
            return Err(to_py_err(Error::unknown("study key", &key, KEYS)));
        }
    }
    let get = |k: &str| d.get_item(k);
    let patterns = match get("patterns")? {
        None => {
            return Err(PyValueError::new_err(
                "patterns is missing: a list of pattern names or dicts",
            ))
        }
        Some(p) if p.is_instance_of::<PyString>() || p.is_instance_of::<PyDict>() => {
            vec![pattern(&p)?]
        }
        Some(p) => p
            .try_iter()?
            .map(|x| pattern(&x?))
            .collect::<PyResult<_>>()?,
    };
    let dims = match get("dims")? {
        None => vec![2],
        Some(v) => ints("dims", &v, 1)?
            .into_iter()
            .map(|x| x as usize)
            .collect(),
    };
    let sizes: Vec<u64> = match (get("log2_n")?, get("n")?) {
        (Some(_), Some(_)) => {
            return Err(PyValueError::new_err(
                "give log2_n = [a, b] or n = [...], not both",
            ))
        }
        (None, None) => {
            return Err(PyValueError::new_err(
                "a study needs log2_n = [a, b] or n = [...]",
            ))
        }
        (Some(v), None) => match ints("log2_n", &v, 0)?[..] {
            [a, b] if a <= b && b <= 24 => (a..=b).map(|m| 1u64 << m).collect(),
            ref other => {
                return Err(PyValueError::new_err(format!(
                    "log2_n = {other:?} is out of range: [a, b] with 0 <= a <= b <= 24"
                )))
            }
        },
        (None, Some(v)) => ints("n", &v, 1)?.into_iter().map(|x| x as u64).collect(),
    };
    let seeds: Vec<u64> = match get("seeds")? {
        None => (0..16).collect(),
        Some(v) if v.is_instance_of::<PyInt>() && !v.is_instance_of::<PyBool>() => {
            let k: i64 = v.extract()?;
            if !(1..=100_000).contains(&k) {
                return Err(PyValueError::new_err(format!(
                    "seeds = {k} is out of range: a count 1..=100000 or a list"
                )));
            }
            (0..k as u64).collect()
        }
        Some(v) => ints("seeds", &v, 0)?
            .into_iter()
            .map(|x| x as u64)
            .collect(),
    };
    let list =
        |k: &str| -> PyResult<Vec<String>> { get(k)?.map_or(Ok(Vec::new()), |v| names(k, &v)) };
    let chunk_size = match get("chunk_size")? {
        None => 0,
        Some(v) => match ints("chunk_size", &v, 0)?[..] {
            [c] => c as usize,
            _ => return Err(PyTypeError::new_err("chunk_size must be an integer")),
        },
    };
    let spec = Spec {
        patterns,
        dims,
        sizes,
        seeds,
        integrands: list("integrands")?,
        metrics: list("metrics")?,
        chunk_size,
    };
    spec.validate().map_err(to_py_err)?;
    Ok(spec)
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
    /// The rows of chunk k as CSV lines (no header).
    fn run_chunk(&self, py: Python<'_>, k: u64) -> PyResult<String> {
        py.allow_threads(|| study::run_chunk(&self.inner, k))
            .map_err(to_py_err)
    }
    /// The rows of chunk k recording that it could not run (`message` in every task).
    fn failed_chunk(&self, k: u64, message: &str) -> PyResult<String> {
        study::failed_chunk(&self.inner, k, message).map_err(to_py_err)
    }
    /// The task indices of CSV rows, checked against this study.
    fn row_tasks(&self, py: Python<'_>, text: &str) -> PyResult<Vec<u64>> {
        let rows = py
            .allow_threads(|| study::parse_rows(&self.inner, text))
            .map_err(to_py_err)?;
        Ok(rows.iter().map(|r| r.task).collect())
    }
    /// (all rows in task order as CSV text with the header, the summary CSV text, the
    /// number of tasks with no row); a task stored twice raises ValueError.
    fn merge(&self, py: Python<'_>, text: &str) -> PyResult<(String, String, u64)> {
        let m = py
            .allow_threads(|| study::merge(&self.inner, text))
            .map_err(to_py_err)?;
        Ok((m.csv, study::summary_csv(&m.summary), m.missing))
    }
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyStudySpec>()?;
    m.add("STUDY_METRICS", study::metric_names())?;
    Ok(())
}
