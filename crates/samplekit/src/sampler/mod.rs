//! The renderer-facing sampler interface (pbrt 4th ed., §8.3): a renderer asks for the sample
//! vector of (pixel, sample index) one dimension at a time.
//!
//! * [`Sampler`] is the stateful interface a renderer holds per thread: `start_pixel_sample`,
//!   then `get_pixel_2d` (the film position inside the pixel: dimensions 0 and 1) and any
//!   number of `get_1d` / `get_2d` calls, which consume dimensions 2, 3, … in order.
//! * Each sampler is a [`StatelessSampler`]: a stateless, `Sync` function of (pixel, sample index,
//!   dimension, seed). [`Cursor`] turns any pattern into a [`Sampler`]; cloning one is an `Arc`
//!   copy, so a sampler per thread costs nothing, and any single sample can be re-rendered
//!   alone with `start_pixel_sample` and comes out bit-identical.
//!
//! Values are f32 in [0, 1) (24 bits of the underlying fixed-point value). Dimensions past
//! what a construction provides (Halton beyond the prime table, Sobol' beyond 21,201) are
//! padded with per-pixel, per-dimension randomly permuted jittered strata, independent of all
//! other dimensions; they never wrap around to reuse a low dimension.

pub mod halton;
pub mod independent;
pub mod lhs;
pub mod padded_sobol;
pub mod pmj02bn;
pub mod sobol;
pub mod stratified;
pub mod zsobol;

use crate::error::{Error, Result};
use crate::math::hash::mix64;
use crate::math::permutation::Permutation;
use crate::options::{OptionKind, OptionSpec, Options};
use rayon::prelude::*;
use std::sync::Arc;

/// Largest number of samples per pixel (2^24).
pub const MAX_SPP: u32 = 1 << 24;
/// Dimensions per [`StatelessSampler::block`].
pub const BLOCK: usize = 8;

/// One sample of one pixel, with the per-sample state its pattern computed once
/// ([`StatelessSampler::key`]: a global index, a pixel hash) so that each dimension costs little.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Sample {
    /// The pixel.
    pub pixel: [u32; 2],
    /// The sample's index in the pixel, 0..spp.
    pub index: u32,
    /// The pattern's per-sample state ([`StatelessSampler::key`]).
    pub key: u64,
}

/// A sampler as a pure function of (pixel, sample index, dimension).
pub trait StatelessSampler: Send + Sync {
    /// Samples per pixel.
    fn spp(&self) -> u32;
    /// The per-sample state of (pixel, index), a pure function of them and the seed.
    fn key(&self, pixel: [u32; 2], index: u32) -> u64;
    /// Dimensions `dim` and `dim + 1` (dim ≥ 2).
    fn sample_2d(&self, s: &Sample, dim: u32) -> [f32; 2];
    /// The film position inside the pixel (dimensions 0 and 1); by default the pair at 0.
    fn pixel_2d(&self, s: &Sample) -> [f32; 2] {
        self.sample_2d(s, 0)
    }
    /// The [`BLOCK`] dimensions of the sampler's block that holds `dim`, into `out`, when the
    /// sampler computes them faster together (the same values as [`StatelessSampler::sample_1d`] one
    /// at a time): returns the block's first dimension, or None when `dim` is in no block.
    /// The cursor of a sampler whose [`StatelessSampler::blocks`] is true fills a block at the first
    /// dimension it lacks and serves the others from it.
    fn block(&self, _s: &Sample, _dim: u32, _out: &mut [f32; BLOCK]) -> Option<u32> {
        None
    }
    /// Whether [`StatelessSampler::block`] can fill.
    fn blocks(&self) -> bool {
        false
    }
    /// Dimension `dim` (≥ 2); by default the first value of the pair at `dim`.
    fn sample_1d(&self, s: &Sample, dim: u32) -> f32 {
        self.sample_2d(s, dim)[0]
    }
    /// The film positions of samples 0..spp of `pixel`, appended to `out`: the same values as
    /// [`StatelessSampler::pixel_2d`] one sample at a time (samplers may share per-pixel work).
    fn pixel_2d_all(&self, pixel: [u32; 2], out: &mut Vec<[f32; 2]>) {
        for i in 0..self.spp() {
            let s = Sample {
                pixel,
                index: i,
                key: self.key(pixel, i),
            };
            out.push(self.pixel_2d(&s));
        }
    }
    /// The samples 0..spp of `pixel`, appended to `out` (samplers may share per-pixel work
    /// between their keys).
    fn samples_all(&self, pixel: [u32; 2], out: &mut Vec<Sample>) {
        out.extend((0..self.spp()).map(|i| sample_of_dyn(self, pixel, i)));
    }
    /// Dimensions `dim` and `dim + 1` (dim ≥ 2) of `samples` into `out`: the same values as
    /// [`StatelessSampler::sample_2d`] one sample at a time. Samplers share per-pixel,
    /// per-dimension work when the samples are of one pixel ([`StatelessSampler::samples_all`]'s,
    /// or any of them in any order); other lists are served one sample at a time.
    fn pairs_all(&self, samples: &[Sample], dim: u32, out: &mut [[f32; 2]]) {
        for (o, s) in out.iter_mut().zip(samples) {
            *o = self.sample_2d(s, dim);
        }
    }
}

