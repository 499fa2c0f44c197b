//! `samplekit analyze` and `samplekit convergence`: metrics of a file or a generated pattern,
//! and integration-error convergence studies, as text, JSON and plots.

use crate::error::CliError;
use crate::json::{self, Json};
use crate::plot::{self, Series};
use clap::Args;
use samplekit::metrics::registry::{self, Field, Measurement};
use samplekit::metrics::{convergence as conv, integrands::Integrand, Points, NEVER};
use samplekit::options::Value;
use samplekit::points::{self, GenerateRequest};
use samplekit::{Options, PointSet};
use std::path::PathBuf;

#[derive(Args)]
pub struct AnalyzeArgs {
    /// A point file (.csv, .txt or .npy); or use --pattern
    pub file: Option<PathBuf>,
    /// Generate the points instead: a pattern name
    #[arg(long)]
    pub pattern: Option<String>,
    /// Number of points (with --pattern; default 1024, and the whole maximal set for poisson)
    #[arg(short = 'n', long = "n")]
    pub n: Option<u64>,
    /// Dimension (with --pattern)
    #[arg(short = 'd', long = "d", default_value_t = 2)]
    pub d: usize,
    /// Seed (with --pattern)
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Randomization kind (with --pattern)
    #[arg(long)]
    pub scramble: Option<String>,
    /// Pattern option as key=value (repeatable)
    #[arg(long = "opt", value_name = "KEY=VALUE")]
    pub opts: Vec<String>,
    /// Comma-separated metrics (`samplekit metrics` lists them): star,l2star,cd,wd,md,sd,periodic,mindist,nnd,mst,spectrum,pcf,tvalue
    #[arg(long, default_value = "star,l2star,cd,mindist")]
    pub metrics: String,
    /// A metric's option as METRIC.KEY=VALUE (repeatable; `samplekit metrics` lists them)
    #[arg(long = "metric-opt", value_name = "METRIC.KEY=VALUE")]
    pub metric_opts: Vec<String>,
    /// Frequencies per axis of the periodogram (default 256)
    #[arg(long)]
    pub size: Option<usize>,
    /// Realisations averaged in the spectrum and pcf (with --pattern; seeds seed, seed+1, ...)
    #[arg(long, default_value_t = 1)]
    pub realisations: u64,
    /// Compute the spectrum by the non-uniform FFT with this tolerance (|S − S_exact| ≤ tol·n)
    #[arg(long, value_name = "TOL")]
    pub nufft: Option<f64>,
    /// Tolerance of the star-discrepancy bounds when the exact value is too costly
    #[arg(long)]
    pub epsilon: Option<f64>,
    /// Distances on the unit torus (mindist, nnd)
    #[arg(long)]
    pub toroidal: bool,
    /// Refuse, before anything runs, a metric whose estimated time on one core (`samplekit
    /// metrics` lists each cost; calibrated, docs/estimates.md) exceeds this many seconds
    /// [default: 600]. Given, it is also the star discrepancy's time budget (exact when DEM's
    /// estimate fits it, else bounds refined within it; its own default 5) unless
    /// `--metric-opt star.max_seconds=` sets that
    #[arg(long)]
    pub max_seconds: Option<f64>,
    /// Print JSON instead of text
    #[arg(long)]
    pub json: bool,
    /// Write plots (spectrum.png, radial.png, anisotropy.png, pcf.png) into this directory
    #[arg(long)]
    pub plot: Option<PathBuf>,
}

#[derive(Args)]
pub struct ConvergenceArgs {
    /// Comma-separated pattern names
    #[arg(long, default_value = "sobol,halton,random")]
    pub patterns: String,
    /// Test integrand (product, gauss, halfplane, disk, genz-...)
    #[arg(long, default_value = "product")]
    pub integrand: String,
    /// Dimension
    #[arg(short = 'd', long = "d", default_value_t = 2)]
    pub d: usize,
    /// Smallest n = 2^min_log2
    #[arg(long, default_value_t = 4)]
    pub min_log2: u32,
    /// Largest n = 2^max_log2
    #[arg(long, default_value_t = 14)]
    pub max_log2: u32,
    /// Randomisations per n
    #[arg(long, default_value_t = 32)]
    pub seeds: usize,
    /// Base seed
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Print JSON instead of a table
    #[arg(long)]
    pub json: bool,
    /// Draw the log-log RMSE plot to this PNG
    #[arg(long)]
    pub plot: Option<PathBuf>,
}

