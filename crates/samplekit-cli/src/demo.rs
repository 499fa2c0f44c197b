//! `samplekit demo`: the HTML report of the whole subsystem on built-in defaults: a gallery of
//! every pattern (scatter, periodogram, radial spectrum, metrics), convergence plots, the zone
//! plate through every sampler and three filters (error maps, PSNR against the exact
//! reference), and the sampling-theory lab. Figures are PNGs drawn in Rust; `summary.json`
//! holds the numbers. Every file is written atomically.

use crate::json::Json;
use crate::plot::{self, Series};
use clap::Args;
use samplekit::film::Mode;
use samplekit::filter::Filter;
use samplekit::image::{self, Depth, Space};
use samplekit::metrics::convergence as conv;
use samplekit::metrics::integrands::Integrand;
use samplekit::metrics::l2::{l2_discrepancy, Algorithm, L2Kind};
use samplekit::metrics::star::{star_discrepancy, StarOptions};
use samplekit::metrics::{distance, spectrum, Points, NEVER};
use samplekit::points::{self, GenerateRequest};
use samplekit::render::{self, Settings};
use samplekit::scene::Scene;
use samplekit::theory::{self, Lab, Signal};
use samplekit::{sampler, Choice, Options};
use std::path::{Path, PathBuf};
use std::time::Instant;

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
    /// Draw its figures (the table has every case).
    pub plot: bool,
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
        let case = |signal, frequency, filter: &str, jitter, plot| TheoryCase {
            signal,
            frequency,
            rate: 64,
            filter: filter.into(),
            jitter,
            plot,
        };
        let mut cases = vec![
            case(Signal::Sine, 10.0, "sinc", false, true),
            case(Signal::Sine, 40.0, "sinc", false, true),
            case(Signal::Sine, 40.0, "lanczos", true, true),
            case(Signal::Sine, 10.0, "box", false, false),
            case(Signal::Sine, 10.0, "triangle", false, false),
            case(Signal::Sine, 10.0, "mitchell", false, false),
            case(Signal::Sine, 10.0, "lanczos", false, false),
            case(Signal::Square, 5.0, "sinc", false, true),
            case(Signal::Chirp, 64.0, "sinc", false, true),
        ];
        for (filter, jitter, plot) in [
            ("sinc", false, true),
            ("mitchell", false, true),
            ("lanczos", true, true),
            ("box", true, false),
        ] {
            cases.push(case(Signal::ZonePlate, 64.0, filter, jitter, plot));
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

pub fn demo(a: DemoArgs) -> Result<(), String> {
    build(&a.output, &Plan::default())
}

/// Writes DIR/index.html, DIR/summary.json and DIR/fig/*.png for `plan`.
pub fn build(dir: &Path, plan: &Plan) -> Result<(), String> {
    build_with(dir, plan, |_, _| Ok(()))
}

/// [`build`], with `extra` adding sections after the plan's.
fn build_with(
    dir: &Path,
    plan: &Plan,
    extra: impl FnOnce(&Path, &mut Page) -> Result<(), String>,
) -> Result<(), String> {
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
        links.push("<a href=\"#gallery\">patterns</a>");
    }
    if let Some(c) = &plan.convergence {
        convergence(dir, c, plan.seed, &mut page)?;
        links.push("<a href=\"#convergence\">convergence</a>");
    }
    if let Some(r) = &plan.renders {
        renders(dir, r, plan.seed, &mut page)?;
        links.push("<a href=\"#renders\">renders</a>");
    }
    if let Some(t) = &plan.theory {
        theory_lab(dir, t, plan.seed, &mut page)?;
        links.push("<a href=\"#theory\">sampling theory</a>");
    }
    let before = page.html.len();
    extra(dir, &mut page)?;
    if page.html.len() > before {
        links.push("<a href=\"#study\">results</a>");
    }
    let seconds = total.elapsed().as_secs_f64();
    let mut times = String::from("<table><tr><th>section</th><th>seconds</th></tr>");
    for (s, t) in &page.times {
        times += &format!("<tr><td>{}</td><td>{t:.2}</td></tr>", esc(s));
    }
    times += "</table>";
    let html = format!(
        "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><link rel=\"icon\" href=\"data:,\"><title>samplekit: {title}</title>\n<style>body{{font-family:sans-serif;max-width:1300px;margin:2em auto;padding:0 1em}}img{{max-width:100%}}table{{border-collapse:collapse;margin:1em 0}}td,th{{border:1px solid #ccc;padding:3px 8px;text-align:right}}th{{background:#eee}}.row{{display:flex;gap:8px;flex-wrap:wrap}}.row figure{{margin:0;width:300px}}figcaption{{font-size:90%}}pre{{background:#f6f6f6;padding:0.5em}}</style></head><body>\n<h1>samplekit {} — {title}</h1>\n<p>{}</p><p>Generated in {seconds:.1} s. Sections: {}.</p>\n{}\n<h2>Timing</h2>{times}</body></html>\n",
        env!("CARGO_PKG_VERSION"),
        plan.settings,
        links.join(", "),
        page.html,
        title = esc(&plan.title),
    );
    crate::output::atomic_write(&dir.join("index.html"), |w| {
        std::io::Write::write_all(w, html.as_bytes())
    })?;
    page.json.push((
        "version".into(),
        Json::Str(env!("CARGO_PKG_VERSION").into()),
    ));
    page.json
        .push(("title".into(), Json::Str(plan.title.clone())));
    page.json
        .push(("seed".into(), Json::Int(plan.seed as i128)));
    page.json.push(("seconds".into(), Json::Num(seconds)));
    page.json.push((
        "section_seconds".into(),
        Json::Obj(
            page.times
                .iter()
                .map(|(s, t)| (s.clone(), Json::Num(*t)))
                .collect(),
        ),
    ));
    let summary = Json::Obj(page.json).render() + "\n";
    crate::output::atomic_write(&dir.join("summary.json"), |w| {
        std::io::Write::write_all(w, summary.as_bytes())
    })?;
    crate::say(&format!(
        "wrote {} in {seconds:.1} s\n",
        dir.join("index.html").display()
    ));
    Ok(())
}

