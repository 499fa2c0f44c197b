//! The loop of `benches/samplers.rs` for one sampler, for profilers:
//! `cargo run --release --example profile_sampler -- halton owen 2000`.
use samplekit::options::Value;
use samplekit::sampler::{sampler, Sampler, SamplerRequest};
use samplekit::Options;

fn main() {
    let a: Vec<String> = std::env::args().collect();
    let get = |i: usize, d: &str| a.get(i).cloned().unwrap_or_else(|| d.to_string());
    let mut options = Options::new();
    if get(2, "-") != "-" {
        options.set("scramble", Value::Str(get(2, "-")));
    }
    let req = SamplerRequest::new(&get(1, "halton"), 16)
        .resolution([1024, 1024])
        .seed(1)
        .options(options)
        .round_spp(true);
    let mut s = sampler(&req).expect("sampler");
    let reps: u32 = get(3, "2000").parse().unwrap();
    let t = std::time::Instant::now();
    let (mut k, mut acc) = (0u32, 0.0f32);
    for _ in 0..reps * 1024 {
        k = k.wrapping_add(1);
        s.start_pixel_sample([k % 1024, (k / 1024) % 1024], k % 16, 2)
            .expect("inside the image");
        for _ in 0..8 {
            let v = s.get_2d();
            acc += v[0] + v[1];
        }
    }
    let ns = t.elapsed().as_secs_f64() * 1e9 / (reps as f64 * 8192.0);
    eprintln!("{ns:.2} ns per get_2d ({acc})");
}
