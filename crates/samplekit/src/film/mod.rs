//! The film: samples of a sampler, weighted by a reconstruction filter, accumulated into
//! pixels (pbrt 4th ed., §5.4 and §8.8).
//!
//! Pixel (i, j) has its centre at (i + ½, j + ½); a sample of pixel (i, j) lies at
//! (i + u₀, j + u₁) with (u₀, u₁) the sampler's `pixel_2d`. Two reconstruction modes, with the
//! same limit ∫f(p − c)L(p)dp / ∫f as the sample count grows:
//!
//! * [`Mode::Splat`] — each sample adds f(p − c)·L(p) and f(p − c) to every pixel c whose
//!   filter support contains it; a pixel's value is Σ f·L / Σ f. Samples are drawn for a
//!   margin of ⌈r − ½⌉ pixels beyond the image (the sampler sees the enlarged resolution), so
//!   border pixels see their whole support, as pbrt-v3's sample bounds.
//! * [`Mode::Importance`] — each sample stays in its own pixel: the sampler's pixel_2d is
//!   mapped through [`Filter::sample`] to an offset o drawn from |f| and a weight w = f(o)/p(o);
//!   the scene is evaluated at c + o and the pixel's value is Σ w·L / Σ w (pbrt-v4).
//!
//! Accumulation is in f64. Output tiles of 64 × 64 pixels are rendered in parallel, each from
//! the samples of its own source pixels in a fixed order, so every pixel's sum has the same
//! terms in the same order on any number of threads.

use crate::error::{Error, Result};
use crate::filter::Filter;
use crate::image::Image;
use crate::sampler::StatelessSampler;
use rayon::prelude::*;
use std::sync::Arc;

/// How samples become pixels (see the module docs).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Mode {
    /// Every sample reaches each pixel within the filter's radius: Σ f·L / Σ f.
    Splat,
    /// The film position is drawn from the filter; each sample stays in its pixel with
    /// weight f/p (pbrt-v4).
    Importance,
}

impl Mode {
    /// `splat` or `importance`.
    pub fn parse(name: &str) -> Result<Mode> {
        match name {
            "splat" => Ok(Mode::Splat),
            "importance" => Ok(Mode::Importance),
            _ => Err(Error::unknown(
                "filter mode",
                name,
                &["splat", "importance"],
            )),
        }
    }
    /// The mode's name.
    pub fn name(self) -> &'static str {
        match self {
            Mode::Splat => "splat",
            Mode::Importance => "importance",
        }
    }
}

/// Output tiles are this many pixels on a side.
pub const TILE: u32 = 64;

/// A pixel rectangle [x0, x1) × [y0, y1) in film pixels (negative inside the margin).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Rect {
    /// The first column.
    pub x0: i64,
    /// The first row.
    pub y0: i64,
    /// One past the last column.
    pub x1: i64,
    /// One past the last row.
    pub y1: i64,
}

impl Rect {
    fn width(&self) -> usize {
        (self.x1 - self.x0) as usize
    }
    fn height(&self) -> usize {
        (self.y1 - self.y0) as usize
    }
    pub(crate) fn pixels(&self) -> usize {
        self.width() * self.height()
    }
}

/// Samples splatted together (filter weights vectorized across them).
const BATCH: usize = 32;

/// Per-pixel sums (channels of w·L, then w) of a tile and an apron around it, with scratch
/// space for the filter weights of a batch.
pub(crate) struct Accum {
    x0: i64,
    y0: i64,
    width: usize,
    c: usize,
    taps: usize,
    data: Vec<f64>,
    /// fw[axis][tap][sample]
    fw: Vec<Vec<[f64; BATCH]>>,
}

impl Accum {
    #[inline(always)]
    fn cell(&mut self, x: i64, y: i64) -> &mut [f64] {
        let i = ((y - self.y0) as usize * self.width + (x - self.x0) as usize) * (self.c + 1);
        &mut self.data[i..i + self.c + 1]
    }
}