/// Options from `--opt key=value` texts, checked against `specs`.
pub fn parse_options(
    what: &str,
    specs: &'static [samplekit::OptionSpec],
    opts: &[String],
) -> Result<Options, CliError> {
    Options::from_texts(what, specs, &opt_texts(opts)?).map_err(CliError::from)
}

fn opt_texts(opts: &[String]) -> Result<Vec<(String, String)>, CliError> {
    let mut texts: Vec<(String, String)> = Vec::new();
    for o in opts {
        let (k, v) = o
            .split_once('=')
            .ok_or_else(|| format!("--opt '{o}' is not KEY=VALUE"))?;
        texts.push((k.trim().to_string(), v.trim().to_string()));
    }
    Ok(texts)
}

/// A pattern's options from `--scramble` and `--opt key=value` texts.
pub fn pattern_options(
    info: &points::PatternInfo,
    scramble: &Option<String>,
    opts: &[String],
) -> Result<Options, CliError> {
    let mut texts = opt_texts(opts)?;
    if let Some(s) = scramble {
        if !info.options.iter().any(|o| o.name == "scramble") {
            return Err(format!("pattern '{}' has no scramble option", info.name).into());
        }
        texts.push(("scramble".into(), s.clone()));
    }
    Options::from_texts(&format!("pattern '{}'", info.name), info.options, &texts)
        .map_err(CliError::from)
}

fn check_png_dir(dir: &std::path::Path) -> Result<(), CliError> {
    std::fs::create_dir_all(dir).map_err(|e| format!("cannot create {}: {e}", dir.display()).into())
}

/// The metrics `--metrics` names, each registered, and every `--metric-opt` for one of them;
/// `--realisations` in range.
fn wanted_metrics(a: &AnalyzeArgs) -> Result<Vec<&str>, CliError> {
    let wanted: Vec<&str> = a
        .metrics
        .split(',')
        .map(str::trim)
        .filter(|s| !s.is_empty())
        .collect();
    if wanted.is_empty() {
        return Err(format!(
            "--metrics = '{}' names no metric (`samplekit metrics` lists them)",
            a.metrics
        )
        .into());
    }
    for m in &wanted {
        registry::metric(m)?;
    }
    for t in &a.metric_opts {
        let metric = t.split_once('.').map_or(t.as_str(), |p| p.0).trim();
        if !wanted.contains(&metric) {
            return Err(format!(
                "--metric-opt '{t}' is for metric '{metric}', which --metrics does not list"
            )
            .into());
        }
    }
    if a.realisations == 0 || a.realisations > 10_000 {
        return Err(format!(
            "--realisations = {} is out of range: 1..=10000",
            a.realisations
        )
        .into());
    }
    Ok(wanted)
}

/// The point sets to measure (the FILE, or `--realisations` sets of `--pattern` from
/// consecutive seeds) and how to name their source.
fn input_sets(a: &AnalyzeArgs) -> Result<(Vec<PointSet>, String), CliError> {
    Ok(match (&a.file, &a.pattern) {
        (Some(_), Some(_)) => return Err("give a FILE or --pattern, not both".into()),
        (None, None) => return Err("give a point FILE or --pattern NAME".into()),
        (Some(path), None) => {
            if a.realisations > 1 {
                return Err("--realisations needs --pattern".into());
            }
            (vec![crate::input::read(path)?], path.display().to_string())
        }
        (None, Some(name)) => {
            let info = points::pattern(name)?;
            let options = pattern_options(info, &a.scramble, &a.opts)?;
            let mut sets = Vec::new();
            for r in 0..a.realisations {
                let n = a.n.unwrap_or(if info.name == "poisson" {
                    u64::MAX
                } else {
                    1024
                });
                let req = GenerateRequest::new(info.name, n, a.d)
                    .seed(a.seed.wrapping_add(r))
                    .options(options.clone());
                sets.push(points::generate(&req)?);
            }
            (sets, format!("{} (seed {})", info.name, a.seed))
        }
    })
}

