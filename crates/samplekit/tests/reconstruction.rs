//! Reconstruction: filter importance sampling, film convergence, aliasing, resampling.

use samplekit::cancel::NEVER;
use samplekit::film::Mode;
use samplekit::filter::{filters, Filter};
use samplekit::image::resample::{resample, Edge};
use samplekit::image::{self, Image};
use samplekit::math::hash::{hash2, to_unit};
use samplekit::render::{self, Settings};
use samplekit::scene::Scene;
use samplekit::{Options, Value};

fn filter(name: &str) -> Filter {
    Filter::new(name, &Options::new()).unwrap()
}

#[test]
fn importance_sampling_is_unbiased_and_stays_inside() {
    let n = 200_000u64;
    for info in filters() {
        let f = filter(info.name);
        let r = f.radius();
        let (mut sum, mut sum2) = (0.0, 0.0);
        for i in 0..n {
            let u = [to_unit(hash2(1, i)), to_unit(hash2(2, i))];
            let s = f.sample(u);
            assert!(
                s.offset[0].abs() <= r && s.offset[1].abs() <= r,
                "{}: {:?}",
                info.name,
                s.offset
            );
            assert!(s.weight.is_finite());
            sum += s.weight;
            sum2 += s.weight * s.weight;
        }
        let mean = sum / n as f64;
        let var = (sum2 / n as f64 - mean * mean).max(0.0);
        // 5 standard errors of the mean (plus rounding for the zero-variance samplers)
        let tol = 5.0 * (var / n as f64).sqrt() + 1e-9 * f.integral().abs();
        assert!(
            (mean - f.integral()).abs() <= tol,
            "{}: mean weight {mean} vs integral {} (tol {tol})",
            info.name,
            f.integral()
        );
        // Negative lobes give negative weights.
        if matches!(info.name, "mitchell" | "lanczos" | "sinc" | "catmull-rom") {
            let negative =
                (0..20_000u64).any(|i| f.sample([to_unit(hash2(3, i)), 0.5]).weight < 0.0);
            assert!(negative, "{} should give some negative weights", info.name);
        }
    }
}

fn settings(
    size: [u32; 2],
    sampler: &str,
    spp: u32,
    filter_name: &str,
    mode: Mode,
    seed: u64,
) -> Settings {
    Settings {
        size,
        spp,
        sampler: sampler.into(),
        sampler_options: Options::new(),
        seed,
        filter: filter(filter_name),
        mode,
        memory_limit: 1 << 32,
    }
}

fn render(scene: &Scene, s: &Settings) -> Image {
    render::render(&render::film(s).unwrap(), scene, &NEVER, &|_| {}).unwrap()
}

fn exact(scene: &Scene, f: &str) -> Image {
    let [w, h] = scene.size();
    Image::from_vec(w, h, 1, scene.exact(&filter(f)).unwrap()).unwrap()
}

#[test]
fn splat_and_importance_converge_to_the_same_image() {
    let size = [48, 32];
    let scene = Scene::new("zoneplate", &Options::new(), size).unwrap();
    let truth = exact(&scene, "mitchell");
    let mut errs = Vec::new();
    for spp in [16, 256] {
        let mut pair = Vec::new();
        for mode in [Mode::Splat, Mode::Importance] {
            let mut mse = 0.0;
            for seed in 0..4 {
                let img = render(
                    &scene,
                    &settings(size, "independent", spp, "mitchell", mode, seed),
                );
                mse += image::mse(&img, &truth).unwrap() / 4.0;
            }
            pair.push(mse);
        }
        errs.push(pair);
    }
    for m in 0..2 {
        // independent samples: MSE ∝ 1/spp, a ratio of 16 expected; ≥ 8 allowed for noise
        assert!(errs[0][m] / errs[1][m] > 8.0, "mode {m}: {errs:?}");
    }
    // and the two modes approach each other
    let a = render(
        &scene,
        &settings(size, "independent", 1024, "mitchell", Mode::Splat, 9),
    );
    let b = render(
        &scene,
        &settings(size, "independent", 1024, "mitchell", Mode::Importance, 9),
    );
    let d = image::mse(&a, &b).unwrap();
    // Two unbiased estimates of the same image differ by their noise alone: E[d] is the sum
    // of their MSEs at 1024 spp (a quarter of those at 256). A bias between the modes would
    // add to it and not shrink with spp.
    let noise = (errs[1][0] + errs[1][1]) / 4.0;
    assert!(d < 1.5 * noise, "{d} vs noise {noise}: {errs:?}");
}

