//! The direct O(n²d) double sum of the L2 kernels: jobs of rows against tiles of columns,
//! vectorised through `simd::dispatch!` (the AVX-512 version is `simd::x86::l2`).

use super::{pair, L2Kind};
use crate::cancel::Cancel;
use crate::error::Result;
use crate::math::sum::Sum;
use crate::metrics::Points;
use rayon::prelude::*;

/// Rows per parallel job of the direct double sum, and the number of j processed per pass
/// over those rows (so the j columns stay in L1 while every row of the job uses them).
const ROWS: usize = 32;
const JTILE: usize = 256;

/// The vectorised kernels are rewritten so each costs as few vector operations per pair and
/// coordinate as possible, with per-point parts precomputed: a coordinate value v(x), a j-side
/// term e(x) and an i-side term c(x), combined by [`row_lanes_body`]:
///
/// * `l2star`: 1 − max(x, y) = min(1 − x, 1 − y): v = 1 − x, one `min`;
/// * `cd`: with |x − y| = x + y − 2 min(x, y), K = c(x) + e(y) + min(x, y), where
///   c = 1 + ½|x − ½| − ½x and e = ½|y − ½| − ½y;
/// * `md`: K = c(x) − e(y) + t(½t − ¾), c = 15/8 − ¼|x − ½|, e = ¼|y − ½|;
/// * the others use t = |x − y| directly.
pub(super) fn value(kind: L2Kind, x: f64) -> f64 {
    match kind {
        L2Kind::L2Star => 1.0 - x,
        _ => x,
    }
}

/// The j-side term e(x) (see [`value`]).
pub(super) fn aux(kind: L2Kind, x: f64) -> f64 {
    match kind {
        L2Kind::Centered => 0.5 * (x - 0.5).abs() - 0.5 * x,
        L2Kind::Mixture => 0.25 * (x - 0.5).abs(),
        _ => 0.0,
    }
}

/// The i-side term c(x) (see [`value`]).
pub(super) fn base(kind: L2Kind, x: f64) -> f64 {
    match kind {
        L2Kind::Centered => 1.0 + 0.5 * (x - 0.5).abs() - 0.5 * x,
        L2Kind::Mixture => 15.0 / 8.0 - 0.25 * (x - 0.5).abs(),
        _ => 0.0,
    }
}

/// Σᵢ Σⱼ Πₖ K(xᵢₖ, xⱼₖ) by rows: row i adds K(xᵢ, xᵢ) + 2 Σ_{j<i}. Jobs of `ROWS` rows sweep
/// the earlier points a tile at a time; per-row results are merged in row order, so the value
/// does not depend on the thread count.
pub(super) fn pair_sum(points: &Points, kind: L2Kind, cancel: &Cancel) -> Result<Sum> {
    #[cfg(target_arch = "x86_64")]
    if crate::simd::x86::l2::available(points.d()) {
        return crate::simd::x86::l2::pair_sum(points, kind, cancel);
    }
    portable_pair_sum(points, kind, cancel)
}

/// [`pair_sum`] without AVX-512: the kernels of [`value`], auto-vectorised.
pub(crate) fn portable_pair_sum(points: &Points, kind: L2Kind, cancel: &Cancel) -> Result<Sum> {
    let n = points.n();
    let d = points.d();
    let raw: Vec<Vec<f64>> = (0..d).map(|k| points.column(k)).collect();
    let per = |f: fn(L2Kind, f64) -> f64| -> Vec<Vec<f64>> {
        raw.iter()
            .map(|c| c.iter().map(|&x| f(kind, x)).collect())
            .collect()
    };
    let cols = Tiled::new(&per(value));
    let auxs = Tiled::new(&per(aux));
    let bases = per(base);
    by_row_jobs(n, ROWS, cancel, |rows| {
        let at = |m: &[Vec<f64>], i: usize| -> Vec<f64> { m.iter().map(|c| c[i]).collect() };
        let xs: Vec<Vec<f64>> = rows.clone().map(|i| cols.point(i)).collect();
        let bs: Vec<Vec<f64>> = rows.clone().map(|i| at(&bases, i)).collect();
        let mut lanes = vec![Lanes::default(); rows.len()];
        let mut start = 0;
        while start < rows.end {
            let stop = (start + JTILE).min(rows.end);
            for (r, i) in rows.clone().enumerate() {
                let end = stop.min(i);
                if end > start {
                    row_lanes(
                        kind,
                        &xs[r],
                        &bs[r],
                        &cols,
                        &auxs,
                        start,
                        end,
                        &mut lanes[r],
                    );
                }
            }
            start = stop;
        }
        let mut acc = Sum::default();
        for (r, l) in lanes.iter().enumerate() {
            let s = l.total();
            acc = acc.merge(s).merge(s); // 2 Σ_{j<i}
            acc.add(diagonal(kind, &at(&raw, rows.start + r)));
        }
        Ok(acc)
    })
}

