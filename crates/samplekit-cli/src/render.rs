//! `samplekit render` (a test scene through a sampler, a filter and the film) and
//! `samplekit resample` (an image file to a new size).

use crate::analyze::parse_options;
use crate::error::CliError;
use crate::imageio::{self, Kind, Loaded, Pixels};
use crate::json::{self, Json};
use clap::Args;
use samplekit::cancel::NEVER;
use samplekit::film::Mode;
use samplekit::filter::{self, Filter};
use samplekit::image::{self, resample::Edge, Depth, Image, Space};
use samplekit::render::{self, Reference, Settings};
use samplekit::sampler;
use samplekit::scene::{self, Scene};
use std::io::IsTerminal;
use std::path::PathBuf;

#[derive(Args)]
pub struct RenderArgs {
    /// Test scene: zoneplate, checkerboard, siemens, disk, edge, or cornell (the path-traced
    /// Cornell box, RGB)
    #[arg(long, default_value = "zoneplate")]
    pub scene: String,
    /// Scene option KEY=VALUE (repeatable), e.g. --scene-opt frequency=0.5
    #[arg(long = "scene-opt", value_name = "KEY=VALUE")]
    pub scene_opts: Vec<String>,
    /// Sampler (see `samplekit samplers`)
    #[arg(long, default_value = "zsobol")]
    pub sampler: String,
    /// Sampler option KEY=VALUE (repeatable)
    #[arg(long = "opt", value_name = "KEY=VALUE")]
    pub opts: Vec<String>,
    /// Samples per pixel
    #[arg(long, default_value_t = 16)]
    pub spp: u32,
    /// Reconstruction filter: box, triangle, gaussian, mitchell, catmull-rom, lanczos, sinc
    #[arg(long, default_value = "mitchell")]
    pub filter: String,
    /// Filter option KEY=VALUE (repeatable), e.g. --filter-opt radius=1.5
    #[arg(long = "filter-opt", value_name = "KEY=VALUE")]
    pub filter_opts: Vec<String>,
    /// splat (every pixel in the filter's reach) or importance (filter importance sampling)
    #[arg(long = "filter-mode", default_value = "splat")]
    pub mode: String,
    /// Image size WIDTHxHEIGHT
    #[arg(long, default_value = "512x512")]
    pub size: String,
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Output PNG (8-bit sRGB)
    #[arg(short = 'o', long, default_value = "render.png")]
    pub output: PathBuf,
    /// Dither the 8-bit output (±½ code of hashed noise before rounding)
    #[arg(long)]
    pub dither: bool,
    /// Also write the linear image as 32-bit float OpenEXR
    #[arg(long)]
    pub exr: Option<PathBuf>,
    /// Compare with the reference (exact where the scene allows, else sampled): MSE, PSNR
    #[arg(long)]
    pub reference: bool,
    /// Samples per pixel of a sampled reference
    #[arg(long = "reference-spp", default_value_t = 1024)]
    pub reference_spp: u32,
    /// Write |render − reference| × --error-scale as a grey PNG (implies --reference)
    #[arg(long = "error-map")]
    pub error_map: Option<PathBuf>,
    #[arg(long = "error-scale", default_value_t = 4.0)]
    pub error_scale: f64,
    /// Print the summary as JSON
    #[arg(long)]
    pub json: bool,
    /// Largest image or sample buffer allowed, in bytes (suffixes K, M, G; default: half of
    /// the memory this process may use)
    #[arg(long)]
    pub memory_limit: Option<String>,
}

#[derive(Args)]
pub struct ResampleArgs {
    /// Input image (.png 8/16-bit or .exr)
    pub input: PathBuf,
    /// Output image (.png or .exr)
    #[arg(short = 'o', long)]
    pub output: PathBuf,
    /// Output size WIDTHxHEIGHT
    #[arg(long, conflicts_with = "scale")]
    pub size: Option<String>,
    /// Scale factor (0.5 halves each side)
    #[arg(long)]
    pub scale: Option<f64>,
    /// Filter (default lanczos, radius 3)
    #[arg(long, default_value = "lanczos")]
    pub filter: String,
    #[arg(long = "filter-opt", value_name = "KEY=VALUE")]
    pub filter_opts: Vec<String>,
    /// Filter in linear light: decode sRGB, filter, encode (the default for PNG input)
    #[arg(long, conflicts_with = "srgb")]
    pub linear: bool,
    /// Filter the stored values as they are (what most tools do)
    #[arg(long)]
    pub srgb: bool,
    /// Beyond the border: clamp, wrap, black, or renormalize (drop outside taps, as Pillow)
    #[arg(long, default_value = "clamp")]
    pub edge: String,
    /// Bit depth of PNG output: 8 or 16 (default: the input's)
    #[arg(long)]
    pub bits: Option<u32>,
    #[arg(long)]
    pub memory_limit: Option<String>,
}

