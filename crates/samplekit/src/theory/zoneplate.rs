//! The 2D lab: a zone plate s(x) = cos(2πF|x − c|²) on the unit square, c = (½, ½), sampled on
//! the R×R lattice x_j = j/R (or jittered to (j + u)/R) and reconstructed by a filter on a dense
//! grid. Its local frequency is 2F|x − c| cycles per unit, F at the edges' midpoints; along each
//! axis it passes the Nyquist limit R/2 at |x − c|_axis = R/(4F), so the alias-free region is the
//! square of half-width R/(4F) around c.
//!
//! Where the rings pass the limit the samples are those of *phantom* zone plates: expanding
//! F|x − c'|² with c' = c + R k/(2F), k ∈ ℤ², gives F|x − c|² − R(x − c)·k + R²|k|²/(4F), and at a
//! lattice point R x·k is an integer, so s(x_j) = cos(2πF|x_j − c'|² + φ_k) with
//! φ_k = −2π(R c·k + R²|k|²/(4F)). The reconstruction shows rings centred at every c' (the 2D
//! picture of pbrt's Figure 8.4); jitter breaks the identity and leaves noise instead.
//!
//! The ideal `sinc` of regular samples is the periodic sinc (trigonometric interpolation: the
//! samples' 2D DFT zero-padded); other filters weigh the samples within their radius (wrapping
//! around the square) and normalise, as the film does; jittered samples are divided by ∫∫f (the
//! unbiased estimator, as in the 1D lab).

use super::{Lab, Signal};
use crate::error::{Error, Result};
use crate::math::hash::{hash3, to_unit};
use rustfft::{num_complex::Complex64, FftPlanner};
use std::f64::consts::PI;

/// The 2D lab's results. Images are row-major with y growing with the row.
#[derive(Debug, Clone)]
pub struct Lab2dResult {
    /// R: the samples per axis; the sample values (R×R) and positions (x, y per sample).
    pub rate: usize,
    /// The sample values, R×R: sample (jx, jy) at jy·R + jx.
    pub samples: Vec<f64>,
    /// The sample positions.
    pub positions: Vec<[f64; 2]>,
    /// M: the dense grid's side (points i/M); the original and the reconstruction on it.
    pub dense: usize,
    /// The zone plate on the dense grid, M×M: point (ix, iy) at iy·M + ix.
    pub original: Vec<f64>,
    /// The reconstruction on the dense grid.
    pub reconstructed: Vec<f64>,
    /// |DFT| of the original on the dense grid, frequencies [−R, R)² (2R×2R, mean removed,
    /// normalised by M²), and |DFT| of the samples tiled over the same range (the replicas).
    pub spectrum: Vec<f64>,
    /// |DFT| of the samples over [−R, R)².
    pub sample_spectrum: Vec<f64>,
    /// R/(4F): half-width of the alias-free square around the centre.
    pub nyquist_radius: f64,
    /// The phantom centres c + R k/(2F) inside [0, 1]², k ≠ 0 (at most 64), and φ_k of each.
    pub phantom_centres: Vec<[f64; 2]>,
    /// The phase φ_k of each phantom.
    pub phantom_phases: Vec<f64>,
    /// RMS of reconstruction − original over the square, inside the alias-free square and
    /// outside it (None when a region has no dense point).
    pub rmse: f64,
    /// RMS inside the alias-free square.
    pub rmse_alias_free: Option<f64>,
    /// RMS outside it.
    pub rmse_aliased: Option<f64>,
    /// Correlation of the reconstruction with the first phantom zone plate (with its phase)
    /// within 0.8·R/(4F) of its centre (wrapping): near 1 when the alias is coherent.
    pub phantom_correlation: Option<f64>,
}

/// The zone plate of frequency `f` at x.
pub fn zone_plate(f: f64, x: f64, y: f64) -> f64 {
    let (dx, dy) = (x - 0.5, y - 0.5);
    (2.0 * PI * f * (dx * dx + dy * dy)).cos()
}

/// Signed wrapped difference in (−½, ½].
fn wrap(d: f64) -> f64 {
    d - d.round()
}

fn fft2(planner: &mut FftPlanner<f64>, buf: &mut [Complex64], n: usize, inverse: bool) {
    let plan = if inverse {
        planner.plan_fft_inverse(n)
    } else {
        planner.plan_fft_forward(n)
    };
    for row in buf.chunks_exact_mut(n) {
        plan.process(row);
    }
    let mut col = vec![Complex64::new(0.0, 0.0); n];
    for x in 0..n {
        for y in 0..n {
            col[y] = buf[y * n + x];
        }
        plan.process(&mut col);
        for y in 0..n {
            buf[y * n + x] = col[y];
        }
    }
}

