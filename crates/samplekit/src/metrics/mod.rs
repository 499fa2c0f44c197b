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
pub mod registry;
pub mod spectrum;
pub mod star;
pub mod tvalue;

pub use crate::cancel::{Cancel, NEVER};
use crate::error::{Error, Result};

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
        require(self.n, min, what)
    }
}

/// Requires n >= `min` points for `what` (also checked before a metric runs, from n alone).
pub fn require(n: usize, min: usize, what: &str) -> Result<()> {
    if n < min {
        return Err(Error::range(
            "n",
            n,
            format!("{what} needs at least {min} points"),
        ));
    }
    Ok(())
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
}
