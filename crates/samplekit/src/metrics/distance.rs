//! Geometric measures: the minimum distance between two points (Euclidean or toroidal), the
//! same normalised by the densest packing, the mean nearest-neighbour distance, and the mean
//! edge of the Euclidean minimum spanning tree (scipy's `geometric_discrepancy(method="mst")`).
//!
//! Minimum and nearest-neighbour distances use a uniform grid of m ≈ n^(1/d) cells per axis:
//! any pair closer than one cell side lies in neighbouring cells, so one pass over the 3ᵈ
//! neighbour cells of every point is exact whenever it finds a pair closer than a side; when it
//! does not (a very sparse set), the side is doubled. Expected O(3ᵈ n) for well-spread sets, for
//! d ≤ 6; above that (3ᵈ neighbours too many) and for n < 64, the all-pairs loop. Zero
//! distances (duplicate points) are counted and left out of the minimum, as scipy does.
//!
//! The spanning tree is Prim's algorithm on the complete graph, O(n²d) time, O(n) memory.

use super::{Cancel, Points};
use crate::error::{Error, Result};
use rayon::prelude::*;

/// The minimum distance and the number of duplicate pairs that were left out of it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MinDistance {
    /// The smallest positive distance between two points (∞ when every pair coincides).
    pub distance: f64,
    /// The number of pairs at distance 0.
    pub duplicates: u64,
}

/// Squared distance, toroidal (each coordinate difference wrapped to at most ½) or not.
#[inline(always)]
fn dist2(a: &[f64], b: &[f64], toroidal: bool) -> f64 {
    let mut s = 0.0;
    for (x, y) in a.iter().zip(b) {
        let mut t = (x - y).abs();
        if toroidal && t > 0.5 {
            t = 1.0 - t;
        }
        s += t * t;
    }
    s
}

/// Points bucketed by grid cell (counting sort): the points of cell c are
/// `order[start[c]..start[c + 1]]`.
struct Grid {
    m: usize,
    d: usize,
    start: Vec<u32>,
    order: Vec<u32>,
    cell_of: Vec<usize>,
}

impl Grid {
    fn new(p: &Points, m: usize) -> Grid {
        let d = p.d();
        let cells = m.pow(d as u32);
        let cell_of: Vec<usize> = (0..p.n())
            .map(|i| {
                p.row(i).iter().rev().fold(0usize, |acc, &x| {
                    acc * m + ((x * m as f64) as usize).min(m - 1)
                })
            })
            .collect();
        let mut start = vec![0u32; cells + 1];
        for &c in &cell_of {
            start[c + 1] += 1;
        }
        for c in 0..cells {
            start[c + 1] += start[c];
        }
        let mut fill = start.clone();
        let mut order = vec![0u32; p.n()];
        for (i, &c) in cell_of.iter().enumerate() {
            order[fill[c] as usize] = i as u32;
            fill[c] += 1;
        }
        Grid {
            m,
            d,
            start,
            order,
            cell_of,
        }
    }

    /// The cell coordinates of a linear cell index.
    fn coords(&self, mut c: usize) -> Vec<isize> {
        (0..self.d)
            .map(|_| {
                let v = (c % self.m) as isize;
                c /= self.m;
                v
            })
            .collect()
    }

    /// Calls `f` with every point in the cells at Chebyshev distance exactly `ring` from cell
    /// `c` (wrapping for a torus); each cell once.
    fn ring(&self, c: usize, ring: usize, toroidal: bool, mut f: impl FnMut(u32)) {
        let base = self.coords(c);
        let r = ring as isize;
        let side = 2 * r + 1;
        let total = (side as usize).pow(self.d as u32);
        let mut seen: Vec<usize> = Vec::new();
        for lin in 0..total {
            let mut l = lin;
            let mut off_max = 0;
            let mut cell = 0usize;
            let mut mult = 1usize;
            let mut inside = true;
            for &b in &base {
                let o = (l % side as usize) as isize - r;
                l /= side as usize;
                off_max = off_max.max(o.abs());
                let mut v = b + o;
                if toroidal {
                    v = v.rem_euclid(self.m as isize);
                } else if v < 0 || v >= self.m as isize {
                    inside = false;
                }
                cell += v as usize * mult;
                mult *= self.m;
            }
            if !inside || off_max != r {
                continue;
            }
            if toroidal {
                // a small torus wraps several offsets onto one cell
                if seen.contains(&cell) {
                    continue;
                }
                seen.push(cell);
            }
            for &j in &self.order[self.start[cell] as usize..self.start[cell + 1] as usize] {
                f(j);
            }
        }
    }
}