/// A film ready to take samples: the sampler built for the (enlarged) resolution.
///
/// ```
/// use samplekit::film::{Film, Mode};
/// use samplekit::filter::Filter;
/// use samplekit::sampler::{build, SamplerRequest};
/// use samplekit::Options;
///
/// let size = [16, 8];
/// let filter = Filter::new("mitchell", &Options::new())?;
/// // splat mode samples a margin beyond the border, so the sampler covers a larger image
/// let cover = Film::sampler_resolution(size, &filter, Mode::Splat);
/// let pattern = build(&SamplerRequest::new("pmj02bn", 16).resolution(cover))?;
/// let film = Film::new(size, &filter, Mode::Splat, 1 << 30, pattern)?;
/// // every sample's film position; the scene's value at each; the reconstructed image
/// let (pos, weight) = film.positions()?;
/// let values: Vec<f64> = pos.iter().map(|&[x, _]| if x < 8.0 { 1.0 } else { 0.0 }).collect();
/// let image = film.develop(&pos, &weight, &values, 1)?;
/// assert_eq!((image.width, image.height), (16, 8));
/// // far from the edge at x = 8 the Mitchell filter reproduces the constants
/// assert!((image.data[1] - 1.0).abs() < 1e-6 && image.data[14].abs() < 1e-6);
/// # Ok::<(), samplekit::Error>(())
/// ```
pub struct Film {
    pub(crate) size: [u32; 2],
    pub(crate) spp: u32,
    pub(crate) margin: i64,
    pub(crate) pattern: Arc<dyn StatelessSampler>,
    pub(crate) filter: Filter,
    pub(crate) mode: Mode,
    pub(crate) memory_limit: u64,
}

/// The samples of a rectangle of source pixels, in canonical order (rows, pixels, sample
/// index): positions, filter weights (importance mode; 1 in splat mode) and `channels` values.
pub(crate) struct View<'a> {
    pub(crate) rect: Rect,
    pub(crate) spp: usize,
    pub(crate) pos: &'a [[f64; 2]],
    pub(crate) weight: &'a [f64],
    pub(crate) values: &'a [f64],
    pub(crate) channels: usize,
}

impl Film {
    /// The resolution the film's sampler must cover: the image and, in splat mode, a margin of
    /// ⌈r − ½⌉ pixels beyond every border for a filter of radius r.
    pub fn sampler_resolution(size: [u32; 2], filter: &Filter, mode: Mode) -> [u32; 2] {
        let m = Self::margin_for(filter, mode) as u32;
        [size[0].saturating_add(2 * m), size[1].saturating_add(2 * m)]
    }

    fn margin_for(filter: &Filter, mode: Mode) -> i64 {
        match mode {
            Mode::Splat => (filter.radius() - 0.5).ceil().max(0.0) as i64,
            Mode::Importance => 0,
        }
    }

    /// A film of `size` pixels reconstructing with `filter` in `mode`, taking its samples from
    /// `sampler`, which was built for [`Film::sampler_resolution`] (see
    /// [`crate::render::film`], which builds both from a sampler's name). `memory_limit`
    /// bounds the output and, for [`Film::positions`], the sample arrays.
    pub fn new(
        size: [u32; 2],
        filter: &Filter,
        mode: Mode,
        memory_limit: u64,
        sampler: Arc<dyn StatelessSampler>,
    ) -> Result<Film> {
        crate::image::check_resolution(size)?;
        crate::image::check_shape(size[0], size[1], 1, memory_limit)?;
        if mode == Mode::Splat && filter.radius() < 0.5 {
            // a pixel receives only the samples within r of its centre: the fraction (2r)² of
            // its own, so at small r many pixels receive none and stay black
            return Err(Error::range(
                "radius",
                filter.radius(),
                "at least 0.5 pixels in splat mode, where a smaller filter leaves pixels without \
                 a sample (importance mode samples the filter itself)",
            ));
        }
        let margin = Self::margin_for(filter, mode);
        Ok(Film {
            size,
            spp: sampler.spp(),
            margin,
            pattern: sampler,
            filter: filter.clone(),
            mode,
            memory_limit,
        })
    }

    /// Samples per pixel actually used (rounded up to a power of two for samplers that need it).
    pub fn spp(&self) -> u32 {
        self.spp
    }
    /// Source pixels beyond each border (splat mode).
    pub fn margin(&self) -> u32 {
        self.margin as u32
    }
    /// Every sample the film takes (source pixels × spp).
    pub fn sample_count(&self) -> u64 {
        self.source(self.whole()).pixels() as u64 * self.spp as u64
    }

    fn whole(&self) -> Rect {
        Rect {
            x0: 0,
            y0: 0,
            x1: self.size[0] as i64,
            y1: self.size[1] as i64,
        }
    }

    /// The output tiles, row-major.
    pub fn tiles(&self) -> Vec<Rect> {
        let t = TILE as i64;
        let (w, h) = (self.size[0] as i64, self.size[1] as i64);
        let mut v = Vec::new();
        for y0 in (0..h).step_by(TILE as usize) {
            for x0 in (0..w).step_by(TILE as usize) {
                v.push(Rect {
                    x0,
                    y0,
                    x1: (x0 + t).min(w),
                    y1: (y0 + t).min(h),
                });
            }
        }
        v
    }

