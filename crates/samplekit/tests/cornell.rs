//! The path-traced Cornell box judges the samplers in the dimensions of light transport: its
//! error against the shipped reference (`data/cornell-64x64.exr`, made by the
//! `cornell_reference` example) falls with spp for every sampler, and at 64 spp every
//! low-discrepancy sampler beats `independent`; the image does not depend on the thread count.

use samplekit::cancel::NEVER;
use samplekit::film::Mode;
use samplekit::filter::Filter;
use samplekit::image::Image;
use samplekit::render::{render_cornell, Settings};
use samplekit::Options;

fn settings(sampler: &str, spp: u32, seed: u64) -> Settings {
    Settings {
        size: [64, 64],
        spp,
        sampler: sampler.into(),
        sampler_options: Options::new(),
        seed,
        filter: Filter::new("box", &Options::new()).unwrap(),
        mode: Mode::Splat,
        memory_limit: 1 << 30,
    }
}

fn reference() -> Vec<f32> {
    let image = samplekit::scene::cornell::reference().unwrap();
    assert_eq!((image.width, image.height, image.channels), (64, 64, 3));
    image.data
}

fn rmse(img: &Image, reference: &[f32]) -> f64 {
    assert_eq!((img.width, img.height, img.channels), (64, 64, 3));
    let sum: f64 = img
        .data
        .iter()
        .zip(reference)
        .map(|(&a, &b)| ((a - b) as f64).powi(2))
        .sum();
    (sum / reference.len() as f64).sqrt()
}

#[test]
fn the_error_falls_with_spp_for_every_sampler_and_low_discrepancy_beats_independent_at_64() {
    let reference = reference();
    let mut at64 = Vec::new();
    for info in samplekit::sampler::samplers() {
        let errors: Vec<f64> = [4, 16, 64]
            .iter()
            .map(|&spp| {
                rmse(
                    &render_cornell(&settings(info.name, spp, 7), &NEVER, &|_| {}).unwrap(),
                    &reference,
                )
            })
            .collect();
        println!("{:>13}: RMSE at 4, 16, 64 spp {errors:.4?}", info.name);
        // each quadrupling of spp cuts the error by a quarter at least (Monte Carlo: a half)
        assert!(
            errors[1] < errors[0] * 0.75 && errors[2] < errors[1] * 0.75,
            "{}: {errors:?}",
            info.name
        );
        at64.push((info.name, errors[2]));
    }
    let independent = at64.iter().find(|(n, _)| *n == "independent").unwrap().1;
    for name in ["sobol", "zsobol", "padded-sobol", "pmj02bn", "halton"] {
        let e = at64.iter().find(|(n, _)| *n == name).unwrap().1;
        assert!(
            e < independent,
            "{name}: {e} against independent's {independent}"
        );
    }
}

#[test]
fn the_reference_is_a_converged_image_of_the_box() {
    let reference = reference();
    // every pixel finite and non-negative; the light (top centre) the brightest, red left wall
    // red, green right wall green
    assert!(reference.iter().all(|v| v.is_finite() && *v >= 0.0));
    let px = |x: usize, y: usize| &reference[(y * 64 + x) * 3..(y * 64 + x) * 3 + 3];
    let light = px(32, 9);
    assert!(
        light
            .iter()
            .zip([17.0, 12.0, 4.0])
            .all(|(v, e)| (v - e).abs() < 0.1 * e),
        "{light:?}"
    );
    let (left, right) = (px(4, 32), px(60, 32));
    assert!(
        left[0] > 3.0 * left[1] && right[1] > 2.0 * right[0],
        "{left:?} {right:?}"
    );
}

#[test]
fn the_image_is_the_same_on_one_and_two_threads() {
    let render = |threads| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
            .install(|| render_cornell(&settings("zsobol", 4, 3), &NEVER, &|_| {}).unwrap())
    };
    assert_eq!(render(1).data, render(2).data);
}