const GRID_MAX_DIM: usize = 6;

/// The smallest positive squared distance seen and the number of zero ones.
#[derive(Clone, Copy)]
struct Closest {
    best: f64,
    dup: u64,
}

impl Closest {
    const NONE: Closest = Closest {
        best: f64::INFINITY,
        dup: 0,
    };
    #[inline]
    fn see(&mut self, s: f64) {
        if s == 0.0 {
            self.dup += 1;
        } else if s < self.best {
            self.best = s;
        }
    }
    fn merge(self, o: Closest) -> Closest {
        Closest {
            best: self.best.min(o.best),
            dup: self.dup + o.dup,
        }
    }
    fn result(self) -> MinDistance {
        MinDistance {
            distance: self.best.sqrt(),
            duplicates: self.dup,
        }
    }
}

/// The smallest positive distance between two points of `points`.
///
/// ```
/// use samplekit::cancel::NEVER;
/// use samplekit::metrics::distance::min_distance;
/// use samplekit::metrics::Points;
///
/// let x = [0.05, 0.5, 0.95, 0.5, 0.5, 0.5];
/// let p = Points::new(&x, 3, 2)?;
/// assert!((min_distance(&p, false, &NEVER)?.distance - 0.45).abs() < 1e-12);
/// // on the torus the first two points are 0.1 apart across the border
/// assert!((min_distance(&p, true, &NEVER)?.distance - 0.1).abs() < 1e-12);
/// # Ok::<(), samplekit::Error>(())
/// ```
pub fn min_distance(points: &Points, toroidal: bool, cancel: &Cancel) -> Result<MinDistance> {
    points.require(2, "a minimum distance")?;
    let n = points.n();
    let d = points.d();
    let mut m = (n as f64).powf(1.0 / d as f64).floor() as usize;
    if d > GRID_MAX_DIM || n < 64 {
        m = 0;
    }
    while m >= 3 {
        cancel.check()?;
        let grid = Grid::new(points, m);
        let side = 1.0 / m as f64;
        let found = (0..n)
            .into_par_iter()
            .map(|i| {
                let mut c = Closest::NONE;
                let xi = points.row(i);
                for ring in 0..2 {
                    grid.ring(grid.cell_of[i], ring, toroidal, |j| {
                        // each pair once
                        if j as usize > i {
                            c.see(dist2(xi, points.row(j as usize), toroidal));
                        }
                    });
                }
                c
            })
            .reduce(|| Closest::NONE, Closest::merge);
        if found.best.sqrt() < side {
            return Ok(found.result());
        }
        m /= 2;
    }
    // all pairs
    let found = (0..n)
        .into_par_iter()
        .map(|i| {
            let xi = points.row(i);
            let mut c = Closest::NONE;
            for j in i + 1..n {
                c.see(dist2(xi, points.row(j), toroidal));
            }
            c
        })
        .reduce(|| Closest::NONE, Closest::merge);
    Ok(found.result())
}

/// The largest possible minimum distance of n points in a unit volume under the densest known
/// sphere packing of dimension d ≤ 8 (proved optimal for d = 1, 2, 3, 8):
/// δ_max = 2 (Δ_d / (n V_d))^(1/d), V_d the volume of the unit ball, Δ_d the packing density
/// (1; π/√12; π/√18; π²/16; π²/(15√2); π³/(48√3); π³/105; π⁴/384). In 2D,
/// δ_max = √(2/(√3 n)), the hexagonal lattice. Boundary effects are ignored (exact on a torus
/// as n → ∞), so a finite set in the cube can exceed 1 slightly.
pub fn max_min_distance(n: usize, d: usize) -> Result<f64> {
    use std::f64::consts::PI;
    let density = match d {
        1 => 1.0,
        2 => PI / 12f64.sqrt(),
        3 => PI / 18f64.sqrt(),
        4 => PI * PI / 16.0,
        5 => PI * PI / (15.0 * 2f64.sqrt()),
        6 => PI.powi(3) / (48.0 * 3f64.sqrt()),
        7 => PI.powi(3) / 105.0,
        8 => PI.powi(4) / 384.0,
        _ => {
            return Err(Error::range(
                "d",
                d,
                "1..=8 for the normalised minimum distance (densest packings known there)",
            ))
        }
    };
    if n == 0 {
        return Err(Error::range("n", 0, "at least 1 point"));
    }
    let ball = unit_ball_volume(d);
    Ok(2.0 * (density / (n as f64 * ball)).powf(1.0 / d as f64))
}