pub fn analyze(a: AnalyzeArgs) -> Result<(), CliError> {
    let wanted = wanted_metrics(&a)?;
    let limit = a.max_seconds.unwrap_or(600.0);
    crate::check_max_seconds(limit)?;
    let (sets, source) = input_sets(&a)?;
    let set = &sets[0];
    let p = Points::new(&set.data, set.n, set.d)?;
    if let Some(dir) = &a.plot {
        check_png_dir(dir)?;
    }
    let views = sets
        .iter()
        .map(|s| Points::new(&s.data, s.n, s.d))
        .collect::<samplekit::Result<Vec<_>>>()?;
    // every metric's options, shape and cost checked before the first is computed
    let mut planned = Vec::new();
    for &m in &wanted {
        let options = metric_options(m, &a)?;
        let seconds = registry::estimate_seconds(m, p.n(), p.d(), &options)?;
        let what = format!("metric {m} on {} points in {} dimensions", p.n(), p.d());
        // the star discrepancy given --max-seconds as its budget keeps to it by itself (its
        // estimate adds threshold accepting's walk to the bracketing's budget)
        let budgeted =
            m == "star" && a.max_seconds.is_some() && !has_opt(&a.metric_opts, m, "max_seconds");
        if !budgeted {
            crate::within_max_seconds(&what, seconds, limit)?;
        }
        registry::check_memory(m, p.n(), p.d(), &options)?;
        planned.push((m, options));
    }
    let mut out: Vec<(String, Json, String)> = Vec::new();
    for (m, options) in planned {
        let r = registry::evaluate(m, &views, &options, &NEVER)?;
        if let Some(dir) = &a.plot {
            plot_measurement(dir, &r, &source)?;
        }
        out.push((m.into(), measurement_json(&r), r.text));
    }
    if a.json {
        let obj = json::obj(vec![
            ("source", json::text(source)),
            ("n", json::int(p.n())),
            ("d", json::int(p.d())),
            (
                "metrics",
                json::object(out.into_iter().map(|(k, j, _)| (k, j)).collect()),
            ),
        ]);
        println!("{}", json::render(&obj));
    } else {
        println!("{source}: {} points in {} dimensions", p.n(), p.d());
        for (k, _, text) in out {
            println!("{k:10} {text}");
        }
    }
    Ok(())
}

/// Whether `--metric-opt` sets `metric.key`.
fn has_opt(opts: &[String], metric: &str, key: &str) -> bool {
    opts.iter().any(|t| {
        t.split_once('=')
            .and_then(|(k, _)| k.split_once('.'))
            .is_some_and(|(m, k)| m.trim() == metric && k.trim() == key)
    })
}

/// The options of metric `m` that `analyze`'s flags set (the registry holds the defaults).
fn metric_options(m: &str, a: &AnalyzeArgs) -> Result<Options, CliError> {
    let info = registry::metric(m)?;
    let mut texts = Vec::new();
    for t in &a.metric_opts {
        let bad = || format!("--metric-opt '{t}' is not METRIC.KEY=VALUE");
        let (key, value) = t.split_once('=').ok_or_else(bad)?;
        let (metric, key) = key.split_once('.').ok_or_else(bad)?;
        registry::metric(metric.trim())?;
        if metric.trim() == m {
            texts.push((key.trim().to_string(), value.trim().to_string()));
        }
    }
    let mut o = Options::from_texts(&format!("metric '{m}'"), info.options, &texts)?;
    match m {
        "star" => {
            if let Some(e) = a.epsilon {
                o.set("method", Value::Str("bounds".into()));
                o.set("epsilon", Value::Float(e));
            }
            if let Some(limit) = a.max_seconds {
                if !has_opt(&a.metric_opts, m, "max_seconds") {
                    o.set("max_seconds", Value::Float(limit));
                }
            }
        }
        "mindist" | "nnd" if a.toroidal => o.set("toroidal", Value::Bool(true)),
        "spectrum" => {
            if let Some(size) = a.size {
                o.set("size", Value::Int(size.min(i64::MAX as usize) as i64));
            }
            if let Some(t) = a.nufft {
                o.set("tolerance", Value::Float(t));
            }
        }
        _ => {}
    }
    registry::resolve(m, &o)
        .map(|(_, o)| o)
        .map_err(CliError::from)
}

/// A field as JSON.
fn field_json(f: &Field) -> Json {
    match f {
        Field::Num(x) => json::num(*x),
        Field::Int(i) => json::int(*i),
        Field::Bool(b) => Json::Bool(*b),
        Field::Text(t) => json::text(t.clone()),
        Field::Nums(v) => json::nums(v),
        Field::Absent => Json::Null,
    }
}

/// A measurement as JSON: its fields as an object, or the bare value of a one-value metric.
fn measurement_json(r: &Measurement) -> Json {
    match r.fields.as_slice() {
        [("value", f)] => field_json(f),
        fields => json::object(
            fields
                .iter()
                .map(|(k, f)| (k.to_string(), field_json(f)))
                .collect(),
        ),
    }
}

