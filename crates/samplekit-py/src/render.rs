//! Bindings of reconstruction: `Filter`, the film (built-in scenes and Python callables),
//! references and resampling.

use crate::metrics::run;
use crate::{option_dicts, options_for, to_py_err};
use numpy::ndarray::{Array1, Array2};
use numpy::{
    IntoPyArray, PyArray1, PyArray2, PyArrayDyn, PyArrayMethods, PyReadonlyArray1,
    PyReadonlyArray2, PyReadonlyArrayDyn, PyUntypedArrayMethods,
};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use samplekit::film::{Film, Mode};
use samplekit::filter::{self, Filter};
use samplekit::image::{self, resample::Edge, Depth, Image, Space};
use samplekit::render::{self, Reference, Settings};
use samplekit::sampler;
use samplekit::scene::{self, Scene};

/// A reconstruction filter of the core (wrapped by `samplekit.Filter`).
/// A reference image, how it was made (`exact` or `sampled`) and the spp when sampled.
type ReferenceImage<'py> = (Bound<'py, PyArray2<f32>>, &'static str, Option<u32>);
/// Sample positions (n × 2) and their filter weights (n).
type Positions<'py> = (Bound<'py, PyArray2<f64>>, Bound<'py, PyArray1<f64>>);

#[pyclass(name = "Filter", module = "samplekit._samplekit", frozen)]
pub struct PyFilter {
    pub inner: Filter,
}

#[pymethods]
impl PyFilter {
    #[new]
    fn new(name: &str, params: &Bound<'_, PyDict>) -> PyResult<Self> {
        let info = filter::filter_info(name).map_err(to_py_err)?;
        let options = options_for(&format!("filter '{}'", info.name), info.options, params)?;
        Ok(PyFilter {
            inner: Filter::new(info.name, &options).map_err(to_py_err)?,
        })
    }
    #[getter]
    fn name(&self) -> &'static str {
        self.inner.name()
    }
    #[getter]
    fn radius(&self) -> f64 {
        self.inner.radius()
    }
    #[getter]
    fn integral(&self) -> f64 {
        self.inner.integral()
    }
    #[getter]
    fn integral_1d(&self) -> f64 {
        self.inner.integral_1d()
    }
    #[getter]
    fn params<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        for (k, v) in self.inner.params() {
            d.set_item(k, v)?;
        }
        Ok(d)
    }
    #[getter]
    fn warnings(&self) -> Vec<String> {
        self.inner.warnings().to_vec()
    }
    /// f(x, y) elementwise over two float64 arrays of the same shape.
    fn evaluate<'py>(
        &self,
        py: Python<'py>,
        x: PyReadonlyArrayDyn<'py, f64>,
        y: PyReadonlyArrayDyn<'py, f64>,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        if x.shape() != y.shape() {
            return Err(PyValueError::new_err("x and y must have the same shape"));
        }
        let xs = x.as_array();
        let ys = y.as_array();
        let out = numpy::ndarray::Zip::from(&xs)
            .and(&ys)
            .map_collect(|&a, &b| self.inner.evaluate(a, b));
        Ok(out.into_pyarray(py))
    }
    /// f₁(x) elementwise.
    fn evaluate_1d<'py>(
        &self,
        py: Python<'py>,
        x: PyReadonlyArrayDyn<'py, f64>,
    ) -> Bound<'py, PyArrayDyn<f64>> {
        x.as_array()
            .mapv(|a| self.inner.evaluate_1d(a))
            .into_pyarray(py)
    }
    /// sample(u: (n, 2) float64) -> (offsets (n, 2), weights (n,))
    fn sample<'py>(
        &self,
        py: Python<'py>,
        u: PyReadonlyArray2<'py, f64>,
    ) -> PyResult<Positions<'py>> {
        let u = u.as_array();
        if u.ncols() != 2 {
            return Err(PyValueError::new_err(format!(
                "u must have shape (n, 2), got (n, {})",
                u.ncols()
            )));
        }
        let n = u.nrows();
        let mut off = Array2::<f64>::zeros((n, 2));
        let mut w = Array1::<f64>::zeros(n);
        for i in 0..n {
            let (a, b) = (u[[i, 0]], u[[i, 1]]);
            if !(0.0..1.0).contains(&a) || !(0.0..1.0).contains(&b) {
                return Err(PyValueError::new_err(format!(
                    "u[{i}] = ({a}, {b}) is out of range: [0, 1)"
                )));
            }
            let s = self.inner.sample([a, b]);
            off[[i, 0]] = s.offset[0];
            off[[i, 1]] = s.offset[1];
            w[i] = s.weight;
        }
        Ok((off.into_pyarray(py), w.into_pyarray(py)))
    }
}

