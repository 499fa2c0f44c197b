//! # samplekit
//!
//! The sampling-and-reconstruction subsystem of image synthesis, as a library: low-discrepancy
//! point sets and sequences (Sobol', Halton, Hammersley, lattices, Kronecker), stratified
//! families (jittered, Latin hypercube, correlated multi-jittered, PMJ02), Poisson disk sets,
//! and the metrics that judge them ([`metrics`]: discrepancies, distances, spectra, t-values,
//! integration error), the renderer-facing samplers ([`sampler`]) and reconstruction:
//! filters ([`filter`]), film ([`film`]), the render loop and references ([`render`]), images
//! and resampling ([`image`]) and test scenes with ground truth ([`scene`]). [`simd`] names the
//! instruction-set level in use (`SAMPLEKIT_ISA`); every level gives the same results.
//!
//! Design rules:
//! * a sample is a pure function of `(index, dimension, seed)`; bulk generation is a fast loop
//!   over that same function, parallel with rayon, bit-identical on any number of threads;
//! * randomization is a value ([`lowdiscrepancy::Scramble`]), not a branch copied per generator;
//! * errors are values ([`Error`]); nothing a user can reach panics;
//! * point sets are `f64`.
//!
//! The entry point for "give me n points of pattern P in d dimensions" is
//! [`points::generate`]; [`points::patterns`] lists every pattern with its options.
//!
//! ## Quick start: a pixel loop
//!
//! A renderer asks a [`sampler::Sampler`] for each sample's dimensions and weights its
//! radiance by a reconstruction [`filter::Filter`] (pbrt-v4's importance-sampled filter: the
//! film position is drawn from the filter, each sample stays in its pixel with weight f/p):
//!
//! ```
//! use samplekit::filter::Filter;
//! use samplekit::sampler::{sampler, Sampler, SamplerRequest};
//! use samplekit::Options;
//!
//! let (w, h) = (32u32, 24u32);
//! let mut s = sampler(&SamplerRequest::new("zsobol", 16).resolution([w, h]).seed(1))?;
//! let filter = Filter::new("gaussian", &Options::new())?;
//! // the scene: a radiance at a film position, using two more dimensions (a lens, a light...)
//! let radiance = |x: f64, y: f64, u: [f32; 2]| 0.5 + 0.5 * (x * y / 40.0).sin() * u[0] as f64;
//! let mut image = vec![0.0f64; (w * h) as usize];
//! for y in 0..h {
//!     for x in 0..w {
//!         let (mut sum, mut weights) = (0.0, 0.0);
//!         for i in 0..s.samples_per_pixel() {
//!             s.start_pixel_sample([x, y], i, 2)?; // dimensions 2, 3, ... follow the film's 0-1
//!             let [u, v] = s.get_pixel_2d();
//!             let f = filter.sample([u as f64, v as f64]); // offset from the pixel centre, f/p
//!             let (px, py) = (x as f64 + 0.5 + f.offset[0], y as f64 + 0.5 + f.offset[1]);
//!             sum += f.weight * radiance(px, py, s.get_2d());
//!             weights += f.weight;
//!         }
//!         image[(y * w + x) as usize] = sum / weights;
//!     }
//! }
//! assert!(image.iter().all(|v| v.is_finite()));
//! # Ok::<(), samplekit::Error>(())
//! ```
//!
//! [`film::Film`] does the same accumulation for a whole image in parallel tiles (and the
//! splat mode, where every sample reaches each pixel in its filter's footprint);
//! `examples/zoneplate.rs` renders the zone plate through it and writes a PGM image.

// every public item a user can reach is documented (clippy and rustdoc run with -D warnings)
#![warn(missing_docs)]
#![deny(unsafe_op_in_unsafe_fn)]
// The numeric kernels index several arrays with one loop variable: that reads as the
// formula and vectorizes; iterator chains over zipped slices would hide both.
#![allow(clippy::needless_range_loop)]

pub mod cancel;
pub mod error;
pub mod files;
pub mod film;
pub mod filter;
pub mod image;
pub mod lowdiscrepancy;
pub mod math;
pub mod memory;
pub mod metrics;
pub mod options;
pub mod points;
pub mod render;
pub mod sampler;
pub mod scene;
pub mod simd;
pub mod study;
pub mod theory;

pub use error::{Error, Result};

/// The crate README's example, compiled and run as a doctest.
#[doc = include_str!("../README.md")]
#[cfg(doctest)]
pub struct ReadmeDoctests;

/// The most worker threads a caller may ask for (`--threads`, Python's `workers`): far above
/// any useful count, and low enough that their stacks fit any address space.
pub const MAX_THREADS: usize = 1024;

/// `threads` if it is in 1..=[`MAX_THREADS`], or an error naming `name` and the range.
pub fn check_threads(name: &str, threads: i128) -> Result<usize> {
    usize::try_from(threads)
        .ok()
        .filter(|t| (1..=MAX_THREADS).contains(t))
        .ok_or_else(|| Error::range(name, threads, format!("1..={MAX_THREADS}")))
}
pub use options::{Choice, OptionKind, OptionSpec, Options, Value};
pub use points::{generate, patterns, GenerateRequest, PatternInfo, PointSet};
