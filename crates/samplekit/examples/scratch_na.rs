use samplekit::lowdiscrepancy::nested_affine::NestedAffine;
fn main() {
    let s: Vec<NestedAffine> = (2..18).map(|d| NestedAffine::new(samplekit::math::primes::prime(d).unwrap(), d as u64)).collect();
    let t = std::time::Instant::now();
    let mut acc = 0.0f32;
    let n = 2_000_000u64;
    for i in 0..n {
        let h = i.wrapping_mul(0x9e37) & 0xffff_ffff;
        for o in &s { acc += o.eval(h); }
    }
    eprintln!("{:.2} ns per eval ({acc})", t.elapsed().as_secs_f64() * 1e9 / (n as f64 * 16.0));
}
