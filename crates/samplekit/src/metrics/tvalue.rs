//! The quality parameter t of a base-2 digital (t, m, s)-net (Niederreiter 1992, ch. 4): the
//! smallest t such that every elementary box of volume 2^(t−m), that is
//! ∏ₖ [aₖ 2^(−qₖ), (aₖ + 1) 2^(−qₖ)) with q₁ + … + q_s = m − t, holds exactly 2^t of the
//! 2^m points.
//!
//! * From points ([`t_value_of_points`]): for t = 0, 1, … count the points in the boxes of every
//!   composition (q₁, …, q_s) of m − t; O(n · C(m − t + s − 1, s − 1)) per t.
//! * From generator matrices ([`t_value_of_matrices`]): a digital net has quality t iff for
//!   every composition of m − t the first qₖ rows of the matrices Cₖ are linearly independent
//!   over GF(2) (Niederreiter 1992, thm 4.28); Gaussian elimination on rows stored as bit
//!   masks. [`sobol_matrices`] gives the matrices of any Sobol' dimensions, so any projection
//!   of the Joe–Kuo sequence can be audited without generating points.

use super::Points;
use crate::error::{Error, Result};
use crate::lowdiscrepancy::sobol_matrices::{columns32, SOBOL_MAX_DIM};

/// Largest m accepted (2^m points or m×m matrices).
pub const MAX_M: u32 = 30;

/// Most compositions examined per t (C(m + s − 1, s − 1) grows fast with s).
const MAX_COMPOSITIONS: f64 = 1e7;

/// An error when the compositions of m into s parts are too many to examine.
fn check_work(m: u32, s: usize) -> Result<()> {
    // C(m + s − 1, m) computed in floating point
    let count = (1..=m as usize).fold(1.0f64, |c, i| c * (s - 1 + i) as f64 / i as f64);
    if count > MAX_COMPOSITIONS {
        return Err(Error::invalid(
            "t-value",
            format!("m = {m} in {s} dimensions has {count:.2e} elementary-box shapes, more than {MAX_COMPOSITIONS:.0e}; audit fewer dimensions at a time"),
        ));
    }
    Ok(())
}

/// The estimated nanoseconds of [`t_value_of_points`] on 2^m points in s dimensions, one
/// core: at most every composition of k = m, m − 1, ..., 0 into s parts (C(m + s, s) shapes
/// in all), each a pass over the n·s digits, at 2 ns a digit (calibrated by
/// `samplekit-bench`'s `calibrate` example).
pub fn work(m: u32, s: usize) -> f64 {
    let shapes = (1..=s).fold(1.0f64, |c, i| c * (m as usize + i) as f64 / i as f64);
    2.0 * (1u64 << m) as f64 * s as f64 * shapes + 1e4
}

/// Every composition of `total` into `parts` non-negative parts.
fn compositions(total: u32, parts: usize, f: &mut impl FnMut(&[u32]) -> bool) -> bool {
    fn rec(
        left: u32,
        slot: usize,
        cur: &mut Vec<u32>,
        parts: usize,
        f: &mut impl FnMut(&[u32]) -> bool,
    ) -> bool {
        if slot + 1 == parts {
            cur.push(left);
            let ok = f(cur);
            cur.pop();
            return ok;
        }
        for q in 0..=left {
            cur.push(q);
            let ok = rec(left - q, slot + 1, cur, parts, f);
            cur.pop();
            if !ok {
                return false;
            }
        }
        true
    }
    rec(total, 0, &mut Vec::with_capacity(parts), parts, f)
}

/// Whether the t-value of n points in s dimensions can be computed: n a power of two up to
/// 2^MAX_M, and the work of the search within its bound. Returns m = log2 n.
pub fn check_shape(n: usize, s: usize) -> Result<u32> {
    if !n.is_power_of_two() || n > 1 << MAX_M {
        return Err(Error::range(
            "n",
            n,
            format!("a power of two up to 2^{MAX_M} points for a base-2 t-value"),
        ));
    }
    let m = n.trailing_zeros();
    check_work(m, s)?;
    Ok(m)
}

/// The t-value of 2^m points in base 2 (n must be a power of two).
///
/// ```
/// use samplekit::metrics::tvalue::t_value_of_points;
/// use samplekit::metrics::Points;
/// use samplekit::{generate, GenerateRequest, Options, Value};
///
/// // the first 2^m unscrambled Sobol' points of dimensions 1-2 are a (0, m, 2)-net
/// let mut o = Options::new();
/// o.set("scramble", Value::Str("none".into()));
/// let x = generate(&GenerateRequest::new("sobol", 256, 2).options(o))?;
/// assert_eq!(t_value_of_points(&Points::new(&x.data, 256, 2)?)?, 0);
/// # Ok::<(), samplekit::Error>(())
/// ```
pub fn t_value_of_points(points: &Points) -> Result<u32> {
    let s = points.d();
    let n = points.n();
    let m = check_shape(n, s)?;
    // the first m binary digits of every coordinate
    let digits: Vec<u32> = points
        .data()
        .iter()
        .map(|&x| ((x * (1u64 << m) as f64) as u64).min((1u64 << m) - 1) as u32)
        .collect();
    let mut counts = vec![0u32; n];
    for t in 0..=m {
        let k = m - t;
        let ok = compositions(k, s, &mut |q| {
            let boxes = 1usize << k;
            counts[..boxes].fill(0);
            for i in 0..n {
                let mut b = 0usize;
                for (j, &qj) in q.iter().enumerate() {
                    b = (b << qj) | (digits[i * s + j] >> (m - qj)) as usize;
                }
                counts[b] += 1;
            }
            counts[..boxes].iter().all(|&c| c == 1 << t)
        });
        if ok {
            return Ok(t);
        }
    }
    Ok(m)
}

