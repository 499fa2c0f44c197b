//! PyO3 bindings: convert Python values to core types, call one core function with the GIL
//! released, convert the result to a NumPy array (no copy). No algorithm lives here.

use numpy::{IntoPyArray, PyArray2, PyArrayMethods};
use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyInt, PyList, PyString, PyTuple};
use samplekit::points::{self, poisson_disk, Extensibility, GenerateRequest};
use samplekit::{Error, Options, Value};
use std::panic::{catch_unwind, AssertUnwindSafe};

mod metrics;
mod render;
mod samplers;
mod study;

/// `f` with the GIL released: its error converted by [`to_py_err`], and a panic in it (a bug)
/// caught and raised as RuntimeError, never unwinding into the interpreter.
pub(crate) fn released<T: Send>(
    py: Python<'_>,
    f: impl FnOnce() -> samplekit::Result<T> + Send,
) -> PyResult<T> {
    py.allow_threads(|| catch_unwind(AssertUnwindSafe(f)))
        .map_err(|p| metrics::internal_error(&*p))?
        .map_err(to_py_err)
}

pub(crate) fn to_py_err(e: Error) -> PyErr {
    match e {
        Error::Type { .. } => PyTypeError::new_err(e.to_string()),
        Error::OutOfMemory { .. } => pyo3::exceptions::PyMemoryError::new_err(e.to_string()),
        _ => PyValueError::new_err(e.to_string()),
    }
}

fn to_value(key: &str, obj: &Bound<'_, PyAny>) -> PyResult<Value> {
    if obj.is_instance_of::<PyBool>() {
        return Ok(Value::Bool(obj.extract()?));
    }
    if obj.is_instance_of::<PyInt>() {
        return obj.extract::<i64>().map(Value::Int).map_err(|_| {
            PyValueError::new_err(format!("{key} = {obj} is out of range: a 64-bit integer"))
        });
    }
    if obj.is_instance_of::<PyFloat>() {
        return Ok(Value::Float(obj.extract()?));
    }
    if obj.is_instance_of::<PyString>() {
        return Ok(Value::Str(obj.extract()?));
    }
    if obj.is_instance_of::<PyList>() || obj.is_instance_of::<PyTuple>() {
        return list_value(key, obj);
    }
    // numpy arrays: as the list of their elements
    if obj.hasattr("ndim")? && obj.getattr("ndim")?.extract::<usize>()? == 1 {
        return list_value(key, &obj.call_method0("tolist")?);
    }
    // numpy scalars and other numbers: ints first, then floats
    if let Ok(i) = obj
        .call_method0("__index__")
        .and_then(|x| x.extract::<i64>())
    {
        return Ok(Value::Int(i));
    }
    if let Ok(x) = obj.extract::<f64>() {
        return Ok(Value::Float(x));
    }
    Err(PyTypeError::new_err(format!(
        "option {key} has an unsupported type {}",
        obj.get_type().name()?
    )))
}

/// A list of integers (IntList) or of numbers with at least one float (FloatList).
fn list_value(key: &str, obj: &Bound<'_, PyAny>) -> PyResult<Value> {
    let (mut ints, mut floats, mut all_int) = (Vec::new(), Vec::new(), true);
    for item in obj.try_iter()? {
        let item = item?;
        if item.is_instance_of::<PyBool>() {
            return Err(PyTypeError::new_err(format!(
                "{key} must be a list of numbers, got an element {item}"
            )));
        }
        if item.is_instance_of::<PyInt>() {
            let i = item.extract::<i64>().map_err(|_| {
                PyValueError::new_err(format!(
                    "{key}: element {item} is out of range: a 64-bit integer"
                ))
            })?;
            ints.push(i);
            floats.push(i as f64);
        } else if item.is_instance_of::<PyFloat>() {
            all_int = false;
            floats.push(item.extract::<f64>()?);
        } else {
            return Err(PyTypeError::new_err(format!(
                "{key} must be a list of numbers, got an element {item}"
            )));
        }
    }
    Ok(if all_int {
        Value::IntList(ints)
    } else {
        Value::FloatList(floats)
    })
}

