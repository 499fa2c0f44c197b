//! `samplekit theory`: the sampling-theory lab of the core, printed, as JSON, or plotted.

use crate::error::CliError;
use crate::figure::{Axis, Chart, Mark};
use crate::json::{self, Json};
use crate::plot;
use clap::Args;
use samplekit::filter::{self, Filter};
use samplekit::theory::{self, Lab, Signal};
use std::path::{Path, PathBuf};

#[derive(Args)]
pub struct TheoryArgs {
    /// Signal: sine, chirp (0 to F Hz over the second), square, or zoneplate (2D: cos 2πF|x − c|²
    /// on the unit square, sampled on an R×R lattice)
    #[arg(long, default_value = "sine")]
    pub signal: String,
    /// Signal frequency F in Hz
    #[arg(long, default_value_t = 40.0)]
    pub frequency: f64,
    /// Sampling rate R in samples per second (Nyquist: R/2)
    #[arg(long, default_value_t = 64)]
    pub rate: u32,
    /// Reconstruction filter (sinc: the ideal one)
    #[arg(long, default_value = "sinc")]
    pub filter: String,
    /// Filter option KEY=VALUE (repeatable)
    #[arg(long = "filter-opt", value_name = "KEY=VALUE")]
    pub filter_opts: Vec<String>,
    /// Jitter each sample inside its interval
    #[arg(long)]
    pub jitter: bool,
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Draw the signal, samples and reconstruction to FILE (.png or .svg) and the spectra to
    /// FILE-spectrum (the same extension; the 2D lab: .png only)
    #[arg(long)]
    pub plot: Option<PathBuf>,
    #[arg(long)]
    pub json: bool,
}

pub fn theory(a: TheoryArgs) -> Result<(), CliError> {
    let signal = Signal::parse(&a.signal)?;
    let info = filter::filter_info(&a.filter)?;
    let options = crate::analyze::parse_options(
        &format!("filter '{}'", info.name),
        info.options,
        &a.filter_opts,
    )?;
    let filter = Filter::new(info.name, &options)?;
    if let Some(p) = &a.plot {
        if p.extension()
            .and_then(|e| e.to_str())
            .map(|e| e.to_ascii_lowercase())
            .as_deref()
            .is_none_or(|e| e != "png" && e != "svg")
        {
            return Err(format!("--plot {} must end in .png or .svg", p.display()).into());
        }
        if signal == Signal::ZonePlate
            && p.extension().is_some_and(|e| e.eq_ignore_ascii_case("svg"))
        {
            return Err(format!(
                "--plot {}: the 2D lab draws images; its plot must end in .png",
                p.display()
            )
            .into());
        }
    }
    let lab = Lab {
        signal,
        frequency: a.frequency,
        rate: a.rate,
        filter,
        jitter: a.jitter,
        seed: a.seed,
    };
    if signal == Signal::ZonePlate {
        return zone_plate(&a, &lab);
    }
    let r = theory::run(&lab)?;
    let nyquist = a.rate as f64 / 2.0;
    if let Some(p) = &a.plot {
        plot_lab(p, &a.signal, &lab, &r)?;
    }
    if a.json {
        let out = json::obj(vec![
            ("signal", json::text(a.signal.clone())),
            ("frequency", json::num(a.frequency)),
            ("rate", json::int(a.rate)),
            ("nyquist", json::num(nyquist)),
            ("aliased", Json::Bool(a.frequency > nyquist)),
            ("filter", json::text(lab.filter.name().into())),
            ("jitter", Json::Bool(a.jitter)),
            ("expected_alias", json::num(r.expected_alias)),
            ("dominant_frequency", json::num(r.dominant_frequency)),
            ("rmse", json::num(r.rmse)),
            ("rmse_bandlimited", json::num(r.rmse_bandlimited)),
            ("alias_power_fraction", json::num(r.alias_power_fraction)),
        ]);
        crate::say(&(json::render(&out) + "\n"));
    } else {
        crate::say(&format!(
            "{} {} Hz sampled at {} Hz{} (Nyquist {nyquist} Hz), {} reconstruction: dominant {} Hz (theory: {} Hz); RMS error {:.4} against the signal, {:.4} against its band-limited version\n",
            a.signal,
            a.frequency,
            a.rate,
            if a.jitter { ", jittered" } else { "" },
            lab.filter.name(),
            r.dominant_frequency,
            r.expected_alias,
            r.rmse,
            r.rmse_bandlimited
        ));
    }
    Ok(())
}

