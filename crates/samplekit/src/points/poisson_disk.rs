//! Maximal Poisson disk sampling in 1 to 6 dimensions: no two points closer than r, and —
//! when `maximal` — no point of the domain farther than r from every sample, so no further
//! point could be added.
//!
//! 1. Bridson (2007, "Fast Poisson Disk Sampling in Arbitrary Dimensions"): from a random first
//!    point, a random active point proposes `ncandidates` points in the annulus [r, 2r]
//!    (uniform in its volume, or on the sphere of radius r for `hypersphere = surface`); every
//!    candidate with no sample within r is kept and becomes active, and the proposing point
//!    retires (the variant scipy uses: each point proposes once). O(n·ncandidates). In 2D a
//!    direction costs one random word: a tabulated angle of 2π/4096 steps plus a random
//!    rotation inside the step by the sine/cosine series (error below 1e-12).
//! 2. Gap filling (Ebeida, Mitchell, Patney, Davidson & Owens 2012, "A Simple Algorithm for
//!    Maximal Poisson-Disk Sampling in High Dimensions"): Bridson leaves gaps. Every cell of a
//!    background grid that is not entirely inside one sample's disk stays "live"; each round
//!    throws one dart into every live cell (kept if it is farther than r from all samples),
//!    then splits every live cell into 2^d children and keeps the children not yet covered.
//!    The live region shrinks geometrically; cells smaller than r·2^-24 are dropped (such a
//!    cell can only be a measure-zero sliver where disk boundaries meet). In d ≤ 3 without
//!    wrap-around the first live cells (side h/2) are found from the samples' side: each
//!    sample marks the cells of its bounding box its disk contains (about 40 tests in 2D),
//!    rather than every cell scanning its neighbourhood.
//!
//! The background grid has cells of side r/√d (at most one point per cell) for d ≤ 3 and r
//! for d ≥ 4 (3^d neighbour cells instead of (2⌈√d⌉+1)^d), stored densely when that is small
//! and in a hash map otherwise, so memory stays O(n). `toroidal` wraps distances around the
//! domain. The points come in insertion order; a count limit stops early (the first n points
//! of the same run).
//!
//! Parallel and vector work, none of which changes a point (a test pins the points of the
//! one-at-a-time code):
//! * Without wrap-around the two halves of the domain (split across axis 0, 2r apart) run
//!   Bridson in parallel with their own streams and are merged in order.
//! * In 2D, Bridson gathers the samples within 3r of an active point once (masked compare and
//!   compress, AVX-512) and draws its candidates in batches of 32 (one random word each, so
//!   the stream position of every candidate is known): all are tested against the list at
//!   once (eight candidates per vector), and the few that pass are taken in order, each tested
//!   against those taken before it.
//! * The darts of a level are tested in parallel against the samples before the level (the
//!   stream is entered at each dart's position); those that pass are tested again in order as
//!   they are placed (samples are never removed, so a rejected dart stays rejected).
//! * The children of a live cell lie in its background cell: the samples that can contain one
//!   are gathered once and each child tested against them; the level-1 marks are made per job
//!   into byte maps that are or-ed. Both run in parallel and keep their order.
//!
//! The neighbour tests of the dense grids (d = 2, 3) scan rows of eight cells branch-free,
//! compiled for AVX2 or AVX-512 when the CPU has them, with the same IEEE operations in the
//! same order on every variant, so the result is the same for a seed on any machine and any
//! number of threads. Cost here, 2D, r = 0.01: about 3.9 ms for the ~6,950 points on 2
//! threads (r = 0.005: 15 ms for ~27,500).

use super::{count, GenerateRequest, PointSet};
use crate::error::{Error, Result};
use crate::math::hash::{hash2, mix64, to_unit};
use rayon::prelude::*;
use std::collections::HashMap;

/// The configuration of a Poisson disk run.
#[derive(Debug, Clone)]
pub struct PoissonConfig {
    pub radius: f64,
    pub lower: Vec<f64>,
    pub upper: Vec<f64>,
    pub toroidal: bool,
    pub ncandidates: u32,
    /// Bridson candidates on the sphere of radius r instead of the annulus volume.
    pub surface: bool,
    pub maximal: bool,
    /// Stop after this many points.
    pub max_points: Option<u64>,
    pub seed: u64,
    pub memory_limit: u64,
}

impl PoissonConfig {
    /// Unit cube [0,1)^d with radius r and defaults (30 candidates, volume, maximal).
    pub fn unit(d: usize, radius: f64, seed: u64) -> Self {
        PoissonConfig {
            radius,
            lower: vec![0.0; d],
            upper: vec![1.0; d],
            toroidal: false,
            ncandidates: 30,
            surface: false,
            maximal: true,
            max_points: None,
            seed,
            memory_limit: super::DEFAULT_MEMORY_LIMIT,
        }
    }
}

/// The increment of [`Rng`]'s counter.
const GOLDEN: u64 = 0x9e37_79b9_7f4a_7c15;

/// splitmix64: word t of the stream started at s is mix64(s + t·GOLDEN), so the stream can
/// be entered at any position.
pub(crate) struct Rng(u64);
impl Rng {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(GOLDEN);
        mix64(self.0)
    }
    fn unit(&mut self) -> f64 {
        to_unit(self.next())
    }
    fn normal(&mut self) -> f64 {
        // Box-Muller
        let u1 = 1.0 - self.unit();
        let u2 = self.unit();
        (-2.0 * u1.ln()).sqrt() * (2.0 * std::f64::consts::PI * u2).cos()
    }
}

const EMPTY: u32 = u32::MAX;

/// `std::array::from_fn`, always inlined: the std one can be left out of line, and is then
/// called without the vector features of the dispatched loops around it.
#[inline(always)]
fn arr<T: Copy + Default, const D: usize>(mut f: impl FnMut(usize) -> T) -> [T; D] {
    let mut a = [T::default(); D];
    for (j, v) in a.iter_mut().enumerate() {
        *v = f(j);
    }
    a
}

/// The background grid, generic over the dimension so every loop over coordinates unrolls.
pub(crate) struct Grid<const D: usize> {
    lower: [f64; D],
    upper: [f64; D],
    len: [f64; D],
    inv_h: [f64; D],
    dims: [i64; D],
    strides: [i64; D],
    range: i64,
    r2: f64,
    toroidal: bool,
    /// Dense grids: the head of each cell's list of points (EMPTY when none).
    dense: Option<Vec<u32>>,
    sparse: HashMap<u64, u32>,
    /// Dense grids whose cells hold at most one point (d ≤ 3): that point's coordinates, one
    /// array per axis, NaN when the cell is empty, so neighbour tests need no branch on
    /// emptiness.
    coords: [Vec<f64>; D],
    /// With `coords` and a neighbour range of 2 (d = 2, 3): the linear offsets of the rows of
    /// 5 consecutive cells (along the last axis) that make up the neighbourhood, so a test
    /// scans them branch-free.
    rows: Vec<i64>,
    /// Neighbour offsets that can hold a point within r of the centre cell, nearest first,
    /// with their linear (dense-index) offsets.
    offsets: Vec<([i64; D], i64)>,
    /// The linear parts of `offsets`, same order.
    lins: Vec<i64>,
    next: Vec<u32>,
    pts: Vec<[f64; D]>,
}

