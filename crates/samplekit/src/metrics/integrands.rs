//! Test integrands on [0, 1]^d with exact integrals, for measuring integration error.
//!
//! | name | f(x) | ∫ f | needs |
//! |---|---|---|---|
//! | `product` | Πₖ (1 + (xₖ − ½)) | 1 | smooth, additive-dominated |
//! | `korobov` | Πₖ (1 + γₖ·2π² B₂(xₖ)), γₖ = k⁻² (k = 1, 2, …), B₂(x) = x² − x + 1/6 | 1 | smooth, periodic: the kernel of the weighted Korobov space (α = 2), whose error for a lattice is its worst-case error |
//! | `gauss` | Πₖ exp(−9(xₖ − ½)²) | Πₖ (√π/3) erf(3/2) | smooth bump |
//! | `halfplane` | 1[(x₀ − ½)cos 1 + (x₁ − ½) sin 1 > 0] | ½ (point symmetry) | d ≥ 2, discontinuous |
//! | `disk` | 1[(x₀ − ½)² + (x₁ − ½)² < 0.4²] | 0.16π | d ≥ 2, discontinuous |
//! | `genz-oscillatory` | cos(2πu₁ + Σ aₖxₖ) | Re e^{2πiu₁} Πₖ (e^{iaₖ} − 1)/(iaₖ) | |
//! | `genz-product-peak` | Πₖ 1/(aₖ⁻² + (xₖ − uₖ)²) | Πₖ aₖ(atan aₖ(1 − uₖ) + atan aₖuₖ) | |
//! | `genz-corner-peak` | (1 + Σ aₖxₖ)^(−d−1) | Σ_{v∈{0,1}ᵈ} (−1)^{\|v\|} / (d! Πaₖ (1 + a·v)) | |
//! | `genz-gaussian` | exp(−Σ aₖ²(xₖ − uₖ)²) | Πₖ √π/(2aₖ)(erf aₖ(1 − uₖ) + erf aₖuₖ) | |
//! | `genz-continuous` | exp(−Σ aₖ\|xₖ − uₖ\|) | Πₖ (2 − e^{−aₖuₖ} − e^{−aₖ(1−uₖ)})/aₖ | |
//! | `genz-discontinuous` | 0 if x₀ > u₀ or x₁ > u₁, else exp(Σ aₖxₖ) | Π (e^{aₖuₖ} − 1)/aₖ (k < 2) · Π (e^{aₖ} − 1)/aₖ | |
//!
//! Genz (1984, "Testing multidimensional integration routines") families with the difficulty
//! h of his test package split evenly, aₖ = h/d (h = 9, 7.25, 1.85, 7.03, 20.4, 4.3 in table
//! order), and shifts uₖ = frac((k + 1)·0.618…) (the golden ratio, so no discontinuity falls on a
//! dyadic grid line).

use crate::error::{Error, Result};
use crate::math::special::erf;
use std::f64::consts::PI;

/// Every integrand name.
pub const NAMES: &[&str] = &[
    "product",
    "korobov",
    "gauss",
    "halfplane",
    "disk",
    "genz-oscillatory",
    "genz-product-peak",
    "genz-corner-peak",
    "genz-gaussian",
    "genz-continuous",
    "genz-discontinuous",
];

/// A test integrand in a fixed dimension.
#[derive(Debug, Clone, PartialEq)]
pub struct Integrand {
    name: &'static str,
    d: usize,
    a: Vec<f64>,
    u: Vec<f64>,
}

/// Largest dimension for `genz-corner-peak` (its exact integral has 2^d terms).
const CORNER_MAX_DIM: usize = 20;