/// The t-value of the digital net with generator matrices `rows[k][r]` (row r of Cₖ as a bit
/// mask over the m input digits, r = 0 the most significant output digit).
pub fn t_value_of_matrices(rows: &[Vec<u64>], m: u32) -> Result<u32> {
    if m == 0 || m > 63 {
        return Err(Error::range("m", m, "1..=63"));
    }
    if rows.iter().any(|r| r.len() < m as usize) {
        return Err(Error::invalid(
            "matrices",
            format!("every matrix needs {m} rows"),
        ));
    }
    let s = rows.len();
    if s == 0 {
        return Err(Error::invalid("matrices", "at least one matrix is needed"));
    }
    check_work(m, s)?;
    for t in 0..=m {
        let ok = compositions(m - t, s, &mut |q| {
            let mut basis: Vec<u64> = Vec::with_capacity(m as usize);
            for (k, &qk) in q.iter().enumerate() {
                for &row in &rows[k][..qk as usize] {
                    let mut v = row;
                    for &b in &basis {
                        v = v.min(v ^ b);
                    }
                    if v == 0 {
                        return false;
                    }
                    basis.push(v);
                    basis.sort_unstable_by(|a, b| b.cmp(a));
                }
            }
            true
        });
        if ok {
            return Ok(t);
        }
    }
    Ok(m)
}

/// The m×m generator matrices of Sobol' dimensions `dims` (0-based, Joe–Kuo), as rows.
pub fn sobol_matrices(dims: &[usize], m: u32) -> Result<Vec<Vec<u64>>> {
    if m == 0 || m > 32 {
        return Err(Error::range("m", m, "1..=32 for 32-bit Sobol' matrices"));
    }
    dims.iter()
        .map(|&j| {
            if j >= SOBOL_MAX_DIM {
                return Err(Error::range("dimension", j, format!("0..{SOBOL_MAX_DIM}")));
            }
            let cols = columns32(j);
            Ok((0..m)
                .map(|r| {
                    (0..m).fold(0u64, |acc, c| {
                        acc | ((((cols[c as usize] >> (31 - r)) & 1) as u64) << c)
                    })
                })
                .collect())
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::points::{generate, GenerateRequest};
    use crate::{Options, Value};

    fn sobol_points(m: u32, dims: &[usize]) -> Vec<f64> {
        let d = dims.iter().max().unwrap() + 1;
        let opts = Options::from_pairs(
            "sobol",
            crate::points::pattern("sobol").unwrap().options,
            vec![("scramble".into(), Value::Str("none".into()))],
        )
        .unwrap();
        let set = generate(&GenerateRequest::new("sobol", 1 << m, d).options(opts)).unwrap();
        (0..set.n)
            .flat_map(|i| dims.iter().map(move |&k| (i, k)))
            .map(|(i, k)| set.row(i)[k])
            .collect()
    }

    #[test]
    fn first_two_sobol_dimensions_are_0_nets() {
        for m in 1..=12 {
            let rows = sobol_matrices(&[0, 1], m).unwrap();
            assert_eq!(t_value_of_matrices(&rows, m).unwrap(), 0, "m={m}");
            let pts = sobol_points(m, &[0, 1]);
            let p = Points::new(&pts, 1 << m, 2).unwrap();
            assert_eq!(t_value_of_points(&p).unwrap(), 0, "m={m}");
        }
    }

    #[test]
    fn points_and_matrices_agree_on_higher_pairs() {
        let mut positive = 0;
        for dims in [[2usize, 3], [1, 4], [5, 9], [10, 20]] {
            for m in [6u32, 10] {
                let rows = sobol_matrices(&dims, m).unwrap();
                let tm = t_value_of_matrices(&rows, m).unwrap();
                let pts = sobol_points(m, &dims);
                let tp = t_value_of_points(&Points::new(&pts, 1 << m, 2).unwrap()).unwrap();
                assert_eq!(tm, tp, "dims {dims:?} m={m}");
                positive += (tm > 0) as usize;
            }
        }
        assert!(positive > 0, "some pair of higher dimensions has t > 0");
    }

    #[test]
    fn a_random_set_is_a_poor_net() {
        let data: Vec<f64> = (0..512)
            .map(|i| crate::math::hash::uniform(1, 0, i))
            .collect();
        let t = t_value_of_points(&Points::new(&data, 256, 2).unwrap()).unwrap();
        assert!(t >= 4, "{t}");
        assert!(t_value_of_points(&Points::new(&data[..6], 3, 2).unwrap()).is_err());
        // too many shapes: an error, not an endless loop
        let wide = vec![0.5; 64 * 1024];
        assert!(t_value_of_points(&Points::new(&wide, 1024, 64).unwrap()).is_err());
        assert!(t_value_of_matrices(&[], 4).is_err());
    }
}
