//! Rendering: a sampler, a filter and a scene through the film ([`crate::film`]), and the
//! reference images renders are judged against.
//!
//! [`film`] builds the sampler a film needs from the registry (for the enlarged resolution of
//! splat mode) and the film with it; [`render`] evaluates a scene at every sample, tile by
//! tile in parallel (the same bits on any number of threads); [`reference()`] is the closed form
//! where the scene has one for the filter, else a supersampled render.

use crate::cancel::Cancel;
use crate::error::{Error, Result};
use crate::film::{Film, Mode, Rect, View};
use crate::filter::Filter;
use crate::image::Image;
use crate::options::Options;
use crate::sampler::{self, Cursor, Sampler, SamplerRequest};
use crate::scene::Signal;
use rayon::prelude::*;

/// What to render: the film's size, filter and mode, and the sampler by its registry name.
#[derive(Debug, Clone)]
pub struct Settings {
    /// Image size [w, h].
    pub size: [u32; 2],
    /// Samples per pixel (rounded up to a power of two where the sampler needs one).
    pub spp: u32,
    /// The sampler's name.
    pub sampler: String,
    /// The sampler's options.
    pub sampler_options: Options,
    /// The sampler's seed.
    pub seed: u64,
    /// The reconstruction filter.
    pub filter: Filter,
    /// Splat or importance.
    pub mode: Mode,
    /// Bytes the output and, for [`Film::positions`], the sample arrays may take.
    pub memory_limit: u64,
}

/// The film of `s` with its sampler built from the registry for
/// [`Film::sampler_resolution`].
pub fn film(s: &Settings) -> Result<Film> {
    crate::image::check_resolution(s.size)?;
    let resolution = Film::sampler_resolution(s.size, &s.filter, s.mode);
    // the splat margin is sampled too: the largest image is smaller by it (the message names
    // the size asked for)
    for (axis, (&size, &padded)) in ["width", "height"]
        .iter()
        .zip(s.size.iter().zip(&resolution))
    {
        if padded > crate::image::MAX_SIDE {
            let margin = (padded - size) / 2;
            return Err(Error::range(
                axis,
                size,
                format!(
                    "1..={} pixels with this filter (its radius adds {margin} sampled pixels on each side)",
                    crate::image::MAX_SIDE - 2 * margin
                ),
            ));
        }
    }
    let sampler = sampler::build(
        &SamplerRequest::new(&s.sampler, s.spp)
            .resolution(resolution)
            .seed(s.seed)
            .options(s.sampler_options.clone())
            .round_spp(true),
    )?;
    Film::new(s.size, &s.filter, s.mode, s.memory_limit, sampler)
}

/// Renders `scene` (one channel) on `film`: tiles in parallel, `progress` called with the
/// number of samples of each finished tile; stops with [`crate::Error::Cancelled`] when `cancel` is
/// set.
pub fn render(
    film: &Film,
    scene: &dyn Signal,
    cancel: &Cancel,
    progress: &(dyn Fn(u64) + Sync),
) -> Result<Image> {
    render_tiles(film, 1, cancel, progress, |tile, out| {
        render_tile(film, tile, scene, out)
    })
}

/// The film's tiles in parallel, each resolved by `tile` into its pixels' `channels` values:
/// `progress` told each finished tile's sample count, `cancel` polled between tiles.
fn render_tiles(
    film: &Film,
    channels: usize,
    cancel: &Cancel,
    progress: &(dyn Fn(u64) + Sync),
    tile: impl Fn(Rect, &mut Vec<f32>) + Sync,
) -> Result<Image> {
    film.check_render_memory(channels)?;
    let tiles = film.tiles();
    let parts: Vec<Vec<f32>> = tiles
        .par_iter()
        .map(|&t| {
            cancel.check()?;
            let mut out = Vec::new();
            tile(t, &mut out);
            progress(film.source(t).pixels() as u64 * film.spp as u64);
            Ok(out)
        })
        .collect::<Result<_>>()?;
    film.assemble(&tiles, parts, channels)
}

/// A light-transport scene: the value of a sample given its film position and the sampler
/// positioned at the sample's dimension 2 (the path reads its dimensions from it).
pub trait Integrand: Sync {
    /// Values per sample (3 for RGB).
    fn channels(&self) -> usize;
    /// The sample's values into `out` (`channels` of them).
    fn eval(&self, pos: [f64; 2], sampler: &mut dyn Sampler, out: &mut [f64]);
    /// The values of samples 0..pos.len() of `pixel` (sample i at film position `pos[i]`)
    /// into `out` (`channels` per sample): by default [`Integrand::eval`] of each with the
    /// cursor started at (pixel, i, dimension 2); a scene may evaluate a pixel's samples
    /// together, with the same values.
    fn eval_pixel(&self, cursor: &mut Cursor, pixel: [u32; 2], pos: &[[f64; 2]], out: &mut [f64]) {
        let c = self.channels();
        for (i, (p, v)) in pos.iter().zip(out.chunks_exact_mut(c)).enumerate() {
            // inside the sampler's resolution and below its spp by construction
            if cursor.start_pixel_sample(pixel, i as u32, 2).is_ok() {
                self.eval(*p, cursor, v);
            }
        }
    }
}

