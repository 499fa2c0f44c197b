//! The double sum Σᵢ Σⱼ Πₖ K(xᵢₖ, xⱼₖ) of the L2 discrepancies with AVX-512: the same value
//! as the portable kernel of [`crate::metrics::l2`], with fewer operations per pair and coordinate.
//!
//! * **Sorted by the first coordinate.** For j before i in that order xⱼ₀ ≤ xᵢ₀, so the first
//!   factor needs no min, max or |·|: for `l2star` it is 1 − xᵢ₀ for every j (a weight of the
//!   row), for the others one or two operations.
//! * **Kernels rewritten** with per-point parts precomputed, t = |x − y|, m = min(x, y):
//!   - `l2star`: 1 − max(x, y) = min(1 − x, 1 − y);
//!   - `cd`, `sd`: c(x) + e(y) + min(x', y'), a sum of a row part, a column part and a min;
//!   - `wd`, `periodic`: 3/2 − t(1 − t) = 5/4 + v² and ½ − t + t² = ¼ + v², where
//!     v = (x + ½ − y) − round(x + ½ − y) = ±(t − ½) is one `vreducepd`;
//!   - `md`: with t = x + y − 2m and t² = x² + y² − 2xy, 15/8 − ¼a − ¼b − ¾t + ½t² =
//!     e(x) + e(y) + 3/2·m − xy, e(x) = 15/16 − ¼|x − ½| − ¾x + ½x².
//! * **Two rows at a time** against 64 columns held in registers (16 products), so each
//!   column vector loaded serves two rows; the last factor is multiplied into the row sums
//!   by one FMA.
//!
//! Operations per 8 pairs at d = 8: `l2star` 13 (was 16), `cd` 29 (32), `wd` 30 (40), `md`
//! 37 (48).
//!
//! Rows are handed out in jobs of [`ROWS`]; each job sweeps the earlier points a tile of
//! [`JTILE`] at a time (the tile stays in L1) and its rows' sums are merged in row order, so
//! the value does not depend on the thread count.

use crate::cancel::Cancel;
use crate::error::Result;
use crate::math::sum::Sum;
use crate::metrics::l2::{by_row_jobs, diagonal, L2Kind, Tiled, W};
use crate::metrics::Points;
use std::arch::x86_64::*;

const ROWS: usize = 32;
const JTILE: usize = 256;
/// Per-point values of a kernel (row side and column side).
const RV: usize = 3;
/// Vectors of 8 columns per block (`W` = 64 columns).
const V: usize = W / 8;

/// A kernel: the factor of coordinate 0 (`first`, sorted: xⱼ₀ ≤ xᵢ₀) and of the others
/// (`rest`), from the row values `r` (broadcast) and the column vectors `y`, which `row` and
/// `col` compute from a coordinate x (`first` for coordinate 0). With `WEIGHTED` the first
/// factor is the row weight `row(xᵢ₀, true)[0]` and the product starts at coordinate 1.
trait Kernel {
    /// Column arrays read (the leading values of `col`).
    const LOADS: usize;
    const WEIGHTED: bool = false;
    fn row(x: f64, first: bool) -> [f64; RV];
    fn col(x: f64, first: bool) -> [f64; RV];
    unsafe fn first(r: &[__m512d; RV], y: &[__m512d; RV]) -> __m512d;
    unsafe fn rest(r: &[__m512d; RV], y: &[__m512d; RV]) -> __m512d;
}

/// `l2star`: 1 − max(x, y) = min(1 − x, 1 − y); the first factor 1 − xᵢ₀ weighs the row.
struct L2StarK;
impl Kernel for L2StarK {
    const LOADS: usize = 1;
    const WEIGHTED: bool = true;
    fn row(x: f64, _: bool) -> [f64; RV] {
        [1.0 - x, 0.0, 0.0]
    }
    fn col(x: f64, _: bool) -> [f64; RV] {
        [1.0 - x, 0.0, 0.0]
    }
    #[inline(always)]
    unsafe fn first(r: &[__m512d; RV], y: &[__m512d; RV]) -> __m512d {
        // SAFETY: AVX-512 register operations; only `job_lanes` calls this, with them enabled.
        unsafe { Self::rest(r, y) }
    }
    #[inline(always)]
    unsafe fn rest(r: &[__m512d; RV], y: &[__m512d; RV]) -> __m512d {
        // SAFETY: AVX-512 register operations; only `job_lanes` calls this, with them enabled.
        unsafe { _mm512_min_pd(r[0], y[0]) }
    }
}

