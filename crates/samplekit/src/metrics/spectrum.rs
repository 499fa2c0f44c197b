//! Fourier spectra of point sets: the periodogram P(f) = |Σⱼ e^{−2πi f·xⱼ}|² / n on integer
//! frequencies f (Ulichney 1987; Lagae & Dutré 2008 use the same estimator), its radial average
//! and its anisotropy, and averages over realisations.
//!
//! P(0) = n; for independent uniform points E[P(f)] = 1 at every f ≠ 0, so "1" is the white
//! noise level; a blue-noise set has P ≪ 1 near the origin; a k×k grid has P = n at multiples
//! of k and 0 elsewhere.
//!
//! The 2D periodogram on a K×K grid is the complex matrix product S = Bᵀ A with
//! A\[j\]\[f\] = e^{−2πi f xⱼ}, B\[j\]\[g\] = e^{−2πi g yⱼ}: the exponentials come from one sin/cos per
//! point and a running product (re-anchored every 32 frequencies, so the error stays near 10
//! ulps), the product is blocked over frequency rows and run in parallel. O(n K²) exact; for
//! many points [`super::nufft`] gives the same to a stated accuracy in O(n + K² log K).

use super::{Cancel, Points};
use crate::error::{Error, Result};
use crate::math::sum::Sum;
use rayon::prelude::*;
use std::f64::consts::TAU;

/// A 2D periodogram on frequencies fx, fy ∈ [−K/2, K/2) (K even), row-major by fy; the value
/// of frequency (fx, fy) is at `[(fy + K/2)·K + fx + K/2]`.
#[derive(Debug, Clone, PartialEq)]
pub struct Periodogram {
    /// K, the grid's side.
    pub size: usize,
    /// K² values, as above.
    pub values: Vec<f64>,
}

impl Periodogram {
    /// P at integer frequency (fx, fy).
    pub fn at(&self, fx: i64, fy: i64) -> f64 {
        let h = (self.size / 2) as i64;
        self.values[((fy + h) * self.size as i64 + fx + h) as usize]
    }
}

/// Largest frequency grid side accepted (4096² values).
pub const MAX_SIZE: usize = 4096;

/// Anchors of the running product e^{−2πi f x}, f = f0, f0 + 1, …: a fresh sin/cos every
/// `ANCHOR` steps.
const ANCHOR: usize = 32;

/// e^{−2πi f x} for f = f0..f0 + len, into (re, im).
fn exponentials(x: f64, f0: i64, re: &mut [f64], im: &mut [f64]) {
    let (ws, wc) = (-TAU * x).sin_cos();
    for (block, (r, i)) in re.chunks_mut(ANCHOR).zip(im.chunks_mut(ANCHOR)).enumerate() {
        let f = f0 + (block * ANCHOR) as i64;
        // the phase reduced mod 1 before scaling keeps the argument small and exact-ish
        let phase = (f as f64 * x).rem_euclid(1.0);
        let (mut s, mut c) = (-TAU * phase).sin_cos();
        for (rr, ii) in r.iter_mut().zip(i.iter_mut()) {
            *rr = c;
            *ii = s;
            let c2 = c * wc - s * ws;
            s = c * ws + s * wc;
            c = c2;
        }
    }
}

pub(crate) fn check_size(size: usize) -> Result<()> {
    if size < 2 || !size.is_multiple_of(2) || size > MAX_SIZE {
        return Err(Error::range(
            "size",
            size,
            format!("an even number of frequencies per axis in 2..={MAX_SIZE}"),
        ));
    }
    Ok(())
}