impl<const D: usize> Grid<D> {
    fn new(cfg: &PoissonConfig, h: [f64; D], dims: [i64; D], dense: bool, single: bool) -> Self {
        let mut strides = [1i64; D];
        for j in (0..D.saturating_sub(1)).rev() {
            strides[j] = strides[j + 1] * dims[j + 1];
        }
        let cells: i64 = dims.iter().product();
        let r = cfg.radius;
        let range = (0..D).map(|j| (r / h[j]).ceil() as i64).max().unwrap_or(1);
        let mut g = Grid {
            lower: arr(|j| cfg.lower[j]),
            upper: arr(|j| cfg.upper[j]),
            len: arr(|j| cfg.upper[j] - cfg.lower[j]),
            inv_h: arr(|j| 1.0 / h[j]),
            dims,
            strides,
            range,
            r2: r * r,
            toroidal: cfg.toroidal,
            dense: dense.then(|| vec![EMPTY; cells as usize]),
            sparse: HashMap::new(),
            coords: std::array::from_fn(|_| {
                if dense && single {
                    vec![f64::NAN; cells as usize + 3]
                } else {
                    Vec::new()
                }
            }),
            rows: Vec::new(),
            offsets: Vec::new(),
            lins: Vec::new(),
            next: Vec::new(),
            pts: Vec::new(),
        };
        // Offsets o with a gap h·√Σ max(|o_j| − 1, 0)² below r between the cells.
        let mut all: Vec<(f64, [i64; D], i64)> = Vec::new();
        let mut off = [-range; D];
        'odometer: loop {
            let mut gap2 = 0.0;
            let mut lin = 0i64;
            for j in 0..D {
                let gj = (off[j].abs() - 1).max(0) as f64 * h[j];
                gap2 += gj * gj;
                lin += off[j] * strides[j];
            }
            if gap2 < g.r2 {
                all.push((gap2, off, lin));
            }
            for j in 0..D {
                off[j] += 1;
                if off[j] <= range {
                    continue 'odometer;
                }
                off[j] = -range;
            }
            break;
        }
        all.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.2.cmp(&b.2)));
        g.offsets = all.into_iter().map(|(_, o, l)| (o, l)).collect();
        g.lins = g.offsets.iter().map(|o| o.1).collect();
        if dense && single && range == 2 && D >= 2 {
            // every offset in the first d − 1 axes within the range, the row from −2 on
            let rows = 5usize.pow(D as u32 - 1);
            g.rows = (0..rows)
                .map(|k| {
                    let mut rest = k;
                    let mut lin = -2;
                    for &stride in &strides[..D - 1] {
                        lin += ((rest % 5) as i64 - 2) * stride;
                        rest /= 5;
                    }
                    lin
                })
                .collect();
        }
        g
    }

    #[inline(always)]
    fn cell_of(&self, p: &[f64; D]) -> [i64; D] {
        // points lie in the domain, so the offset is ≥ 0 and truncation is the floor
        arr(|j| (((p[j] - self.lower[j]) * self.inv_h[j]) as i64).clamp(0, self.dims[j] - 1))
    }

    #[inline(always)]
    fn key(&self, c: &[i64; D]) -> u64 {
        (0..D).map(|j| c[j] * self.strides[j]).sum::<i64>() as u64
    }

    #[inline]
    fn head(&self, key: u64) -> u32 {
        match &self.dense {
            Some(v) => v[key as usize],
            None => *self.sparse.get(&key).unwrap_or(&EMPTY),
        }
    }

    fn insert(&mut self, p: [f64; D]) {
        let idx = self.pts.len() as u32;
        self.pts.push(p);
        let key = self.key(&self.cell_of(&p));
        if !self.coords[0].is_empty() {
            for (j, c) in self.coords.iter_mut().enumerate() {
                c[key as usize] = p[j];
            }
        }
        let old = match &mut self.dense {
            Some(v) => std::mem::replace(&mut v[key as usize], idx),
            None => self.sparse.insert(key, idx).unwrap_or(EMPTY),
        };
        self.next.push(old);
    }

    /// The dense index of p's cell when the branch-free row scan applies (a grid with `rows`
    /// and the 5^d block inside the grid).
    #[inline(always)]
    fn row_base(&self, p: &[f64; D]) -> Option<i64> {
        if self.rows.is_empty() {
            return None;
        }
        let c = self.cell_of(p);
        (0..D)
            .all(|j| c[j] >= 2 && c[j] + 2 < self.dims[j])
            .then(|| self.key(&c) as i64)
    }

    /// Whether `accept(Σⱼ term(j, sⱼ))` holds for a sample s in the 5^d block of cells around
    /// `base`, scanned branch-free eight cells at a time (see `rows`): the three cells past
    /// offset +2 of each row are at least 2h > r away along it, so the exact predicates used
    /// here never accept them, and an empty cell holds NaN, which no predicate accepts. Written
    /// lane by lane so that it vectorizes across the cells.
    #[inline(always)]
    fn rows_any(
        &self,
        base: i64,
        term: impl Fn(usize, f64) -> f64,
        accept: impl Fn(f64) -> bool,
    ) -> bool {
        let mut hit = [false; 8];
        for &row in &self.rows {
            let s = (base + row) as usize;
            let mut sum = [0.0f64; 8];
            for (j, col) in self.coords.iter().enumerate() {
                let cells: &[f64; 8] = col[s..s + 8].try_into().expect("eight cells");
                for l in 0..8 {
                    sum[l] += term(j, cells[l]);
                }
            }
            for l in 0..8 {
                hit[l] |= accept(sum[l]);
            }
        }
        hit.iter().fold(false, |a, &b| a | b)
    }

    /// Whether `f` holds for some sample in the neighbour cells of p's cell.
    #[inline(always)]
    fn any_near(&self, p: &[f64; D], mut f: impl FnMut(&[f64; D]) -> bool) -> bool {
        let c = self.cell_of(p);
        let interior = (0..D).all(|j| c[j] >= self.range && c[j] + self.range < self.dims[j]);
        if interior && !self.coords[0].is_empty() {
            let base = self.key(&c) as i64;
            // an empty cell holds NaN, for which every comparison in `f` is false
            return self.offsets.iter().any(|&(_, lin)| {
                let k = (base + lin) as usize;
                f(&arr(|j| self.coords[j][k]))
            });
        }
        let visit = |key: u64, f: &mut dyn FnMut(&[f64; D]) -> bool| {
            let mut q = self.head(key);
            while q != EMPTY {
                if f(&self.pts[q as usize]) {
                    return true;
                }
                q = self.next[q as usize];
            }
            false
        };
        if interior {
            let base = self.key(&c) as i64;
            return self
                .offsets
                .iter()
                .any(|&(_, lin)| visit((base + lin) as u64, &mut f));
        }
        self.offsets.iter().any(|(off, _)| {
            let mut nc = [0i64; D];
            for j in 0..D {
                let v = c[j] + off[j];
                nc[j] = if self.toroidal {
                    v.rem_euclid(self.dims[j])
                } else if v < 0 || v >= self.dims[j] {
                    return false;
                } else {
                    v
                };
            }
            visit(self.key(&nc), &mut f)
        })
    }

    #[inline(always)]
    fn axis_dist(&self, j: usize, a: f64, b: f64) -> f64 {
        let dx = (a - b).abs();
        if self.toroidal {
            dx.min(self.len[j] - dx)
        } else {
            dx
        }
    }

    /// Whether a sample lies closer than r to p.
    #[inline(always)]
    fn conflicts(&self, p: &[f64; D]) -> bool {
        let r2 = self.r2;
        if self.toroidal {
            self.any_near(p, |s| {
                (0..D)
                    .map(|j| self.axis_dist(j, p[j], s[j]).powi(2))
                    .sum::<f64>()
                    < r2
            })
        } else if let Some(base) = self.row_base(p) {
            self.rows_any(base, |j, s| (p[j] - s) * (p[j] - s), |d2| d2 < r2)
        } else {
            self.any_near(p, |s| {
                (0..D).map(|j| (p[j] - s[j]) * (p[j] - s[j])).sum::<f64>() < r2
            })
        }
    }

    /// Whether the box [lo, hi] lies entirely within distance r of one sample: its farthest
    /// point from the sample (per axis the farther end, or half the period when toroidal and
    /// the antipode is inside) is within r.
    #[inline(always)]
    fn covered(&self, lo: &[f64; D], hi: &[f64; D]) -> bool {
        let centre: [f64; D] = arr(|j| 0.5 * (lo[j] + hi[j]));
        let r2 = self.r2;
        if !self.toroidal {
            // (a NaN coordinate, an empty cell, makes the sum NaN and the test false)
            let far = |a: f64, b: f64| if a > b { a } else { b };
            if let Some(base) = self.row_base(&centre) {
                return self.rows_any(
                    base,
                    |j, s| far((s - lo[j]).abs(), (hi[j] - s).abs()).powi(2),
                    |d2| d2 <= r2,
                );
            }
            return self.any_near(&centre, |s| {
                (0..D)
                    .map(|j| far((s[j] - lo[j]).abs(), (hi[j] - s[j]).abs()).powi(2))
                    .sum::<f64>()
                    <= r2
            });
        }
        self.any_near(&centre, |s| {
            let mut d2 = 0.0;
            for j in 0..D {
                let l = self.len[j];
                let anti = (s[j] + 0.5 * l - self.lower[j]).rem_euclid(l) + self.lower[j];
                let inside = |x: f64| lo[j] <= x && x <= hi[j];
                let far = if inside(anti) || inside(anti + l) || inside(anti - l) {
                    0.5 * l
                } else {
                    self.axis_dist(j, lo[j], s[j])
                        .max(self.axis_dist(j, hi[j], s[j]))
                };
                d2 += far * far;
            }
            d2 <= r2
        })
    }
}

/// The farther of |s − lo| and |hi − s| per lane, as `far` of [`Grid::covered`] computes it
/// (the second when the first is not greater, NaN included), for [`Grid::children_avx512`].
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f")]
#[inline]
unsafe fn far_avx512(
    s: std::arch::x86_64::__m512d,
    lo: std::arch::x86_64::__m512d,
    hi: std::arch::x86_64::__m512d,
) -> std::arch::x86_64::__m512d {
    use std::arch::x86_64::*;
    let a = _mm512_abs_pd(_mm512_sub_pd(s, lo));
    let b = _mm512_abs_pd(_mm512_sub_pd(hi, s));
    _mm512_mask_blend_pd(_mm512_cmp_pd_mask::<_CMP_GT_OQ>(a, b), b, a)
}

