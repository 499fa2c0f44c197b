//! ns per `get_2d` of every sampler on one thread: each iteration starts a pixel sample and
//! draws 8 dimension pairs (the start is amortised over them, as in a renderer).

use criterion::{black_box, criterion_group, criterion_main, Criterion, Throughput};
use samplekit::sampler::{render_samples, sampler, samplers, SamplerRequest};
use samplekit::Options;

fn get_2d(c: &mut Criterion) {
    let mut g = c.benchmark_group("get_2d");
    g.sample_size(20);
    g.throughput(Throughput::Elements(8 * 1024));
    // every sampler with its defaults, then the other scramblings of the global ones
    let mut cases: Vec<(String, Options)> = samplers()
        .iter()
        .map(|info| (info.name.to_string(), Options::new()))
        .collect();
    for (name, scramble) in [
        ("sobol", "none"),
        ("sobol", "shift"),
        ("sobol", "owen-exact"),
        ("halton", "none"),
        ("halton", "owen"),
    ] {
        let mut o = Options::new();
        o.set("scramble", samplekit::options::Value::Str(scramble.into()));
        cases.push((format!("{name}:{scramble}"), o));
    }
    for (label, options) in cases {
        let req = SamplerRequest::new(label.split(':').next().expect("name"), 16)
            .resolution([1024, 1024])
            .seed(1)
            .options(options)
            .round_spp(true);
        let mut s = sampler(&req).expect("sampler");
        g.bench_function(&label, |b| {
            let mut k = 0u32;
            b.iter(|| black_box(samplekit_bench::draw_pairs(&mut s, &mut k)))
        });
    }
    g.finish();
}

/// `render_samples` of a 512² image at 16 spp and 8 dimensions (on every core): the bulk path
/// a renderer or Python takes, for the scramblings whose cost ratios the docs track.
fn render_samples_512(c: &mut Criterion) {
    let mut g = c.benchmark_group("render_samples_512x512x16x8");
    g.sample_size(10);
    g.throughput(Throughput::Elements(512 * 512 * 16 * 8));
    for (name, scramble) in [
        ("halton", "none"),
        ("halton", "permute"),
        ("halton", "owen"),
        ("sobol", "none"),
        ("sobol", "owen"),
        ("sobol", "owen-exact"),
        ("zsobol", ""),
        ("pmj02bn", ""),
    ] {
        let mut options = Options::new();
        if !scramble.is_empty() {
            options.set("scramble", samplekit::options::Value::Str(scramble.into()));
        }
        let req = SamplerRequest::new(name, 16)
            .resolution([512, 512])
            .seed(1)
            .options(options)
            .round_spp(true);
        g.bench_function(format!("{name}:{scramble}"), |b| {
            b.iter(|| black_box(render_samples(&req, 8, 1 << 32).expect("samples").len()))
        });
    }
    g.finish();
}

criterion_group!(benches, get_2d, render_samples_512);
criterion_main!(benches);
