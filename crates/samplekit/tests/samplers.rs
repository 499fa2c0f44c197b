//! Samplers against their guarantees: Halton's index arithmetic, nets per pixel, blue-noise
//! error, convergence.

use samplekit::sampler::halton::Halton;
use samplekit::sampler::{render_samples, samplers, Cursor, Sampler, SamplerRequest};
use samplekit::Options;

fn req(name: &str, res: [u32; 2], spp: u32, seed: u64) -> SamplerRequest {
    SamplerRequest::new(name, spp)
        .resolution(res)
        .seed(seed)
        .options(Options::new())
        .round_spp(true)
}

#[test]
fn halton_maps_indices_to_pixels_one_to_one() {
    for res in [[7u32, 5u32], [200, 3], [130, 90]] {
        let h = Halton::new(&req("halton", res, 4, 0)).unwrap();
        let stride = h.stride();
        assert!(stride >= (res[0] * res[1]) as u64);
        let mut seen = std::collections::HashMap::new();
        for y in 0..res[1] {
            for x in 0..res[0] {
                for i in 0..4 {
                    let g = h.global_index([x, y], i);
                    assert!(g < stride * 4);
                    assert_eq!(h.pixel_of(g), [x as u64, y as u64], "res {res:?}");
                    assert!(seen.insert(g, (x, y)).is_none(), "index {g} used twice");
                }
            }
        }
        // every global index below stride·spp maps to exactly one pixel slot: the ones inside
        // the image are exactly those seen above
        let inside = (0..stride * 4)
            .filter(|&g| {
                let p = h.pixel_of(g);
                p[0] < res[0] as u64 && p[1] < res[1] as u64
            })
            .count();
        assert_eq!(inside, seen.len());
    }
    // wider than 128 pixels: no repeat (pbrt-v4 caps the scale at 128)
    let h = Halton::new(&req("halton", [300, 1], 1, 0)).unwrap();
    let mut c = Cursor::new(
        std::sync::Arc::new(Halton::new(&req("halton", [300, 1], 1, 0)).unwrap()),
        [300, 1],
    );
    let mut row = Vec::new();
    for x in 0..300 {
        c.start_pixel_sample([x, 0], 0, 2).unwrap();
        row.push((c.get_pixel_2d(), c.get_2d()));
    }
    for x in 0..172 {
        assert_ne!(row[x], row[x + 128], "pixel {x} repeats at {}", x + 128);
    }
    assert!(h.stride() >= 512);
}

/// Whether 2^m 2D points in [0,1)² form a (0, m, 2)-net.
fn is_net(pts: &[[f32; 2]]) -> bool {
    let n = pts.len();
    let m = n.trailing_zeros();
    (0..=m).all(|a| {
        let b = m - a;
        let mut count = vec![0u32; n];
        for p in pts {
            let cx = (p[0] as f64 * (1u64 << a) as f64) as usize;
            let cy = (p[1] as f64 * (1u64 << b) as f64) as usize;
            count[(cx << b) | cy] += 1;
        }
        count.iter().all(|&c| c == 1)
    })
}

#[test]
fn per_pixel_samples_are_nets() {
    for name in ["padded-sobol", "zsobol", "pmj02bn", "sobol"] {
        for spp in [1u32, 2, 4, 16, 32, 64] {
            let r = req(name, [9, 6], spp, 5);
            let data = render_samples(&r, 8, 1 << 30).unwrap();
            let dims = 8;
            for pix in 0..54 {
                let s = &data[pix * spp as usize * dims..(pix + 1) * spp as usize * dims];
                let pairs: Vec<usize> = if name == "sobol" {
                    vec![0]
                } else {
                    vec![0, 2, 4, 6]
                };
                for &k in &pairs {
                    let pts: Vec<[f32; 2]> = (0..spp as usize)
                        .map(|i| [s[i * dims + k], s[i * dims + k + 1]])
                        .collect();
                    assert!(
                        is_net(&pts),
                        "{name} spp={spp} pixel {pix} dims {k},{}",
                        k + 1
                    );
                    // every power-of-two prefix too
                    if name == "padded-sobol" || name == "pmj02bn" {
                        let mut len = 1;
                        while len < pts.len() {
                            assert!(is_net(&pts[..len]), "{name} prefix {len}");
                            len *= 2;
                        }
                    }
                }
            }
        }
    }
}