/// The samples near one active point, by axis, padded with NaN to whole vectors of eight.
struct Near<const D: usize> {
    coords: [Vec<f64>; D],
    len: usize,
}

impl<const D: usize> Default for Near<D> {
    fn default() -> Self {
        Near {
            coords: std::array::from_fn(|_| Vec::new()),
            len: 0,
        }
    }
}

impl<const D: usize> Near<D> {
    fn clear(&mut self) {
        self.len = 0;
    }

    /// The first and last coordinates of the list (the two of a 2D list).
    fn coords_2d(&self) -> (&[f64], &[f64]) {
        (&self.coords[0], &self.coords[D - 1])
    }

    /// The listed samples and the NaN after them: whole vectors of eight.
    #[inline(always)]
    fn padded(&self) -> usize {
        self.len.div_ceil(8) * 8
    }

    /// Makes the buffers (kept between uses, values past `padded` stale) hold `n` values.
    fn reserve(&mut self, n: usize) {
        for c in &mut self.coords {
            if c.len() < n {
                c.resize(n.div_ceil(8) * 8, f64::NAN);
            }
        }
    }

    fn push(&mut self, p: &[f64; D]) {
        self.reserve(self.len + 8);
        for (c, &v) in self.coords.iter_mut().zip(p) {
            if self.len % 8 == 0 {
                c[self.len..self.len + 8].fill(f64::NAN);
            }
            c[self.len] = v;
        }
        self.len += 1;
    }

    /// Replaces the list by the samples, in order, of the runs (start, count ≤ 8) of
    /// consecutive cells of a dense grid (`coords`, NaN when empty) within squared distance
    /// `reach2` of `centre`.
    #[inline(always)]
    fn gather(
        &mut self,
        coords: &[Vec<f64>; D],
        runs: impl Iterator<Item = (usize, usize)> + Clone,
        centre: &[f64; D],
        reach2: f64,
    ) {
        self.clear();
        #[cfg(target_arch = "x86_64")]
        if crate::simd::has_avx512() {
            // SAFETY: AVX-512 F is present; `gather_avx512` checks the bounds.
            return unsafe { self.gather_avx512(coords, runs, centre, reach2) };
        }
        for (start, count) in runs {
            for k in start..start + count {
                let q: [f64; D] = arr(|j| coords[j][k]);
                let d2: f64 = (0..D)
                    .map(|j| (q[j] - centre[j]) * (q[j] - centre[j]))
                    .sum();
                if d2 <= reach2 {
                    self.push(&q);
                }
            }
        }
    }

    /// [`Near::gather`] by a masked load, a compare and a compression per axis and run.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx512f,popcnt")]
    unsafe fn gather_avx512(
        &mut self,
        coords: &[Vec<f64>; D],
        runs: impl Iterator<Item = (usize, usize)> + Clone,
        centre: &[f64; D],
        reach2: f64,
    ) {
        use std::arch::x86_64::*;
        let mut room = 8;
        for (start, count) in runs.clone() {
            assert!(count <= 8 && coords.iter().all(|c| start + count <= c.len()));
            room += count;
        }
        // every kept sample, plus a whole vector written past the last
        self.reserve(room);
        let nan = _mm512_set1_pd(f64::NAN);
        let (c0, r2) = (centre.map(|c| _mm512_set1_pd(c)), _mm512_set1_pd(reach2));
        for (start, count) in runs {
            let m = ((1u32 << count) - 1) as __mmask8;
            let mut d2 = _mm512_setzero_pd();
            let mut q = [nan; D];
            for j in 0..D {
                q[j] = _mm512_maskz_loadu_pd(m, coords[j].as_ptr().add(start));
                let t = _mm512_sub_pd(q[j], c0[j]);
                d2 = _mm512_add_pd(d2, _mm512_mul_pd(t, t));
            }
            // ordered compare: an empty cell (NaN) is never kept
            let keep = _mm512_mask_cmp_pd_mask::<_CMP_LE_OQ>(m, d2, r2);
            for (c, &v) in self.coords.iter_mut().zip(&q) {
                // the kept lanes first, then NaN: the padding stays NaN
                let packed = _mm512_mask_compress_pd(nan, keep, v);
                _mm512_storeu_pd(c.as_mut_ptr().add(self.len), packed);
            }
            self.len += keep.count_ones() as usize;
        }
        for c in &mut self.coords {
            _mm512_storeu_pd(c.as_mut_ptr().add(self.len), nan);
        }
    }

    /// Whether a sample listed at or after `from` lies closer than r to p (the predicate of
    /// [`Near::conflicts`], one sample at a time: few are checked).
    #[inline(always)]
    fn conflicts_after(&self, from: usize, p: &[f64; D], r2: f64) -> bool {
        (from..self.len).any(|k| {
            let mut sum = 0.0;
            for (j, col) in self.coords.iter().enumerate() {
                sum += (p[j] - col[k]) * (p[j] - col[k]);
            }
            sum < r2
        })
    }

    /// Whether `accept(Σⱼ term(j, sⱼ))` holds for a listed sample s, branch-free over the
    /// list (the NaN padding is accepted by none of the predicates used).
    #[inline(always)]
    fn any_listed(&self, term: impl Fn(usize, f64) -> f64, accept: impl Fn(f64) -> bool) -> bool {
        let mut hit = [false; 8];
        for k in (0..self.padded()).step_by(8) {
            let mut sum = [0.0f64; 8];
            for (j, col) in self.coords.iter().enumerate() {
                let c: &[f64; 8] = col[k..k + 8].try_into().expect("eight");
                for l in 0..8 {
                    sum[l] += term(j, c[l]);
                }
            }
            for l in 0..8 {
                hit[l] |= accept(sum[l]);
            }
        }
        hit.iter().fold(false, |a, &b| a | b)
    }

    /// Whether a listed sample lies closer than r (r2 = r²) to p: the same test as
    /// [`Grid::conflicts`].
    #[inline(always)]
    fn conflicts(&self, p: &[f64; D], r2: f64) -> bool {
        self.any_listed(|j, s| (p[j] - s) * (p[j] - s), |d2| d2 < r2)
    }
}

impl<const D: usize> Near<D> {
    /// Whether one listed sample's disk contains the box [lo, hi]: the predicate of
    /// [`Grid::covered`] (without wrap-around), with the same operations.
    #[inline(always)]
    fn covers(&self, lo: &[f64; D], hi: &[f64; D], r2: f64) -> bool {
        let far = |a: f64, b: f64| if a > b { a } else { b };
        self.any_listed(
            |j, s| far((s - lo[j]).abs(), (hi[j] - s).abs()).powi(2),
            |d2| d2 <= r2,
        )
    }
}

impl<const D: usize> Grid<D> {
    /// Fills `near` with every sample that can contain a child (side `half`) of the cell with
    /// lower corner `lo` — those within r plus a quarter of the cell's diagonal of its centre
    /// (a sample containing a box is within r of the box's centre) — when the cell lies inside
    /// one background cell whose 5^d block `rows` scans; returns whether it did.
    fn gather_covering(&self, lo: &[f64; D], half: [f64; D], near: &mut Near<D>) -> bool {
        let centre: [f64; D] = arr(|j| lo[j] + half[j]);
        let Some(base) = self.row_base(&centre) else {
            return false;
        };
        let quarter2: f64 = half.iter().map(|h| 0.25 * h * h).sum();
        let reach = self.r2.sqrt() + quarter2.sqrt();
        let reach2 = reach * reach * (1.0 + 1e-9);
        let runs = self.rows.iter().map(|&row| ((base + row) as usize, 8));
        near.gather(&self.coords, runs, &centre, reach2);
        true
    }

