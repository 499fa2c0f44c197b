//! Maximal Poisson disk sampling in 1 to 6 dimensions: no two points closer than r, and —
//! when `maximal` — no point of the domain farther than r from every sample, so no further
//! point could be added.
//!
//! 1. Bridson (2007, "Fast Poisson Disk Sampling in Arbitrary Dimensions"): from a random first
//!    point, each active point proposes `ncandidates` points in the annulus [r, 2r] (uniform in
//!    its volume, or on the sphere of radius r for `hypersphere = surface`) and a candidate is
//!    kept if no sample lies within r; a point whose candidates all fail is retired. O(n).
//! 2. Gap filling (Ebeida, Mitchell, Patney, Davidson & Owens 2012, "A Simple Algorithm for
//!    Maximal Poisson-Disk Sampling in High Dimensions"): Bridson leaves gaps. Every cell of a
//!    background grid that is not entirely inside one sample's disk stays "live"; each round
//!    throws one dart into every live cell (kept if it is farther than r from all samples),
//!    then splits every live cell into 2^d children and keeps the children not yet covered.
//!    The live region shrinks geometrically; cells smaller than r·2^-24 are dropped (such a
//!    cell can only be a measure-zero sliver where disk boundaries meet).
//!
//! The background grid has cells of side r/√d (at most one point per cell) for d ≤ 3 and r
//! for d ≥ 4 (3^d neighbour cells instead of (2⌈√d⌉+1)^d), stored densely when that is small
//! and in a hash map otherwise, so memory stays O(n). `toroidal` wraps distances around the
//! domain. The points come in insertion order; a count limit stops early (the first n points
//! of the same run). Deterministic for a seed; single-threaded.

use super::{count, GenerateRequest, PointSet};
use crate::error::{Error, Result};
use crate::math::hash::{hash2, mix64, to_unit};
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

