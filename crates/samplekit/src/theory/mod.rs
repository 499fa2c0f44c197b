//! The sampling-theory lab (pbrt 4th ed., §8.1): a periodic 1D signal on [0, T) with T = 1 s
//! is multiplied by a shah comb of rate R (samples at t_k = k/R, or jittered to
//! (k + u_k)/R), whose spectrum is the signal's spectrum repeated at every multiple of R; a
//! component at f above the Nyquist rate R/2 overlaps a replica and comes back at the alias
//! |f − R·round(f/R)|. Reconstruction convolves the samples with a filter (in sample units:
//! f₁((t − t_k)·R); on the regular comb the weights are normalised as the film does, jittered
//! samples are divided by ∫f₁ instead, the unbiased estimator: with one sample per interval the
//! expected sum of weights is ∫f₁, while the ratio of random sums of a filter with negative lobes
//! can blow up); jitter turns the coherent alias into noise spread over all frequencies.
//!
//! Frequencies are in Hz (cycles per T). Distances wrap around T (the signal is periodic),
//! so integer frequencies give exact spectra. With regular samples the `sinc` filter is the
//! ideal one: the periodic sinc, computed as trigonometric interpolation (the samples' DFT
//! zero-padded); other filters, and `sinc` with jitter, are cut at their radius.

use crate::error::{Error, Result};
use crate::filter::Filter;
use crate::math::hash::{hash2, to_unit};
use rustfft::{num_complex::Complex64, FftPlanner};
use std::f64::consts::PI;

mod zoneplate;
pub use zoneplate::{run_2d, zone_plate, Lab2dResult};

/// The signals of the lab.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Signal {
    /// sin 2πft.
    Sine,
    /// sin(πft²): the instantaneous frequency grows linearly from 0 to f at t = 1.
    Chirp,
    /// sign(sin 2πft): odd harmonics f, 3f, 5f, … with amplitudes 4/(πk).
    Square,
    /// The 2D zone plate cos(2πF|x − c|²) of [`run_2d`]; in 1D, its row through the centre.
    ZonePlate,
}

impl Signal {
    /// `sine`, `chirp` or `square`.
    pub fn parse(name: &str) -> Result<Signal> {
        match name {
            "sine" => Ok(Signal::Sine),
            "chirp" => Ok(Signal::Chirp),
            "square" => Ok(Signal::Square),
            "zoneplate" => Ok(Signal::ZonePlate),
            _ => Err(Error::unknown(
                "signal",
                name,
                &["sine", "chirp", "square", "zoneplate"],
            )),
        }
    }
    /// The name [`Signal::parse`] reads.
    pub fn name(self) -> &'static str {
        match self {
            Signal::Sine => "sine",
            Signal::Chirp => "chirp",
            Signal::Square => "square",
            Signal::ZonePlate => "zoneplate",
        }
    }
    /// The signal's value at t (seconds).
    pub fn eval(self, f: f64, t: f64) -> f64 {
        match self {
            Signal::Sine => (2.0 * PI * f * t).sin(),
            Signal::Chirp => (PI * f * t * t).sin(),
            Signal::ZonePlate => zone_plate(f, t, 0.5),
            Signal::Square => {
                let s = (2.0 * PI * f * t).sin();
                if s > 0.0 {
                    1.0
                } else if s < 0.0 {
                    -1.0
                } else {
                    0.0
                }
            }
        }
    }
}

/// What the lab runs.
#[derive(Debug, Clone)]
pub struct Lab {
    /// The signal sampled.
    pub signal: Signal,
    /// Signal frequency f in Hz, 0 < f ≤ 10⁵.
    pub frequency: f64,
    /// Sampling rate R in samples per second, 2..=65536.
    pub rate: u32,
    /// The reconstruction filter.
    pub filter: Filter,
    /// Each sample uniformly jittered inside its interval [k/R, (k+1)/R).
    pub jitter: bool,
    /// The seed of the jitter.
    pub seed: u64,
}