/// The per-pixel error of a smooth 2D integrand (dims 2–3), and the fraction of its power
/// spectrum (FFT of the error image) below a quarter of the Nyquist frequency.
fn low_frequency_power(name: &str, spp: u32, seed: u64) -> f64 {
    let side = 64usize;
    let r = req(name, [side as u32; 2], spp, seed);
    let data = render_samples(&r, 4, 1 << 30).unwrap();
    // f(u, v) = u·v + sin(3u)v, smooth; its exact integral
    let exact = 0.25 + (1.0 - 3f64.cos()) / 3.0 * 0.5;
    let img: Vec<f64> = (0..side * side)
        .map(|p| {
            let s = &data[p * spp as usize * 4..(p + 1) * spp as usize * 4];
            let mean: f64 = (0..spp as usize)
                .map(|i| {
                    let (u, v) = (s[i * 4 + 2] as f64, s[i * 4 + 3] as f64);
                    u * v + (3.0 * u).sin() * v
                })
                .sum::<f64>()
                / spp as f64;
            mean - exact
        })
        .collect();
    low_fraction(&img, side)
}

/// The fraction of the power of a side×side image (DC excluded) below a quarter of Nyquist,
/// from its discrete Fourier transform summed directly (rows, then columns: side³ terms).
fn low_fraction(img: &[f64], side: usize) -> f64 {
    let twiddle: Vec<(f64, f64)> = (0..side)
        .map(|k| {
            let a = -2.0 * std::f64::consts::PI * k as f64 / side as f64;
            (a.cos(), a.sin())
        })
        .collect();
    // rows: r[y][fx] = Σ_x img[y][x] w^(fx·x)
    let mut rows = vec![(0.0, 0.0); side * side];
    for y in 0..side {
        for fx in 0..side {
            let (mut re, mut im) = (0.0, 0.0);
            for x in 0..side {
                let (c, s) = twiddle[fx * x % side];
                re += img[y * side + x] * c;
                im += img[y * side + x] * s;
            }
            rows[y * side + fx] = (re, im);
        }
    }
    let (mut low, mut total) = (0.0, 0.0);
    for fx in 0..side {
        for fy in 0..side {
            let kx = fx.min(side - fx) as f64;
            let ky = fy.min(side - fy) as f64;
            if kx == 0.0 && ky == 0.0 {
                continue;
            }
            // columns: F[fy][fx] = Σ_y r[y][fx] w^(fy·y)
            let (mut re, mut im) = (0.0, 0.0);
            for y in 0..side {
                let (c, s) = twiddle[fy * y % side];
                let (a, b) = rows[y * side + fx];
                re += a * c - b * s;
                im += a * s + b * c;
            }
            let p = re * re + im * im;
            total += p;
            if (kx * kx + ky * ky).sqrt() < side as f64 / 8.0 {
                low += p;
            }
        }
    }
    low / total
}

#[test]
fn zsobol_error_is_blue_noise() {
    // white noise puts a fraction π/64 ≈ 0.049 of its power below a quarter of Nyquist;
    // averaged over 4 seeds the white-noise estimate has a relative sd of about 5%
    let mean = |name: &str| (0..4).map(|s| low_frequency_power(name, 4, s)).sum::<f64>() / 4.0;
    let white = mean("independent");
    let padded = mean("padded-sobol");
    let z = mean("zsobol");
    assert!((white - 0.049).abs() < 0.01, "independent {white}");
    assert!((padded - 0.049).abs() < 0.015, "padded-sobol {padded}");
    let bn = mean("pmj02bn");
    eprintln!("low-frequency power: independent {white:.4}, padded-sobol {padded:.4}, zsobol {z:.4}, pmj02bn {bn:.4}");
    for (name, v) in [("zsobol", z), ("pmj02bn", bn)] {
        assert!(
            v < 0.5 * white && v < 0.5 * padded,
            "{name} {v} vs independent {white}, padded {padded}"
        );
    }
}

