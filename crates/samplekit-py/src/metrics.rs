//! Bindings of `samplekit::metrics`: every call runs on a worker thread with the GIL released
//! while the calling thread polls for signals every 50 ms, so Ctrl-C stops a long computation
//! (through its [`Cancel`] token) and raises KeyboardInterrupt; a panic in the computation is
//! caught on the worker and raised as RuntimeError.

use crate::{option_dicts, options_for, options_from_dict, to_py_err};
use numpy::{
    IntoPyArray, PyArray1, PyArray2, PyArrayMethods, PyReadonlyArray2, PyUntypedArrayMethods,
};
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use samplekit::metrics::registry::{self, Field};
use samplekit::metrics::{
    convergence, distance, integrands::Integrand, l2, nufft, spectrum, tvalue, Cancel, Points,
};
use samplekit::points::{self, GenerateRequest};
use std::collections::HashMap;
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::sync::mpsc::{channel, RecvTimeoutError};
use std::sync::{Arc, Mutex, OnceLock};
use std::time::Duration;

/// Runs `f` as a task of the rayon pool (`threads` workers, or the global pool) while this
/// thread, with the GIL released, waits for its result and polls Python signals (no thread is
/// started per call).
pub(crate) fn run<T: Send>(
    py: Python<'_>,
    threads: Option<usize>,
    f: impl FnOnce(&Cancel) -> samplekit::Result<T> + Send,
) -> PyResult<T> {
    let cancel = Cancel::new();
    let pool = threads.map(pool_of).transpose()?;
    let (tx, rx) = channel();
    // allow_threads needs a Sync receiver
    let rx = std::sync::Mutex::new(rx);
    let recv = |timeout: Option<Duration>| {
        let rx = rx.lock().unwrap_or_else(|e| e.into_inner());
        match timeout {
            Some(t) => rx.recv_timeout(t),
            None => rx.recv().map_err(|_| RecvTimeoutError::Disconnected),
        }
    };
    let cancel = &cancel;
    // a macro, not a closure: each scope infers its own lifetime
    macro_rules! body {
        ($s:expr) => {{
            $s.spawn(move |_| {
                // a panic is caught here, on the worker, and becomes a RuntimeError: it never
                // unwinds through the scope into the interpreter
                let _ = tx.send(catch_unwind(AssertUnwindSafe(|| f(cancel))));
            });
            loop {
                match py.allow_threads(|| recv(Some(Duration::from_millis(50)))) {
                    Ok(Ok(r)) => return r.map_err(to_py_err),
                    Ok(Err(panic)) => return Err(internal_error(&*panic)),
                    Err(RecvTimeoutError::Timeout) => {
                        if let Err(e) = py.check_signals() {
                            cancel.cancel();
                            let _ = py.allow_threads(|| recv(None));
                            return Err(e);
                        }
                    }
                    Err(RecvTimeoutError::Disconnected) => {
                        return Err(PyRuntimeError::new_err(
                            "the metric task ended without a result",
                        ))
                    }
                }
            }
        }};
    }
    match &pool {
        Some(p) => p.in_place_scope(|s| body!(s)),
        None => rayon::in_place_scope(|s| body!(s)),
    }
}

/// The RuntimeError of a panic caught in a computation (a bug: the message says so).
pub(crate) fn internal_error(panic: &(dyn std::any::Any + Send)) -> PyErr {
    let text = panic
        .downcast_ref::<&str>()
        .map(|s| s.to_string())
        .or_else(|| panic.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "no message".into());
    PyRuntimeError::new_err(format!(
        "samplekit internal error (a bug; please report it with the call that raised it): {text}"
    ))
}

/// A rayon pool of `t` threads, built once per size and kept.
fn pool_of(t: usize) -> PyResult<Arc<rayon::ThreadPool>> {
    static POOLS: OnceLock<Mutex<HashMap<usize, Arc<rayon::ThreadPool>>>> = OnceLock::new();
    let mut pools = POOLS
        .get_or_init(Default::default)
        .lock()
        .unwrap_or_else(|e| e.into_inner());
    if let Some(p) = pools.get(&t) {
        return Ok(p.clone());
    }
    let p = Arc::new(
        rayon::ThreadPoolBuilder::new()
            .num_threads(t)
            .build()
            .map_err(|e| PyRuntimeError::new_err(format!("cannot start {t} threads: {e}")))?,
    );
    pools.insert(t, p.clone());
    Ok(p)
}

fn view<'a>(x: &'a PyReadonlyArray2<'_, f64>) -> PyResult<Points<'a>> {
    let shape = x.shape();
    let data = x
        .as_slice()
        .map_err(|_| PyValueError::new_err("points must be a C-contiguous float64 array"))?;
    Points::new(data, shape[0], shape[1]).map_err(to_py_err)
}

/// `workers` threads, or None (the global pool, every core) for -1; the range is the core's.
fn threads(workers: i64) -> PyResult<Option<usize>> {
    if workers == -1 {
        return Ok(None);
    }
    samplekit::check_threads("workers", workers as i128)
        .map(Some)
        .map_err(to_py_err)
}

