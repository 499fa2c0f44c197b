//! The report's sampling-theory lab: the 1D cases, the zone plate at 1 spp, the 2D lab.

use super::renders::write_gray;
use super::*;
use crate::error::CliError;

pub(super) fn theory_lab(
    dir: &Path,
    plan: &TheoryPlan,
    seed: u64,
    page: &mut Page,
) -> Result<(), CliError> {
    let (t, pb) = step(
        "sampling theory",
        plan.cases.len() as u64 + if plan.one_spp { 2 } else { 0 },
    );
    let mut html = String::from("<h2 id=\"theory\">Sampling theory</h2><p>A periodic signal on one second, multiplied by a shah comb of rate R: the spectrum of the samples repeats the signal's at every multiple of R, so a sine above the Nyquist rate R/2 comes back at the alias |f − R·round(f/R)|. Jittered sampling keeps the signal's mean but turns the coherent alias into broadband noise.</p>");
    let mut rows = String::from("<tr><th>signal</th><th>f (Hz)</th><th>R (Hz)</th><th>filter</th><th>jitter</th><th>dominant (Hz)</th><th>theory (Hz)</th><th>RMS error</th><th>alias power</th></tr>");
    let mut out = Vec::new();
    let mut figs = String::from("<div class=\"row\">");
    let one_d: Vec<&TheoryCase> = plan
        .cases
        .iter()
        .filter(|c| c.signal != Signal::ZonePlate)
        .collect();
    for (k, c) in one_d.iter().enumerate() {
        let lab = lab_of(c, seed)?;
        let name = c.signal.name();
        let r = theory::run(&lab)?;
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
        out.push(json::obj(vec![
            ("signal", json::text(name.to_string())),
            ("frequency", json::num(c.frequency)),
            ("rate", json::int(c.rate)),
            ("filter", json::text(c.filter.clone())),
            ("jitter", Json::Bool(c.jitter)),
            ("dominant_frequency", json::num(r.dominant_frequency)),
            ("expected_alias", json::num(r.expected_alias)),
            ("rmse", json::num(r.rmse)),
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
    let json_2d = if two_d.is_empty() {
        Vec::new()
    } else {
        let (section, json_2d) = lab_2d(dir, &two_d, seed, &pb)?;
        html += &section;
        json_2d
    };
    page.html += &html;
    done(pb);
    page.json.push(("theory".into(), Json::Array(out)));
    page.json.push(("theory_2d".into(), Json::Array(json_2d)));
    page.times
        .push(("sampling theory".into(), t.elapsed().as_secs_f64()));
    Ok(())
}

/// The lab's case as the core's [`Lab`].
fn lab_of(c: &TheoryCase, seed: u64) -> Result<Lab, CliError> {
    Ok(Lab {
        signal: c.signal,
        frequency: c.frequency,
        rate: c.rate,
        filter: Filter::new(&c.filter, &Options::new())?,
        jitter: c.jitter,
        seed,
    })
}

/// The 2D lab's section (table and figures) and its summary entries.
fn lab_2d(
    dir: &Path,
    two_d: &[&TheoryCase],
    seed: u64,
    pb: &Option<indicatif::ProgressBar>,
) -> Result<(String, Vec<Json>), CliError> {
    let mut json_2d = Vec::new();
    let mut rows = String::from("<tr><th>F</th><th>R</th><th>filter</th><th>jitter</th><th>R/(4F)</th><th>RMS error</th><th>alias-free region</th><th>aliased region</th><th>correlation with the phantom</th></tr>");
    let mut figs = String::from("<div class=\"row\">");
    let fmt = |v: Option<f64>| v.map_or("–".to_string(), |v| format!("{v:.4}"));
    let num = |v: Option<f64>| v.map_or(Json::Null, json::num);
    let mut spectrum_shown = false;
    for (k, c) in two_d.iter().enumerate() {
        let lab = lab_of(c, seed)?;
        let r = theory::run_2d(&lab)?;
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
        tick(pb);
        json_2d.push(json::obj(vec![
            ("frequency", json::num(c.frequency)),
            ("rate", json::int(c.rate)),
            ("filter", json::text(c.filter.clone())),
            ("jitter", Json::Bool(c.jitter)),
            ("nyquist_radius", json::num(r.nyquist_radius)),
            ("rmse", json::num(r.rmse)),
            ("rmse_alias_free", num(r.rmse_alias_free)),
            ("rmse_aliased", num(r.rmse_aliased)),
            ("phantom_correlation", num(r.phantom_correlation)),
        ]));
    }
    figs += "</div>";
    let html = format!("<h3>In 2D: the zone plate cos(2πF|x − c|²) on an R×R lattice</h3><p>Its local frequency 2F|x − c| passes the Nyquist limit R/2 at R/(4F) from the centre. Outside that square the samples are exactly those of phantom zone plates centred at c + R k/(2F): regular sampling reconstructs their rings; jitter leaves noise.</p><table>{rows}</table>{figs}");
    Ok((html, json_2d))
}

/// The zone plate at 1 spp on the pixel grid, regular (pixel centres) and jittered.
pub(super) fn one_spp_zone_plates(
    dir: &Path,
    pb: &Option<indicatif::ProgressBar>,
) -> Result<String, CliError> {
    let size = [256u32, 256];
    let scene = Scene::new("zoneplate", &Options::new(), size)?;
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
            filter: Filter::new("box", &Options::new())?,
            mode: Mode::Splat,
            memory_limit: 1 << 32,
        };
        let img = render::film(&s).and_then(|f| render::render(&f, &scene, &NEVER, &|_| {}))?;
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
