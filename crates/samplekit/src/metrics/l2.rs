//! L2 discrepancies: closed forms of the mean-square difference between the fraction of
//! points in a box and its volume, averaged over a family of boxes. Each has the form
//!
//! ```text
//! D² = c₀ + (c₁/n) Σᵢ Πₖ s(xᵢₖ) + (c₂/n²) Σᵢ Σⱼ Πₖ K(xᵢₖ, xⱼₖ)
//! ```
//!
//! | kind | boxes | c₀ | s(x) | K(x, y), t = \|x − y\| | reference |
//! |---|---|---|---|---|---|
//! | `l2star` | anchored at 0 | 3⁻ᵈ | −2¹⁻ᵈ·(1 − x²) | 1 − max(x, y) | Warnock 1972 |
//! | `cd` centered | anchored at the nearest corner | (13/12)ᵈ | −2·(1 + ½a − ½a²) | 1 + ½a + ½b − ½t | Hickernell 1998 |
//! | `wd` wrap-around | periodic boxes | −(4/3)ᵈ | 0 | 3/2 − t(1 − t) | Hickernell 1998 |
//! | `md` mixture | mix of CD and WD boxes | (19/12)ᵈ | −2·(5/3 − ¼a − ¼a²) | 15/8 − ¼a − ¼b − ¾t + ½t² | Zhou, Fang & Ning 2013 |
//! | `sd` symmetric | reflection-invariant boxes | (4/3)ᵈ | −2·(1 + 2x − 2x²) | 2ᵈ·(1 − t) | Hickernell 1998 |
//! | `periodic` | periodic boxes, unit weights | −3⁻ᵈ | 0 | ½ − t + t² | Hinrichs & Oettershagen 2016 |
//!
//! with a = \|x − ½\|, b = \|y − ½\|. `cd`, `wd`, `md` and `l2star` are scipy.stats.qmc's
//! formulas term for term. The functions here return D (the root); [`l2_discrepancy_squared`]
//! gives D².
//!
//! The double sum costs n²d/2 kernel evaluations (symmetry), vectorised with runtime dispatch
//! and split over rows with rayon. For `l2star` there is also Heinrich's (1996) divide and
//! conquer, O(n logᵈ⁻¹ n): split by the median of one coordinate; pairs across the split know
//! their maximum in that coordinate, so they reduce to a weighted problem in one dimension
//! fewer; one dimension left is a sorted sweep. [`Algorithm::Auto`] picks it when it is
//! cheaper. All sums are compensated, so the two algorithms agree to a few ulps of the sum.

use super::{Cancel, Points};
use crate::error::{Error, Result};
use crate::math::sum::{Dd, Sum};
use rayon::prelude::*;

/// Which L2 discrepancy.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum L2Kind {
    L2Star,
    Centered,
    WrapAround,
    Mixture,
    Symmetric,
    Periodic,
}

impl L2Kind {
    /// Every kind, with its CLI/Python name.
    pub const ALL: [(L2Kind, &'static str); 6] = [
        (L2Kind::L2Star, "l2star"),
        (L2Kind::Centered, "cd"),
        (L2Kind::WrapAround, "wd"),
        (L2Kind::Mixture, "md"),
        (L2Kind::Symmetric, "sd"),
        (L2Kind::Periodic, "periodic"),
    ];
    /// The kind of a name (`l2star`, `cd`, `wd`, `md`, `sd`, `periodic`; scipy's `CD`, `WD`,
    /// `MD`, `L2-star` too).
    pub fn from_name(name: &str) -> Result<Self> {
        let lower = name.to_ascii_lowercase().replace(['-', '_'], "");
        L2Kind::ALL
            .iter()
            .find(|(_, n)| n.replace('-', "") == lower)
            .map(|&(k, _)| k)
            .ok_or_else(|| {
                let names: Vec<&str> = L2Kind::ALL.iter().map(|&(_, n)| n).collect();
                Error::unknown("discrepancy", name, &names)
            })
    }
    /// The name.
    pub fn name(&self) -> &'static str {
        L2Kind::ALL
            .iter()
            .find(|(k, _)| k == self)
            .map_or("", |p| p.1)
    }
}