/// [`StatelessSampler::pairs_all`] of a sampler with per-pixel work to share: `batch(first,
/// out)` when `shared(first, s)` holds for every sample (they are of one pixel), else each
/// sample's `sample_2d`.
#[inline(always)]
pub(crate) fn pairs_sharing<P: StatelessSampler + ?Sized>(
    pattern: &P,
    samples: &[Sample],
    dim: u32,
    out: &mut [[f32; 2]],
    shared: impl Fn(&Sample, &Sample) -> bool,
    batch: impl FnOnce(&Sample, &mut [[f32; 2]]),
) {
    match samples.first() {
        Some(first) if samples.iter().all(|s| shared(first, s)) => batch(first, out),
        _ => {
            for (o, s) in out.iter_mut().zip(samples) {
                *o = pattern.sample_2d(s, dim);
            }
        }
    }
}

fn sample_of_dyn<P: StatelessSampler + ?Sized>(pattern: &P, pixel: [u32; 2], index: u32) -> Sample {
    Sample {
        pixel,
        index,
        key: pattern.key(pixel, index),
    }
}

/// The [`Sample`] of (pixel, index) for `pattern`.
pub fn sample_of(pattern: &dyn StatelessSampler, pixel: [u32; 2], index: u32) -> Sample {
    sample_of_dyn(pattern, pixel, index)
}

/// A pixel's 64-bit hash, the usual key of per-pixel samplers.
#[inline]
pub(crate) fn pixel_hash(seed: u64, pixel: [u32; 2], salt: u64) -> u64 {
    crate::math::hash::hash3(seed, pixel[0] as u64 | (pixel[1] as u64) << 32, salt)
}

/// A cheap per-dimension hash of a key (one multiply-xorshift round).
#[inline]
pub(crate) fn dim_hash(key: u64, dim: u32) -> u64 {
    mix64(key ^ (dim as u64 + 1).wrapping_mul(0x9e37_79b9_7f4a_7c15))
}

/// The stateful interface of a renderer (pbrt's `Sampler`): start a sample, then read its
/// dimensions in order.
///
/// ```
/// use samplekit::sampler::{sampler, Sampler, SamplerRequest};
///
/// let mut s = sampler(&SamplerRequest::new("zsobol", 16).resolution([64, 64]).seed(1))?;
/// s.start_pixel_sample([3, 2], 0, 2)?;
/// let film = s.get_pixel_2d(); // where in pixel (3, 2): dimensions 0 and 1
/// let lens = s.get_2d(); // dimensions 2 and 3
/// let time = s.get_1d(); // dimension 4
/// assert!(film.iter().chain(&lens).chain([&time]).all(|v| (0.0..1.0).contains(v)));
/// // any sample can be computed again alone, bit for bit
/// s.start_pixel_sample([3, 2], 0, 4)?;
/// assert_eq!(s.get_1d(), time);
/// // a pixel outside the image, a sample past spp and dimensions 0-1 are errors
/// assert!(s.start_pixel_sample([64, 0], 0, 2).is_err());
/// assert!(s.start_pixel_sample([0, 0], 16, 2).is_err());
/// assert!(s.start_pixel_sample([0, 0], 0, 1).is_err());
/// # Ok::<(), samplekit::Error>(())
/// ```
pub trait Sampler: Send {
    /// Samples per pixel: the valid indices of [`Sampler::start_pixel_sample`] are 0..spp.
    fn samples_per_pixel(&self) -> u32;
    /// Starts sample `index` of `pixel`; `get_1d`/`get_2d` continue at `dimension` (at least
    /// 2: dimensions 0 and 1 are the film position, [`Sampler::get_pixel_2d`]). An error when
    /// the pixel lies outside the resolution, `index` ≥ spp or `dimension` < 2; the sampler
    /// is then unchanged.
    fn start_pixel_sample(&mut self, pixel: [u32; 2], index: u32, dimension: u32) -> Result<()>;
    /// The next dimension of the current sample, in [0, 1).
    fn get_1d(&mut self) -> f32;
    /// The next two dimensions of the current sample, in [0, 1)².
    fn get_2d(&mut self) -> [f32; 2];
    /// The film position inside the pixel (dimensions 0 and 1), in [0, 1)²; does not consume
    /// dimensions.
    fn get_pixel_2d(&mut self) -> [f32; 2];
}

