//! `samplekit analyze` and `samplekit convergence`: metrics of a file or a generated pattern,
//! and integration-error convergence studies, as text, JSON and plots.

use crate::json::Json;
use crate::plot::{self, Series};
use clap::Args;
use samplekit::metrics::{
    convergence as conv, distance, integrands::Integrand, l2, nufft, pcf, spectrum, star, tvalue,
    Points, NEVER,
};
use samplekit::points::{self, GenerateRequest};
use samplekit::{Options, PointSet};
use std::path::PathBuf;

/// Every metric `analyze` knows.
pub const METRICS: &[&str] = &[
    "star", "l2star", "cd", "wd", "md", "sd", "periodic", "mindist", "nnd", "mst", "spectrum",
    "pcf", "tvalue",
];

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
    /// Comma-separated metrics: star,l2star,cd,wd,md,sd,periodic,mindist,nnd,mst,spectrum,pcf,tvalue
    #[arg(long, default_value = "star,l2star,cd,mindist")]
    pub metrics: String,
    /// Frequencies per axis of the periodogram
    #[arg(long, default_value_t = 256)]
    pub size: usize,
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
) -> Result<Options, String> {
    Options::from_texts(what, specs, &opt_texts(opts)?).map_err(|e| e.to_string())
}

fn opt_texts(opts: &[String]) -> Result<Vec<(String, String)>, String> {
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
) -> Result<Options, String> {
    let mut texts = opt_texts(opts)?;
    if let Some(s) = scramble {
        if !info.options.iter().any(|o| o.name == "scramble") {
            return Err(format!("pattern '{}' has no scramble option", info.name));
        }
        texts.push(("scramble".into(), s.clone()));
    }
    Options::from_texts(&format!("pattern '{}'", info.name), info.options, &texts)
        .map_err(|e| e.to_string())
}

fn check_png_dir(dir: &std::path::Path) -> Result<(), String> {
    std::fs::create_dir_all(dir).map_err(|e| format!("cannot create {}: {e}", dir.display()))
}