impl Integrand {
    /// The integrand `name` in dimension `d`.
    pub fn new(name: &str, d: usize) -> Result<Self> {
        let name = *NAMES
            .iter()
            .find(|&&n| n == name)
            .ok_or_else(|| Error::unknown("integrand", name, NAMES))?;
        if d == 0 || d > 10_000 {
            return Err(Error::range("d", d, "1..=10000"));
        }
        if matches!(name, "halfplane" | "disk") && d < 2 {
            return Err(Error::range("d", d, format!("at least 2 for {name}")));
        }
        if name == "genz-corner-peak" && d > CORNER_MAX_DIM {
            return Err(Error::range(
                "d",
                d,
                format!("1..={CORNER_MAX_DIM} for {name}"),
            ));
        }
        let h = match name {
            "genz-oscillatory" => 9.0,
            "genz-product-peak" => 7.25,
            "genz-corner-peak" => 1.85,
            "genz-gaussian" => 7.03,
            "genz-continuous" => 20.4,
            "genz-discontinuous" => 4.3,
            _ => 0.0,
        };
        let golden = (5f64.sqrt() - 1.0) / 2.0;
        Ok(Integrand {
            name,
            d,
            a: vec![h / d as f64; d],
            u: (0..d).map(|k| ((k + 1) as f64 * golden).fract()).collect(),
        })
    }

    /// The name.
    pub fn name(&self) -> &'static str {
        self.name
    }

    /// f(x) for one point of dimension d.
    pub fn eval(&self, x: &[f64]) -> f64 {
        let (a, u) = (&self.a, &self.u);
        match self.name {
            "product" => x.iter().map(|&v| 0.5 + v).product(),
            "korobov" => x
                .iter()
                .enumerate()
                .map(|(k, &v)| {
                    1.0 + 2.0 * PI * PI * (v * v - v + 1.0 / 6.0) / ((k + 1) * (k + 1)) as f64
                })
                .product(),
            "gauss" => (-9.0 * x.iter().map(|&v| (v - 0.5) * (v - 0.5)).sum::<f64>()).exp(),
            "halfplane" => f64::from((x[0] - 0.5) * 1f64.cos() + (x[1] - 0.5) * 1f64.sin() > 0.0),
            "disk" => f64::from((x[0] - 0.5).powi(2) + (x[1] - 0.5).powi(2) < 0.16),
            "genz-oscillatory" => (2.0 * PI * u[0] + dot(a, x)).cos(),
            "genz-product-peak" => x
                .iter()
                .zip(a.iter().zip(u))
                .map(|(&v, (&ak, &uk))| 1.0 / (1.0 / (ak * ak) + (v - uk) * (v - uk)))
                .product(),
            "genz-corner-peak" => (1.0 + dot(a, x)).powi(-(self.d as i32) - 1),
            "genz-gaussian" => (-x
                .iter()
                .zip(a.iter().zip(u))
                .map(|(&v, (&ak, &uk))| ak * ak * (v - uk) * (v - uk))
                .sum::<f64>())
            .exp(),
            "genz-continuous" => (-x
                .iter()
                .zip(a.iter().zip(u))
                .map(|(&v, (&ak, &uk))| ak * (v - uk).abs())
                .sum::<f64>())
            .exp(),
            "genz-discontinuous" => {
                if x[0] > u[0] || (self.d > 1 && x[1] > u[1]) {
                    0.0
                } else {
                    dot(a, x).exp()
                }
            }
            _ => f64::NAN,
        }
    }

    /// The exact integral over [0, 1]^d.
    pub fn integral(&self) -> f64 {
        let (a, u) = (&self.a, &self.u);
        match self.name {
            "product" | "korobov" => 1.0,
            "gauss" => ((PI.sqrt() / 3.0) * erf(1.5)).powi(self.d as i32),
            "halfplane" => 0.5,
            "disk" => 0.16 * PI,
            "genz-oscillatory" => {
                // Re of e^{2πiu₁} Π (e^{iaₖ} − 1)/(iaₖ); (e^{ia} − 1)/(ia) = (sin a + i(1 − cos a))/a
                let (mut re, mut im) = ((2.0 * PI * u[0]).cos(), (2.0 * PI * u[0]).sin());
                for &ak in a {
                    let (fr, fi) = (ak.sin() / ak, (1.0 - ak.cos()) / ak);
                    (re, im) = (re * fr - im * fi, re * fi + im * fr);
                }
                re
            }
            "genz-product-peak" => a
                .iter()
                .zip(u)
                .map(|(&ak, &uk)| ak * ((ak * (1.0 - uk)).atan() + (ak * uk).atan()))
                .product(),
            "genz-corner-peak" => {
                let d = self.d;
                let fact: f64 = (1..=d).map(|k| k as f64).product();
                let prod_a: f64 = a.iter().product();
                let mut s = crate::math::sum::Sum::default();
                for v in 0u32..(1 << d) {
                    let dot: f64 = (0..d).filter(|&k| v >> k & 1 == 1).map(|k| a[k]).sum();
                    let sign = if v.count_ones() % 2 == 0 { 1.0 } else { -1.0 };
                    s.add(sign / (1.0 + dot));
                }
                s.value() / (fact * prod_a)
            }
            "genz-gaussian" => a
                .iter()
                .zip(u)
                .map(|(&ak, &uk)| PI.sqrt() / (2.0 * ak) * (erf(ak * (1.0 - uk)) + erf(ak * uk)))
                .product(),
            "genz-continuous" => a
                .iter()
                .zip(u)
                .map(|(&ak, &uk)| (2.0 - (-ak * uk).exp() - (-ak * (1.0 - uk)).exp()) / ak)
                .product(),
            "genz-discontinuous" => a
                .iter()
                .zip(u)
                .enumerate()
                .map(|(k, (&ak, &uk))| {
                    let top = if k < 2 { uk } else { 1.0 };
                    (ak * top).exp_m1() / ak
                })
                .product(),
            _ => f64::NAN,
        }
    }

    /// The mean of f over the n points of `data` (row-major, d per row), compensated.
    pub fn estimate(&self, data: &[f64]) -> f64 {
        let rows = data.len() / self.d;
        let s: crate::math::sum::Sum = data.chunks_exact(self.d).map(|x| self.eval(x)).sum();
        s.value() / rows as f64
    }
}