fn request(c: &Choice, n: u64, d: usize, seed: u64) -> GenerateRequest {
    let mut req = GenerateRequest::new(&c.name, n, d);
    req.options = c.options.clone();
    req.seed = seed;
    req
}

/// One gallery metric of a 2D point set, as the table shows it and as summary.json holds it.
fn gallery_metric(name: &str, p: &Points) -> Result<(String, Vec<(String, Json)>), String> {
    let e = |e: samplekit::Error| e.to_string();
    let l2 = |kind| l2_discrepancy(p, kind, Algorithm::Auto, &NEVER).map_err(e);
    Ok(match name {
        "star" => {
            let star = star_discrepancy(p, &StarOptions::default(), &NEVER).map_err(e)?;
            let text = if star.exact {
                format!("{:.5}", star.lower)
            } else {
                format!("[{:.5}, {:.5}]", star.lower, star.upper)
            };
            let mut json = vec![
                ("star".to_string(), Json::Num(star.lower)),
                ("star_exact".to_string(), Json::Bool(star.exact)),
            ];
            if !star.exact {
                json.push(("star_upper".to_string(), Json::Num(star.upper)));
            }
            (text, json)
        }
        "mindist" => {
            let md = distance::normalized_min_distance(p, true, &NEVER).map_err(e)?;
            (
                format!("{md:.3}"),
                vec![("normalized_min_distance".into(), Json::Num(md))],
            )
        }
        _ => {
            let kind = L2Kind::ALL
                .iter()
                .find(|(_, n)| *n == name)
                .map(|(k, _)| *k)
                .ok_or_else(|| {
                    samplekit::Error::unknown("metric", name, GALLERY_METRICS).to_string()
                })?;
            let v = l2(kind)?;
            (format!("{v:.3e}"), vec![(name.to_string(), Json::Num(v))])
        }
    })
}

fn metric_heading(name: &str) -> &str {
    match name {
        "star" => "D*",
        "l2star" => "L2-star",
        "cd" => "CD",
        "wd" => "WD",
        "md" => "MD",
        "mindist" => "δ/δ<sub>max</sub>",
        other => other,
    }
}

