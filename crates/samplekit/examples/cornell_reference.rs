//! Renders the Cornell box's reference image, `crates/samplekit/data/cornell-64x64.exr`:
//! 64×64 pixels, box filter, the mean of two Owen-scrambled Sobol' renders (seeds 1 and 2) of
//! SPP samples per pixel each, and prints the standard error of its pixels, estimated from
//! the two independent halves (the mean's error is |a − b|/2 per pixel on average).
//!
//!     cargo run --release -p samplekit --example cornell_reference -- 32768

use samplekit::cancel::NEVER;
use samplekit::film::Mode;
use samplekit::filter::Filter;
use samplekit::render::{render_cornell, Settings};
use samplekit::Options;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let spp: u32 = std::env::args().nth(1).map_or(Ok(32768), |a| a.parse())?;
    let size = [64u32, 64];
    let half = |seed| {
        render_cornell(
            &Settings {
                size,
                spp,
                sampler: "sobol".into(),
                sampler_options: Options::new(),
                seed,
                filter: Filter::new("box", &Options::new()).expect("the box filter"),
                mode: Mode::Splat,
                memory_limit: 1 << 30,
            },
            &NEVER,
            &|_| {},
        )
    };
    let t = std::time::Instant::now();
    let (a, b) = (half(1)?, half(2)?);
    let mean: Vec<f32> = a
        .data
        .iter()
        .zip(&b.data)
        .map(|(x, y)| 0.5 * (x + y))
        .collect();
    let var: f64 = a
        .data
        .iter()
        .zip(&b.data)
        .map(|(&x, &y)| ((x - y) as f64 / 2.0).powi(2))
        .sum::<f64>()
        / a.data.len() as f64;
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/data/cornell-64x64.exr");
    let w = size[0] as usize;
    exr::prelude::write_rgb_file(path, w, size[1] as usize, |x, y| {
        let p = (y * w + x) * 3;
        (mean[p], mean[p + 1], mean[p + 2])
    })?;
    println!(
        "{path}: 2 x {spp} spp in {:.1} s; RMS standard error of a pixel {:.3e} (mean value {:.4})",
        t.elapsed().as_secs_f64(),
        var.sqrt(),
        mean.iter().map(|&v| v as f64).sum::<f64>() / mean.len() as f64
    );
    Ok(())
}
