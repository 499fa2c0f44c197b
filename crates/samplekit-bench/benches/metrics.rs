//! Criterion benchmarks of the metrics at the sizes of the README's table (the ratios against
//! scipy come from `benches/vs_scipy.py`, which runs both in one process).

use criterion::{black_box, criterion_group, criterion_main, Criterion};
use samplekit::metrics::{distance, l2, spectrum, star, Points, NEVER};
use samplekit::points::{generate, GenerateRequest};
use samplekit::PointSet;

fn set(pattern: &str, n: u64, d: usize) -> PointSet {
    generate(&GenerateRequest::new(pattern, n, d).seed(1)).expect("points")
}

fn metrics(c: &mut Criterion) {
    let one = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .expect("pool");
    let mut g = c.benchmark_group("metrics");
    g.sample_size(10);
    let s8 = set("sobol", 4096, 8);
    let p8 = Points::new(&s8.data, s8.n, s8.d).expect("points");
    for (kind, name) in l2::L2Kind::ALL {
        g.bench_function(format!("{name}-4096x8-1thread"), |b| {
            b.iter(|| {
                one.install(|| {
                    l2::l2_discrepancy(black_box(&p8), kind, l2::Algorithm::Warnock, &NEVER)
                })
            })
        });
        g.bench_function(format!("{name}-4096x8-all"), |b| {
            b.iter(|| l2::l2_discrepancy(black_box(&p8), kind, l2::Algorithm::Warnock, &NEVER))
        });
    }
    let big = set("sobol", 1 << 20, 2);
    let pb = Points::new(&big.data, big.n, big.d).expect("points");
    g.bench_function("l2star-heinrich-2^20x2", |b| {
        b.iter(|| {
            l2::l2_discrepancy(
                black_box(&pb),
                l2::L2Kind::L2Star,
                l2::Algorithm::Heinrich,
                &NEVER,
            )
        })
    });
    let s14 = set("sobol", 1 << 14, 2);
    let p14 = Points::new(&s14.data, s14.n, s14.d).expect("points");
    g.bench_function("star-exact-2^14x2", |b| {
        b.iter(|| star::star_discrepancy(black_box(&p14), &star::StarOptions::default(), &NEVER))
    });
    let s2 = set("sobol", 4096, 2);
    let p2 = Points::new(&s2.data, s2.n, s2.d).expect("points");
    g.bench_function("mindist-4096x2", |b| {
        b.iter(|| distance::min_distance(black_box(&p2), false, &NEVER))
    });
    let m6 = set("random", 1_000_000, 2);
    let pm = Points::new(&m6.data, m6.n, m6.d).expect("points");
    g.bench_function("mindist-10^6x2", |b| {
        b.iter(|| distance::min_distance(black_box(&pm), false, &NEVER))
    });
    g.bench_function("periodogram-4096-256^2", |b| {
        b.iter(|| spectrum::periodogram_2d(black_box(&p2), (0, 1), 256, &NEVER))
    });
    g.finish();
}

/// The exact star discrepancy of Sobol' sets by DEM at the sizes of the README's table, on
/// every core. `cargo bench -p samplekit-bench --bench metrics -- star-dem`
fn star_dem(c: &mut Criterion) {
    let mut g = c.benchmark_group("star-dem");
    g.sample_size(10);
    let opts = star::StarOptions {
        method: star::StarMethod::Exact,
        max_seconds: 1e6,
        ..Default::default()
    };
    for (d, n) in [
        (3usize, 4096u64),
        (4, 1024),
        (5, 512),
        (6, 256),
        (7, 128),
        (8, 64),
    ] {
        let s = set("sobol", n, d);
        let p = Points::new(&s.data, s.n, s.d).expect("points");
        g.bench_function(format!("{n}x{d}"), |b| {
            b.iter(|| star::star_discrepancy(black_box(&p), &opts, &NEVER))
        });
    }
    g.finish();
}

/// Star-discrepancy bounds of 1024 Sobol' points in 5D to ε = 0.05 (the README's target: under
/// 10 s), threshold accepting and bracketing together, on every core.
/// `cargo bench -p samplekit-bench --bench metrics -- star-bounds`
fn star_bounds(c: &mut Criterion) {
    let mut g = c.benchmark_group("star-bounds");
    g.sample_size(10);
    let opts = star::StarOptions {
        method: star::StarMethod::Bounds { epsilon: 0.05 },
        max_seconds: 10.0,
        ..Default::default()
    };
    let s = set("sobol", 1024, 5);
    let p = Points::new(&s.data, s.n, s.d).expect("points");
    g.bench_function("1024x5-eps0.05", |b| {
        b.iter(|| star::star_discrepancy(black_box(&p), &opts, &NEVER))
    });
    g.finish();
}

criterion_group!(benches, metrics, star_dem, star_bounds);
criterion_main!(benches);
