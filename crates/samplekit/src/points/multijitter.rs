//! Correlated multi-jittered sampling (Kensler 2013, "Correlated Multi-Jittered Sampling",
//! Pixar Technical Memo 13-01; multi-jittered: Chiu, Shirley & Wang 1994).
//!
//! For n points choose m = ⌊√n⌋ columns and q = ⌈n/m⌉ rows. Point s (after a random
//! permutation of the indices) sits in coarse cell (sx, sy) = (πₓ(s mod m), ⌊s/m⌋) and in fine
//! strata x ∈ [(sx·q + π_y(sy))/n…), y ∈ [s/n, (s+1)/n): x = (sx + (π_y(sy) + jₓ)/q)/m,
//! y = (s + j_y)/n. "Correlated": the same column permutation πₓ for every row and the same
//! row permutation π_y for every column (Kensler's choice; `correlated = false` draws them per
//! row/column, the original multi-jittered). For n = m·q the set is stratified in the m × q
//! grid and in n strips of each axis.
//!
//! d > 2: dimensions (2k, 2k+1) form independent CMJ patterns (seed per pair); an odd last
//! dimension is a 1D jittered Latin stratification. Cost: O(1) expected per point.

use super::{allocate, count, fill_rows, in_stratum, GenerateRequest, PointSet};
use crate::error::Result;
use crate::math::hash::{hash2, hash3, uniform};
use crate::math::permutation::permute;

/// The 2D CMJ point s of n, for pattern key `key`.
pub fn cmj2(s: u64, n: u64, key: u64, correlated: bool) -> (f64, f64) {
    let m = ((n as f64).sqrt().floor() as u64).max(1);
    let q = n.div_ceil(m);
    let s = permute(s, n, hash2(key, 1));
    let (col, row) = (s % m, s / m);
    // one column (row) permutation for all rows (columns) when correlated, else one each
    let key_of = |axis: u64, other: u64| {
        if correlated {
            hash2(key, axis)
        } else {
            hash3(key, axis, other)
        }
    };
    let sx = permute(col, m, key_of(2, row));
    let sy = permute(row, q, key_of(3, col));
    let jx = uniform(key, 4, s);
    let jy = uniform(key, 5, s);
    // x lies in fine stratum sx·q + sy of n' = m·q, with jitter jx inside it
    let x = in_stratum(sx * q + sy, jx, m * q);
    let y = in_stratum(s, jy, n);
    (x, y)
}

pub(crate) fn run(req: &GenerateRequest, _: &crate::cancel::Cancel) -> Result<PointSet> {
    count(req.n)?;
    let n = req.n;
    let correlated = req.opts()?.bool("correlated")?;
    let seed = req.seed;
    let mut data = allocate(n, req.d, req.memory_limit)?;
    let d = req.d;
    fill_rows(&mut data, d, 0, |i, j| {
        let key = hash2(seed, (j / 2) as u64);
        if j % 2 == 0 && j + 1 == d {
            // lone last dimension: jittered Latin strata
            return in_stratum(permute(i, n, hash2(key, 7)), uniform(key, 6, i), n);
        }
        let (x, y) = cmj2(i, n, key, correlated);
        if j % 2 == 0 {
            x
        } else {
            y
        }
    });
    Ok(PointSet {
        n: n as usize,
        d,
        data,
    })
}