/// The lab's results: the curves for plots and the numbers.
#[derive(Debug, Clone)]
pub struct LabResult {
    /// Sample times.
    pub sample_t: Vec<f64>,
    /// Sample values.
    pub sample_v: Vec<f64>,
    /// The dense grid t_j = j/M and the original, band-limited (ideal low-pass at R/2) and
    /// reconstructed signals on it.
    pub dense_t: Vec<f64>,
    /// The signal on the dense grid.
    pub original: Vec<f64>,
    /// The signal low-passed at R/2 on the dense grid.
    pub bandlimited: Vec<f64>,
    /// The reconstruction on the dense grid.
    pub reconstructed: Vec<f64>,
    /// |S(ν)| of the samples, S(ν) = (1/n) Σ s_k e^{−2πiνt_k}, on ν ∈ [−2R, 2R]: the replicas.
    pub spectrum_freq: Vec<f64>,
    /// |S(ν)| at each of `spectrum_freq`.
    pub spectrum: Vec<f64>,
    /// Amplitude spectrum of the reconstruction at 0, 1, … Hz up to 2R (or M/2).
    pub recon_spectrum: Vec<f64>,
    /// The strongest frequency of the reconstruction (Hz) and of the original.
    pub dominant_frequency: f64,
    /// The strongest frequency of the original (Hz).
    pub original_dominant: f64,
    /// |f − R·round(f/R)|: where theory puts the signal's fundamental after sampling.
    pub expected_alias: f64,
    /// RMS of reconstruction − original, and of reconstruction − band-limited original.
    pub rmse: f64,
    /// RMS of reconstruction − band-limited original.
    pub rmse_bandlimited: f64,
    /// Fraction of the reconstruction's power (mean removed) within ±1 Hz of the expected alias.
    pub alias_power_fraction: f64,
}

/// The trigonometric interpolation of n regular samples on M dense points: the samples' DFT
/// zero-padded to M bins (the Nyquist bin split between ±R/2), transformed back.
fn trigonometric_interpolation(
    sample_v: &[f64],
    m: usize,
    planner: &mut FftPlanner<f64>,
) -> Vec<f64> {
    let n = sample_v.len();
    let ifft = planner.plan_fft_inverse(m);
    let mut small: Vec<Complex64> = sample_v.iter().map(|&v| Complex64::new(v, 0.0)).collect();
    planner.plan_fft_forward(n).process(&mut small);
    let mut big = vec![Complex64::new(0.0, 0.0); m];
    for (b, c) in small.iter().enumerate() {
        let signed = if b <= n / 2 {
            b as i64
        } else {
            b as i64 - n as i64
        };
        if n.is_multiple_of(2) && b == n / 2 {
            // the Nyquist bin is shared between +R/2 and −R/2
            big[n / 2] += c * 0.5;
            big[m - n / 2] += c * 0.5;
        } else {
            big[signed.rem_euclid(m as i64) as usize] = *c;
        }
    }
    ifft.process(&mut big);
    big.iter().map(|c| c.re / n as f64).collect()
}

/// The filtered reconstruction at the dense times: normalised (regular) or ∫f-divided
/// (jittered) weights of the samples within the filter's radius, wrapping around the period.
fn filtered(lab: &Lab, dense_t: &[f64], sample_t: &[f64], sample_v: &[f64]) -> Vec<f64> {
    let n = sample_t.len();
    let rate = n as f64;
    let reach = lab.filter.radius().ceil() as i64 + 1;
    dense_t
        .iter()
        .map(|&t| {
            let centre = (t * rate).floor() as i64;
            let (mut num, mut den) = (0.0, 0.0);
            for k in centre - reach..=centre + reach {
                let kk = k.rem_euclid(n as i64) as usize;
                // the sample's time, unwrapped next to t
                let tk = sample_t[kk] + (k - kk as i64) as f64 / rate;
                let w = lab.filter.evaluate_1d((t - tk) * rate);
                num += w * sample_v[kk];
                den += w;
            }
            reconstruct(num, den, lab.jitter, lab.filter.integral_1d())
        })
        .collect()
}

