//! Rank-1 lattices (Korobov 1959; Sloan & Joe 1994, "Lattice Methods for Multiple
//! Integration"): xⱼ(i) = frac(i·zⱼ/n + Δⱼ).
//!
//! The generating vector z: given (`generator`), else the Fibonacci lattice z = (1, F_(k−1))
//! when d = 2 and n = F_k, else a Korobov vector zⱼ = a^j mod n with a chosen to minimise the
//! figure of merit P₂(z) = −1 + (1/n) Σᵢ Πⱼ (1 + 2π² B₂({i zⱼ/n})), B₂(x) = x² − x + 1/6
//! (the worst-case error in the weighted Korobov space with α = 2). The search tries every a
//! coprime to n when n²d ≤ 2^26 and an evenly spread subset of about 2^26/(nd) candidates
//! otherwise (at least 64), smallest a on ties. Δ: a Cranley–Patterson shift from the seed
//! (`shift = true`, default) or 0. Cost: search O(candidates · n · d), points O(1) each.

use super::{allocate, count, fill_rows, GenerateRequest, PointSet};
use crate::error::{Error, Result};
use crate::math::hash::uniform;

fn gcd(mut a: u64, mut b: u64) -> u64 {
    while b != 0 {
        (a, b) = (b, a % b);
    }
    a
}

/// P₂ of the lattice with generating vector z and n points.
pub fn p2(z: &[u64], n: u64) -> f64 {
    let c = 2.0 * std::f64::consts::PI * std::f64::consts::PI;
    let mut sum = 0.0;
    for i in 0..n {
        let mut prod = 1.0;
        for &zj in z {
            let x = ((i as u128 * zj as u128) % n as u128) as f64 / n as f64;
            prod *= 1.0 + c * (x * x - x + 1.0 / 6.0);
        }
        sum += prod;
    }
    -1.0 + sum / n as f64
}

/// Korobov vector (1, a, a², …) mod n.
pub fn korobov(a: u64, n: u64, d: usize) -> Vec<u64> {
    let mut z = Vec::with_capacity(d);
    let mut x = 1u64 % n.max(1);
    for _ in 0..d {
        z.push(x);
        x = ((x as u128 * a as u128) % n as u128) as u64;
    }
    z
}

/// The Fibonacci numbers F_k with F_k = n, if n is one (n ≥ 3): returns F_(k−1).
fn fibonacci_predecessor(n: u64) -> Option<u64> {
    let (mut a, mut b) = (1u64, 2u64);
    while b < n {
        (a, b) = (b, a.checked_add(b)?);
    }
    (b == n && n >= 3).then_some(a)
}

/// The generating vector used for n points in d dimensions (see the module docs).
pub fn generating_vector(n: u64, d: usize) -> Vec<u64> {
    if n <= 1 {
        return vec![0; d];
    }
    if d == 1 {
        return vec![1];
    }
    if d == 2 {
        if let Some(f) = fibonacci_predecessor(n) {
            return vec![1, f];
        }
    }
    let budget = 1u64 << 26;
    let cost = n.saturating_mul(d as u64).max(1);
    let candidates: Vec<u64> = if n.saturating_mul(cost) <= budget {
        (1..n).filter(|&a| gcd(a, n) == 1).collect()
    } else {
        let k = (budget / cost).max(64);
        let step = (n / k).max(1);
        (0..k)
            .map(|t| 1 + t * step)
            .filter(|&a| a < n && gcd(a, n) == 1)
            .collect()
    };
    let mut best = (f64::INFINITY, 1u64);
    for a in candidates {
        let z = korobov(a, n, d);
        let q = p2(&z, n);
        if q < best.0 {
            best = (q, a);
        }
    }
    korobov(best.1, n, d)
}

pub(crate) fn run(req: &GenerateRequest) -> Result<PointSet> {
    let n = req.n;
    count(n)?;
    let z: Vec<u64> = match req.options.int_list("generator") {
        Some(g) => {
            if g.len() != req.d {
                return Err(Error::invalid(
                    "generator",
                    format!("has {} entries, d = {}", g.len(), req.d),
                ));
            }
            if let Some(bad) = g
                .iter()
                .find(|&&x| x < 0 || (x as u64) >= n.max(1) && n > 1)
            {
                return Err(Error::range("generator entry", bad, format!("0..{n}")));
            }
            g.iter().map(|&x| x as u64).collect()
        }
        None => generating_vector(n, req.d),
    };
    let shift = req.options.bool_or("shift", true);
    let delta: Vec<f64> = (0..req.d)
        .map(|j| {
            if shift {
                uniform(req.seed, j as u64, 0x6c61_7474)
            } else {
                0.0
            }
        })
        .collect();
    let mut data = allocate(n, req.d, req.memory_limit)?;
    let nn = n.max(1);
    fill_rows(&mut data, req.d, 0, |i, j| {
        let x = ((i as u128 * z[j] as u128) % nn as u128) as f64 / nn as f64 + delta[j];
        if x >= 1.0 {
            x - 1.0
        } else {
            x
        }
    });
    Ok(PointSet {
        n: n as usize,
        d: req.d,
        data,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    #[test]
    fn fibonacci_and_korobov() {
        assert_eq!(generating_vector(89, 2), vec![1, 55]);
        assert_eq!(fibonacci_predecessor(100), None);
        assert_eq!(korobov(3, 7, 4), vec![1, 3, 2, 6]);
        // The chosen a is at least as good as every other a (brute force, n small).
        let n = 101;
        let z = generating_vector(n, 3);
        let q = p2(&z, n);
        for a in 1..n {
            assert!(q <= p2(&korobov(a, n, 3), n) + 1e-15);
        }
    }
    #[test]
    fn p2_closed_form_for_one_dimension() {
        // For d = 1, z = 1: P2 = (1/n) sum 2 pi^2 B2(i/n) = 2 pi^2 / (6 n^2)... = pi^2/(3n^2).
        for n in [4u64, 16, 100] {
            let e = std::f64::consts::PI.powi(2) / (3.0 * (n * n) as f64);
            assert!((p2(&[1], n) - e).abs() < 1e-12, "{n}");
        }
    }
}
