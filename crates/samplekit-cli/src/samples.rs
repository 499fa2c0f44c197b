//! `samplekit samples` (a sampler's samples over an image, .npy and a plot) and
//! `samplekit bluenoise` (void-and-cluster textures as PNG or .npy).

use crate::analyze::parse_options;
use crate::error::CliError;
use crate::plot;
use clap::Args;
use samplekit::points::blue_noise;
use samplekit::sampler::{self, SamplerRequest};
use std::path::PathBuf;

#[derive(Args)]
pub struct SamplesArgs {
    /// Sampler name (see `samplekit samplers`)
    pub sampler: String,
    /// Image size WIDTHxHEIGHT
    #[arg(long, default_value = "64x64")]
    pub resolution: String,
    /// Samples per pixel (rounded up to a power of two where the sampler needs one)
    #[arg(long, default_value_t = 16)]
    pub spp: u32,
    /// Dimensions per sample (0-1: position in the pixel)
    #[arg(long, default_value_t = 4)]
    pub dims: u32,
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Sampler option as key=value (repeatable)
    #[arg(long = "opt", value_name = "KEY=VALUE")]
    pub opts: Vec<String>,
    /// Write every sample as float32 .npy of shape (height, width, spp, dims)
    #[arg(short = 'o', long)]
    pub output: Option<PathBuf>,
    /// Draw one pixel's samples and the image-wide pattern of a dimension pair
    #[arg(long)]
    pub plot: Option<PathBuf>,
    /// The pixel shown in the plot, X,Y
    #[arg(long, default_value = "0,0")]
    pub pixel: String,
    /// The first dimension of the pair shown image-wide (the pair k, k+1)
    #[arg(long, default_value_t = 2)]
    pub pair: u32,
    /// Largest sample buffer allowed, in bytes (suffixes K, M, G; default: half of the memory
    /// this process may use)
    #[arg(long)]
    pub memory_limit: Option<String>,
}

#[derive(Args)]
pub struct BlueNoiseArgs {
    /// Texture side, 4..=256
    #[arg(long, default_value_t = 64)]
    pub size: usize,
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Output .png (8-bit grey) or .npy (float64 thresholds)
    #[arg(short = 'o', long)]
    pub output: PathBuf,
}

/// Two counts `AxB` (sep 'x') or `A,B` (sep ','), each 0..=2³²−1; the message names the
/// option, the text typed and the value that is wrong (a negative one included: the
/// option takes values that start with '-', so it gets here rather than to clap).
pub fn two(text: &str, sep: char, what: &str) -> Result<[u32; 2], CliError> {
    let form = if sep == 'x' { "WIDTHxHEIGHT" } else { "X,Y" };
    let bad = || -> CliError { format!("{what} = {text} is not two integers {form}").into() };
    let parts: Vec<&str> = text.split(sep).collect();
    let [a, b] = parts.as_slice() else {
        return Err(bad());
    };
    let mut out = [0u32; 2];
    for (k, t) in [a, b].iter().enumerate() {
        let v: i128 = t.trim().parse().map_err(|_| bad())?;
        out[k] = u32::try_from(v).map_err(|_| -> CliError {
            format!("{what} = {text}: {v} is out of range: each of {form} is 0..=4294967295").into()
        })?;
    }
    Ok(out)
}

