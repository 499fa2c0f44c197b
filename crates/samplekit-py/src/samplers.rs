//! Bindings of `samplekit::sampler` and the blue-noise textures.

use crate::{option_dicts, options_for, to_py_err};
use numpy::{IntoPyArray, PyArray2, PyArray4, PyArrayMethods};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use samplekit::points::blue_noise;
use samplekit::sampler::{self, SamplerRequest};

/// render_samples(sampler, width, height, spp, dims, seed, options, memory_limit)
/// -> float32 array (height, width, spp', dims) with spp' the effective spp
#[pyfunction]
#[allow(clippy::too_many_arguments)]
fn render_samples<'py>(
    py: Python<'py>,
    name: &str,
    width: u32,
    height: u32,
    spp: u32,
    dims: u32,
    seed: u64,
    options: &Bound<'py, PyDict>,
    memory_limit: u64,
) -> PyResult<Bound<'py, PyArray4<f32>>> {
    let info = sampler::sampler_info(name).map_err(to_py_err)?;
    let options = options_for(&format!("sampler '{}'", info.name), info.options, options)?;
    let eff = sampler::effective_spp(info, spp).map_err(to_py_err)?;
    let req = SamplerRequest::new(info.name, spp)
        .resolution([width, height])
        .seed(seed)
        .options(options)
        .round_spp(true);
    let data = crate::released(py, || sampler::render_samples(&req, dims, memory_limit))?;
    data.into_pyarray(py)
        .reshape([height as usize, width as usize, eff as usize, dims as usize])
}

/// effective_spp(sampler, spp) -> the spp the sampler uses
#[pyfunction]
fn effective_spp(name: &str, spp: u32) -> PyResult<u32> {
    let info = sampler::sampler_info(name).map_err(to_py_err)?;
    sampler::effective_spp(info, spp).map_err(to_py_err)
}

/// samplers() -> list of dicts: name, summary, global, power_of_two, options
#[pyfunction]
fn samplers(py: Python<'_>) -> PyResult<Vec<Bound<'_, PyDict>>> {
    let mut out = Vec::new();
    for s in sampler::samplers() {
        let d = PyDict::new(py);
        d.set_item("name", s.name)?;
        d.set_item("summary", s.summary)?;
        d.set_item("kind", if s.global { "global" } else { "pixel" })?;
        d.set_item("power_of_two", s.power_of_two)?;
        let opts = option_dicts(py, s.options)?;
        d.set_item("options", opts)?;
        out.push(d);
    }
    Ok(out)
}

/// blue_noise_texture(size, seed) -> (size, size) float64 thresholds
#[pyfunction]
fn blue_noise_texture(
    py: Python<'_>,
    size: usize,
    seed: u64,
) -> PyResult<Bound<'_, PyArray2<f64>>> {
    let t = crate::metrics::run(py, None, |c| {
        blue_noise::blue_noise_texture_with(size, seed, c)
    })?;
    t.into_pyarray(py).reshape([size, size])
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(render_samples, m)?)?;
    m.add_function(wrap_pyfunction!(effective_spp, m)?)?;
    m.add_function(wrap_pyfunction!(samplers, m)?)?;
    m.add_function(wrap_pyfunction!(blue_noise_texture, m)?)?;
    Ok(())
}
