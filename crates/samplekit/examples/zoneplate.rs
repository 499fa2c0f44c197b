//! The zone plate rendered through the public API: a sampler, a filter, the film, the exact
//! reference, the PSNR, and the image written as a binary PGM.
//!
//! ```sh
//! cargo run --release -p samplekit --example zoneplate -- [SAMPLER] [SPP] [OUT.pgm]
//! ```

use samplekit::cancel::NEVER;
use samplekit::film::Mode;
use samplekit::filter::Filter;
use samplekit::image::{linear_to_srgb, mse, psnr, Image};
use samplekit::render::{film, reference, render, Settings};
use samplekit::scene::Scene;
use samplekit::{Options, Result};

fn main() {
    if let Err(e) = run() {
        eprintln!("zoneplate: {e}");
        std::process::exit(2);
    }
}

fn run() -> Result<()> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let sampler = args.first().map_or("zsobol", String::as_str);
    let spp = match args.get(1) {
        Some(s) => s
            .parse()
            .map_err(|_| samplekit::Error::invalid("spp", format!("{s:?} is not a count")))?,
        None => 16,
    };
    let out = args.get(2).map_or("zoneplate.pgm", String::as_str);
    let size = [256, 256];

    let filter = Filter::new("mitchell", &Options::new())?;
    let scene = Scene::new("zoneplate", &Options::new(), size)?;
    let film = film(&Settings {
        size,
        spp,
        sampler: sampler.to_string(),
        sampler_options: Options::new(),
        seed: 1,
        filter: filter.clone(),
        mode: Mode::Splat,
        memory_limit: samplekit::memory::default_memory_limit(),
    })?;
    let image = render(&film, &scene, &NEVER, &|_| {})?;
    let (exact, _) = reference(&scene, &filter, 1024, 1 << 30, &NEVER, &|_| {})?;
    println!(
        "{sampler}, {} spp, Mitchell: PSNR {:.2} dB against the exact image",
        film.spp(),
        psnr(mse(&image, &exact)?)
    );
    write_pgm(&image, out)?;
    println!("wrote {out}");
    Ok(())
}

/// The image as an 8-bit sRGB binary PGM.
fn write_pgm(img: &Image, path: &str) -> Result<()> {
    let mut bytes = format!("P5\n{} {}\n255\n", img.width, img.height).into_bytes();
    bytes.extend(
        img.data
            .iter()
            .map(|&v| (linear_to_srgb(v.clamp(0.0, 1.0)) * 255.0 + 0.5) as u8),
    );
    samplekit::files::atomic_write(std::path::Path::new(path), &bytes)
}
