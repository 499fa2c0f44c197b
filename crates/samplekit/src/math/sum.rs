//! Accurate sums: Neumaier's compensated sum and double-double numbers.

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
    /// The leading part (the f64 nearest the value).
    pub hi: f64,
    /// The remainder, |lo| ≤ ulp(hi)/2.
    pub lo: f64,
}

impl From<f64> for Dd {
    fn from(x: f64) -> Dd {
        Dd { hi: x, lo: 0.0 }
    }
}

// add/mul/div by name: the double-double arithmetic stays visible where it is used
#[allow(clippy::should_implement_trait)]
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

#[cfg(test)]
mod tests {
    use super::*;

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
}