/// The samples' DTFT magnitude |Σ v e^(−2πiνt)| / n on 32·n (at most 4096) + 1 frequencies
/// over [−2R, 2R].
fn sample_spectrum(sample_t: &[f64], sample_v: &[f64], rate: f64) -> (Vec<f64>, Vec<f64>) {
    let n = sample_t.len();
    let points = (32 * n).min(4096) + 1;
    let spectrum_freq: Vec<f64> = (0..points)
        .map(|i| -2.0 * rate + 4.0 * rate * i as f64 / (points - 1) as f64)
        .collect();
    let spectrum: Vec<f64> = spectrum_freq
        .iter()
        .map(|&nu| {
            let (mut re, mut im) = (0.0, 0.0);
            for (t, v) in sample_t.iter().zip(sample_v) {
                let ph = -2.0 * PI * nu * t;
                re += v * ph.cos();
                im += v * ph.sin();
            }
            (re * re + im * im).sqrt() / n as f64
        })
        .collect();
    (spectrum_freq, spectrum)
}

/// For a jittered sine of frequency `f` sampled at `rate` (its `result`): the RMS of the
/// sample spectrum |S(ν)| over |ν| ≤ R/2, and the RMS theory expects there from uniform
/// jitter of a unit sine, E|S(ν)|² = (½ − ¼[sinc²(π(f−ν)/R) + sinc²(π(f+ν)/R)])/n; the
/// frequencies within 2 Hz of ±f are left out. (NaN, NaN) when no frequency is left.
pub fn jitter_noise(f: f64, rate: u32, result: &LabResult) -> (f64, f64) {
    let rate = rate as f64;
    let n = result.sample_t.len().max(1) as f64;
    let (mut measured, mut predicted, mut count) = (0.0, 0.0, 0.0);
    for (&nu, &s) in result.spectrum_freq.iter().zip(&result.spectrum) {
        if nu.abs() > rate / 2.0 || (nu.abs() - f).abs() <= 2.0 {
            continue;
        }
        // sinc(π(f ∓ ν)/R) is filter::sinc((f ∓ ν)/R), the normalised sinc
        let a = crate::filter::sinc((f - nu) / rate);
        let b = crate::filter::sinc((f + nu) / rate);
        measured += s * s;
        predicted += (0.5 - 0.25 * (a * a + b * b)) / n;
        count += 1.0;
    }
    ((measured / count).sqrt(), (predicted / count).sqrt())
}

/// The first three odd harmonics k·f (up to 2R) of a square wave of frequency `f` above the
/// Nyquist limit of `rate`, each with the frequency it folds to, |kf − R·round(kf/R)|.
pub fn folded_harmonics(f: f64, rate: u32) -> Vec<(f64, f64)> {
    let rate = rate as f64;
    (0..)
        .map(|k| (2 * k + 1) as f64 * f)
        .take_while(|&h| h <= 2.0 * rate)
        .filter(|&h| h > rate / 2.0)
        .map(|h| (h, (h - rate * (h / rate).round()).abs()))
        .take(3)
        .collect()
}

/// The signal's frequency and the rate of a 1D lab, checked.
fn check_1d(lab: &Lab) -> Result<()> {
    if lab.signal == Signal::ZonePlate {
        return Err(Error::invalid(
            "signal",
            "the zone plate is a 2D signal: use run_2d",
        ));
    }
    let f = lab.frequency;
    if !(f > 0.0 && f <= 1e5) {
        return Err(Error::range("frequency", f, "0 < frequency <= 100000 Hz"));
    }
    if !(2..=65536).contains(&lab.rate) {
        return Err(Error::range(
            "rate",
            lab.rate,
            "2..=65536 samples per second",
        ));
    }
    Ok(())
}

/// The lab's sample times in [0, 1): k/R, or (k + u_k)/R with u_k from the seed when jittered.
fn sample_times(lab: &Lab) -> Vec<f64> {
    let n = lab.rate as usize;
    let rate = n as f64;
    (0..n)
        .map(|k| {
            let u = if lab.jitter {
                to_unit(hash2(lab.seed, k as u64))
            } else {
                0.0
            };
            (k as f64 + u) / rate
        })
        .collect()
}

