//! `samplekit theory`: the sampling-theory lab of the core, printed, as JSON, or plotted.

use crate::json::Json;
use crate::plot::{self, Series};
use clap::Args;
use samplekit::filter::{self, Filter};
use samplekit::theory::{self, Lab, Signal};
use std::path::{Path, PathBuf};

#[derive(Args)]
pub struct TheoryArgs {
    /// Signal: sine, chirp (0 to F Hz over the second) or square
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
    /// Draw the signal, samples and reconstruction to FILE.png and the spectra to FILE-spectrum.png
    #[arg(long)]
    pub plot: Option<PathBuf>,
    #[arg(long)]
    pub json: bool,
}

pub fn theory(a: TheoryArgs) -> Result<(), String> {
    let signal = Signal::parse(&a.signal).map_err(|e| e.to_string())?;
    let info = filter::filter_info(&a.filter).map_err(|e| e.to_string())?;
    let options = crate::analyze::parse_options(
        &format!("filter '{}'", info.name),
        info.options,
        &a.filter_opts,
    )?;
    let filter = Filter::new(info.name, &options).map_err(|e| e.to_string())?;
    if let Some(p) = &a.plot {
        if p.extension()
            .and_then(|e| e.to_str())
            .map(|e| e.to_ascii_lowercase())
            .as_deref()
            != Some("png")
        {
            return Err(format!("--plot {} must end in .png", p.display()));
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
    let r = theory::run(&lab).map_err(|e| e.to_string())?;
    let nyquist = a.rate as f64 / 2.0;
    if let Some(p) = &a.plot {
        plot_lab(p, &a.signal, &lab, &r)?;
    }
    if a.json {
        let out = Json::obj(vec![
            ("signal", Json::Str(a.signal.clone())),
            ("frequency", Json::Num(a.frequency)),
            ("rate", Json::Int(a.rate as i128)),
            ("nyquist", Json::Num(nyquist)),
            ("aliased", Json::Bool(a.frequency > nyquist)),
            ("filter", Json::Str(lab.filter.name().into())),
            ("jitter", Json::Bool(a.jitter)),
            ("expected_alias", Json::Num(r.expected_alias)),
            ("dominant_frequency", Json::Num(r.dominant_frequency)),
            ("rmse", Json::Num(r.rmse)),
            ("rmse_bandlimited", Json::Num(r.rmse_bandlimited)),
            ("alias_power_fraction", Json::Num(r.alias_power_fraction)),
        ]);
        crate::say(&(out.render() + "\n"));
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

/// The lab's two figures: the signal, samples and reconstruction over a few periods at `path`,
/// the spectra at `path` with `-spectrum` before the extension.
pub fn plot_lab(path: &Path, signal: &str, lab: &Lab, r: &theory::LabResult) -> Result<(), String> {
    let stem = path
        .file_stem()
        .and_then(|s| s.to_str())
        .unwrap_or("theory");
    let spectrum_path = path.with_file_name(format!("{stem}-spectrum.png"));
    let nyquist = lab.rate as f64 / 2.0;
    // four periods of the signal (at least four samples), or the whole second
    let window = (4.0 / lab.frequency).max(4.0 / lab.rate as f64).min(1.0);
    let within = |t: &[f64], v: &[f64]| -> Vec<(f64, f64)> {
        t.iter()
            .zip(v)
            .filter(|(t, _)| **t <= window)
            .map(|(t, v)| (*t, *v))
            .collect()
    };
    let series = vec![
        Series {
            name: "signal".into(),
            points: within(&r.dense_t, &r.original),
        },
        Series {
            name: format!("reconstruction ({})", lab.filter.name()),
            points: within(&r.dense_t, &r.reconstructed),
        },
        Series {
            name: "samples".into(),
            points: within(&r.sample_t, &r.sample_v),
        },
    ];
    let title = format!(
        "{signal} {} Hz sampled at {} Hz{}: reconstructs to {} Hz",
        lab.frequency,
        lab.rate,
        if lab.jitter { " (jittered)" } else { "" },
        r.dominant_frequency
    );
    plot::lines(path, &title, "t (s)", "value", &series, false)?;
    let recon: Vec<(f64, f64)> = r
        .recon_spectrum
        .iter()
        .enumerate()
        .map(|(i, v)| (i as f64, *v))
        .collect();
    let spec = vec![
        Series {
            name: "|S(nu)| of the samples (replicas every R)".into(),
            points: r
                .spectrum_freq
                .iter()
                .copied()
                .zip(r.spectrum.iter().copied())
                .collect(),
        },
        Series {
            name: "amplitude spectrum of the reconstruction".into(),
            points: recon,
        },
    ];
    plot::lines(
        &spectrum_path,
        &format!("spectra (Nyquist {nyquist} Hz)"),
        "frequency (Hz)",
        "amplitude",
        &spec,
        false,
    )
}