fn gallery(dir: &Path, plan: &GalleryPlan, seed: u64, page: &mut Page) -> Result<(), String> {
    let (t, pb) = step("pattern gallery", plan.patterns.len() as u64);
    let n = plan.n;
    let mut rows = String::new();
    let mut figs = String::new();
    let mut entries = Vec::new();
    let columns = plan.metrics.len() + 1;
    for choice in &plan.patterns {
        let req = request(choice, n, 2, seed);
        let set = match points::generate(&req) {
            Ok(s) => s,
            Err(e) => {
                rows += &format!(
                    "<tr><td>{}</td><td colspan={columns}>{}</td></tr>",
                    esc(&choice.label),
                    esc(&e.to_string())
                );
                tick(&pb);
                continue;
            }
        };
        let p = Points::new(&set.data, set.n, 2).map_err(|e| e.to_string())?;
        let mut cells = String::new();
        let mut entry = vec![
            ("pattern".to_string(), Json::Str(choice.label.clone())),
            ("n".to_string(), Json::Int(set.n as i128)),
        ];
        for m in &plan.metrics {
            let (text, json) = gallery_metric(m, &p)?;
            cells += &format!("<td>{text}</td>");
            entry.extend(json);
        }
        let seeds: Vec<u64> = (0..plan.spectrum_seeds as u64).map(|k| seed + k).collect();
        let per =
            spectrum::pattern_periodogram(&req, &seeds, 64, &NEVER).map_err(|e| e.to_string())?;
        let rad = spectrum::radial(&per);
        let slug = slug(choice);
        let f = |s: &str| format!("fig/{slug}-{s}.png");
        plot::scatter(
            &dir.join(f("scatter")),
            &set,
            0,
            1,
            &format!("{} (n = {})", choice.label, set.n),
        )?;
        plot::periodogram_image(&dir.join(f("periodogram")), per.size, &per.values)?;
        let pts = |v: &[f64]| -> Vec<(f64, f64)> {
            rad.frequency
                .iter()
                .copied()
                .zip(v.iter().copied())
                .skip(1)
                .filter(|(_, y)| y.is_finite())
                .collect()
        };
        plot::lines(
            &dir.join(f("radial")),
            &format!("{}: radial power and anisotropy (dB)", choice.label),
            "|f|",
            "",
            &[
                Series {
                    name: "radial mean power".into(),
                    points: pts(&rad.mean),
                },
                Series {
                    name: "anisotropy (dB)".into(),
                    points: pts(&rad.anisotropy),
                },
            ],
            false,
        )?;
        rows += &format!(
            "<tr><td style=\"text-align:left\">{}</td><td>{}</td>{cells}</tr>",
            esc(&choice.label),
            set.n
        );
        let summary = points::pattern(&choice.name)
            .map(|i| i.summary)
            .unwrap_or("");
        figs += &format!(
            "<h3 id=\"p-{slug}\">{0}</h3><p>{1}</p><div class=\"row\"><figure><img src=\"{2}\" alt=\"{0} scatter\"></figure><figure><img src=\"{3}\" alt=\"{0} periodogram\"><figcaption>log periodogram, mean of {5} seeds</figcaption></figure><figure><img src=\"{4}\" alt=\"{0} radial spectrum\"></figure></div>",
            esc(&choice.label),
            esc(summary),
            f("scatter"),
            f("periodogram"),
            f("radial"),
            seeds.len()
        );
        tick(&pb);
        entries.push(Json::Obj(entry));
    }
    let heads: String = plan
        .metrics
        .iter()
        .map(|m| format!("<th>{}</th>", metric_heading(m)))
        .collect();
    page.html += &format!(
        "<h2 id=\"gallery\">Patterns</h2><p>Each pattern with n = {n} points in 2D (seed {seed}): D* is the star discrepancy (exact, or bracketed), L2-star, CD, WD and MD the L2 discrepancies, δ/δ<sub>max</sub> the toroidal minimum distance normalised by the densest packing.</p><table><tr><th>pattern</th><th>n</th>{heads}</tr>{rows}</table>{figs}"
    );
    done(pb);
    page.json.push(("gallery".into(), Json::Arr(entries)));
    page.times
        .push(("patterns".into(), t.elapsed().as_secs_f64()));
    Ok(())
}