fn items(pairs: Vec<(&str, samplekit::study::Item)>) -> Vec<(String, samplekit::study::Item)> {
    pairs.into_iter().map(|(k, v)| (k.to_string(), v)).collect()
}

#[test]
fn a_scene_study_records_each_renders_rmse_and_summarizes_it_per_spp() {
    use samplekit::study::{merge, run_chunk, Item, Spec, NO_CLOCK};
    let strs = |v: &[&str]| Item::List(v.iter().map(|s| Item::Str(s.to_string())).collect());
    let spec = Spec::from_items(&items(vec![
        ("scenes", strs(&["cornell"])),
        ("samplers", strs(&["independent", "zsobol"])),
        ("spp", Item::List(vec![Item::Int(4), Item::Int(16)])),
        ("seeds", Item::Int(2)),
    ]))
    .unwrap();
    assert_eq!(spec.task_count(), 2 * 2 * 2);
    let rows: Vec<_> = (0..spec.chunk_count())
        .flat_map(|k| run_chunk(&spec, k, NO_CLOCK).unwrap())
        .collect();
    let reference = samplekit::scene::cornell::reference().unwrap();
    for r in &rows {
        let t = spec.task(r.task);
        let s = settings(&t.pattern.name, t.n as u32, t.seed);
        let img = render_cornell(&s, &NEVER, &|_| {}).unwrap();
        let want = samplekit::image::mse(&img, &reference).unwrap().sqrt();
        assert_eq!(r.value, want, "task {}", r.task);
        assert!(r.failure.is_none() && r.exact.is_none());
    }
    let merged = merge(&spec, rows).unwrap();
    assert!(merged
        .csv
        .lines()
        .nth(1)
        .unwrap()
        .contains(",independent,2,cornell,scene,4,0,"));
    // per sampler: the root mean square over seeds at each spp, falling with spp
    for sampler in ["independent", "zsobol"] {
        let s: Vec<_> = merged
            .summary
            .iter()
            .filter(|s| s.pattern == sampler)
            .collect();
        assert_eq!(s.len(), 2);
        assert_eq!(
            (s[0].statistic, s[0].n, s[1].n, s[0].count),
            ("rmse", 4, 16, 2)
        );
        assert!(s[1].value < s[0].value && s[0].slope < -0.3, "{s:?}");
    }
}

#[test]
fn a_scene_study_refuses_point_set_keys_unknown_scenes_and_spp_its_sampler_cannot_take() {
    use samplekit::study::{Item, Spec};
    let strs = |v: &[&str]| Item::List(v.iter().map(|s| Item::Str(s.to_string())).collect());
    let base = || {
        vec![
            ("scenes", strs(&["cornell"])),
            ("samplers", strs(&["zsobol"])),
            ("spp", Item::Int(16)),
        ]
    };
    let err = |pairs: Vec<(&str, Item)>| {
        let e = Spec::from_items(&items(pairs)).unwrap_err();
        (e.key.clone(), e.to_string())
    };
    let mut mixed = base();
    mixed.push(("patterns", strs(&["sobol"])));
    assert_eq!(err(mixed).0, "patterns");
    let mut unknown = base();
    unknown[0] = ("scenes", strs(&["cornel"]));
    let (key, msg) = err(unknown);
    assert!(
        key == "scenes" && msg.contains("did you mean 'cornell'"),
        "{key}: {msg}"
    );
    let mut odd = base();
    odd[2] = ("spp", Item::Int(12));
    let (key, msg) = err(odd);
    assert!(key == "spp" && msg.contains("power of two"), "{key}: {msg}");
    let (key, msg) = err(vec![
        ("patterns", strs(&["sobol"])),
        ("n", Item::Int(16)),
        ("spp", Item::Int(4)),
    ]);
    assert!(key == "spp" && msg.contains("scene study"), "{key}: {msg}");
    let mut sampler = base();
    sampler[1] = ("samplers", strs(&["sobel"]));
    assert_eq!(err(sampler).0, "samplers");
}