/// `cd` (`SYM` false) and `sd` (true): r₁ + y₁ + min(r₀, y₀); sorted first factor r₁ + y₀.
/// * cd: c(x) + e(y) + min(x, y) with c = 1 + ½|x − ½| − ½x, e = ½|y − ½| − ½y (from
///   |x − y| = x + y − 2 min(x, y)); first factor c(x) + (e(y) + y);
/// * sd: 1 − |x − y| = (½ − x) + (½ − y) + min(2x, 2y); first factor (1 − x) + y.
struct SumMinK<const SYM: bool>;
impl<const SYM: bool> Kernel for SumMinK<SYM> {
    const LOADS: usize = 2;
    fn row(x: f64, first: bool) -> [f64; RV] {
        if SYM {
            [2.0 * x, if first { 1.0 - x } else { 0.5 - x }, 0.0]
        } else {
            [x, 1.0 + 0.5 * (x - 0.5).abs() - 0.5 * x, 0.0]
        }
    }
    fn col(x: f64, first: bool) -> [f64; RV] {
        if SYM {
            [if first { x } else { 2.0 * x }, 0.5 - x, 0.0]
        } else {
            let e = 0.5 * (x - 0.5).abs() - 0.5 * x;
            [if first { e + x } else { x }, e, 0.0]
        }
    }
    #[inline(always)]
    unsafe fn first(r: &[__m512d; RV], y: &[__m512d; RV]) -> __m512d {
        // SAFETY: AVX-512 register operations; only `job_lanes` calls this, with them enabled.
        unsafe { _mm512_add_pd(r[1], y[0]) }
    }
    #[inline(always)]
    unsafe fn rest(r: &[__m512d; RV], y: &[__m512d; RV]) -> __m512d {
        // SAFETY: AVX-512 register operations; only `job_lanes` calls this, with them enabled.
        unsafe { _mm512_add_pd(_mm512_add_pd(r[1], y[1]), _mm512_min_pd(r[0], y[0])) }
    }
}

/// `wd` (C = 5: 3/2 − t(1 − t) = 5/4 + v²) and `periodic` (C = 1: ½ − t + t² = ¼ + v²),
/// v = reduce(x + ½ − y) = ±(t − ½); the sorted first factor needs no reduction
/// (v = x − ½ − y there).
struct TorusK<const C: i32>;
impl<const C: i32> Kernel for TorusK<C> {
    const LOADS: usize = 1;
    fn row(x: f64, first: bool) -> [f64; RV] {
        [if first { x - 0.5 } else { x + 0.5 }, 0.0, 0.0]
    }
    fn col(x: f64, _: bool) -> [f64; RV] {
        [x, 0.0, 0.0]
    }
    #[inline(always)]
    unsafe fn first(r: &[__m512d; RV], y: &[__m512d; RV]) -> __m512d {
        // SAFETY: AVX-512 register operations; only `job_lanes` calls this, with them enabled.
        unsafe {
            let v = _mm512_sub_pd(r[0], y[0]);
            _mm512_fmadd_pd(v, v, _mm512_set1_pd(C as f64 * 0.25))
        }
    }
    #[inline(always)]
    unsafe fn rest(r: &[__m512d; RV], y: &[__m512d; RV]) -> __m512d {
        // SAFETY: AVX-512 register operations; only `job_lanes` calls this, with them enabled.
        unsafe {
            // imm 0: keep no fraction bits, round to nearest
            let v = _mm512_reduce_pd::<0>(_mm512_sub_pd(r[0], y[0]));
            _mm512_fmadd_pd(v, v, _mm512_set1_pd(C as f64 * 0.25))
        }
    }
}