pub(crate) fn progress_bar(total: u64) -> Option<indicatif::ProgressBar> {
    let forced = std::env::var("SAMPLEKIT_PROGRESS").is_ok_and(|v| v == "always");
    (forced || std::io::stderr().is_terminal()).then(|| {
        let pb = indicatif::ProgressBar::new(total);
        if let Ok(style) =
            indicatif::ProgressStyle::with_template("{msg} [{bar:40}] {percent}% {eta}")
        {
            pb.set_style(style);
        }
        pb
    })
}

fn filter_of(name: &str, opts: &[String]) -> Result<Filter, CliError> {
    let info = filter::filter_info(name)?;
    let options = parse_options(&format!("filter '{}'", info.name), info.options, opts)?;
    let f = Filter::new(info.name, &options)?;
    for w in f.warnings() {
        eprintln!("samplekit: warning: {w}");
    }
    Ok(f)
}

fn png_path(path: &std::path::Path, what: &str) -> Result<(), CliError> {
    match imageio::kind_of(path) {
        Ok(Kind::Png) => Ok(()),
        _ => Err(format!("{what} {} must end in .png", path.display()).into()),
    }
}

/// Writes a one-channel linear image as 8-bit sRGB grey PNG.
fn write_srgb_png(
    path: &std::path::Path,
    img: &Image,
    dither: Option<u64>,
) -> Result<(), CliError> {
    let codes = image::encode(&img.data, Depth::Eight, 1, None, Space::Linear, dither);
    imageio::write_png(path, img.width, img.height, 1, &codes, Depth::Eight)
}

/// The output paths' extensions and the error scale, checked before anything renders.
fn check_outputs(a: &RenderArgs) -> Result<(), CliError> {
    png_path(&a.output, "-o")?;
    if let Some(p) = &a.error_map {
        png_path(p, "--error-map")?;
    }
    if let Some(p) = &a.exr {
        if !matches!(imageio::kind_of(p), Ok(Kind::Exr)) {
            return Err(format!("--exr {} must end in .exr", p.display()).into());
        }
    }
    if !(a.error_scale.is_finite() && a.error_scale > 0.0) {
        return Err(format!(
            "--error-scale = {} is out of range: a positive number",
            a.error_scale
        )
        .into());
    }
    Ok(())
}

/// The MSE of `img` against the scene's reference (exact, or supersampled at
/// `--reference-spp`), writing the error map when asked.
fn compare_with_reference(
    a: &RenderArgs,
    scene: &Scene,
    filter: &Filter,
    img: &Image,
    memory_limit: u64,
) -> Result<(f64, Reference), CliError> {
    let spp = sampler::effective_spp(sampler::sampler_info("stratified")?, a.reference_spp)
        .map_err(|e| format!("--reference-spp: {e}"))?;
    let pb = progress_bar(0);
    let (reference, kind) = render::reference(scene, filter, spp, memory_limit, &NEVER, &|n| {
        if let Some(pb) = &pb {
            pb.inc(n)
        }
    })?;
    if let Some(pb) = pb {
        pb.finish_and_clear();
    }
    let mse = image::mse(img, &reference)?;
    if let Some(p) = &a.error_map {
        let mut err = image::error_map(img, &reference)?;
        for v in &mut err.data {
            *v *= a.error_scale as f32;
        }
        let codes = image::encode(&err.data, Depth::Eight, 1, None, Space::Stored, None);
        imageio::write_png(p, err.width, err.height, 1, &codes, Depth::Eight)?;
    }
    Ok((mse, kind))
}

