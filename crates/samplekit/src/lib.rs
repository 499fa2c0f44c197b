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