/// A [`StatelessSampler`] with a position: the [`Sampler`] a renderer holds. Cloning one is an
/// `Arc` copy: one per thread costs nothing.
#[derive(Clone)]
pub struct Cursor {
    pattern: Arc<dyn StatelessSampler>,
    resolution: [u32; 2],
    sample: Sample,
    dim: u32,
    /// Whether the pattern fills blocks, and the block of dimensions lo..hi of this sample.
    blocks: bool,
    block: [f32; BLOCK],
    lo: u32,
    hi: u32,
}

impl Cursor {
    /// The pattern the cursor reads.
    pub fn pattern(&self) -> &dyn StatelessSampler {
        self.pattern.as_ref()
    }

    /// A cursor over `pattern` for an image of `resolution` pixels, at sample 0 of pixel
    /// (0, 0), dimension 2.
    pub fn new(pattern: Arc<dyn StatelessSampler>, resolution: [u32; 2]) -> Self {
        let sample = sample_of(pattern.as_ref(), [0, 0], 0);
        Cursor {
            blocks: pattern.blocks(),
            pattern,
            resolution,
            sample,
            dim: 2,
            block: [0.0; BLOCK],
            lo: 0,
            hi: 0,
        }
    }

    /// Why `start_pixel_sample(pixel, index, dimension)` is refused.
    #[cold]
    fn refusal(&self, pixel: [u32; 2], index: u32, dimension: u32) -> Error {
        let spp = self.pattern.spp();
        if let Err(e) = check_pixel(pixel, self.resolution) {
            e
        } else if index >= spp {
            Error::range(
                "sample index",
                index,
                format!("0..{spp} (the sampler's spp)"),
            )
        } else {
            Error::range(
                "dimension",
                dimension,
                "at least 2 (dimensions 0 and 1 are the film position, get_pixel_2d)",
            )
        }
    }

    /// Where dimensions dim .. dim + n lie in the block, filling the block that holds `dim`
    /// when it is not held; None when the pattern has no block there or the n dimensions
    /// straddle two blocks.
    #[inline]
    fn block_slot(&mut self, n: u32) -> Option<usize> {
        if !self.blocks {
            return None;
        }
        let d = self.dim;
        if d < self.lo || d + n > self.hi {
            let lo = self.pattern.block(&self.sample, d, &mut self.block)?;
            (self.lo, self.hi) = (lo, lo + BLOCK as u32);
            if d + n > self.hi {
                // a pair straddling two blocks
                return None;
            }
        }
        Some((d - self.lo) as usize)
    }
}

impl Sampler for Cursor {
    fn samples_per_pixel(&self) -> u32 {
        self.pattern.spp()
    }
    #[inline]
    fn start_pixel_sample(&mut self, pixel: [u32; 2], index: u32, dimension: u32) -> Result<()> {
        let spp = self.pattern.spp();
        if pixel[0] >= self.resolution[0]
            || pixel[1] >= self.resolution[1]
            || index >= spp
            || dimension < 2
        {
            return Err(self.refusal(pixel, index, dimension));
        }
        self.sample = sample_of(self.pattern.as_ref(), pixel, index);
        self.dim = dimension;
        (self.lo, self.hi) = (0, 0);
        Ok(())
    }
    fn get_1d(&mut self) -> f32 {
        let v = match self.block_slot(1) {
            Some(o) => self.block[o],
            None => self.pattern.sample_1d(&self.sample, self.dim),
        };
        self.dim += 1;
        v
    }
    fn get_2d(&mut self) -> [f32; 2] {
        let v = match self.block_slot(2) {
            Some(o) => [self.block[o], self.block[o + 1]],
            None => self.pattern.sample_2d(&self.sample, self.dim),
        };
        self.dim += 2;
        v
    }
    fn get_pixel_2d(&mut self) -> [f32; 2] {
        self.pattern.pixel_2d(&self.sample)
    }
}

/// The top 24 bits of a 32-bit fraction as an f32 in [0, 1).
#[inline]
pub(crate) fn to_f32(bits: u32) -> f32 {
    (bits >> 8) as f32 * (1.0 / 16_777_216.0)
}

/// An f64 in [0, 1) as an f32 in [0, 1) (rounded down to 24 bits, never up to 1).
#[inline]
pub(crate) fn f64_to_f32(x: f64) -> f32 {
    // = to_f32 of the 32-bit fraction ⌊x·2³²⌋: ⌊⌊x·2³²⌋/2⁸⌋ = ⌊x·2²⁴⌋, both scalings exact;
    // the clamp keeps x ≥ 1 (never passed) below 1 as the 32-bit path's saturation did
    ((x * 16_777_216.0) as i32).clamp(0, (1 << 24) - 1) as f32 * (1.0 / 16_777_216.0)
}

/// One stratified dimension: stratum `permute(index, spp)` of `spp` strata, permutation and
/// jitter hashed from (pixel key, dimension), the key a [`pixel_hash`] of (seed, pixel)
/// (`jitter=false`: stratum centres). Used by `stratified` and `lhs`, and as the padding of
/// samplers that run out of their construction: independent of every other dimension.
pub(crate) fn stratum_1d(pixel_key: u64, index: u32, dim: u32, spp: u32, jitter: bool) -> f32 {
    stratum_of(dim_hash(pixel_key, dim), index, spp, jitter)
}