/// The render's line (or JSON with `--json`): what was drawn, how fast, and the comparison.
#[allow(clippy::too_many_arguments)]
fn print_render(
    a: &RenderArgs,
    sampler: &str,
    film: &samplekit::film::Film,
    scene: &Scene,
    filter: &Filter,
    mode: Mode,
    size: [u32; 2],
    seconds: f64,
    compare: Option<(f64, Reference)>,
) {
    let samples = film.sample_count();
    if a.json {
        let reference = match compare {
            None => Json::Null,
            Some((mse, kind)) => json::obj(vec![
                (
                    "kind",
                    json::text(match kind {
                        Reference::Exact => "exact".into(),
                        Reference::Sampled(_) => "sampled".into(),
                    }),
                ),
                (
                    "spp",
                    match kind {
                        Reference::Exact => Json::Null,
                        Reference::Sampled(s) => json::int(s),
                    },
                ),
                ("mse", json::num(mse)),
                ("psnr", json::num(image::psnr(mse))),
            ]),
        };
        let params: Vec<(String, Json)> = filter
            .params()
            .iter()
            .map(|(k, v)| (k.to_string(), json::num(*v)))
            .collect();
        let out = json::obj(vec![
            ("scene", json::text(scene.name().into())),
            ("sampler", json::text(sampler.into())),
            ("spp", json::int(film.spp())),
            ("filter", json::text(filter.name().into())),
            ("filter_params", json::object(params)),
            ("mode", json::text(mode.name().into())),
            (
                "size",
                Json::Array(vec![json::int(size[0]), json::int(size[1])]),
            ),
            ("seed", json::int(a.seed)),
            ("samples", json::int(samples)),
            ("seconds", json::num(seconds)),
            ("samples_per_second", json::num(samples as f64 / seconds)),
            ("output", json::text(a.output.display().to_string())),
            ("reference", reference),
        ]);
        crate::say(&(json::render(&out) + "\n"));
    } else {
        let mut line = format!(
            "{} {}x{}: {} at {} spp, {} filter ({}), {} samples in {:.2} s ({:.1} M samples/s) -> {}",
            scene.name(),
            size[0],
            size[1],
            sampler,
            film.spp(),
            filter.name(),
            mode.name(),
            samples,
            seconds,
            samples as f64 / seconds / 1e6,
            a.output.display()
        );
        if let Some((mse, kind)) = compare {
            let what = match kind {
                Reference::Exact => "the exact reference".to_string(),
                Reference::Sampled(s) => format!("a {s}-spp reference"),
            };
            line += &format!(
                "; MSE {mse:.3e}, PSNR {:.2} dB against {what}",
                image::psnr(mse)
            );
        }
        crate::say(&(line + "\n"));
    }
}

/// The film of a render, its sampler from the registry; a warning when spp was rounded up.
fn film_of(
    a: &RenderArgs,
    size: [u32; 2],
    memory_limit: u64,
    info: &sampler::SamplerInfo,
    sampler_options: samplekit::Options,
    filter: &Filter,
    mode: Mode,
) -> Result<samplekit::film::Film, CliError> {
    let film = render::film(&Settings {
        size,
        spp: a.spp,
        sampler: info.name.to_string(),
        sampler_options,
        seed: a.seed,
        filter: filter.clone(),
        mode,
        memory_limit,
    })?;
    if film.spp() != a.spp {
        eprintln!(
            "samplekit: warning: {} needs a power-of-two spp; using {}",
            info.name,
            film.spp()
        );
    }
    Ok(film)
}

/// Runs `render` with a progress bar labelled `label` (on a terminal): the image and the
/// seconds it took.
fn with_progress(
    film: &samplekit::film::Film,
    label: String,
    render: impl FnOnce(&(dyn Fn(u64) + Sync)) -> samplekit::Result<Image>,
) -> Result<(Image, f64), CliError> {
    let pb = progress_bar(film.sample_count());
    if let Some(pb) = &pb {
        pb.set_message(label);
    }
    let t = std::time::Instant::now();
    let img = render(&|n| {
        if let Some(pb) = &pb {
            pb.inc(n)
        }
    })?;
    let seconds = t.elapsed().as_secs_f64();
    if let Some(pb) = pb {
        pb.finish_and_clear();
    }
    Ok((img, seconds))
}