fn check_count(name: &str, v: i128) -> PyResult<u64> {
    u64::try_from(v).map_err(|_| to_py_err(Error::range(name, v, "0..=2^64-1")))
}

/// A pattern's options from a Python dict, checked against its option list.
pub(crate) fn options_from_dict(
    info: &points::PatternInfo,
    options: &Bound<'_, PyDict>,
) -> PyResult<Options> {
    options_for(&format!("pattern '{}'", info.name), info.options, options)
}

/// Options from a Python dict, checked against `specs`.
pub(crate) fn options_for(
    what: &str,
    specs: &'static [samplekit::OptionSpec],
    options: &Bound<'_, PyDict>,
) -> PyResult<Options> {
    let mut pairs = Vec::new();
    for (k, v) in options.iter() {
        let key: String = k.extract()?;
        let value = to_value(&key, &v)?;
        pairs.push((key, value));
    }
    Options::from_pairs(what, specs, pairs).map_err(to_py_err)
}

/// generate(pattern, n, d, seed, start, options, memory_limit) -> ndarray (n, d) float64
#[pyfunction]
#[pyo3(signature = (pattern, n, d, seed, start, options, memory_limit))]
#[allow(clippy::too_many_arguments)] // Python's keyword arguments, one by one
fn generate<'py>(
    py: Python<'py>,
    pattern: &str,
    n: i128,
    d: i128,
    seed: u64,
    start: i128,
    options: &Bound<'py, PyDict>,
    memory_limit: u64,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let info = points::pattern(pattern).map_err(to_py_err)?;
    let n = check_count("n", n)?;
    let start = check_count("start", start)?;
    let d = usize::try_from(d)
        .ok()
        .filter(|&d| d >= 1)
        .ok_or_else(|| to_py_err(Error::range("d", d, format!("1..={}", info.max_dim))))?;
    let options = options_from_dict(info, options)?;
    let req = GenerateRequest {
        pattern: info.name.to_string(),
        n,
        d,
        seed,
        start,
        options,
        memory_limit,
    };
    let set = metrics::run(py, None, |c| points::generate_with(&req, c, &|_| {}))?;
    set.data.into_pyarray(py).reshape([set.n, set.d])
}

/// poisson_disk(radius, l_bounds, u_bounds, seed, toroidal, ncandidates, surface, maximal,
/// max_points, memory_limit, max_seconds=600) -> ndarray (count, d)
#[pyfunction]
#[allow(clippy::too_many_arguments)]
#[pyo3(signature = (radius, l_bounds, u_bounds, seed, toroidal, ncandidates, surface, maximal, max_points, memory_limit, max_seconds=poisson_disk::DEFAULT_MAX_SECONDS))]
fn poisson<'py>(
    py: Python<'py>,
    radius: f64,
    l_bounds: Vec<f64>,
    u_bounds: Vec<f64>,
    seed: u64,
    toroidal: bool,
    ncandidates: i64,
    surface: bool,
    maximal: bool,
    max_points: Option<i128>,
    memory_limit: u64,
    max_seconds: f64,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let d = l_bounds.len();
    let ncandidates = u32::try_from(ncandidates)
        .map_err(|_| to_py_err(Error::range("ncandidates", ncandidates, "1..=10000")))?;
    let max_points = max_points.map(|m| check_count("n", m)).transpose()?;
    let cfg = poisson_disk::PoissonConfig {
        radius,
        lower: l_bounds,
        upper: u_bounds,
        toroidal,
        ncandidates,
        surface,
        maximal,
        max_points,
        seed,
        memory_limit,
        max_seconds,
    };
    let data = metrics::run(py, None, |c| poisson_disk::poisson_disk_with(&cfg, c))?;
    let rows = data.len().checked_div(d).unwrap_or(0);
    data.into_pyarray(py).reshape([rows, d])
}

/// halton_digit_sums(n, d, start, memory_limit) -> ndarray (n, d): the unscrambled Halton
/// points as scipy computes them (see `points::halton::digit_sum_radical_inverse`)
#[pyfunction]
fn halton_digit_sums<'py>(
    py: Python<'py>,
    n: u64,
    d: usize,
    start: u64,
    memory_limit: u64,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let set = crate::released(py, || {
        points::halton::digit_sum_halton(n, d, start, memory_limit)
    })?;
    set.data.into_pyarray(py).reshape([set.n, set.d])
}