/// `md`: e(x) + e(y) + 3/2·min(x, y) − xy as r₂ + (y₂ − r₁·y₁) + min(r₀, y₀), from
/// t = x + y − 2 min(x, y) and t² = x² + y² − 2xy, with e(x) = 15/16 − ¼|x − ½| − ¾x + ½x²;
/// sorted first factor e(x) + (e(y) + 3/2·y) − xy.
struct MixtureK;
impl MixtureK {
    fn e(x: f64) -> f64 {
        15.0 / 16.0 - 0.25 * (x - 0.5).abs() - 0.75 * x + 0.5 * x * x
    }
}
impl Kernel for MixtureK {
    const LOADS: usize = 3;
    fn row(x: f64, _: bool) -> [f64; RV] {
        [1.5 * x, x, Self::e(x)]
    }
    fn col(x: f64, first: bool) -> [f64; RV] {
        let e = Self::e(x);
        [1.5 * x, x, if first { e + 1.5 * x } else { e }]
    }
    #[inline(always)]
    unsafe fn first(r: &[__m512d; RV], y: &[__m512d; RV]) -> __m512d {
        // SAFETY: AVX-512 register operations; only `job_lanes` calls this, with them enabled.
        unsafe { _mm512_add_pd(r[2], _mm512_fnmadd_pd(r[1], y[1], y[2])) }
    }
    #[inline(always)]
    unsafe fn rest(r: &[__m512d; RV], y: &[__m512d; RV]) -> __m512d {
        // SAFETY: AVX-512 register operations; only `job_lanes` calls this, with them enabled.
        unsafe {
            let s = _mm512_add_pd(
                _mm512_fnmadd_pd(r[1], y[1], y[2]),
                _mm512_min_pd(r[0], y[0]),
            );
            _mm512_add_pd(s, r[2])
        }
    }
}

/// Whether this module computes the sum (AVX-512 present, d ≥ 2).
pub(crate) fn available(d: usize) -> bool {
    d >= 2 && crate::simd::avx512()
}

/// Σᵢ Σⱼ Πₖ K(xᵢₖ, xⱼₖ) over all ordered pairs, diagonal included. Call only when
/// [`available`].
pub(crate) fn pair_sum(points: &Points, kind: L2Kind, cancel: &Cancel) -> Result<Sum> {
    match kind {
        L2Kind::L2Star => sum::<L2StarK>(points, kind, cancel),
        L2Kind::Centered => sum::<SumMinK<false>>(points, kind, cancel),
        L2Kind::Symmetric => sum::<SumMinK<true>>(points, kind, cancel),
        L2Kind::WrapAround => sum::<TorusK<5>>(points, kind, cancel),
        L2Kind::Periodic => sum::<TorusK<1>>(points, kind, cancel),
        L2Kind::Mixture => sum::<MixtureK>(points, kind, cancel),
    }
}

fn sum<K: Kernel>(points: &Points, kind: L2Kind, cancel: &Cancel) -> Result<Sum> {
    let n = points.n();
    let d = points.d();
    // by (x₀, index), one u128 key per point (+ 0.0 makes −0.0 sort as 0)
    let mut keys: Vec<u128> = (0..n)
        .map(|i| ((points.get(i, 0) + 0.0).to_bits() as u128) << 64 | i as u128)
        .collect();
    keys.sort_unstable();
    let mut sorted = Vec::with_capacity(n * d);
    for &key in &keys {
        sorted.extend_from_slice(points.row(key as u64 as usize));
    }
    let mut cols: Vec<Tiled> = (0..K::LOADS).map(|_| Tiled::zeros(n, d)).collect();
    for (i, p) in sorted.chunks_exact(d).enumerate() {
        for (k, &x) in p.iter().enumerate() {
            for (t, v) in cols.iter_mut().zip(K::col(x, k == 0)) {
                t.set(i, k, v);
            }
        }
    }
    by_row_jobs(n, ROWS, cancel, |rows| {
        let mine = &sorted[rows.start * d..rows.end * d];
        let rowv: Vec<[f64; RV]> = mine
            .iter()
            .enumerate()
            .map(|(c, &x)| K::row(x, c % d == 0))
            .collect();
        let mut lanes = vec![[0.0f64; 32]; rows.len()];
        // SAFETY: `available` checked simd::avx512(), every feature of the AVX-512 level.
        unsafe { job_lanes::<K>(&cols, &rowv, d, rows.clone(), &mut lanes) };
        let mut acc = Sum::default();
        for (p, l) in mine.chunks_exact(d).zip(&lanes) {
            let w = if K::WEIGHTED {
                K::row(p[0], true)[0]
            } else {
                1.0
            };
            // plain sums of the 32 lanes (a few ulps of a row's total), by halves
            let mut v = *l;
            for h in [16, 8, 4, 2, 1] {
                for q in 0..h {
                    v[q] += v[q + h];
                }
            }
            acc.add(2.0 * w * v[0]); // 2 Σ_{j<i}
            acc.add(diagonal(kind, p));
        }
        Ok(acc)
    })
}

