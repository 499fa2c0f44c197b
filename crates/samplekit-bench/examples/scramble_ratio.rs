//! The cost ratios of the samplers' scramblings, measured interleaved: `render_samples` of a
//! 512² image at 16 spp and 8 dimensions (the `render_samples_512` benchmark's workload), each
//! round timing every case once in turn, so a drift of the machine's speed moves all cases
//! alike. Prints each case's median and the per-round ratios (min, median, max) of Halton
//! `owen` to `none` and Sobol' `owen-exact` to `owen`, the ones docs/simd.md tracks.
//!
//! `cargo run --release -p samplekit-bench --example scramble_ratio -- [rounds]` (default 15);
//! `SAMPLEKIT_ISA` picks the instruction-set level.

use samplekit::options::Value;
use samplekit::sampler::{render_samples, SamplerRequest};
use samplekit::Options;
use std::hint::black_box;
use std::time::Instant;

const CASES: [(&str, &str); 4] = [
    ("halton", "none"),
    ("halton", "owen"),
    ("sobol", "owen"),
    ("sobol", "owen-exact"),
];

fn median(v: &mut [f64]) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn main() {
    let rounds: usize = std::env::args()
        .nth(1)
        .map(|a| a.parse().expect("rounds: a positive integer"))
        .unwrap_or(15);
    assert!(rounds > 0, "rounds: a positive integer");
    let requests: Vec<SamplerRequest> = CASES
        .iter()
        .map(|&(name, scramble)| {
            let mut options = Options::new();
            options.set("scramble", Value::Str(scramble.into()));
            SamplerRequest::new(name, 16)
                .resolution([512, 512])
                .seed(1)
                .options(options)
                .round_spp(true)
        })
        .collect();
    let mut times = vec![Vec::with_capacity(rounds); CASES.len()];
    for round in 0..=rounds {
        for (req, t) in requests.iter().zip(times.iter_mut()) {
            let start = Instant::now();
            black_box(render_samples(req, 8, 1 << 32).expect("samples").len());
            // round 0 warms the caches, the page tables and the thread pool
            if round > 0 {
                t.push(start.elapsed().as_secs_f64());
            }
        }
    }
    println!(
        "level: {}",
        samplekit::simd::isa().expect("SAMPLEKIT_ISA").name()
    );
    for ((name, scramble), t) in CASES.iter().zip(&times) {
        let mut t = t.clone();
        println!("{name} {scramble}: median {:.1} ms", 1e3 * median(&mut t));
    }
    for (label, a, b) in [
        ("halton owen / none", 1, 0),
        ("sobol owen-exact / owen", 3, 2),
    ] {
        let mut r: Vec<f64> = times[a].iter().zip(&times[b]).map(|(x, y)| x / y).collect();
        let m = median(&mut r);
        println!(
            "{label}: median {m:.2}x, min {:.2}x, max {:.2}x over {rounds} rounds",
            r[0],
            r[r.len() - 1]
        );
    }
}