/// A film: the sampler built for a size, spp, filter and mode.
#[pyclass(name = "Film", module = "samplekit._samplekit", frozen)]
pub struct PyFilm {
    inner: Film,
    size: [u32; 2],
}

#[pymethods]
impl PyFilm {
    #[new]
    #[allow(clippy::too_many_arguments)]
    fn new(
        width: u32,
        height: u32,
        spp: u32,
        sampler: &str,
        sampler_options: &Bound<'_, PyDict>,
        seed: u64,
        filter: &PyFilter,
        mode: &str,
        memory_limit: u64,
    ) -> PyResult<Self> {
        let info = sampler::sampler_info(sampler).map_err(to_py_err)?;
        let sampler_options = options_for(
            &format!("sampler '{}'", info.name),
            info.options,
            sampler_options,
        )?;
        let settings = Settings {
            size: [width, height],
            spp,
            sampler: info.name.to_string(),
            sampler_options,
            seed,
            filter: filter.inner.clone(),
            mode: Mode::parse(mode).map_err(to_py_err)?,
            memory_limit,
        };
        Ok(PyFilm {
            inner: render::film(&settings).map_err(to_py_err)?,
            size: [width, height],
        })
    }
    #[getter]
    fn spp(&self) -> u32 {
        self.inner.spp()
    }
    #[getter]
    fn sample_count(&self) -> u64 {
        self.inner.sample_count()
    }
    /// Renders a built-in scene: (height, width) float32, or (height, width, 3) linear RGB
    /// for the path-traced `cornell`.
    fn render<'py>(
        &self,
        py: Python<'py>,
        scene: &str,
        options: &Bound<'py, PyDict>,
    ) -> PyResult<Bound<'py, PyArrayDyn<f32>>> {
        if scene == "cornell" {
            if let Some((key, _)) = options.iter().next() {
                return Err(PyValueError::new_err(format!(
                    "scene 'cornell' has no options, got '{key}'"
                )));
            }
            let cornell = samplekit::scene::cornell::Cornell::new(self.size);
            let img = run(py, None, |cancel| {
                render::render_integrand(&self.inner, &cornell, cancel, &|_| {})
            })?;
            let (h, w) = (img.height as usize, img.width as usize);
            return img.data.into_pyarray(py).reshape(vec![h, w, 3]);
        }
        let scene = scene_of(scene, options, self.size)?;
        let img = run(py, None, |cancel| {
            render::render(&self.inner, &scene, cancel, &|_| {})
        })?;
        let (h, w) = (img.height as usize, img.width as usize);
        img.data.into_pyarray(py).reshape(vec![h, w])
    }
    /// Every sample position (n, 2) and filter weight (n,), in the order `develop` expects.
    fn positions<'py>(&self, py: Python<'py>) -> PyResult<Positions<'py>> {
        let (pos, w) = crate::released(py, || self.inner.positions())?;
        let n = pos.len();
        let flat: Vec<f64> = pos.into_iter().flatten().collect();
        Ok((flat.into_pyarray(py).reshape([n, 2])?, w.into_pyarray(py)))
    }
    /// The image from `positions()` and the scene's values (n,) or (n, channels):
    /// float32 (height, width, channels).
    fn develop<'py>(
        &self,
        py: Python<'py>,
        pos: PyReadonlyArray2<'py, f64>,
        weights: PyReadonlyArray1<'py, f64>,
        values: PyReadonlyArray2<'py, f64>,
    ) -> PyResult<Bound<'py, PyArrayDyn<f32>>> {
        let c = values.shape()[1];
        let pos = pos.as_slice()?;
        let pos: Vec<[f64; 2]> = pos.chunks_exact(2).map(|p| [p[0], p[1]]).collect();
        let w = weights.as_slice()?;
        let v = values.as_slice()?;
        let img = crate::released(py, || self.inner.develop(&pos, w, v, c))?;
        let (h, wd) = (img.height as usize, img.width as usize);
        img.data.into_pyarray(py).reshape(vec![h, wd, c])
    }
}