    /// The uncovered children of the cell `lo` as [`uncovered_children_body`] finds them
    /// through [`Grid::gather_covering`] and [`Near::covers`], in one pass: the block's rows
    /// compressed into a list on the stack, then each child tested against it, by the same
    /// operations. Returns false (nothing done) where `gather_covering` does not apply.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx512f,popcnt")]
    unsafe fn children_avx512(
        &self,
        lo: &[f64; D],
        half: [f64; D],
        out: &mut Vec<[f64; D]>,
    ) -> bool {
        use std::arch::x86_64::*;
        let centre: [f64; D] = arr(|j| lo[j] + half[j]);
        if self.rows.len() != 5 {
            return false;
        }
        let Some(base) = self.row_base(&centre) else {
            return false;
        };
        let quarter2: f64 = half.iter().map(|h| 0.25 * h * h).sum();
        let reach = self.r2.sqrt() + quarter2.sqrt();
        let reach2 = _mm512_set1_pd(reach * reach * (1.0 + 1e-9));
        let nan = _mm512_set1_pd(f64::NAN);
        let c0 = centre.map(|c| _mm512_set1_pd(c));
        // the kept samples packed into one vector per axis (NaN past them) while they fit,
        // in registers: each row's kept lanes expanded behind those before
        let mut packed = [nan; D];
        let mut len = 0;
        let mut rows = [[nan; D]; 5];
        let mut keeps = [0 as __mmask8; 5];
        for (r, &row) in self.rows.iter().enumerate() {
            let s = (base + row) as usize;
            let mut d2 = _mm512_setzero_pd();
            for j in 0..D {
                rows[r][j] = _mm512_loadu_pd(self.coords[j][s..s + 8].as_ptr());
                let t = _mm512_sub_pd(rows[r][j], c0[j]);
                d2 = _mm512_add_pd(d2, _mm512_mul_pd(t, t));
            }
            keeps[r] = _mm512_cmp_pd_mask::<_CMP_LE_OQ>(d2, reach2);
            let k = keeps[r].count_ones() as usize;
            if keeps[r] != 0 && len + k <= 8 {
                let into = (((1u32 << k) - 1) << len) as __mmask8;
                for j in 0..D {
                    let c = _mm512_maskz_compress_pd(keeps[r], rows[r][j]);
                    packed[j] = _mm512_mask_expand_pd(packed[j], into, c);
                }
            }
            len += k;
        }
        let r2 = _mm512_set1_pd(self.r2);
        for child in 0..(1usize << D) {
            let clo: [f64; D] = arr(|j| lo[j] + if child >> j & 1 == 1 { half[j] } else { 0.0 });
            if (0..D).any(|j| clo[j] >= self.upper[j]) {
                continue;
            }
            let chi: [f64; D] = arr(|j| (clo[j] + half[j]).min(self.upper[j]));
            let (cl, ch) = (
                clo.map(|x| _mm512_set1_pd(x)),
                chi.map(|x| _mm512_set1_pd(x)),
            );
            let test = |v: &[__m512d; D], m: __mmask8| -> bool {
                let mut sum = _mm512_setzero_pd();
                for j in 0..D {
                    let f = far_avx512(v[j], cl[j], ch[j]);
                    sum = _mm512_add_pd(sum, _mm512_mul_pd(f, f));
                }
                _mm512_mask_cmp_pd_mask::<_CMP_LE_OQ>(m, sum, r2) != 0
            };
            let hit = if len <= 8 {
                test(&packed, 0xff)
            } else {
                // too many to pack: the kept lanes of each row
                (0..self.rows.len()).any(|r| keeps[r] != 0 && test(&rows[r], keeps[r]))
            };
            if !hit {
                out.push(clo);
            }
        }
        true
    }

    /// Fills `near` with the samples within 3r (and a hair: candidates lie within 2r up to
    /// rounding) of `centre`, when the grid is a dense 2D one-point-per-cell grid without
    /// wrap-around; returns whether it did (else the caller tests against the grid).
    fn gather_near(&self, centre: &[f64; D], near: &mut Near<D>) -> bool {
        if D != 2 || self.toroidal || self.rows.is_empty() {
            return false;
        }
        let reach2 = 9.0 * self.r2 * (1.0 + 1e-9);
        // the cells the disk of radius 3r (and a margin) touches: at most 10 per axis
        let reach = 3.0 * self.r2.sqrt() * (1.0 + 1e-6);
        let lo = self.cell_of(&arr(|j| centre[j] - reach));
        let hi = self.cell_of(&arr(|j| centre[j] + reach));
        let ((x0, x1), (y0, y1)) = ((lo[0], hi[0]), (lo[1], hi[1]));
        let cells = (y1 - y0 + 1) as usize;
        let runs = (x0..=x1).flat_map(|cx| {
            let row = (cx * self.strides[0] + y0) as usize;
            (0..cells)
                .step_by(8)
                .map(move |at| (row + at, (cells - at).min(8)))
        });
        near.gather(&self.coords, runs, centre, reach2);
        true
    }
}

/// Unit-ball volume in d dimensions.
fn ball_volume(d: usize, r: f64) -> f64 {
    let pi = std::f64::consts::PI;
    let mut v = [
        1.0,
        2.0,
        pi,
        4.0 / 3.0 * pi,
        pi * pi / 2.0,
        8.0 / 15.0 * pi * pi,
        pi * pi * pi / 6.0,
    ][d.min(6)];
    v *= r.powi(d as i32);
    v
}

/// An upper bound on the number of points: disjoint balls of radius r/2 in the domain grown by
/// r/2 on every side.
pub fn max_count(cfg: &PoissonConfig) -> f64 {
    let d = cfg.lower.len();
    let grow = if cfg.toroidal { 0.0 } else { cfg.radius };
    let vol: f64 = (0..d).map(|j| cfg.upper[j] - cfg.lower[j] + grow).product();
    (vol / ball_volume(d, cfg.radius / 2.0)).ceil() + 1.0
}

/// Runs Poisson disk sampling; returns the points row-major (count × d).
pub fn poisson_disk(cfg: &PoissonConfig) -> Result<Vec<f64>> {
    let d = cfg.lower.len();
    if !(1..=6).contains(&d) {
        return Err(Error::range("d", d, "1..=6 for poisson"));
    }
    if cfg.upper.len() != d {
        return Err(Error::invalid(
            "u_bounds",
            format!("has {} entries, l_bounds has {d}", cfg.upper.len()),
        ));
    }
    let r = cfg.radius;
    if !(r.is_finite() && r > 0.0) {
        return Err(Error::range("radius", r, "a finite number > 0"));
    }
    for j in 0..d {
        if !(cfg.lower[j].is_finite() && cfg.upper[j].is_finite() && cfg.lower[j] < cfg.upper[j]) {
            return Err(Error::invalid(
                "bounds",
                format!(
                    "axis {j}: l_bounds = {} must be below u_bounds = {}, both finite",
                    cfg.lower[j], cfg.upper[j]
                ),
            ));
        }
    }
    if cfg.ncandidates == 0 || cfg.ncandidates > 10_000 {
        return Err(Error::range("ncandidates", cfg.ncandidates, "1..=10000"));
    }
    let len: Vec<f64> = (0..d).map(|j| cfg.upper[j] - cfg.lower[j]).collect();
    if cfg.toroidal && len.iter().any(|&l| r >= l / 2.0) {
        return Err(Error::range(
            "radius",
            r,
            "below half of every side of the domain when toroidal",
        ));
    }
    let est = max_count(cfg);
    let cap = cfg.max_points.map_or(est, |m| est.min(m as f64));
    let needed = cap * d as f64 * 8.0 * 3.0; // points + grid links + working set
    if needed > cfg.memory_limit as f64 || !needed.is_finite() {
        return Err(Error::MemoryLimit {
            needed: needed.min(u128::MAX as f64) as u128,
            limit: cfg.memory_limit,
        });
    }
    let base_h = if d <= 3 { r / (d as f64).sqrt() } else { r };
    let cells: f64 = len.iter().map(|l| (l / base_h).ceil().max(1.0)).product();
    if cells >= 9.0e18 {
        return Err(Error::range(
            "radius",
            r,
            "large enough that the background grid has fewer than 2^63 cells",
        ));
    }
    let pts = match d {
        1 => flatten::<1>(cfg, est),
        2 => flatten::<2>(cfg, est),
        3 => flatten::<3>(cfg, est),
        4 => flatten::<4>(cfg, est),
        5 => flatten::<5>(cfg, est),
        _ => flatten::<6>(cfg, est),
    };
    Ok(pts)
}

fn flatten<const D: usize>(cfg: &PoissonConfig, est: f64) -> Vec<f64> {
    sample::<D>(cfg, est).into_iter().flatten().collect()
}

/// cos and sin of 2πk/4096, k < 4096, computed once.
fn unit_circle() -> &'static [[f64; 2]] {
    static TABLE: std::sync::OnceLock<Vec<[f64; 2]>> = std::sync::OnceLock::new();
    TABLE.get_or_init(|| {
        (0..4096)
            .map(|k| {
                let (s, c) = (std::f64::consts::TAU * k as f64 / 4096.0).sin_cos();
                [c, s]
            })
            .collect()
    })
}

/// A uniform random unit vector (by rejection from the square in 2D, a normalised Gaussian
/// otherwise).
#[inline]
fn direction<const D: usize>(rng: &mut Rng) -> [f64; D] {
    if D == 2 {
        loop {
            let (x, y) = (2.0 * rng.unit() - 1.0, 2.0 * rng.unit() - 1.0);
            let q = x * x + y * y;
            if q <= 1.0 && q > 1e-12 {
                let s = 1.0 / q.sqrt();
                return arr(|j| if j == 0 { x * s } else { y * s });
            }
        }
    }
    let v: [f64; D] = arr(|_| rng.normal());
    let norm = v.iter().map(|x| x * x).sum::<f64>().sqrt().max(1e-300);
    v.map(|x| x / norm)
}

