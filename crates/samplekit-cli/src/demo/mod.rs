//! `samplekit demo`: the HTML report of the whole subsystem on built-in defaults: a gallery of
//! every pattern (scatter, periodogram, radial spectrum, metrics), convergence plots, the zone
//! plate through every sampler and three filters (error maps, PSNR against the exact
//! reference), and the sampling-theory lab. Plots are inline SVG ([`crate::figure`]); images
//! are PNGs with one pixel per value, shown at whole multiples of their size; `summary.json`
//! holds the numbers. Every file is written atomically.

use crate::error::CliError;
use crate::json::{self, Json};
use crate::plot::Series;
use clap::Args;
use samplekit::film::Mode;
use samplekit::filter::Filter;
use samplekit::image::{self, Depth, Space};
use samplekit::metrics::convergence as conv;
use samplekit::metrics::integrands::Integrand;
use samplekit::metrics::registry::{self, Field};
use samplekit::metrics::{spectrum, Points, NEVER};
use samplekit::points::{self, GenerateRequest};
use samplekit::render::{self, Settings};
use samplekit::scene::Scene;
use samplekit::theory::{self, Lab, Signal};
use samplekit::{sampler, Choice, Options};
use std::path::{Path, PathBuf};
use std::time::Instant;

mod gallery;
mod renders;
mod theory_lab;

use gallery::{convergence, gallery};
use renders::renders;

use theory_lab::theory_lab;

#[derive(Args)]
pub struct DemoArgs {
    /// Output directory (created; index.html, summary.json and figures inside)
    #[arg(short = 'o', long, default_value = "samplekit-report")]
    pub output: PathBuf,
}

/// The label of a choice as a file-name stem.
fn slug(c: &Choice) -> String {
    c.label
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || c == '-' {
                c
            } else {
                '_'
            }
        })
        .collect()
}

/// The metrics the gallery can tabulate.
pub const GALLERY_METRICS: &[&str] = &["star", "l2star", "cd", "wd", "md", "mindist"];

pub struct GalleryPlan {
    pub patterns: Vec<Choice>,
    /// Points per pattern (2D).
    pub n: u64,
    pub metrics: Vec<String>,
    /// Realisations averaged in the periodogram.
    pub spectrum_seeds: usize,
}

pub struct ConvergencePlan {
    pub patterns: Vec<Choice>,
    pub integrands: Vec<String>,
    pub dim: usize,
    pub log2_n: (u32, u32),
    pub randomizations: usize,
}

pub struct RenderPlan {
    pub samplers: Vec<Choice>,
    pub filters: Vec<Filter>,
    pub scene: Choice,
    pub size: [u32; 2],
    pub spp: u32,
}

#[derive(Clone, Debug)]
pub struct TheoryCase {
    pub signal: Signal,
    pub frequency: f64,
    pub rate: u32,
    pub filter: String,
    pub jitter: bool,
}

pub struct TheoryPlan {
    pub cases: Vec<TheoryCase>,
    /// Also render the zone plate at 1 spp on the pixel grid, regular and jittered.
    pub one_spp: bool,
}

/// What a report shows: `samplekit demo` runs [`Plan::default`]; `samplekit report` a plan
/// read from the user's TOML.
pub struct Plan {
    pub title: String,
    /// Shown under the title: what was asked for (escaped HTML is built by the caller).
    pub settings: String,
    pub seed: u64,
    pub gallery: Option<GalleryPlan>,
    pub convergence: Option<ConvergencePlan>,
    pub renders: Option<RenderPlan>,
    pub theory: Option<TheoryPlan>,
}