/// Where DFT bin `b` of an n-point signal goes in an m-point one, with its weight (the Nyquist
/// bin of an even n is split between +n/2 and −n/2).
fn padded_bins(b: usize, n: usize, m: usize) -> Vec<(usize, f64)> {
    if n.is_multiple_of(2) && b == n / 2 {
        vec![(n / 2, 0.5), (m - n / 2, 0.5)]
    } else if b <= n / 2 {
        vec![(b, 1.0)]
    } else {
        vec![(m - (n - b), 1.0)]
    }
}

/// |DFT| (mean removed, normalised) of an n×n image over frequencies [−r, r)², 2r×2r, the
/// spectrum taken as periodic (so n < 2r tiles it).
fn spectrum_window(planner: &mut FftPlanner<f64>, v: &[f64], n: usize, r: usize) -> Vec<f64> {
    let mean = v.iter().sum::<f64>() / v.len() as f64;
    let mut buf: Vec<Complex64> = v.iter().map(|&x| Complex64::new(x - mean, 0.0)).collect();
    fft2(planner, &mut buf, n, false);
    let norm = 1.0 / (n * n) as f64;
    let side = 2 * r;
    let mut out = vec![0.0; side * side];
    for fy in 0..side {
        let by = (fy as i64 - r as i64).rem_euclid(n as i64) as usize;
        for fx in 0..side {
            let bx = (fx as i64 - r as i64).rem_euclid(n as i64) as usize;
            out[fy * side + fx] = buf[by * n + bx].norm() * norm;
        }
    }
    out
}

/// The 2D trigonometric interpolation of n × n regular samples on the m × m grid (m a
/// multiple of n): their DFT zero-padded (Nyquist bins split), transformed back.
fn trigonometric_interpolation_2d(
    planner: &mut FftPlanner<f64>,
    samples: &[f64],
    n: usize,
    m: usize,
) -> Vec<f64> {
    let mut small: Vec<Complex64> = samples.iter().map(|&v| Complex64::new(v, 0.0)).collect();
    fft2(planner, &mut small, n, false);
    let mut big = vec![Complex64::new(0.0, 0.0); m * m];
    for by in 0..n {
        for (ty, wy) in padded_bins(by, n, m) {
            for bx in 0..n {
                for (tx, wx) in padded_bins(bx, n, m) {
                    big[ty * m + tx] += small[by * n + bx] * (wx * wy);
                }
            }
        }
    }
    fft2(planner, &mut big, m, true);
    let norm = 1.0 / (n * n) as f64;
    big.iter().map(|c| c.re * norm).collect()
}

/// The filtered reconstruction on the m × m grid: separable filter weights of the samples
/// within the radius (wrapping), normalised (regular) or ∫f-divided (jittered).
fn filtered_2d(lab: &Lab, positions: &[[f64; 2]], samples: &[f64], m: usize) -> Vec<f64> {
    let n = lab.rate as usize;
    let rate = n as f64;
    let coord = |i: usize| i as f64 / m as f64;
    let reach = lab.filter.radius().ceil() as i64 + 1;
    (0..m * m)
        .map(|i| {
            let (x, y) = (coord(i % m), coord(i / m));
            let (cx, cy) = ((x * rate).floor() as i64, (y * rate).floor() as i64);
            let (mut num, mut den) = (0.0, 0.0);
            for ky in cy - reach..=cy + reach {
                let jy = ky.rem_euclid(n as i64) as usize;
                for kx in cx - reach..=cx + reach {
                    let jx = kx.rem_euclid(n as i64) as usize;
                    let p = positions[jy * n + jx];
                    // the sample's position unwrapped next to (x, y)
                    let px = p[0] + (kx - jx as i64) as f64 / rate;
                    let py = p[1] + (ky - jy as i64) as f64 / rate;
                    let w = lab.filter.evaluate_1d((x - px) * rate)
                        * lab.filter.evaluate_1d((y - py) * rate);
                    num += w * samples[jy * n + jx];
                    den += w;
                }
            }
            super::reconstruct(num, den, lab.jitter, lab.filter.integral())
        })
        .collect()
}

/// The phantom zone plates' centres c + R k/(2F) inside the unit square (at most 64, nearest
/// first by |k|₁) with the phase each carries: (|k|₁, centre, phase).
fn phantoms(rate: f64, f: f64) -> Vec<(i64, [f64; 2], f64)> {
    let step = rate / (2.0 * f);
    let reach = (1.0 / step).ceil() as i64 + 1;
    let mut phantoms = Vec::new();
    'outer: for ky in -reach..=reach {
        for kx in -reach..=reach {
            if kx == 0 && ky == 0 {
                continue;
            }
            let c = [0.5 + step * kx as f64, 0.5 + step * ky as f64];
            if (0.0..=1.0).contains(&c[0]) && (0.0..=1.0).contains(&c[1]) {
                let k2 = (kx * kx + ky * ky) as f64;
                let phase =
                    -2.0 * PI * (rate * 0.5 * (kx + ky) as f64 + rate * rate * k2 / (4.0 * f));
                phantoms.push((kx.abs() + ky.abs(), c, phase));
                if phantoms.len() == 64 {
                    break 'outer;
                }
            }
        }
    }
    phantoms.sort_by_key(|a| a.0);
    phantoms
}