/// The periodogram of coordinates (a, b) of `points` on a `size`×`size` frequency grid.
///
/// ```
/// use samplekit::cancel::NEVER;
/// use samplekit::metrics::spectrum::{periodogram_2d, radial};
/// use samplekit::metrics::Points;
///
/// // a 4×4 grid: |Σ exp(−2πi f·x)|²/n is n at multiples of 4 cycles and 0 between
/// let grid: Vec<f64> = (0..16).flat_map(|k| [(k % 4) as f64 / 4.0, (k / 4) as f64 / 4.0]).collect();
/// let p = periodogram_2d(&Points::new(&grid, 16, 2)?, (0, 1), 16, &NEVER)?;
/// assert!((p.at(4, 0) - 16.0).abs() < 1e-9 && p.at(1, 2).abs() < 1e-9);
/// let r = radial(&p); // ring means and anisotropy
/// assert_eq!(r.frequency.len(), r.mean.len());
/// # Ok::<(), samplekit::Error>(())
/// ```
pub fn periodogram_2d(
    points: &Points,
    axes: (usize, usize),
    size: usize,
    cancel: &Cancel,
) -> Result<Periodogram> {
    check_size(size)?;
    points.require(1, "a periodogram")?;
    let d = points.d();
    for a in [axes.0, axes.1] {
        if a >= d {
            return Err(Error::range("axis", a, format!("0..{d}")));
        }
    }
    let n = points.n();
    let k = size;
    // two n×K complex tables (the NUFFT needs none)
    crate::memory::check_estimate(
        "the exact periodogram",
        periodogram_bytes(n, k),
        crate::memory::default_memory_limit(),
        EXACT_HINT,
    )?;
    let f0 = -(k as i64 / 2);
    // A (x) and B (y) exponentials, point-major
    let table = |axis: usize| -> Result<(Vec<f64>, Vec<f64>)> {
        let mut re = crate::memory::try_zeroed::<f64>(n * k)?;
        let mut im = crate::memory::try_zeroed::<f64>(n * k)?;
        re.par_chunks_mut(k)
            .zip(im.par_chunks_mut(k))
            .enumerate()
            .for_each(|(j, (r, i))| exponentials(points.get(j, axis), f0, r, i));
        Ok((re, im))
    };
    let (ar, ai) = table(axes.0)?;
    let (br, bi) = table(axes.1)?;
    let mut values = crate::memory::try_zeroed::<f64>(k * k)?;
    values
        .par_chunks_mut(ROWS * k)
        .enumerate()
        .try_for_each(|(block, out)| -> Result<()> {
            cancel.check()?;
            let rows = out.len() / k;
            let g0 = block * ROWS;
            let mut sr = vec![0.0; rows * k];
            let mut si = vec![0.0; rows * k];
            for j in 0..n {
                let (xr, xi) = (&ar[j * k..(j + 1) * k], &ai[j * k..(j + 1) * k]);
                for r in 0..rows {
                    let (yr, yi) = (br[j * k + g0 + r], bi[j * k + g0 + r]);
                    mul_add(
                        yr,
                        yi,
                        xr,
                        xi,
                        &mut sr[r * k..(r + 1) * k],
                        &mut si[r * k..(r + 1) * k],
                    );
                }
            }
            for ((o, r), i) in out.iter_mut().zip(&sr).zip(&si) {
                *o = (r * r + i * i) / n as f64;
            }
            Ok(())
        })?;
    Ok(Periodogram { size: k, values })
}

/// Rows of the periodogram each job of [`periodogram_2d`] computes.
const ROWS: usize = 8;

/// What to do when the exact periodogram's tables do not fit.
const EXACT_HINT: &str =
    "the limit is half of the memory this process may use; use the NUFFT (tolerance) or a smaller size";

/// The bytes [`periodogram_2d`] allocates for n points on size² frequencies: two n×size
/// complex tables, the periodogram, and each thread's rows of sums. Checked against the
/// default memory limit before anything is allocated (and bounded by a counting allocator in
/// `tests/metric_memory.rs`).
pub fn periodogram_bytes(n: usize, size: usize) -> f64 {
    let (n, k) = (n as f64, size as f64);
    let threads = rayon::current_num_threads() as f64;
    32.0 * n * k + 24.0 * k * k + threads * 16.0 * ROWS as f64 * k + 4096.0
}

#[inline(always)]
fn mul_add_body(yr: f64, yi: f64, xr: &[f64], xi: &[f64], sr: &mut [f64], si: &mut [f64]) {
    for (((a, b), c), e) in sr.iter_mut().zip(si.iter_mut()).zip(xr).zip(xi) {
        *a += yr * c - yi * e;
        *b += yr * e + yi * c;
    }
}
crate::simd::dispatch!(mul_add, mul_add_body, (yr: f64, yi: f64, xr: &[f64], xi: &[f64], sr: &mut [f64], si: &mut [f64]), []);

