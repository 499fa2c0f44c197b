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

/// What each gallery metric's column means, for the table's caption.
fn metric_meaning(name: &str) -> &'static str {
    match name {
        "star" => "D* is the star discrepancy (exact, or a bracket [lower, upper])",
        "l2star" => "L2-star the L2 star discrepancy",
        "cd" => "CD the centred L2 discrepancy",
        "wd" => "WD the wrap-around L2 discrepancy",
        "md" => "MD the mixture discrepancy",
        "mindist" => {
            "δ/δ<sub>max</sub> the toroidal minimum distance over that of the densest packing"
        }
        _ => "",
    }
}

/// The radius of a Poisson disk entry without one: about 97% of n (a maximal set below the
/// count cap).
fn poisson_radius_for(choice: &Choice, n: u64, seed: u64) -> Result<Option<f64>, CliError> {
    if choice.name != "poisson" || choice.options.get("radius").is_some() {
        return Ok(None);
    }
    let req = request(choice, n, 2, seed);
    Ok(Some(points::poisson_disk::radius_for_count(
        &req,
        0.97 * n as f64,
    )?))
}

/// The pattern's scatter plot (zoomable), its periodogram with a colour bar, its radial power
/// and anisotropy.
fn pattern_figures(
    dir: &Path,
    label: &str,
    slug: &str,
    set: &samplekit::PointSet,
    per: &spectrum::Periodogram,
    seeds: usize,
) -> Result<String, CliError> {
    use crate::figure::{Axis, Chart, ColourBar, Mark, Ramp, Raster};
    let radius = if set.n <= 256 {
        3.0
    } else if set.n <= 4096 {
        2.0
    } else {
        1.0
    };
    let scatter = Chart::new(
        &format!("{label}: n = {}", set.n),
        Axis::linear("x₀").range(0.0, 1.0),
        Axis::linear("x₁").range(0.0, 1.0),
    )
    .size(300.0, 300.0)
    .zoomable()
    .mark(Mark::Dots {
        name: String::new(),
        points: (0..set.n).map(|i| (set.row(i)[0], set.row(i)[1])).collect(),
        radius,
    });
    // the periodogram's row 0 is the lowest fy: flip it so fy grows upwards
    let size = per.size;
    let h = (size / 2) as f64;
    let flipped = crate::figure::flip_rows(&per.values, size);
    let png = format!("fig/{slug}-periodogram.png");
    crate::figure::raster(
        &dir.join(&png),
        &flipped,
        size,
        size,
        -1.5,
        1.0,
        true,
        Ramp::Colour,
    )?;
    let scale = (256 / size).max(1);
    let periodogram = Chart::new(
        &format!("{label}: periodogram, {seeds} seeds"),
        Axis::linear("fx (cycles per unit)").range(-h - 0.5, h - 0.5),
        Axis::linear("fy (cycles per unit)").range(-h - 0.5, h - 0.5),
    )
    .raster(Raster {
        href: png,
        cols: size,
        rows: size,
        scale,
        bar: Some(ColourBar {
            label: "power (1 = white noise)".into(),
            lo: -1.5,
            hi: 1.0,
            log: true,
            ramp: Ramp::Colour,
        }),
    });
    let rad = spectrum::radial(per);
    let pts = |v: &[f64]| -> Vec<(f64, f64)> {
        rad.frequency
            .iter()
            .copied()
            .zip(v.iter().copied())
            .skip(1)
            .filter(|(_, y)| y.is_finite())
            .collect()
    };
    let power = Chart::new(
        &format!("{label}: radial power"),
        Axis::linear("|f| (cycles per unit)"),
        Axis::linear("mean power"),
    )
    .size(300.0, 150.0)
    .without_legend()
    .line("radial mean power", pts(&rad.mean))
    .mark(Mark::HRule {
        y: 1.0,
        label: "white noise".into(),
    });
    let anisotropy = Chart::new(
        &format!("{label}: anisotropy"),
        Axis::linear("|f| (cycles per unit)"),
        Axis::linear("anisotropy (dB)"),
    )
    .size(300.0, 110.0)
    .without_legend()
    .line("anisotropy", pts(&rad.anisotropy));
    Ok(format!(
        "<div class=\"row\"><figure>{}</figure><figure>{}</figure><figure>{}{}</figure></div>",
        scatter.svg(false),
        periodogram.svg(false),
        power.svg(false),
        anisotropy.svg(false)
    ))
}