fn slope(xs: &[f64], ys: &[f64]) -> f64 {
    let n = xs.len() as f64;
    let mx = xs.iter().sum::<f64>() / n;
    let my = ys.iter().sum::<f64>() / n;
    let sxy: f64 = xs.iter().zip(ys).map(|(x, y)| (x - mx) * (y - my)).sum();
    let sxx: f64 = xs.iter().map(|x| (x - mx) * (x - mx)).sum();
    sxy / sxx
}

#[test]
fn box_filtered_checkerboard_converges_at_each_samplers_rate() {
    let size = [64, 64];
    let mut o = Options::new();
    o.set("frequency", Value::Float(0.15)); // checks of 3.33 pixels: edges inside pixels
    let scene = Scene::new("checkerboard", &o, size).unwrap();
    let truth = exact(&scene, "box");
    let spps = [4u32, 16, 64, 256];
    for (sampler, lo, hi) in [
        ("independent", -1.2, -0.8),
        ("stratified", -1.75, -1.3),
        ("pmj02bn", -2.2, -1.3),
        ("zsobol", -2.2, -1.3),
        ("sobol", -2.2, -1.3),
        ("halton", -2.2, -1.3),
    ] {
        let mut ys = Vec::new();
        for &spp in &spps {
            let mut mse = 0.0;
            for seed in 0..4 {
                let img = render(
                    &scene,
                    &settings(size, sampler, spp, "box", Mode::Splat, seed),
                );
                mse += image::mse(&img, &truth).unwrap() / 4.0;
            }
            ys.push(mse.ln());
        }
        let xs: Vec<f64> = spps.iter().map(|&s| (s as f64).ln()).collect();
        let k = slope(&xs, &ys);
        eprintln!("{sampler}: MSE slope {k:.2}");
        // jittered sampling of an edge: variance ∝ N^{-3/2}; independent: N^{-1}
        assert!(k > lo && k < hi, "{sampler}: slope {k}");
    }
}

/// Fraction of the power of a 32×32 window (mean removed) within the band around
/// (±fx, 0) cycles/pixel, by a direct DFT.
fn band_fraction(img: &Image, x0: usize, y0: usize, fx: (f64, f64)) -> f64 {
    let n = 32;
    let w = img.width as usize;
    let mut v = vec![0.0; n * n];
    for j in 0..n {
        for i in 0..n {
            v[j * n + i] = img.data[(y0 + j) * w + x0 + i] as f64;
        }
    }
    let mean = v.iter().sum::<f64>() / v.len() as f64;
    let (mut band, mut total) = (0.0, 0.0);
    for ky in 0..n {
        for kx in 0..n {
            let (mut re, mut im) = (0.0, 0.0);
            for j in 0..n {
                for i in 0..n {
                    let ph = -2.0 * std::f64::consts::PI * ((kx * i + ky * j) as f64) / n as f64;
                    re += (v[j * n + i] - mean) * ph.cos();
                    im += (v[j * n + i] - mean) * ph.sin();
                }
            }
            let p = re * re + im * im;
            total += p;
            let f = |k: usize| {
                if k <= n / 2 {
                    k as f64 / n as f64
                } else {
                    k as f64 / n as f64 - 1.0
                }
            };
            if f(kx).abs() >= fx.0 && f(kx).abs() <= fx.1 && f(ky).abs() <= 0.1 {
                band += p;
            }
        }
    }
    band / total
}

#[test]
fn regular_sampling_aliases_and_jitter_turns_alias_into_noise() {
    // 1024² zone plate reaching 1 cycle/pixel at 512 pixels from the centre: on the centre row
    // at 384 pixels to the right, the local frequency is 0.75 (above Nyquist); sampled at
    // pixel centres it shows up at the alias 1 − 0.75 = 0.25 cycles/pixel.
    let size = [1024, 1024];
    let scene = Scene::new("zoneplate", &Options::new(), size).unwrap();
    let mut regular = settings(size, "stratified", 1, "box", Mode::Splat, 0);
    regular.sampler_options.set("jitter", Value::Bool(false));
    let point = render(&scene, &regular);
    let jittered = render(
        &scene,
        &settings(size, "stratified", 1, "box", Mode::Splat, 0),
    );
    let (x0, y0) = (512 + 384 - 16, 512 - 16);
    let alias_regular = band_fraction(&point, x0, y0, (0.15, 0.35));
    let alias_jittered = band_fraction(&jittered, x0, y0, (0.15, 0.35));
    // Regular: nearly all the window's power sits at the alias. Jittered: the alias keeps
    // sinc(0.75)² ≈ 9% of its power and the rest spreads over all frequencies as noise.
    assert!(alias_regular > 0.8, "regular {alias_regular}");
    assert!(alias_jittered < 0.25, "jittered {alias_jittered}");
    // broadband: the band holds about its share of the bins (the band is ~8% of them)
    let band_share = band_fraction(&jittered, 0, 0, (0.15, 0.35));
    assert!(
        band_share < 0.25,
        "noise outside the zone plate's aliasing region {band_share}"
    );
}