/// patterns() -> list of dicts describing every pattern and its options
#[pyfunction]
fn patterns(py: Python<'_>) -> PyResult<Vec<Bound<'_, PyDict>>> {
    let mut out = Vec::new();
    for p in points::patterns() {
        let dct = PyDict::new(py);
        dct.set_item("name", p.name)?;
        dct.set_item("summary", p.summary)?;
        dct.set_item(
            "kind",
            if p.extensibility == Extensibility::Sequence {
                "sequence"
            } else {
                "set"
            },
        )?;
        dct.set_item("max_dim", p.max_dim)?;
        dct.set_item("counts", p.counts)?;
        let opts = option_dicts(py, p.options)?;
        dct.set_item("options", opts)?;
        out.push(dct);
    }
    Ok(out)
}

/// The listings of `specs` (see [`option_dict`]).
pub(crate) fn option_dicts<'py>(
    py: Python<'py>,
    specs: &[samplekit::OptionSpec],
) -> PyResult<Vec<Bound<'py, PyDict>>> {
    specs.iter().map(|o| option_dict(py, o)).collect()
}

/// An option's listing: name, type, default (None when unset), range, help.
fn option_dict<'py>(py: Python<'py>, o: &samplekit::OptionSpec) -> PyResult<Bound<'py, PyDict>> {
    let od = PyDict::new(py);
    od.set_item("name", o.name)?;
    od.set_item("type", o.kind.describe())?;
    od.set_item("default", (!o.default.is_empty()).then_some(o.default))?;
    od.set_item("range", o.range)?;
    od.set_item("help", o.help)?;
    Ok(od)
}

/// write_file(path, data): `data` written to `path` atomically by the core's writer (a
/// temporary file beside it, fsync, rename; a symbolic link written through; stale temporary
/// files of dead processes removed).
#[pyfunction]
fn write_file(py: Python<'_>, path: std::path::PathBuf, data: &[u8]) -> PyResult<()> {
    released(py, || samplekit::files::atomic_write(&path, data))
}

/// The `samplekit` command (the console script `samplekit._cli:main`): the Rust CLI on `argv`,
/// returning its exit status. It owns the process while it runs (its Ctrl-C handler exits), so it
/// is a program's entry point, not a library call.
#[pyfunction]
fn cli_main(py: Python<'_>, argv: Vec<String>) -> PyResult<u8> {
    py.allow_threads(|| catch_unwind(AssertUnwindSafe(|| samplekit_cli::run(argv))))
        .map_err(|p| metrics::internal_error(&*p))
}

#[pymodule]
fn _samplekit(m: &Bound<'_, PyModule>) -> PyResult<()> {
    // numpy's C API is looked up once, here: looked up lazily by the first array a call
    // returns, it fails (a panic) when a KeyboardInterrupt is pending at that moment
    numpy::PyArray1::<f64>::zeros(m.py(), 0, false);
    m.add_function(wrap_pyfunction!(generate, m)?)?;
    m.add_function(wrap_pyfunction!(write_file, m)?)?;
    m.add_function(wrap_pyfunction!(poisson, m)?)?;
    m.add_function(wrap_pyfunction!(patterns, m)?)?;
    m.add_function(wrap_pyfunction!(halton_digit_sums, m)?)?;
    m.add_function(wrap_pyfunction!(cli_main, m)?)?;
    metrics::register(m)?;
    samplers::register(m)?;
    render::register(m)?;
    study::register(m)?;
    m.add("DEFAULT_MEMORY_LIMIT", points::default_memory_limit())?;
    m.add("MAX_THREADS", samplekit::MAX_THREADS)?;
    m.add(
        "SOBOL_MAX_DIM",
        samplekit::lowdiscrepancy::sobol_matrices::SOBOL_MAX_DIM,
    )?;
    m.add("PRIME_COUNT", samplekit::math::primes::PRIME_COUNT)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