    /// The source pixels whose samples reach `tile`.
    pub(crate) fn source(&self, tile: Rect) -> Rect {
        let m = self.margin;
        Rect {
            x0: tile.x0 - m,
            y0: tile.y0 - m,
            x1: tile.x1 + m,
            y1: tile.y1 + m,
        }
    }

    /// The sampler's pixel of source pixel (sx, sy) (shifted by the splat margin).
    #[inline]
    pub(crate) fn sampler_pixel(&self, sx: i64, sy: i64) -> [u32; 2] {
        [(sx + self.margin) as u32, (sy + self.margin) as u32]
    }

    /// The resolution the film's sampler covers.
    pub(crate) fn sampler_resolution_of(&self) -> [u32; 2] {
        let m = self.margin as u32;
        [self.size[0] + 2 * m, self.size[1] + 2 * m]
    }

    /// Positions and weights of the samples of source pixel (sx, sy), appended.
    #[inline(always)]
    pub(crate) fn pixel_samples(
        &self,
        sx: i64,
        sy: i64,
        pos: &mut Vec<[f64; 2]>,
        weight: &mut Vec<f64>,
    ) {
        let px = self.sampler_pixel(sx, sy);
        let mut us = Vec::with_capacity(self.spp as usize);
        self.pattern.pixel_2d_all(px, &mut us);
        for u in us {
            match self.mode {
                Mode::Splat => {
                    pos.push([sx as f64 + u[0] as f64, sy as f64 + u[1] as f64]);
                    weight.push(1.0);
                }
                Mode::Importance => {
                    let fs = self.filter.sample([u[0] as f64, u[1] as f64]);
                    pos.push([
                        sx as f64 + 0.5 + fs.offset[0],
                        sy as f64 + 0.5 + fs.offset[1],
                    ]);
                    weight.push(fs.weight);
                }
            }
        }
    }

    /// Adds the samples of `view` to `acc` (the accumulators of a tile and its apron).
    #[inline(always)]
    pub(crate) fn accumulate(&self, tile: Rect, view: &View, acc: &mut Accum) {
        let c = view.channels;
        match self.mode {
            Mode::Importance => {
                for k in 0..view.pos.len() {
                    let pixel = k / view.spp;
                    let sx = view.rect.x0 + (pixel % view.rect.width()) as i64;
                    let sy = view.rect.y0 + (pixel / view.rect.width()) as i64;
                    if sx < tile.x0 || sx >= tile.x1 || sy < tile.y0 || sy >= tile.y1 {
                        continue;
                    }
                    let w = view.weight[k];
                    let a = acc.cell(sx, sy);
                    for (s, v) in a.iter_mut().zip(&view.values[k * c..(k + 1) * c]) {
                        *s += w * v;
                    }
                    a[c] += w;
                }
            }
            Mode::Splat if c == 1 && acc.taps < 8 => {
                // one source pixel at a time (spp samples each)
                for (k0, pos) in view.pos.chunks(view.spp).enumerate() {
                    let pixel = k0;
                    let sx = view.rect.x0 + (pixel % view.rect.width()) as i64;
                    let sy = view.rect.y0 + (pixel / view.rect.width()) as i64;
                    let vals = &view.values[k0 * view.spp..k0 * view.spp + pos.len()];
                    self.splat_pixel(sx, sy, pos, vals, acc);
                }
            }
            Mode::Splat => {
                for (pos, vals) in view.pos.chunks(BATCH).zip(view.values.chunks(BATCH * c)) {
                    self.splat(pos, vals, acc);
                }
            }
        }
    }

