//! The 2D periodogram by a type-1 non-uniform FFT (Greengard & Lee 2004, "Accelerating the
//! nonuniform fast Fourier transform"; Dutt & Rokhlin 1993): every point is spread onto an
//! oversampled periodic grid (R = 2, M_r = 2K per axis) with the Gaussian
//! g_τ(x) = Σ_l exp(−(x − 2πl)²/4τ), the grid is transformed by an FFT (rustfft), and each
//! coefficient is divided by ĝ_τ(k) = √(τ/π)·e^{−k²τ} per axis:
//!
//! ```text
//! S(k) = Σⱼ e^{−i k·2πxⱼ} ≈ (π/τ) e^{|k|²τ} / M_r² · FFT[f_τ](k),   τ = π M_sp / (K² R (R − ½))
//! ```
//!
//! with M_sp grid points spread on each side of a point. Stated accuracy: for tolerance ε the
//! spreading width is M_sp = ⌈−log₁₀ ε⌉ (2..=16) and every |S(k) − S_exact(k)| ≤ ε·n, so
//! |P − P_exact| ≤ 2ε√(n·P_exact) + ε²n (tested against the exact periodogram). Cost
//! O(n M_sp² + K² log K) instead of O(n K²): the choice for many points.

use super::spectrum::Periodogram;
use super::{Cancel, Points};
use crate::error::{Error, Result};
use rayon::prelude::*;
use rustfft::num_complex::Complex64;
use rustfft::FftPlanner;
use std::f64::consts::PI;

/// Spreading half-width for a tolerance.
pub fn spread_width(tolerance: f64) -> Result<usize> {
    if !(1e-14..1.0).contains(&tolerance) {
        return Err(Error::range(
            "tolerance",
            tolerance,
            "1e-14 <= tolerance < 1",
        ));
    }
    Ok(((-tolerance.log10()).ceil() as usize).clamp(2, 16))
}

/// `len` complex zeros, or an error when the system cannot give them.
fn try_complex(len: usize) -> Result<Vec<Complex64>> {
    let mut v = crate::memory::try_vec(len)?;
    v.resize(len, Complex64::new(0.0, 0.0));
    Ok(v)
}

/// The spreading jobs of n points: a fixed number (not one per thread), summed in order.
fn spread_chunks(n: usize) -> usize {
    n.div_ceil(2048).clamp(1, 8)
}

/// The bytes [`periodogram_2d_nufft`] allocates for n points on size² frequencies: the
/// spreading jobs' real grids (oversampled twice per axis) beside the complex grid they are
/// summed into, then that grid and its transpose, and the periodogram. Checked against the
/// default memory limit before anything is allocated (and bounded by a counting allocator in
/// `tests/metric_memory.rs`).
pub fn periodogram_bytes(n: usize, size: usize) -> f64 {
    let mr2 = (2.0 * size as f64).powi(2);
    let k2 = (size as f64).powi(2);
    16.0 * mr2 + (8.0 * spread_chunks(n) as f64 * mr2).max(16.0 * mr2 + 8.0 * k2) + 4096.0
}

