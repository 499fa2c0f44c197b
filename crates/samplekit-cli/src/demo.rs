//! `samplekit demo`: the HTML report of the whole subsystem on built-in defaults: a gallery of
//! every pattern (scatter, periodogram, radial spectrum, metrics), convergence plots, the zone
//! plate through every sampler and three filters (error maps, PSNR against the exact
//! reference), and the sampling-theory lab. Figures are PNGs drawn in Rust; `summary.json`
//! holds the numbers. Every file is written atomically.

use crate::json::Json;
use crate::plot::{self, Series};
use clap::Args;
use samplekit::film::{self, Film, Mode, Settings};
use samplekit::filter::Filter;
use samplekit::image::{self, Depth, Space};
use samplekit::metrics::convergence as conv;
use samplekit::metrics::integrands::Integrand;
use samplekit::metrics::l2::{l2_discrepancy, Algorithm, L2Kind};
use samplekit::metrics::star::{star_discrepancy, StarOptions};
use samplekit::metrics::{distance, spectrum, Points, NEVER};
use samplekit::points::{self, GenerateRequest};
use samplekit::scene::Scene;
use samplekit::theory::{self, Lab, Signal};
use samplekit::{sampler, Options};
use std::path::{Path, PathBuf};
use std::time::Instant;

#[derive(Args)]
pub struct DemoArgs {
    /// Output directory (created; index.html, summary.json and figures inside)
    #[arg(short = 'o', long, default_value = "samplekit-report")]
    pub output: PathBuf,
}