/// K(xᵢ, xᵢ), the diagonal term of point x.
pub(crate) fn diagonal(kind: L2Kind, x: &[f64]) -> f64 {
    x.iter()
        .map(|&x| pair(kind, x, (x - 0.5).abs(), x, (x - 0.5).abs()))
        .product()
}

/// The sum over jobs of `per` consecutive rows of n of `f(rows)`, in parallel (the later
/// jobs, which have more work, handed out first), merged in row order so that the value does
/// not depend on the thread count; `cancel` is polled before each job.
pub(crate) fn by_row_jobs(
    n: usize,
    per: usize,
    cancel: &Cancel,
    f: impl Fn(std::ops::Range<usize>) -> Result<Sum> + Sync,
) -> Result<Sum> {
    let per_job: Vec<Result<Sum>> = (0..n.div_ceil(per))
        .into_par_iter()
        .rev()
        .map(|job| {
            cancel.check()?;
            f(job * per..((job + 1) * per).min(n))
        })
        .collect();
    let mut total = Sum::default();
    for s in per_job.into_iter().rev() {
        total = total.merge(s?);
    }
    Ok(total)
}

/// Points per register block of the pair loop.
pub(crate) const W: usize = 64;

/// Columns stored by blocks of `W` points, the d coordinates of a block one after another
/// (`data[(b·d + k)·W + l]` is coordinate k of point b·W + l), so the pair loop walks one
/// pointer with no bounds checks; the last partial block is padded with zeros.
/// The values start `off` elements into the allocation, at a 64-byte boundary, so that no
/// 512-bit load of the pair loop straddles two cache lines.
pub(crate) struct Tiled {
    d: usize,
    buf: Vec<f64>,
    off: usize,
}

impl Tiled {
    fn new(cols: &[Vec<f64>]) -> Tiled {
        let mut t = Tiled::zeros(cols[0].len(), cols.len());
        for (k, c) in cols.iter().enumerate() {
            for (i, &v) in c.iter().enumerate() {
                t.set(i, k, v);
            }
        }
        t
    }
    /// n points of d zero coordinates.
    pub(crate) fn zeros(n: usize, d: usize) -> Tiled {
        let buf = vec![0.0; n.div_ceil(W) * d * W + 7];
        let off = buf.as_ptr().align_offset(64).min(7);
        Tiled { d, buf, off }
    }
    /// Sets coordinate k of point i.
    #[inline(always)]
    pub(crate) fn set(&mut self, i: usize, k: usize, v: f64) {
        self.buf[self.off + ((i / W) * self.d + k) * W + i % W] = v;
    }
    #[inline(always)]
    pub(crate) fn data(&self) -> &[f64] {
        &self.buf[self.off..]
    }
    fn get(&self, i: usize, k: usize) -> f64 {
        self.data()[((i / W) * self.d + k) * W + i % W]
    }
    fn point(&self, i: usize) -> Vec<f64> {
        (0..self.d).map(|k| self.get(i, k)).collect()
    }
}

#[inline(always)]
#[allow(clippy::too_many_arguments)]
pub(super) fn row_lanes_body(
    kind: L2Kind,
    xi: &[f64],
    bi: &[f64],
    cols: &Tiled,
    auxs: &Tiled,
    start: usize,
    end: usize,
    lanes: &mut Lanes,
) {
    // branch-free min (f64::min's NaN handling costs two extra instructions; values are finite)
    let min = |a: f64, b: f64| if a < b { a } else { b };
    match kind {
        L2Kind::L2Star => pairs_range(xi, bi, cols, auxs, start, end, lanes, |u, _, v, _| {
            min(u, v)
        }),
        L2Kind::Centered => pairs_range(xi, bi, cols, auxs, start, end, lanes, |x, c, y, e| {
            c + e + min(x, y)
        }),
        L2Kind::WrapAround => pairs_range(xi, bi, cols, auxs, start, end, lanes, |x, _, y, _| {
            let t = (x - y).abs();
            1.5 - t * (1.0 - t)
        }),
        L2Kind::Mixture => pairs_range(xi, bi, cols, auxs, start, end, lanes, |x, c, y, e| {
            let t = (x - y).abs();
            (c - e) + t * (0.5 * t - 0.75)
        }),
        L2Kind::Symmetric => pairs_range(xi, bi, cols, auxs, start, end, lanes, |x, _, y, _| {
            1.0 - (x - y).abs()
        }),
        L2Kind::Periodic => pairs_range(xi, bi, cols, auxs, start, end, lanes, |x, _, y, _| {
            let t = (x - y).abs();
            0.5 - t + t * t
        }),
    }
}