impl Plan {
    /// The estimated seconds of the whole report on one core, at the registry's
    /// [`registry::OPERATIONS_PER_SECOND`]: the gallery's metrics by their registry estimates
    /// and its periodograms (n × 256² terms per realisation); the convergence study's
    /// integrand evaluations (n × d per pattern, integrand and randomisation); each render as
    /// its samples × the filter's splat footprint (2⌈r⌉)² × 10 operations, and per filter a
    /// sampled reference at 1024 spp. For refusing a report before it starts.
    pub fn estimated_seconds(&self) -> f64 {
        let rate = registry::OPERATIONS_PER_SECOND;
        let mut total = 0.0;
        if let Some(g) = &self.gallery {
            let per_pattern: f64 = g
                .metrics
                .iter()
                .map(|m| {
                    registry::estimate_seconds(m, g.n as usize, 2, &Options::new()).unwrap_or(0.0)
                })
                .sum::<f64>()
                + g.spectrum_seeds as f64 * g.n as f64 * 65536.0 / rate;
            total += per_pattern * g.patterns.len() as f64;
        }
        if let Some(c) = &self.convergence {
            let points: f64 = (c.log2_n.0..=c.log2_n.1).map(|k| 2f64.powi(k as i32)).sum();
            total += (c.patterns.len() * c.integrands.len() * c.randomizations) as f64
                * points
                * c.dim as f64
                / rate;
        }
        if let Some(r) = &self.renders {
            let pixels = r.size[0] as f64 * r.size[1] as f64;
            for f in &r.filters {
                let taps = (2.0 * f.radius().ceil()).powi(2);
                let samples = pixels * (r.samplers.len() as f64 * r.spp as f64 + 1024.0);
                total += samples * taps * 10.0 / rate;
            }
        }
        total
    }
}

fn every_pattern() -> Vec<Choice> {
    points::patterns()
        .iter()
        .map(|p| Choice::plain(p.name))
        .collect()
}

impl Default for GalleryPlan {
    fn default() -> Self {
        GalleryPlan {
            patterns: every_pattern(),
            n: 1024,
            metrics: ["star", "l2star", "cd", "mindist"]
                .map(String::from)
                .to_vec(),
            spectrum_seeds: 4,
        }
    }
}

impl Default for ConvergencePlan {
    fn default() -> Self {
        ConvergencePlan {
            // a maximal Poisson-disk set has its own n: not a sequence of sizes
            patterns: every_pattern()
                .into_iter()
                .filter(|p| p.name != "poisson")
                .collect(),
            integrands: vec!["gauss".into(), "disk".into()],
            dim: 2,
            log2_n: (4, 12),
            randomizations: 16,
        }
    }
}

impl Default for RenderPlan {
    fn default() -> Self {
        RenderPlan {
            samplers: sampler::samplers()
                .iter()
                .map(|s| Choice::plain(s.name))
                .collect(),
            filters: ["box", "mitchell", "lanczos"]
                .iter()
                .map(|f| Filter::new(f, &Options::new()).expect("built-in filter"))
                .collect(),
            scene: Choice::plain("zoneplate"),
            size: [256, 256],
            spp: 16,
        }
    }
}

impl Default for TheoryPlan {
    fn default() -> Self {
        let case = |signal, frequency, filter: &str, jitter| TheoryCase {
            signal,
            frequency,
            rate: 64,
            filter: filter.into(),
            jitter,
        };
        let mut cases = vec![
            case(Signal::Sine, 10.0, "sinc", false),
            case(Signal::Sine, 40.0, "sinc", false),
            case(Signal::Sine, 40.0, "lanczos", true),
            case(Signal::Sine, 10.0, "box", false),
            case(Signal::Sine, 10.0, "triangle", false),
            case(Signal::Sine, 10.0, "mitchell", false),
            case(Signal::Sine, 10.0, "lanczos", false),
            case(Signal::Square, 5.0, "sinc", false),
            case(Signal::Chirp, 64.0, "sinc", false),
        ];
        for (filter, jitter) in [
            ("sinc", false),
            ("mitchell", false),
            ("lanczos", true),
            ("box", true),
        ] {
            cases.push(case(Signal::ZonePlate, 64.0, filter, jitter));
        }
        TheoryPlan {
            cases,
            one_spp: true,
        }
    }
}

impl Default for Plan {
    fn default() -> Self {
        Plan {
            title: "sampling and reconstruction report".into(),
            settings: "Built-in defaults (seed 0).".into(),
            seed: 0,
            gallery: Some(GalleryPlan::default()),
            convergence: Some(ConvergencePlan::default()),
            renders: Some(RenderPlan::default()),
            theory: Some(TheoryPlan::default()),
        }
    }
}

pub(crate) fn esc(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
}

struct Page {
    html: String,
    json: Vec<(String, Json)>,
    times: Vec<(String, f64)>,
}