fn esc(s: &str) -> String {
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
        None => eprintln!("samplekit demo: {name} ..."),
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
    let dir = &a.output;
    std::fs::create_dir_all(dir.join("fig"))
        .map_err(|e| format!("cannot create {}: {e}", dir.display()))?;
    let total = Instant::now();
    let mut page = Page {
        html: String::new(),
        json: Vec::new(),
        times: Vec::new(),
    };
    gallery(dir, &mut page)?;
    convergence(dir, &mut page)?;
    renders(dir, &mut page)?;
    theory_lab(dir, &mut page)?;
    let seconds = total.elapsed().as_secs_f64();
    let mut times = String::from("<table><tr><th>section</th><th>seconds</th></tr>");
    for (s, t) in &page.times {
        times += &format!("<tr><td>{}</td><td>{t:.2}</td></tr>", esc(s));
    }
    times += "</table>";
    let html = format!(
        "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>samplekit report</title>\n<style>body{{font-family:sans-serif;max-width:1300px;margin:2em auto;padding:0 1em}}img{{max-width:100%}}table{{border-collapse:collapse;margin:1em 0}}td,th{{border:1px solid #ccc;padding:3px 8px;text-align:right}}th{{background:#eee}}.row{{display:flex;gap:8px;flex-wrap:wrap}}.row figure{{margin:0;width:300px}}figcaption{{font-size:90%}}</style></head><body>\n<h1>samplekit {} — sampling and reconstruction report</h1>\n<p>Built-in defaults (seed 0); generated in {seconds:.1} s. Sections: <a href=\"#gallery\">patterns</a>, <a href=\"#convergence\">convergence</a>, <a href=\"#renders\">renders</a>, <a href=\"#theory\">sampling theory</a>.</p>\n{}\n<h2>Timing</h2>{times}</body></html>\n",
        env!("CARGO_PKG_VERSION"),
        page.html
    );
    crate::output::atomic_write(&dir.join("index.html"), |w| {
        std::io::Write::write_all(w, html.as_bytes())
    })?;
    page.json.push((
        "version".into(),
        Json::Str(env!("CARGO_PKG_VERSION").into()),
    ));
    page.json.push(("seconds".into(), Json::Num(seconds)));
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

fn gallery(dir: &Path, page: &mut Page) -> Result<(), String> {
    let (t, pb) = step("pattern gallery", points::patterns().len() as u64);
    let n = 1024usize;
    let mut rows = String::new();
    let mut figs = String::new();
    let mut entries = Vec::new();
    for info in points::patterns() {
        let req = GenerateRequest::new(info.name, n as u64, 2);
        let set = match points::generate(&req) {
            Ok(s) => s,
            Err(e) => {
                rows += &format!(
                    "<tr><td>{}</td><td colspan=5>{}</td></tr>",
                    info.name,
                    esc(&e.to_string())
                );
                continue;
            }
        };
        let p = Points::new(&set.data, set.n, 2).map_err(|e| e.to_string())?;
        let star =
            star_discrepancy(&p, &StarOptions::default(), &NEVER).map_err(|e| e.to_string())?;
        let l2 = l2_discrepancy(&p, L2Kind::L2Star, Algorithm::Auto, &NEVER)
            .map_err(|e| e.to_string())?;
        let cd = l2_discrepancy(&p, L2Kind::Centered, Algorithm::Auto, &NEVER)
            .map_err(|e| e.to_string())?;
        let md = distance::normalized_min_distance(&p, true, &NEVER).map_err(|e| e.to_string())?;
        let seeds: Vec<u64> = (0..4).collect();
        let per =
            spectrum::pattern_periodogram(&req, &seeds, 64, &NEVER).map_err(|e| e.to_string())?;
        let rad = spectrum::radial(&per);
        let f = |s: &str| format!("fig/{}-{s}.png", info.name);
        plot::scatter(
            &dir.join(f("scatter")),
            &set,
            0,
            1,
            &format!("{} (n = {})", info.name, set.n),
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
            &format!("{}: radial power and anisotropy (dB)", info.name),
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
        let star_text = if star.exact {
            format!("{:.5}", star.lower)
        } else {
            format!("[{:.5}, {:.5}]", star.lower, star.upper)
        };
        rows += &format!(
            "<tr><td style=\"text-align:left\">{}</td><td>{}</td><td>{star_text}</td><td>{l2:.3e}</td><td>{cd:.3e}</td><td>{md:.3}</td></tr>",
            info.name, set.n
        );
        figs += &format!(
            "<h3 id=\"p-{0}\">{0}</h3><p>{1}</p><div class=\"row\"><figure><img src=\"{2}\" alt=\"{0} scatter\"></figure><figure><img src=\"{3}\" alt=\"{0} periodogram\"><figcaption>log periodogram, mean of 4 seeds</figcaption></figure><figure><img src=\"{4}\" alt=\"{0} radial spectrum\"></figure></div>",
            info.name,
            esc(info.summary),
            f("scatter"),
            f("periodogram"),
            f("radial")
        );
        tick(&pb);
        entries.push(Json::obj(vec![
            ("pattern", Json::Str(info.name.into())),
            ("n", Json::Int(set.n as i128)),
            ("star", Json::Num(star.lower)),
            ("star_exact", Json::Bool(star.exact)),
            ("l2star", Json::Num(l2)),
            ("cd", Json::Num(cd)),
            ("normalized_min_distance", Json::Num(md)),
        ]));
    }
    page.html += &format!(
        "<h2 id=\"gallery\">Patterns</h2><p>Every pattern of <code>samplekit patterns</code> with n = {n} points in 2D (seed 0): the star discrepancy D* (exact), the L2-star and centered L2 discrepancies, and the toroidal minimum distance normalised by the densest packing.</p><table><tr><th>pattern</th><th>n</th><th>D*</th><th>L2-star</th><th>CD</th><th>δ/δ<sub>max</sub></th></tr>{rows}</table>{figs}"
    );
    done(pb);
    page.json.push(("gallery".into(), Json::Arr(entries)));
    page.times
        .push(("patterns".into(), t.elapsed().as_secs_f64()));
    Ok(())
}

fn convergence(dir: &Path, page: &mut Page) -> Result<(), String> {
    let (t, pb) = step("convergence", 2 * points::patterns().len() as u64);
    let mut html = String::from("<h2 id=\"convergence\">Integration error</h2><p>RMSE of the integral of a smooth (Gaussian) and a discontinuous (disk) integrand in 2D over 16 randomisations, n = 2^4 … 2^12; fitted log-log slopes in the legends (independent random: −½).</p><div class=\"row\">");
    let mut out = Vec::new();
    for integrand in ["gauss", "disk"] {
        let f = Integrand::new(integrand, 2).map_err(|e| e.to_string())?;
        let mut series = Vec::new();
        let mut slopes = Vec::new();
        for info in points::patterns() {
            if info.name == "poisson" {
                continue; // a maximal set has its own n: not a sequence of sizes
            }
            let req = GenerateRequest::new(info.name, 1, 2);
            tick(&pb);
            let Ok(r) = conv::convergence(&req, &f, (4, 12), 16, 0, &NEVER) else {
                continue;
            };
            series.push(Series {
                name: format!("{} ({:.2})", info.name, r.slope),
                points: r
                    .n
                    .iter()
                    .map(|&n| n as f64)
                    .zip(r.rmse.iter().copied())
                    .collect(),
            });
            slopes.push((info.name.to_string(), Json::Num(r.slope)));
        }
        let path = format!("fig/convergence-{integrand}.png");
        plot::lines(
            &dir.join(&path),
            &format!("RMSE, {integrand} integrand, 2D"),
            "n",
            "RMSE",
            &series,
            true,
        )?;
        html += &format!("<figure style=\"width:640px\"><img src=\"{path}\" alt=\"convergence {integrand}\"></figure>");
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

fn renders(dir: &Path, page: &mut Page) -> Result<(), String> {
    let (t, pb) = step("zone plate renders", 3 * sampler::samplers().len() as u64);
    let size = [256u32, 256];
    let spp = 16;
    let scene = Scene::new("zoneplate", &Options::new(), size).map_err(|e| e.to_string())?;
    let filters = ["box", "mitchell", "lanczos"];
    let mut table = String::from("<tr><th>sampler</th>");
    for f in filters {
        table += &format!("<th>PSNR {f} (dB)</th>");
    }
    table += "</tr>";
    let mut figs = String::new();
    let mut out = Vec::new();
    let refs: Vec<(Filter, image::Image)> = filters
        .iter()
        .map(|name| {
            let f = Filter::new(name, &Options::new()).map_err(|e| e.to_string())?;
            let (r, _) = film::reference(&scene, &f, 1024, 1 << 32, &NEVER, &|_| {})
                .map_err(|e| e.to_string())?;
            Ok((f, r))
        })
        .collect::<Result<_, String>>()?;
    for info in sampler::samplers() {
        table += &format!("<tr><td style=\"text-align:left\">{}</td>", info.name);
        figs += &format!(
            "<h3>{}</h3><p>{}</p><div class=\"row\">",
            info.name,
            esc(info.summary)
        );
        let mut psnrs = Vec::new();
        for (f, reference) in &refs {
            let s = Settings {
                size,
                spp,
                sampler: info.name.into(),
                sampler_options: Options::new(),
                seed: 0,
                filter: f.clone(),
                mode: Mode::Splat,
                memory_limit: 1 << 32,
            };
            let film = Film::new(&s).map_err(|e| e.to_string())?;
            let img = film
                .render(&scene, &NEVER, &|_| {})
                .map_err(|e| e.to_string())?;
            let mse = image::mse(&img, reference).map_err(|e| e.to_string())?;
            let psnr = image::psnr(mse);
            let mut err = image::error_map(&img, reference).map_err(|e| e.to_string())?;
            for v in &mut err.data {
                *v *= 4.0;
            }
            let base = format!("fig/render-{}-{}", info.name, f.name());
            write_gray(&dir.join(format!("{base}.png")), &img, Space::Linear)?;
            write_gray(&dir.join(format!("{base}-error.png")), &err, Space::Stored)?;
            table += &format!("<td>{psnr:.2}</td>");
            figs += &format!(
                "<figure style=\"width:200px\"><img src=\"{base}.png\" alt=\"{0} {1}\"><figcaption>{1}: {psnr:.2} dB</figcaption></figure><figure style=\"width:200px\"><img src=\"{base}-error.png\" alt=\"{0} {1} error\"><figcaption>|error| × 4</figcaption></figure>",
                info.name,
                f.name()
            );
            psnrs.push((f.name().to_string(), Json::Num(psnr)));
            tick(&pb);
        }
        table += "</tr>";
        figs += "</div>";
        out.push((info.name.to_string(), Json::Obj(psnrs)));
    }
    page.html += &format!(
        "<h2 id=\"renders\">The zone plate through every sampler</h2><p>{}×{} pixels, {spp} spp, seed 0, splat mode; PSNR against the exact filtered image (the same numbers as <code>samplekit render --sampler S --filter F --spp {spp} --size {}x{} --reference --json</code>).</p><table>{table}</table>{figs}",
        size[0], size[1], size[0], size[1]
    );
    done(pb);
    page.json.push(("render_psnr".into(), Json::Obj(out)));
    page.times
        .push(("renders".into(), t.elapsed().as_secs_f64()));
    Ok(())
}

fn theory_lab(dir: &Path, page: &mut Page) -> Result<(), String> {
    let (t, pb) = step("sampling theory", 15);
    let mut html = String::from("<h2 id=\"theory\">Sampling theory</h2><p>A periodic signal on one second, multiplied by a shah comb of rate R: the spectrum of the samples repeats the signal's at every multiple of R, so a sine above the Nyquist rate R/2 comes back at the alias |f − R·round(f/R)|. Jittered sampling keeps the signal's mean but turns the coherent alias into broadband noise.</p>");
    let mut rows = String::from("<tr><th>signal</th><th>f (Hz)</th><th>R (Hz)</th><th>filter</th><th>jitter</th><th>dominant (Hz)</th><th>theory (Hz)</th><th>RMS error</th><th>alias power</th></tr>");
    let mut out = Vec::new();
    let cases: [(Signal, &str, f64, u32, &str, bool); 9] = [
        (Signal::Sine, "sine", 10.0, 64, "sinc", false),
        (Signal::Sine, "sine", 40.0, 64, "sinc", false),
        (Signal::Sine, "sine", 40.0, 64, "lanczos", true),
        (Signal::Sine, "sine", 10.0, 64, "box", false),
        (Signal::Sine, "sine", 10.0, 64, "triangle", false),
        (Signal::Sine, "sine", 10.0, 64, "mitchell", false),
        (Signal::Sine, "sine", 10.0, 64, "lanczos", false),
        (Signal::Square, "square", 5.0, 64, "sinc", false),
        (Signal::Chirp, "chirp", 64.0, 64, "sinc", false),
    ];
    let mut figs = String::from("<div class=\"row\">");
    for (k, (signal, name, f, rate, filter, jitter)) in cases.iter().enumerate() {
        let lab = Lab {
            signal: *signal,
            frequency: *f,
            rate: *rate,
            filter: Filter::new(filter, &Options::new()).map_err(|e| e.to_string())?,
            jitter: *jitter,
            seed: 0,
        };
        let r = theory::run(&lab).map_err(|e| e.to_string())?;
        rows += &format!(
            "<tr><td>{name}</td><td>{f}</td><td>{rate}</td><td>{filter}</td><td>{jitter}</td><td>{}</td><td>{}</td><td>{:.4}</td><td>{:.3}</td></tr>",
            r.dominant_frequency, r.expected_alias, r.rmse, r.alias_power_fraction
        );
        if k < 3 || k >= 7 {
            let path = format!("fig/theory-{k}.png");
            crate::theory::plot_lab(&dir.join(&path), name, &lab, &r)?;
            let spec = format!("fig/theory-{k}-spectrum.png");
            figs += &format!("<figure style=\"width:420px\"><img src=\"{path}\" alt=\"lab {k}\"></figure><figure style=\"width:420px\"><img src=\"{spec}\" alt=\"lab {k} spectrum\"></figure>");
        }
        tick(&pb);
        out.push(Json::obj(vec![
            ("signal", Json::Str(name.to_string())),
            ("frequency", Json::Num(*f)),
            ("rate", Json::Int(*rate as i128)),
            ("filter", Json::Str(filter.to_string())),
            ("jitter", Json::Bool(*jitter)),
            ("dominant_frequency", Json::Num(r.dominant_frequency)),
            ("expected_alias", Json::Num(r.expected_alias)),
            ("rmse", Json::Num(r.rmse)),
        ]));
    }
    figs += "</div>";
    // 2D: the zone plate at 1 spp on the pixel grid, then jittered
    let size = [256u32, 256];
    let scene = Scene::new("zoneplate", &Options::new(), size).map_err(|e| e.to_string())?;
    let mut two_d =
        String::from("<h3>In 2D: the zone plate at one sample per pixel</h3><div class=\"row\">");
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
        let img = Film::new(&s)
            .and_then(|f| f.render(&scene, &NEVER, &|_| {}))
            .map_err(|e| e.to_string())?;
        let path = format!(
            "fig/zoneplate-1spp-{}.png",
            if jitter { "jittered" } else { "regular" }
        );
        write_gray(&dir.join(&path), &img, Space::Linear)?;
        two_d += &format!("<figure style=\"width:300px\"><img src=\"{path}\" alt=\"{label}\"><figcaption>{label}</figcaption></figure>");
        tick(&pb);
    }
    two_d += "</div>";
    let (lab_2d, json_2d) = theory_lab_2d(dir, &pb)?;
    html += &format!("<table>{rows}</table>{figs}{two_d}{lab_2d}");
    page.json.push(("theory_2d".into(), json_2d));
    page.html += &html;
    done(pb);
    page.json.push(("theory".into(), Json::Arr(out)));
    page.times
        .push(("sampling theory".into(), t.elapsed().as_secs_f64()));
    Ok(())
}

/// The 2D lab: the zone plate sampled on a 64×64 lattice, ideal and practical filters, regular
/// and jittered; the phantom zone plates the theory predicts and how well each run matches them.
fn theory_lab_2d(
    dir: &Path,
    pb: &Option<indicatif::ProgressBar>,
) -> Result<(String, Json), String> {
    let (f, rate) = (64.0, 64u32);
    let mut html = format!("<h3>In 2D: the zone plate cos(2πF|x − c|²) on a {rate}×{rate} lattice, F = {f}</h3><p>Its local frequency 2F|x − c| passes the Nyquist limit R/2 at R/(4F) = {:.3} from the centre. Outside that square the samples are exactly those of phantom zone plates centred at c + R k/(2F): regular sampling reconstructs their rings; jitter leaves noise.</p>", rate as f64 / (4.0 * f));
    let mut rows = String::from("<tr><th>filter</th><th>jitter</th><th>RMS error</th><th>alias-free region</th><th>aliased region</th><th>correlation with the phantom</th></tr>");
    let mut figs = String::from("<div class=\"row\">");
    let mut out = Vec::new();
    let fmt = |v: Option<f64>| v.map_or("–".to_string(), |v| format!("{v:.4}"));
    for (k, (filter, jitter)) in [
        ("sinc", false),
        ("mitchell", false),
        ("lanczos", true),
        ("box", true),
    ]
    .into_iter()
    .enumerate()
    {
        let lab = Lab {
            signal: Signal::ZonePlate,
            frequency: f,
            rate,
            filter: Filter::new(filter, &Options::new()).map_err(|e| e.to_string())?,
            jitter,
            seed: 0,
        };
        let r = theory::run_2d(&lab).map_err(|e| e.to_string())?;
        rows += &format!(
            "<tr><td>{filter}</td><td>{jitter}</td><td>{:.4}</td><td>{}</td><td>{}</td><td>{}</td></tr>",
            r.rmse,
            fmt(r.rmse_alias_free),
            fmt(r.rmse_aliased),
            fmt(r.phantom_correlation)
        );
        if k < 3 {
            let path = format!("fig/theory-2d-{k}.png");
            crate::theory::plot_lab_2d(&dir.join(&path), &r)?;
            let caption = format!(
                "{filter}{}: original | reconstruction | error",
                if jitter { ", jittered" } else { "" }
            );
            figs += &format!("<figure style=\"width:860px\"><img src=\"{path}\" alt=\"{caption}\"><figcaption>{caption}</figcaption></figure>");
            if k == 0 {
                let spec = format!("fig/theory-2d-{k}-spectrum.png");
                figs += &format!("<figure style=\"width:860px\"><img src=\"{spec}\" alt=\"zone plate spectra\"><figcaption>spectrum of the zone plate and of its samples: replicas at multiples of R</figcaption></figure>");
            }
        }
        tick(pb);
        out.push(Json::obj(vec![
            ("frequency", Json::Num(f)),
            ("rate", Json::Int(rate as i128)),
            ("filter", Json::Str(filter.to_string())),
            ("jitter", Json::Bool(jitter)),
            ("nyquist_radius", Json::Num(r.nyquist_radius)),
            ("rmse", Json::Num(r.rmse)),
            (
                "rmse_alias_free",
                r.rmse_alias_free.map_or(Json::Null, Json::Num),
            ),
            ("rmse_aliased", r.rmse_aliased.map_or(Json::Null, Json::Num)),
            (
                "phantom_correlation",
                r.phantom_correlation.map_or(Json::Null, Json::Num),
            ),
        ]));
    }
    figs += "</div>";
    html += &format!("<table>{rows}</table>{figs}");
    Ok((html, Json::Arr(out)))
}