pub fn samples(a: SamplesArgs) -> Result<(), CliError> {
    let info = sampler::sampler_info(&a.sampler)?;
    let options = parse_options(&format!("sampler '{}'", info.name), info.options, &a.opts)?;
    let resolution = two(&a.resolution, 'x', "--resolution")?;
    let pixel = two(&a.pixel, ',', "--pixel")?;
    samplekit::image::check_resolution(resolution)?;
    sampler::check_pixel(pixel, resolution)?;
    if a.dims == 0 || a.dims > 1 << 16 {
        return Err(format!("--dims = {} is out of range: 1..=65536", a.dims).into());
    }
    if a.plot.is_some() && a.pair + 1 >= a.dims.max(2) && a.pair >= 2 {
        return Err(format!(
            "--pair = {} needs --dims of at least {}",
            a.pair,
            a.pair + 2
        )
        .into());
    }
    let eff = sampler::effective_spp(info, a.spp)?;
    if eff != a.spp {
        eprintln!(
            "samplekit: warning: sampler '{}' needs a power-of-two spp: {} rounded up to {eff}",
            info.name, a.spp
        );
    }
    let req = SamplerRequest::new(info.name, a.spp)
        .resolution(resolution)
        .seed(a.seed)
        .options(options)
        .round_spp(true);
    let data = sampler::render_samples(&req, a.dims, crate::memory_limit(&a.memory_limit)?)?;
    let [w, h] = resolution;
    let dims = a.dims as usize;
    let spp = eff as usize;
    if let Some(path) = &a.output {
        if path.extension().and_then(|e| e.to_str()) != Some("npy") {
            return Err(format!("output {} must end in .npy", path.display()).into());
        }
        crate::output::write_npy_f32(path, &[h as usize, w as usize, spp, dims], &data)?;
    }
    if let Some(path) = &a.plot {
        let at = |x: u32, y: u32, i: usize, k: usize| {
            data[((y as usize * w as usize + x as usize) * spp + i) * dims + k]
        };
        let one: Vec<(f64, f64)> = (0..spp)
            .map(|i| {
                (
                    at(pixel[0], pixel[1], i, 0) as f64,
                    at(pixel[0], pixel[1], i, 1) as f64,
                )
            })
            .collect();
        let k = a.pair as usize;
        // image-wide: film positions of every sample, or sample 0's pair k of every pixel
        let wide: Vec<(f64, f64)> = if k < 2 || k + 1 >= dims {
            (0..h)
                .flat_map(|y| (0..w).flat_map(move |x| (0..spp).map(move |i| (x, y, i))))
                .map(|(x, y, i)| {
                    (
                        (x as f64 + at(x, y, i, 0) as f64) / w as f64,
                        (y as f64 + at(x, y, i, 1) as f64) / h as f64,
                    )
                })
                .collect()
        } else {
            (0..h)
                .flat_map(|y| (0..w).map(move |x| (x, y)))
                .map(|(x, y)| (at(x, y, 0, k) as f64, at(x, y, 0, k + 1) as f64))
                .collect()
        };
        let wide_title = if k < 2 || k + 1 >= dims {
            format!("film positions of all {} samples", wide.len())
        } else {
            format!("dims {k},{} of sample 0 in every pixel", k + 1)
        };
        plot::two_scatters(
            path,
            &format!(
                "{}: pixel ({}, {}), {spp} spp, offsets",
                info.name, pixel[0], pixel[1]
            ),
            &one,
            &wide_title,
            &wide,
        )?;
    }
    if a.output.is_none() && a.plot.is_none() {
        println!(
            "{}: {}x{} pixels, {spp} spp, {dims} dims = {} values (write them with -o FILE.npy, draw with --plot FILE.png)",
            info.name, w, h, data.len()
        );
    }
    Ok(())
}

pub fn bluenoise(a: BlueNoiseArgs) -> Result<(), CliError> {
    let ext = a
        .output
        .extension()
        .and_then(|e| e.to_str())
        .map(|e| e.to_ascii_lowercase());
    if !matches!(ext.as_deref(), Some("png") | Some("npy")) {
        return Err(format!("output {} must end in .png or .npy", a.output.display()).into());
    }
    let t = blue_noise::blue_noise_texture(a.size, a.seed)?;
    if ext.as_deref() == Some("npy") {
        let set = samplekit::PointSet {
            n: a.size,
            d: a.size,
            data: t,
        };
        crate::output::write(&a.output, &set)
    } else {
        let rgb: Vec<u8> = t.iter().flat_map(|&v| [(v * 256.0) as u8; 3]).collect();
        plot::write_png(&a.output, &rgb, a.size as u32, a.size as u32)
    }
}