/// The rows of one job (`rowv`: their row values, d per row) against every earlier point:
/// tiles of `JTILE` columns, two rows at a time, full blocks of 64 columns and one masked
/// block at the diagonal. Kept in one function: the two rows' accumulators stay in registers
/// across the full and the masked blocks, which a split into calls would spill.
#[target_feature(enable = "avx512f,avx512dq")]
unsafe fn job_lanes<K: Kernel>(
    cols: &[Tiled],
    rowv: &[[f64; RV]],
    d: usize,
    rows: std::ops::Range<usize>,
    lanes: &mut [[f64; 32]],
) {
    // SAFETY: the caller checked simd::avx512() (this fn's features). Loads read 8 values at
    // data[s] + base + k·W + 8m with jb < n, k < d and m < V: inside the n.div_ceil(W)·d·W
    // values of a `Tiled`, whose data starts 64-byte aligned (so the aligned load); `rowv`
    // is read at r·d + k with r < rows.len() and k < d, inside its rows.len()·d entries;
    // the stores write lanes[r + q] (r + q < rows.len()), 32 values = 4 vectors.
    unsafe {
        debug_assert_eq!(cols.len(), K::LOADS);
        debug_assert_eq!(rowv.len(), rows.len() * d);
        let data: Vec<*const f64> = cols.iter().map(|t| t.data().as_ptr()).collect();
        let zero = _mm512_setzero_pd();
        let rowv = rowv.as_ptr();
        // the row values of the job's row r at coordinate k (r < rows.len(), k < d)
        let bcast = |r: usize, k: usize| -> [__m512d; RV] {
            let p = &*rowv.add(r * d + k);
            [
                _mm512_set1_pd(p[0]),
                _mm512_set1_pd(p[1]),
                _mm512_set1_pd(p[2]),
            ]
        };
        let k0 = usize::from(K::WEIGHTED);
        let mut start = 0;
        while start < rows.end {
            let stop = (start + JTILE).min(rows.end);
            let mut r = 0;
            while r < rows.len() {
                // the second row: the next one, or (odd count) row r again with every lane masked
                let pair_ok = r + 1 < rows.len();
                let rb = if pair_ok { r + 1 } else { r };
                let ia = rows.start + r;
                let (enda, endb) = (stop.min(ia), if pair_ok { stop.min(ia + 1) } else { 0 });
                let (mut acca, mut accb) = ([zero; 4], [zero; 4]);
                let mut jb = start;
                while jb < enda.max(endb) {
                    let base = (jb / W) * d * W;
                    let load = |k: usize, m: usize| -> [__m512d; RV] {
                        let o = base + k * W + 8 * m;
                        let mut y = [zero; RV];
                        for (s, v) in y.iter_mut().enumerate().take(K::LOADS) {
                            *v = _mm512_load_pd(data[s].add(o));
                        }
                        y
                    };
                    let (ra, rbv) = (bcast(r, k0), bcast(rb, k0));
                    let mut pa = [zero; V];
                    let mut pb = [zero; V];
                    for m in 0..V {
                        let y = load(k0, m);
                        pa[m] = K::first(&ra, &y);
                        pb[m] = K::first(&rbv, &y);
                    }
                    // the last factor multiplies into the accumulators (one FMA); `keep` masks
                    // the lanes at or past each row's end in the diagonal block (the zero padding
                    // of `Tiled` gives finite values in every kernel)
                    let keep = |end: usize, m: usize| -> __mmask8 {
                        let c = end.saturating_sub(jb + 8 * m).min(8);
                        ((1u32 << c) - 1) as __mmask8
                    };
                    let last = d - 1;
                    for k in k0 + 1..last {
                        let (ra, rbv) = (bcast(r, k), bcast(rb, k));
                        for m in 0..V {
                            let y = load(k, m);
                            pa[m] = _mm512_mul_pd(pa[m], K::rest(&ra, &y));
                            pb[m] = _mm512_mul_pd(pb[m], K::rest(&rbv, &y));
                        }
                    }
                    let full = jb + W <= enda && jb + W <= endb;
                    if last > k0 {
                        let (ra, rbv) = (bcast(r, last), bcast(rb, last));
                        for m in 0..V {
                            let y = load(last, m);
                            let (a, b) = (&mut acca[m % 4], &mut accb[m % 4]);
                            let (fa, fb) = (K::rest(&ra, &y), K::rest(&rbv, &y));
                            if full {
                                *a = _mm512_fmadd_pd(pa[m], fa, *a);
                                *b = _mm512_fmadd_pd(pb[m], fb, *b);
                            } else {
                                let (ma, mb) = (keep(enda, m), keep(endb, m));
                                *a = _mm512_mask3_fmadd_pd(pa[m], fa, *a, ma);
                                *b = _mm512_mask3_fmadd_pd(pb[m], fb, *b, mb);
                            }
                        }
                    } else {
                        for m in 0..V {
                            let (ma, mb) = (keep(enda, m), keep(endb, m));
                            let (a, b) = (&mut acca[m % 4], &mut accb[m % 4]);
                            *a = _mm512_mask_add_pd(*a, ma, *a, pa[m]);
                            *b = _mm512_mask_add_pd(*b, mb, *b, pb[m]);
                        }
                    }
                    jb += W;
                }
                for (q, a) in [acca, accb]
                    .iter()
                    .enumerate()
                    .take(if pair_ok { 2 } else { 1 })
                {
                    for (l, &v) in lanes[r + q].chunks_exact_mut(8).zip(a) {
                        let p = l.as_mut_ptr();
                        _mm512_storeu_pd(p, _mm512_add_pd(_mm512_loadu_pd(p), v));
                    }
                }
                r += 2;
            }
            start = stop;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::hash::uniform;
    use crate::metrics::l2::portable_pair_sum;
    use crate::metrics::NEVER;

    /// The sums are of positive terms, so both kernels agree to a few ulps however their
    /// operations differ; sizes cover an odd last job, partial blocks and several tiles.
    #[test]
    fn vector_kernels_equal_the_portable_ones() {
        if !available(2) {
            eprintln!("no AVX-512 here: the portable kernels are the ones in use");
            return;
        }
        for (n, d) in [
            (1, 2),
            (2, 3),
            (3, 2),
            (63, 4),
            (64, 2),
            (65, 8),
            (129, 5),
            (301, 3),
            (600, 10),
        ] {
            let mut data: Vec<f64> = (0..n * d)
                .map(|i| uniform(n as u64, d as u64, i as u64))
                .collect();
            // ties in the sorted coordinate and the ends of [0, 1]
            if n > 10 {
                data[0] = data[d];
                data[2 * d] = 0.0;
                data[3 * d] = -0.0;
                data[4 * d] = 1.0;
                data[5 * d + 1] = 1.0;
            }
            let p = Points::new(&data, n, d).unwrap();
            for (kind, name) in L2Kind::ALL {
                let v = pair_sum(&p, kind, &NEVER).unwrap().value();
                let s = portable_pair_sum(&p, kind, &NEVER).unwrap().value();
                assert!(
                    v > 0.0 && (v - s).abs() <= 1e-14 * s,
                    "{name} n={n} d={d}: {v} vs {s}"
                );
            }
        }
    }

    #[test]
    fn the_thread_count_does_not_change_bits() {
        let (n, d) = (1500, 4);
        let data: Vec<f64> = (0..n * d).map(|i| uniform(5, 0, i as u64)).collect();
        let p = Points::new(&data, n, d).unwrap();
        let one = rayon::ThreadPoolBuilder::new()
            .num_threads(1)
            .build()
            .unwrap();
        for (kind, name) in L2Kind::ALL {
            let a = one.install(|| {
                crate::metrics::l2::l2_discrepancy(
                    &p,
                    kind,
                    crate::metrics::l2::Algorithm::Warnock,
                    &NEVER,
                )
                .unwrap()
            });
            let b = crate::metrics::l2::l2_discrepancy(
                &p,
                kind,
                crate::metrics::l2::Algorithm::Warnock,
                &NEVER,
            )
            .unwrap();
            assert_eq!(a.to_bits(), b.to_bits(), "{name}");
        }
    }
}
