//! Measuring sample patterns: how uniform ([`star`], [`l2`]), how well separated ([`distance`]),
//! what their Fourier spectrum looks like ([`spectrum`], [`pcf`]), how good a digital net they
//! are ([`tvalue`]) and how fast they integrate ([`integrands`], [`convergence`]).
//!
//! Every metric takes a [`Points`] view (n rows of d coordinates in `[0, 1]`, row-major f64,
//! checked once by [`Points::new`]) and returns a value or an [`Error`]. Long computations take
//! a [`Cancel`] token, polled between blocks of work, so an adapter can stop them (Python's
//! Ctrl-C); a cancelled call returns [`Error::Cancelled`] and no partial result. Sums of many
//! terms are compensated (Neumaier), so results do not depend on the number of threads and lose
//! no more than a few ulps to summation.

pub mod convergence;
pub mod distance;
pub mod integrands;
pub mod l2;
pub mod nufft;
pub mod pcf;
pub mod spectrum;
pub mod star;
pub mod tvalue;

use crate::error::{Error, Result};
use std::sync::atomic::{AtomicBool, Ordering};

/// A read-only view of n points in d dimensions, row-major, every coordinate finite and in
/// `[0, 1]` (closed: scipy's convention, so a centred grid touching 1 is accepted).
#[derive(Debug, Clone, Copy)]
pub struct Points<'a> {
    data: &'a [f64],
    n: usize,
    d: usize,
}

impl<'a> Points<'a> {
    /// Checks shape and values: `data.len() == n·d`, d ≥ 1, every value finite and in [0, 1].
    /// The error names the first bad row and column.
    pub fn new(data: &'a [f64], n: usize, d: usize) -> Result<Self> {
        crate::simd::isa()?;
        if d == 0 {
            return Err(Error::range("d", 0, "at least 1 coordinate per point"));
        }
        if n.checked_mul(d) != Some(data.len()) {
            return Err(Error::invalid(
                "points",
                format!(
                    "{} values do not form {n} rows of {d} coordinates",
                    data.len()
                ),
            ));
        }
        if let Some(k) = data.iter().position(|x| !(0.0..=1.0).contains(x)) {
            let what = if data[k].is_finite() {
                "outside [0, 1]"
            } else {
                "not finite"
            };
            return Err(Error::invalid(
                "points",
                format!("row {} column {} is {} ({what})", k / d, k % d, data[k]),
            ));
        }
        Ok(Points { data, n, d })
    }
    /// Number of points.
    pub fn n(&self) -> usize {
        self.n
    }
    /// Dimension.
    pub fn d(&self) -> usize {
        self.d
    }
    /// Point i.
    pub fn row(&self, i: usize) -> &'a [f64] {
        &self.data[i * self.d..(i + 1) * self.d]
    }
    /// Coordinate k of point i.
    pub fn get(&self, i: usize, k: usize) -> f64 {
        self.data[i * self.d + k]
    }
    /// The row-major data.
    pub fn data(&self) -> &'a [f64] {
        self.data
    }
    /// Column k as its own vector (structure of arrays for the vectorised pair loops).
    pub fn column(&self, k: usize) -> Vec<f64> {
        (0..self.n).map(|i| self.get(i, k)).collect()
    }
    /// Requires at least `min` points.
    pub fn require(&self, min: usize, what: &str) -> Result<()> {
        if self.n < min {
            return Err(Error::range(
                "n",
                self.n,
                format!("{what} needs at least {min} points"),
            ));
        }
        Ok(())
    }
}

/// A cancellation flag shared between a computation and whoever may stop it.
#[derive(Debug, Default)]
pub struct Cancel(AtomicBool);

impl Cancel {
    /// A token that is not cancelled.
    pub const fn new() -> Self {
        Cancel(AtomicBool::new(false))
    }
    /// Asks the computation to stop.
    pub fn cancel(&self) {
        self.0.store(true, Ordering::Relaxed);
    }
    /// Whether [`Cancel::cancel`] was called.
    pub fn is_cancelled(&self) -> bool {
        self.0.load(Ordering::Relaxed)
    }
    /// `Err(Error::Cancelled)` once cancelled.
    pub fn check(&self) -> Result<()> {
        if self.is_cancelled() {
            Err(Error::Cancelled)
        } else {
            Ok(())
        }
    }
}

/// A token nobody cancels, for callers that do not need one.
pub static NEVER: Cancel = Cancel::new();

/// A compensated sum (Neumaier's improvement of Kahan summation): the error of adding many
/// terms stays at a few ulps of the result instead of growing with the count.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Sum {
    hi: f64,
    lo: f64,
}

impl Sum {
    /// Adds one term.
    #[inline(always)]
    pub fn add(&mut self, x: f64) {
        let t = self.hi + x;
        if self.hi.abs() >= x.abs() {
            self.lo += (self.hi - t) + x;
        } else {
            self.lo += (x - t) + self.hi;
        }
        self.hi = t;
    }
    /// Adds another compensated sum.
    pub fn merge(mut self, other: Sum) -> Sum {
        self.add(other.hi);
        self.add(other.lo);
        self
    }
    /// The sum.
    pub fn value(&self) -> f64 {
        self.hi + self.lo
    }
    /// The sum as a double-double (no rounding to one f64).
    pub fn dd(&self) -> Dd {
        Dd::from(self.hi).add(Dd::from(self.lo))
    }
}