fn scene_of(name: &str, options: &Bound<'_, PyDict>, size: [u32; 2]) -> PyResult<Scene> {
    let info = scene::scenes()
        .iter()
        .find(|s| s.name == name)
        .ok_or_else(|| {
            let names: Vec<&str> = scene::scenes().iter().map(|s| s.name).collect();
            to_py_err(samplekit::Error::unknown("scene", name, &names))
        })?;
    let options = options_for(&format!("scene '{}'", info.name), info.options, options)?;
    Scene::new(info.name, &options, size).map_err(to_py_err)
}

fn image_2d(py: Python<'_>, img: Image) -> PyResult<Bound<'_, PyArray2<f32>>> {
    let (h, w) = (img.height as usize, img.width as usize);
    img.data.into_pyarray(py).reshape([h, w])
}

/// reference(scene, options, width, height, filter, spp, memory_limit)
/// -> (float32 (height, width), kind "exact"|"sampled", spp or None)
#[pyfunction]
#[allow(clippy::too_many_arguments)]
fn reference<'py>(
    py: Python<'py>,
    scene: &str,
    options: &Bound<'py, PyDict>,
    width: u32,
    height: u32,
    filter: &PyFilter,
    spp: u32,
    memory_limit: u64,
) -> PyResult<ReferenceImage<'py>> {
    let scene = scene_of(scene, options, [width, height])?;
    let (img, kind) = run(py, None, |cancel| {
        render::reference(&scene, &filter.inner, spp, memory_limit, cancel, &|_| {})
    })?;
    let (kind, spp) = match kind {
        Reference::Exact => ("exact", None),
        Reference::Sampled(s) => ("sampled", Some(s)),
    };
    Ok((image_2d(py, img)?, kind, spp))
}

/// cornell_reference() -> float32 (64, 64, 3): the shipped reference of the Cornell box
#[pyfunction]
fn cornell_reference(py: Python<'_>) -> PyResult<Bound<'_, PyArrayDyn<f32>>> {
    let img = samplekit::scene::cornell::reference().map_err(to_py_err)?;
    let (h, w) = (img.height as usize, img.width as usize);
    img.data.into_pyarray(py).reshape(vec![h, w, 3])
}

/// Resampling of an (h, w, c) array of u8/u16 codes or f32 values; the same dtype back.
/// space: "linear" (decode sRGB codes, filter, encode) or "srgb" (stored values).
#[pyfunction]
#[allow(clippy::too_many_arguments)]
fn resample<'py>(
    py: Python<'py>,
    img: &Bound<'py, PyAny>,
    width: u32,
    height: u32,
    filter: &PyFilter,
    space: &str,
    edge: &str,
    alpha: bool,
    memory_limit: u64,
) -> PyResult<Bound<'py, PyAny>> {
    let edge = Edge::parse(edge).map_err(to_py_err)?;
    let space = match space {
        "linear" => Space::Linear,
        "srgb" => Space::Stored,
        _ => {
            return Err(to_py_err(samplekit::Error::unknown(
                "space",
                space,
                &["linear", "srgb"],
            )))
        }
    };
    let f = &filter.inner;
    let args = (width, height, f, edge, space, alpha, memory_limit);
    if let Ok(a) = img.downcast::<numpy::PyArray3<u8>>() {
        let out = resample_array(py, a, Depth::Eight, args)?;
        let bytes: Vec<u8> = out.into_iter().map(|v| v as u8).collect();
        return Ok(bytes
            .into_pyarray(py)
            .reshape([height as usize, width as usize, out_c(a)])?
            .into_any());
    }
    if let Ok(a) = img.downcast::<numpy::PyArray3<u16>>() {
        let out = resample_array(py, a, Depth::Sixteen, args)?;
        return Ok(out
            .into_pyarray(py)
            .reshape([height as usize, width as usize, out_c(a)])?
            .into_any());
    }
    if let Ok(a) = img.downcast::<numpy::PyArray3<f32>>() {
        let a = a.readonly();
        let (h, w, c) = dims3(a.shape())?;
        let data = a.as_slice()?.to_vec();
        let out = crate::released(py, || -> samplekit::Result<Image> {
            let img = Image::from_vec(w, h, c, data)?;
            image::resample::resample(&img, [width, height], f, edge, alpha, memory_limit)
        })?;
        return Ok(out
            .data
            .into_pyarray(py)
            .reshape([height as usize, width as usize, c as usize])?
            .into_any());
    }
    Err(pyo3::exceptions::PyTypeError::new_err(
        "img must be a C-contiguous (h, w, c) array of uint8, uint16 or float32",
    ))
}