pub fn render(a: RenderArgs) -> Result<(), CliError> {
    let size = crate::samples::two(&a.size, 'x', "--size")?;
    let memory_limit = crate::memory_limit(&a.memory_limit)?;
    if a.scene == "cornell" {
        return render_cornell(&a, size, memory_limit);
    }
    let sinfo = scene::scenes()
        .iter()
        .find(|s| s.name == a.scene)
        .ok_or_else(|| {
            let names: Vec<&str> = scene::listing().map(|s| s.0).collect();
            samplekit::Error::unknown("scene", &a.scene, &names).to_string()
        })?;
    let scene_options = parse_options(
        &format!("scene '{}'", sinfo.name),
        sinfo.options,
        &a.scene_opts,
    )?;
    let info = sampler::sampler_info(&a.sampler)?;
    let sampler_options =
        parse_options(&format!("sampler '{}'", info.name), info.options, &a.opts)?;
    let filter = filter_of(&a.filter, &a.filter_opts)?;
    let mode = Mode::parse(&a.mode)?;
    check_outputs(&a)?;
    let scene = Scene::new(sinfo.name, &scene_options, size)?;
    let film = film_of(&a, size, memory_limit, info, sampler_options, &filter, mode)?;
    let label = format!("{} {} spp", info.name, film.spp());
    let (img, seconds) = with_progress(&film, label, |progress| {
        render::render(&film, &scene, &NEVER, progress)
    })?;
    let dither = a.dither.then_some(a.seed ^ 0x6469_7468);
    write_srgb_png(&a.output, &img, dither)?;
    if let Some(p) = &a.exr {
        imageio::write_exr(p, img.width, img.height, 1, &img.data)?;
    }
    let compare = if a.reference || a.error_map.is_some() {
        Some(compare_with_reference(
            &a,
            &scene,
            &filter,
            &img,
            memory_limit,
        )?)
    } else {
        None
    };
    print_render(
        &a, info.name, &film, &scene, &filter, mode, size, seconds, compare,
    );
    Ok(())
}

/// `render --scene cornell`: the path-traced Cornell box (RGB), compared with the shipped
/// reference when asked.
fn render_cornell(a: &RenderArgs, size: [u32; 2], memory_limit: u64) -> Result<(), CliError> {
    if let Some(o) = a.scene_opts.first() {
        return Err(format!("--scene-opt {o}: scene 'cornell' has no options").into());
    }
    let info = sampler::sampler_info(&a.sampler)?;
    let sampler_options =
        parse_options(&format!("sampler '{}'", info.name), info.options, &a.opts)?;
    let filter = filter_of(&a.filter, &a.filter_opts)?;
    let mode = Mode::parse(&a.mode)?;
    check_outputs(a)?;
    let compare = a.reference || a.error_map.is_some();
    let reference_size = samplekit::scene::cornell::REFERENCE_SIZE;
    if compare && (size != reference_size || filter.name() != "box" || mode != Mode::Splat) {
        return Err(
            "--reference for scene 'cornell' needs --size 64x64 --filter box \
                    --filter-mode splat (the settings of its shipped reference)"
                .into(),
        );
    }
    let film = film_of(a, size, memory_limit, info, sampler_options, &filter, mode)?;
    let scene = samplekit::scene::cornell::Cornell::new(size);
    let label = format!("cornell {} {} spp", info.name, film.spp());
    let (img, seconds) = with_progress(&film, label, |progress| {
        render::render_integrand(&film, &scene, &NEVER, progress)
    })?;
    let dither = a.dither.then_some(a.seed ^ 0x6469_7468);
    let codes = image::encode(&img.data, Depth::Eight, 3, None, Space::Linear, dither);
    imageio::write_png(&a.output, img.width, img.height, 3, &codes, Depth::Eight)?;
    if let Some(p) = &a.exr {
        imageio::write_exr(p, img.width, img.height, 3, &img.data)?;
    }
    let mse = if compare {
        let reference = samplekit::scene::cornell::reference()?;
        if let Some(p) = &a.error_map {
            let mut err = image::error_map(&img, &reference)?;
            for v in &mut err.data {
                *v *= a.error_scale as f32;
            }
            let codes = image::encode(&err.data, Depth::Eight, 1, None, Space::Stored, None);
            imageio::write_png(p, err.width, err.height, 1, &codes, Depth::Eight)?;
        }
        Some(image::mse(&img, &reference)?)
    } else {
        None
    };
    let paths = film.sample_count();
    if a.json {
        let out = json::obj(vec![
            ("scene", json::text("cornell".into())),
            ("sampler", json::text(info.name.into())),
            ("spp", json::int(film.spp())),
            ("filter", json::text(filter.name().into())),
            ("mode", json::text(mode.name().into())),
            (
                "size",
                Json::Array(vec![json::int(size[0]), json::int(size[1])]),
            ),
            ("seed", json::int(a.seed)),
            ("paths", json::int(paths)),
            ("seconds", json::num(seconds)),
            ("paths_per_second", json::num(paths as f64 / seconds)),
            ("output", json::text(a.output.display().to_string())),
            ("rmse", mse.map_or(Json::Null, |m| json::num(m.sqrt()))),
        ]);
        crate::say(&(json::render(&out) + "\n"));
    } else {
        let mut line = format!(
            "cornell {}x{}: {} at {} spp, {} filter ({}), {paths} paths of depth {} in {seconds:.2} s ({:.2} M paths/s) -> {}",
            size[0],
            size[1],
            info.name,
            film.spp(),
            filter.name(),
            mode.name(),
            samplekit::scene::cornell::MAX_DEPTH,
            paths as f64 / seconds / 1e6,
            a.output.display()
        );
        if let Some(mse) = mse {
            line += &format!(
                "; RMSE {:.4e} against the shipped 2 x 16384-spp reference",
                mse.sqrt()
            );
        }
        crate::say(&(line + "\n"));
    }
    Ok(())
}