/// l2_discrepancy(x, kind, algorithm, squared, iterative, workers) -> float
#[pyfunction]
#[pyo3(signature = (x, kind, algorithm, squared, iterative, workers))]
fn l2_discrepancy(
    py: Python<'_>,
    x: PyReadonlyArray2<'_, f64>,
    kind: &str,
    algorithm: &str,
    squared: bool,
    iterative: bool,
    workers: i64,
) -> PyResult<f64> {
    let p = view(&x)?;
    let kind = l2::L2Kind::from_name(kind).map_err(to_py_err)?;
    let alg = l2::Algorithm::from_name(algorithm).map_err(to_py_err)?;
    run(py, threads(workers)?, |c| {
        if iterative {
            l2::l2_iterative(&p, kind, c)
        } else if squared {
            l2::l2_discrepancy_squared(&p, kind, alg, c)
        } else {
            l2::l2_discrepancy(&p, kind, alg, c)
        }
    })
}

/// update_centered(x_new, sample, initial) -> float
#[pyfunction]
fn update_centered(
    x_new: Vec<f64>,
    sample: PyReadonlyArray2<'_, f64>,
    initial: f64,
) -> PyResult<f64> {
    let p = view(&sample)?;
    l2::update_centered(&x_new, &p, initial).map_err(to_py_err)
}

/// metrics() -> list of dicts: name, summary, cost, averages, options
#[pyfunction]
fn metrics(py: Python<'_>) -> PyResult<Vec<Bound<'_, PyDict>>> {
    let mut out = Vec::new();
    for m in registry::metrics() {
        let dct = PyDict::new(py);
        dct.set_item("name", m.name)?;
        dct.set_item("summary", m.summary)?;
        dct.set_item("cost", m.cost)?;
        dct.set_item("averages", m.averages)?;
        let opts = option_dicts(py, m.options)?;
        dct.set_item("options", opts)?;
        out.push(dct);
    }
    Ok(out)
}

/// evaluate_metric(name, sets, options, workers) -> (value, fields dict, text): metric `name`
/// of the registry on a list of (n, d) arrays (the realisations), options checked there
#[pyfunction]
#[pyo3(signature = (name, sets, options, workers))]
fn evaluate_metric<'py>(
    py: Python<'py>,
    name: &str,
    sets: Vec<PyReadonlyArray2<'py, f64>>,
    options: &Bound<'py, PyDict>,
    workers: i64,
) -> PyResult<(f64, Bound<'py, PyDict>, String)> {
    let info = registry::metric(name).map_err(to_py_err)?;
    let options = options_for(&format!("metric '{}'", info.name), info.options, options)?;
    let views = sets.iter().map(view).collect::<PyResult<Vec<_>>>()?;
    let m = run(py, threads(workers)?, |c| {
        registry::evaluate(name, &views, &options, c)
    })?;
    let fields = PyDict::new(py);
    for (k, f) in &m.fields {
        match f {
            Field::Num(x) => fields.set_item(k, x)?,
            Field::Int(i) => fields.set_item(k, i)?,
            Field::Bool(b) => fields.set_item(k, b)?,
            Field::Text(t) => fields.set_item(k, t)?,
            Field::Nums(v) => fields.set_item(k, v.clone().into_pyarray(py))?,
            Field::Absent => fields.set_item(k, py.None())?,
        }
    }
    Ok((m.value, fields, m.text))
}

/// max_min_distance(n, d) -> δ_max of the densest packing
#[pyfunction]
fn max_min_distance(n: usize, d: usize) -> PyResult<f64> {
    distance::max_min_distance(n, d).map_err(to_py_err)
}

/// periodogram(x, axes, size, tolerance) -> (size, size) array indexed [fy + size/2, fx + size/2];
/// exact when tolerance is None, else by the NUFFT
#[pyfunction]
fn periodogram<'py>(
    py: Python<'py>,
    x: PyReadonlyArray2<'py, f64>,
    axes: (usize, usize),
    size: usize,
    tolerance: Option<f64>,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let p = view(&x)?;
    let s = run(py, None, |c| match tolerance {
        None => spectrum::periodogram_2d(&p, axes, size, c),
        Some(t) => nufft::periodogram_2d_nufft(&p, axes, size, t, c),
    })?;
    s.values.into_pyarray(py).reshape([size, size])
}

/// periodogram_1d(x, direction, max_freq) -> array of max_freq + 1 values
#[pyfunction]
fn periodogram_1d<'py>(
    py: Python<'py>,
    x: PyReadonlyArray2<'py, f64>,
    direction: Vec<i64>,
    max_freq: usize,
) -> PyResult<Bound<'py, PyArray1<f64>>> {
    let p = view(&x)?;
    let v = run(py, None, |c| {
        spectrum::periodogram_1d(&p, &direction, max_freq, c)
    })?;
    Ok(v.into_pyarray(py))
}

