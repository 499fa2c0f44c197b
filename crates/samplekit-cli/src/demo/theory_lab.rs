//! The report's sampling-theory lab: the 1D cases, the zone plate at 1 spp, the 2D lab. Every
//! case has its figures and a sentence on what theory predicts and what the figure shows.

use super::renders::write_gray;
use super::*;
use crate::error::CliError;
use crate::figure::{Axis, Chart, ColourBar, Ramp, Raster};
use samplekit::theory::LabResult;

/// What theory predicts for the 1D case and what its figures show, in one or two sentences.
fn explain(c: &TheoryCase, lab: &Lab, r: &LabResult, sinc_rmse: Option<f64>) -> String {
    let (f, rate) = (c.frequency, c.rate as f64);
    let nyq = rate / 2.0;
    let dom = r.dominant_frequency;
    match c.signal {
        Signal::Sine if c.jitter => {
            let (measured, predicted) = theory::jitter_noise(c.frequency, c.rate, r);
            let fate = if f > nyq {
                format!("no coherent alias is left at {} Hz (the spectrum has no peak there), and the {f} Hz signal is above the filter's cut-off. The reconstruction's strongest frequency, {dom} Hz, is the largest bin of that noise for this seed, not an alias (it moves with the seed)", r.expected_alias)
            } else {
                format!("the {f} Hz sine comes back at {dom} Hz, over that noise")
            };
            format!("Theory: jitter uniform within each 1/R interval multiplies the replica at f − kR by sinc(πk), which is 0 for every k ≠ 0: the replicas cancel in expectation and leave noise spread over all frequencies, of RMS amplitude √((½ − ¼ sinc²(π(f ∓ ν)/R))/n) ≈ {predicted:.3} per frequency below R/2. Measured: {measured:.3}; {fate}.")
        }
        Signal::Sine if f > nyq => format!("Theory: sampling at R = {rate} Hz repeats the spectrum every R; the replica of the {f} Hz sine at R − f falls inside ±R/2, so any reconstruction returns a sine at |f − R·round(f/R)| = {} Hz. Measured: the reconstruction's strongest frequency is {dom} Hz, with {:.0}% of its power within 1 Hz of the alias.", r.expected_alias, 100.0 * r.alias_power_fraction),
        Signal::Sine if c.filter == "sinc" => format!("Theory: below Nyquist ({f} < {nyq} Hz) the replicas at f ± kR stay outside ±R/2, so the ideal low-pass (sinc) returns the sine itself. Measured: {dom} Hz, RMS error {:.2e} (rounding and the finite window).", r.rmse),
        Signal::Sine => {
            let against = sinc_rmse.map_or(String::new(), |s| format!(" against the ideal filter's {s:.2e}"));
            format!("Theory: {} is not an ideal low-pass: its spectrum falls below 1 inside ±R/2 (blur) and is not 0 at the replicas R ± f (post-aliasing), so the {f} Hz sine comes back at {dom} Hz with an error. Measured: RMS error {:.4}{against}.", lab.filter.name(), r.rmse)
        }
        Signal::Square => {
            let folds: Vec<String> = theory::folded_harmonics(c.frequency, c.rate)
                .iter()
                .map(|(h, a)| format!("{h} → {a} Hz"))
                .collect();
            format!("Theory: a square wave of {f} Hz has odd harmonics kf of amplitude 4/(πk); those above R/2 fold back into the baseband ({}, …) among the true harmonics, so the reconstruction of its samples carries these aliases and rings at the edges (Gibbs). Measured: strongest {dom} Hz (the fundamental), RMS error {:.4} against the square wave, {:.4} against its band-limited version.", folds.join(", "), r.rmse, r.rmse_bandlimited)
        }
        Signal::Chirp => {
            let crossing = rate / (2.0 * f);
            format!("Theory: the chirp sin(πFt²) has instantaneous frequency Ft, sweeping 0 to {f} Hz; it passes R/2 at t = R/(2F) = {crossing:.2} s. Before that the samples determine it; after it the reconstruction follows the folded frequency R − Ft, which falls while the true one rises. The figure shows the window around the crossing. Measured: RMS error {:.4} over the second ({:.4} against the band-limited chirp).", r.rmse, r.rmse_bandlimited)
        }
        Signal::ZonePlate => String::new(),
    }
}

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
    let mut rows = Vec::new();
    let mut cases = Vec::new();
    let mut out = Vec::new();
    let one_d: Vec<&TheoryCase> = plan
        .cases
        .iter()
        .filter(|c| c.signal != Signal::ZonePlate)
        .collect();
    for (k, c) in one_d.iter().enumerate() {
        let lab = lab_of(c, seed)?;
        let name = c.signal.name();
        let r = theory::run(&lab)?;
        let theory_hz = if c.jitter && c.frequency > c.rate as f64 / 2.0 {
            "none: noise".to_string()
        } else if c.signal == Signal::Chirp {
            "a sweep".to_string()
        } else {
            format!("{}", r.expected_alias)
        };
        rows.push(minijinja::context! {
            k => k,
            signal => name,
            f => c.frequency.to_string(),
            rate => c.rate,
            filter => &c.filter,
            jitter => c.jitter.to_string(),
            dominant => r.dominant_frequency.to_string(),
            theory => theory_hz,
            rmse => format!("{:.4}", r.rmse),
            alias => format!("{:.3}", r.alias_power_fraction),
        });
        let sinc_rmse = if c.filter != "sinc" && c.signal == Signal::Sine && !c.jitter {
            let mut ideal = lab.clone();
            ideal.filter = Filter::new("sinc", &Options::new())?;
            Some(theory::run(&ideal)?.rmse)
        } else {
            None
        };
        let (a, b) = crate::theory::lab_charts(name, &lab, &r);
        cases.push(minijinja::context! {
            k => k,
            title => crate::theory::lab_case(name, &lab),
            explanation => explain(c, &lab, &r, sinc_rmse),
            figures => [a.svg(false), b.svg(false)],
        });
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
    let one_spp = if plan.one_spp {
        Some(one_spp_zone_plates(dir, &pb)?)
    } else {
        None
    };
    let two_d: Vec<&TheoryCase> = plan
        .cases
        .iter()
        .filter(|c| c.signal == Signal::ZonePlate)
        .collect();
    let (section_2d, json_2d) = if two_d.is_empty() {
        (None, Vec::new())
    } else {
        let (section, json_2d) = lab_2d(dir, &two_d, seed, &pb)?;
        (Some(section), json_2d)
    };
    page.html += &crate::templates::render(
        "theory.html",
        minijinja::context! { rows => rows, cases => cases, one_spp => one_spp, two_d => section_2d },
    )?;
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

/// An image-valued chart of the 2D lab: `values` (y up) written to `png`, shown at `scale`×
/// over the unit square or, for spectra, over [−R, R)² cycles per unit.
#[allow(clippy::too_many_arguments)]
fn panel(
    dir: &Path,
    png: &str,
    title: &str,
    values: &[f64],
    side: usize,
    range: (f64, f64),
    bar: Option<ColourBar>,
    spectrum: bool,
) -> Result<String, CliError> {
    let (lo, hi, log, ramp) = match &bar {
        Some(b) => (b.lo, b.hi, b.log, b.ramp),
        None => (-1.0, 1.0, false, Ramp::Grey),
    };
    crate::figure::raster(
        &dir.join(png),
        &crate::figure::flip_rows(values, side),
        side,
        side,
        lo,
        hi,
        log,
        ramp,
    )?;
    let (x, y) = if spectrum {
        ("fx (cycles per unit)", "fy (cycles per unit)")
    } else {
        ("x", "y")
    };
    let chart = Chart::new(
        title,
        Axis::linear(x).range(range.0, range.1),
        Axis::linear(y).range(range.0, range.1),
    )
    .raster(Raster {
        href: png.into(),
        cols: side,
        rows: side,
        scale: (256 / side).max(1),
        bar,
    });
    Ok(chart.svg(false))
}

/// A 2R×2R spectrum of the 2D lab over [−R, R)² cycles per unit, log₁₀ |DFT| from −6 to −1.
fn spectrum_panel(
    dir: &Path,
    png: &str,
    title: &str,
    values: &[f64],
    rate: usize,
) -> Result<String, CliError> {
    let bar = ColourBar {
        label: "|DFT|".into(),
        lo: -6.0,
        hi: -1.0,
        log: true,
        ramp: Ramp::Colour,
    };
    let r = rate as f64;
    panel(dir, png, title, values, 2 * rate, (-r, r), Some(bar), true)
}

/// The 2D lab's section (table, the original and its spectrum once, each case's
/// reconstruction, error and sample spectrum with its explanation) and its summary entries.
fn lab_2d(
    dir: &Path,
    two_d: &[&TheoryCase],
    seed: u64,
    pb: &Option<indicatif::ProgressBar>,
) -> Result<(minijinja::Value, Vec<Json>), CliError> {
    let mut json_2d = Vec::new();
    let mut rows = Vec::new();
    let mut cases = Vec::new();
    let mut original = Vec::new();
    let fmt = |v: Option<f64>| v.map_or("–".to_string(), |v| format!("{v:.4}"));
    let num = |v: Option<f64>| v.map_or(Json::Null, json::num);
    let mut sinc_alias_free = None;
    for (k, c) in two_d.iter().enumerate() {
        let lab = lab_of(c, seed)?;
        let r = theory::run_2d(&lab)?;
        rows.push(minijinja::context! {
            k => k,
            f => c.frequency.to_string(),
            rate => c.rate,
            filter => &c.filter,
            jitter => c.jitter.to_string(),
            radius => format!("{:.4}", r.nyquist_radius),
            rmse => format!("{:.4}", r.rmse),
            free => fmt(r.rmse_alias_free),
            aliased => fmt(r.rmse_aliased),
            phantom => fmt(r.phantom_correlation),
        });
        let m = r.dense;
        let case = format!(
            "F = {}, R = {}, {}{}",
            c.frequency,
            c.rate,
            c.filter,
            if c.jitter { ", jittered" } else { "" }
        );
        if original.is_empty() {
            original.push(panel(
                dir,
                "fig/theory-2d-original.png",
                &format!("zone plate, F = {}", c.frequency),
                &r.original,
                m,
                (0.0, 1.0),
                None,
                false,
            )?);
            original.push(spectrum_panel(
                dir,
                "fig/theory-2d-original-spectrum.png",
                "spectrum of the zone plate",
                &r.spectrum,
                r.rate,
            )?);
        }
        if c.filter == "sinc" && !c.jitter {
            sinc_alias_free = r.rmse_alias_free;
        }
        let explanation = explanation_2d(c, &r, sinc_alias_free);
        let figures = case_panels(dir, k, &case, &r)?;
        cases.push(minijinja::context! {
            k => k,
            title => &case,
            explanation => explanation,
            figures => figures,
        });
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
    let section = minijinja::context! {
        rows => rows,
        frequency => two_d[0].frequency.to_string(),
        original => original,
        cases => cases,
    };
    Ok((section, json_2d))
}

/// What a 2D case shows: on a jittered lattice the noise that replaces the phantoms, on a
/// regular one the alias-free disk and the phantom zone plates outside it (and, for a filter
/// other than sinc, its blur against sinc's error inside).
fn explanation_2d(c: &TheoryCase, r: &theory::Lab2dResult, sinc_alias_free: Option<f64>) -> String {
    let fmt = |v: Option<f64>| v.map_or("–".to_string(), |v| format!("{v:.4}"));
    if c.jitter {
        format!("Jittered lattice: the samples no longer match a phantom zone plate, so outside the alias-free square the error is noise (RMS {}) and the correlation with the first phantom falls to {}; the sample spectrum's replicas turn into a noise floor.", fmt(r.rmse_aliased), fmt(r.phantom_correlation))
    } else {
        let blur = match (c.filter.as_str(), sinc_alias_free, r.rmse_alias_free) {
            ("sinc", _, _) => String::new(),
            (_, Some(s), Some(v)) => format!(" The {} filter is not an ideal low-pass: inside the square it blurs (RMS {v:.4} against sinc's {s:.4}).", c.filter),
            _ => String::new(),
        };
        format!("Regular lattice: inside R/(4F) = {:.3} of the centre the local frequency is below R/2 and the rings are reconstructed (RMS {}); outside it the samples are exactly those of phantom zone plates centred at c + Rk/(2F), whose rings the reconstruction shows (correlation with the first phantom {}).{blur}", r.nyquist_radius, fmt(r.rmse_alias_free), fmt(r.phantom_correlation))
    }
}

/// A 2D case's three panels: its reconstruction, |error| and the samples' spectrum.
fn case_panels(
    dir: &Path,
    k: usize,
    case: &str,
    r: &theory::Lab2dResult,
) -> Result<[String; 3], CliError> {
    let m = r.dense;
    let err = crate::theory::abs_error(r);
    let reconstruction = panel(
        dir,
        &format!("fig/theory-2d-{k}.png"),
        &format!("{case}: reconstruction"),
        &r.reconstructed,
        m,
        (0.0, 1.0),
        None,
        false,
    )?;
    let err_bar = ColourBar {
        label: "|error|".into(),
        lo: 0.0,
        hi: 1.0,
        log: false,
        ramp: Ramp::Colour,
    };
    let error = panel(
        dir,
        &format!("fig/theory-2d-{k}-error.png"),
        &format!("{case}: |error|"),
        &err,
        m,
        (0.0, 1.0),
        Some(err_bar),
        false,
    )?;
    let spectrum = spectrum_panel(
        dir,
        &format!("fig/theory-2d-{k}-spectrum.png"),
        &format!("{case}: samples' spectrum"),
        &r.sample_spectrum,
        r.rate,
    )?;
    Ok([reconstruction, error, spectrum])
}

/// The zone plate at 1 spp on the pixel grid, regular (pixel centres) and jittered.
pub(super) fn one_spp_zone_plates(
    dir: &Path,
    pb: &Option<indicatif::ProgressBar>,
) -> Result<Vec<minijinja::Value>, CliError> {
    let size = [256u32, 256];
    let scene = Scene::new("zoneplate", &Options::new(), size)?;
    let mut shown = Vec::new();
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
        shown.push(
            minijinja::context! { src => path, w => img.width, h => img.height, label => label },
        );
        tick(pb);
    }
    Ok(shown)
}