    /// Splats up to [`BATCH`] samples: for each, the `taps` pixels per axis from the first
    /// pixel centre past p − r (those beyond the radius get weight 0), filter weights for the
    /// whole batch per tap (vectorized across samples), then the taps² accumulators in sample
    /// order. Every pixel's sum has the terms, in the order, of a per-sample loop.
    #[inline(always)]
    fn splat(&self, pos: &[[f64; 2]], vals: &[f64], acc: &mut Accum) {
        let n = pos.len();
        let c = acc.c;
        let r = self.filter.radius();
        let t = acc.taps;
        let mut o = [[0i64; BATCH]; 2];
        let mut d = [[0f64; BATCH]; 2];
        for (k, p) in pos.iter().enumerate() {
            for axis in 0..2 {
                let first = floor(p[axis] - 0.5 - r) + 1;
                o[axis][k] = first;
                d[axis][k] = p[axis] - first as f64 - 0.5;
            }
        }
        let fw = &mut acc.fw;
        for axis in 0..2 {
            for i in 0..t {
                let xs = &mut fw[axis][i][..n];
                for (x, &dk) in xs.iter_mut().zip(&d[axis][..n]) {
                    *x = dk - i as f64;
                }
                self.filter.evaluate_many(xs);
            }
        }
        let bw = acc.width;
        for k in 0..n {
            let base = ((o[1][k] - acc.y0) as usize * bw + (o[0][k] - acc.x0) as usize) * (c + 1);
            for j in 0..t {
                let wy = fw[1][j][k];
                let row = &mut acc.data[base + j * bw * (c + 1)..][..t * (c + 1)];
                if c == 1 {
                    let v = vals[k] * wy;
                    for (i, a) in row.chunks_exact_mut(2).enumerate() {
                        let wx = fw[0][i][k];
                        a[0] += wx * v;
                        a[1] += wx * wy;
                    }
                } else {
                    for (i, a) in row.chunks_exact_mut(c + 1).enumerate() {
                        let w = fw[0][i][k] * wy;
                        for (s, v) in a.iter_mut().zip(&vals[k * c..(k + 1) * c]) {
                            *s += w * v;
                        }
                        a[c] += w;
                    }
                }
            }
        }
    }

    /// Splats the samples of source pixel (sx, sy), one channel, at most 7 taps per axis:
    /// every sample of the pixel reaches pixels from b = ⌊s − ½ − r⌋ + 1 (s the pixel's corner)
    /// to b + taps on each axis, so the weights of all 8 offsets b..b+8 are computed per sample
    /// (zero beyond the radius; vectorized) and summed into an 8 × 8 block, which is added to
    /// the tile once per source pixel. Sums are in sample order, then block by block.
    #[inline(always)]
    fn splat_pixel(&self, sx: i64, sy: i64, pos: &[[f64; 2]], vals: &[f64], acc: &mut Accum) {
        let r = self.filter.radius();
        let bx = floor(sx as f64 - 0.5 - r) + 1;
        let by = floor(sy as f64 - 0.5 - r) + 1;
        let mut bv = [[0f64; 8]; 8];
        let mut bw = [[0f64; 8]; 8];
        let w = acc.taps + 1;
        for (p, &v) in pos.iter().zip(vals) {
            let dx = p[0] - bx as f64 - 0.5;
            let dy = p[1] - by as f64 - 0.5;
            let mut wx: [f64; 8] = std::array::from_fn(|i| dx - i as f64);
            let mut wy: [f64; 8] = std::array::from_fn(|j| dy - j as f64);
            self.filter.evaluate_many(&mut wx);
            self.filter.evaluate_many(&mut wy);
            for j in 0..w {
                let a = v * wy[j];
                let b = wy[j];
                for i in 0..8 {
                    bv[j][i] += wx[i] * a;
                    bw[j][i] += wx[i] * b;
                }
            }
        }
        for j in 0..w {
            let base = ((by + j as i64 - acc.y0) as usize * acc.width + (bx - acc.x0) as usize) * 2;
            let row = &mut acc.data[base..base + 2 * w];
            for (i, a) in row.chunks_exact_mut(2).enumerate() {
                a[0] += bv[j][i];
                a[1] += bw[j][i];
            }
        }
    }

    /// The bytes a render of `c` channels holds at its peak: the tiles' resolved pixels and the
    /// assembled image (4 bytes per value each), and one accumulator (8 bytes per value and
    /// weight, with its apron) per worker thread; checked against the film's memory limit
    /// before the first tile.
    pub(crate) fn check_render_memory(&self, c: usize) -> Result<()> {
        let pixels = self.size[0] as u128 * self.size[1] as u128;
        let pad = 2 * self.margin as u128 + 2;
        let side = TILE as u128 + 2 * pad;
        let accumulators = rayon::current_num_threads() as u128 * side * side * (c as u128 + 1) * 8;
        crate::memory::check_for(
            "the render's buffers",
            pixels * c as u128 * 8 + accumulators,
            self.memory_limit,
            crate::memory::ASK_LESS,
        )
    }

    /// The accumulators of `tile` with an apron wide enough for every tap of its samples.
    pub(crate) fn accum(&self, tile: Rect, c: usize) -> Accum {
        let taps = (2.0 * self.filter.radius()).floor() as usize + 1;
        let pad = 2 * self.margin + 2;
        let width = tile.width() + 2 * pad as usize;
        let height = tile.height() + 2 * pad as usize;
        Accum {
            x0: tile.x0 - pad,
            y0: tile.y0 - pad,
            width,
            c,
            taps,
            data: vec![0.0; width * height * (c + 1)],
            fw: vec![vec![[0.0; BATCH]; taps]; 2],
        }
    }

