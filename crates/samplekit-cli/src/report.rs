//! `samplekit report CONFIG.toml [-o DIR]`: the demo's page for the user's own choice of
//! patterns, metrics, samplers, filters, scenes and theory cases. The file is read into a
//! [`Plan`] and checked completely before anything runs; every error names the key, the
//! allowed values and the line (`CONFIG.toml:LINE: message`). The schema is in the README.

use crate::config::{choice, int_in, names_in, no_duplicates, pattern_choice, Source, S};
use crate::demo::{self, ConvergencePlan, GalleryPlan, Plan, RenderPlan, TheoryCase, TheoryPlan};
use crate::error::CliError;
use clap::Args;
use samplekit::filter::{self, Filter};
use samplekit::metrics::integrands;
use samplekit::theory::Signal;
use samplekit::{sampler, scene, Options};
use serde::Deserialize;
use std::path::PathBuf;

#[derive(Args)]
pub struct ReportArgs {
    /// The report's description (TOML; the README lists its keys)
    pub config: PathBuf,
    /// Output directory (default: the config's `output`, else ./samplekit-report)
    #[arg(short = 'o', long)]
    pub output: Option<PathBuf>,
    /// Refuse, before anything runs, a report whose estimated time on one core (its metrics,
    /// integrands and renders; docs/estimates.md) exceeds this
    #[arg(long, default_value_t = 3600.0)]
    pub max_seconds: f64,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct Config {
    title: Option<String>,
    seed: Option<S<i64>>,
    output: Option<String>,
    gallery: Option<S<GalleryCfg>>,
    convergence: Option<S<ConvergenceCfg>>,
    renders: Option<S<RendersCfg>>,
    theory: Option<S<TheoryCfg>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct GalleryCfg {
    patterns: Vec<S<toml::Value>>,
    n: Option<S<i64>>,
    metrics: Option<Vec<S<String>>>,
    spectrum_seeds: Option<S<i64>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct ConvergenceCfg {
    patterns: Option<Vec<S<toml::Value>>>,
    integrands: Option<Vec<S<String>>>,
    dim: Option<S<i64>>,
    log2_n: Option<S<Vec<i64>>>,
    randomizations: Option<S<i64>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RendersCfg {
    samplers: Vec<S<toml::Value>>,
    filters: Option<Vec<S<toml::Value>>>,
    scene: Option<S<toml::Value>>,
    size: Option<S<Vec<i64>>>,
    spp: Option<S<i64>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct TheoryCfg {
    cases: Option<Vec<S<CaseCfg>>>,
    one_spp: Option<bool>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct CaseCfg {
    signal: S<String>,
    frequency: S<f64>,
    rate: Option<S<i64>>,
    filter: Option<S<String>>,
    jitter: Option<bool>,
}

fn gallery(src: &Source, g: &GalleryCfg) -> Result<GalleryPlan, CliError> {
    let patterns = g
        .patterns
        .iter()
        .map(|e| pattern_choice(src, e))
        .collect::<Result<Vec<_>, _>>()?;
    no_duplicates(src, "pattern", &g.patterns, &patterns)?;
    let def = GalleryPlan::default();
    let metrics = match &g.metrics {
        None => def.metrics,
        Some(list) => names_in(src, "metric", list, demo::GALLERY_METRICS)?,
    };
    Ok(GalleryPlan {
        patterns,
        n: int_in(src, "gallery.n", &g.n, def.n as i64, 2, 1 << 16)? as u64,
        metrics,
        spectrum_seeds: int_in(
            src,
            "gallery.spectrum_seeds",
            &g.spectrum_seeds,
            def.spectrum_seeds as i64,
            1,
            64,
        )? as usize,
    })
}

fn convergence(
    src: &Source,
    c: &S<ConvergenceCfg>,
    gallery: Option<&GalleryPlan>,
) -> Result<ConvergencePlan, CliError> {
    let cfg = c.get_ref();
    let def = ConvergencePlan::default();
    let patterns = match (&cfg.patterns, gallery) {
        (Some(list), _) => {
            let p = list
                .iter()
                .map(|e| pattern_choice(src, e))
                .collect::<Result<Vec<_>, _>>()?;
            no_duplicates(src, "pattern", list, &p)?;
            p
        }
        (None, Some(g)) => g.patterns.clone(),
        (None, None) => {
            return Err(src.at(
                c.span(),
                "[convergence] needs patterns = [...] (or a [gallery] to take them from)",
            ))
        }
    };
    let integrands = match &cfg.integrands {
        None => def.integrands,
        Some(list) => names_in(src, "integrand", list, integrands::NAMES)?,
    };
    let log2_n = match &cfg.log2_n {
        None => def.log2_n,
        Some(v) => match v.get_ref()[..] {
            [a, b] if 0 <= a && a <= b && b <= 20 => (a as u32, b as u32),
            _ => {
                return Err(src.at(
                    v.span(),
                    format!(
                        "log2_n = {:?} is out of range: [a, b] with 0 <= a <= b <= 20",
                        v.get_ref()
                    ),
                ))
            }
        },
    };
    Ok(ConvergencePlan {
        patterns,
        integrands,
        dim: int_in(src, "convergence.dim", &cfg.dim, def.dim as i64, 1, 64)? as usize,
        log2_n,
        randomizations: int_in(
            src,
            "convergence.randomizations",
            &cfg.randomizations,
            def.randomizations as i64,
            2,
            256,
        )? as usize,
    })
}

fn renders(src: &Source, r: &RendersCfg) -> Result<RenderPlan, CliError> {
    let def = RenderPlan::default();
    let samplers = r
        .samplers
        .iter()
        .map(|e| {
            choice(src, "sampler", e, |n| {
                sampler::sampler_info(n).map(|i| (i.name, i.options))
            })
        })
        .collect::<Result<Vec<_>, _>>()?;
    no_duplicates(src, "sampler", &r.samplers, &samplers)?;
    let filters = match &r.filters {
        None => def.filters,
        Some(list) => {
            let choices = list
                .iter()
                .map(|e| {
                    choice(src, "filter", e, |n| {
                        filter::filter_info(n).map(|i| (i.name, i.options))
                    })
                })
                .collect::<Result<Vec<_>, _>>()?;
            no_duplicates(src, "filter", list, &choices)?;
            choices
                .iter()
                .zip(list)
                .map(|(c, e)| Filter::new(&c.name, &c.options).map_err(|err| src.at(e.span(), err)))
                .collect::<Result<_, _>>()?
        }
    };
    let scene = match &r.scene {
        None => def.scene,
        Some(e) => choice(src, "scene", e, |n| {
            scene::scenes()
                .iter()
                .find(|s| s.name == n)
                .map(|s| (s.name, s.options))
                .ok_or_else(|| {
                    let names: Vec<&str> = scene::scenes().iter().map(|s| s.name).collect();
                    samplekit::Error::unknown("scene", n, &names)
                })
        })?,
    };
    let size = match &r.size {
        None => def.size,
        Some(v) => match v.get_ref()[..] {
            [w, h] if (1..=4096).contains(&w) && (1..=4096).contains(&h) => [w as u32, h as u32],
            _ => {
                return Err(src.at(
                    v.span(),
                    format!(
                        "size = {:?} is out of range: [width, height], each 1..=4096",
                        v.get_ref()
                    ),
                ))
            }
        },
    };
    Ok(RenderPlan {
        samplers,
        filters,
        scene,
        size,
        spp: int_in(src, "renders.spp", &r.spp, def.spp as i64, 1, 4096)? as u32,
    })
}

fn theory(src: &Source, t: &TheoryCfg) -> Result<TheoryPlan, CliError> {
    let cases = match &t.cases {
        None => TheoryPlan::default().cases,
        Some(list) => list
            .iter()
            .map(|c| {
                let cfg = c.get_ref();
                let signal = Signal::parse(cfg.signal.get_ref())
                    .map_err(|e| src.at(cfg.signal.span(), e))?;
                let max_rate = if signal == Signal::ZonePlate {
                    1024
                } else {
                    65536
                };
                let frequency = *cfg.frequency.get_ref();
                if !(frequency.is_finite() && frequency > 0.0 && frequency <= 4096.0) {
                    return Err(src.at(
                        cfg.frequency.span(),
                        format!("frequency = {frequency} is out of range: 0 < frequency <= 4096"),
                    ));
                }
                let filter = match &cfg.filter {
                    None => "sinc".to_string(),
                    Some(f) => {
                        Filter::new(f.get_ref(), &Options::new())
                            .map_err(|e| src.at(f.span(), e))?;
                        f.get_ref().clone()
                    }
                };
                Ok(TheoryCase {
                    signal,
                    frequency,
                    rate: int_in(src, "rate", &cfg.rate, 64, 2, max_rate)? as u32,
                    filter,
                    jitter: cfg.jitter.unwrap_or(false),
                })
            })
            .collect::<Result<_, CliError>>()?,
    };
    if cases.len() > 32 {
        return Err(format!(
            "{}: theory.cases has {} cases: at most 32",
            src.file,
            cases.len()
        )
        .into());
    }
    Ok(TheoryPlan {
        cases,
        one_spp: t.one_spp.unwrap_or(false),
    })
}

/// Reads and checks a report description. `file` names it in messages.
pub fn parse(file: &str, text: &str) -> Result<(Plan, Option<PathBuf>), CliError> {
    let src = Source {
        file: file.to_string(),
        text,
    };
    let cfg: Config = crate::config::parse(&src, text)?;
    let seed = match &cfg.seed {
        Some(s) if *s.get_ref() < 0 => {
            return Err(src.at(
                s.span(),
                format!("seed = {} is out of range: 0..=2^63-1", s.get_ref()),
            ))
        }
        Some(s) => *s.get_ref() as u64,
        None => 0,
    };
    let gallery = cfg
        .gallery
        .as_ref()
        .map(|g| gallery(&src, g.get_ref()))
        .transpose()?;
    let convergence = cfg
        .convergence
        .as_ref()
        .map(|c| convergence(&src, c, gallery.as_ref()))
        .transpose()?;
    let renders = cfg
        .renders
        .as_ref()
        .map(|r| renders(&src, r.get_ref()))
        .transpose()?;
    let theory = cfg
        .theory
        .as_ref()
        .map(|t| theory(&src, t.get_ref()))
        .transpose()?;
    if gallery.is_none() && convergence.is_none() && renders.is_none() && theory.is_none() {
        return Err(format!("{file}: nothing to report: add a [gallery], [convergence], [renders] or [theory] section").into());
    }
    let title = cfg.title.unwrap_or_else(|| "report".into());
    let settings = format!(
        "Settings from <code>{}</code> (seed {seed}):</p><pre>{}</pre><p>",
        demo::esc(file),
        demo::esc(text.trim_end())
    );
    let plan = Plan {
        title,
        settings,
        seed,
        gallery,
        convergence,
        renders,
        theory,
    };
    Ok((plan, cfg.output.map(PathBuf::from)))
}

pub fn report(a: ReportArgs) -> Result<(), CliError> {
    let text = std::fs::read_to_string(&a.config)
        .map_err(|e| format!("cannot read {}: {e}", a.config.display()))?;
    let (plan, output) = parse(&a.config.display().to_string(), &text)?;
    crate::check_max_seconds(a.max_seconds)?;
    let what = format!("{}: the report", a.config.display());
    crate::within_max_seconds(&what, plan.estimated_seconds(), a.max_seconds)?;
    let dir = a
        .output
        .or(output)
        .unwrap_or_else(|| PathBuf::from("samplekit-report"));
    demo::build(&dir, &plan)
}