fn convergence(
    dir: &Path,
    plan: &ConvergencePlan,
    seed: u64,
    page: &mut Page,
) -> Result<(), String> {
    let (t, pb) = step(
        "convergence",
        (plan.integrands.len() * plan.patterns.len()) as u64,
    );
    let (a, b) = plan.log2_n;
    let mut html = format!("<h2 id=\"convergence\">Integration error</h2><p>RMSE of the integral of each integrand in {}D over {} randomisations, n = 2^{a} … 2^{b}; fitted log-log slopes in the legends (independent random: −½).</p><div class=\"row\">", plan.dim, plan.randomizations);
    let mut out = Vec::new();
    for integrand in &plan.integrands {
        let f = Integrand::new(integrand, plan.dim).map_err(|e| e.to_string())?;
        let mut series = Vec::new();
        let mut slopes = Vec::new();
        let mut failed = String::new();
        for choice in &plan.patterns {
            let req = request(choice, 1, plan.dim, 0);
            tick(&pb);
            let r =
                match conv::convergence(&req, &f, plan.log2_n, plan.randomizations, seed, &NEVER) {
                    Ok(r) => r,
                    Err(e) => {
                        failed +=
                            &format!("<li>{}: {}</li>", esc(&choice.label), esc(&e.to_string()));
                        continue;
                    }
                };
            series.push(Series {
                name: format!("{} ({:.2})", choice.label, r.slope),
                points: r
                    .n
                    .iter()
                    .map(|&n| n as f64)
                    .zip(r.rmse.iter().copied())
                    .collect(),
            });
            slopes.push((choice.label.clone(), Json::Num(r.slope)));
        }
        let path = format!("fig/convergence-{integrand}.png");
        plot::lines(
            &dir.join(&path),
            &format!("RMSE, {integrand} integrand, {}D", plan.dim),
            "n",
            "RMSE",
            &series,
            true,
        )?;
        html += &format!(
            "<figure style=\"width:640px\"><img src=\"{path}\" alt=\"convergence {integrand}\">"
        );
        if !failed.is_empty() {
            html += &format!("<figcaption>not run: <ul>{failed}</ul></figcaption>");
        }
        html += "</figure>";
        out.push((integrand.to_string(), Json::Obj(slopes)));
    }
    html += "</div>";
    page.html += &html;
    done(pb);
    page.json
        .push(("convergence_slopes".into(), Json::Obj(out)));
    page.times
        .push(("convergence".into(), t.elapsed().as_secs_f64()));
    Ok(())
}

fn write_gray(path: &Path, img: &image::Image, space: Space) -> Result<(), String> {
    let codes = image::encode(&img.data, Depth::Eight, 1, None, space, None);
    crate::imageio::write_png(path, img.width, img.height, 1, &codes, Depth::Eight)
}