/// The zone plate's frequency and the rate of a 2D lab, checked.
fn check_2d(lab: &Lab) -> Result<()> {
    if lab.signal != Signal::ZonePlate {
        return Err(Error::invalid(
            "signal",
            "run_2d runs the zone plate; use run for the 1D signals",
        ));
    }
    let f = lab.frequency;
    if !(f > 0.0 && f <= 4096.0) {
        return Err(Error::range(
            "frequency",
            f,
            "0 < frequency <= 4096 cycles per unit for the zone plate",
        ));
    }
    if !(2..=1024).contains(&lab.rate) {
        return Err(Error::range(
            "rate",
            lab.rate,
            "2..=1024 samples per unit and axis for the zone plate",
        ));
    }
    Ok(())
}

/// The 2D lab's n × n sample positions, row by row: the cell corners (i/n, j/n), or the cells
/// jittered by two values from the seed per cell.
fn sample_positions(lab: &Lab) -> Vec<[f64; 2]> {
    let n = lab.rate as usize;
    let rate = n as f64;
    (0..n * n)
        .map(|j| {
            let (u, v) = if lab.jitter {
                (
                    to_unit(hash3(lab.seed, j as u64, 0)),
                    to_unit(hash3(lab.seed, j as u64, 1)),
                )
            } else {
                (0.0, 0.0)
            };
            [((j % n) as f64 + u) / rate, ((j / n) as f64 + v) / rate]
        })
        .collect()
}

/// Runs the 2D lab (`lab.signal` must be [`Signal::ZonePlate`]); rate 2..=1024 per axis,
/// frequency 0 < F ≤ 4096.
pub fn run_2d(lab: &Lab) -> Result<Lab2dResult> {
    check_2d(lab)?;
    let f = lab.frequency;
    let n = lab.rate as usize;
    let rate = n as f64;
    let m = (4 * n).clamp(256, 2048).div_ceil(n) * n;
    let positions = sample_positions(lab);
    let samples: Vec<f64> = positions
        .iter()
        .map(|p| zone_plate(f, p[0], p[1]))
        .collect();
    let coord = |i: usize| i as f64 / m as f64;
    let original: Vec<f64> = (0..m * m)
        .map(|i| zone_plate(f, coord(i % m), coord(i / m)))
        .collect();
    let mut planner = FftPlanner::<f64>::new();
    let ideal = lab.filter.name() == "sinc" && !lab.jitter;
    let reconstructed: Vec<f64> = if ideal {
        trigonometric_interpolation_2d(&mut planner, &samples, n, m)
    } else {
        filtered_2d(lab, &positions, &samples, m)
    };
    let nyquist_radius = rate / (4.0 * f);
    let (mut all, mut inside, mut outside) = ((0.0, 0usize), (0.0, 0usize), (0.0, 0usize));
    for i in 0..m * m {
        let e = reconstructed[i] - original[i];
        let e2 = e * e;
        all.0 += e2;
        all.1 += 1;
        let (dx, dy) = ((coord(i % m) - 0.5).abs(), (coord(i / m) - 0.5).abs());
        let region = if dx.max(dy) < nyquist_radius {
            &mut inside
        } else {
            &mut outside
        };
        region.0 += e2;
        region.1 += 1;
    }
    let rms = |(s, c): (f64, usize)| (c > 0).then(|| (s / c as f64).sqrt());
    let phantoms = phantoms(rate, f);
    let phantom_correlation = phantoms.first().and_then(|&(_, c, phase)| {
        let radius = 0.8 * nyquist_radius;
        let (mut a, mut b) = (Vec::new(), Vec::new());
        for i in 0..m * m {
            let (dx, dy) = (wrap(coord(i % m) - c[0]), wrap(coord(i / m) - c[1]));
            if dx * dx + dy * dy < radius * radius {
                a.push(reconstructed[i]);
                b.push((2.0 * PI * f * (dx * dx + dy * dy) + phase).cos());
            }
        }
        correlation(&a, &b)
    });
    Ok(Lab2dResult {
        spectrum: spectrum_window(&mut planner, &original, m, n),
        sample_spectrum: spectrum_window(&mut planner, &samples, n, n),
        rate: n,
        samples,
        positions,
        dense: m,
        original,
        reconstructed,
        nyquist_radius,
        phantom_centres: phantoms.iter().map(|p| p.1).collect(),
        phantom_phases: phantoms.iter().map(|p| p.2).collect(),
        rmse: rms(all).unwrap_or(0.0),
        rmse_alias_free: rms(inside),
        rmse_aliased: rms(outside),
        phantom_correlation,
    })
}