    /// The pixel values Σ w·L / Σ w of `tile` (0 where no weight arrived).
    pub(crate) fn resolve(acc: &Accum, tile: Rect) -> Vec<f32> {
        let c = acc.c;
        let mut out = Vec::with_capacity(tile.pixels() * c);
        for y in tile.y0..tile.y1 {
            for x in tile.x0..tile.x1 {
                let i = ((y - acc.y0) as usize * acc.width + (x - acc.x0) as usize) * (c + 1);
                let a = &acc.data[i..i + c + 1];
                let w = a[c];
                for v in &a[..c] {
                    out.push(if w != 0.0 { (v / w) as f32 } else { 0.0 });
                }
            }
        }
        out
    }

    pub(crate) fn assemble(&self, tiles: &[Rect], parts: Vec<Vec<f32>>, c: usize) -> Result<Image> {
        let mut img = Image::new(self.size[0], self.size[1], c as u32, self.memory_limit)?;
        let stride = self.size[0] as usize * c;
        for (t, part) in tiles.iter().zip(parts) {
            let tw = t.width() * c;
            for (j, row) in part.chunks_exact(tw).enumerate() {
                let at = (t.y0 as usize + j) * stride + t.x0 as usize * c;
                img.data[at..at + tw].copy_from_slice(row);
            }
        }
        Ok(img)
    }

    /// Every sample position of the film (and the filter weight of each), in canonical order:
    /// source rows top to bottom (margin included), pixels left to right, sample index. For
    /// scenes evaluated outside the core (a Python callable): evaluate, then [`Film::develop`].
    pub fn positions(&self) -> Result<(Vec<[f64; 2]>, Vec<f64>)> {
        let src = self.source(self.whole());
        let n = src.pixels() as u128 * self.spp as u128;
        crate::memory::check_for(
            "the sample positions",
            n * 32,
            self.memory_limit,
            crate::memory::ASK_LESS,
        )?;
        let rows: Vec<(Vec<[f64; 2]>, Vec<f64>)> = (src.y0..src.y1)
            .into_par_iter()
            .map(|sy| {
                let mut pos = Vec::with_capacity(src.width() * self.spp as usize);
                let mut weight = Vec::with_capacity(pos.capacity());
                for sx in src.x0..src.x1 {
                    self.pixel_samples(sx, sy, &mut pos, &mut weight);
                }
                (pos, weight)
            })
            .collect();
        let mut pos = Vec::with_capacity(n as usize);
        let mut weight = Vec::with_capacity(n as usize);
        for (p, w) in rows {
            pos.extend(p);
            weight.extend(w);
        }
        Ok((pos, weight))
    }

    /// The image from the samples of [`Film::positions`] and their scene values
    /// (`channels` per sample, interleaved).
    pub fn develop(
        &self,
        pos: &[[f64; 2]],
        weight: &[f64],
        values: &[f64],
        channels: usize,
    ) -> Result<Image> {
        let src = self.source(self.whole());
        let n = src.pixels() * self.spp as usize;
        if pos.len() != n || weight.len() != n || channels == 0 || values.len() != n * channels {
            return Err(Error::invalid(
                "values",
                format!(
                    "{} values for {n} samples of {channels} channel(s)",
                    values.len()
                ),
            ));
        }
        self.check_render_memory(channels)?;
        let spp = self.spp as usize;
        let tiles = self.tiles();
        let parts: Vec<Vec<f32>> = tiles
            .par_iter()
            .map(|&tile| {
                let s = self.source(tile);
                let mut acc = self.accum(tile, channels);
                for sy in s.y0..s.y1 {
                    let first =
                        ((sy - src.y0) as usize * src.width() + (s.x0 - src.x0) as usize) * spp;
                    let len = s.width() * spp;
                    let view = View {
                        rect: Rect {
                            x0: s.x0,
                            y0: sy,
                            x1: s.x1,
                            y1: sy + 1,
                        },
                        spp,
                        pos: &pos[first..first + len],
                        weight: &weight[first..first + len],
                        values: &values[first * channels..(first + len) * channels],
                        channels,
                    };
                    self.accumulate(tile, &view, &mut acc);
                }
                Self::resolve(&acc, tile)
            })
            .collect();
        self.assemble(&tiles, parts, channels)
    }
}

/// ⌊x⌋ for |x| < 2^52 without a libm call.
#[inline]
fn floor(x: f64) -> i64 {
    let t = x as i64;
    t - i64::from(x < t as f64)
}