fn renders(dir: &Path, plan: &RenderPlan, seed: u64, page: &mut Page) -> Result<(), String> {
    let (t, pb) = step("renders", (plan.filters.len() * plan.samplers.len()) as u64);
    let (size, spp) = (plan.size, plan.spp);
    let scene =
        Scene::new(&plan.scene.name, &plan.scene.options, size).map_err(|e| e.to_string())?;
    let mut table = String::from("<tr><th>sampler</th>");
    for f in &plan.filters {
        table += &format!("<th>PSNR {} (dB)</th>", f.name());
    }
    table += "</tr>";
    let mut figs = String::new();
    let mut out = Vec::new();
    let refs: Vec<(&Filter, image::Image)> = plan
        .filters
        .iter()
        .map(|f| {
            let (r, _) = render::reference(&scene, f, 1024, 1 << 32, &NEVER, &|_| {})
                .map_err(|e| e.to_string())?;
            Ok((f, r))
        })
        .collect::<Result<_, String>>()?;
    for choice in &plan.samplers {
        let info = sampler::sampler_info(&choice.name).map_err(|e| e.to_string())?;
        table += &format!(
            "<tr><td style=\"text-align:left\">{}</td>",
            esc(&choice.label)
        );
        figs += &format!(
            "<h3>{}</h3><p>{}</p><div class=\"row\">",
            esc(&choice.label),
            esc(info.summary)
        );
        let mut psnrs = Vec::new();
        for (f, reference) in &refs {
            let s = Settings {
                size,
                spp,
                sampler: info.name.into(),
                sampler_options: choice.options.clone(),
                seed,
                filter: (*f).clone(),
                mode: Mode::Splat,
                memory_limit: 1 << 32,
            };
            let film = render::film(&s).map_err(|e| e.to_string())?;
            let img = render::render(&film, &scene, &NEVER, &|_| {}).map_err(|e| e.to_string())?;
            let mse = image::mse(&img, reference).map_err(|e| e.to_string())?;
            let psnr = image::psnr(mse);
            let mut err = image::error_map(&img, reference).map_err(|e| e.to_string())?;
            for v in &mut err.data {
                *v *= 4.0;
            }
            let base = format!("fig/render-{}-{}", slug(choice), f.name());
            write_gray(&dir.join(format!("{base}.png")), &img, Space::Linear)?;
            write_gray(&dir.join(format!("{base}-error.png")), &err, Space::Stored)?;
            table += &format!("<td>{psnr:.2}</td>");
            figs += &format!(
                "<figure style=\"width:200px\"><img src=\"{base}.png\" alt=\"{0} {1}\"><figcaption>{1}: {psnr:.2} dB</figcaption></figure><figure style=\"width:200px\"><img src=\"{base}-error.png\" alt=\"{0} {1} error\"><figcaption>|error| × 4</figcaption></figure>",
                esc(&choice.label),
                f.name()
            );
            psnrs.push((f.name().to_string(), Json::Num(psnr)));
            tick(&pb);
        }
        table += "</tr>";
        figs += "</div>";
        out.push((choice.label.clone(), Json::Obj(psnrs)));
    }
    page.html += &format!(
        "<h2 id=\"renders\">The {scene} scene through each sampler</h2><p>{}×{} pixels, {spp} spp, seed {seed}, splat mode; PSNR against the exact filtered image (the same numbers as <code>samplekit render --scene {scene} --sampler S --filter F --spp {spp} --size {}x{} --seed {seed} --reference --json</code>).</p><table>{table}</table>{figs}",
        size[0], size[1], size[0], size[1], scene = esc(&plan.scene.label)
    );
    done(pb);
    page.json.push(("render_psnr".into(), Json::Obj(out)));
    page.times
        .push(("renders".into(), t.elapsed().as_secs_f64()));
    Ok(())
}

