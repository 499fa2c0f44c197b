//! The star-discrepancy bounds table of the README: 1024 Sobol' points (seed 1) in 5, 6, 7, 8
//! and 10 dimensions with `max_seconds = 10`, the tolerance asked 0.05 (in 5D) or 0.01 (as far
//! as the budget goes), the bracket reached and the seconds taken on every core.
//!
//! `cargo run --release -p samplekit-bench --example star_bounds [d n epsilon max_seconds]`

use samplekit::cancel::NEVER;
use samplekit::metrics::star::{star_discrepancy, StarMethod, StarOptions};
use samplekit::metrics::Points;
use samplekit::points::{generate, GenerateRequest};
use std::time::Instant;

fn main() {
    let args: Vec<f64> = std::env::args()
        .skip(1)
        .map(|a| a.parse().expect("numbers: d n epsilon max_seconds"))
        .collect();
    let rows: Vec<(usize, usize, f64, f64)> = if args.len() == 4 {
        vec![(args[0] as usize, args[1] as usize, args[2], args[3])]
    } else {
        vec![
            (5, 1024, 0.05, 10.0),
            (6, 1024, 0.01, 10.0),
            (7, 1024, 0.01, 10.0),
            (8, 1024, 0.01, 10.0),
            (10, 1024, 0.01, 10.0),
        ]
    };
    println!("| d | n | epsilon asked | lower | upper | gap | met | seconds |");
    println!("|---|---|---|---|---|---|---|---|");
    for (d, n, epsilon, max_seconds) in rows {
        let set = generate(&GenerateRequest::new("sobol", n as u64, d).seed(1)).expect("sobol");
        let p = Points::new(&set.data, n, d).expect("points");
        let opts = StarOptions {
            method: StarMethod::Bounds { epsilon },
            max_seconds,
            ..Default::default()
        };
        let t = Instant::now();
        let r = star_discrepancy(&p, &opts, &NEVER).expect("bounds");
        println!(
            "| {d} | {n} | {epsilon} | {:.4} | {:.4} | {:.4} | {} | {:.2} |",
            r.lower,
            r.upper,
            r.upper - r.lower,
            r.met == Some(true),
            t.elapsed().as_secs_f64()
        );
    }
}