/// Bridson's algorithm in the slab slab.0 ≤ x₀ < slab.1 of the domain, into `grid`, until it
/// holds `target` points (see the module docs).
#[inline(always)]
fn bridson_body<const D: usize>(
    grid: &mut Grid<D>,
    cfg: &PoissonConfig,
    slab: (f64, f64),
    rng: &mut Rng,
    target: u64,
) {
    let r = cfg.radius;
    let len: [f64; D] = arr(|j| cfg.upper[j] - cfg.lower[j]);
    let count = |g: &Grid<D>| g.pts.len() as u64;
    let first: [f64; D] = arr(|j| {
        if j == 0 {
            slab.0 + rng.unit() * (slab.1 - slab.0)
        } else {
            cfg.lower[j] + rng.unit() * len[j]
        }
    });
    grid.insert(first);
    let mut active: Vec<u32> = vec![0];
    let shell = (1u64 << D) as f64 - 1.0;
    let mut near = Near::<D>::default();
    let (lower, upper, r2) = (grid.lower, grid.upper, grid.r2);
    let wide = cfg!(target_arch = "x86_64") && D == 2 && crate::simd::has_avx512();
    // the candidate at `step` from `centre`, and whether it lies in the slab
    let place = |centre: &[f64; D], step: &[f64; D]| -> ([f64; D], bool) {
        let mut inside = true;
        let cand: [f64; D] = arr(|j| {
            let v = centre[j] + step[j];
            if cfg.toroidal {
                let w = (v - lower[j]).rem_euclid(len[j]) + lower[j];
                if w >= upper[j] {
                    lower[j]
                } else {
                    w
                }
            } else {
                let (lo, hi) = if j == 0 { slab } else { (lower[j], upper[j]) };
                inside &= v >= lo && v < hi;
                v
            }
        });
        (cand, inside)
    };
    while !active.is_empty() && count(grid) < target {
        let a = crate::math::hash::below(rng.next(), active.len() as u64) as usize;
        let centre = grid.pts[active[a] as usize];
        // every candidate lies within 2r of the centre, so only samples within 3r can
        // conflict with it: gathered once per active point (2D dense grids), each candidate
        // is tested against that short list instead of its cell neighbourhood
        let local = grid.gather_near(&centre, &mut near);
        if local && D == 2 && !cfg.surface {
            // one random word per candidate, so a batch of candidates can be drawn and tested
            // against the list at once (with AVX-512 eight candidates per vector); the few that
            // pass are then taken in order, each also tested against those taken before it in
            // the batch: the candidates one at a time
            let mut left = cfg.ncandidates as usize;
            'batches: while left > 0 {
                let m = left.min(BATCH);
                left -= m;
                let mut cand = [[0.0f64; D]; BATCH];
                let mut ok = [false; BATCH];
                if wide {
                    #[cfg(target_arch = "x86_64")]
                    {
                        let bounds = [slab, (lower[D - 1], upper[D - 1])];
                        let ends = [centre[0], centre[D - 1]];
                        // SAFETY: AVX-512 F and DQ are present (`wide`).
                        let (cx, cy, free) = unsafe {
                            batch_avx512(rng.0, m, r, ends, bounds, near.coords_2d(), near.len, r2)
                        };
                        rng.0 = rng.0.wrapping_add(GOLDEN.wrapping_mul(m as u64));
                        for c in 0..m {
                            cand[c] = arr(|j| if j == 0 { cx[c] } else { cy[c] });
                            ok[c] = free >> c & 1 == 1;
                        }
                    }
                } else {
                    for c in 0..m {
                        let step = annulus_step::<D>(rng.next(), r);
                        (cand[c], ok[c]) = place(&centre, &step);
                    }
                    for c in 0..m {
                        ok[c] &= !near.conflicts(&cand[c], r2);
                    }
                }
                let taken = near.len;
                for c in 0..m {
                    if ok[c] && !near.conflicts_after(taken, &cand[c], r2) {
                        near.push(&cand[c]);
                        grid.insert(cand[c]);
                        active.push((count(grid) - 1) as u32);
                        if count(grid) >= target {
                            break 'batches;
                        }
                    }
                }
            }
            active.swap_remove(a);
            continue;
        }
        for _ in 0..cfg.ncandidates {
            // offset = direction · ρ, with ρ uniform in the annulus volume: ρ^d uniform in
            // [r^d, (2r)^d]
            let step: [f64; D] = if D == 2 && !cfg.surface {
                annulus_step::<D>(rng.next(), r)
            } else {
                let dir = direction::<D>(rng);
                let rho = if cfg.surface {
                    r * (1.0 + 1e-12)
                } else {
                    r * (1.0 + rng.unit() * shell).powf(1.0 / D as f64)
                };
                dir.map(|x| x * rho)
            };
            let (cand, inside) = place(&centre, &step);
            let conflict = if local {
                near.conflicts(&cand, r2)
            } else {
                grid.conflicts(&cand)
            };
            if inside && !conflict {
                if local {
                    near.push(&cand);
                }
                grid.insert(cand);
                active.push((count(grid) - 1) as u32);
                if count(grid) >= target {
                    break;
                }
            }
        }
        active.swap_remove(a);
    }
}

/// Candidates drawn and tested together by [`bridson_body`] in 2D.
const BATCH: usize = 32;

/// The 2D candidates of [`bridson_body`] from the next `m` ≤ `BATCH` words at `state`, by
/// the operations of [`annulus_step`] and its `place`, eight at a time, and the mask of those
/// inside `bounds` (per axis, [lo, hi)) with no listed sample closer than r; the candidates
/// in lanes, the `len` listed samples broadcast one by one.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f,avx512dq")]
#[allow(clippy::too_many_arguments)]
unsafe fn batch_avx512(
    state: u64,
    m: usize,
    r: f64,
    centre: [f64; 2],
    bounds: [(f64, f64); 2],
    near: (&[f64], &[f64]),
    len: usize,
    r2: f64,
) -> ([f64; BATCH], [f64; BATCH], u32) {
    use std::arch::x86_64::*;
    const V: usize = BATCH / 8;
    assert!(m <= BATCH && len <= near.0.len() && len <= near.1.len());
    let table = unit_circle().as_ptr() as *const f64;
    let f = _mm512_set1_pd;
    let (c1, c2) = (
        _mm512_set1_epi64(0xbf58_476d_1ce4_e5b9u64 as i64),
        _mm512_set1_epi64(0x94d0_49bb_1331_11ebu64 as i64),
    );
    let low26 = _mm512_set1_epi64(0x3ff_ffff);
    let lane = _mm512_set_epi64(8, 7, 6, 5, 4, 3, 2, 1);
    let (mut cx, mut cy) = ([f(0.0); V], [f(0.0); V]);
    let mut inside = [0 as __mmask8; V];
    for v in 0..V {
        // word t = mix64(state + t·GOLDEN), t = 8v + 1 … 8v + 8
        let t = _mm512_add_epi64(lane, _mm512_set1_epi64(8 * v as i64));
        let g = _mm512_mullo_epi64(t, _mm512_set1_epi64(GOLDEN as i64));
        let mut x = _mm512_add_epi64(_mm512_set1_epi64(state as i64), g);
        x = _mm512_xor_si512(x, _mm512_srli_epi64::<30>(x));
        x = _mm512_mullo_epi64(x, c1);
        x = _mm512_xor_si512(x, _mm512_srli_epi64::<27>(x));
        x = _mm512_mullo_epi64(x, c2);
        x = _mm512_xor_si512(x, _mm512_srli_epi64::<31>(x));
        let idx = _mm512_slli_epi64::<1>(_mm512_srli_epi64::<52>(x));
        let c0 = _mm512_i64gather_pd::<8>(idx, table);
        let s0 = _mm512_i64gather_pd::<8>(_mm512_add_epi64(idx, _mm512_set1_epi64(1)), table);
        let bits = |w: __m512i| _mm512_cvtepi64_pd(_mm512_and_si512(w, low26));
        let delta = _mm512_mul_pd(bits(_mm512_srli_epi64::<26>(x)), f(ANGLE_STEP));
        let cd = _mm512_sub_pd(f(1.0), _mm512_mul_pd(_mm512_mul_pd(f(0.5), delta), delta));
        let cube = _mm512_mul_pd(_mm512_mul_pd(delta, delta), delta);
        let sd = _mm512_sub_pd(delta, _mm512_div_pd(cube, f(6.0)));
        let u = _mm512_mul_pd(bits(x), f(1.0 / 67_108_864.0));
        let rho = _mm512_mul_pd(
            f(r),
            _mm512_sqrt_pd(_mm512_add_pd(f(1.0), _mm512_mul_pd(f(3.0), u))),
        );
        let px = _mm512_sub_pd(_mm512_mul_pd(c0, cd), _mm512_mul_pd(s0, sd));
        let py = _mm512_add_pd(_mm512_mul_pd(s0, cd), _mm512_mul_pd(c0, sd));
        cx[v] = _mm512_add_pd(f(centre[0]), _mm512_mul_pd(px, rho));
        cy[v] = _mm512_add_pd(f(centre[1]), _mm512_mul_pd(py, rho));
        let within = |p: __m512d, (lo, hi): (f64, f64)| {
            _mm512_cmp_pd_mask::<_CMP_GE_OQ>(p, f(lo)) & _mm512_cmp_pd_mask::<_CMP_LT_OQ>(p, f(hi))
        };
        inside[v] = within(cx[v], bounds[0]) & within(cy[v], bounds[1]);
    }
    let mut hit = [0 as __mmask8; V];
    for k in 0..len {
        let (sx, sy) = (f(*near.0.get_unchecked(k)), f(*near.1.get_unchecked(k)));
        for v in 0..V {
            let (tx, ty) = (_mm512_sub_pd(cx[v], sx), _mm512_sub_pd(cy[v], sy));
            let d2 = _mm512_add_pd(_mm512_mul_pd(tx, tx), _mm512_mul_pd(ty, ty));
            hit[v] |= _mm512_cmp_pd_mask::<_CMP_LT_OQ>(d2, f(r2));
        }
    }
    let (mut ox, mut oy) = ([0.0; BATCH], [0.0; BATCH]);
    let mut free = 0u32;
    for v in 0..V {
        _mm512_storeu_pd(ox.as_mut_ptr().add(8 * v), cx[v]);
        _mm512_storeu_pd(oy.as_mut_ptr().add(8 * v), cy[v]);
        free |= u32::from(inside[v] & !hit[v]) << (8 * v);
    }
    let all = if m == 32 { u32::MAX } else { (1u32 << m) - 1 };
    (ox, oy, free & all)
}