/// `original` with every frequency above `rate`/2 removed (its mean kept): the ideal
/// band-limited signal a reconstruction at that rate can reach.
fn band_limited(
    original: &[f64],
    rate: f64,
    spectrum_of: impl Fn(&[f64]) -> Vec<Complex64>,
    ifft: &dyn rustfft::Fft<f64>,
) -> Vec<f64> {
    let m = original.len();
    let mut spec = spectrum_of(original);
    let mean = original.iter().sum::<f64>() / m as f64;
    for (b, c) in spec.iter_mut().enumerate() {
        let freq = if b <= m / 2 { b as f64 } else { (m - b) as f64 };
        if freq > rate / 2.0 {
            *c = Complex64::new(0.0, 0.0);
        }
    }
    ifft.process(&mut spec);
    spec.iter().map(|c| c.re / m as f64 + mean).collect()
}

/// Runs the lab.
pub fn run(lab: &Lab) -> Result<LabResult> {
    check_1d(lab)?;
    let f = lab.frequency;
    let n = lab.rate as usize;
    let rate = n as f64;
    // dense enough for the signal's harmonics and the reconstruction filter
    let m = (8 * n)
        .max((32.0 * f).ceil() as usize)
        .max(4096)
        .next_power_of_two();
    let sample_t = sample_times(lab);
    let sample_v: Vec<f64> = sample_t.iter().map(|&t| lab.signal.eval(f, t)).collect();
    let dense_t: Vec<f64> = (0..m).map(|j| j as f64 / m as f64).collect();
    let original: Vec<f64> = dense_t.iter().map(|&t| lab.signal.eval(f, t)).collect();
    let mut planner = FftPlanner::<f64>::new();
    let fft = planner.plan_fft_forward(m);
    let ifft = planner.plan_fft_inverse(m);
    // reconstruction: normalised filter weights of the samples within the radius (wrapping);
    // the ideal `sinc` of regular samples is the periodic sinc, i.e. trigonometric
    // interpolation (the samples' DFT zero-padded to M bins)
    let ideal = lab.filter.name() == "sinc" && !lab.jitter;
    let reconstructed: Vec<f64> = if ideal {
        trigonometric_interpolation(&sample_v, m, &mut planner)
    } else {
        filtered(lab, &dense_t, &sample_t, &sample_v)
    };
    let spectrum_of = |v: &[f64]| -> Vec<Complex64> {
        let mean = v.iter().sum::<f64>() / v.len() as f64;
        let mut buf: Vec<Complex64> = v.iter().map(|&x| Complex64::new(x - mean, 0.0)).collect();
        fft.process(&mut buf);
        buf
    };
    let bandlimited = band_limited(&original, rate, spectrum_of, ifft.as_ref());
    let rs = spectrum_of(&reconstructed);
    let top = (2 * n).min(m / 2);
    let recon_spectrum: Vec<f64> = rs[..=top]
        .iter()
        .map(|c| c.norm() * 2.0 / m as f64)
        .collect();
    let peak = |s: &[Complex64]| -> f64 {
        (1..=m / 2)
            .max_by(|&a, &b| s[a].norm().total_cmp(&s[b].norm()))
            .unwrap_or(0) as f64
    };
    let dominant_frequency = peak(&rs);
    let original_dominant = peak(&spectrum_of(&original));
    let expected_alias = (f - rate * (f / rate).round()).abs();
    let total: f64 = rs[1..m].iter().map(|c| c.norm_sqr()).sum();
    let near: f64 = (1..m)
        .filter(|&b| {
            let freq = if b <= m / 2 { b as f64 } else { (m - b) as f64 };
            (freq - expected_alias).abs() <= 1.0
        })
        .map(|b| rs[b].norm_sqr())
        .sum();
    let rms = |a: &[f64], b: &[f64]| {
        (a.iter().zip(b).map(|(x, y)| (x - y) * (x - y)).sum::<f64>() / a.len() as f64).sqrt()
    };
    // DTFT of the samples on [−2R, 2R]
    let (spectrum_freq, spectrum) = sample_spectrum(&sample_t, &sample_v, rate);
    Ok(LabResult {
        rmse: rms(&reconstructed, &original),
        rmse_bandlimited: rms(&reconstructed, &bandlimited),
        alias_power_fraction: if total > 0.0 { near / total } else { 0.0 },
        sample_t,
        sample_v,
        dense_t,
        original,
        bandlimited,
        reconstructed,
        spectrum_freq,
        spectrum,
        recon_spectrum,
        dominant_frequency,
        original_dominant,
        expected_alias,
    })
}