/// A section's start: its time and a progress bar of `total` steps (on a terminal, or with
/// SAMPLEKIT_PROGRESS=always), else one line on stderr.
fn step(name: &str, total: u64) -> (Instant, Option<indicatif::ProgressBar>) {
    let pb = crate::render::progress_bar(total);
    match &pb {
        Some(pb) => pb.set_message(name.to_string()),
        None => eprintln!("samplekit: {name} ..."),
    }
    (Instant::now(), pb)
}

fn tick(pb: &Option<indicatif::ProgressBar>) {
    if let Some(pb) = pb {
        pb.inc(1);
    }
}

fn done(pb: Option<indicatif::ProgressBar>) {
    if let Some(pb) = pb {
        pb.finish_and_clear();
    }
}

pub fn demo(a: DemoArgs) -> Result<(), CliError> {
    build(&a.output, &Plan::default())
}

/// Writes DIR/index.html, DIR/summary.json and DIR/fig/*.png for `plan`.
pub fn build(dir: &Path, plan: &Plan) -> Result<(), CliError> {
    build_with(dir, plan, |_, _| Ok(()))
}

/// [`build`], with `extra` adding sections after the plan's. The files are written into a
/// staging directory and moved into `out` when all are written, `index.html` last: an
/// interrupted or failed build leaves `out` as it was.
fn build_with(
    out: &Path,
    plan: &Plan,
    extra: impl FnOnce(&Path, &mut Page) -> Result<(), CliError>,
) -> Result<(), CliError> {
    let staging = samplekit::files::Staging::new(out)?;
    let dir = staging.path();
    std::fs::create_dir_all(dir.join("fig"))
        .map_err(|e| format!("cannot create {}: {e}", dir.display()))?;
    let total = Instant::now();
    let mut page = Page {
        html: String::new(),
        json: Vec::new(),
        times: Vec::new(),
    };
    let mut links = Vec::new();
    if let Some(g) = &plan.gallery {
        gallery(dir, g, plan.seed, &mut page)?;
        links.push(("gallery", "patterns"));
    }
    if let Some(c) = &plan.convergence {
        convergence(c, plan.seed, &mut page)?;
        links.push(("convergence", "convergence"));
    }
    if let Some(r) = &plan.renders {
        renders(dir, r, plan.seed, &mut page)?;
        links.push(("renders", "renders"));
        renders::cornell(dir, r, plan.seed, &mut page)?;
        links.push(("cornell", "Cornell box"));
    }
    if let Some(t) = &plan.theory {
        theory_lab(dir, t, plan.seed, &mut page)?;
        links.push(("theory", "sampling theory"));
    }
    let before = page.html.len();
    extra(dir, &mut page)?;
    if page.html.len() > before {
        links.push(("study", "results"));
    }
    let seconds = total.elapsed().as_secs_f64();
    let html = crate::templates::render(
        "page.html",
        minijinja::context! {
            title => &plan.title,
            version => env!("CARGO_PKG_VERSION"),
            settings => &plan.settings,
            seconds => format!("{seconds:.1}"),
            sections => links
                .iter()
                .map(|(id, name)| minijinja::context! { id => id, name => name })
                .collect::<Vec<_>>(),
            body => &page.html,
            defs => crate::figure::page_defs(),
            zoom => page.html.contains("data-zoom"),
            script => include_str!("../../templates/report.js"),
            times => page
                .times
                .iter()
                .map(|(s, t)| minijinja::context! { name => s, seconds => format!("{t:.2}") })
                .collect::<Vec<_>>(),
        },
    )?;
    crate::output::atomic_write(&dir.join("index.html"), |w| {
        std::io::Write::write_all(w, html.as_bytes())
    })?;
    page.json.push((
        "version".into(),
        json::text(env!("CARGO_PKG_VERSION").into()),
    ));
    page.json
        .push(("title".into(), json::text(plan.title.clone())));
    page.json.push(("seed".into(), json::int(plan.seed)));
    page.json.push(("seconds".into(), json::num(seconds)));
    page.json.push((
        "section_seconds".into(),
        json::object(
            page.times
                .iter()
                .map(|(s, t)| (s.clone(), json::num(*t)))
                .collect(),
        ),
    ));
    let summary = json::render(&json::object(page.json)) + "\n";
    crate::output::atomic_write(&dir.join("summary.json"), |w| {
        std::io::Write::write_all(w, summary.as_bytes())
    })?;
    staging.commit("index.html")?;
    crate::say(&format!(
        "wrote {} in {seconds:.1} s\n",
        out.join("index.html").display()
    ));
    Ok(())
}