/// [`stratum_1d`] given the (pixel key, dimension) hash `h`: shared by a pixel's samples.
#[inline]
pub(crate) fn stratum_of(h: u64, index: u32, spp: u32, jitter: bool) -> f32 {
    stratum_in(&Permutation::new(spp as u64, h), h, index, jitter)
}

/// [`stratum_of`] given the permutation of the `spp` strata for `h` (built once per pixel
/// and dimension by a sampler's batch call).
#[inline]
pub(crate) fn stratum_in(perm: &Permutation, h: u64, index: u32, jitter: bool) -> f32 {
    let spp = perm.len();
    let stratum = perm.apply(index as u64);
    let u = if jitter {
        (mix64(h ^ (index as u64).wrapping_mul(0x9e37_79b9_7f4a_7c15)) >> 40) as f64
            / (1u64 << 24) as f64
    } else {
        0.5
    };
    f64_to_f32((stratum as f64 + u) / spp as f64)
}

/// The padding of dimensions past a construction: a jittered [`stratum_1d`].
pub(crate) fn padded_1d(s: &Sample, dim: u32, spp: u32, seed: u64) -> f32 {
    stratum_1d(
        pixel_hash(seed, s.pixel, 0x7061_6464),
        s.index,
        dim,
        spp,
        true,
    )
}

/// What the constructor of a sampler ([`sampler`], [`build`]) is given.
///
/// ```
/// use samplekit::sampler::{sampler_info, SamplerRequest};
/// use samplekit::Options;
///
/// let scramble = [("scramble".to_string(), "owen".to_string())];
/// let options = Options::from_texts("halton", sampler_info("halton")?.options, &scramble)?;
/// let req = SamplerRequest::new("halton", 16)
///     .resolution([1920, 1080])
///     .seed(7)
///     .options(options);
/// assert_eq!(req.spp_used()?, 16);
/// // zsobol needs a power of two: 10 is an error unless rounding is asked for
/// assert!(SamplerRequest::new("zsobol", 10).spp_used().is_err());
/// assert_eq!(SamplerRequest::new("zsobol", 10).round_spp(true).spp_used()?, 16);
/// # Ok::<(), samplekit::Error>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct SamplerRequest {
    /// The sampler's name ([`samplers`] lists them).
    pub sampler: String,
    /// The image's width and height in pixels, 1..=65536 each.
    pub resolution: [u32; 2],
    /// Samples per pixel, 1..=2^24.
    pub spp: u32,
    /// The seed of every randomization.
    pub seed: u64,
    /// The sampler's options (its [`SamplerInfo::options`]).
    pub options: Options,
    /// Whether a sampler that needs a power-of-two spp may round `spp` up to one; when false,
    /// such an spp is an error. See [`SamplerRequest::spp_used`].
    pub round_spp: bool,
}

impl SamplerRequest {
    /// A request for `spp` samples per pixel of sampler `name`, on a 1×1 image (set the
    /// [`resolution`](SamplerRequest::resolution)), seed 0, no options, no rounding of spp.
    pub fn new(name: &str, spp: u32) -> Self {
        SamplerRequest {
            sampler: name.to_string(),
            resolution: [1, 1],
            spp,
            seed: 0,
            options: Options::new(),
            round_spp: false,
        }
    }
    /// Sets the image's width and height in pixels.
    pub fn resolution(mut self, resolution: [u32; 2]) -> Self {
        self.resolution = resolution;
        self
    }
    /// Sets the seed.
    pub fn seed(mut self, seed: u64) -> Self {
        self.seed = seed;
        self
    }
    /// Sets the options.
    pub fn options(mut self, options: Options) -> Self {
        self.options = options;
        self
    }
    /// Lets a sampler that needs a power-of-two spp round it up (the CLI and Python do, with a
    /// warning).
    pub fn round_spp(mut self, round: bool) -> Self {
        self.round_spp = round;
        self
    }
    /// The spp the sampler will use: `spp`, or the next power of two when the sampler needs
    /// one and [`round_spp`](SamplerRequest::round_spp) allows it; an error for an unknown
    /// sampler, an spp outside 1..=2^24 or one that would have to be rounded.
    pub fn spp_used(&self) -> Result<u32> {
        let info = sampler_info(&self.sampler)?;
        let used = effective_spp(info, self.spp)?;
        if used != self.spp && !self.round_spp {
            return Err(Error::range(
                "spp",
                self.spp,
                format!(
                    "a power of two for sampler '{}' (e.g. {used}; or allow rounding with round_spp)",
                    info.name
                ),
            ));
        }
        Ok(used)
    }
    /// The options read against the sampler's listed specs (unset options have their listed
    /// defaults).
    pub(crate) fn opts(&self) -> Result<crate::options::Resolved<'_>> {
        Ok(self.options.with(sampler_info(&self.sampler)?.options))
    }
}