/// radial(P) -> (frequency, mean, anisotropy_db, count)
#[pyfunction]
#[allow(clippy::type_complexity)]
fn radial(p: PyReadonlyArray2<'_, f64>) -> PyResult<(Vec<f64>, Vec<f64>, Vec<f64>, Vec<usize>)> {
    let shape = p.shape();
    if shape[0] != shape[1] || shape[0] % 2 != 0 || shape[0] < 2 {
        return Err(PyValueError::new_err(format!(
            "a periodogram must be a square array with an even side, got shape {shape:?}"
        )));
    }
    let values = p
        .as_slice()
        .map_err(|_| PyValueError::new_err("periodogram must be C-contiguous"))?
        .to_vec();
    let r = spectrum::radial(&spectrum::Periodogram {
        size: shape[0],
        values,
    });
    Ok((r.frequency, r.mean, r.anisotropy, r.count))
}

/// pcf(x, radii, sigma) -> array (sigma None: a quarter of the mean spacing)
#[pyfunction]
fn pcf<'py>(
    py: Python<'py>,
    x: PyReadonlyArray2<'py, f64>,
    radii: Vec<f64>,
    sigma: Option<f64>,
) -> PyResult<Bound<'py, PyArray1<f64>>> {
    let p = view(&x)?;
    let sigma = sigma.unwrap_or_else(|| samplekit::metrics::pcf::default_sigma(p.n(), p.d()));
    let g = run(py, None, |c| {
        samplekit::metrics::pcf::pcf(&p, &radii, sigma, c)
    })?;
    Ok(g.into_pyarray(py))
}

/// t_value_of_matrices(rows, m) -> int
#[pyfunction]
fn t_value_of_matrices(rows: Vec<Vec<u64>>, m: u32) -> PyResult<u32> {
    tvalue::t_value_of_matrices(&rows, m).map_err(to_py_err)
}

/// sobol_matrices(dims, m) -> list of row masks per dimension
#[pyfunction]
fn sobol_matrices(dims: Vec<usize>, m: u32) -> PyResult<Vec<Vec<u64>>> {
    tvalue::sobol_matrices(&dims, m).map_err(to_py_err)
}

/// integrand_values(name, x) -> f at every row
#[pyfunction]
fn integrand_values<'py>(
    py: Python<'py>,
    name: &str,
    x: PyReadonlyArray2<'py, f64>,
) -> PyResult<Bound<'py, PyArray1<f64>>> {
    let p = view(&x)?;
    let f = Integrand::new(name, p.d()).map_err(to_py_err)?;
    let v: Vec<f64> = crate::released(py, || Ok((0..p.n()).map(|i| f.eval(p.row(i))).collect()))?;
    Ok(v.into_pyarray(py))
}

/// integral(name, d) -> exact integral
#[pyfunction]
fn integral(name: &str, d: usize) -> PyResult<f64> {
    Ok(Integrand::new(name, d).map_err(to_py_err)?.integral())
}

/// convergence(pattern, integrand, d, a, b, seeds, seed, options) -> (n, rmse, slope, slope_se)
#[pyfunction]
#[allow(clippy::too_many_arguments, clippy::type_complexity)]
fn convergence_study(
    py: Python<'_>,
    pattern: &str,
    integrand: &str,
    d: usize,
    a: u32,
    b: u32,
    seeds: usize,
    seed: u64,
    options: &Bound<'_, PyDict>,
) -> PyResult<(Vec<u64>, Vec<f64>, f64, f64)> {
    let info = points::pattern(pattern).map_err(to_py_err)?;
    let options = options_from_dict(info, options)?;
    let f = Integrand::new(integrand, d).map_err(to_py_err)?;
    let req = GenerateRequest::new(info.name, 1, d).options(options);
    let r = run(py, None, |c| {
        convergence::convergence(&req, &f, (a, b), seeds, seed, c)
    })?;
    Ok((r.n, r.rmse, r.slope, r.slope_se))
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(l2_discrepancy, m)?)?;
    m.add_function(wrap_pyfunction!(update_centered, m)?)?;
    m.add_function(wrap_pyfunction!(metrics, m)?)?;
    m.add_function(wrap_pyfunction!(evaluate_metric, m)?)?;
    m.add_function(wrap_pyfunction!(max_min_distance, m)?)?;
    m.add_function(wrap_pyfunction!(periodogram, m)?)?;
    m.add_function(wrap_pyfunction!(periodogram_1d, m)?)?;
    m.add_function(wrap_pyfunction!(radial, m)?)?;
    m.add_function(wrap_pyfunction!(pcf, m)?)?;
    m.add_function(wrap_pyfunction!(t_value_of_matrices, m)?)?;
    m.add_function(wrap_pyfunction!(sobol_matrices, m)?)?;
    m.add_function(wrap_pyfunction!(integrand_values, m)?)?;
    m.add_function(wrap_pyfunction!(integral, m)?)?;
    m.add_function(wrap_pyfunction!(convergence_study, m)?)?;
    m.add("INTEGRANDS", samplekit::metrics::integrands::NAMES.to_vec())?;
    Ok(())
}