/// The page of a study: one log-log plot per measure × d (a curve per pattern, its fitted
/// slope and 95% interval in the legend) and the summary table.
pub fn study_page(
    dir: &Path,
    config: &str,
    config_text: &str,
    summary: &[samplekit::study::SummaryRow],
) -> Result<(), CliError> {
    let settings = crate::templates::render(
        "study-settings.html",
        minijinja::context! { config => config, text => config_text.trim_end() },
    )?;
    let plan = Plan {
        title: "study".into(),
        settings: settings.trim_end().to_string(),
        seed: 0,
        gallery: None,
        convergence: None,
        renders: None,
        theory: None,
    };
    build_with(dir, &plan, |_, page| {
        let t = Instant::now();
        page.html += &study_section(summary)?;
        page.times
            .push(("study plots".into(), t.elapsed().as_secs_f64()));
        Ok(())
    })
}

/// The study page's results: a log-log chart per d × measure (a curve per pattern, its slope
/// and 95% interval in the legend), the slopes, and every summary row.
fn study_section(summary: &[samplekit::study::SummaryRow]) -> Result<String, CliError> {
    let mut groups: Vec<(usize, &str)> = Vec::new();
    for r in summary {
        if !groups.contains(&(r.d, r.measure.as_str())) {
            groups.push((r.d, r.measure.as_str()));
        }
    }
    let mut figures = Vec::new();
    for &(d, measure) in &groups {
        let rows: Vec<_> = summary
            .iter()
            .filter(|r| r.d == d && r.measure == measure)
            .collect();
        let mut series: Vec<Series> = Vec::new();
        for r in &rows {
            let name = format!(
                "{} ({} [{}, {}])",
                r.pattern,
                gallery::signed(r.slope),
                gallery::signed(r.slope_low),
                gallery::signed(r.slope_high)
            );
            match series.iter_mut().find(|s| s.name == name) {
                Some(s) => s.points.push((r.n as f64, r.value)),
                None => series.push(Series {
                    name,
                    points: vec![(r.n as f64, r.value)],
                }),
            }
        }
        let statistic = rows.first().map_or("value", |r| r.statistic);
        let chart = gallery::convergence_chart(
            &format!("{statistic} of {measure} against n, {d}D"),
            statistic,
            series,
        );
        figures.push(chart.svg(false));
    }
    let slope = |r: &samplekit::study::SummaryRow| {
        minijinja::context! {
            pattern => &r.pattern, d => r.d, measure => &r.measure,
            slope => format!("{:.3}", r.slope),
            low => format!("{:.3}", r.slope_low),
            high => format!("{:.3}", r.slope_high),
        }
    };
    let mut seen = Vec::new();
    let mut slopes = Vec::new();
    for r in summary {
        let key = (r.pattern.as_str(), r.d, r.measure.as_str());
        if !seen.contains(&key) {
            seen.push(key);
            slopes.push(slope(r));
        }
    }
    let rows: Vec<_> = summary
        .iter()
        .map(|r| {
            minijinja::context! {
                n => r.n, statistic => r.statistic, value => format!("{:.4e}", r.value),
                count => r.count, ..slope(r)
            }
        })
        .collect();
    crate::templates::render(
        "study.html",
        minijinja::context! { figures => figures, slopes => slopes, rows => rows },
    )
    .map(|s| s.trim_end().to_string())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The demo's own plan is far inside the report's default time limit, and a report of
    /// big renders is not.
    #[test]
    fn the_demo_plan_is_estimated_well_inside_the_limit() {
        let plan = Plan::default();
        let s = plan.estimated_seconds();
        assert!(s > 0.1 && s < 600.0, "{s}");
        let mut big = Plan::default();
        if let Some(r) = &mut big.renders {
            r.size = [4096, 4096];
            r.spp = 4096;
        }
        assert!(
            big.estimated_seconds() > 3600.0,
            "{}",
            big.estimated_seconds()
        );
    }
}
