//! Progressive multi-jittered (0,2) sequences (Christensen, Kensler & Kilpatrick 2018,
//! "Progressive Multi-Jittered Sample Sequences", EGSR), generated with the decoupled
//! strata search of Pharr (2019, "Efficient Generation of Points that Satisfy Two-Dimensional
//! Elementary Intervals", JCGT 8(1)).
//!
//! Construction, going from 2^k to 2^(k+1) points (K = k+1 bits per axis):
//! * k even (4^m → 2·4^m): new point i goes to the sub-cell (on the 2^(m+1) grid) diagonally
//!   opposite the sub-cell of point i − 2^k;
//! * k odd (2·4^m → 4^(m+1)): point i − 2^k's sub-cell is flipped in x or in y (a random
//!   choice per point), and in the last quarter each coarse cell's remaining sub-cell is used.
//!
//! Fixing the sub-cell fixes the top bits of both coordinates; every elementary interval with
//! more x-resolution than the sub-cell then constrains only x, and every one with more
//! y-resolution only y (Pharr's observation). So the finest x stratum (1/2^K) is found by a
//! depth-first search over the remaining x bits that skips occupied elementary intervals, the
//! same for y, and the point is jittered uniformly inside the chosen strata.
//!
//! Guarantees: for every m, the first 2^m points form a (0,m,2)-net in base 2 (one point in
//! each of the 2^m elementary intervals of every shape); the first 2^(2m) are also stratified
//! on the 2^m × 2^m grid. The sequence depends on the points before it, so it is generated as a
//! whole: point i is a pure function of (i, seed) computed with its prefix, and a prefix of a
//! longer sequence equals the shorter one. Cost O(n log n) time, O(n log n) bits of memory.
//! d > 2: pairs of dimensions (2k, 2k+1) are independent PMJ02 sequences (seed per pair), an
//! odd last dimension is the x of one more.

use super::{allocate, count, GenerateRequest, PointSet};
use crate::error::{Error, Result};
use crate::math::hash::{hash2, hash3, hash4, to_unit};

/// The largest supported count, 2^24.
pub const MAX_POINTS: u64 = 1 << 24;

struct Occupancy {
    k: u32,
    /// occ[a]: bit (xcell << (k − a)) | ycell for the shape 2^a × 2^(k−a)
    occ: Vec<Vec<u64>>,
}

impl Occupancy {
    fn new(k: u32) -> Self {
        let words = (1usize << k).div_ceil(64);
        Occupancy {
            k,
            occ: vec![vec![0u64; words]; k as usize + 1],
        }
    }
    #[inline]
    fn index(&self, a: u32, xcell: u64, ycell: u64) -> usize {
        ((xcell << (self.k - a)) | ycell) as usize
    }
    #[inline]
    fn taken(&self, a: u32, xcell: u64, ycell: u64) -> bool {
        let b = self.index(a, xcell, ycell);
        self.occ[a as usize][b / 64] >> (b % 64) & 1 == 1
    }
    /// Marks the point with K-bit coordinates (x, y) in every shape.
    fn insert(&mut self, x: u64, y: u64) {
        let k = self.k;
        for a in 0..=k {
            let b = self.index(a, x >> (k - a), y >> a);
            self.occ[a as usize][b / 64] |= 1 << (b % 64);
        }
    }
}

/// Depth-first search for a free finest stratum along one axis. `known` holds the top `kb`
/// bits of this axis; `other` holds the top `ko` bits of the other axis. Level t (t bits of
/// this axis) checks the shape with t bits here and K − t bits on the other axis, which must
/// be ≤ ko. `along_x` says which axis this is. Returns the K-bit coordinate.
#[allow(clippy::too_many_arguments)]
fn search(
    occ: &Occupancy,
    along_x: bool,
    prefix: u64,
    t: u32,
    other: u64,
    ko: u32,
    rnd: u64,
) -> Option<u64> {
    let k = occ.k;
    if t == k {
        return Some(prefix);
    }
    let first = (rnd >> t) & 1;
    for b in [first, first ^ 1] {
        let p = (prefix << 1) | b;
        let t1 = t + 1;
        let other_bits = k - t1; // resolution of the other axis in this shape
        debug_assert!(other_bits <= ko);
        let oc = other >> (ko - other_bits);
        let taken = if along_x {
            occ.taken(t1, p, oc)
        } else {
            occ.taken(k - t1, oc, p)
        };
        if !taken {
            if let Some(v) = search(occ, along_x, p, t1, other, ko, rnd) {
                return Some(v);
            }
        }
    }
    None
}