/// Rotation per unit of the 26 angle bits of [`annulus_step`].
const ANGLE_STEP: f64 = std::f64::consts::TAU / 4096.0 / 67_108_864.0;

/// A 2D offset uniform in the annulus [r, 2r] from one random word: 12 bits pick a tabulated
/// angle, 26 bits rotate within its 2π/4096 step (sin/cos by their 3rd-order series, error
/// below 1e-12), 26 bits give the radius ρ = r·√(1 + 3u) (ρ² uniform in [r², 4r²]).
#[inline(always)]
fn annulus_step<const D: usize>(bits: u64, r: f64) -> [f64; D] {
    let [c0, s0] = unit_circle()[(bits >> 52) as usize];
    let delta = ((bits >> 26) & 0x3ff_ffff) as f64 * ANGLE_STEP;
    let (cd, sd) = (
        1.0 - 0.5 * delta * delta,
        delta - delta * delta * delta / 6.0,
    );
    let u = (bits & 0x3ff_ffff) as f64 * (1.0 / 67_108_864.0);
    let rho = r * (1.0 + 3.0 * u).sqrt();
    let (x, y) = (c0 * cd - s0 * sd, s0 * cd + c0 * sd);
    arr(|j| if j == 0 { x * rho } else { y * rho })
}

// The hot loops compiled for the widest instruction set (the neighbour scans vectorize); the
// same IEEE operations in the same order on every variant, so the same points.
crate::simd::dispatch!(bridson, bridson_body, (grid: &mut Grid<D>, cfg: &PoissonConfig, slab: (f64, f64), rng: &mut Rng, target: u64), [const D: usize]);
crate::simd::dispatch!(uncovered_cells, uncovered_cells_body, (grid: &Grid<D>, cells: std::ops::Range<i64>, h: [f64; D], out: &mut Vec<[f64; D]>), [const D: usize]);
crate::simd::dispatch!(uncovered_children, uncovered_children_body, (grid: &Grid<D>, cells: &[[f64; D]], half: [f64; D], out: &mut Vec<[f64; D]>), [const D: usize]);
crate::simd::dispatch!(dart_conflicts, dart_conflicts_body, (grid: &Grid<D>, cells: &[[f64; D]], side: [f64; D], rng: Rng, out: &mut Vec<bool>), [const D: usize]);

/// The lower corners of the cells k ∈ `cells` of the background grid (side h) that no
/// sample covers, in order.
#[inline(always)]
fn uncovered_cells_body<const D: usize>(
    g: &Grid<D>,
    cells: std::ops::Range<i64>,
    h: [f64; D],
    out: &mut Vec<[f64; D]>,
) {
    for k in cells {
        let lo: [f64; D] = arr(|j| g.lower[j] + ((k / g.strides[j]) % g.dims[j]) as f64 * h[j]);
        let hi: [f64; D] = arr(|j| (lo[j] + h[j]).min(g.upper[j]));
        if !g.covered(&lo, &hi) {
            out.push(lo);
        }
    }
}

/// The children (side `half`) of `cells` that no sample covers, in order.
#[inline(always)]
fn uncovered_children_body<const D: usize>(
    g: &Grid<D>,
    cells: &[[f64; D]],
    half: [f64; D],
    out: &mut Vec<[f64; D]>,
) {
    let mut near = Near::<D>::default();
    let wide = cfg!(target_arch = "x86_64") && D == 2 && crate::simd::has_avx512();
    for lo in cells {
        #[cfg(target_arch = "x86_64")]
        // SAFETY: AVX-512 F is present.
        if wide && unsafe { g.children_avx512(lo, half, out) } {
            continue;
        }
        let child_box = |child: usize| -> Option<([f64; D], [f64; D])> {
            let clo: [f64; D] = arr(|j| lo[j] + if child >> j & 1 == 1 { half[j] } else { 0.0 });
            if (0..D).any(|j| clo[j] >= g.upper[j]) {
                return None;
            }
            Some((clo, arr(|j| (clo[j] + half[j]).min(g.upper[j]))))
        };
        // the children lie in their parent's grid cell, so they share its neighbourhood: the
        // samples that can cover any of them are gathered once, then each child is tested
        // against that short list by the predicate of `Grid::covered`
        if g.gather_covering(lo, half, &mut near) {
            for child in 0..(1usize << D) {
                if let Some((clo, chi)) = child_box(child) {
                    if !near.covers(&clo, &chi, g.r2) {
                        out.push(clo);
                    }
                }
            }
            continue;
        }
        for child in 0..(1usize << D) {
            if let Some((clo, chi)) = child_box(child) {
                if !g.covered(&clo, &chi) {
                    out.push(clo);
                }
            }
        }
    }
}

/// The dart of cell `lo` (side `side`), from the D random words at `rng`.
#[inline(always)]
fn dart<const D: usize>(grid: &Grid<D>, lo: &[f64; D], side: [f64; D], rng: &mut Rng) -> [f64; D] {
    arr(|j| {
        let top = (lo[j] + side[j]).min(grid.upper[j]);
        let v = lo[j] + rng.unit() * (top - lo[j]);
        if v >= grid.upper[j] {
            grid.upper[j].next_down()
        } else {
            v
        }
    })
}

/// Whether the darts of `cells` conflict with the samples so far (`rng` at the first one's
/// words; each dart takes D words).
#[inline(always)]
fn dart_conflicts_body<const D: usize>(
    grid: &Grid<D>,
    cells: &[[f64; D]],
    side: [f64; D],
    rng: Rng,
    out: &mut Vec<bool>,
) {
    let mut rng = rng;
    for lo in cells {
        let p = dart(grid, lo, side, &mut rng);
        out.push(grid.conflicts(&p));
    }
}

/// One dart into each of `cells` (side `side`), kept when no sample is within r, until the
/// grid holds `target` points. The darts are tested against the samples placed before them
/// in parallel; the few that pass are tested again, in order, as they are placed (a sample
/// is never removed, so a dart rejected by the first test is rejected by the sequential
/// one): the same points as throwing them one by one.
fn darts<const D: usize>(
    grid: &mut Grid<D>,
    cells: &[[f64; D]],
    side: [f64; D],
    rng: &mut Rng,
    target: u64,
) {
    let per = CHUNK;
    let at = |rng: &Rng, k: usize| Rng(rng.0.wrapping_add(GOLDEN.wrapping_mul((k * D) as u64)));
    let g = &*grid;
    let start = rng.0;
    let rejected = by_chunks(cells, per, |b, c, out| {
        dart_conflicts(g, c, side, at(&Rng(start), b * per), out)
    });
    for (k, lo) in cells.iter().enumerate() {
        if rejected[k] {
            continue;
        }
        let p = dart(grid, lo, side, &mut at(&Rng(start), k));
        if !grid.conflicts(&p) {
            grid.insert(p);
            if grid.pts.len() as u64 >= target {
                break;
            }
        }
    }
    *rng = at(&Rng(start), cells.len());
}

