//! Times one render: `cargo run --release --example profile_render -- [sampler] [spp] [size] [filter] [mode]`.
use samplekit::cancel::NEVER;
use samplekit::film::Mode;
use samplekit::filter::Filter;
use samplekit::render::{self, Settings};
use samplekit::scene::Scene;
use samplekit::Options;

fn main() {
    let a: Vec<String> = std::env::args().collect();
    let sampler = a.get(1).map_or("zsobol", |s| s.as_str());
    let spp: u32 = a.get(2).map_or(64, |s| s.parse().unwrap());
    let size: u32 = a.get(3).map_or(1024, |s| s.parse().unwrap());
    let filter = a.get(4).map_or("mitchell", |s| s.as_str());
    let mode = Mode::parse(a.get(5).map_or("splat", |s| s.as_str())).unwrap();
    let s = Settings {
        size: [size, size],
        spp,
        sampler: sampler.into(),
        sampler_options: Options::new(),
        seed: 0,
        filter: Filter::new(filter, &Options::new()).unwrap(),
        mode,
        memory_limit: 8 << 30,
    };
    let film = render::film(&s).unwrap();
    let scene = Scene::new("zoneplate", &Options::new(), s.size).unwrap();
    let t = std::time::Instant::now();
    let img = render::render(&film, &scene, &NEVER, &|_| {}).unwrap();
    let dt = t.elapsed().as_secs_f64();
    let n = film.sample_count() as f64;
    println!(
        "{sampler} {filter} {:?}: {:.3} s, {:.1} M samples/s (checksum {:.6})",
        mode,
        dt,
        n / dt / 1e6,
        img.data.iter().map(|&v| v as f64).sum::<f64>()
    );
}