/// How to evaluate the double sum.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Algorithm {
    /// Heinrich's for `l2star` when its estimated cost is lower, else the direct sum.
    #[default]
    Auto,
    /// The direct O(n²d) double sum (Warnock's formula for `l2star`).
    Warnock,
    /// Heinrich's O(n logᵈ⁻¹ n) divide and conquer (`l2star` only).
    Heinrich,
}

impl Algorithm {
    /// `auto`, `warnock` or `heinrich`.
    pub fn from_name(name: &str) -> Result<Self> {
        match name {
            "auto" => Ok(Algorithm::Auto),
            "warnock" | "direct" => Ok(Algorithm::Warnock),
            "heinrich" => Ok(Algorithm::Heinrich),
            _ => Err(Error::unknown(
                "algorithm",
                name,
                &["auto", "warnock", "heinrich"],
            )),
        }
    }
}

/// The three constant parts of a kind in dimension d, (c₀, c₁, c₂), in double-double (c₀ is
/// not a binary fraction; its rounding alone would cost an ulp of the largest term).
fn constants(kind: L2Kind, d: usize) -> (Dd, Dd, Dd) {
    let p = |a: i64, b: i64| Dd::ratio(a, b).powi(d);
    let neg = |x: Dd| Dd {
        hi: -x.hi,
        lo: -x.lo,
    };
    let one = Dd::from(1.0);
    match kind {
        L2Kind::L2Star => (p(1, 3), neg(p(1, 2).mul(Dd::from(2.0))), one),
        L2Kind::Centered => (p(13, 12), Dd::from(-2.0), one),
        L2Kind::WrapAround => (neg(p(4, 3)), Dd::from(0.0), one),
        L2Kind::Mixture => (p(19, 12), Dd::from(-2.0), one),
        L2Kind::Symmetric => (p(4, 3), Dd::from(-2.0), p(2, 1)),
        L2Kind::Periodic => (neg(p(1, 3)), Dd::from(0.0), one),
    }
}

/// The one-point factor s(x) (kinds whose c₁ is 0 never call it).
#[inline(always)]
fn single(kind: L2Kind, x: f64) -> f64 {
    let a = (x - 0.5).abs();
    match kind {
        L2Kind::L2Star => 1.0 - x * x,
        L2Kind::Centered => 1.0 + 0.5 * a - 0.5 * a * a,
        L2Kind::Mixture => 5.0 / 3.0 - 0.25 * a - 0.25 * a * a,
        L2Kind::Symmetric => 1.0 + 2.0 * x - 2.0 * x * x,
        L2Kind::WrapAround | L2Kind::Periodic => 1.0,
    }
}

/// The pair factor K(x, y); `a`, `b` are |x − ½|, |y − ½|.
#[inline(always)]
fn pair(kind: L2Kind, x: f64, a: f64, y: f64, b: f64) -> f64 {
    let t = (x - y).abs();
    match kind {
        L2Kind::L2Star => 1.0 - x.max(y),
        L2Kind::Centered => 1.0 + 0.5 * a + 0.5 * b - 0.5 * t,
        L2Kind::WrapAround => 1.5 - t * (1.0 - t),
        L2Kind::Mixture => 15.0 / 8.0 - 0.25 * a - 0.25 * b - 0.75 * t + 0.5 * t * t,
        L2Kind::Symmetric => 1.0 - t,
        L2Kind::Periodic => 0.5 - t + t * t,
    }
}

/// D of `points` (the root; see [`l2_discrepancy_squared`]).
pub fn l2_discrepancy(
    points: &Points,
    kind: L2Kind,
    algorithm: Algorithm,
    cancel: &Cancel,
) -> Result<f64> {
    // rounding can leave a tiny negative D² for a near-perfect set; D is then 0
    Ok(l2_discrepancy_squared(points, kind, algorithm, cancel)?
        .max(0.0)
        .sqrt())
}