/// The first `n` points of the PMJ02 sequence of `seed`, as (x, y) pairs.
pub fn pmj02(n: usize, seed: u64) -> Result<Vec<[f64; 2]>> {
    if n as u64 > MAX_POINTS {
        return Err(Error::range(
            "n",
            n,
            format!("at most 2^24 = {MAX_POINTS} for pmj02"),
        ));
    }
    let mut pts: Vec<[f64; 2]> = Vec::with_capacity(n);
    if n == 0 {
        return Ok(pts);
    }
    pts.push([to_unit(hash3(seed, 0, 1)), to_unit(hash3(seed, 0, 2))]);
    // The sub-cell flip chosen for each point of the third quarter (true: x flipped).
    let mut flipped_x: Vec<bool> = Vec::new();
    let mut big_k = 1u32;
    while pts.len() < n {
        let k = big_k - 1; // 2^k points exist
        let old = 1usize << k;
        let mut occ = Occupancy::new(big_k);
        let scale = (1u64 << big_k) as f64;
        let fix = |v: f64| ((v * scale) as u64).min((1u64 << big_k) - 1);
        for p in &pts {
            occ.insert(fix(p[0]), fix(p[1]));
        }
        let half = big_k.div_ceil(2); // sub-cell resolution bits m+1
        if k % 2 == 1 {
            flipped_x = vec![false; old / 2];
        }
        let end = (2 * old).min(n);
        for i in old..end {
            let sub = |p: &[f64; 2]| {
                (
                    (p[0] * (1u64 << half) as f64) as u64,
                    (p[1] * (1u64 << half) as f64) as u64,
                )
            };
            // the candidate sub-cells, in the order to try, and whether each flips x
            let alternatives: Vec<(u64, u64, bool)> = if k.is_multiple_of(2) {
                let (bx, by) = sub(&pts[i - old]);
                vec![(bx ^ 1, by ^ 1, false)]
            } else {
                let quarter = old / 2;
                let r = i - old;
                if r < quarter {
                    let (bx, by) = sub(&pts[r]);
                    let xfirst = hash3(seed, i as u64, 3) & 1 == 1;
                    let mut v = vec![(bx ^ 1, by, true), (bx, by ^ 1, false)];
                    if !xfirst {
                        v.swap(0, 1);
                    }
                    v
                } else {
                    let j = r - quarter;
                    let (bx, by) = sub(&pts[j]);
                    vec![if flipped_x[j] {
                        (bx, by ^ 1, false)
                    } else {
                        (bx ^ 1, by, true)
                    }]
                }
            };
            let mut placed = None;
            for &(sx, sy, fx) in &alternatives {
                let rx = hash3(seed, i as u64, 4);
                let ry = hash3(seed, i as u64, 5);
                let x = search(&occ, true, sx, half, sy, half, rx);
                let y = search(&occ, false, sy, half, sx, half, ry);
                if let (Some(x), Some(y)) = (x, y) {
                    placed = Some((x, y, fx));
                    break;
                }
            }
            let (x, y, fx) = placed.ok_or_else(|| {
                Error::invalid(
                    "pmj02",
                    format!("no free stratum for point {i} (seed {seed}); please report"),
                )
            })?;
            if k % 2 == 1 && i - old < old / 2 {
                flipped_x[i - old] = fx;
            }
            occ.insert(x, y);
            let jx = to_unit(hash4(seed, i as u64, 6, 0));
            let jy = to_unit(hash4(seed, i as u64, 7, 0));
            pts.push([
                super::in_stratum(x, jx, 1 << big_k),
                super::in_stratum(y, jy, 1 << big_k),
            ]);
        }
        big_k += 1;
    }
    Ok(pts)
}

pub(crate) fn run(req: &GenerateRequest, _: &crate::cancel::Cancel) -> Result<PointSet> {
    let n = count(req.n)?;
    let total = req
        .start
        .checked_add(req.n)
        .filter(|&t| t <= MAX_POINTS)
        .ok_or_else(|| {
            Error::range(
                "start + n",
                req.start as u128 + req.n as u128,
                format!("at most 2^24 = {MAX_POINTS} for pmj02"),
            )
        })?;
    let mut data = allocate(req.n, req.d, req.memory_limit)?;
    let pairs = req.d.div_ceil(2);
    let seqs: Vec<Result<Vec<[f64; 2]>>> = {
        use rayon::prelude::*;
        (0..pairs)
            .into_par_iter()
            .map(|p| pmj02(total as usize, hash2(req.seed, p as u64)))
            .collect()
    };
    for (p, seq) in seqs.into_iter().enumerate() {
        let seq = seq?;
        for r in 0..n {
            let pt = seq[req.start as usize + r];
            data[r * req.d + 2 * p] = pt[0];
            if 2 * p + 1 < req.d {
                data[r * req.d + 2 * p + 1] = pt[1];
            }
        }
    }
    Ok(PointSet { n, d: req.d, data })
}