/// A sampler in the registry.
pub struct SamplerInfo {
    /// The name the registry knows it by.
    pub name: &'static str,
    /// One line on what it is.
    pub summary: &'static str,
    /// Global (one sequence over the image) or per-pixel.
    pub global: bool,
    /// Whether spp must be a power of two (other values are rounded up, with a warning).
    pub power_of_two: bool,
    /// Its options, with their defaults and ranges.
    pub options: &'static [OptionSpec],
    build: fn(&SamplerRequest) -> Result<Arc<dyn StatelessSampler>>,
}

const JITTER: OptionSpec = OptionSpec {
    name: "jitter",
    kind: OptionKind::Bool,
    default: "true",
    range: "true|false",
    help: "jitter inside each stratum (false: stratum centres)",
};
const SCR_HALTON: OptionSpec = OptionSpec {
    name: "scramble",
    kind: OptionKind::Choice(&["none", "permute", "owen"]),
    default: "permute",
    range: "none|permute|owen",
    help: "digit randomization",
};
const SCR_SOBOL: OptionSpec = OptionSpec {
    name: "scramble",
    kind: OptionKind::Choice(&["none", "shift", "owen", "owen-exact"]),
    default: "owen",
    range: "none|shift|owen|owen-exact",
    help: "randomization of dimensions 2 and up (the pixel dimensions stay unscrambled)",
};

static SAMPLERS: &[SamplerInfo] = &[
    SamplerInfo {
        name: "independent",
        summary: "independent uniform values from a counter-based hash",
        global: false,
        power_of_two: false,
        options: &[],
        build: independent::build,
    },
    SamplerInfo {
        name: "stratified",
        summary: "jittered strata per dimension pair, padded by per-pixel permutations (spp = x·y strata)",
        global: false,
        power_of_two: false,
        options: &[JITTER],
        build: stratified::build,
    },
    SamplerInfo {
        name: "lhs",
        summary: "Latin hypercube per pixel: every dimension stratified in spp strata, permuted independently",
        global: false,
        power_of_two: false,
        options: &[JITTER],
        build: lhs::build,
    },
    SamplerInfo {
        name: "halton",
        summary: "global Halton sequence over the image (pixel found by the Chinese remainder theorem)",
        global: true,
        power_of_two: false,
        options: &[SCR_HALTON],
        build: halton::build,
    },
    SamplerInfo {
        name: "sobol",
        summary: "global Sobol' sequence over the image (interval-to-index mapping)",
        global: true,
        power_of_two: true,
        options: &[SCR_SOBOL],
        build: sobol::build,
    },
    SamplerInfo {
        name: "padded-sobol",
        summary: "per-pixel Owen-scrambled (0,2)-sequence, index shuffled per dimension pair",
        global: false,
        power_of_two: true,
        options: &[],
        build: padded_sobol::build,
    },
    SamplerInfo {
        name: "zsobol",
        summary: "Morton-ordered global Sobol' with hashed base-4 digit permutations (Ahmed & Wonka 2020): blue-noise error",
        global: true,
        power_of_two: true,
        options: &[],
        build: zsobol::build,
    },
    SamplerInfo {
        name: "pmj02bn",
        summary: "per-pixel PMJ02 sequences, digitally shifted by void-and-cluster blue-noise textures: blue-noise error",
        global: false,
        power_of_two: true,
        options: &[],
        build: pmj02bn::build,
    },
];

/// Every sampler.
pub fn samplers() -> &'static [SamplerInfo] {
    SAMPLERS
}

/// The sampler called `name`.
pub fn sampler_info(name: &str) -> Result<&'static SamplerInfo> {
    SAMPLERS.iter().find(|s| s.name == name).ok_or_else(|| {
        let names: Vec<&str> = SAMPLERS.iter().map(|s| s.name).collect();
        Error::unknown("sampler", name, &names)
    })
}

/// The spp a sampler will use for a requested `spp`: the next power of two where the sampler
/// needs one (the adapter warns when it differs).
pub fn effective_spp(info: &SamplerInfo, spp: u32) -> Result<u32> {
    if spp == 0 || spp > MAX_SPP {
        return Err(Error::range("spp", spp, format!("1..={MAX_SPP}")));
    }
    Ok(if info.power_of_two {
        spp.next_power_of_two()
    } else {
        spp
    })
}

/// Builds the stateless pattern of a request (checked: resolution 1..=2^16 per axis, spp
/// 1..=2^24 and, unless rounding is allowed, a power of two where the sampler needs one;
/// [`SamplerRequest::spp_used`]).
pub fn build(req: &SamplerRequest) -> Result<Arc<dyn StatelessSampler>> {
    crate::simd::isa()?;
    let info = sampler_info(&req.sampler)?;
    crate::image::check_resolution(req.resolution)?;
    let spp = req.spp_used()?;
    let req = SamplerRequest { spp, ..req.clone() };
    (info.build)(&req)
}

