//! Generates a pattern repeatedly, for profilers: `cargo run --release --example profile -- sobol owen 1048576 2 20`.
use samplekit::points::{generate, GenerateRequest};
use samplekit::Value;

fn main() {
    let a: Vec<String> = std::env::args().collect();
    let get = |i: usize, d: &str| a.get(i).cloned().unwrap_or_else(|| d.to_string());
    let mut req = GenerateRequest::new(
        &get(1, "sobol"),
        get(3, "1048576").parse().unwrap(),
        get(4, "2").parse().unwrap(),
    )
    .seed(1);
    let scr = get(2, "owen");
    if scr != "-" {
        req.options.set("scramble", Value::Str(scr));
    }
    if let Ok(r) = std::env::var("RADIUS") {
        req.options.set("radius", Value::Float(r.parse().unwrap()));
    }
    if let Ok(k) = std::env::var("NCANDIDATES") {
        req.options
            .set("ncandidates", Value::Int(k.parse().unwrap()));
    }
    let reps: usize = get(5, "20").parse().unwrap();
    let t = std::time::Instant::now();
    let mut sum = 0.0;
    for _ in 0..reps {
        let p = generate(&req).unwrap();
        sum += p.data[p.data.len() / 2];
    }
    eprintln!(
        "{:.3} ms per call ({sum})",
        t.elapsed().as_secs_f64() * 1e3 / reps as f64
    );
}