/// Marks (sets to 1) in `marks` the cells of side `side` (grid `dims`, `strides`) that the
/// disk of one of `pts` contains, by the test of [`Grid::covered`].
#[inline(always)]
fn mark_disks_body<const D: usize>(
    g: &Grid<D>,
    pts: &[[f64; D]],
    side: [f64; D],
    dims: [i64; D],
    strides: [i64; D],
    marks: &mut Vec<u8>,
) {
    let corner = |j: usize, k: i64| g.lower[j] + k as f64 * side[j];
    let r = g.r2.sqrt();
    for s in pts {
        let first: [i64; D] =
            arr(|j| (((s[j] - r - g.lower[j]) / side[j]).floor() as i64).clamp(0, dims[j] - 1));
        let last: [i64; D] =
            arr(|j| (((s[j] + r - g.lower[j]) / side[j]).floor() as i64).clamp(0, dims[j] - 1));
        // the far distance along each axis to each cell of the box, squared, computed
        // once per axis (a box spans at most 2r/side + 2 cells per axis)
        const SPAN: usize = 16;
        let mut far2 = [[0.0f64; SPAN]; D];
        for j in 0..D {
            assert!(last[j] - first[j] < SPAN as i64, "cells of side ≥ r/8");
            for k in first[j]..=last[j] {
                let lo = corner(j, k);
                let hi = (lo + side[j]).min(g.upper[j]);
                let a = (s[j] - lo).abs();
                let b = (hi - s[j]).abs();
                let far = if a > b { a } else { b };
                far2[j][(k - first[j]) as usize] = far * far;
            }
        }
        // the odometer over all axes but the last, the last axis a branch-free run
        let (run, tail) = (first[D - 1], (last[D - 1] - first[D - 1] + 1) as usize);
        let mut k = first;
        'odometer: loop {
            let mut d2 = 0.0;
            let mut idx = run;
            for j in 0..D - 1 {
                d2 += far2[j][(k[j] - first[j]) as usize];
                idx += k[j] * strides[j];
            }
            let row = &mut marks[idx as usize..idx as usize + tail];
            for (m, &f) in row.iter_mut().zip(&far2[D - 1][..tail]) {
                *m |= u8::from(d2 + f <= g.r2);
            }
            for j in (0..D - 1).rev() {
                k[j] += 1;
                if k[j] <= last[j] {
                    continue 'odometer;
                }
                k[j] = first[j];
            }
            break;
        }
    }
}

crate::simd::dispatch!(mark_disks, mark_disks_body, (g: &Grid<D>, pts: &[[f64; D]], side: [f64; D], dims: [i64; D], strides: [i64; D], marks: &mut Vec<u8>), [const D: usize]);

/// The lower corners, in index order, of the cells [lower + k·side, lower + (k + 1)·side)
/// (clipped to the domain) that no sample's disk contains — the same cells, by the same
/// test, as [`Grid::covered`] finds, but marked from each sample's bounding box.
fn uncovered_halves<const D: usize>(g: &Grid<D>, side: [f64; D]) -> Vec<[f64; D]> {
    let dims: [i64; D] = arr(|j| {
        let mut k = ((g.len[j] / side[j]).ceil() as i64).max(1);
        while k > 1 && g.lower[j] + (k - 1) as f64 * side[j] >= g.upper[j] {
            k -= 1;
        }
        k
    });
    let mut strides = [1i64; D];
    for j in (0..D.saturating_sub(1)).rev() {
        strides[j] = strides[j + 1] * dims[j + 1];
    }
    let total: i64 = dims.iter().product();
    let corner = |j: usize, k: i64| g.lower[j] + k as f64 * side[j];
    // each job marks into its own map of the cells (a byte per cell, branch-free), the maps
    // are or-ed: a cell is marked when some sample's disk contains it
    let mark = |mut marks: Vec<u8>, pts: &[[f64; D]]| -> Vec<u8> {
        mark_disks(g, pts, side, dims, strides, &mut marks);
        marks
    };
    let or = |mut a: Vec<u8>, b: Vec<u8>| {
        for (x, y) in a.iter_mut().zip(&b) {
            *x |= y;
        }
        a
    };
    let cells = total as usize;
    let marks = g
        .pts
        .par_chunks(CHUNK)
        .fold(|| vec![0u8; cells], mark)
        .reduce(|| vec![0u8; cells], or);
    marks
        .iter()
        .enumerate()
        .filter(|(_, &m)| m == 0)
        .map(|(i, _)| arr(|j| corner(j, (i as i64 / strides[j]) % dims[j])))
        .collect()
}

/// Work items per parallel job of the gap filling.
const CHUNK: usize = 1024;

/// The outputs of `f(chunk index, chunk, out)` over the chunks of `per` items, concatenated
/// in order; in parallel when there is more than one chunk (a single one runs here, without
/// the hand-off to the pool).
fn by_chunks<T: Sync, R: Send + Clone>(
    items: &[T],
    per: usize,
    f: impl Fn(usize, &[T], &mut Vec<R>) + Sync,
) -> Vec<R> {
    if items.len() <= per {
        let mut out = Vec::with_capacity(items.len());
        f(0, items, &mut out);
        return out;
    }
    items
        .par_chunks(per)
        .enumerate()
        .map(|(b, c)| {
            let mut out = Vec::with_capacity(c.len());
            f(b, c, &mut out);
            out
        })
        .collect::<Vec<_>>()
        .concat()
}

/// Bridson, then gap filling (see the module docs), for an already validated configuration.
fn sample<const D: usize>(cfg: &PoissonConfig, est: f64) -> Vec<[f64; D]> {
    let r = cfg.radius;
    let target = cfg.max_points.unwrap_or(u64::MAX);
    if target == 0 {
        return Vec::new();
    }
    let len: [f64; D] = arr(|j| cfg.upper[j] - cfg.lower[j]);
    // Background grid: side r/√d (one point per cell) for d ≤ 3, r for d ≥ 4; toroidal grids
    // shrink the side so the cells tile the period exactly.
    let base_h = if D <= 3 { r / (D as f64).sqrt() } else { r };
    let dims: [i64; D] = arr(|j| ((len[j] / base_h).ceil() as i64).max(1));
    let h: [f64; D] = arr(|j| {
        if cfg.toroidal {
            len[j] / dims[j] as f64
        } else {
            base_h
        }
    });
    let total_cells: f64 = dims.iter().map(|&g| g as f64).product();
    let dense = total_cells <= (1u64 << 24) as f64 || total_cells <= 4.0 * est;
    let mut rng = Rng(hash2(cfg.seed, 0x706f_6973));
    let count = |g: &Grid<D>| g.pts.len() as u64;

    // 1. Bridson. Without wrap-around, the two halves x < mid − r and x ≥ mid + r cannot
    // interact, so they run in parallel with their own random streams and are merged in a fixed
    // order (the strip between them is left to the gap filling): the same points on any
    // number of threads, and a count limit still gives a prefix of the unlimited run. The
    // first half's grid, holding its points in order, takes the second half's.
    let mut grid = if !cfg.toroidal && len[0] > 8.0 * r {
        let mid = cfg.lower[0] + 0.5 * len[0];
        let slabs = [(cfg.lower[0], mid - r), (mid + r, cfg.upper[0])];
        let mut parts: Vec<Grid<D>> = slabs
            .par_iter()
            .enumerate()
            .map(|(k, &slab)| {
                let mut g = Grid::<D>::new(cfg, h, dims, dense, D <= 3);
                let mut rng = Rng(hash2(hash2(cfg.seed, 0x706f_6973), k as u64 + 1));
                bridson(&mut g, cfg, slab, &mut rng, target);
                g
            })
            .collect();
        let second = parts.pop().expect("two slabs");
        let mut grid = parts.pop().expect("two slabs");
        for &p in &second.pts {
            if count(&grid) >= target {
                break;
            }
            grid.insert(p);
        }
        grid
    } else {
        let mut grid = Grid::<D>::new(cfg, h, dims, dense, D <= 3);
        bridson(
            &mut grid,
            cfg,
            (cfg.lower[0], cfg.upper[0]),
            &mut rng,
            target,
        );
        grid
    };

    // 2. Gap filling, on the background grid's cells (side h).
    if cfg.maximal && count(&grid) < target {
        let g = &grid;
        let ncells: i64 = dims.iter().product();
        let scatter =
            !cfg.toroidal && D <= 3 && (ncells << D) as f64 <= (1u64 << 22) as f64 + 16.0 * est;
        let (mut live, mut side, mut level) = if scatter {
            // the first level's cells (side h/2) marked covered from the samples' side: each
            // sample tests the few cells of its bounding box, instead of every cell scanning
            // its neighbourhood
            let half = h.map(|x| x / 2.0);
            (uncovered_halves(g, half), half, 1)
        } else {
            let jobs = (ncells as usize).div_ceil(CHUNK) as i64;
            let live = (0..jobs)
                .into_par_iter()
                .map(|b| {
                    let mut out = Vec::new();
                    let cells = b * CHUNK as i64..((b + 1) * CHUNK as i64).min(ncells);
                    uncovered_cells(g, cells, h, &mut out);
                    out
                })
                .collect::<Vec<_>>()
                .concat();
            (live, h, 0)
        };
        while !live.is_empty() && count(&grid) < target {
            darts(&mut grid, &live, side, &mut rng, target);
            if count(&grid) >= target || level >= 24 {
                break;
            }
            // split every live cell into 2^d children and keep the uncovered ones
            // (read-only on the grid, so in parallel; the order of `live` is kept)
            let half = side.map(|s| s / 2.0);
            let g = &grid;
            live = by_chunks(&live, CHUNK >> D, |_, cells, out| {
                uncovered_children(g, cells, half, out)
            });
            side = half;
            level += 1;
        }
    }
    grid.pts
}

