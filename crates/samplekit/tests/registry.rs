//! The registries are the single source of names and defaults: every name is registered once,
//! and every option's listed default (`OptionSpec::default`) is what a call without the
//! option uses — the output with the default set explicitly equals the output without it.

use samplekit::cancel::NEVER;
use samplekit::film::Mode;
use samplekit::filter::{filters, Filter};
use samplekit::metrics::{registry, Points};
use samplekit::options::{OptionSpec, Value};
use samplekit::points::{generate, patterns, GenerateRequest};
use samplekit::render::{self, Settings};
use samplekit::sampler::{render_samples, samplers, SamplerRequest};
use samplekit::scene::{scenes, Scene};
use samplekit::Options;
use std::collections::HashSet;

/// Each option with a listed default, as a one-option map holding that default.
fn explicit_defaults(specs: &[OptionSpec]) -> Vec<(&'static str, Options)> {
    specs
        .iter()
        .filter(|s| !s.default.is_empty())
        .map(|s| {
            let v = Value::parse(s.name, s.kind, s.default)
                .unwrap_or_else(|e| panic!("default of {}: {e}", s.name));
            let mut o = Options::new();
            o.set(s.name, v);
            (s.name, o)
        })
        .collect()
}

/// The number of names, each seen once.
fn once<'a>(what: &str, names: impl Iterator<Item = &'a str>) -> usize {
    let mut seen = HashSet::new();
    for n in names {
        assert!(seen.insert(n), "{what} '{n}' registered twice");
    }
    seen.len()
}

#[test]
fn every_name_is_registered_once() {
    assert!(once("pattern", patterns().iter().map(|p| p.name)) >= 11);
    assert!(once("sampler", samplers().iter().map(|s| s.name)) >= 8);
    assert!(once("filter", filters().iter().map(|f| f.name)) >= 5);
    assert!(once("scene", scenes().iter().map(|s| s.name)) >= 5);
    for p in patterns() {
        once(p.name, p.options.iter().map(|o| o.name));
    }
    for s in samplers() {
        once(s.name, s.options.iter().map(|o| o.name));
    }
    for f in filters() {
        once(f.name, f.options.iter().map(|o| o.name));
    }
    assert!(once("metric", registry::metrics().iter().map(|m| m.name)) >= 13);
    for m in registry::metrics() {
        once(m.name, m.options.iter().map(|o| o.name));
    }
}

#[test]
fn listed_metric_defaults_are_the_defaults() {
    let set = generate(&GenerateRequest::new("sobol", 256, 2).seed(3)).unwrap();
    let other = generate(&GenerateRequest::new("sobol", 256, 2).seed(4)).unwrap();
    let p = Points::new(&set.data, 256, 2).unwrap();
    let q = Points::new(&other.data, 256, 2).unwrap();
    for info in registry::metrics() {
        // the spectrum at a small size, so the test stays fast (its default is checked below)
        let mut base = Options::new();
        if info.name == "spectrum" {
            base.set("size", Value::Int(32));
        }
        let plain = registry::evaluate(info.name, &[p, q], &base, &NEVER).unwrap();
        for (name, opts) in explicit_defaults(info.options) {
            let mut o = base.clone();
            for (k, v) in opts.iter() {
                if !(info.name == "spectrum" && k == "size") {
                    o.set(k, v.clone());
                }
            }
            let m = registry::evaluate(info.name, &[p, q], &o, &NEVER).unwrap();
            // compared as text: NaN fields (rings without anisotropy) are equal there
            assert!(
                format!("{m:?}") == format!("{plain:?}"),
                "{}: the listed default of {name} is not the default",
                info.name
            );
        }
    }
    let size = |o: &Options| {
        registry::evaluate("spectrum", &[p], o, &NEVER)
            .unwrap()
            .number("size")
    };
    let mut listed = Options::new();
    listed.set("size", Value::Int(256));
    assert_eq!(size(&Options::new()), size(&listed));
}