fn theory_lab(dir: &Path, plan: &TheoryPlan, seed: u64, page: &mut Page) -> Result<(), String> {
    let (t, pb) = step(
        "sampling theory",
        plan.cases.len() as u64 + if plan.one_spp { 2 } else { 0 },
    );
    let mut html = String::from("<h2 id=\"theory\">Sampling theory</h2><p>A periodic signal on one second, multiplied by a shah comb of rate R: the spectrum of the samples repeats the signal's at every multiple of R, so a sine above the Nyquist rate R/2 comes back at the alias |f − R·round(f/R)|. Jittered sampling keeps the signal's mean but turns the coherent alias into broadband noise.</p>");
    let mut rows = String::from("<tr><th>signal</th><th>f (Hz)</th><th>R (Hz)</th><th>filter</th><th>jitter</th><th>dominant (Hz)</th><th>theory (Hz)</th><th>RMS error</th><th>alias power</th></tr>");
    let mut out = Vec::new();
    let mut figs = String::from("<div class=\"row\">");
    let lab_of = |c: &TheoryCase| -> Result<Lab, String> {
        Ok(Lab {
            signal: c.signal,
            frequency: c.frequency,
            rate: c.rate,
            filter: Filter::new(&c.filter, &Options::new()).map_err(|e| e.to_string())?,
            jitter: c.jitter,
            seed,
        })
    };
    let one_d: Vec<&TheoryCase> = plan
        .cases
        .iter()
        .filter(|c| c.signal != Signal::ZonePlate)
        .collect();
    for (k, c) in one_d.iter().enumerate() {
        let lab = lab_of(c)?;
        let name = c.signal.name();
        let r = theory::run(&lab).map_err(|e| e.to_string())?;
        rows += &format!(
            "<tr><td>{name}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{:.4}</td><td>{:.3}</td></tr>",
            c.frequency, c.rate, c.filter, c.jitter, r.dominant_frequency, r.expected_alias, r.rmse, r.alias_power_fraction
        );
        if c.plot {
            let path = format!("fig/theory-{k}.png");
            crate::theory::plot_lab(&dir.join(&path), name, &lab, &r)?;
            let spec = format!("fig/theory-{k}-spectrum.png");
            figs += &format!("<figure style=\"width:420px\"><img src=\"{path}\" alt=\"lab {k}\"></figure><figure style=\"width:420px\"><img src=\"{spec}\" alt=\"lab {k} spectrum\"></figure>");
        }
        tick(&pb);
        out.push(Json::obj(vec![
            ("signal", Json::Str(name.to_string())),
            ("frequency", Json::Num(c.frequency)),
            ("rate", Json::Int(c.rate as i128)),
            ("filter", Json::Str(c.filter.clone())),
            ("jitter", Json::Bool(c.jitter)),
            ("dominant_frequency", Json::Num(r.dominant_frequency)),
            ("expected_alias", Json::Num(r.expected_alias)),
            ("rmse", Json::Num(r.rmse)),
        ]));
    }
    figs += "</div>";
    if !one_d.is_empty() {
        html += &format!("<table>{rows}</table>{figs}");
    }
    if plan.one_spp {
        html += &one_spp_zone_plates(dir, &pb)?;
    }
    let two_d: Vec<&TheoryCase> = plan
        .cases
        .iter()
        .filter(|c| c.signal == Signal::ZonePlate)
        .collect();
    let mut json_2d = Vec::new();
    if !two_d.is_empty() {
        let mut rows = String::from("<tr><th>F</th><th>R</th><th>filter</th><th>jitter</th><th>R/(4F)</th><th>RMS error</th><th>alias-free region</th><th>aliased region</th><th>correlation with the phantom</th></tr>");
        let mut figs = String::from("<div class=\"row\">");
        let fmt = |v: Option<f64>| v.map_or("–".to_string(), |v| format!("{v:.4}"));
        let num = |v: Option<f64>| v.map_or(Json::Null, Json::Num);
        let mut spectrum_shown = false;
        for (k, c) in two_d.iter().enumerate() {
            let lab = lab_of(c)?;
            let r = theory::run_2d(&lab).map_err(|e| e.to_string())?;
            rows += &format!(
                "<tr><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{:.4}</td><td>{:.4}</td><td>{}</td><td>{}</td><td>{}</td></tr>",
                c.frequency, c.rate, c.filter, c.jitter, r.nyquist_radius, r.rmse,
                fmt(r.rmse_alias_free), fmt(r.rmse_aliased), fmt(r.phantom_correlation)
            );
            if c.plot {
                let path = format!("fig/theory-2d-{k}.png");
                crate::theory::plot_lab_2d(&dir.join(&path), &r)?;
                let caption = format!(
                    "F = {}, R = {}, {}{}: original | reconstruction | error",
                    c.frequency,
                    c.rate,
                    c.filter,
                    if c.jitter { ", jittered" } else { "" }
                );
                figs += &format!("<figure style=\"width:860px\"><img src=\"{path}\" alt=\"{caption}\"><figcaption>{caption}</figcaption></figure>");
                if !spectrum_shown && !c.jitter {
                    spectrum_shown = true;
                    let spec = format!("fig/theory-2d-{k}-spectrum.png");
                    figs += &format!("<figure style=\"width:860px\"><img src=\"{spec}\" alt=\"zone plate spectra\"><figcaption>spectrum of the zone plate and of its samples: replicas at multiples of R</figcaption></figure>");
                }
            }
            tick(&pb);
            json_2d.push(Json::obj(vec![
                ("frequency", Json::Num(c.frequency)),
                ("rate", Json::Int(c.rate as i128)),
                ("filter", Json::Str(c.filter.clone())),
                ("jitter", Json::Bool(c.jitter)),
                ("nyquist_radius", Json::Num(r.nyquist_radius)),
                ("rmse", Json::Num(r.rmse)),
                ("rmse_alias_free", num(r.rmse_alias_free)),
                ("rmse_aliased", num(r.rmse_aliased)),
                ("phantom_correlation", num(r.phantom_correlation)),
            ]));
        }
        figs += "</div>";
        html += &format!("<h3>In 2D: the zone plate cos(2πF|x − c|²) on an R×R lattice</h3><p>Its local frequency 2F|x − c| passes the Nyquist limit R/2 at R/(4F) from the centre. Outside that square the samples are exactly those of phantom zone plates centred at c + R k/(2F): regular sampling reconstructs their rings; jitter leaves noise.</p><table>{rows}</table>{figs}");
    }
    page.html += &html;
    done(pb);
    page.json.push(("theory".into(), Json::Arr(out)));
    page.json.push(("theory_2d".into(), Json::Arr(json_2d)));
    page.times
        .push(("sampling theory".into(), t.elapsed().as_secs_f64()));
    Ok(())
}

