//! The report's pattern gallery (scatter, periodogram, radial spectrum, metrics) and its
//! convergence plots.

use super::*;
use crate::error::CliError;

pub(super) fn request(c: &Choice, n: u64, d: usize, seed: u64) -> GenerateRequest {
    let mut req = GenerateRequest::new(&c.name, n, d);
    req.options = c.options.clone();
    req.seed = seed;
    req
}

/// One gallery metric of a 2D point set, as the table shows it and as summary.json holds it:
/// the registry's value (the minimum distance normalised, on the torus).
pub(super) fn gallery_metric(
    name: &str,
    p: &Points,
) -> Result<(String, Vec<(String, Json)>), CliError> {
    if !GALLERY_METRICS.contains(&name) {
        return Err(samplekit::Error::unknown("metric", name, GALLERY_METRICS).into());
    }
    let mut options = Options::new();
    if name == "mindist" {
        options.set("toroidal", samplekit::options::Value::Bool(true));
    }
    let m = registry::evaluate(name, &[*p], &options, &NEVER)?;
    Ok(match name {
        "star" => {
            let exact = m.field("exact") == Some(&Field::Bool(true));
            let upper = m.number("upper").unwrap_or(f64::NAN);
            let text = if exact {
                format!("{:.5}", m.value)
            } else {
                format!("[{:.5}, {upper:.5}]", m.value)
            };
            let mut json = vec![
                ("star".to_string(), json::num(m.value)),
                ("star_exact".to_string(), Json::Bool(exact)),
            ];
            if !exact {
                json.push(("star_upper".to_string(), json::num(upper)));
            }
            (text, json)
        }
        "mindist" => {
            let md = m.number("normalized").unwrap_or(f64::NAN);
            (
                format!("{md:.3}"),
                vec![("normalized_min_distance".into(), json::num(md))],
            )
        }
        _ => (
            format!("{:.3e}", m.value),
            vec![(name.to_string(), json::num(m.value))],
        ),
    })
}

pub(super) fn metric_heading(name: &str) -> &str {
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

pub(super) fn gallery(
    dir: &Path,
    plan: &GalleryPlan,
    seed: u64,
    page: &mut Page,
) -> Result<(), CliError> {
    let (t, pb) = step("pattern gallery", plan.patterns.len() as u64);
    let n = plan.n;
    let mut rows = Vec::new();
    let mut entries = Vec::new();
    let columns = plan.metrics.len() + 1;
    for choice in &plan.patterns {
        let req = request(choice, n, 2, seed);
        let set = match points::generate(&req) {
            Ok(s) => s,
            Err(e) => {
                rows.push(minijinja::context! { label => &choice.label, error => e.to_string() });
                tick(&pb);
                continue;
            }
        };
        let p = Points::new(&set.data, set.n, 2)?;
        let mut cells = Vec::new();
        let mut entry = vec![
            ("pattern".to_string(), json::text(choice.label.clone())),
            ("n".to_string(), json::int(set.n)),
        ];
        for m in &plan.metrics {
            let (text, json) = gallery_metric(m, &p)?;
            cells.push(text);
            entry.extend(json);
        }
        let seeds: Vec<u64> = (0..plan.spectrum_seeds as u64).map(|k| seed + k).collect();
        let per = spectrum::pattern_periodogram(&req, &seeds, 64, &NEVER)?;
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
        let summary = points::pattern(&choice.name)
            .map(|i| i.summary)
            .unwrap_or("");
        rows.push(minijinja::context! {
            label => &choice.label,
            n => set.n,
            cells => cells,
            slug => &slug,
            summary => summary,
            scatter => f("scatter"),
            periodogram => f("periodogram"),
            radial => f("radial"),
            seeds => seeds.len(),
        });
        tick(&pb);
        entries.push(json::object(entry));
    }
    let heads: Vec<&str> = plan.metrics.iter().map(|m| metric_heading(m)).collect();
    page.html += &crate::templates::render(
        "gallery.html",
        minijinja::context! { n => n, seed => seed, heads => heads, rows => rows, columns => columns },
    )?;
    done(pb);
    page.json.push(("gallery".into(), Json::Array(entries)));
    page.times
        .push(("patterns".into(), t.elapsed().as_secs_f64()));
    Ok(())
}

pub(super) fn convergence(
    dir: &Path,
    plan: &ConvergencePlan,
    seed: u64,
    page: &mut Page,
) -> Result<(), CliError> {
    let (t, pb) = step(
        "convergence",
        (plan.integrands.len() * plan.patterns.len()) as u64,
    );
    let (a, b) = plan.log2_n;
    let mut html = format!("<h2 id=\"convergence\">Integration error</h2><p>RMSE of the integral of each integrand in {}D over {} randomisations, n = 2^{a} … 2^{b}; fitted log-log slopes in the legends (independent random: −½).</p><div class=\"row\">", plan.dim, plan.randomizations);
    let mut out = Vec::new();
    for integrand in &plan.integrands {
        let f = Integrand::new(integrand, plan.dim)?;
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
            slopes.push((choice.label.clone(), json::num(r.slope)));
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
        out.push((integrand.to_string(), json::object(slopes)));
    }
    html += "</div>";
    page.html += &html;
    done(pb);
    page.json
        .push(("convergence_slopes".into(), json::object(out)));
    page.times
        .push(("convergence".into(), t.elapsed().as_secs_f64()));
    Ok(())
}