/// Volume of the unit ball in d dimensions: π^(d/2) / Γ(d/2 + 1).
pub fn unit_ball_volume(d: usize) -> f64 {
    use std::f64::consts::PI;
    // V_d = 2π/d · V_{d−2}, V_0 = 1, V_1 = 2
    let mut v = if d.is_multiple_of(2) { 1.0 } else { 2.0 };
    let mut k = if d.is_multiple_of(2) { 2 } else { 3 };
    while k <= d {
        v *= 2.0 * PI / k as f64;
        k += 2;
    }
    v
}

/// Minimum distance over δ_max: 1 is the hexagonal lattice in 2D; a good blue-noise set
/// is near 0.75–0.9, random points near 0.
pub fn normalized_min_distance(points: &Points, toroidal: bool, cancel: &Cancel) -> Result<f64> {
    let delta = min_distance(points, toroidal, cancel)?.distance;
    Ok(delta / max_min_distance(points.n(), points.d())?)
}

/// The mean over points of the distance to the nearest other point.
pub fn mean_nearest_neighbour(points: &Points, toroidal: bool, cancel: &Cancel) -> Result<f64> {
    points.require(2, "a nearest-neighbour distance")?;
    let n = points.n();
    let d = points.d();
    let m = (n as f64).powf(1.0 / d as f64).floor() as usize;
    let nn: Vec<f64> = if d <= GRID_MAX_DIM && n >= 64 && m >= 3 {
        cancel.check()?;
        let grid = Grid::new(points, m);
        let side = 1.0 / m as f64;
        (0..n)
            .into_par_iter()
            .map(|i| {
                let xi = points.row(i);
                let mut best = f64::INFINITY;
                let max_ring = if toroidal { m / 2 + 1 } else { m };
                for r in 0..=max_ring {
                    // a point in ring r is at least (r − 1)·side away
                    if r >= 1 && best.sqrt() <= (r - 1) as f64 * side {
                        break;
                    }
                    grid.ring(grid.cell_of[i], r, toroidal, |j| {
                        if j as usize != i {
                            best = best.min(dist2(xi, points.row(j as usize), toroidal));
                        }
                    });
                }
                best.sqrt()
            })
            .collect()
    } else {
        (0..n)
            .into_par_iter()
            .map(|i| {
                let xi = points.row(i);
                (0..n)
                    .filter(|&j| j != i)
                    .map(|j| dist2(xi, points.row(j), toroidal))
                    .fold(f64::INFINITY, f64::min)
                    .sqrt()
            })
            .collect()
    };
    Ok(nn.iter().copied().sum::<crate::math::sum::Sum>().value() / n as f64)
}

