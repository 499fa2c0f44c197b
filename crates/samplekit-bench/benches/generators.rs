//! Criterion benchmarks of the generators. `owen_single_point` compares random-access
//! Owen-scrambled Sobol' with the `sobol_burley` crate in the same run.

use criterion::{black_box, criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use samplekit::lowdiscrepancy::Scramble;
use samplekit::points::sobol::Sobol;
use samplekit::points::{generate, GenerateRequest};
use samplekit::{Options, Value};

fn req(pattern: &str, n: u64, d: usize, opts: &[(&str, Value)]) -> GenerateRequest {
    let mut o = Options::new();
    for (k, v) in opts {
        o.set(k, v.clone());
    }
    GenerateRequest::new(pattern, n, d).seed(1).options(o)
}

fn bulk(c: &mut Criterion) {
    let mut g = c.benchmark_group("bulk");
    g.sample_size(20);
    let s = |x: &str| Value::Str(x.into());
    let cases: Vec<(&str, GenerateRequest)> = vec![
        ("sobol-owen-2x2^20", req("sobol", 1 << 20, 2, &[])),
        (
            "sobol-lms-2x2^20",
            req("sobol", 1 << 20, 2, &[("scramble", s("lms"))]),
        ),
        ("sobol-owen-32x2^16", req("sobol", 1 << 16, 32, &[])),
        (
            "sobol-lms-32x2^16",
            req("sobol", 1 << 16, 32, &[("scramble", s("lms"))]),
        ),
        ("halton-permute-2x2^20", req("halton", 1 << 20, 2, &[])),
        ("lhs-2x2^20", req("lhs", 1 << 20, 2, &[])),
        ("random-2x2^20", req("random", 1 << 20, 2, &[])),
        ("lattice-sequence-8x2^20", req("lattice", 1 << 20, 8, &[])),
        (
            "poisson-r0.01",
            req("poisson", u64::MAX, 2, &[("radius", Value::Float(0.01))]),
        ),
    ];
    for (name, r) in cases {
        g.throughput(Throughput::Elements(r.n.min(1 << 20) * r.d as u64));
        g.bench_function(name, |b| b.iter(|| generate(black_box(&r)).unwrap()));
    }
    g.finish();
}

/// Maximal Poisson disk sets in 4 to 6 dimensions (the line-dart gap filling), the unit
/// cube, seed 1: the targets are 4D r = 0.1, 5D r = 0.1 and 6D r = 0.3 (the 5D one
/// takes about a minute here and is left to `samplekit generate poisson -d 5 --opt radius=0.1`).
fn poisson_high_dimensions(c: &mut Criterion) {
    let mut g = c.benchmark_group("poisson_high_dimensions");
    g.sample_size(10);
    for (d, r) in [(4usize, 0.1), (5, 0.2), (6, 0.4), (6, 0.3)] {
        let rq = req("poisson", u64::MAX, d, &[("radius", Value::Float(r))]);
        g.bench_function(format!("poisson-{d}d-r{r}"), |b| {
            b.iter(|| generate(black_box(&rq)).unwrap())
        });
    }
    g.finish();
}

fn owen_single_point(c: &mut Criterion) {
    let mut g = c.benchmark_group("owen_single_point");
    let n = 4096u32;
    g.throughput(Throughput::Elements(n as u64 * 4));
    for (name, shuffle) in [("samplekit", false), ("samplekit-shuffled", true)] {
        let sk = Sobol::new(4, 32, Scramble::Owen, 7, false, shuffle).unwrap();
        g.bench_with_input(BenchmarkId::new(name, "f64"), &sk, |b, sk| {
            b.iter(|| {
                let mut acc = 0.0;
                for i in 0..n {
                    for j in 0..4 {
                        acc += sk.sample(black_box(i as u64), j);
                    }
                }
                acc
            })
        });
    }
    g.bench_function(BenchmarkId::new("sobol_burley", "f32"), |b| {
        b.iter(|| {
            let mut acc = 0.0f32;
            for i in 0..n {
                for j in 0..4 {
                    acc += sobol_burley::sample(black_box(i), j, 7);
                }
            }
            acc
        })
    });
    g.finish();
}

/// Fast CBC constructions (product weights j^-2, alpha = 2).
fn lattice_cbc(c: &mut Criterion) {
    use samplekit::points::lattice::cbc;
    let mut g = c.benchmark_group("lattice_cbc");
    g.sample_size(10);
    for (name, n, d) in [
        ("2^20-d32", 1u64 << 20, 32usize),
        ("2^16-d1000", 1 << 16, 1000),
        ("prime-1048573-d32", 1_048_573, 32),
    ] {
        let w: Vec<f64> = (1..=d).map(|j| 1.0 / (j * j) as f64).collect();
        g.bench_function(name, |b| {
            b.iter(|| cbc::cbc(black_box(n), d, &w, 2).unwrap())
        });
    }
    g.finish();
}

criterion_group!(
    benches,
    bulk,
    poisson_high_dimensions,
    owen_single_point,
    lattice_cbc
);
criterion_main!(benches);