/// The plots of a measurement that has any: the spectrum (periodogram, radial power,
/// anisotropy) and the pair correlation.
fn plot_measurement(dir: &std::path::Path, r: &Measurement, source: &str) -> Result<(), CliError> {
    let nums = |k: &str| match r.field(k) {
        Some(Field::Nums(v)) => v.as_slice(),
        _ => &[],
    };
    let curve = |x: &[f64], y: &[f64], skip: usize| -> Vec<(f64, f64)> {
        x.iter()
            .copied()
            .zip(y.iter().copied())
            .skip(skip)
            .collect()
    };
    let line = |file: &str, title: String, xl: &str, yl: &str, name: &str, points| {
        plot::lines(
            &dir.join(file),
            &title,
            xl,
            yl,
            &[Series {
                name: name.into(),
                points,
            }],
            false,
        )
    };
    if let Some(per) = &r.periodogram {
        plot::periodogram_image(&dir.join("spectrum.png"), per.size, &per.values)?;
        let f = nums("frequency");
        line(
            "radial.png",
            format!("radial power spectrum: {source}"),
            "|f|",
            "P(|f|)",
            "radial mean",
            curve(f, nums("radial"), 1),
        )?;
        line(
            "anisotropy.png",
            format!("anisotropy: {source}"),
            "|f|",
            "dB",
            "anisotropy",
            curve(f, nums("anisotropy_db"), 1),
        )?;
    }
    if r.metric == "pcf" {
        line(
            "pcf.png",
            format!("pair correlation: {source}"),
            "r",
            "g(r)",
            "g(r)",
            curve(nums("r"), nums("g"), 0),
        )?;
    }
    Ok(())
}

pub fn convergence(a: ConvergenceArgs) -> Result<(), CliError> {
    let f = Integrand::new(&a.integrand, a.d)?;
    if a.plot
        .as_ref()
        .is_some_and(|p| p.extension().and_then(|e| e.to_str()) != Some("png"))
    {
        return Err("--plot must end in .png".into());
    }
    let mut results = Vec::new();
    for name in a
        .patterns
        .split(',')
        .map(str::trim)
        .filter(|s| !s.is_empty())
    {
        let info = points::pattern(name)?;
        if a.d > info.max_dim {
            return Err(samplekit::Error::range(
                "d",
                a.d,
                format!("1..={} for {}", info.max_dim, info.name),
            )
            .into());
        }
        let req = GenerateRequest::new(info.name, 1, a.d);
        let r = conv::convergence(&req, &f, (a.min_log2, a.max_log2), a.seeds, a.seed, &NEVER)
            .map_err(|e| format!("{}: {e}", info.name))?;
        results.push((info.name, r));
    }
    if results.is_empty() {
        return Err("--patterns names no pattern".into());
    }
    if let Some(path) = &a.plot {
        let series: Vec<Series> = results
            .iter()
            .map(|(name, r)| Series {
                name: format!("{name} (slope {:.2})", r.slope),
                points: r
                    .n
                    .iter()
                    .map(|&n| n as f64)
                    .zip(r.rmse.iter().copied())
                    .collect(),
            })
            .collect();
        plot::lines(
            path,
            &format!("RMSE of {} in {}D, {} seeds", a.integrand, a.d, a.seeds),
            "n",
            "RMSE",
            &series,
            true,
        )?;
    }
    if a.json {
        let pats: Vec<Json> = results
            .iter()
            .map(|(name, r)| {
                json::obj(vec![
                    ("pattern", json::text(name.to_string())),
                    (
                        "n",
                        Json::Array(r.n.iter().map(|&v| json::int(v)).collect()),
                    ),
                    ("rmse", json::nums(&r.rmse)),
                    ("slope", json::num(r.slope)),
                    ("slope_se", json::num(r.slope_se)),
                ])
            })
            .collect();
        let obj = json::obj(vec![
            ("integrand", json::text(a.integrand.clone())),
            ("integral", json::num(f.integral())),
            ("d", json::int(a.d)),
            ("seeds", json::int(a.seeds)),
            ("patterns", Json::Array(pats)),
        ]);
        println!("{}", json::render(&obj));
    } else {
        print!("{:>10}", "n");
        for (name, _) in &results {
            print!(" {name:>14}");
        }
        println!();
        for (i, n) in results[0].1.n.iter().enumerate() {
            print!("{n:>10}");
            for (_, r) in &results {
                print!(" {:>14.6e}", r.rmse[i]);
            }
            println!();
        }
        print!("{:>10}", "slope");
        for (_, r) in &results {
            print!(" {:>14}", format!("{:.3}±{:.3}", r.slope, r.slope_se));
        }
        println!();
    }
    Ok(())
}