pub fn analyze(a: AnalyzeArgs) -> Result<(), String> {
    let wanted: Vec<&str> = a
        .metrics
        .split(',')
        .map(str::trim)
        .filter(|s| !s.is_empty())
        .collect();
    for m in &wanted {
        if !METRICS.contains(m) {
            return Err(samplekit::Error::unknown("metric", m, METRICS).to_string());
        }
    }
    if a.realisations == 0 || a.realisations > 10_000 {
        return Err(format!(
            "--realisations = {} is out of range: 1..=10000",
            a.realisations
        ));
    }
    let (sets, source): (Vec<PointSet>, String) = match (&a.file, &a.pattern) {
        (Some(_), Some(_)) => return Err("give a FILE or --pattern, not both".into()),
        (None, None) => return Err("give a point FILE or --pattern NAME".into()),
        (Some(path), None) => {
            if a.realisations > 1 {
                return Err("--realisations needs --pattern".into());
            }
            (vec![crate::input::read(path)?], path.display().to_string())
        }
        (None, Some(name)) => {
            let info = points::pattern(name).map_err(|e| e.to_string())?;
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
                sets.push(points::generate(&req).map_err(|e| e.to_string())?);
            }
            (sets, format!("{} (seed {})", info.name, a.seed))
        }
    };
    let set = &sets[0];
    let p = Points::new(&set.data, set.n, set.d).map_err(|e| e.to_string())?;
    if let Some(dir) = &a.plot {
        check_png_dir(dir)?;
    }
    let err = |e: samplekit::Error| e.to_string();
    let mut out: Vec<(String, Json, String)> = Vec::new();
    for &m in &wanted {
        match m {
            "star" => {
                let opts = star::StarOptions {
                    method: match a.epsilon {
                        Some(e) => star::StarMethod::Bounds { epsilon: e },
                        None => star::StarMethod::Auto,
                    },
                    ..Default::default()
                };
                let r = star::star_discrepancy(&p, &opts, &NEVER).map_err(err)?;
                let text = if r.exact {
                    format!("{} (exact, {})", r.lower, r.method)
                } else {
                    format!("between {} and {} ({})", r.lower, r.upper, r.method)
                };
                out.push((
                    m.into(),
                    Json::obj(vec![
                        ("lower", Json::Num(r.lower)),
                        ("upper", Json::Num(r.upper)),
                        ("exact", Json::Bool(r.exact)),
                        ("box", Json::nums(&r.corner)),
                        ("closed", Json::Bool(r.closed)),
                        ("method", Json::Str(r.method.into())),
                    ]),
                    text,
                ));
            }
            "l2star" | "cd" | "wd" | "md" | "sd" | "periodic" => {
                let kind = l2::L2Kind::from_name(m).map_err(err)?;
                let v = l2::l2_discrepancy(&p, kind, l2::Algorithm::Auto, &NEVER).map_err(err)?;
                out.push((m.into(), Json::Num(v), v.to_string()));
            }
            "mindist" => {
                let r = distance::min_distance(&p, a.toroidal, &NEVER).map_err(err)?;
                let norm = distance::max_min_distance(p.n(), p.d())
                    .ok()
                    .map(|dm| r.distance / dm);
                let mut text = r.distance.to_string();
                if let Some(v) = norm {
                    text += &format!(" (normalised {v:.4})");
                }
                if r.duplicates > 0 {
                    text += &format!(" ({} duplicate pairs left out)", r.duplicates);
                }
                out.push((
                    m.into(),
                    Json::obj(vec![
                        ("distance", Json::Num(r.distance)),
                        ("normalized", norm.map_or(Json::Null, Json::Num)),
                        ("duplicates", Json::Int(r.duplicates as i128)),
                        ("toroidal", Json::Bool(a.toroidal)),
                    ]),
                    text,
                ));
            }
            "nnd" => {
                let v = distance::mean_nearest_neighbour(&p, a.toroidal, &NEVER).map_err(err)?;
                out.push((m.into(), Json::Num(v), v.to_string()));
            }
            "mst" => {
                let v = distance::mst_mean_edge(&p, &NEVER).map_err(err)?;
                out.push((m.into(), Json::Num(v), v.to_string()));
            }
            "spectrum" => {
                let mut all = Vec::new();
                for s in &sets {
                    let q = Points::new(&s.data, s.n, s.d).map_err(err)?;
                    let axes = (0, 1.min(s.d - 1));
                    all.push(
                        match a.nufft {
                            None => spectrum::periodogram_2d(&q, axes, a.size, &NEVER),
                            Some(t) => nufft::periodogram_2d_nufft(&q, axes, a.size, t, &NEVER),
                        }
                        .map_err(err)?,
                    );
                }
                let avg = spectrum::average(&all).map_err(err)?;
                let rad = spectrum::radial(&avg);
                // the low-frequency power: mean over rings 1..=√n/4 (below the blue-noise peak)
                let low_end = ((p.n() as f64).sqrt() / 4.0).max(1.0) as usize;
                let low: Vec<f64> = rad.mean[1..=low_end.min(rad.mean.len() - 1)].to_vec();
                let low_mean = low.iter().sum::<f64>() / low.len() as f64;
                let finite_an: Vec<f64> = rad.anisotropy[1..]
                    .iter()
                    .copied()
                    .filter(|v| v.is_finite())
                    .collect();
                let mean_an = finite_an.iter().sum::<f64>() / finite_an.len().max(1) as f64;
                if let Some(dir) = &a.plot {
                    plot::periodogram_image(&dir.join("spectrum.png"), avg.size, &avg.values)?;
                    let pts = |v: &[f64]| -> Vec<(f64, f64)> {
                        rad.frequency
                            .iter()
                            .copied()
                            .zip(v.iter().copied())
                            .skip(1)
                            .collect()
                    };
                    plot::lines(
                        &dir.join("radial.png"),
                        &format!("radial power spectrum: {source}"),
                        "|f|",
                        "P(|f|)",
                        &[Series {
                            name: "radial mean".into(),
                            points: pts(&rad.mean),
                        }],
                        false,
                    )?;
                    plot::lines(
                        &dir.join("anisotropy.png"),
                        &format!("anisotropy: {source}"),
                        "|f|",
                        "dB",
                        &[Series {
                            name: "anisotropy".into(),
                            points: pts(&rad.anisotropy),
                        }],
                        false,
                    )?;
                }
                out.push((
                    m.into(),
                    Json::obj(vec![
                        ("size", Json::Int(a.size as i128)),
                        ("realisations", Json::Int(sets.len() as i128)),
                        ("frequency", Json::nums(&rad.frequency)),
                        ("radial", Json::nums(&rad.mean)),
                        ("anisotropy_db", Json::nums(&rad.anisotropy)),
                        ("low_frequency_power", Json::Num(low_mean)),
                    ]),
                    format!("low-frequency power {low_mean:.4} (white noise = 1), mean anisotropy {mean_an:.2} dB"),
                ));
            }
            "pcf" => {
                let spacing = (p.n() as f64).powf(-1.0 / p.d() as f64);
                let radii: Vec<f64> = (1..=60)
                    .map(|k| (k as f64 * spacing / 20.0).min(0.5))
                    .collect();
                let sigma = pcf::default_sigma(p.n(), p.d());
                let mut g = vec![0.0; radii.len()];
                for s in &sets {
                    let q = Points::new(&s.data, s.n, s.d).map_err(err)?;
                    for (a, v) in g
                        .iter_mut()
                        .zip(pcf::pcf(&q, &radii, sigma, &NEVER).map_err(err)?)
                    {
                        *a += v / sets.len() as f64;
                    }
                }
                if let Some(dir) = &a.plot {
                    plot::lines(
                        &dir.join("pcf.png"),
                        &format!("pair correlation: {source}"),
                        "r",
                        "g(r)",
                        &[Series {
                            name: "g(r)".into(),
                            points: radii.iter().copied().zip(g.iter().copied()).collect(),
                        }],
                        false,
                    )?;
                }
                let peak =
                    radii.iter().zip(&g).fold(
                        (0.0, f64::MIN),
                        |b, (&r, &v)| if v > b.1 { (r, v) } else { b },
                    );
                out.push((
                    m.into(),
                    Json::obj(vec![
                        ("r", Json::nums(&radii)),
                        ("g", Json::nums(&g)),
                        ("sigma", Json::Num(sigma)),
                    ]),
                    format!(
                        "peak g = {:.3} at r = {:.5} (sigma {sigma:.5})",
                        peak.1, peak.0
                    ),
                ));
            }
            "tvalue" => {
                let t = tvalue::t_value_of_points(&p).map_err(err)?;
                out.push((
                    m.into(),
                    Json::Int(t as i128),
                    format!("{t} (m = {}, s = {})", p.n().trailing_zeros(), p.d()),
                ));
            }
            _ => unreachable!("checked against METRICS"),
        }
    }
    if a.json {
        let obj = Json::obj(vec![
            ("source", Json::Str(source)),
            ("n", Json::Int(p.n() as i128)),
            ("d", Json::Int(p.d() as i128)),
            (
                "metrics",
                Json::Obj(out.into_iter().map(|(k, j, _)| (k, j)).collect()),
            ),
        ]);
        println!("{}", obj.render());
    } else {
        println!("{source}: {} points in {} dimensions", p.n(), p.d());
        for (k, _, text) in out {
            println!("{k:10} {text}");
        }
    }
    Ok(())
}

pub fn convergence(a: ConvergenceArgs) -> Result<(), String> {
    let f = Integrand::new(&a.integrand, a.d).map_err(|e| e.to_string())?;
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
        let info = points::pattern(name).map_err(|e| e.to_string())?;
        if a.d > info.max_dim {
            return Err(samplekit::Error::range(
                "d",
                a.d,
                format!("1..={} for {}", info.max_dim, info.name),
            )
            .to_string());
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
                Json::obj(vec![
                    ("pattern", Json::Str(name.to_string())),
                    (
                        "n",
                        Json::Arr(r.n.iter().map(|&v| Json::Int(v as i128)).collect()),
                    ),
                    ("rmse", Json::nums(&r.rmse)),
                    ("slope", Json::Num(r.slope)),
                    ("slope_se", Json::Num(r.slope_se)),
                ])
            })
            .collect();
        let obj = Json::obj(vec![
            ("integrand", Json::Str(a.integrand.clone())),
            ("integral", Json::Num(f.integral())),
            ("d", Json::Int(a.d as i128)),
            ("seeds", Json::Int(a.seeds as i128)),
            ("patterns", Json::Arr(pats)),
        ]);
        println!("{}", obj.render());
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