/// The periodogram of coordinates `axes` on a `size`×`size` grid by the NUFFT.
pub fn periodogram_2d_nufft(
    points: &Points,
    axes: (usize, usize),
    size: usize,
    tolerance: f64,
    cancel: &Cancel,
) -> Result<Periodogram> {
    super::spectrum::check_size(size)?;
    points.require(1, "a periodogram")?;
    for a in [axes.0, axes.1] {
        if a >= points.d() {
            return Err(Error::range("axis", a, format!("0..{}", points.d())));
        }
    }
    let msp = spread_width(tolerance)?;
    let n = points.n();
    let k = size;
    crate::memory::check_estimate(
        "the NUFFT periodogram",
        periodogram_bytes(n, k),
        crate::memory::default_memory_limit(),
        "the limit is half of the memory this process may use; use a smaller size",
    )?;
    let mr = 2 * k;
    let r = 2.0;
    let tau = PI * msp as f64 / ((k * k) as f64 * r * (r - 0.5));
    let h = 2.0 * PI / mr as f64;
    let width = 2 * msp;
    // spread in a fixed number of chunks (not threads), summed in order: thread-independent
    let chunks = spread_chunks(n);
    let per = n.div_ceil(chunks);
    let grids: Vec<Result<Vec<f64>>> = (0..chunks)
        .into_par_iter()
        .map(|c| {
            cancel.check()?;
            let mut grid = crate::memory::try_zeroed::<f64>(mr * mr)?;
            let mut wx = vec![0.0; width];
            let mut wy = vec![0.0; width];
            let weights = |v: f64, w: &mut [f64]| -> usize {
                let m0 = (v / h).floor() as i64;
                let first = m0 - msp as i64 + 1;
                for (t, slot) in w.iter_mut().enumerate() {
                    let dx = v - (first + t as i64) as f64 * h;
                    *slot = (-dx * dx / (4.0 * tau)).exp();
                }
                first.rem_euclid(mr as i64) as usize
            };
            for j in c * per..((c + 1) * per).min(n) {
                let x = 2.0 * PI * points.get(j, axes.0);
                let y = 2.0 * PI * points.get(j, axes.1);
                let fx = weights(x, &mut wx);
                let fy = weights(y, &mut wy);
                for (ty, &gy) in wy.iter().enumerate() {
                    let row = ((fy + ty) % mr) * mr;
                    for (tx, &gx) in wx.iter().enumerate() {
                        grid[row + (fx + tx) % mr] += gx * gy;
                    }
                }
            }
            Ok(grid)
        })
        .collect();
    let mut grid = try_complex(mr * mr)?;
    for g in grids {
        for (a, v) in grid.iter_mut().zip(g?) {
            a.re += v;
        }
    }
    cancel.check()?;
    // 2D FFT: rows, then columns (through a transpose)
    let fft = FftPlanner::new().plan_fft_forward(mr);
    grid.par_chunks_mut(mr).for_each(|row| fft.process(row));
    let mut t = try_complex(mr * mr)?;
    for yy in 0..mr {
        for xx in 0..mr {
            t[xx * mr + yy] = grid[yy * mr + xx];
        }
    }
    t.par_chunks_mut(mr).for_each(|col| fft.process(col));
    // t[kx][ky] now holds the transform at (kx, ky)
    let half = (k / 2) as i64;
    let scale = PI / tau / (mr * mr) as f64;
    let mut values = vec![0.0; k * k];
    for (iy, ky) in (-half..half).enumerate() {
        for (ix, kx) in (-half..half).enumerate() {
            let f = t[kx.rem_euclid(mr as i64) as usize * mr + ky.rem_euclid(mr as i64) as usize];
            let s = f * (scale * (((kx * kx + ky * ky) as f64) * tau).exp());
            values[iy * k + ix] = s.norm_sqr() / n as f64;
        }
    }
    Ok(Periodogram { size: k, values })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::hash::uniform;
    use crate::metrics::spectrum::periodogram_2d;
    use crate::metrics::NEVER;

    #[test]
    fn matches_the_exact_periodogram_within_its_stated_accuracy() {
        for (n, size) in [(500usize, 32usize), (3000, 64), (20000, 128)] {
            let data: Vec<f64> = (0..2 * n).map(|i| uniform(n as u64, 0, i as u64)).collect();
            let p = Points::new(&data, n, 2).unwrap();
            let exact = periodogram_2d(&p, (0, 1), size, &NEVER).unwrap();
            for eps in [1e-3, 1e-6, 1e-10] {
                let fast = periodogram_2d_nufft(&p, (0, 1), size, eps, &NEVER).unwrap();
                for (a, b) in fast.values.iter().zip(&exact.values) {
                    let bound = 2.0 * eps * (n as f64 * b).sqrt() + eps * eps * n as f64;
                    assert!(
                        (a - b).abs() <= bound,
                        "n={n} eps={eps}: {a} vs {b} (bound {bound})"
                    );
                }
            }
        }
        assert!(spread_width(0.0).is_err());
    }
}