/// The void-and-cluster threshold texture (64×64) at 4×, its 10% threshold (a dither of
/// 10% grey: the blue-noise dots) at 4×, and the threshold tiled 2×2 at 2× (it tiles without
/// seams).
fn blue_noise_figures(dir: &Path, seed: u64) -> Result<String, CliError> {
    use super::renders::scaled_img;
    use crate::figure::Ramp;
    const SIDE: usize = 64;
    let t = samplekit::points::blue_noise::blue_noise_texture(SIDE, seed)?;
    let dots: Vec<f64> = t.iter().map(|&v| if v < 0.1 { 0.0 } else { 1.0 }).collect();
    let tiled: Vec<f64> = (0..4 * SIDE * SIDE)
        .map(|i| dots[(i / (2 * SIDE) % SIDE) * SIDE + i % SIDE])
        .collect();
    let mut figs = Vec::new();
    for (png, values, n, scale, caption) in [
        (
            "fig/bluenoise.png",
            &t,
            SIDE,
            4,
            "thresholds (rank order), 64×64 at 4×",
        ),
        (
            "fig/bluenoise-10.png",
            &dots,
            SIDE,
            4,
            "below 0.1: a 10% dither, at 4×",
        ),
        (
            "fig/bluenoise-10-tiled.png",
            &tiled,
            2 * SIDE,
            2,
            "the same tiled 2×2 at 2×: no seams",
        ),
    ] {
        crate::figure::raster(&dir.join(png), values, n, n, 0.0, 1.0, false, Ramp::Grey)?;
        let n = n as u32;
        figs.push(format!(
            "<figure>{}<figcaption>{caption}</figcaption></figure>",
            scaled_img(png, n, n, scale, caption)
        ));
    }
    Ok(format!(
        "<h3 id=\"bluenoise\">Blue-noise texture</h3><p class=\"note\">A tileable void-and-cluster threshold texture (Ulichney 1993; <code>samplekit bluenoise --size 64</code>, seed {seed}): every threshold level is a blue-noise dot pattern, with no clumps and no regular grid.</p><div class=\"row\">{}</div>",
        figs.concat()
    ))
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
    let mut notes = Vec::new();
    let columns = plan.metrics.len() + 1;
    for choice in &plan.patterns {
        let mut choice = choice.clone();
        let chosen_radius = poisson_radius_for(&choice, n, seed)?;
        if let Some(r) = chosen_radius {
            choice
                .options
                .set("radius", samplekit::options::Value::Float(r));
        }
        let req = request(&choice, n, 2, seed);
        let set = match points::generate(&req) {
            Ok(s) => s,
            Err(e) => {
                rows.push(minijinja::context! { label => &choice.label, error => e.to_string() });
                tick(&pb);
                continue;
            }
        };
        if let Some(r) = chosen_radius {
            notes.push(format!(
                "{}: a maximal Poisson-disk set has the size its radius gives, not a requested n; the radius r = {r:.4}, chosen to give about {n} points, gives n = {}",
                esc(&choice.label),
                set.n
            ));
        }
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
        let slug = slug(&choice);
        let figures = pattern_figures(dir, &choice.label, &slug, &set, &per, seeds.len())?;
        let summary = points::pattern(&choice.name)
            .map(|i| i.summary)
            .unwrap_or("");
        rows.push(minijinja::context! {
            label => &choice.label,
            n => set.n,
            cells => cells,
            slug => &slug,
            summary => summary,
            figures => figures,
        });
        tick(&pb);
        entries.push(json::object(entry));
    }
    let heads: Vec<&str> = plan.metrics.iter().map(|m| metric_heading(m)).collect();
    let meanings: Vec<&str> = plan.metrics.iter().map(|m| metric_meaning(m)).collect();
    page.html += &crate::templates::render(
        "gallery.html",
        minijinja::context! { n => n, seed => seed, heads => heads, rows => rows, columns => columns, meanings => meanings.join("; "), notes => notes },
    )?;
    page.html += &blue_noise_figures(dir, seed)?;
    done(pb);
    page.json.push(("gallery".into(), Json::Array(entries)));
    page.times
        .push(("patterns".into(), t.elapsed().as_secs_f64()));
    Ok(())
}

/// A slope to two decimals with a true minus sign.
pub(super) fn signed(v: f64) -> String {
    format!("{v:.2}").replace('-', "\u{2212}")
}