impl Integrand for crate::scene::cornell::Cornell {
    fn channels(&self) -> usize {
        3
    }
    fn eval(&self, pos: [f64; 2], sampler: &mut dyn Sampler, out: &mut [f64]) {
        for (o, v) in out.iter_mut().zip(self.radiance(pos, sampler)) {
            *o = v as f64;
        }
    }
    fn eval_pixel(&self, cursor: &mut Cursor, pixel: [u32; 2], pos: &[[f64; 2]], out: &mut [f64]) {
        let mut rgb = vec![[0f32; 3]; pos.len()];
        self.radiance_pixel(cursor.pattern(), pixel, pos, &mut rgb);
        for (o, v) in out.chunks_exact_mut(3).zip(&rgb) {
            for c in 0..3 {
                o[c] = v[c] as f64;
            }
        }
    }
}

/// Renders a light-transport `scene` on `film` as [`render`] renders an image function: tiles
/// in parallel, each sample's dimensions from 2 on read through a [`Cursor`] of the film's
/// sampler at (its sampler pixel, its index), so an image is the same on any number of
/// threads and every sample can be recomputed alone.
pub fn render_integrand(
    film: &Film,
    scene: &dyn Integrand,
    cancel: &Cancel,
    progress: &(dyn Fn(u64) + Sync),
) -> Result<Image> {
    render_tiles(film, scene.channels(), cancel, progress, |tile, out| {
        integrand_tile(film, tile, scene, out)
    })
}

/// One output tile of a light-transport scene: a cursor per sample, started at its sampler
/// pixel and index, dimension 2.
#[inline(always)]
fn integrand_tile_body(film: &Film, tile: Rect, scene: &dyn Integrand, out: &mut Vec<f32>) {
    let c = scene.channels();
    let mut cursor = Cursor::new(film.pattern.clone(), film.sampler_resolution_of());
    tile_body(film, tile, c, out, |pixel, pos, values| {
        scene.eval_pixel(&mut cursor, pixel, pos, values)
    });
}

crate::simd::dispatch!(integrand_tile, integrand_tile_body, (film: &Film, tile: Rect, scene: &dyn Integrand, out: &mut Vec<f32>), []);

/// The Cornell box ([`crate::scene::cornell`]) rendered with the sampler, filter and mode of
/// `s` (3 channels, linear RGB).
pub fn render_cornell(
    s: &Settings,
    cancel: &Cancel,
    progress: &(dyn Fn(u64) + Sync),
) -> Result<Image> {
    let film = film(s)?;
    render_integrand(
        &film,
        &crate::scene::cornell::Cornell::new(s.size),
        cancel,
        progress,
    )
}

/// How a reference image was obtained.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Reference {
    /// The closed form of [`crate::scene::Scene::exact`].
    Exact,
    /// A splat render with a jittered stratified sampler at this many spp.
    Sampled(u32),
}

/// The reference image of `scene` with `filter`: exact where the scene has a closed form for
/// this filter, otherwise a splat render with `stratified` at `spp` samples per pixel (its
/// own seed, independent of any render being judged).
pub fn reference(
    scene: &crate::scene::Scene,
    filter: &Filter,
    spp: u32,
    memory_limit: u64,
    cancel: &Cancel,
    progress: &(dyn Fn(u64) + Sync),
) -> Result<(Image, Reference)> {
    let [w, h] = scene.size();
    crate::image::check_shape(w, h, 1, memory_limit)?;
    if let Some(data) = scene.exact(filter) {
        return Ok((Image::from_vec(w, h, 1, data)?, Reference::Exact));
    }
    let film = self::film(&Settings {
        size: [w, h],
        spp,
        sampler: "stratified".into(),
        sampler_options: Options::new(),
        seed: 0x7265_6665_7265_6e63,
        filter: filter.clone(),
        mode: Mode::Splat,
        memory_limit,
    })?;
    Ok((
        render(&film, scene, cancel, progress)?,
        Reference::Sampled(film.spp()),
    ))
}

/// One output tile of a one-channel scene: the scene's values at each source pixel's samples.
#[inline(always)]
fn render_tile_body(film: &Film, tile: Rect, scene: &dyn Signal, out: &mut Vec<f32>) {
    tile_body(film, tile, 1, out, |_, pos, values| {
        scene.eval_batch(pos, values)
    });
}