/// The zone plate at 1 spp on the pixel grid, regular (pixel centres) and jittered.
fn one_spp_zone_plates(dir: &Path, pb: &Option<indicatif::ProgressBar>) -> Result<String, String> {
    let size = [256u32, 256];
    let scene = Scene::new("zoneplate", &Options::new(), size).map_err(|e| e.to_string())?;
    let mut two_d =
        String::from("<h3>The zone plate at one sample per pixel</h3><div class=\"row\">");
    for (label, jitter) in [
        ("regular (pixel centres): aliased rings", false),
        ("jittered: the alias becomes noise", true),
    ] {
        let mut opts = Options::new();
        opts.set("jitter", samplekit::Value::Bool(jitter));
        let s = Settings {
            size,
            spp: 1,
            sampler: "stratified".into(),
            sampler_options: opts,
            seed: 0,
            filter: Filter::new("box", &Options::new()).map_err(|e| e.to_string())?,
            mode: Mode::Splat,
            memory_limit: 1 << 32,
        };
        let img = render::film(&s)
            .and_then(|f| render::render(&f, &scene, &NEVER, &|_| {}))
            .map_err(|e| e.to_string())?;
        let path = format!(
            "fig/zoneplate-1spp-{}.png",
            if jitter { "jittered" } else { "regular" }
        );
        write_gray(&dir.join(&path), &img, Space::Linear)?;
        two_d += &format!("<figure style=\"width:300px\"><img src=\"{path}\" alt=\"{label}\"><figcaption>{label}</figcaption></figure>");
        tick(pb);
    }
    two_d += "</div>";
    Ok(two_d)
}

/// The page of a study: one log-log plot per measure × d (a curve per pattern, its fitted
/// slope and 95% interval in the legend) and the summary table.
pub fn study_page(
    dir: &Path,
    config: &str,
    config_text: &str,
    summary: &[samplekit::study::SummaryRow],
) -> Result<(), String> {
    let plan = Plan {
        title: "study".into(),
        settings: format!(
            "Study <code>{}</code>:</p><pre>{}</pre><p>",
            esc(config),
            esc(config_text.trim_end())
        ),
        seed: 0,
        gallery: None,
        convergence: None,
        renders: None,
        theory: None,
    };
    build_with(dir, &plan, |dir, page| {
        let t = Instant::now();
        let mut html = String::from("<h2 id=\"study\">Results</h2><div class=\"row\">");
        let mut groups: Vec<(usize, &str)> = Vec::new();
        for r in summary {
            if !groups.contains(&(r.d, r.measure.as_str())) {
                groups.push((r.d, r.measure.as_str()));
            }
        }
        for (k, &(d, measure)) in groups.iter().enumerate() {
            let rows: Vec<_> = summary
                .iter()
                .filter(|r| r.d == d && r.measure == measure)
                .collect();
            let mut series: Vec<Series> = Vec::new();
            for r in &rows {
                let name = format!(
                    "{} ({:.2} [{:.2}, {:.2}])",
                    r.pattern, r.slope, r.slope_low, r.slope_high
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
            let path = format!("fig/study-{k}.png");
            plot::lines(
                &dir.join(&path),
                &format!("{statistic}, {measure}, {d}D"),
                "n",
                statistic,
                &series,
                true,
            )?;
            html += &format!("<figure style=\"width:640px\"><img src=\"{path}\" alt=\"{measure} {d}D\"></figure>");
        }
        html += "</div><table><tr><th>pattern</th><th>d</th><th>measure</th><th>n</th><th>statistic</th><th>value</th><th>count</th><th>slope</th><th>95% interval</th></tr>";
        for r in summary {
            html += &format!(
                "<tr><td style=\"text-align:left\">{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{:.4e}</td><td>{}</td><td>{:.3}</td><td>[{:.3}, {:.3}]</td></tr>",
                esc(&r.pattern), r.d, esc(&r.measure), r.n, r.statistic, r.value, r.count, r.slope, r.slope_low, r.slope_high
            );
        }
        html += "</table>";
        page.html += &html;
        page.times
            .push(("study plots".into(), t.elapsed().as_secs_f64()));
        Ok(())
    })
}