/// The 1D periodogram P(f), f = 0..=max_freq, of the projection x ↦ v·x of every point onto
/// the integer direction v (an axis when v is a unit vector): |Σⱼ e^{−2πi f v·xⱼ}|² / n.
pub fn periodogram_1d(
    points: &Points,
    direction: &[i64],
    max_freq: usize,
    cancel: &Cancel,
) -> Result<Vec<f64>> {
    points.require(1, "a periodogram")?;
    if direction.len() != points.d() || direction.iter().all(|&v| v == 0) {
        return Err(Error::invalid(
            "direction",
            format!(
                "needs {} integer components, not all 0; got {direction:?}",
                points.d()
            ),
        ));
    }
    if max_freq > 1 << 20 {
        return Err(Error::range("max_freq", max_freq, "0..=1048576"));
    }
    let n = points.n();
    let len = max_freq + 1;
    let chunks = n.div_ceil(1024);
    // the chunks' partial sums are added in chunk order, a wave of them at a time: the
    // memory is the wave's (four rows of len per chunk) whatever n, and the sum does not
    // depend on the wave's size
    let wave = (2 * rayon::current_num_threads()).clamp(8, 64);
    let bytes = (wave as u128 * 4 + 4) * len as u128 * 8;
    crate::memory::check_for(
        "the 1D periodogram",
        bytes,
        crate::memory::default_memory_limit(),
        "the limit is half of the memory this process may use; use a smaller max_freq",
    )?;
    let mut sr = vec![Sum::default(); len];
    let mut si = vec![Sum::default(); len];
    for first in (0..chunks).step_by(wave) {
        let parts = (first..(first + wave).min(chunks))
            .into_par_iter()
            .map(|c| chunk_1d(points, direction, c, len, cancel))
            .collect::<Vec<_>>();
        for p in parts {
            let (r, i) = p?;
            for f in 0..len {
                sr[f].add(r[f]);
                si[f].add(i[f]);
            }
        }
    }
    Ok(sr
        .iter()
        .zip(&si)
        .map(|(r, i)| (r.value().powi(2) + i.value().powi(2)) / n as f64)
        .collect())
}

/// The sums Σⱼ e^{−2πi f v·xⱼ}, f < len, over the points of chunk c (1024 points).
fn chunk_1d(
    points: &Points,
    direction: &[i64],
    c: usize,
    len: usize,
    cancel: &Cancel,
) -> Result<(Vec<f64>, Vec<f64>)> {
    let n = points.n();
    cancel.check()?;
    let mut sr = vec![0.0; len];
    let mut si = vec![0.0; len];
    let mut er = vec![0.0; len];
    let mut ei = vec![0.0; len];
    for j in c * 1024..((c + 1) * 1024).min(n) {
        // v·x mod 1: only the fractional part matters for integer f
        let proj = points
            .row(j)
            .iter()
            .zip(direction)
            .map(|(&x, &v)| (x * v as f64).rem_euclid(1.0))
            .sum::<f64>()
            .rem_euclid(1.0);
        exponentials(proj, 0, &mut er, &mut ei);
        for f in 0..len {
            sr[f] += er[f];
            si[f] += ei[f];
        }
    }
    Ok((sr, si))
}

/// The radially averaged power spectrum and anisotropy of a periodogram: ring r (r = 0..K/2)
/// holds the frequencies with round(|f|) = r; `mean[r]` is their average P and
/// `anisotropy[r]` = 10·log₁₀(s²/mean²) dB with s² the unbiased variance over the ring
/// (Ulichney 1987): about 0 dB for an isotropic noise pattern (periodogram values are
/// exponentially distributed), large for a lattice. Rings with fewer than two frequencies get
/// NaN anisotropy.
#[derive(Debug, Clone, PartialEq)]
pub struct Radial {
    /// The ring radii r (rings of round(|f|) = r).
    pub frequency: Vec<f64>,
    /// The mean power of each ring.
    pub mean: Vec<f64>,
    /// Each ring's anisotropy in dB.
    pub anisotropy: Vec<f64>,
    /// The frequencies in each ring.
    pub count: Vec<usize>,
}

/// See [`Radial`].
pub fn radial(p: &Periodogram) -> Radial {
    let h = (p.size / 2) as i64;
    let rings = h as usize + 1;
    let mut sum = vec![0.0; rings];
    let mut sq = vec![0.0; rings];
    let mut count = vec![0usize; rings];
    for fy in -h..h {
        for fx in -h..h {
            let r = ((fx * fx + fy * fy) as f64).sqrt().round() as usize;
            if r < rings {
                let v = p.at(fx, fy);
                sum[r] += v;
                sq[r] += v * v;
                count[r] += 1;
            }
        }
    }
    let mut mean = vec![0.0; rings];
    let mut anisotropy = vec![f64::NAN; rings];
    for r in 0..rings {
        let c = count[r] as f64;
        mean[r] = sum[r] / c;
        if count[r] >= 2 {
            let var = (sq[r] - c * mean[r] * mean[r]) / (c - 1.0);
            anisotropy[r] = 10.0 * (var.max(0.0) / (mean[r] * mean[r])).log10();
        }
    }
    Radial {
        frequency: (0..rings).map(|r| r as f64).collect(),
        mean,
        anisotropy,
        count,
    }
}