/// The time window the lab's first figure shows: around the Nyquist crossing t = R/(2F) for
/// the chirp (where aliasing starts), else four periods of the slower of the signal and its
/// alias (at least four samples, at most the whole second).
pub fn lab_window(lab: &Lab, r: &theory::LabResult) -> (f64, f64) {
    let rate = lab.rate as f64;
    if lab.signal == Signal::Chirp {
        let crossing = rate / (2.0 * lab.frequency);
        if crossing < 1.0 {
            let lo = (crossing - 0.2).max(0.0);
            return (lo, (lo + 0.4).min(1.0));
        }
        return (0.0, 1.0);
    }
    let slow = if r.dominant_frequency > 0.0 {
        lab.frequency.min(r.dominant_frequency)
    } else {
        lab.frequency
    };
    (0.0, (4.0 / slow).max(4.0 / rate).min(1.0))
}

/// The case's name: "sine 40 Hz at R = 64 Hz, jittered, sinc".
pub fn lab_case(signal: &str, lab: &Lab) -> String {
    format!(
        "{signal} {} Hz at R = {} Hz{}, {}",
        lab.frequency,
        lab.rate,
        if lab.jitter { ", jittered" } else { "" },
        lab.filter.name()
    )
}

/// The lab's two charts: the signal, its samples (dots) and the reconstruction over
/// [`lab_window`]; the amplitude spectra of the samples (the replicas, ±2R) and of the
/// reconstruction, with the Nyquist limits marked.
pub fn lab_charts(signal: &str, lab: &Lab, r: &theory::LabResult) -> (Chart, Chart) {
    let (t0, t1) = lab_window(lab, r);
    let within = |t: &[f64], v: &[f64]| -> Vec<(f64, f64)> {
        t.iter()
            .zip(v)
            .filter(|(t, _)| **t >= t0 && **t <= t1)
            .map(|(t, v)| (*t, *v))
            .collect()
    };
    let case = lab_case(signal, lab);
    let nyquist = lab.rate as f64 / 2.0;
    let signal_chart = Chart::new(
        &format!("{case}: reconstructs to {} Hz", r.dominant_frequency),
        Axis::linear("t (s)").range(t0, t1),
        Axis::linear("value"),
    )
    .size(470.0, 200.0)
    .legend_below()
    .mark(Mark::Line {
        name: "signal".into(),
        points: within(&r.dense_t, &r.original),
        dashed: false,
        hover: false,
    })
    .mark(Mark::Line {
        name: format!("reconstruction ({})", lab.filter.name()),
        points: within(&r.dense_t, &r.reconstructed),
        dashed: false,
        hover: false,
    })
    .mark(Mark::Dots {
        name: "samples".into(),
        points: within(&r.sample_t, &r.sample_v),
        radius: 3.0,
    });
    let two_r = 2.0 * lab.rate as f64;
    let spectrum_chart = Chart::new(
        &format!("spectra: {case}"),
        Axis::linear("frequency (Hz)").range(-two_r, two_r),
        Axis::linear("amplitude"),
    )
    .size(470.0, 200.0)
    .legend_below()
    .mark(Mark::Line {
        name: "|S(ν)| of the samples (replicas every R)".into(),
        points: r
            .spectrum_freq
            .iter()
            .copied()
            .zip(r.spectrum.iter().copied())
            .collect(),
        dashed: false,
        hover: false,
    })
    .mark(Mark::Line {
        name: "amplitude spectrum of the reconstruction".into(),
        points: r
            .recon_spectrum
            .iter()
            .enumerate()
            .map(|(i, v)| (i as f64, *v))
            .collect(),
        dashed: false,
        hover: true,
    })
    .mark(Mark::VRule {
        x: -nyquist,
        label: "−R/2".into(),
    })
    .mark(Mark::VRule {
        x: nyquist,
        label: "R/2".into(),
    });
    (signal_chart, spectrum_chart)
}

/// The lab's two figures at `path` (.svg or .png) and `path` with `-spectrum` before the
/// extension: see [`lab_charts`].
pub fn plot_lab(
    path: &Path,
    signal: &str,
    lab: &Lab,
    r: &theory::LabResult,
) -> Result<(), CliError> {
    let stem = path
        .file_stem()
        .and_then(|s| s.to_str())
        .unwrap_or("theory");
    let ext = path.extension().and_then(|e| e.to_str()).unwrap_or("png");
    let spectrum_path = path.with_file_name(format!("{stem}-spectrum.{ext}"));
    let (a, b) = lab_charts(signal, lab, r);
    for (p, c) in [(path, a), (spectrum_path.as_path(), b)] {
        if ext.eq_ignore_ascii_case("svg") {
            crate::figure::write_svg(p, &c)?;
        } else {
            plot::chart_png(p, &c)?;
        }
    }
    Ok(())
}