/// The mean edge length of the Euclidean minimum spanning tree, edges of length 0 (duplicate
/// points) absent from the graph, as in scipy.
pub fn mst_mean_edge(points: &Points, cancel: &Cancel) -> Result<f64> {
    points.require(2, "a spanning tree")?;
    let n = points.n();
    // Prim: best[j] = squared distance from j to the tree
    let mut best = vec![f64::INFINITY; n];
    let mut in_tree = vec![false; n];
    let mut total = crate::math::sum::Sum::default();
    let mut edges = 0usize;
    let mut cur = 0usize;
    in_tree[0] = true;
    for step in 1..n {
        if step % 256 == 0 {
            cancel.check()?;
        }
        let xc = points.row(cur);
        let (next, dist) = best
            .par_iter_mut()
            .enumerate()
            .with_min_len(1024)
            .filter(|(j, _)| !in_tree[*j])
            .map(|(j, b)| {
                let s = dist2(xc, points.row(j), false);
                if s > 0.0 && s < *b {
                    *b = s;
                }
                (j, *b)
            })
            .reduce(
                || (usize::MAX, f64::INFINITY),
                |a, b| {
                    if b.1 < a.1 || (b.1 == a.1 && b.0 < a.0) {
                        b
                    } else {
                        a
                    }
                },
            );
        if next == usize::MAX || dist.is_infinite() {
            // only duplicates of tree points remain: they join with no edge, as in scipy
            break;
        }
        in_tree[next] = true;
        total.add(dist.sqrt());
        edges += 1;
        cur = next;
    }
    if edges == 0 {
        return Err(Error::invalid(
            "points",
            "every point coincides; the spanning tree has no edge",
        ));
    }
    Ok(total.value() / edges as f64)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::hash::uniform;
    use crate::metrics::NEVER;

    fn random(n: usize, d: usize, seed: u64) -> Vec<f64> {
        (0..n * d).map(|i| uniform(seed, 2, i as u64)).collect()
    }

    fn brute(p: &Points, toroidal: bool) -> f64 {
        let mut best = f64::INFINITY;
        for i in 0..p.n() {
            for j in i + 1..p.n() {
                let s = dist2(p.row(i), p.row(j), toroidal);
                if s > 0.0 {
                    best = best.min(s);
                }
            }
        }
        best.sqrt()
    }

    #[test]
    fn min_distance_equals_brute_force() {
        for d in 1..=4 {
            for n in [2usize, 63, 500, 3000] {
                let data = random(n, d, n as u64 + d as u64);
                let p = Points::new(&data, n, d).unwrap();
                for tor in [false, true] {
                    let fast = min_distance(&p, tor, &NEVER).unwrap();
                    assert_eq!(fast.distance, brute(&p, tor), "d={d} n={n} tor={tor}");
                    assert_eq!(fast.duplicates, 0);
                }
            }
        }
        // a regular grid: every spacing ties; a clustered set forces the fallback
        let g: Vec<f64> = (0..400)
            .flat_map(|i| [(i % 20) as f64 / 20.0, (i / 20) as f64 / 20.0])
            .collect();
        let p = Points::new(&g, 400, 2).unwrap();
        assert!((min_distance(&p, false, &NEVER).unwrap().distance - 0.05).abs() < 1e-15);
        let mut c = random(200, 2, 9);
        c.iter_mut().for_each(|x| *x *= 1e-3);
        c.extend([0.999, 0.999, 0.5, 0.5]);
        let p = Points::new(&c, 202, 2).unwrap();
        assert_eq!(
            min_distance(&p, false, &NEVER).unwrap().distance,
            brute(&p, false)
        );
    }

    #[test]
    fn duplicates_are_counted_and_skipped() {
        let data = [0.1, 0.1, 0.1, 0.1, 0.5, 0.5, 0.1, 0.1];
        let p = Points::new(&data, 4, 2).unwrap();
        let m = min_distance(&p, false, &NEVER).unwrap();
        assert_eq!(m.duplicates, 3);
        assert!((m.distance - (0.32f64).sqrt()).abs() < 1e-15);
    }

    #[test]
    fn nearest_neighbour_mean_equals_brute_force() {
        for (n, d) in [(50usize, 2usize), (2000, 2), (1500, 3)] {
            let data = random(n, d, 5);
            let p = Points::new(&data, n, d).unwrap();
            for tor in [false, true] {
                let fast = mean_nearest_neighbour(&p, tor, &NEVER).unwrap();
                let slow: f64 = (0..n)
                    .map(|i| {
                        (0..n)
                            .filter(|&j| j != i)
                            .map(|j| dist2(p.row(i), p.row(j), tor))
                            .fold(f64::INFINITY, f64::min)
                            .sqrt()
                    })
                    .sum::<f64>()
                    / n as f64;
                assert!((fast - slow).abs() < 1e-14, "{fast} vs {slow}");
            }
        }
    }

    #[test]
    fn packing_bound_is_the_hexagonal_lattice_in_2d() {
        let v = max_min_distance(100, 2).unwrap();
        assert!((v - (2.0 / (3f64.sqrt() * 100.0)).sqrt()).abs() < 1e-15);
        assert!((unit_ball_volume(3) - 4.0 / 3.0 * std::f64::consts::PI).abs() < 1e-14);
        assert!(max_min_distance(10, 9).is_err());
    }

    #[test]
    fn mst_of_a_line() {
        // points on a line: the tree is the chain of consecutive gaps 0.1, 0.2, 0.3, 0.4; the
        // duplicate of 0.3 has no zero edge and joins its nearest other point (0.2 away)
        let x = [0.0, 0.3, 0.1, 0.6, 1.0, 0.3];
        let p = Points::new(&x, 6, 1).unwrap();
        assert!((mst_mean_edge(&p, &NEVER).unwrap() - 0.24).abs() < 1e-15);
    }
}