pub fn resample(a: ResampleArgs) -> Result<(), CliError> {
    let memory_limit = crate::memory_limit(&a.memory_limit)?;
    let out_kind = imageio::kind_of(&a.output)?;
    imageio::kind_of(&a.input)?;
    let filter = filter_of(&a.filter, &a.filter_opts)?;
    let edge = Edge::parse(&a.edge)?;
    if let Some(b) = a.bits {
        if b != 8 && b != 16 {
            return Err(format!("--bits = {b} is out of range: 8 or 16").into());
        }
    }
    let size_of = |w: u32, h: u32| -> Result<[u32; 2], CliError> {
        match (&a.size, a.scale) {
            (Some(s), _) => crate::samples::two(s, 'x', "--size"),
            (None, Some(s)) => {
                if !(s.is_finite() && s > 0.0) {
                    return Err(format!("--scale = {s} is out of range: a positive number").into());
                }
                let side = |v: u32| ((v as f64 * s).round().max(1.0)).min(u32::MAX as f64) as u32;
                Ok([side(w), side(h)])
            }
            (None, None) => Err("give the output size with --size WxH or --scale S".into()),
        }
    };
    let max_pixels = memory_limit / 16;
    let Loaded {
        width,
        height,
        channels,
        pixels,
    } = imageio::read(&a.input, max_pixels)?;
    let size = size_of(width, height)?;
    image::check_shape(size[0], size[1], channels, memory_limit)?;
    let alpha = imageio::alpha_of(channels);
    let space = if a.srgb { Space::Stored } else { Space::Linear };
    if let (Pixels::Codes(codes, depth), Kind::Png) = (&pixels, out_kind) {
        let same_depth = match a.bits {
            Some(16) => *depth == Depth::Sixteen,
            Some(_) => *depth == Depth::Eight,
            None => true,
        };
        if same_depth {
            // codes to codes in one fused pass
            let out = image::resample::resample_codes(
                codes,
                *depth,
                [width, height, channels],
                size,
                &filter,
                edge,
                space,
                true,
                memory_limit,
            )?;
            return imageio::write_png(&a.output, size[0], size[1], channels, &out, *depth);
        }
    }
    let (data, depth) = match &pixels {
        Pixels::Codes(codes, depth) => (
            image::decode(codes, *depth, channels, alpha, space),
            Some(*depth),
        ),
        Pixels::Floats(v) => (v.clone(), None),
    };
    drop(pixels);
    let img = Image::from_vec(width, height, channels, data)?;
    let out = image::resample::resample(&img, size, &filter, edge, true, memory_limit)?;
    match out_kind {
        Kind::Exr => {
            // Floats in EXR are linear light: decode integer input even under --srgb.
            let data = match (depth, space) {
                (Some(_), Space::Stored) => out
                    .data
                    .iter()
                    .enumerate()
                    .map(|(k, &v)| {
                        if alpha == Some((k % channels as usize) as u32) {
                            v
                        } else {
                            image::srgb_to_linear(v.clamp(0.0, 1.0))
                        }
                    })
                    .collect(),
                _ => out.data,
            };
            imageio::write_exr(&a.output, size[0], size[1], channels, &data)
        }
        Kind::Png => {
            let depth = match a.bits {
                Some(16) => Depth::Sixteen,
                Some(_) => Depth::Eight,
                None => depth.unwrap_or(Depth::Eight),
            };
            // Float input is linear: encode it with sRGB unless --srgb asks for the values as they are.
            let codes = image::encode(&out.data, depth, channels, alpha, space, None);
            imageio::write_png(&a.output, size[0], size[1], channels, &codes, depth)
        }
    }
}