pub(crate) fn run(req: &GenerateRequest) -> Result<PointSet> {
    count(req.n)?;
    let radius = req.options.float_or("radius", 0.05);
    let ncand = req.options.int_or("ncandidates", 30);
    if !(1..=10_000).contains(&ncand) {
        return Err(Error::range("ncandidates", ncand, "1..=10000"));
    }
    let mut cfg = PoissonConfig::unit(req.d, radius, req.seed);
    cfg.toroidal = req.options.bool_or("toroidal", false);
    cfg.ncandidates = ncand as u32;
    cfg.surface = req.options.str_or("hypersphere", "volume") == "surface";
    cfg.maximal = req.options.bool_or("maximal", true);
    cfg.max_points = Some(req.n);
    cfg.memory_limit = req.memory_limit;
    let data = poisson_disk(&cfg)?;
    Ok(PointSet {
        n: data.len() / req.d,
        d: req.d,
        data,
    })
}

/// Slow reference: dart throwing with a fixed number of consecutive failures before stopping
/// (Cook 1986). Used by tests to compare densities. O(n² · tries).
pub fn dart_throwing(d: usize, radius: f64, seed: u64, max_failures: u32) -> Vec<f64> {
    let mut rng = Rng(hash2(seed, 0x6461_7274));
    let mut pts: Vec<f64> = Vec::new();
    let mut fails = 0;
    let mut p = vec![0.0; d];
    while fails < max_failures {
        for x in p.iter_mut() {
            *x = rng.unit();
        }
        let ok = pts.chunks(d).all(|s| {
            s.iter()
                .zip(&p)
                .map(|(a, b)| (a - b) * (a - b))
                .sum::<f64>()
                >= radius * radius
        });
        if ok {
            pts.extend_from_slice(&p);
            fails = 0;
        } else {
            fails += 1;
        }
    }
    pts
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A 2D run's grid after Bridson, for the neighbour-test comparisons below.
    fn grid_after_bridson(r: f64, seed: u64) -> (PoissonConfig, Grid<2>) {
        let cfg = PoissonConfig::unit(2, r, seed);
        let h = [r / 2f64.sqrt(); 2];
        let side = (1.0 / h[0]).ceil() as i64;
        let mut grid = Grid::<2>::new(&cfg, h, [side, side], true, true);
        let mut rng = Rng(hash2(seed, 1));
        bridson(&mut grid, &cfg, (0.0, 1.0), &mut rng, u64::MAX);
        (cfg, grid)
    }

    #[test]
    fn gathered_neighbours_decide_conflicts_as_the_grid_does() {
        // candidates at distance r..2r (and a hair past 2r) from samples, as Bridson draws
        // them: the list gathered around the sample gives the grid's own answer every time
        let (cfg, grid) = grid_after_bridson(0.02, 4);
        let r = cfg.radius;
        let mut rng = Rng(77);
        let mut near = Near::<2>::default();
        let (mut conflicts, mut free) = (0, 0);
        for (k, centre) in grid.pts.iter().enumerate().step_by(3) {
            assert!(grid.gather_near(centre, &mut near), "sample {k}");
            for _ in 0..40 {
                let angle = std::f64::consts::TAU * rng.unit();
                let rho = r * (1.0 + 1.0000001 * rng.unit());
                let p = [centre[0] + rho * angle.cos(), centre[1] + rho * angle.sin()];
                if !(0.0..1.0).contains(&p[0]) || !(0.0..1.0).contains(&p[1]) {
                    continue;
                }
                let expected = grid.conflicts(&p);
                assert_eq!(
                    near.conflicts(&p, grid.r2),
                    expected,
                    "{p:?} near {centre:?}"
                );
                if expected {
                    conflicts += 1;
                } else {
                    free += 1;
                }
            }
        }
        // Bridson left gaps, so both answers occur
        assert!(conflicts > 1000 && free > 10, "{conflicts} {free}");
    }

    #[test]
    fn marking_from_the_samples_finds_the_cells_the_grid_scan_finds() {
        let (_, grid) = grid_after_bridson(0.02, 9);
        let half = [0.02 / 2f64.sqrt() / 2.0; 2];
        let marked = uncovered_halves(&grid, half);
        let side = (1.0 / half[0]).ceil() as i64;
        let mut scanned = Vec::new();
        for i in 0..side {
            for j in 0..side {
                let lo = [i as f64 * half[0], j as f64 * half[1]];
                if lo[0] >= 1.0 || lo[1] >= 1.0 {
                    continue;
                }
                let hi = [(lo[0] + half[0]).min(1.0), (lo[1] + half[1]).min(1.0)];
                if !grid.covered(&lo, &hi) {
                    scanned.push(lo);
                }
            }
        }
        assert!(!scanned.is_empty());
        assert_eq!(marked, scanned);
    }

    #[test]
    fn children_tested_against_one_list_are_the_ones_the_grid_keeps() {
        let (_, grid) = grid_after_bridson(0.02, 5);
        let half = [0.02 / 2f64.sqrt() / 2.0; 2];
        let live = uncovered_halves(&grid, half);
        let mut cells = live.clone();
        let mut side = half;
        // three levels down, each against the per-child test of the grid
        for _ in 0..3 {
            let quarter = side.map(|x| x / 2.0);
            let mut fast = Vec::new();
            uncovered_children(&grid, &cells, quarter, &mut fast);
            let mut slow = Vec::new();
            for lo in &cells {
                for child in 0..4 {
                    let clo = [
                        lo[0] + if child & 1 == 1 { quarter[0] } else { 0.0 },
                        lo[1] + if child & 2 == 2 { quarter[1] } else { 0.0 },
                    ];
                    if clo[0] >= 1.0 || clo[1] >= 1.0 {
                        continue;
                    }
                    let chi = [
                        (clo[0] + quarter[0]).min(1.0),
                        (clo[1] + quarter[1]).min(1.0),
                    ];
                    let by_rows = grid
                        .row_base(&[clo[0] + quarter[0] / 2.0, clo[1] + quarter[1] / 2.0])
                        .map(|base| {
                            let far = |a: f64, b: f64| if a > b { a } else { b };
                            grid.rows_any(
                                base,
                                |j, s| far((s - clo[j]).abs(), (chi[j] - s).abs()).powi(2),
                                |d2| d2 <= grid.r2,
                            )
                        });
                    let covered = grid.covered(&clo, &chi);
                    if let Some(b) = by_rows {
                        assert_eq!(b, covered, "{clo:?}");
                    }
                    if !covered {
                        slow.push(clo);
                    }
                }
            }
            assert!(!slow.is_empty() && slow.len() < 4 * cells.len());
            assert_eq!(fast, slow);
            cells = fast;
            side = quarter;
        }
    }

    /// The points of the algorithm as first written — one candidate, one dart and one child at
    /// a time, no vector kernels (FNV-1a of the coordinates' bits): the batched and vectorised
    /// code must give them bit for bit on every instruction set.
    #[test]
    fn the_points_are_those_of_the_one_at_a_time_algorithm() {
        let fnv = |p: &[f64]| {
            p.iter().fold(0xcbf2_9ce4_8422_2325u64, |h, v| {
                (h ^ v.to_bits()).wrapping_mul(0x100_0000_01b3)
            })
        };
        let mut limited = PoissonConfig::unit(2, 0.01, 5);
        limited.max_points = Some(3000);
        let mut torus = PoissonConfig::unit(2, 0.02, 3);
        torus.toroidal = true;
        let mut surface = PoissonConfig::unit(2, 0.01, 5);
        surface.surface = true;
        let cases = [
            (
                PoissonConfig::unit(2, 0.01, 1),
                6953,
                0x724d_a8ea_4817_e322u64,
            ),
            (PoissonConfig::unit(2, 0.05, 7), 297, 0x236d_9c69_5b39_a742),
            (PoissonConfig::unit(3, 0.05, 1), 6525, 0x2c40_e47b_258c_b5b4),
            (limited, 3000, 0x00b9_448d_62bc_9439),
            (torus, 1706, 0x696f_77b2_914d_215f),
            (surface, 8365, 0xd471_eb8a_e823_cf42),
        ];
        for (cfg, n, hash) in cases {
            let p = poisson_disk(&cfg).unwrap();
            assert_eq!((p.len() / cfg.lower.len(), fnv(&p)), (n, hash), "{cfg:?}");
        }
    }
}
