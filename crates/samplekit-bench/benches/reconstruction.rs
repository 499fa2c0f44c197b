//! Reconstruction throughput: rendering the zone plate through a sampler and the Mitchell
//! filter (splat), and Lanczos-3 resampling of a 4K RGB image to 1080p.

use criterion::{black_box, criterion_group, criterion_main, Criterion, Throughput};
use samplekit::cancel::NEVER;
use samplekit::film::Mode;
use samplekit::filter::Filter;
use samplekit::image::resample::{resample_codes, Edge};
use samplekit::image::{Depth, Space};
use samplekit::render::{self, Settings};
use samplekit::scene::Scene;
use samplekit::Options;

fn render(c: &mut Criterion) {
    let mut g = c.benchmark_group("render_512x512x64_mitchell_splat");
    g.sample_size(10);
    let scene = Scene::new("zoneplate", &Options::new(), [512, 512]).unwrap();
    for name in [
        "independent",
        "pmj02bn",
        "sobol",
        "zsobol",
        "stratified",
        "halton",
    ] {
        let film = render::film(&Settings {
            size: [512, 512],
            spp: 64,
            sampler: name.into(),
            sampler_options: Options::new(),
            seed: 0,
            filter: Filter::new("mitchell", &Options::new()).unwrap(),
            mode: Mode::Splat,
            memory_limit: 1 << 32,
        })
        .unwrap();
        g.throughput(Throughput::Elements(film.sample_count()));
        g.bench_function(name, |b| {
            b.iter(|| black_box(render::render(&film, &scene, &NEVER, &|_| {}).unwrap()))
        });
    }
    g.finish();
}

fn resample(c: &mut Criterion) {
    let mut g = c.benchmark_group("resample_3840x2160_rgb_to_1920x1080_lanczos3");
    g.sample_size(10);
    let codes: Vec<u8> = (0..3840u32 * 2160 * 3)
        .map(|k| (k.wrapping_mul(2_654_435_761) >> 24) as u8)
        .collect();
    let f = Filter::new("lanczos", &Options::new()).unwrap();
    for (label, space) in [("srgb", Space::Stored), ("linear", Space::Linear)] {
        g.bench_function(label, |b| {
            b.iter(|| {
                black_box(
                    resample_codes(
                        &codes,
                        Depth::Eight,
                        [3840, 2160, 3],
                        [1920, 1080],
                        &f,
                        Edge::Clamp,
                        space,
                        true,
                        u64::MAX,
                    )
                    .unwrap(),
                )
            })
        });
    }
    g.finish();
}

/// The path-traced Cornell box, 128×128 at 64 spp (1 M paths of depth 5, box filter) on every
/// core: paths per second for every sampler.
fn cornell(c: &mut Criterion) {
    let mut g = c.benchmark_group("cornell_128x128x64");
    g.sample_size(10);
    g.throughput(Throughput::Elements(128 * 128 * 64));
    for info in samplekit::sampler::samplers() {
        let s = Settings {
            size: [128, 128],
            spp: 64,
            sampler: info.name.into(),
            sampler_options: Options::new(),
            seed: 1,
            filter: Filter::new("box", &Options::new()).expect("box"),
            mode: Mode::Splat,
            memory_limit: 1 << 30,
        };
        g.bench_function(info.name, |b| {
            b.iter(|| {
                black_box(
                    render::render_cornell(&s, &NEVER, &|_| {})
                        .expect("render")
                        .data[0],
                )
            })
        });
    }
    g.finish();
}

criterion_group!(benches, render, resample, cornell);
criterion_main!(benches);