type ResampleArgs<'a> = (u32, u32, &'a Filter, Edge, Space, bool, u64);

fn out_c<T: numpy::Element>(a: &Bound<'_, numpy::PyArray3<T>>) -> usize {
    a.shape()[2]
}

/// Resampling of an array of integer codes, the GIL released.
fn resample_array<T: numpy::Element + Copy + Into<u32> + Sync>(
    py: Python<'_>,
    a: &Bound<'_, numpy::PyArray3<T>>,
    depth: Depth,
    (width, height, f, edge, space, alpha, memory_limit): ResampleArgs<'_>,
) -> PyResult<Vec<u16>> {
    let a = a.readonly();
    let (h, w, c) = dims3(a.shape())?;
    let codes = a.as_slice()?;
    crate::released(py, || {
        image::resample::resample_codes(
            codes,
            depth,
            [w, h, c],
            [width, height],
            f,
            edge,
            space,
            alpha,
            memory_limit,
        )
    })
}

fn dims3(shape: &[usize]) -> PyResult<(u32, u32, u32)> {
    let conv = |v: usize, name: &str| {
        u32::try_from(v).map_err(|_| PyValueError::new_err(format!("{name} = {v} is too large")))
    };
    Ok((
        conv(shape[0], "height")?,
        conv(shape[1], "width")?,
        conv(shape[2], "channels")?,
    ))
}

/// filters() -> list of dicts: name, summary, options
#[pyfunction]
fn filters(py: Python<'_>) -> PyResult<Vec<Bound<'_, PyDict>>> {
    listing(
        py,
        filter::filters()
            .iter()
            .map(|f| (f.name, f.summary, f.options)),
    )
}

/// scenes() -> list of dicts: name, summary, options
#[pyfunction]
fn scenes(py: Python<'_>) -> PyResult<Vec<Bound<'_, PyDict>>> {
    listing(py, scene::listing())
}

fn listing<'py>(
    py: Python<'py>,
    items: impl Iterator<Item = (&'static str, &'static str, &'static [samplekit::OptionSpec])>,
) -> PyResult<Vec<Bound<'py, PyDict>>> {
    items
        .map(|(name, summary, options)| {
            let d = PyDict::new(py);
            d.set_item("name", name)?;
            d.set_item("summary", summary)?;
            d.set_item("options", option_dicts(py, options)?)?;
            Ok(d)
        })
        .collect()
}

/// theory(signal, frequency, rate, filter, jitter, seed) -> dict of numbers and arrays
#[pyfunction]
fn theory<'py>(
    py: Python<'py>,
    signal: &str,
    frequency: f64,
    rate: u32,
    filter: &PyFilter,
    jitter: bool,
    seed: u64,
) -> PyResult<Bound<'py, PyDict>> {
    let lab = samplekit::theory::Lab {
        signal: samplekit::theory::Signal::parse(signal).map_err(to_py_err)?,
        frequency,
        rate,
        filter: filter.inner.clone(),
        jitter,
        seed,
    };
    if lab.signal == samplekit::theory::Signal::ZonePlate {
        return theory_2d(py, &lab, filter.inner.name());
    }
    let r = crate::released(py, || samplekit::theory::run(&lab))?;
    let d = PyDict::new(py);
    d.set_item("signal", signal)?;
    d.set_item("frequency", frequency)?;
    d.set_item("rate", rate)?;
    d.set_item("nyquist", rate as f64 / 2.0)?;
    d.set_item("aliased", frequency > rate as f64 / 2.0)?;
    d.set_item("filter", filter.inner.name())?;
    d.set_item("jitter", jitter)?;
    d.set_item("expected_alias", r.expected_alias)?;
    d.set_item("dominant_frequency", r.dominant_frequency)?;
    d.set_item("rmse", r.rmse)?;
    d.set_item("rmse_bandlimited", r.rmse_bandlimited)?;
    d.set_item("alias_power_fraction", r.alias_power_fraction)?;
    d.set_item("sample_t", r.sample_t.into_pyarray(py))?;
    d.set_item("sample_v", r.sample_v.into_pyarray(py))?;
    d.set_item("t", r.dense_t.into_pyarray(py))?;
    d.set_item("original", r.original.into_pyarray(py))?;
    d.set_item("bandlimited", r.bandlimited.into_pyarray(py))?;
    d.set_item("reconstructed", r.reconstructed.into_pyarray(py))?;
    d.set_item("spectrum_freq", r.spectrum_freq.into_pyarray(py))?;
    d.set_item("spectrum", r.spectrum.into_pyarray(py))?;
    d.set_item("reconstruction_spectrum", r.recon_spectrum.into_pyarray(py))?;
    Ok(d)
}