#[test]
fn listed_pattern_defaults_are_the_defaults() {
    for info in patterns() {
        let (n, d) = match info.name {
            "poisson" => (400, 2),
            "stratified" => (256, 2),
            _ => (256, 3.min(info.max_dim)),
        };
        let req = GenerateRequest::new(info.name, n, d).seed(5);
        let plain = generate(&req).unwrap_or_else(|e| panic!("{}: {e}", info.name));
        for (name, opts) in explicit_defaults(info.options) {
            let set = generate(&req.clone().options(opts))
                .unwrap_or_else(|e| panic!("{} {name}: {e}", info.name));
            assert!(
                set == plain,
                "{}: the listed default of {name} is not the default",
                info.name
            );
        }
    }
}

#[test]
fn listed_sampler_defaults_are_the_defaults() {
    for info in samplers() {
        let req = SamplerRequest::new(info.name, 4)
            .resolution([8, 4])
            .seed(2)
            .options(Options::new())
            .round_spp(true);
        let plain = render_samples(&req, 6, 1 << 30).unwrap();
        for (name, options) in explicit_defaults(info.options) {
            let r = SamplerRequest {
                options,
                ..req.clone()
            };
            assert!(
                render_samples(&r, 6, 1 << 30).unwrap() == plain,
                "{}: the listed default of {name} is not the default",
                info.name
            );
        }
    }
}

#[test]
fn listed_filter_and_scene_defaults_are_the_defaults() {
    for info in filters() {
        let plain = Filter::new(info.name, &Options::new()).unwrap();
        for (name, opts) in explicit_defaults(info.options) {
            let f = Filter::new(info.name, &opts).unwrap();
            assert_eq!(f.params(), plain.params(), "{} {name}", info.name);
            assert_eq!(f.radius(), plain.radius(), "{} {name}", info.name);
            let xs: Vec<f64> = (0..50).map(|i| i as f64 * 0.07 - 1.7).collect();
            let a: Vec<f64> = xs.iter().map(|&x| f.evaluate(x, 0.3 * x)).collect();
            let b: Vec<f64> = xs.iter().map(|&x| plain.evaluate(x, 0.3 * x)).collect();
            assert_eq!(
                a, b,
                "{}: the listed default of {name} is not the default",
                info.name
            );
        }
    }
    let render = |scene: &Scene| {
        let s = Settings {
            size: [12, 8],
            spp: 4,
            sampler: "sobol".into(),
            sampler_options: Options::new(),
            seed: 1,
            filter: Filter::new("gaussian", &Options::new()).unwrap(),
            mode: Mode::Splat,
            memory_limit: 1 << 30,
        };
        render::render(&render::film(&s).unwrap(), scene, &NEVER, &|_| {})
            .unwrap()
            .data
    };
    for info in scenes() {
        let plain = render(&Scene::new(info.name, &Options::new(), [12, 8]).unwrap());
        for (name, opts) in explicit_defaults(info.options) {
            let img = render(&Scene::new(info.name, &opts, [12, 8]).unwrap());
            assert!(
                img == plain,
                "{}: the listed default of {name} is not the default",
                info.name
            );
        }
    }
}

/// Every option of every registry, with its owner.
fn every_spec() -> Vec<(String, &'static OptionSpec)> {
    let mut all: Vec<(String, &'static OptionSpec)> = Vec::new();
    let mut add = |owner: &str, specs: &'static [OptionSpec]| {
        all.extend(specs.iter().map(|s| (owner.to_string(), s)));
    };
    for p in patterns() {
        add(p.name, p.options);
    }
    for s in samplers() {
        add(s.name, s.options);
    }
    for f in filters() {
        add(f.name, f.options);
    }
    for s in scenes() {
        add(s.name, s.options);
    }
    for m in registry::metrics() {
        add(m.name, m.options);
    }
    all
}

