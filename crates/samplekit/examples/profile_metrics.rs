//! Times the metrics at the sizes of the README's table (a quick look; the numbers of record
//! come from `cargo bench -p samplekit-bench --bench metrics` and `benches/vs_scipy.py`).
use samplekit::metrics::{distance, l2, spectrum, star, Points, NEVER};
use samplekit::points::{generate, GenerateRequest};
use std::time::Instant;

/// The best of five runs.
fn time<T>(name: &str, f: impl Fn() -> T) -> T {
    let mut best = f64::INFINITY;
    let mut v = None;
    for _ in 0..5 {
        let t = Instant::now();
        v = Some(f());
        best = best.min(t.elapsed().as_secs_f64());
    }
    println!("{name:40} {:10.3} ms", best * 1e3);
    v.expect("ran")
}

fn main() {
    let set = |n: u64, d: usize| generate(&GenerateRequest::new("sobol", n, d).seed(1)).unwrap();
    let s8 = set(4096, 8);
    let p8 = Points::new(&s8.data, s8.n, s8.d).unwrap();
    for (kind, name) in l2::L2Kind::ALL {
        time(&format!("{name} n=4096 d=8"), || {
            l2::l2_discrepancy(&p8, kind, l2::Algorithm::Warnock, &NEVER).unwrap()
        });
    }
    let big = set(1 << 20, 2);
    let pb = Points::new(&big.data, big.n, big.d).unwrap();
    time("l2star heinrich n=2^20 d=2", || {
        l2::l2_discrepancy(&pb, l2::L2Kind::L2Star, l2::Algorithm::Heinrich, &NEVER).unwrap()
    });
    let s14 = set(1 << 14, 2);
    let p14 = Points::new(&s14.data, s14.n, s14.d).unwrap();
    let r = time("star exact n=2^14 d=2", || {
        star::star_discrepancy(&p14, &star::StarOptions::default(), &NEVER).unwrap()
    });
    println!("  D* = {} ({})", r.lower, r.method);
    let s2 = set(4096, 2);
    let p2 = Points::new(&s2.data, s2.n, s2.d).unwrap();
    time("mindist n=4096 d=2", || {
        distance::min_distance(&p2, false, &NEVER).unwrap()
    });
    let m6 = generate(&GenerateRequest::new("random", 1_000_000, 2).seed(1)).unwrap();
    let pm = Points::new(&m6.data, m6.n, m6.d).unwrap();
    time("mindist n=1e6 d=2", || {
        distance::min_distance(&pm, false, &NEVER).unwrap()
    });
    time("periodogram 4096 pts 256x256", || {
        spectrum::periodogram_2d(&p2, (0, 1), 256, &NEVER).unwrap()
    });
    time("mst n=4096 d=2", || {
        distance::mst_mean_edge(&p2, &NEVER).unwrap()
    });
    let s3 = set(1 << 10, 3);
    let p3 = Points::new(&s3.data, s3.n, s3.d).unwrap();
    let r = time("star auto n=1024 d=3", || {
        star::star_discrepancy(&p3, &star::StarOptions::default(), &NEVER).unwrap()
    });
    println!("  {r:?}");
    let s5 = set(1 << 12, 5);
    let p5 = Points::new(&s5.data, s5.n, s5.d).unwrap();
    let r = time("star auto n=4096 d=5", || {
        star::star_discrepancy(&p5, &star::StarOptions::default(), &NEVER).unwrap()
    });
    println!("  lower {} upper {} {}", r.lower, r.upper, r.method);
}