/// D², the quantity scipy returns for `CD`, `WD` and `MD`.
pub fn l2_discrepancy_squared(
    points: &Points,
    kind: L2Kind,
    algorithm: Algorithm,
    cancel: &Cancel,
) -> Result<f64> {
    points.require(1, "a discrepancy")?;
    let n = points.n();
    let d = points.d();
    let heinrich = match algorithm {
        Algorithm::Heinrich if kind != L2Kind::L2Star => {
            return Err(Error::invalid(
                "algorithm",
                format!(
                    "heinrich computes only the l2star discrepancy, not {}",
                    kind.name()
                ),
            ))
        }
        Algorithm::Heinrich => true,
        Algorithm::Warnock => false,
        Algorithm::Auto => kind == L2Kind::L2Star && heinrich_is_cheaper(n, d),
    };
    let sums = Sums {
        single: single_sum(points, kind),
        pair: if heinrich {
            heinrich_pair_sum(points, cancel)?
        } else {
            pair_sum(points, kind, cancel)?
        },
    };
    Ok(sums.combine(kind, d, n))
}

/// The two sums of the formula for a set, kept so that points can be added one at a time.
#[derive(Debug, Clone, Copy)]
struct Sums {
    single: Sum,
    pair: Sum,
}

impl Sums {
    /// c₀ + c₁/m · Σs + c₂/m² · ΣΣK, with m the divisor (n, or n + 1 for scipy's `iterative`).
    /// Evaluated in double-double, so the one rounding is that of the result.
    fn combine(&self, kind: L2Kind, d: usize, m: usize) -> f64 {
        let (c0, c1, c2) = constants(kind, d);
        let m = m as f64;
        c0.add(self.single.dd().mul(c1).div(m))
            .add(self.pair.dd().mul(c2).div(m).div(m))
            .value()
    }
}

/// Scipy's `iterative=True` convention: the formula evaluated with n + 1 in place of n (the
/// root taken for `l2star` only, as scipy does); for `cd` the starting value of
/// [`update_centered`].
pub fn l2_iterative(points: &Points, kind: L2Kind, cancel: &Cancel) -> Result<f64> {
    points.require(1, "a discrepancy")?;
    let sums = Sums {
        single: single_sum(points, kind),
        pair: pair_sum(points, kind, cancel)?,
    };
    let v = sums.combine(kind, points.d(), points.n() + 1);
    Ok(if kind == L2Kind::L2Star {
        v.max(0.0).sqrt()
    } else {
        v
    })
}

/// The centered discrepancy (squared, scipy's convention) of `points` plus `x_new`, from the
/// value `initial` of `points` computed with divisor n + 1 (`iterative`): adding a point adds
/// its single term and its pair terms with every old point, O(nd).
pub fn update_centered(x_new: &[f64], points: &Points, initial: f64) -> Result<f64> {
    if x_new.len() != points.d() {
        return Err(Error::invalid(
            "x_new",
            format!(
                "has {} coordinates, the sample has {}",
                x_new.len(),
                points.d()
            ),
        ));
    }
    let kind = L2Kind::Centered;
    let m = (points.n() + 1) as f64;
    let a_new: Vec<f64> = x_new.iter().map(|x| (x - 0.5).abs()).collect();
    let one: f64 = x_new.iter().map(|&x| single(kind, x)).product();
    let mut cross = Sum::default();
    for i in 0..points.n() {
        let row = points.row(i);
        let mut p = 1.0;
        for k in 0..row.len() {
            p *= pair(kind, x_new[k], a_new[k], row[k], (row[k] - 0.5).abs());
        }
        cross.add(p);
    }
    let self_pair: f64 = x_new
        .iter()
        .zip(&a_new)
        .map(|(&x, &a)| pair(kind, x, a, x, a))
        .product();
    let (_, c1, _) = constants(kind, points.d());
    let pairs = cross.dd().mul(Dd::from(2.0)).add(Dd::from(self_pair));
    Ok(Dd::from(initial)
        .add(c1.mul(Dd::from(one)).div(m))
        .add(pairs.div(m).div(m))
        .value())
}