#[test]
fn per_pixel_mse_falls_at_the_expected_rate() {
    // smooth 2D integrand in dims 2–3: independent O(n^-1) MSE, stratified O(n^-2), the
    // scrambled (0,2)-nets O(n^-3) (Owen 1997); fitted over spp = 4..256 on 16×16 pixels
    let f = |u: f64, v: f64| u * v + (3.0 * u).sin() * v;
    let exact = 0.25 + (1.0 - 3f64.cos()) / 3.0 * 0.5;
    for (name, rate, tol) in [
        ("independent", -1.0, 0.15),
        ("stratified", -2.0, 0.3),
        ("padded-sobol", -3.0, 0.4),
        ("zsobol", -3.0, 0.4),
        ("pmj02bn", -3.0, 0.5),
        ("halton", -2.0, 0.5),
        ("lhs", -1.0, 0.3),
    ] {
        let mut xs = Vec::new();
        let mut ys = Vec::new();
        for m in (2..=8).step_by(2) {
            let spp = 1u32 << m;
            let r = req(name, [16, 16], spp, 9);
            let data = render_samples(&r, 4, 1 << 30).unwrap();
            let mut mse = 0.0;
            for p in 0..256 {
                let s = &data[p * spp as usize * 4..(p + 1) * spp as usize * 4];
                let est: f64 = (0..spp as usize)
                    .map(|i| f(s[i * 4 + 2] as f64, s[i * 4 + 3] as f64))
                    .sum::<f64>()
                    / spp as f64;
                mse += (est - exact).powi(2) / 256.0;
            }
            xs.push(m as f64);
            ys.push(mse.log2());
        }
        let (slope, _, _) = samplekit::math::fit::fit_line(&xs, &ys);
        eprintln!("{name}: MSE slope {slope:.2}");
        assert!(
            (slope - rate).abs() < tol,
            "{name}: MSE slope {slope}, expected {rate}"
        );
    }
    assert!(samplers().len() >= 7);
}

#[test]
fn get_calls_follow_the_dimension_order() {
    let r = req("padded-sobol", [4, 4], 8, 1);
    let mut a = samplekit::sampler::sampler(&r).unwrap();
    a.start_pixel_sample([1, 2], 3, 2).unwrap();
    let x = a.get_2d();
    let y = a.get_1d();
    let mut b = samplekit::sampler::sampler(&r).unwrap();
    b.start_pixel_sample([1, 2], 3, 4).unwrap();
    assert_eq!(b.get_1d(), y);
    b.start_pixel_sample([1, 2], 3, 2).unwrap();
    assert_eq!(b.get_2d(), x);
    // no sampler is asked for an index it does not define: index spp is an error, and the
    // cursor still serves the sample it had
    for info in samplers() {
        let mut c = samplekit::sampler::sampler(&req(info.name, [4, 4], 8, 1)).unwrap();
        c.start_pixel_sample([1, 1], 7, 2).unwrap();
        let v = c.clone().get_2d();
        assert!(c.start_pixel_sample([1, 1], 8, 2).is_err(), "{}", info.name);
        assert!(c.start_pixel_sample([4, 1], 0, 2).is_err(), "{}", info.name);
        assert_eq!(c.get_2d(), v, "{}", info.name);
    }
}

#[test]
fn blue_noise_textures_have_little_low_frequency_power() {
    let side = 64;
    let t = samplekit::points::blue_noise::blue_noise_texture(side, 1).unwrap();
    let img: Vec<f64> = t.iter().map(|&v| v - 0.5).collect();
    let low = low_fraction(&img, side);
    // white noise: about π/64 ≈ 0.049 of the power below a quarter of Nyquist
    assert!(low < 0.01, "low-frequency fraction {low}");
}

#[test]
fn batched_pixel_positions_equal_the_per_sample_ones() {
    for info in samplekit::sampler::samplers() {
        for spp in [1u32, 8, 32] {
            let p = samplekit::sampler::build(&req(info.name, [37, 21], spp, 6)).unwrap();
            for pixel in [[0u32, 0], [36, 20], [17, 9]] {
                let mut all = Vec::new();
                p.pixel_2d_all(pixel, &mut all);
                let one: Vec<[f32; 2]> = (0..p.spp())
                    .map(|i| p.pixel_2d(&samplekit::sampler::sample_of(&*p, pixel, i)))
                    .collect();
                assert_eq!(all, one, "{} spp {spp} pixel {pixel:?}", info.name);
            }
        }
    }
}

/// An unknown scrambling is an error naming the valid ones, never a silent default.
#[test]
fn unknown_scramblings_are_errors() {
    for (sampler, valid) in [
        ("sobol", "none, shift, owen, owen-exact"),
        ("halton", "none, permute, owen"),
    ] {
        let mut r = req(sampler, [8, 8], 4, 0);
        r.options
            .set("scramble", samplekit::options::Value::Str("owne".into()));
        let e = samplekit::sampler::build(&r)
            .err()
            .expect("an error")
            .to_string();
        assert!(e.contains("'owne'") && e.contains(valid), "{e}");
    }
}