/// The mean periodogram of several realisations (each already computed).
pub fn average(periodograms: &[Periodogram]) -> Result<Periodogram> {
    let first = periodograms
        .first()
        .ok_or_else(|| Error::invalid("seeds", "at least one realisation is needed"))?;
    let mut values = vec![0.0; first.values.len()];
    for p in periodograms {
        if p.size != first.size {
            return Err(Error::invalid("periodograms", "sizes differ"));
        }
        for (v, x) in values.iter_mut().zip(&p.values) {
            *v += x;
        }
    }
    let m = periodograms.len() as f64;
    values.iter_mut().for_each(|v| *v /= m);
    Ok(Periodogram {
        size: first.size,
        values,
    })
}

/// The mean 2D periodogram of a pattern over a list of seeds (dimensions 0 and 1).
pub fn pattern_periodogram(
    req: &crate::points::GenerateRequest,
    seeds: &[u64],
    size: usize,
    cancel: &Cancel,
) -> Result<Periodogram> {
    check_size(size)?;
    let mut all = Vec::with_capacity(seeds.len());
    for &s in seeds {
        let mut r = req.clone();
        r.seed = s;
        let set = crate::points::generate(&r)?;
        let p = Points::new(&set.data, set.n, set.d)?;
        all.push(periodogram_2d(&p, (0, 1), size, cancel)?);
    }
    average(&all)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::hash::uniform;
    use crate::metrics::NEVER;

    #[test]
    fn grid_spectrum_is_a_comb() {
        let k = 8usize;
        let data: Vec<f64> = (0..k * k)
            .flat_map(|i| {
                [
                    ((i % k) as f64 + 0.5) / k as f64,
                    ((i / k) as f64 + 0.5) / k as f64,
                ]
            })
            .collect();
        let p = Points::new(&data, k * k, 2).unwrap();
        let s = periodogram_2d(&p, (0, 1), 32, &NEVER).unwrap();
        let n = (k * k) as f64;
        for fy in -16i64..16 {
            for fx in -16i64..16 {
                let want = if fx % k as i64 == 0 && fy % k as i64 == 0 {
                    n
                } else {
                    0.0
                };
                assert!(
                    (s.at(fx, fy) - want).abs() < 1e-9,
                    "({fx},{fy}): {}",
                    s.at(fx, fy)
                );
            }
        }
    }

    #[test]
    fn matches_the_direct_sum() {
        let n = 300;
        let data: Vec<f64> = (0..2 * n).map(|i| uniform(4, 0, i as u64)).collect();
        let p = Points::new(&data, n, 2).unwrap();
        let s = periodogram_2d(&p, (0, 1), 64, &NEVER).unwrap();
        for (fx, fy) in [(0i64, 0i64), (1, 0), (-32, 31), (17, -5), (31, 31)] {
            let (mut re, mut im) = (0.0, 0.0);
            for j in 0..n {
                let ph = -TAU * (fx as f64 * data[2 * j] + fy as f64 * data[2 * j + 1]);
                re += ph.cos();
                im += ph.sin();
            }
            let want = (re * re + im * im) / n as f64;
            assert!(
                (s.at(fx, fy) - want).abs() < 1e-10 * want.max(1.0),
                "({fx},{fy})"
            );
        }
        // the 1D spectrum along an axis equals the fy = 0 row
        let one = periodogram_1d(&p, &[1, 0], 31, &NEVER).unwrap();
        for f in 0..32 {
            assert!((one[f] - s.at(f as i64, 0)).abs() < 1e-10 * one[f].max(1.0));
        }
    }

    #[test]
    fn white_noise_averages_to_one() {
        // E[P(f)] = 1 for f ≠ 0; P is exponential with variance 1, so the mean over R
        // realisations and M frequencies has standard deviation 1/√(RM)
        let n = 256;
        let reps = 16;
        let size = 32;
        let mut all = Vec::new();
        for r in 0..reps {
            let data: Vec<f64> = (0..2 * n).map(|i| uniform(100 + r, 0, i as u64)).collect();
            let p = Points::new(&data, n, 2).unwrap();
            all.push(periodogram_2d(&p, (0, 1), size, &NEVER).unwrap());
        }
        let avg = average(&all).unwrap();
        let mut total = 0.0;
        let mut m = 0.0;
        for fy in -16i64..16 {
            for fx in -16i64..16 {
                if (fx, fy) != (0, 0) {
                    total += avg.at(fx, fy);
                    m += 1.0;
                }
            }
        }
        // P(f) = P(−f): only half the frequencies are independent
        let sd = 1.0 / ((reps as f64) * m / 2.0).sqrt();
        assert!((total / m - 1.0).abs() < 4.0 * sd, "{}", total / m);
        let rad = radial(&avg);
        assert_eq!(rad.mean[0], n as f64);
    }
}