/// Pearson correlation; None for fewer than 16 values or a constant series.
fn correlation(a: &[f64], b: &[f64]) -> Option<f64> {
    if a.len() < 16 {
        return None;
    }
    let n = a.len() as f64;
    let (ma, mb) = (a.iter().sum::<f64>() / n, b.iter().sum::<f64>() / n);
    let (mut sab, mut saa, mut sbb) = (0.0, 0.0, 0.0);
    for (x, y) in a.iter().zip(b) {
        sab += (x - ma) * (y - mb);
        saa += (x - ma) * (x - ma);
        sbb += (y - mb) * (y - mb);
    }
    (saa > 0.0 && sbb > 0.0).then(|| sab / (saa * sbb).sqrt())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::filter::Filter;
    use crate::options::Options;

    fn lab(f: f64, rate: u32, filter: &str, jitter: bool) -> Lab2dResult {
        run_2d(&Lab {
            signal: Signal::ZonePlate,
            frequency: f,
            rate,
            filter: Filter::new(filter, &Options::new()).unwrap(),
            jitter,
            seed: 3,
        })
        .unwrap()
    }

    #[test]
    fn samples_are_those_of_the_phantom_zone_plates() {
        // the identity behind the phantoms, checked at every lattice point for several k
        let (f, rate) = (40.0, 64.0);
        for (kx, ky) in [(1i64, 0i64), (0, -1), (1, 1), (-2, 1)] {
            let step = rate / (2.0 * f);
            let c = [0.5 + step * kx as f64, 0.5 + step * ky as f64];
            let k2 = (kx * kx + ky * ky) as f64;
            let phase = -2.0 * PI * (rate * 0.5 * (kx + ky) as f64 + rate * rate * k2 / (4.0 * f));
            for j in 0..64 * 64 {
                let (x, y) = ((j % 64) as f64 / rate, (j / 64) as f64 / rate);
                let (dx, dy) = (x - c[0], y - c[1]);
                let phantom = (2.0 * PI * f * (dx * dx + dy * dy) + phase).cos();
                assert!(
                    (phantom - zone_plate(f, x, y)).abs() < 1e-9,
                    "k=({kx},{ky}) j={j}"
                );
            }
        }
    }

    #[test]
    fn aliasing_appears_past_the_nyquist_square_and_jitter_turns_it_into_noise() {
        // F = 64 at R = 64: the limit R/2 is reached at R/(4F) = 1/4; phantoms at offsets ½
        let r = lab(64.0, 64, "sinc", false);
        assert_eq!(r.nyquist_radius, 0.25);
        assert!(r.phantom_centres.contains(&[0.0, 0.5]) && r.phantom_centres.contains(&[1.0, 1.0]));
        let (inside, outside) = (r.rmse_alias_free.unwrap(), r.rmse_aliased.unwrap());
        // (the error grows towards the limit, where the rings' contrast is lost)
        assert!(inside < 0.3 && outside > 0.5, "{inside} {outside}");
        let coherent = r.phantom_correlation.unwrap();
        assert!(coherent > 0.95, "{coherent}");
        // the same lattice jittered: no coherent phantom, the error stays (as noise)
        let j = lab(64.0, 64, "lanczos", true);
        let noise = j.phantom_correlation.unwrap();
        assert!(noise < 0.3, "{noise}");
        assert!(j.rmse_aliased.unwrap() > 0.5);
        // below the limit everywhere (F ≤ R/2 on the axes), nothing aliases
        let low = lab(12.0, 64, "sinc", false);
        assert!(
            low.rmse_aliased.is_none() && low.rmse < 0.05,
            "{}",
            low.rmse
        );
        // the spectrum of the samples is the original's folded: periodic with period R
        let s = &r.sample_spectrum;
        let side = 2 * r.rate;
        for fy in 0..r.rate {
            for fx in 0..r.rate {
                assert_eq!(s[fy * side + fx], s[(fy + r.rate) * side + fx + r.rate]);
            }
        }
    }

    #[test]
    fn bad_input_is_named() {
        let mut l = Lab {
            signal: Signal::ZonePlate,
            frequency: 0.0,
            rate: 64,
            filter: Filter::new("box", &Options::new()).unwrap(),
            jitter: false,
            seed: 0,
        };
        assert!(run_2d(&l).unwrap_err().to_string().contains("frequency"));
        l.frequency = 10.0;
        l.rate = 4096;
        assert!(run_2d(&l).unwrap_err().to_string().contains("rate"));
    }
}