/// The log-log chart of RMSE against n, one curve per pattern, with the reference slopes −½,
/// −1 and −3/2 through the highest first point.
pub(super) fn convergence_chart(
    title: &str,
    y_label: &str,
    series: Vec<Series>,
) -> crate::figure::Chart {
    convergence_chart_over(title, "n (points)", y_label, series)
}

/// [`convergence_chart`] with its own x label (samples per pixel, ...).
pub(super) fn convergence_chart_over(
    title: &str,
    x_label: &str,
    y_label: &str,
    series: Vec<Series>,
) -> crate::figure::Chart {
    use crate::figure::{Axis, Chart, Mark};
    let first = series
        .iter()
        .filter_map(|s| {
            s.points
                .iter()
                .find(|(x, y)| *x > 0.0 && *y > 0.0 && y.is_finite())
        })
        .copied()
        .fold(None, |best: Option<(f64, f64)>, p| match best {
            Some(b) if b.0 < p.0 || (b.0 == p.0 && b.1 >= p.1) => Some(b),
            _ => Some(p),
        });
    let mut chart = Chart::new(title, Axis::log2(x_label), Axis::log10(y_label)).size(380.0, 300.0);
    for s in series {
        chart = chart.line(&s.name, s.points);
    }
    if let Some(through) = first {
        for (slope, label) in [
            (-0.5, "slope −1/2"),
            (-1.0, "slope −1"),
            (-1.5, "slope −3/2"),
        ] {
            chart = chart.mark(Mark::Slope {
                slope,
                through,
                label: label.into(),
            });
        }
    }
    chart
}

pub(super) fn convergence(
    plan: &ConvergencePlan,
    seed: u64,
    page: &mut Page,
) -> Result<(), CliError> {
    let (t, pb) = step(
        "convergence",
        (plan.integrands.len() * plan.patterns.len()) as u64,
    );
    let mut figures = Vec::new();
    let mut out = Vec::new();
    let mut table: Vec<(String, Vec<Option<f64>>)> = Vec::new();
    for (col, integrand) in plan.integrands.iter().enumerate() {
        let f = Integrand::new(integrand, plan.dim)?;
        let mut series = Vec::new();
        let mut slopes = Vec::new();
        let mut failed = Vec::new();
        for choice in &plan.patterns {
            let req = request(choice, 1, plan.dim, 0);
            tick(&pb);
            let row = match table.iter().position(|(l, _)| *l == choice.label) {
                Some(k) => k,
                None => {
                    table.push((choice.label.clone(), vec![None; plan.integrands.len()]));
                    table.len() - 1
                }
            };
            let r =
                match conv::convergence(&req, &f, plan.log2_n, plan.randomizations, seed, &NEVER) {
                    Ok(r) => r,
                    Err(e) => {
                        failed.push(
                        minijinja::context! { label => &choice.label, message => e.to_string() },
                    );
                        continue;
                    }
                };
            table[row].1[col] = Some(r.slope);
            series.push(Series {
                name: format!("{} ({})", choice.label, signed(r.slope)),
                points: r
                    .n
                    .iter()
                    .map(|&n| n as f64)
                    .zip(r.rmse.iter().copied())
                    .collect(),
            });
            slopes.push((choice.label.clone(), json::num(r.slope)));
        }
        let chart = convergence_chart(
            &format!("RMSE against n: {integrand} integrand, {}D", plan.dim),
            "RMSE",
            series,
        );
        figures.push(minijinja::context! { svg => chart.svg(false), failed => failed });
        out.push((integrand.to_string(), json::object(slopes)));
    }
    let rows: Vec<_> = table
        .iter()
        .map(|(label, slopes)| {
            let cells: Vec<String> = slopes
                .iter()
                .map(|s| s.map_or("–".to_string(), signed))
                .collect();
            minijinja::context! { label => label, slopes => cells }
        })
        .collect();
    let (a, b) = plan.log2_n;
    page.html += &crate::templates::render(
        "convergence.html",
        minijinja::context! {
            dim => plan.dim,
            randomizations => plan.randomizations,
            a => a,
            b => b,
            figures => figures,
            integrands => &plan.integrands,
            rows => rows,
        },
    )?;
    done(pb);
    page.json
        .push(("convergence_slopes".into(), json::object(out)));
    page.times
        .push(("convergence".into(), t.elapsed().as_secs_f64()));
    Ok(())
}