fn opt_num(v: Option<f64>) -> Json {
    v.map_or(Json::Null, json::num)
}

/// The 2D lab: text or JSON, and the images (original | reconstruction | |error|) and spectra
/// (original | samples: the replicas) when plotting.
fn zone_plate(a: &TheoryArgs, lab: &Lab) -> Result<(), CliError> {
    let r = theory::run_2d(lab)?;
    if let Some(p) = &a.plot {
        plot_lab_2d(p, &r)?;
    }
    let nyquist = a.rate as f64 / 2.0;
    if a.json {
        let centres = r
            .phantom_centres
            .iter()
            .map(|c| Json::Array(vec![json::num(c[0]), json::num(c[1])]))
            .collect();
        let out = json::obj(vec![
            ("signal", json::text("zoneplate".into())),
            ("frequency", json::num(a.frequency)),
            ("rate", json::int(a.rate)),
            ("nyquist", json::num(nyquist)),
            ("aliased", Json::Bool(a.frequency > nyquist)),
            ("filter", json::text(lab.filter.name().into())),
            ("jitter", Json::Bool(a.jitter)),
            ("nyquist_radius", json::num(r.nyquist_radius)),
            ("phantom_centres", Json::Array(centres)),
            ("rmse", json::num(r.rmse)),
            ("rmse_alias_free", opt_num(r.rmse_alias_free)),
            ("rmse_aliased", opt_num(r.rmse_aliased)),
            ("phantom_correlation", opt_num(r.phantom_correlation)),
        ]);
        crate::say(&(json::render(&out) + "\n"));
    } else {
        let fmt = |v: Option<f64>| v.map_or("-".to_string(), |v| format!("{v:.4}"));
        crate::say(&format!(
            "zone plate, {} cycles/unit at the edges, sampled {}×{}{} (Nyquist {nyquist}), {} reconstruction: alias-free within {:.4} of the centre; {} phantom centres; RMS error {:.4} ({} alias-free, {} aliased); correlation with the first phantom {}\n",
            a.frequency,
            a.rate,
            a.rate,
            if a.jitter { ", jittered" } else { "" },
            lab.filter.name(),
            r.nyquist_radius,
            r.phantom_centres.len(),
            r.rmse,
            fmt(r.rmse_alias_free),
            fmt(r.rmse_aliased),
            fmt(r.phantom_correlation)
        ));
    }
    Ok(())
}

/// |reconstruction − original| of the 2D lab on its dense grid.
pub fn abs_error(r: &theory::Lab2dResult) -> Vec<f64> {
    r.reconstructed
        .iter()
        .zip(&r.original)
        .map(|(a, b)| (a - b).abs())
        .collect()
}

/// The 2D lab's figures: `path` (original | reconstruction | |error| × 2) and `path` with
/// `-spectrum` (log |DFT| of the original and of the samples over [−R, R)²).
pub fn plot_lab_2d(path: &Path, r: &theory::Lab2dResult) -> Result<(), CliError> {
    let stem = path
        .file_stem()
        .and_then(|s| s.to_str())
        .unwrap_or("theory");
    let spectrum_path = path.with_file_name(format!("{stem}-spectrum.png"));
    let flip = crate::figure::flip_rows;
    let m = r.dense;
    let err = abs_error(r);
    let (o, rec, e) = (
        flip(&r.original, m),
        flip(&r.reconstructed, m),
        flip(&err, m),
    );
    fn grey(values: &[f64], side: usize, lo: f64, hi: f64) -> plot::Panel<'_> {
        plot::Panel {
            values,
            side,
            lo,
            hi,
            log: false,
            colour: false,
        }
    }
    plot::panels(
        path,
        &[
            grey(&o, m, -1.0, 1.0),
            grey(&rec, m, -1.0, 1.0),
            grey(&e, m, 0.0, 1.0),
        ],
        384,
    )?;
    let side = 2 * r.rate;
    let (s1, s2) = (flip(&r.spectrum, side), flip(&r.sample_spectrum, side));
    let spec = |values| plot::Panel {
        values,
        side,
        lo: -6.0,
        hi: -1.0,
        log: true,
        colour: true,
    };
    plot::panels(&spectrum_path, &[spec(&s1[..]), spec(&s2[..])], 384)
}