struct Rng(u64);
impl Rng {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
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

struct Grid {
    d: usize,
    lower: Vec<f64>,
    len: Vec<f64>,
    h: Vec<f64>,
    inv_h: Vec<f64>,
    dims: Vec<i64>,
    range: i64,
    r2: f64,
    toroidal: bool,
    dense: Option<Vec<u32>>,
    sparse: HashMap<u64, u32>,
    /// Neighbour offsets that can hold a point within r of the centre cell, with their linear
    /// (dense-index) offsets.
    offsets: Vec<([i64; 6], i64)>,
    /// 2D dense grids: the coordinates of each cell's point (NaN when empty), so the
    /// neighbour test is branch-free.
    xy: Vec<[f64; 2]>,
    next: Vec<u32>,
    pts: Vec<f64>,
}

impl Grid {
    fn key(&self, c: &[i64]) -> u64 {
        let mut k = 0u64;
        for j in 0..self.d {
            k = k * self.dims[j] as u64 + c[j] as u64;
        }
        k
    }
    fn cell_of(&self, p: &[f64], c: &mut [i64]) {
        for j in 0..self.d {
            // points lie in the domain, so the offset is ≥ 0 and truncation is the floor
            let v = ((p[j] - self.lower[j]) * self.inv_h[j]) as i64;
            c[j] = v.clamp(0, self.dims[j] - 1);
        }
    }
    fn head(&self, key: u64) -> u32 {
        match &self.dense {
            Some(v) => v[key as usize],
            None => *self.sparse.get(&key).unwrap_or(&EMPTY),
        }
    }
    fn insert(&mut self, p: &[f64]) {
        let idx = (self.pts.len() / self.d) as u32;
        self.pts.extend_from_slice(p);
        let mut c = [0i64; 6];
        self.cell_of(p, &mut c[..self.d]);
        let key = self.key(&c[..self.d]);
        if !self.xy.is_empty() {
            self.xy[key as usize] = [p[0], p[1]];
        }
        let old = match &mut self.dense {
            Some(v) => std::mem::replace(&mut v[key as usize], idx),
            None => self.sparse.insert(key, idx).unwrap_or(EMPTY),
        };
        self.next.push(old);
    }
    #[inline]
    fn axis_dist(&self, j: usize, a: f64, b: f64) -> f64 {
        let dx = (a - b).abs();
        if self.toroidal {
            dx.min(self.len[j] - dx)
        } else {
            dx
        }
    }
    /// The offsets in [-range, range]^d whose cells can hold a point within r of some point of
    /// the centre cell: the gap between the cells, h·√Σ max(|o_j| − 1, 0)², is below r.
    fn build_offsets(&mut self) {
        let d = self.d;
        let mut off = [-self.range; 6];
        let mut out = Vec::new();
        loop {
            let mut gap2 = 0.0;
            let mut lin = 0i64;
            let mut stride = 1i64;
            for j in (0..d).rev() {
                let g = (off[j].abs() - 1).max(0) as f64 * self.h[j];
                gap2 += g * g;
                lin += off[j] * stride;
                stride *= self.dims[j];
            }
            if gap2 < self.r2 {
                out.push((gap2, off, lin));
            }
            let mut j = 0;
            loop {
                if j == d {
                    // nearest cells first: a conflict or a covering point is usually found in
                    // the first few cells
                    out.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.2.cmp(&b.2)));
                    self.offsets = out.into_iter().map(|(_, o, l)| (o, l)).collect();
                    return;
                }
                off[j] += 1;
                if off[j] <= self.range {
                    break;
                }
                off[j] = -self.range;
                j += 1;
            }
        }
    }
    /// Calls `f(sample)` for every sample in the neighbour cells of p's cell; stops when f
    /// returns true, and returns whether it did.
    #[inline]
    fn any_near(&self, p: &[f64], mut f: impl FnMut(&[f64]) -> bool) -> bool {
        let d = self.d;
        let mut c = [0i64; 6];
        self.cell_of(p, &mut c[..d]);
        let interior = (0..d).all(|j| c[j] >= self.range && c[j] + self.range < self.dims[j]);
        if let (true, Some(cells)) = (interior, &self.dense) {
            let base = self.key(&c[..d]) as i64;
            for &(_, lin) in &self.offsets {
                let mut q = cells[(base + lin) as usize];
                while q != EMPTY {
                    let s = &self.pts[q as usize * d..q as usize * d + d];
                    if f(s) {
                        return true;
                    }
                    q = self.next[q as usize];
                }
            }
            return false;
        }
        let mut nc = [0i64; 6];
        for (off, _) in &self.offsets {
            let mut ok = true;
            for j in 0..d {
                let mut v = c[j] + off[j];
                if self.toroidal {
                    v = v.rem_euclid(self.dims[j]);
                } else if v < 0 || v >= self.dims[j] {
                    ok = false;
                    break;
                }
                nc[j] = v;
            }
            if ok {
                let mut q = self.head(self.key(&nc[..d]));
                while q != EMPTY {
                    let s = &self.pts[q as usize * d..q as usize * d + d];
                    if f(s) {
                        return true;
                    }
                    q = self.next[q as usize];
                }
            }
        }
        false
    }
    fn conflicts(&self, p: &[f64]) -> bool {
        let r2 = self.r2;
        if !self.toroidal && !self.xy.is_empty() {
            let (x, y) = (p[0], p[1]);
            let cx = ((x - self.lower[0]) * self.inv_h[0]) as i64;
            let cy = ((y - self.lower[1]) * self.inv_h[1]) as i64;
            let (rg, gx, gy) = (self.range, self.dims[0], self.dims[1]);
            if cx >= rg && cy >= rg && cx + rg < gx && cy + rg < gy {
                let base = (cx * gy + cy) as usize;
                for &(_, lin) in &self.offsets {
                    let s = self.xy[(base as i64 + lin) as usize];
                    let (dx, dy) = (s[0] - x, s[1] - y);
                    if dx * dx + dy * dy < r2 {
                        return true; // NaN (empty cell) compares false
                    }
                }
                return false;
            }
        }
        self.any_near(p, |s| {
            let mut d2 = 0.0;
            for j in 0..self.d {
                let dx = self.axis_dist(j, p[j], s[j]);
                d2 += dx * dx;
            }
            d2 < r2
        })
    }
    /// Whether the box [lo, hi] lies entirely within distance r of one sample.
    fn covered(&self, lo: &[f64], hi: &[f64]) -> bool {
        let d = self.d;
        if !self.toroidal && !self.xy.is_empty() {
            let cx = ((0.5 * (lo[0] + hi[0]) - self.lower[0]) * self.inv_h[0]) as i64;
            let cy = ((0.5 * (lo[1] + hi[1]) - self.lower[1]) * self.inv_h[1]) as i64;
            let (rg, gx, gy) = (self.range, self.dims[0], self.dims[1]);
            if cx >= rg && cy >= rg && cx + rg < gx && cy + rg < gy {
                let base = cx * gy + cy;
                for &(_, lin) in &self.offsets {
                    let s = self.xy[(base + lin) as usize];
                    let fx = (s[0] - lo[0]).abs().max((hi[0] - s[0]).abs());
                    let fy = (s[1] - lo[1]).abs().max((hi[1] - s[1]).abs());
                    if fx * fx + fy * fy <= self.r2 {
                        return true; // NaN (empty cell) compares false
                    }
                }
                return false;
            }
        }
        let mut centre = [0.0f64; 6];
        for j in 0..d {
            centre[j] = 0.5 * (lo[j] + hi[j]);
        }
        let r2 = self.r2;
        self.any_near(&centre[..d], |s| {
            let mut d2 = 0.0;
            for j in 0..d {
                let far = if self.toroidal {
                    let l = self.len[j];
                    let anti = (s[j] + 0.5 * l - self.lower[j]).rem_euclid(l) + self.lower[j];
                    let contains = |x: f64| lo[j] <= x && x <= hi[j];
                    if contains(anti) || contains(anti + l) || contains(anti - l) {
                        0.5 * l
                    } else {
                        self.axis_dist(j, lo[j], s[j])
                            .max(self.axis_dist(j, hi[j], s[j]))
                    }
                } else {
                    (s[j] - lo[j]).abs().max((hi[j] - s[j]).abs())
                };
                d2 += far * far;
                if d2 > r2 {
                    return false;
                }
            }
            d2 <= r2
        })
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
    let target = cfg.max_points.unwrap_or(u64::MAX);
    if target == 0 {
        return Ok(Vec::new());
    }
    // Background grid.
    let base_h = if d <= 3 { r / (d as f64).sqrt() } else { r };
    let dims: Vec<i64> = len
        .iter()
        .map(|&l| ((l / base_h).ceil() as i64).max(1))
        .collect();
    let h: Vec<f64> = if cfg.toroidal {
        (0..d).map(|j| len[j] / dims[j] as f64).collect()
    } else {
        vec![base_h; d]
    };
    let range = (0..d).map(|j| (r / h[j]).ceil() as i64).max().unwrap_or(1);
    let total_cells: f64 = dims.iter().map(|&g| g as f64).product();
    if total_cells >= 1.8e19 {
        return Err(Error::range(
            "radius",
            r,
            "large enough that the background grid has fewer than 2^64 cells",
        ));
    }
    let dense = total_cells <= (1u64 << 24) as f64 || total_cells <= 4.0 * est;
    let mut grid = Grid {
        d,
        lower: cfg.lower.clone(),
        len: len.clone(),
        h: h.clone(),
        inv_h: h.iter().map(|x| 1.0 / x).collect(),
        dims: dims.clone(),
        range,
        r2: r * r,
        toroidal: cfg.toroidal,
        dense: dense.then(|| vec![EMPTY; total_cells as usize]),
        sparse: HashMap::new(),
        offsets: Vec::new(),
        xy: if d == 2 && dense {
            vec![[f64::NAN; 2]; total_cells as usize]
        } else {
            Vec::new()
        },
        next: Vec::new(),
        pts: Vec::new(),
    };
    grid.build_offsets();
    let mut rng = Rng(hash2(cfg.seed, 0x706f_6973));
    let count = |g: &Grid| (g.pts.len() / d) as u64;

    // 1. Bridson.
    let mut p = vec![0.0; d];
    for j in 0..d {
        p[j] = cfg.lower[j] + rng.unit() * len[j];
    }
    grid.insert(&p);
    let mut active: Vec<u32> = vec![0];
    let mut cand = vec![0.0; d];
    'bridson: while !active.is_empty() && count(&grid) < target {
        let a = (crate::math::hash::below(rng.next(), active.len() as u64)) as usize;
        let mut centre = [0.0f64; 6];
        centre[..d].copy_from_slice(&grid.pts[active[a] as usize * d..active[a] as usize * d + d]);
        let mut found = false;
        for _ in 0..cfg.ncandidates {
            // a uniform direction (by angle in 2D, normalised Gaussian otherwise) and a radius
            // uniform in the annulus volume: ρ^d uniform in [r^d, (2r)^d]
            let mut norm;
            if d == 2 {
                // uniform direction by rejection from the square (acceptance π/4), no trig
                loop {
                    let (x, y) = (2.0 * rng.unit() - 1.0, 2.0 * rng.unit() - 1.0);
                    let q = x * x + y * y;
                    if q <= 1.0 && q > 1e-12 {
                        norm = q.sqrt();
                        cand[0] = x;
                        cand[1] = y;
                        break;
                    }
                }
            } else {
                norm = 0.0;
                for c in cand.iter_mut() {
                    *c = rng.normal();
                    norm += *c * *c;
                }
                norm = norm.sqrt().max(1e-300);
            }
            let rho = if cfg.surface {
                r * (1.0 + 1e-12)
            } else if d == 2 {
                r * (1.0 + 3.0 * rng.unit()).sqrt()
            } else {
                r * (1.0 + rng.unit() * ((1u64 << d) as f64 - 1.0)).powf(1.0 / d as f64)
            };
            let mut inside = true;
            for j in 0..d {
                let mut v = centre[j] + cand[j] / norm * rho;
                if cfg.toroidal {
                    v = (v - cfg.lower[j]).rem_euclid(len[j]) + cfg.lower[j];
                    if v >= cfg.upper[j] {
                        v = cfg.lower[j];
                    }
                } else if v < cfg.lower[j] || v >= cfg.upper[j] {
                    inside = false;
                }
                cand[j] = v;
            }
            if inside && !grid.conflicts(&cand) {
                grid.insert(&cand);
                active.push((count(&grid) - 1) as u32);
                found = true;
                if count(&grid) >= target {
                    break 'bridson;
                }
                break;
            }
        }
        if !found {
            active.swap_remove(a);
        }
    }

    // 2. Gap filling.
    if cfg.maximal && count(&grid) < target {
        let fill_h = if d <= 3 { base_h } else { r };
        let fdims: Vec<i64> = if cfg.toroidal {
            dims.clone()
        } else {
            len.iter()
                .map(|&l| ((l / fill_h).ceil() as i64).max(1))
                .collect()
        };
        let fh: Vec<f64> = (0..d)
            .map(|j| if cfg.toroidal { h[j] } else { fill_h })
            .collect();
        // live cells as (lo, side) with side per axis = fh[j] / 2^level
        let mut live: Vec<f64> = Vec::new(); // lo coordinates, d per cell
        let mut c = vec![0i64; d];
        let mut lo = vec![0.0; d];
        let mut hi = vec![0.0; d];
        loop {
            for j in 0..d {
                lo[j] = cfg.lower[j] + c[j] as f64 * fh[j];
                hi[j] = (lo[j] + fh[j]).min(cfg.upper[j]);
            }
            if !grid.covered(&lo, &hi) {
                live.extend_from_slice(&lo);
            }
            let mut j = 0;
            while j < d {
                c[j] += 1;
                if c[j] < fdims[j] {
                    break;
                }
                c[j] = 0;
                j += 1;
            }
            if j == d {
                break;
            }
        }
        let mut side: Vec<f64> = fh.clone();
        let mut level = 0;
        while !live.is_empty() && count(&grid) < target {
            let ncell = live.len() / d;
            // one dart per live cell
            'darts: for q in 0..ncell {
                for j in 0..d {
                    let l = live[q * d + j];
                    let top = (l + side[j]).min(cfg.upper[j]);
                    p[j] = (l + rng.unit() * (top - l))
                        .min(cfg.upper[j] - f64::EPSILON * cfg.upper[j].abs().max(1.0));
                }
                if !grid.conflicts(&p) {
                    grid.insert(&p);
                    if count(&grid) >= target {
                        break 'darts;
                    }
                }
            }
            if count(&grid) >= target || level >= 24 {
                break;
            }
            // split
            let half: Vec<f64> = side.iter().map(|s| s / 2.0).collect();
            let mut next = Vec::new();
            for q in 0..ncell {
                for child in 0..(1usize << d) {
                    let mut empty = false;
                    for j in 0..d {
                        lo[j] = live[q * d + j] + if child >> j & 1 == 1 { half[j] } else { 0.0 };
                        hi[j] = (lo[j] + half[j]).min(cfg.upper[j]);
                        if lo[j] >= cfg.upper[j] {
                            empty = true;
                        }
                    }
                    if !empty && !grid.covered(&lo, &hi) {
                        next.extend_from_slice(&lo);
                    }
                }
            }
            live = next;
            side = half;
            level += 1;
        }
    }
    Ok(grid.pts)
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