/// The listed range of a number option is the range enforced: it is read by `Bounds` (or is
/// one of the ranges stated in terms of other values, which their owners check), its default
/// lies inside, and a value just outside it is refused with the listed range in the message.
#[test]
fn listed_ranges_are_enforced() {
    use samplekit::options::{Bounds, OptionKind};
    // ranges in terms of n, d or the domain: checked by the pattern itself
    let symbolic = [
        "0 or 1..=d",
        "a 64-bit integer (negative: its two's-complement bits)",
    ];
    let mut unread = Vec::new();
    for (owner, s) in every_spec() {
        if !matches!(s.kind, OptionKind::Int | OptionKind::Float) {
            continue;
        }
        let Some(b) = Bounds::parse(s.range) else {
            if !symbolic.contains(&s.range) {
                unread.push(format!("{owner}.{} '{}'", s.name, s.range));
            }
            continue;
        };
        if !s.default.is_empty() {
            let d = match Value::parse(s.name, s.kind, s.default).unwrap() {
                Value::Int(i) => i as f64,
                Value::Float(x) => x,
                v => panic!("{owner}.{}: default {v}", s.name),
            };
            assert!(
                b.contains(d),
                "{owner}.{}: default {d} outside '{}'",
                s.name,
                s.range
            );
        }
        let outside = match &b {
            Bounds::Interval(lo, lo_in, _, _) => {
                if *lo_in {
                    lo - 1.0
                } else {
                    *lo
                }
            }
            Bounds::OneOf(v) => v.iter().fold(f64::NEG_INFINITY, |a, &b| a.max(b)) + 1.0,
        };
        let value = if s.kind == OptionKind::Int {
            Value::Int(outside as i64)
        } else {
            Value::Float(outside)
        };
        let err = Options::from_pairs(
            &owner,
            std::slice::from_ref(s),
            vec![(s.name.to_string(), value)],
        )
        .expect_err(&format!("{owner}.{} = {outside} accepted", s.name))
        .to_string();
        assert!(err.contains(s.range), "{owner}.{}: {err}", s.name);
    }
    assert!(unread.is_empty(), "ranges not read: {unread:?}");
}

#[test]
fn bounds_read_each_form() {
    use samplekit::options::Bounds;
    let b = |t: &str| Bounds::parse(t).unwrap_or_else(|| panic!("{t}"));
    assert_eq!(b("1..=2^20"), Bounds::Interval(1.0, true, 1048576.0, true));
    assert_eq!(
        b("(0, 1) relative to the smallest side"),
        Bounds::Interval(0.0, false, 1.0, false)
    );
    assert_eq!(b("[0, 1)"), Bounds::Interval(0.0, true, 1.0, false));
    assert_eq!(
        b("0 < radius <= 32 pixels"),
        Bounds::Interval(0.0, false, 32.0, true)
    );
    assert_eq!(
        b("-10..=10, usually 0..=1"),
        Bounds::Interval(-10.0, true, 10.0, true)
    );
    assert_eq!(b("2, 4 or 6"), Bounds::OneOf(vec![2.0, 4.0, 6.0]));
    assert_eq!(b("1 or 2"), Bounds::OneOf(vec![1.0, 2.0]));
    assert_eq!(
        b(">= 0 (0: about a second)"),
        Bounds::Interval(0.0, true, f64::INFINITY, false)
    );
    assert_eq!(b("> 0"), Bounds::Interval(0.0, false, f64::INFINITY, false));
    assert_eq!(Bounds::parse("1..=n-1"), None);
    assert_eq!(Bounds::parse("0 or 1..=d"), None);
    assert!(!b("(0, 1)").contains(f64::NAN));
}

/// The check before a metric runs (`estimate_seconds`, from n and d alone) refuses exactly
/// the shapes the metric itself refuses, with the same message, and grows with n.
#[test]
fn estimates_refuse_what_the_metrics_refuse() {
    for m in registry::metrics() {
        for (n, d) in [(1usize, 2usize), (2, 2), (3, 2), (16, 3), (64, 2)] {
            let req = GenerateRequest::new("sobol", n as u64, d).seed(1);
            let set = generate(&req).unwrap();
            let p = Points::new(&set.data, n, d).unwrap();
            let run = registry::evaluate(m.name, &[p], &Options::new(), &NEVER);
            let est = registry::estimate_seconds(m.name, n, d, &Options::new());
            match (&run, &est) {
                (Ok(_), Ok(s)) => assert!(*s >= 0.0 && s.is_finite(), "{}: {s}", m.name),
                (Err(a), Err(b)) => assert_eq!(a.to_string(), b.to_string(), "{} n = {n}", m.name),
                _ => panic!(
                    "{} n = {n} d = {d}: run {:?}, estimate {:?}",
                    m.name,
                    run.map(|r| r.value),
                    est
                ),
            }
        }
        let small = registry::estimate_seconds(m.name, 1024, 2, &Options::new()).unwrap();
        let big = registry::estimate_seconds(m.name, 1 << 20, 2, &Options::new()).unwrap();
        assert!(big > small, "{}: {small} then {big}", m.name);
    }
}
