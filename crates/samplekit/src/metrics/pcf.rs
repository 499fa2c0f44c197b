//! The pair correlation function g(r) of a point set on the unit torus, estimated with a
//! Gaussian kernel (Öztireli & Gross 2012, "Analysis and synthesis of point distributions based
//! on pair correlation"):
//!
//! ```text
//! g(r) = Σ_{i≠j} k_σ(r − ‖xᵢ − xⱼ‖) / (n(n − 1) · S_d(r)),   k_σ(t) = e^{−t²/2σ²} / (√(2π) σ)
//! ```
//!
//! with toroidal distances and S_d(r) = d·V_d·r^(d−1) the area of the sphere of radius r. For
//! independent uniform points g ≡ 1 (for r ≤ ½, where the torus does not wrap onto itself);
//! blue noise has g ≈ 0 below its minimum distance and a peak just above it. Pairs are found
//! with a grid of cells at least r_max + 4σ wide, so the cost is O(n · neighbours).

use super::distance::unit_ball_volume;
use super::{Cancel, Points};
use crate::error::{Error, Result};
use rayon::prelude::*;

/// The default kernel width: a quarter of the mean spacing n^(−1/d).
pub fn default_sigma(n: usize, d: usize) -> f64 {
    0.25 * (n.max(1) as f64).powf(-1.0 / d.max(1) as f64)
}

/// The cell offsets of a cell's neighbours on an m^d torus grid: the 3^d offsets in −1..=1
/// per axis, or the cell itself alone when m = 1.
fn neighbour_offsets(m: usize, d: usize) -> Vec<Vec<isize>> {
    if m == 1 {
        return vec![vec![0; d]];
    }
    (0..3usize.pow(d as u32))
        .map(|mut l| {
            (0..d)
                .map(|_| {
                    let o = (l % 3) as isize - 1;
                    l /= 3;
                    o
                })
                .collect()
        })
        .collect()
}

/// The distance of a and b on the unit torus.
fn torus_distance(a: &[f64], b: &[f64]) -> f64 {
    let mut s = 0.0;
    for (x, y) in a.iter().zip(b) {
        let mut t = (x - y).abs();
        if t > 0.5 {
            t = 1.0 - t;
        }
        s += t * t;
    }
    s.sqrt()
}