/// The 2D zone-plate lab as a dict: numbers, and images as (M, M) / (2R, 2R) / (R, R) arrays.
fn theory_2d<'py>(
    py: Python<'py>,
    lab: &samplekit::theory::Lab,
    filter: &str,
) -> PyResult<Bound<'py, PyDict>> {
    let r = crate::released(py, || samplekit::theory::run_2d(lab))?;
    let image = |v: Vec<f64>, n: usize| -> PyResult<Bound<'py, numpy::PyArray2<f64>>> {
        v.into_pyarray(py).reshape([n, n])
    };
    let pairs = |v: &[[f64; 2]]| -> PyResult<Bound<'py, numpy::PyArray2<f64>>> {
        let flat: Vec<f64> = v.iter().flatten().copied().collect();
        flat.into_pyarray(py).reshape([v.len(), 2])
    };
    let (m, rate) = (r.dense, r.rate);
    let d = PyDict::new(py);
    d.set_item("signal", "zoneplate")?;
    d.set_item("frequency", lab.frequency)?;
    d.set_item("rate", lab.rate)?;
    d.set_item("nyquist", lab.rate as f64 / 2.0)?;
    d.set_item("aliased", r.nyquist_radius < 0.5)?;
    d.set_item("filter", filter)?;
    d.set_item("jitter", lab.jitter)?;
    d.set_item("nyquist_radius", r.nyquist_radius)?;
    d.set_item("rmse", r.rmse)?;
    d.set_item("rmse_alias_free", r.rmse_alias_free)?;
    d.set_item("rmse_aliased", r.rmse_aliased)?;
    d.set_item("phantom_correlation", r.phantom_correlation)?;
    d.set_item("phantom_centres", pairs(&r.phantom_centres)?)?;
    d.set_item("phantom_phases", r.phantom_phases.into_pyarray(py))?;
    d.set_item("positions", pairs(&r.positions)?)?;
    d.set_item("samples", image(r.samples, rate)?)?;
    d.set_item("original", image(r.original, m)?)?;
    d.set_item("reconstructed", image(r.reconstructed, m)?)?;
    d.set_item("spectrum", image(r.spectrum, 2 * rate)?)?;
    d.set_item("sample_spectrum", image(r.sample_spectrum, 2 * rate)?)?;
    Ok(d)
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(theory, m)?)?;
    m.add_class::<PyFilter>()?;
    m.add_class::<PyFilm>()?;
    m.add_function(wrap_pyfunction!(reference, m)?)?;
    m.add_function(wrap_pyfunction!(cornell_reference, m)?)?;
    m.add_function(wrap_pyfunction!(resample, m)?)?;
    m.add_function(wrap_pyfunction!(filters, m)?)?;
    m.add_function(wrap_pyfunction!(scenes, m)?)?;
    Ok(())
}
