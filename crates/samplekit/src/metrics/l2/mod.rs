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

mod heinrich;
mod pairs;

#[cfg(all(test, target_arch = "x86_64"))]
pub(crate) use pairs::portable_pair_sum;
pub(crate) use pairs::{by_row_jobs, diagonal, Tiled, W};

use super::{Cancel, Points};
use crate::error::{Error, Result};
use crate::math::sum::{Dd, Sum};
use heinrich::{heinrich_is_cheaper, heinrich_pair_sum};
use pairs::pair_sum;

/// Which L2 discrepancy.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum L2Kind {
    /// Warnock's L2-star: anchored boxes [0, x).
    L2Star,
    /// Hickernell's centered discrepancy (boxes anchored at the nearest corner).
    Centered,
    /// Hickernell's wrap-around discrepancy (boxes on the torus).
    WrapAround,
    /// Zhou, Fang and Ning's mixture discrepancy.
    Mixture,
    /// Hickernell's symmetric discrepancy.
    Symmetric,
    /// The periodic L2 discrepancy (per-coordinate kernel ½ − t + t² of t = |x − y|).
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
///
/// ```
/// use samplekit::cancel::NEVER;
/// use samplekit::metrics::l2::{l2_discrepancy, Algorithm, L2Kind};
/// use samplekit::metrics::Points;
///
/// // Warnock's formula for one point x in 1D: D² = 1/3 − (1 − x²) + (1 − x) = x² − x + 1/3
/// let x = 0.25;
/// let d = l2_discrepancy(&Points::new(&[x], 1, 1)?, L2Kind::L2Star, Algorithm::Auto, &NEVER)?;
/// assert!((d * d - (x * x - x + 1.0 / 3.0)).abs() < 1e-15);
/// # Ok::<(), samplekit::Error>(())
/// ```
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
    let heinrich = uses_heinrich(kind, algorithm, n, d)?;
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

/// Whether `algorithm` computes `kind` on n points in d dimensions by Heinrich's recursion
/// (else by the pair sum), or the error when it cannot.
fn uses_heinrich(kind: L2Kind, algorithm: Algorithm, n: usize, d: usize) -> Result<bool> {
    Ok(match algorithm {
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
    })
}

/// The estimated nanoseconds of [`l2_discrepancy`] on one core: the pair sum n²d/2, Heinrich's
/// recursion 100·n·log₂ⁿ⁻¹ n (calibrated by `samplekit-bench`'s `calibrate` example to be
/// at least the time measured).
pub fn work(kind: L2Kind, algorithm: Algorithm, n: usize, d: usize) -> Result<f64> {
    let (nf, df) = (n as f64, d as f64);
    Ok(if uses_heinrich(kind, algorithm, n, d)? {
        100.0 * nf * nf.max(2.0).log2().powf(df - 1.0)
    } else {
        nf * nf * df / 2.0 + 1e4
    })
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