#[test]
fn reference_is_exact_or_sampled() {
    let s = Scene::new("siemens", &Options::new(), [32, 32]).unwrap();
    let (img, kind) =
        render::reference(&s, &filter("mitchell"), 64, 1 << 30, &NEVER, &|_| {}).unwrap();
    assert_eq!(kind, render::Reference::Sampled(64));
    assert_eq!(img.data.len(), 32 * 32);
    let z = Scene::new("zoneplate", &Options::new(), [32, 32]).unwrap();
    assert_eq!(
        render::reference(&z, &filter("lanczos"), 64, 1 << 30, &NEVER, &|_| {})
            .unwrap()
            .1,
        render::Reference::Exact
    );
}

#[test]
fn results_do_not_depend_on_the_thread_count() {
    let size = [100, 70];
    let scene = Scene::new("zoneplate", &Options::new(), size).unwrap();
    let s = settings(size, "zsobol", 16, "mitchell", Mode::Splat, 3);
    let one = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap()
        .install(|| render(&scene, &s));
    let three = rayon::ThreadPoolBuilder::new()
        .num_threads(3)
        .build()
        .unwrap()
        .install(|| render(&scene, &s));
    assert_eq!(one, three);
    let img = Image::from_vec(
        100,
        70,
        3,
        (0..21_000).map(|k| (k % 251) as f32 / 250.0).collect(),
    )
    .unwrap();
    let f = filter("lanczos");
    let a = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap()
        .install(|| resample(&img, [37, 51], &f, Edge::Clamp, true, u64::MAX).unwrap());
    let b = rayon::ThreadPoolBuilder::new()
        .num_threads(3)
        .build()
        .unwrap()
        .install(|| resample(&img, [37, 51], &f, Edge::Clamp, true, u64::MAX).unwrap());
    assert_eq!(a, b);
}

#[test]
fn interpolating_filters_at_scale_one_return_the_input() {
    let img = Image::from_vec(
        31,
        17,
        2,
        (0..31 * 17 * 2)
            .map(|k| (k * 7919 % 101) as f32 / 100.0)
            .collect(),
    )
    .unwrap();
    for name in ["lanczos", "catmull-rom", "sinc", "box"] {
        let out = resample(&img, [31, 17], &filter(name), Edge::Wrap, false, u64::MAX).unwrap();
        for (a, b) in img.data.iter().zip(&out.data) {
            assert!((a - b).abs() < 1e-5, "{name}: {a} vs {b}");
        }
    }
}

#[test]
fn lanczos_downsampling_removes_the_alias() {
    // A vertical sine at 0.4 cycles/pixel, downsampled by 4: the new Nyquist is 0.125, so the
    // sine must go. Point sampling (every 4th pixel) keeps it at full amplitude as an alias.
    let (w, h) = (256u32, 8u32);
    let data: Vec<f32> = (0..h)
        .flat_map(|_| {
            (0..w).map(|i| {
                (0.5 + 0.5 * (2.0 * std::f64::consts::PI * 0.4 * (i as f64 + 0.5)).sin()) as f32
            })
        })
        .collect();
    let img = Image::from_vec(w, h, 1, data).unwrap();
    let var = |v: &[f32]| {
        let m = v.iter().map(|&x| x as f64).sum::<f64>() / v.len() as f64;
        v.iter().map(|&x| (x as f64 - m).powi(2)).sum::<f64>() / v.len() as f64
    };
    let point: Vec<f32> = (0..w / 4).map(|i| img.data[(4 * i + 2) as usize]).collect();
    let lz = resample(
        &img,
        [w / 4, h],
        &filter("lanczos"),
        Edge::Wrap,
        false,
        u64::MAX,
    )
    .unwrap();
    let row = &lz.data[..(w / 4) as usize];
    let (vp, vl) = (var(&point), var(row));
    assert!(vp > 0.05, "point sampling keeps the alias: {vp}");
    assert!(vl < 0.01 * vp, "lanczos leaves {vl} of {vp}");
}