fn single_sum(points: &Points, kind: L2Kind) -> Sum {
    if matches!(kind, L2Kind::WrapAround | L2Kind::Periodic) {
        return Sum::default();
    }
    (0..points.n())
        .map(|i| points.row(i).iter().map(|&x| single(kind, x)).product())
        .sum()
}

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
fn value(kind: L2Kind, x: f64) -> f64 {
    match kind {
        L2Kind::L2Star => 1.0 - x,
        _ => x,
    }
}

/// The j-side term e(x) (see [`value`]).
fn aux(kind: L2Kind, x: f64) -> f64 {
    match kind {
        L2Kind::Centered => 0.5 * (x - 0.5).abs() - 0.5 * x,
        L2Kind::Mixture => 0.25 * (x - 0.5).abs(),
        _ => 0.0,
    }
}

/// The i-side term c(x) (see [`value`]).
fn base(kind: L2Kind, x: f64) -> f64 {
    match kind {
        L2Kind::Centered => 1.0 + 0.5 * (x - 0.5).abs() - 0.5 * x,
        L2Kind::Mixture => 15.0 / 8.0 - 0.25 * (x - 0.5).abs(),
        _ => 0.0,
    }
}

/// Σᵢ Σⱼ Πₖ K(xᵢₖ, xⱼₖ) by rows: row i adds K(xᵢ, xᵢ) + 2 Σ_{j<i}. Jobs of `ROWS` rows sweep
/// the earlier points a tile at a time; per-row results are merged in row order, so the value
/// does not depend on the thread count.
fn pair_sum(points: &Points, kind: L2Kind, cancel: &Cancel) -> Result<Sum> {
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
fn row_lanes_body(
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
fn pairs_range<F: Fn(f64, f64, f64, f64) -> f64>(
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

/// Heinrich's algorithm is cheaper roughly when n·(log₂ n)^(d−1)·16 < n²d/2.
fn heinrich_is_cheaper(n: usize, d: usize) -> bool {
    if n < 2048 {
        return false;
    }
    let lg = (n as f64).log2();
    let heinrich = 16.0 * lg.powi(d as i32 - 1);
    let direct = n as f64 * d as f64 / 2.0;
    heinrich < direct
}

/// A point taking part in a weighted subproblem.
#[derive(Clone, Copy)]
struct Item {
    idx: u32,
    w: f64,
}

/// Below this many pairs a subproblem is summed directly.
const BRUTE_PAIRS: usize = 64;
/// Above this many points the halves run in parallel.
const PAR_MIN: usize = 8192;

struct Heinrich<'a> {
    cols: Vec<Vec<f64>>,
    cancel: &'a Cancel,
}

fn heinrich_pair_sum(points: &Points, cancel: &Cancel) -> Result<Sum> {
    let d = points.d();
    let n = points.n();
    let cols: Vec<Vec<f64>> = (0..d).map(|k| points.column(k)).collect();
    let last = &cols[d - 1];
    // every list stays sorted by the last coordinate (stable partitions), so the final
    // one-dimensional sweeps need no sorting
    let mut order: Vec<u32> = (0..n as u32).collect();
    order.sort_by(|&a, &b| key(last, a).partial_cmp(&key(last, b)).expect("finite"));
    let h = Heinrich { cols, cancel };
    let items: Vec<Item> = order.iter().map(|&idx| Item { idx, w: 1.0 }).collect();
    let dims: Vec<usize> = (0..d).collect();
    h.mono(&items, &dims)
}

/// A strict total order on points by one coordinate: (value, index).
#[inline]
fn key(col: &[f64], i: u32) -> (f64, u32) {
    (col[i as usize], i)
}

impl Heinrich<'_> {
    #[inline]
    fn g(&self, k: usize, i: u32) -> f64 {
        1.0 - self.cols[k][i as usize]
    }

    /// Σᵢ Σⱼ Πₖ (1 − max(xᵢₖ, xⱼₖ)) over all ordered pairs of `p` (weights all 1).
    fn mono(&self, p: &[Item], dims: &[usize]) -> Result<Sum> {
        if p.len() * p.len() <= BRUTE_PAIRS * 4 {
            return Ok(self.brute(p, p, dims));
        }
        if dims.len() == 1 {
            // sorted by the only coordinate: the j-th smallest is the maximum of 2j + 1
            // ordered pairs (itself and j smaller ones, both orders)
            let k = dims[0];
            let mut s = Sum::default();
            for (j, it) in p.iter().enumerate() {
                s.add(self.g(k, it.idx) * (2 * j + 1) as f64);
            }
            return Ok(s);
        }
        let k = dims[0];
        let (lo, hi) = self.split(p, &[], k).0;
        let hi_w: Vec<Item> = hi
            .iter()
            .map(|it| Item {
                idx: it.idx,
                w: self.g(k, it.idx),
            })
            .collect();
        let par = p.len() >= PAR_MIN;
        let (a, (b, c)) = join(
            par,
            || self.mono(&lo, dims),
            || {
                join(
                    par,
                    || self.mono(&hi, dims),
                    || self.bi(&lo, &hi_w, &dims[1..]),
                )
            },
        );
        let mut s = a?.merge(b?);
        let c = c?;
        s = s.merge(c).merge(c);
        Ok(s)
    }

    /// Σ_{a∈A} Σ_{b∈B} w_a w_b Πₖ (1 − max(x_ak, x_bk)), A and B disjoint.
    fn bi(&self, a: &[Item], b: &[Item], dims: &[usize]) -> Result<Sum> {
        if a.is_empty() || b.is_empty() {
            return Ok(Sum::default());
        }
        if dims.is_empty() {
            let sa: Sum = a.iter().map(|x| x.w).sum();
            let sb: Sum = b.iter().map(|x| x.w).sum();
            let mut s = Sum::default();
            s.add(sa.value() * sb.value());
            return Ok(s);
        }
        if a.len() * b.len() <= BRUTE_PAIRS {
            return Ok(self.brute(a, b, dims));
        }
        if dims.len() == 1 {
            return Ok(self.sweep(a, b, dims[0]));
        }
        if a.len() + b.len() >= 4096 {
            self.cancel.check()?;
        }
        let k = dims[0];
        let ((al, au), (bl, bu)) = self.split(a, b, k);
        let weigh = |v: &[Item]| -> Vec<Item> {
            v.iter()
                .map(|it| Item {
                    idx: it.idx,
                    w: it.w * self.g(k, it.idx),
                })
                .collect()
        };
        let bu_w = weigh(&bu);
        let au_w = weigh(&au);
        let rest = &dims[1..];
        let par = a.len() + b.len() >= PAR_MIN;
        let ((s1, s2), (s3, s4)) = join(
            par,
            || join(par, || self.bi(&al, &bl, dims), || self.bi(&au, &bu, dims)),
            || {
                join(
                    par,
                    || self.bi(&al, &bu_w, rest),
                    || self.bi(&au_w, &bl, rest),
                )
            },
        );
        Ok(s1?.merge(s2?).merge(s3?).merge(s4?))
    }

    /// Splits A ∪ B at the median of coordinate k into lower and upper parts of each, keeping
    /// the order of the lists.
    #[allow(clippy::type_complexity)]
    fn split(
        &self,
        a: &[Item],
        b: &[Item],
        k: usize,
    ) -> ((Vec<Item>, Vec<Item>), (Vec<Item>, Vec<Item>)) {
        let col = &self.cols[k];
        let mut keys: Vec<(f64, u32)> = a.iter().chain(b).map(|it| key(col, it.idx)).collect();
        let mid = keys.len() / 2;
        let (_, pivot, _) =
            keys.select_nth_unstable_by(mid, |x, y| x.partial_cmp(y).expect("finite"));
        let pivot = *pivot;
        let part = |v: &[Item]| -> (Vec<Item>, Vec<Item>) {
            v.iter().partition(|it| key(col, it.idx) < pivot)
        };
        (part(a), part(b))
    }

    /// One coordinate left, both lists sorted by it: each element pairs with the elements of
    /// the other list below it, for which it is the maximum.
    fn sweep(&self, a: &[Item], b: &[Item], k: usize) -> Sum {
        let col = &self.cols[k];
        let (mut i, mut j) = (0, 0);
        let (mut wa, mut wb) = (Sum::default(), Sum::default());
        let mut s = Sum::default();
        while i < a.len() || j < b.len() {
            let take_a = j == b.len() || (i < a.len() && key(col, a[i].idx) < key(col, b[j].idx));
            if take_a {
                s.add(a[i].w * (1.0 - col[a[i].idx as usize]) * wb.value());
                wa.add(a[i].w);
                i += 1;
            } else {
                s.add(b[j].w * (1.0 - col[b[j].idx as usize]) * wa.value());
                wb.add(b[j].w);
                j += 1;
            }
        }
        s
    }

    fn brute(&self, a: &[Item], b: &[Item], dims: &[usize]) -> Sum {
        let mut s = Sum::default();
        for x in a {
            for y in b {
                let mut p = x.w * y.w;
                for &k in dims {
                    p *= 1.0 - self.cols[k][x.idx as usize].max(self.cols[k][y.idx as usize]);
                }
                s.add(p);
            }
        }
        s
    }
}

fn join<A: Send, B: Send>(
    par: bool,
    a: impl FnOnce() -> A + Send,
    b: impl FnOnce() -> B + Send,
) -> (A, B) {
    if par {
        rayon::join(a, b)
    } else {
        (a(), b())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::hash::uniform;
    use crate::metrics::NEVER;

    fn random(n: usize, d: usize, seed: u64) -> Vec<f64> {
        (0..n * d).map(|i| uniform(seed, 0, i as u64)).collect()
    }

    /// The formula summed naively over all ordered pairs.
    fn naive(data: &[f64], n: usize, d: usize, kind: L2Kind) -> f64 {
        let (c0, c1, c2) = constants(kind, d);
        let (c0, c1, c2) = (c0.value(), c1.value(), c2.value());
        // compensated, so the reference is as accurate as the code under test
        let mut s1 = Sum::default();
        let mut s2 = Sum::default();
        for i in 0..n {
            let xi = &data[i * d..][..d];
            s1.add(xi.iter().map(|&x| single(kind, x)).product::<f64>());
            for j in 0..n {
                let xj = &data[j * d..][..d];
                s2.add(
                    (0..d)
                        .map(|k| pair(kind, xi[k], (xi[k] - 0.5).abs(), xj[k], (xj[k] - 0.5).abs()))
                        .product::<f64>(),
                );
            }
        }
        let mut t = Sum::default();
        t.add(c0);
        t.add(c1 / n as f64 * s1.value());
        t.add(c2 / (n * n) as f64 * s2.value());
        t.value()
    }

    #[test]
    fn every_kind_matches_the_naive_sum() {
        for d in 1..=5 {
            let n = 37 + d * 11;
            let data = random(n, d, d as u64);
            let p = Points::new(&data, n, d).unwrap();
            for (kind, _) in L2Kind::ALL {
                let fast = l2_discrepancy_squared(&p, kind, Algorithm::Warnock, &NEVER).unwrap();
                let slow = naive(&data, n, d, kind);
                assert!(
                    (fast - slow).abs() <= 1e-12 * slow.abs(),
                    "{kind:?} d={d}: {fast} vs {slow}"
                );
            }
        }
    }

    #[test]
    fn heinrich_equals_warnock() {
        for (n, d) in [
            (1usize, 1usize),
            (2, 2),
            (100, 1),
            (1000, 2),
            (3000, 3),
            (700, 4),
            (300, 6),
        ] {
            let data = random(n, d, 7 + d as u64);
            let p = Points::new(&data, n, d).unwrap();
            let w = l2_discrepancy_squared(&p, L2Kind::L2Star, Algorithm::Warnock, &NEVER).unwrap();
            let h =
                l2_discrepancy_squared(&p, L2Kind::L2Star, Algorithm::Heinrich, &NEVER).unwrap();
            assert!((w - h).abs() <= 1e-12 * w, "n={n} d={d}: {w} vs {h}");
        }
        // ties in a coordinate: a regular grid
        let g: Vec<f64> = (0..32 * 32)
            .flat_map(|i| [(i % 32) as f64 / 32.0, (i / 32) as f64 / 32.0])
            .collect();
        let p = Points::new(&g, 1024, 2).unwrap();
        let w = l2_discrepancy_squared(&p, L2Kind::L2Star, Algorithm::Warnock, &NEVER).unwrap();
        let h = l2_discrepancy_squared(&p, L2Kind::L2Star, Algorithm::Heinrich, &NEVER).unwrap();
        assert!((w - h).abs() <= 1e-12 * w, "{w} vs {h}");
    }

    #[test]
    fn closed_forms_in_one_dimension() {
        // l2star² of the centred grid (2i+1)/(2n) is 1/(12n²) (Niederreiter 1992, thm 2.15)
        for n in [1usize, 2, 5, 64] {
            let x: Vec<f64> = (0..n)
                .map(|i| (2 * i + 1) as f64 / (2 * n) as f64)
                .collect();
            let p = Points::new(&x, n, 1).unwrap();
            let d2 = l2_discrepancy_squared(&p, L2Kind::L2Star, Algorithm::Auto, &NEVER).unwrap();
            let want = 1.0 / (12.0 * (n * n) as f64);
            assert!((d2 - want).abs() < 1e-15, "n={n}: {d2} vs {want}");
            // periodic² of any shifted regular grid is 1/(6n²) (multiplication theorem of B₂)
            let per =
                l2_discrepancy_squared(&p, L2Kind::Periodic, Algorithm::Auto, &NEVER).unwrap();
            assert!(
                (per - 1.0 / (6.0 * (n * n) as f64)).abs() < 1e-15,
                "n={n}: {per}"
            );
        }
    }

    #[test]
    fn incremental_update_equals_recomputation() {
        let d = 3;
        let data = random(51, d, 3);
        let p = Points::new(&data[..50 * d], 50, d).unwrap();
        let full = Points::new(&data, 51, d).unwrap();
        let it = l2_iterative(&p, L2Kind::Centered, &NEVER).unwrap();
        let up = update_centered(&data[50 * d..], &p, it).unwrap();
        let direct =
            l2_discrepancy_squared(&full, L2Kind::Centered, Algorithm::Auto, &NEVER).unwrap();
        assert!((up - direct).abs() < 1e-14, "{up} vs {direct}");
    }

    #[test]
    fn thread_count_does_not_change_bits() {
        let data = random(5000, 3, 11);
        let p = Points::new(&data, 5000, 3).unwrap();
        let one = rayon::ThreadPoolBuilder::new()
            .num_threads(1)
            .build()
            .unwrap();
        for alg in [Algorithm::Warnock, Algorithm::Heinrich] {
            let a = one.install(|| l2_discrepancy(&p, L2Kind::L2Star, alg, &NEVER).unwrap());
            let b = l2_discrepancy(&p, L2Kind::L2Star, alg, &NEVER).unwrap();
            assert_eq!(a.to_bits(), b.to_bits());
        }
    }

    #[test]
    fn cancelled_stops() {
        let data = random(20000, 2, 1);
        let p = Points::new(&data, 20000, 2).unwrap();
        let c = Cancel::new();
        c.cancel();
        assert_eq!(
            l2_discrepancy(&p, L2Kind::Centered, Algorithm::Auto, &c),
            Err(Error::Cancelled)
        );
    }
}