/// Adds Πₖ f(xᵢₖ, bᵢₖ, xⱼₖ, aⱼₖ) for start ≤ j < end into the lanes (`start` a multiple of
/// `W`): `W` values of j at a time held in registers across all k, the last partial block
/// masked.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
pub(super) fn pairs_range<F: Fn(f64, f64, f64, f64) -> f64>(
    xi: &[f64],
    bi: &[f64],
    cols: &Tiled,
    auxs: &Tiled,
    start: usize,
    end: usize,
    lanes: &mut Lanes,
    f: F,
) {
    let d = xi.len();
    // the products of the block at jb: eight separate vectors, so they live in registers
    // across the k loop (a macro, not a closure: returned arrays would be spilled)
    macro_rules! block {
        ($jb:expr) => {{
            let base = ($jb / W) * d * W;
            let ys = &cols.data()[base..base + d * W];
            let es = &auxs.data()[base..base + d * W];
            let (mut p0, mut p1, mut p2, mut p3) =
                ([1.0f64; 8], [1.0f64; 8], [1.0f64; 8], [1.0f64; 8]);
            let (mut p4, mut p5, mut p6, mut p7) =
                ([1.0f64; 8], [1.0f64; 8], [1.0f64; 8], [1.0f64; 8]);
            for ((y, e), (&x, &b)) in ys
                .chunks_exact(W)
                .zip(es.chunks_exact(W))
                .zip(xi.iter().zip(bi))
            {
                for l in 0..8 {
                    p0[l] *= f(x, b, y[l], e[l]);
                    p1[l] *= f(x, b, y[8 + l], e[8 + l]);
                    p2[l] *= f(x, b, y[16 + l], e[16 + l]);
                    p3[l] *= f(x, b, y[24 + l], e[24 + l]);
                    p4[l] *= f(x, b, y[32 + l], e[32 + l]);
                    p5[l] *= f(x, b, y[40 + l], e[40 + l]);
                    p6[l] *= f(x, b, y[48 + l], e[48 + l]);
                    p7[l] *= f(x, b, y[56 + l], e[56 + l]);
                }
            }
            [p0, p1, p2, p3, p4, p5, p6, p7]
        }};
    }
    let mut jb = start;
    while jb + W <= end {
        let p = block!(jb);
        for m in 0..4 {
            for l in 0..8 {
                lanes.acc[8 * m + l] += p[m][l] + p[m + 4][l];
            }
        }
        jb += W;
    }
    if jb < end {
        // the last, partial block the same way, the lanes at or past `end` dropped (the
        // zero padding of `Tiled` gives finite values in every kernel)
        let p = block!(jb);
        let keep = |lane: usize, v: f64| if jb + lane < end { v } else { 0.0 };
        for m in 0..4 {
            for l in 0..8 {
                lanes.acc[8 * m + l] +=
                    keep(8 * m + l, p[m][l]) + keep(32 + 8 * m + l, p[m + 4][l]);
            }
        }
    }
}

crate::simd::dispatch!(row_lanes, row_lanes_body, (kind: L2Kind, xi: &[f64], bi: &[f64], cols: &Tiled, auxs: &Tiled, start: usize, end: usize, lanes: &mut Lanes), []);

/// 32 plain accumulators (four vectors of eight, so the additions do not wait on each other).
/// One row adds at most n positive terms of similar size, so their rounding error stays near
/// √(n/32) ulps; rows are then combined with compensated sums.
#[derive(Clone, Copy)]
pub(crate) struct Lanes {
    acc: [f64; 32],
}

impl Default for Lanes {
    fn default() -> Self {
        Lanes { acc: [0.0; 32] }
    }
}

impl Lanes {
    fn total(&self) -> Sum {
        self.acc.iter().copied().sum()
    }
}