/// The reconstruction at a point from Σ w·s (`num`) and Σ w (`den`): regular samples are
/// normalised by the weights, as the film does; jittered ones divided by ∫f (`integral`), the
/// unbiased estimator (the weights of random positions do not sum to a constant).
pub(crate) fn reconstruct(num: f64, den: f64, jitter: bool, integral: f64) -> f64 {
    if jitter {
        num / integral
    } else if den != 0.0 {
        num / den
    } else {
        0.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn square_wave_harmonics_fold_where_the_formula_says() {
        // 5 Hz at R = 64: harmonics 35, 45, 55 Hz fold to 29, 19, 9 Hz
        assert_eq!(
            folded_harmonics(5.0, 64),
            vec![(35.0, 29.0), (45.0, 19.0), (55.0, 9.0)]
        );
        assert!(folded_harmonics(1.0, 64)
            .iter()
            .all(|&(h, a)| h > 32.0 && a <= 32.0));
    }
    use crate::options::Options;

    fn lab(signal: Signal, f: f64, rate: u32, filter: &str, jitter: bool) -> LabResult {
        run(&Lab {
            signal,
            frequency: f,
            rate,
            filter: Filter::new(filter, &Options::new()).unwrap(),
            jitter,
            seed: 1,
        })
        .unwrap()
    }

    #[test]
    fn aliases_land_where_theory_puts_them() {
        // a 40 Hz sine sampled at 64 Hz comes back at 24 Hz
        let r = lab(Signal::Sine, 40.0, 64, "sinc", false);
        assert_eq!(r.dominant_frequency, 24.0);
        assert_eq!(r.expected_alias, 24.0);
        for (f, rate) in [
            (10.0, 64),
            (33.0, 64),
            (50.0, 64),
            (70.0, 64),
            (100.0, 64),
            (7.0, 10),
            (13.0, 16),
            (90.0, 128),
        ] {
            for filter in ["sinc", "lanczos"] {
                let r = lab(Signal::Sine, f, rate, filter, false);
                let alias = (f - rate as f64 * (f / rate as f64).round()).abs();
                assert_eq!(r.dominant_frequency, alias, "f={f} R={rate} {filter}");
            }
        }
        // below Nyquist the ideal filter gives the signal back
        let r = lab(Signal::Sine, 5.0, 64, "sinc", false);
        assert!(
            r.rmse < 1e-12 && r.rmse_bandlimited < 1e-12,
            "{} {}",
            r.rmse,
            r.rmse_bandlimited
        );
        let l = lab(Signal::Sine, 5.0, 64, "lanczos", false);
        assert!(l.rmse < 0.01, "lanczos {}", l.rmse);
        // above Nyquist the band-limited original is zero: the error is the alias itself
        let a = lab(Signal::Sine, 40.0, 64, "sinc", false);
        assert!((a.rmse_bandlimited - 0.5f64.sqrt()).abs() < 1e-9);
        // the replicas: |S| peaks at f + kR
        let at = |nu: f64| {
            let i = r
                .spectrum_freq
                .iter()
                .position(|&x| (x - nu).abs() < 1e-9)
                .unwrap();
            r.spectrum[i]
        };
        assert!(
            (at(5.0) - 0.5).abs() < 1e-9
                && (at(69.0) - 0.5).abs() < 1e-9
                && (at(-59.0) - 0.5).abs() < 1e-9
        );
    }

    #[test]
    fn jitter_turns_the_alias_into_noise() {
        let regular = lab(Signal::Sine, 40.0, 64, "sinc", false);
        let jittered = lab(Signal::Sine, 40.0, 64, "sinc", true);
        assert!(
            regular.alias_power_fraction > 0.9,
            "{}",
            regular.alias_power_fraction
        );
        assert!(
            jittered.alias_power_fraction < 0.5,
            "{}",
            jittered.alias_power_fraction
        );
    }
}