fn dot(a: &[f64], x: &[f64]) -> f64 {
    a.iter().zip(x).map(|(p, q)| p * q).sum()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn erf_values() {
        // A&S table 7.1
        assert!((erf(0.5) - 0.520_499_877_813_046_5).abs() < 1e-15);
        assert!((erf(1.0) - 0.842_700_792_949_714_9).abs() < 1e-15);
        assert!((erf(2.0) - 0.995_322_265_018_952_7).abs() < 1e-15);
        assert!((erf(-1.5) + 0.966_105_146_475_310_7).abs() < 1e-15);
        assert_eq!(erf(0.0), 0.0);
    }

    /// Midpoint rule on a fine grid: an independent check of each closed form.
    fn midpoint(f: &Integrand, k: usize) -> f64 {
        let d = f.d;
        let total = k.pow(d as u32);
        let mut s = 0.0;
        let mut x = vec![0.0; d];
        for mut lin in 0..total {
            for v in x.iter_mut() {
                *v = ((lin % k) as f64 + 0.5) / k as f64;
                lin /= k;
            }
            s += f.eval(&x);
        }
        s / total as f64
    }

    #[test]
    fn closed_forms_match_quadrature() {
        for &name in NAMES {
            for d in [2usize, 3] {
                let f = Integrand::new(name, d).unwrap();
                let k = if d == 2 { 2000 } else { 160 };
                let q = midpoint(&f, k);
                // smooth: midpoint error O(k⁻²); discontinuous: O(k⁻¹)
                let tol = if matches!(
                    name,
                    "halfplane" | "disk" | "genz-discontinuous" | "genz-continuous"
                ) {
                    4.0 / k as f64
                } else {
                    20.0 / (k * k) as f64
                };
                let exact = f.integral();
                assert!(
                    (q - exact).abs() < tol * exact.abs().max(1.0),
                    "{name} d={d}: {q} vs {exact}"
                );
            }
        }
        assert!(Integrand::new("disk", 1).is_err());
        assert!(Integrand::new("gaus", 2)
            .unwrap_err()
            .to_string()
            .contains("gauss"));
    }
}