/// One output tile: its source pixels one at a time (their samples' positions, `eval`'s
/// `channels` values per sample given the sampler pixel, the splats), then the resolved pixel
/// values into `out`.
#[inline(always)]
fn tile_body(
    film: &Film,
    tile: Rect,
    channels: usize,
    out: &mut Vec<f32>,
    mut eval: impl FnMut([u32; 2], &[[f64; 2]], &mut [f64]),
) {
    let src = film.source(tile);
    let spp = film.spp as usize;
    let mut acc = film.accum(tile, channels);
    let mut pos = Vec::with_capacity(spp);
    let mut weight = Vec::with_capacity(spp);
    let mut values = Vec::with_capacity(spp * channels);
    for sy in src.y0..src.y1 {
        for sx in src.x0..src.x1 {
            pos.clear();
            weight.clear();
            film.pixel_samples(sx, sy, &mut pos, &mut weight);
            values.resize(pos.len() * channels, 0.0);
            eval(film.sampler_pixel(sx, sy), &pos, &mut values);
            let view = View {
                rect: Rect {
                    x0: sx,
                    y0: sy,
                    x1: sx + 1,
                    y1: sy + 1,
                },
                spp,
                pos: &pos,
                weight: &weight,
                values: &values,
                channels,
            };
            film.accumulate(tile, &view, &mut acc);
        }
    }
    *out = Film::resolve(&acc, tile);
}

crate::simd::dispatch!(render_tile, render_tile_body, (film: &Film, tile: Rect, scene: &dyn Signal, out: &mut Vec<f32>), []);

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cancel::NEVER;
    use crate::options::Options;
    use crate::scene::Scene;

    fn settings(filter: &str, mode: Mode, spp: u32, sampler: &str) -> Settings {
        Settings {
            size: [40, 24],
            spp,
            sampler: sampler.into(),
            sampler_options: Options::new(),
            seed: 5,
            filter: Filter::new(filter, &Options::new()).unwrap(),
            mode,
            memory_limit: 1 << 30,
        }
    }

    #[test]
    fn constant_scene_is_reproduced_exactly() {
        struct Half;
        impl Signal for Half {
            fn eval_batch(&self, _: &[[f64; 2]], out: &mut [f64]) {
                out.fill(0.5);
            }
        }
        for mode in [Mode::Splat, Mode::Importance] {
            for f in ["box", "gaussian", "mitchell", "lanczos"] {
                let film = film(&settings(f, mode, 4, "stratified")).unwrap();
                let img = render(&film, &Half, &NEVER, &|_| {}).unwrap();
                assert!(
                    img.data.iter().all(|&v| (v - 0.5).abs() < 1e-6),
                    "{f} {mode:?}"
                );
            }
        }
    }

    #[test]
    fn a_render_is_refused_when_its_buffers_exceed_the_limit_not_only_its_image() {
        // the 1-channel image fits (Film::new checks it) but the render also holds the tiles'
        // pixels and a 64-pixel tile accumulator with its apron per thread
        let mut s = settings("mitchell", Mode::Splat, 1, "independent");
        s.memory_limit = 40 * 24 * 4 * 2;
        let small = film(&s).unwrap();
        let side = (crate::film::TILE + 2 * (2 * small.margin() + 2)) as u128;
        let needed = 40 * 24 * 8 + rayon::current_num_threads() as u128 * side * side * 2 * 8;
        match render(
            &small,
            &Scene::new("zoneplate", &Options::new(), s.size).unwrap(),
            &NEVER,
            &|_| {},
        ) {
            Err(crate::Error::MemoryLimit {
                needed: n, limit, ..
            }) => {
                assert_eq!((n, limit), (needed, s.memory_limit));
            }
            other => panic!("{other:?}"),
        }
        s.memory_limit = needed as u64;
        let film = film(&s).unwrap();
        assert!(render(
            &film,
            &Scene::new("zoneplate", &Options::new(), s.size).unwrap(),
            &NEVER,
            &|_| {}
        )
        .is_ok());
    }

    #[test]
    fn develop_equals_render() {
        let s = settings("mitchell", Mode::Splat, 8, "zsobol");
        let film = film(&s).unwrap();
        let scene = Scene::new("zoneplate", &Options::new(), s.size).unwrap();
        let a = render(&film, &scene, &NEVER, &|_| {}).unwrap();
        let (pos, w) = film.positions().unwrap();
        let v: Vec<f64> = pos.iter().map(|p| scene.eval(p[0], p[1])).collect();
        let b = film.develop(&pos, &w, &v, 1).unwrap();
        assert_eq!(a, b);
        assert_eq!(pos.len() as u64, film.sample_count());
    }

    #[test]
    fn box_splat_is_the_pixel_mean() {
        // Box of radius 1/2 in splat mode: each sample reaches exactly its own pixel.
        let s = settings("box", Mode::Splat, 16, "independent");
        let film = film(&s).unwrap();
        assert_eq!(film.margin(), 0);
        let scene = Scene::new("zoneplate", &Options::new(), s.size).unwrap();
        let img = render(&film, &scene, &NEVER, &|_| {}).unwrap();
        let (pos, _) = film.positions().unwrap();
        let px = 40 * 3 + 7;
        let mean: f64 = pos[px * 16..(px + 1) * 16]
            .iter()
            .map(|p| scene.eval(p[0], p[1]))
            .sum::<f64>()
            / 16.0;
        assert!((img.data[px] as f64 - mean).abs() < 1e-6);
        for p in &pos[px * 16..(px + 1) * 16] {
            assert!(p[0] >= 7.0 && p[0] < 8.0 && p[1] >= 3.0 && p[1] < 4.0);
        }
    }
}