/// g at each radius of `radii` (each in (0, ½]) with kernel width `sigma` > 0.
///
/// ```
/// use samplekit::cancel::NEVER;
/// use samplekit::metrics::pcf::pcf;
/// use samplekit::metrics::Points;
/// use samplekit::{generate, GenerateRequest};
///
/// // independent points: g(r) ≈ 1 at every radius
/// let x = generate(&GenerateRequest::new("random", 20_000, 2).seed(3))?;
/// let g = pcf(&Points::new(&x.data, x.n, 2)?, &[0.02, 0.05], 0.005, &NEVER)?;
/// assert!(g.iter().all(|v| (v - 1.0).abs() < 0.1), "{g:?}");
/// # Ok::<(), samplekit::Error>(())
/// ```
pub fn pcf(points: &Points, radii: &[f64], sigma: f64, cancel: &Cancel) -> Result<Vec<f64>> {
    points.require(2, "a pair correlation function")?;
    if !(sigma > 0.0 && sigma <= 0.5) {
        return Err(Error::range("sigma", sigma, "0 < sigma <= 0.5"));
    }
    if let Some(&r) = radii.iter().find(|&&r| !(r > 0.0 && r <= 0.5)) {
        return Err(Error::range("r", r, "every radius in (0, 0.5]"));
    }
    let n = points.n();
    let d = points.d();
    let rmax = radii.iter().copied().fold(0.0, f64::max);
    let reach = rmax + 4.0 * sigma;
    // cells per axis with side ≥ reach: neighbours within one cell ring
    let m = ((1.0 / reach).floor() as usize).max(1);
    let m = if m < 3 || d > 6 || m.pow(d as u32) > 4 * n.max(1) {
        1
    } else {
        m
    };
    let cell = |x: &[f64]| -> Vec<usize> {
        x.iter()
            .map(|&v| ((v * m as f64) as usize).min(m - 1))
            .collect()
    };
    let cells = m.pow(d as u32);
    let lin = |c: &[usize]| c.iter().rev().fold(0usize, |a, &v| a * m + v);
    let mut buckets: Vec<Vec<u32>> = vec![Vec::new(); cells];
    for i in 0..n {
        buckets[lin(&cell(points.row(i)))].push(i as u32);
    }
    let norm = 1.0 / ((2.0 * std::f64::consts::PI).sqrt() * sigma);
    let inv2s2 = 1.0 / (2.0 * sigma * sigma);
    let offsets = neighbour_offsets(m, d);
    let chunk = 256;
    let parts: Vec<Result<Vec<f64>>> = (0..n.div_ceil(chunk))
        .into_par_iter()
        .map(|c| {
            cancel.check()?;
            let mut acc = vec![0.0; radii.len()];
            for i in c * chunk..((c + 1) * chunk).min(n) {
                let xi = points.row(i);
                let ci = cell(xi);
                for off in &offsets {
                    let nb: Vec<usize> = ci
                        .iter()
                        .zip(off)
                        .map(|(&a, &o)| (a as isize + o).rem_euclid(m as isize) as usize)
                        .collect();
                    for &j in &buckets[lin(&nb)] {
                        if j as usize == i {
                            continue;
                        }
                        let dist = torus_distance(xi, points.row(j as usize));
                        if dist > reach {
                            continue;
                        }
                        for (a, &r) in acc.iter_mut().zip(radii) {
                            let t = r - dist;
                            *a += (-t * t * inv2s2).exp();
                        }
                    }
                }
            }
            Ok(acc)
        })
        .collect();
    let mut total = vec![0.0; radii.len()];
    for p in parts {
        for (t, v) in total.iter_mut().zip(p?) {
            *t += v;
        }
    }
    let surface = d as f64 * unit_ball_volume(d);
    let pairs = n as f64 * (n as f64 - 1.0);
    Ok(total
        .iter()
        .zip(radii)
        .map(|(&s, &r)| s * norm / (pairs * surface * r.powi(d as i32 - 1)))
        .collect())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::hash::uniform;
    use crate::metrics::NEVER;

    #[test]
    fn random_points_are_uncorrelated() {
        // g(r) ≈ 1 for independent points; the count of pairs within the kernel at r is
        // roughly Poisson with mean n²·2πr·(√(2π)σ)/2, which sets the tolerance
        let n = 4000;
        let data: Vec<f64> = (0..2 * n).map(|i| uniform(8, 0, i as u64)).collect();
        let p = Points::new(&data, n, 2).unwrap();
        let radii = [0.02, 0.05, 0.1, 0.2];
        let sigma = 0.005;
        let g = pcf(&p, &radii, sigma, &NEVER).unwrap();
        for (&r, &v) in radii.iter().zip(&g) {
            let pairs = (n * n) as f64 / 2.0 * std::f64::consts::TAU * r * 2.5 * sigma;
            let tol = 5.0 / pairs.sqrt();
            assert!((v - 1.0).abs() < tol, "r={r}: g={v} tol={tol}");
        }
    }

    #[test]
    fn a_lattice_has_no_close_pairs() {
        let k = 20;
        let data: Vec<f64> = (0..k * k)
            .flat_map(|i| [(i % k) as f64 / k as f64, (i / k) as f64 / k as f64])
            .collect();
        let p = Points::new(&data, k * k, 2).unwrap();
        let g = pcf(&p, &[0.02, 0.05], 0.002, &NEVER).unwrap();
        assert!(g[0] < 1e-12, "{}", g[0]);
        assert!(g[1] > 2.0, "{}", g[1]);
        assert!(pcf(&p, &[0.7], 0.01, &NEVER).is_err());
    }
}