/// A double-double number hi + lo (|lo| ≤ ½ ulp(hi)), about 106 bits: used to combine the
/// large, nearly cancelling terms of the discrepancy formulas without losing the small
/// difference (Dekker 1971; error-free TwoSum and FMA-based TwoProduct).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Dd {
    pub hi: f64,
    pub lo: f64,
}

impl From<f64> for Dd {
    fn from(x: f64) -> Dd {
        Dd { hi: x, lo: 0.0 }
    }
}

impl Dd {
    fn renorm(a: f64, b: f64) -> Dd {
        let s = a + b;
        Dd {
            hi: s,
            lo: b - (s - a),
        }
    }
    /// self + o.
    pub fn add(self, o: Dd) -> Dd {
        let s = self.hi + o.hi;
        let bb = s - self.hi;
        let e = (self.hi - (s - bb)) + (o.hi - bb);
        Dd::renorm(s, e + self.lo + o.lo)
    }
    /// self · o.
    pub fn mul(self, o: Dd) -> Dd {
        let p = self.hi * o.hi;
        let e = self.hi.mul_add(o.hi, -p) + (self.hi * o.lo + self.lo * o.hi);
        Dd::renorm(p, e)
    }
    /// self / b.
    pub fn div(self, b: f64) -> Dd {
        let q = self.hi / b;
        let r = (-q).mul_add(b, self.hi) + self.lo;
        Dd::renorm(q, r / b)
    }
    /// a / b for integers.
    pub fn ratio(a: i64, b: i64) -> Dd {
        Dd::from(a as f64).div(b as f64)
    }
    /// selfᵏ.
    pub fn powi(self, k: usize) -> Dd {
        (0..k).fold(Dd::from(1.0), |acc, _| acc.mul(self))
    }
    /// The nearest f64.
    pub fn value(self) -> f64 {
        self.hi + self.lo
    }
}

impl std::iter::Sum<f64> for Sum {
    fn sum<I: Iterator<Item = f64>>(iter: I) -> Sum {
        let mut s = Sum::default();
        for x in iter {
            s.add(x);
        }
        s
    }
}

/// Least-squares slope and intercept of y on x, with the standard error of the slope
/// (0 when there are only two points).
pub fn fit_line(x: &[f64], y: &[f64]) -> (f64, f64, f64) {
    let m = x.len() as f64;
    let mx = x.iter().sum::<f64>() / m;
    let my = y.iter().sum::<f64>() / m;
    let sxx: f64 = x.iter().map(|a| (a - mx) * (a - mx)).sum();
    let sxy: f64 = x.iter().zip(y).map(|(a, b)| (a - mx) * (b - my)).sum();
    let slope = sxy / sxx;
    let intercept = my - slope * mx;
    let se = if x.len() > 2 {
        let rss: f64 = x
            .iter()
            .zip(y)
            .map(|(a, b)| (b - intercept - slope * a).powi(2))
            .sum();
        (rss / (m - 2.0) / sxx).sqrt()
    } else {
        0.0
    };
    (slope, intercept, se)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn points_are_checked() {
        assert!(Points::new(&[0.0, 1.0, 0.5, 0.5], 2, 2).is_ok());
        let e = Points::new(&[0.0, 1.5], 1, 2).unwrap_err().to_string();
        assert!(e.contains("row 0 column 1 is 1.5"), "{e}");
        let e = Points::new(&[0.0, 0.5, f64::NAN, 0.1], 2, 2)
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("row 1 column 0") && e.contains("not finite"),
            "{e}"
        );
        assert!(Points::new(&[0.0; 3], 2, 2).is_err());
        assert!(Points::new(&[], 0, 0).is_err());
    }

    #[test]
    fn compensated_sum_is_exact_where_naive_is_not() {
        let terms = [1.0, 1e100, 1.0, -1e100];
        let s: Sum = terms.iter().copied().sum();
        assert_eq!(s.value(), 2.0);
        assert_eq!(terms.iter().sum::<f64>(), 0.0);
    }

    #[test]
    fn double_double_keeps_what_f64_loses() {
        // (13/12)^3 − 1.2714120370370370 in exact arithmetic is about 1.2e-17
        let c = Dd::ratio(13, 12).powi(3);
        let exact = 2197.0 / 1728.0; // rounded
        assert!((c.value() - exact).abs() <= f64::EPSILON * exact);
        let tiny = c.add(Dd::from(-c.hi));
        assert_eq!(tiny.value(), c.lo);
        assert!(c.lo != 0.0);
        assert_eq!(Dd::from(1.0).div(3.0).mul(Dd::from(3.0)).value(), 1.0);
    }

    #[test]
    fn line_fit() {
        let x = [1.0, 2.0, 3.0, 4.0];
        let y = [3.0, 5.0, 7.0, 9.0];
        let (s, i, se) = fit_line(&x, &y);
        assert!((s - 2.0).abs() < 1e-14 && (i - 1.0).abs() < 1e-14 && se < 1e-12);
    }
}