/// The [`Sampler`] a renderer holds for a request (clone it per thread).
///
/// ```
/// use samplekit::sampler::{sampler, Sampler, SamplerRequest};
///
/// let s = sampler(&SamplerRequest::new("pmj02bn", 64).resolution([640, 480]))?;
/// assert_eq!(s.samples_per_pixel(), 64);
/// # Ok::<(), samplekit::Error>(())
/// ```
pub fn sampler(req: &SamplerRequest) -> Result<Cursor> {
    Ok(Cursor::new(build(req)?, req.resolution))
}

/// Checks that `pixel` lies inside `resolution`.
pub fn check_pixel(pixel: [u32; 2], resolution: [u32; 2]) -> Result<()> {
    if pixel[0] >= resolution[0] || pixel[1] >= resolution[1] {
        return Err(Error::range(
            "pixel",
            format!("({}, {})", pixel[0], pixel[1]),
            format!("inside the {}x{} image", resolution[0], resolution[1]),
        ));
    }
    Ok(())
}

/// Every sample of every pixel: `[y][x][sample][dim]` as f32, dims 0–1 from `get_pixel_2d`
/// and the rest from successive `get_2d` calls (a trailing `get_1d` for odd `dims`), computed
/// a pixel and a dimension pair at a time through [`StatelessSampler::samples_all`] and
/// [`StatelessSampler::pairs_all`], or a block at a time through [`StatelessSampler::block`] (the same values).
/// Rows in parallel: the same bits on any number of threads.
pub fn render_samples(req: &SamplerRequest, dims: u32, memory_limit: u64) -> Result<Vec<f32>> {
    let pattern = build(req)?;
    let spp = pattern.spp();
    let [w, h] = req.resolution;
    if dims == 0 {
        return Err(Error::range("dims", 0, "at least 1"));
    }
    let total = w as u128 * h as u128 * spp as u128 * dims as u128;
    crate::memory::check(total * 4, memory_limit)?;
    let row_len = w as usize * spp as usize * dims as usize;
    let mut out: Vec<f32> = crate::memory::try_zeroed(total as usize)?;
    // a row at a time, in parallel
    out.par_chunks_mut(row_len)
        .enumerate()
        .for_each(|(y, row)| fill_row(pattern.as_ref(), [0, y as u32], w, dims, row));
    Ok(out)
}

/// The samples of the `width` pixels of a row from `first` = (x0, y), in [`render_samples`]'
/// layout (`[x][sample][dim]`) and with its values, into `row` (of `width · spp · dims`
/// values; pixels and `dims` ≥ 1 checked by the caller).
fn fill_row(
    pattern: &dyn StatelessSampler,
    first: [u32; 2],
    width: u32,
    dims: u32,
    row: &mut [f32],
) {
    let (spp, dims) = (pattern.spp() as usize, dims as usize);
    let mut samples = Vec::with_capacity(spp);
    let mut pairs = Vec::with_capacity(spp);
    let mut buf = [0f32; BLOCK];
    // a pixel at a time, a dimension pair at a time: the pattern shares per-pixel work
    for (x, block) in row
        .chunks_exact_mut(spp * dims)
        .take(width as usize)
        .enumerate()
    {
        let pixel = [first[0] + x as u32, first[1]];
        samples.clear();
        pattern.samples_all(pixel, &mut samples);
        pairs.clear();
        pattern.pixel_2d_all(pixel, &mut pairs);
        let put = |block: &mut [f32], k: usize, pairs: &[[f32; 2]]| {
            for (v, p) in block.chunks_exact_mut(dims).zip(pairs) {
                v[k] = p[0];
                if k + 1 < dims {
                    v[k + 1] = p[1];
                }
            }
        };
        put(block, 0, &pairs);
        let mut k = 2;
        // blocks of dimensions where the pattern computes them together
        while pattern.blocks() && k < dims {
            let Some(lo) = pattern.block(&samples[0], k as u32, &mut buf) else {
                break;
            };
            let (lo, hi) = (lo as usize, (lo as usize + BLOCK).min(dims));
            for (i, (v, s)) in block.chunks_exact_mut(dims).zip(&samples).enumerate() {
                if i > 0 {
                    pattern.block(s, k as u32, &mut buf);
                }
                v[k..hi].copy_from_slice(&buf[k - lo..hi - lo]);
            }
            k = hi;
        }
        while k + 1 < dims {
            pattern.pairs_all(&samples, k as u32, &mut pairs);
            put(block, k, &pairs);
            k += 2;
        }
        if k < dims {
            for (v, s) in block.chunks_exact_mut(dims).zip(&samples) {
                v[k] = pattern.sample_1d(s, k as u32);
            }
        }
    }
}

/// The samples of the pixels of the rectangle at `origin` = (x0, y0) of `size` = [w, h] on
/// the calling thread, into `out` in [`render_samples`]' layout and with its values:
/// `out[((y − y0)·w + x − x0)·spp·dims + sample·dims + dim]`. The batch call of a renderer
/// that asks for a tile's samples at once. An error when the rectangle leaves the
/// `resolution`, `dims` is 0 or `out` is not `w · h · spp · dims` long.
pub fn fill_samples(
    pattern: &dyn StatelessSampler,
    resolution: [u32; 2],
    origin: [u32; 2],
    size: [u32; 2],
    dims: u32,
    out: &mut [f32],
) -> Result<()> {
    if dims == 0 {
        return Err(Error::range("dims", 0, "at least 1"));
    }
    for axis in 0..2 {
        if size[axis] == 0 || origin[axis] as u64 + size[axis] as u64 > resolution[axis] as u64 {
            return Err(Error::range(
                "rectangle",
                format!("({}, {}) + {}x{}", origin[0], origin[1], size[0], size[1]),
                format!(
                    "a non-empty rectangle inside the {}x{} image",
                    resolution[0], resolution[1]
                ),
            ));
        }
    }
    let row_len = size[0] as u128 * pattern.spp() as u128 * dims as u128;
    let needed = row_len * size[1] as u128;
    if out.len() as u128 != needed {
        return Err(Error::range(
            "buffer length",
            out.len(),
            format!("{needed} (width · height · spp · dims)"),
        ));
    }
    for (y, row) in out.chunks_exact_mut(row_len as usize).enumerate() {
        fill_row(
            pattern,
            [origin[0], origin[1] + y as u32],
            size[0],
            dims,
            row,
        );
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn req(name: &str, res: [u32; 2], spp: u32) -> SamplerRequest {
        SamplerRequest::new(name, spp)
            .resolution(res)
            .seed(3)
            .round_spp(true)
    }

    #[test]
    fn values_in_range_deterministic_and_re_renderable() {
        for s in samplers() {
            let r = req(s.name, [13, 7], 8);
            let a = render_samples(&r, 7, 1 << 30).unwrap();
            assert!(a.iter().all(|v| (0.0..1.0).contains(v)), "{}", s.name);
            let one = rayon::ThreadPoolBuilder::new()
                .num_threads(1)
                .build()
                .unwrap();
            let b = one.install(|| render_samples(&r, 7, 1 << 30).unwrap());
            assert_eq!(a, b, "{}", s.name);
            // every sample re-rendered alone through the cursor (the batch paths of
            // render_samples must give the same bits), also for an spp that is not a power
            // of two and for one dimension
            for (spp, dims) in [(8u32, 7u32), (6, 5), (1, 4), (4, 1)] {
                let r = req(s.name, [13, 7], spp);
                let a = render_samples(&r, dims, 1 << 30).unwrap();
                let mut c = sampler(&r).unwrap();
                let spp = c.samples_per_pixel();
                let mut at = 0;
                for y in 0..7 {
                    for x in 0..13 {
                        for i in 0..spp {
                            c.start_pixel_sample([x, y], i, 2).unwrap();
                            let p = c.get_pixel_2d();
                            let mut want = vec![p[0], p[1]];
                            while want.len() + 1 < dims as usize {
                                want.extend(c.get_2d());
                            }
                            if want.len() < dims as usize {
                                want.push(c.get_1d());
                            }
                            want.truncate(dims as usize);
                            let got = &a[at..at + dims as usize];
                            assert_eq!(
                                got,
                                &want[..],
                                "{} spp {spp} pixel {x},{y} sample {i}",
                                s.name
                            );
                            at += dims as usize;
                        }
                    }
                }
            }
        }
    }

    /// A cursor that serves dimensions from blocks (Halton `owen`) gives the pattern's values
    /// one at a time, for any mix of 1D and 2D calls: pairs inside a block, pairs straddling
    /// two blocks (which the cursor computes alone), dimensions past the last block, and a
    /// start in the middle of a block.
    #[test]
    fn block_served_dimensions_equal_the_values_one_at_a_time() {
        let mut r = req("halton", [37, 20], 16);
        r.options
            .set("scramble", crate::options::Value::Str("owen".into()));
        let pattern = build(&r).unwrap();
        assert!(pattern.blocks());
        let mut c = sampler(&r).unwrap();
        // the call pattern: 1 = get_1d, 2 = get_2d
        for (start, calls) in [
            (
                2u32,
                vec![2, 2, 2, 2, 2, 2, 2, 2, 2, 2, 2, 2, 2, 2, 2, 2, 2, 2],
            ),
            (
                2,
                vec![1, 2, 2, 2, 2, 1, 2, 2, 2, 1, 1, 2, 2, 2, 2, 2, 2, 2, 2],
            ),
            (5, vec![2, 2, 2, 1, 2, 2]),
            (2, vec![1, 1, 2]),
        ] {
            for (pixel, index) in [([0u32, 0u32], 0u32), ([36, 19], 15), ([7, 3], 9)] {
                c.start_pixel_sample(pixel, index, start).unwrap();
                let s = sample_of(pattern.as_ref(), pixel, index);
                let mut dim = start;
                for &k in &calls {
                    if k == 1 {
                        assert_eq!(c.get_1d(), pattern.sample_1d(&s, dim), "dim {dim}");
                    } else {
                        let want = [pattern.sample_1d(&s, dim), pattern.sample_1d(&s, dim + 1)];
                        assert_eq!(c.get_2d(), want, "dim {dim}");
                        assert_eq!(pattern.sample_2d(&s, dim), want, "dim {dim}");
                    }
                    dim += k;
                }
            }
        }
    }

    /// The batch call gives what `sample_2d` gives one sample at a time, for a pixel's
    /// samples in order, any subset of them in any order (a renderer's paths still going),
    /// and samples of two pixels mixed: every sampler and choice-option value, dimensions
    /// inside and past the tables.
    #[test]
    fn pairs_of_any_samples_equal_the_pairs_one_at_a_time() {
        for info in samplers() {
            let mut cases = vec![Options::new()];
            for spec in info.options {
                if let OptionKind::Choice(values) = spec.kind {
                    for v in values.iter().filter(|v| **v != spec.default) {
                        let mut o = Options::new();
                        o.set(spec.name, crate::options::Value::Str(v.to_string()));
                        cases.push(o);
                    }
                }
            }
            for options in cases {
                let pattern = build(&req(info.name, [9, 6], 24).options(options.clone())).unwrap();
                let (mut a, mut b) = (Vec::new(), Vec::new());
                pattern.samples_all([4, 5], &mut a);
                pattern.samples_all([8, 0], &mut b);
                let subset: Vec<Sample> = a.iter().rev().step_by(3).copied().collect();
                let mixed: Vec<Sample> = a.iter().zip(&b).flat_map(|(x, y)| [*x, *y]).collect();
                for samples in [&a, &subset, &mixed] {
                    for dim in [2, 3, 9, 24, 30, 31, 47] {
                        let mut got = vec![[0f32; 2]; samples.len()];
                        pattern.pairs_all(samples, dim, &mut got);
                        for (g, s) in got.iter().zip(samples.iter()) {
                            assert_eq!(
                                g.map(f32::to_bits),
                                pattern.sample_2d(s, dim).map(f32::to_bits),
                                "{} {options:?} dim {dim} sample {s:?}",
                                info.name
                            );
                        }
                    }
                }
            }
        }
    }

    #[test]
    fn bad_requests_are_errors() {
        assert!(build(&req("sobol", [0, 4], 4)).is_err());
        assert!(build(&req("sobol", [4, 70000], 4)).is_err());
        assert!(build(&req("sobol", [4, 4], 0)).is_err());
        assert!(build(&req("independent", [4, 4], MAX_SPP + 1)).is_err());
        let e = build(&req("zsobl", [4, 4], 4)).err().unwrap().to_string();
        assert!(e.contains("did you mean 'zsobol'"), "{e}");
        assert_eq!(effective_spp(sampler_info("sobol").unwrap(), 5).unwrap(), 8);
        assert!(check_pixel([4, 0], [4, 4]).is_err());
        assert!(render_samples(&req("independent", [64, 64], 16), 4, 1000).is_err());
        // an spp the sampler would round is refused unless rounding is allowed
        let e = build(&req("zsobol", [4, 4], 10).round_spp(false))
            .err()
            .unwrap()
            .to_string();
        assert!(
            e.contains("spp = 10") && e.contains("power of two") && e.contains("16"),
            "{e}"
        );
        assert_eq!(build(&req("zsobol", [4, 4], 10)).unwrap().spp(), 16);
        assert_eq!(
            build(&req("stratified", [4, 4], 10).round_spp(false))
                .unwrap()
                .spp(),
            10
        );
    }

    /// start_pixel_sample refuses what the sampler does not define, names the value, and
    /// leaves the cursor where it was.
    #[test]
    fn start_pixel_sample_refuses_what_is_not_defined() {
        let mut c = sampler(&req("sobol", [8, 4], 16)).unwrap();
        c.start_pixel_sample([7, 3], 15, 2).unwrap();
        let want = c.clone().get_2d();
        for (pixel, index, dim, says) in [
            ([8u32, 0u32], 0u32, 2u32, "pixel = (8, 0)"),
            ([0, 4], 0, 2, "inside the 8x4 image"),
            ([0, 0], 16, 2, "sample index = 16"),
            ([0, 0], 0, 1, "dimension = 1"),
            ([0, 0], 0, 0, "at least 2"),
        ] {
            let e = c
                .start_pixel_sample(pixel, index, dim)
                .unwrap_err()
                .to_string();
            assert!(e.contains(says), "{e}");
        }
        assert_eq!(c.get_2d(), want);
    }
}
