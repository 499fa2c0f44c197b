//! Construction of rank-1 lattice rules by their worst-case error in the weighted Korobov space.
//!
//! **The figure of merit.** For n points, generating vector z and product weights γⱼ, the
//! squared worst-case error of the rule in the Korobov space of smoothness α (Fourier
//! coefficients decaying like |h|^−α; α even) is
//!
//! e²(z) = −1 + (1/n) Σₖ Πⱼ (1 + γⱼ ω_α({k zⱼ / n})),  ω_α(x) = Σ_{h≠0} e^{2πihx} / |h|^α,
//!
//! with ω₂(x) = 2π² B₂(x), ω₄(x) = −(2π)⁴ B₄(x)/4!, ω₆(x) = (2π)⁶ B₆(x)/6! (Bernoulli
//! polynomials; Sloan & Joe 1994). For α = 2 and unit weights it is the classical P₂. It is also
//! the root-mean-square worst case over random shifts, so it is the right merit for shifted rules.
//!
//! **Component by component** (Sloan & Reztsov 2002; Kuo 2003): z₁ = 1, then each zₛ is the
//! candidate that minimises e² of (z₁, …, zₛ) with the earlier components fixed. Candidates are
//! the units of ℤ_n taken up to sign (ω is even, so z and n − z give the same error), less the
//! components already chosen (while others remain: with fast-decaying weights the error of a
//! late component hardly depends on it, and a repeated one would put two coordinates on a
//! line); among candidates within a relative 10⁻¹⁰ of the minimum the smallest min(z, n − z)
//! wins, so the fast and the naive search pick the same vector.
//!
//! **Fast CBC** (Nuyens & Cools 2006, "Fast algorithms for component-by-component construction
//! of rank-1 lattice rules in shift-invariant reproducing kernel Hilbert spaces"): the n sums of
//! one step form a matrix–vector product with the matrix [ω({kz/n})], which becomes a cyclic
//! convolution once z and k are ordered as powers of a generator of the unit group:
//! - n prime: ℤ_n^× is cyclic of order n − 1 (a primitive root g); folded by the symmetry
//!   ω(x) = ω(1 − x), one convolution of length (n − 1)/2;
//! - n = 2^m: the indices k = 2^t u (u odd) split into blocks by t; the units mod 2^(m−t) are
//!   ±5^l, so each block is a convolution of length 2^(m−t−2).
//!
//! One step costs O(n log n) (FFTs by rustfft's scalar planner, so the bits do not depend on the
//! CPU) plus O(n) to update the products Πⱼ; the naive search, O(n²) per step, is kept as the
//! test oracle and for other n.
//!
//! **Embedded rules** (Cools, Kuo & Nuyens 2006, "Constructing embedded lattice rules for
//! multivariate integration"): for n = 2^m the first 2^k points in radical-inverse order form
//! the 2^k-point lattice with z mod 2^k, and its sums are the blocks t ≥ m − k of the same
//! decomposition, so the errors of every level k_min..=m come from one step's convolutions.
//! Each component minimises the largest ratio, over the levels, of the increase of e² that the
//! candidate brings to the smallest increase any candidate brings at that level in the same
//! step: every prefix 2^k takes a component within that factor of the greedy best for its own
//! size. (Ratios of the errors themselves would tend to 1 as components are added and stop
//! telling candidates apart.)
//!
//! **Korobov rules** (Korobov 1959): z = (1, a, a², …) mod n with a minimising e² over every
//! unit a up to sign (exhaustive, O(n² d / 2)).

use crate::error::{Error, Result};
use rayon::prelude::*;
use rustfft::num_complex::Complex64;
use rustfft::{Fft, FftPlannerScalar};
use std::f64::consts::PI;
use std::sync::Arc;

/// Candidates whose sums are within this fraction of the sums' scale (Σₖ |p(k)| ω(0)) of the
/// smallest are ties (smallest candidate wins): far above the rounding of either search.
const TIE: f64 = 1e-11;
/// The same for the embedded search's ratios (about 1).
const RATIO_TIE: f64 = 1e-9;

/// The smoothness values with a closed-form kernel.
pub const ALPHAS: &[u32] = &[2, 4, 6];

/// ω_α(x) = Σ_{h≠0} e^{2πihx}/|h|^α for x ∈ [0, 1] (α ∈ {2, 4, 6}).
#[inline]
pub fn omega(alpha: u32, x: f64) -> f64 {
    match alpha {
        2 => 2.0 * PI * PI * (x * x - x + 1.0 / 6.0),
        4 => {
            let b4 = x * x * (x * x - 2.0 * x + 1.0) - 1.0 / 30.0;
            -(2.0 * PI).powi(4) / 24.0 * b4
        }
        _ => {
            let x2 = x * x;
            let b6 = x2 * x2 * x2 - 3.0 * x2 * x2 * x + 2.5 * x2 * x2 - 0.5 * x2 + 1.0 / 42.0;
            (2.0 * PI).powi(6) / 720.0 * b6
        }
    }
}

/// Checks n, α and the weights (at least d of them) of a construction.
pub fn check(n: u64, d: usize, alpha: u32, weights: &[f64]) -> Result<()> {
    if n < 2 {
        return Err(Error::range(
            "n",
            n,
            "at least 2 for a lattice construction",
        ));
    }
    if weights.len() < d {
        return Err(Error::invalid(
            "weights",
            format!("has {} entries, d = {d}", weights.len()),
        ));
    }
    if !ALPHAS.contains(&alpha) {
        return Err(Error::range("alpha", alpha, "2, 4 or 6"));
    }
    if let Some(w) = weights.iter().find(|w| !(w.is_finite() && **w > 0.0)) {
        return Err(Error::range("weight", w, "finite and > 0"));
    }
    Ok(())
}

/// A constructed rule: the generating vector and, for each s, the squared worst-case error of
/// the rule made of its first s + 1 components.
#[derive(Debug, Clone, PartialEq)]
pub struct Rule {
    /// The number of points.
    pub n: u64,
    /// The generating vector, one component per dimension.
    pub z: Vec<u64>,
    /// `e2[s]`: the squared worst-case error of the first s + 1 components.
    pub e2: Vec<f64>,
}

/// e²(z) by its definition: the sum over the n points, O(n d) (the test oracle).
pub fn worst_case_error2(n: u64, z: &[u64], weights: &[f64], alpha: u32) -> f64 {
    let nf = n as f64;
    let sum: f64 = (0..n as usize)
        .into_par_iter()
        .with_min_len(4096)
        .map(|k| {
            let k = k as u64;
            let mut prod = 1.0;
            for (&zj, &g) in z.iter().zip(weights) {
                let x = ((k as u128 * zj as u128) % n as u128) as f64 / nf;
                prod *= 1.0 + g * omega(alpha, x);
            }
            prod
        })
        .collect::<Vec<f64>>()
        .iter()
        .sum();
    -1.0 + sum / nf
}

/// The products Πⱼ (1 + γⱼ ω({k zⱼ/n})) of the components chosen so far, one per k.
struct Products {
    n: u64,
    alpha: u32,
    p: Vec<f64>,
}

impl Products {
    fn new(n: u64, alpha: u32) -> Self {
        Products {
            n,
            alpha,
            p: vec![1.0; n as usize],
        }
    }
    /// Multiplies in the factor of component z with weight γ.
    fn multiply(&mut self, z: u64, gamma: f64) {
        let (n, alpha) = (self.n, self.alpha);
        let nf = n as f64;
        self.p
            .par_chunks_mut(1 << 14)
            .enumerate()
            .for_each(|(c, chunk)| {
                let k0 = (c as u64) << 14;
                let mut r = ((k0 as u128 * z as u128) % n as u128) as u64;
                for v in chunk.iter_mut() {
                    *v *= 1.0 + gamma * omega(alpha, r as f64 / nf);
                    r += z;
                    if r >= n {
                        r -= n;
                    }
                }
            });
    }
    /// The tie tolerance of the sums: [`TIE`] · Σₖ |p(k)| ω(0).
    fn tolerance(&self) -> f64 {
        TIE * omega(self.alpha, 0.0) * self.p.iter().map(|x| x.abs()).sum::<f64>()
    }
}

/// The squared error after adding a component with weight γ, from the error before it and the
/// candidate's sum t = Σ_{k≥1} p(k) ω({kz/n}): e²ₛ = e²ₛ₋₁ + γ (p(0) ω(0) + t)/n (no
/// cancellation against the 1 of the definition).
#[inline]
fn next_error2(prev: f64, p0: f64, t: f64, gamma: f64, alpha: u32, n: f64) -> f64 {
    prev + gamma * (p0 * omega(alpha, 0.0) + t) / n
}

/// The smallest candidate among those whose key is within `tol` of the smallest key, leaving
/// out the components already chosen (`used`) while any other candidate remains.
fn select(cands: &[(u64, f64)], used: &[u64], tol: f64) -> (u64, f64) {
    let used: std::collections::HashSet<u64> = used.iter().copied().collect();
    let fresh = |c: &&(u64, f64)| !used.contains(&c.0);
    let pool: Vec<(u64, f64)> = if cands.iter().any(|c| fresh(&c)) {
        cands.iter().filter(fresh).copied().collect()
    } else {
        cands.to_vec()
    };
    let best = pool.iter().map(|c| c.1).fold(f64::INFINITY, f64::min);
    let bound = best + tol;
    pool.iter()
        .filter(|c| c.1 <= bound)
        .min_by_key(|c| c.0)
        .copied()
        .expect("at least one candidate")
}

fn gcd(mut a: u64, mut b: u64) -> u64 {
    while b != 0 {
        (a, b) = (b, a % b);
    }
    a
}

/// Whether n is prime (trial division; n ≤ 2^32 in practice).
pub fn is_prime(n: u64) -> bool {
    if n < 2 {
        return false;
    }
    let mut q = 2u64;
    while q * q <= n {
        if n.is_multiple_of(q) {
            return false;
        }
        q += 1;
    }
    true
}

fn pow_mod(mut b: u64, mut e: u64, n: u64) -> u64 {
    let mut r = 1u64 % n;
    b %= n;
    while e > 0 {
        if e & 1 == 1 {
            r = ((r as u128 * b as u128) % n as u128) as u64;
        }
        b = ((b as u128 * b as u128) % n as u128) as u64;
        e >>= 1;
    }
    r
}

/// The smallest primitive root of the prime n.
fn primitive_root(n: u64) -> u64 {
    if n == 2 {
        return 1;
    }
    let mut factors = Vec::new();
    let (mut m, mut q) = (n - 1, 2u64);
    while q * q <= m {
        if m % q == 0 {
            factors.push(q);
            while m % q == 0 {
                m /= q;
            }
        }
        q += 1;
    }
    if m > 1 {
        factors.push(m);
    }
    (2..n)
        .find(|&g| factors.iter().all(|&f| pow_mod(g, (n - 1) / f, n) != 1))
        .expect("a prime has a primitive root")
}

/// The canonical candidates for n: units c ≤ n/2 (c and n − c are equivalent).
fn canonical_units(n: u64) -> Vec<u64> {
    if n <= 2 {
        return vec![1 % n.max(1)];
    }
    (1..=n / 2).filter(|&c| gcd(c, n) == 1).collect()
}

/// The largest `n² d / 2` the naive CBC and the Korobov search accept (about 20 s here).
pub const NAIVE_BUDGET: u128 = 1 << 35;

/// CBC by direct sums (O(n² d / 2)); the oracle of the fast construction, and the method for
/// n neither prime nor a power of two.
pub fn cbc_naive(n: u64, d: usize, weights: &[f64], alpha: u32) -> Result<Rule> {
    check(n, d, alpha, weights)?;
    let cands = canonical_units(n);
    guard_naive(n, cands.len() as u64, d, "the naive CBC")?;
    let nf = n as f64;
    let mut prods = Products::new(n, alpha);
    let (mut z, mut e2) = (Vec::with_capacity(d), Vec::with_capacity(d));
    let mut prev = 0.0;
    for &gamma in &weights[..d] {
        let p = &prods.p;
        let vals: Vec<(u64, f64)> = cands
            .par_iter()
            .map(|&c| {
                let mut t = 0.0;
                let mut r = c % n;
                for &pk in &p[1..] {
                    t += pk * omega(alpha, r as f64 / nf);
                    r += c;
                    if r >= n {
                        r -= n;
                    }
                }
                (c, t)
            })
            .collect();
        let (c, t) = if z.is_empty() {
            vals[0]
        } else {
            select(&vals, &z, prods.tolerance())
        };
        prev = next_error2(prev, p[0], t, gamma, alpha, nf);
        z.push(c);
        e2.push(prev);
        prods.multiply(c, gamma);
    }
    Ok(Rule { n, z, e2 })
}

fn guard_naive(n: u64, cands: u64, d: usize, what: &str) -> Result<()> {
    let work = n as u128 * cands as u128 * d as u128;
    if work > NAIVE_BUDGET {
        return Err(Error::invalid(
            "n",
            format!(
                "{what} for n = {n}, d = {d} needs about {:.2e} kernel evaluations, more than the limit of {:.2e}; \
                 use a prime n or a power of two (fast CBC)",
                work as f64, NAIVE_BUDGET as f64
            ),
        ));
    }
    Ok(())
}

/// A cyclic convolution with a fixed kernel b of length L: forward and inverse plans and the
/// transform of b (scaled by 1/L).
struct Convolver {
    len: usize,
    fwd: Arc<dyn Fft<f64>>,
    inv: Arc<dyn Fft<f64>>,
    kernel: Vec<Complex64>,
}

impl Convolver {
    fn new(b: &[f64]) -> Self {
        let len = b.len();
        let mut planner = FftPlannerScalar::new();
        let fwd = planner.plan_fft_forward(len);
        let inv = planner.plan_fft_inverse(len);
        let mut kernel: Vec<Complex64> = b.iter().map(|&x| Complex64::new(x, 0.0)).collect();
        fwd.process(&mut kernel);
        let scale = 1.0 / len as f64;
        for k in &mut kernel {
            *k *= scale;
        }
        Convolver {
            len,
            fwd,
            inv,
            kernel,
        }
    }
    /// (a ⊛ b)(i) = Σ_l a(l) b((i − l) mod L).
    fn convolve(&self, a: &[f64]) -> Vec<f64> {
        let mut buf: Vec<Complex64> = a.iter().map(|&x| Complex64::new(x, 0.0)).collect();
        self.fwd.process(&mut buf);
        for (x, k) in buf.iter_mut().zip(&self.kernel) {
            *x *= k;
        }
        self.inv.process(&mut buf);
        buf.iter().map(|c| c.re).collect()
    }
}

/// The fast CBC for prime n ≥ 3.
struct PrimeCbc {
    n: u64,
    /// g^i mod n, i < n − 1.
    pw: Vec<u64>,
    conv: Convolver,
}

impl PrimeCbc {
    fn new(n: u64, alpha: u32) -> Self {
        let g = primitive_root(n);
        let mut pw = Vec::with_capacity((n - 1) as usize);
        let mut x = 1u64;
        for _ in 0..n - 1 {
            pw.push(x);
            x = x * g % n;
        }
        let half = ((n - 1) / 2) as usize;
        let b: Vec<f64> = pw[..half]
            .iter()
            .map(|&v| omega(alpha, v as f64 / n as f64))
            .collect();
        PrimeCbc {
            n,
            pw,
            conv: Convolver::new(&b),
        }
    }
    /// (canonical candidate, Σ_{k≥1} p(k) ω({kz/n})) for every candidate.
    fn sums(&self, p: &[f64]) -> Vec<(u64, f64)> {
        let (n, len) = (self.n, self.conv.len);
        let order = n as usize - 1;
        // a(l) = p(g^−l) + p(−g^−l), with g^−l = g^(order − l)
        let a: Vec<f64> = (0..len)
            .map(|l| {
                let u = self.pw[(order - l) % order];
                p[u as usize] + p[(n - u) as usize]
            })
            .collect();
        let t = self.conv.convolve(&a);
        (0..len)
            .map(|i| {
                let z = self.pw[i];
                (z.min(n - z), t[i])
            })
            .collect()
    }
}

/// The fast CBC for n = 2^m, m ≥ 3, with every level's sums.
struct Pow2Cbc {
    m: u32,
    alpha: u32,
    /// 5^l mod 2^m, l < 2^(m−2).
    pw: Vec<u64>,
    /// Block q = 3..=m (modulus 2^q): its convolver.
    blocks: Vec<Convolver>,
}

impl Pow2Cbc {
    fn new(m: u32, alpha: u32) -> Self {
        let n = 1u64 << m;
        let len0 = 1usize << (m - 2);
        let mut pw = Vec::with_capacity(len0);
        let mut x = 1u64;
        for _ in 0..len0 {
            pw.push(x);
            x = (x * 5) & (n - 1);
        }
        let blocks = (3..=m)
            .map(|q| {
                let modulus = 1u64 << q;
                let len = 1usize << (q - 2);
                let b: Vec<f64> = pw[..len]
                    .iter()
                    .map(|&v| omega(alpha, (v & (modulus - 1)) as f64 / modulus as f64))
                    .collect();
                Convolver::new(&b)
            })
            .collect();
        Pow2Cbc {
            m,
            alpha,
            pw,
            blocks,
        }
    }
    /// For every block q = 3..=m, Σ over k = 2^(m−q) u (u odd) of p(k) ω({kz/n}) for each
    /// candidate index i (z = 5^i), a vector of length 2^(q−2) indexed by i mod 2^(q−2); and
    /// the constant blocks q = 2 and q = 1.
    fn block_sums(&self, p: &[f64]) -> (Vec<Vec<f64>>, f64, f64) {
        let m = self.m;
        let sums = (3..=m)
            .into_par_iter()
            .map(|q| {
                let t = m - q;
                let modulus = 1u64 << q;
                let len = 1usize << (q - 2);
                let a: Vec<f64> = (0..len)
                    .map(|l| {
                        let u = self.pw[(len - l) % len] & (modulus - 1);
                        p[(u << t) as usize] + p[((modulus - u) << t) as usize]
                    })
                    .collect();
                self.blocks[(q - 3) as usize].convolve(&a)
            })
            .collect();
        let c2 = (p[1 << (m - 2)] + p[3 << (m - 2)]) * omega(self.alpha, 0.25);
        let c1 = p[1 << (m - 1)] * omega(self.alpha, 0.5);
        (sums, c2, c1)
    }
    /// The sum over k ≥ 1 of level k (2^k points: blocks q ≤ k) for candidate index i.
    #[inline]
    fn level_sum(blocks: &[Vec<f64>], c2: f64, c1: f64, level: u32, i: usize) -> f64 {
        let mut t = 0.0;
        if level >= 1 {
            t += c1;
        }
        if level >= 2 {
            t += c2;
        }
        for b in blocks.iter().take(level.saturating_sub(2) as usize) {
            t += b[i & (b.len() - 1)];
        }
        t
    }
    fn candidate(&self, i: usize) -> u64 {
        let n = 1u64 << self.m;
        let z = self.pw[i];
        z.min(n - z)
    }
}

/// The fast CBC (prime n or n = 2^m); other n go to [`cbc_naive`].
pub fn cbc(n: u64, d: usize, weights: &[f64], alpha: u32) -> Result<Rule> {
    check(n, d, alpha, weights)?;
    if n.is_power_of_two() && n >= 8 {
        let m = n.trailing_zeros();
        return embedded(m, m, d, weights, alpha).map(|(rule, _)| rule);
    }
    if !(n >= 3 && is_prime(n)) {
        return cbc_naive(n, d, weights, alpha);
    }
    let fast = PrimeCbc::new(n, alpha);
    let nf = n as f64;
    let mut prods = Products::new(n, alpha);
    let (mut z, mut e2) = (Vec::with_capacity(d), Vec::with_capacity(d));
    let mut prev = 0.0;
    for (s, &gamma) in weights[..d].iter().enumerate() {
        let vals = fast.sums(&prods.p);
        let (c, t) = if s == 0 {
            *vals.iter().find(|v| v.0 == 1).expect("1 is a unit")
        } else {
            select(&vals, &z, prods.tolerance())
        };
        prev = next_error2(prev, prods.p[0], t, gamma, alpha, nf);
        z.push(c);
        e2.push(prev);
        prods.multiply(c, gamma);
    }
    Ok(Rule { n, z, e2 })
}

/// The squared errors, per level k_min..=m, of the embedded rule's prefixes.
pub type LevelErrors = Vec<Vec<f64>>;

/// Checks the parameters of an embedded construction for n = 2^m.
fn check_embedded(m: u32, k_min: u32, d: usize, alpha: u32, weights: &[f64]) -> Result<()> {
    if !(3..=30).contains(&m) || k_min > m {
        return Err(Error::range(
            "m",
            m,
            format!("3..=30 with k_min = {k_min} <= m"),
        ));
    }
    check(1u64 << m, d, alpha, weights)
}

/// The embedded CBC for n = 2^m optimising levels k_min..=m (k_min = m: the ordinary fast CBC
/// for 2^m). Returns the rule for 2^m and the squared error of every level after each
/// component (`levels[s][k − k_min]`).
pub fn embedded(
    m: u32,
    k_min: u32,
    d: usize,
    weights: &[f64],
    alpha: u32,
) -> Result<(Rule, LevelErrors)> {
    check_embedded(m, k_min, d, alpha, weights)?;
    let n = 1u64 << m;
    let fast = Pow2Cbc::new(m, alpha);
    let mut prods = Products::new(n, alpha);
    let (mut z, mut e2, mut levels) = (Vec::new(), Vec::new(), Vec::new());
    let count = fast.pw.len();
    // the squared error of each level with the components chosen so far
    let mut prev = vec![0.0; (m - k_min + 1) as usize];
    for (s, &gamma) in weights[..d].iter().enumerate() {
        let p = &prods.p;
        let (blocks, c2, c1) = fast.block_sums(p);
        let err = |k: u32, i: usize| {
            let t = Pow2Cbc::level_sum(&blocks, c2, c1, k, i);
            next_error2(
                prev[(k - k_min) as usize],
                p[0],
                t,
                gamma,
                alpha,
                (1u64 << k) as f64,
            )
        };
        let chosen = if s == 0 {
            0 // z₁ = 1 = 5^0: every unit gives the same error in one dimension
        } else if k_min == m {
            let vals: Vec<(u64, f64)> = (0..count)
                .into_par_iter()
                .map(|i| (fast.candidate(i), Pow2Cbc::level_sum(&blocks, c2, c1, m, i)))
                .collect();
            let (c, _) = select(&vals, &z, prods.tolerance());
            (0..count)
                .find(|&i| fast.candidate(i) == c)
                .expect("chosen")
        } else {
            // the smallest increase of e² each level can get, then per candidate the largest
            // ratio of its increase to that
            let rise = |k: u32, i: usize| err(k, i) - prev[(k - k_min) as usize];
            let best: Vec<f64> = (k_min..=m)
                .map(|k| {
                    (0..count)
                        .into_par_iter()
                        .map(|i| rise(k, i))
                        .reduce(|| f64::INFINITY, f64::min)
                        .max(f64::MIN_POSITIVE)
                })
                .collect();
            let vals: Vec<(u64, f64)> = (0..count)
                .into_par_iter()
                .map(|i| {
                    let worst = (k_min..=m)
                        .map(|k| rise(k, i) / best[(k - k_min) as usize])
                        .fold(0.0, f64::max);
                    (fast.candidate(i), worst)
                })
                .collect();
            let (c, _) = select(&vals, &z, RATIO_TIE);
            (0..count)
                .find(|&i| fast.candidate(i) == c)
                .expect("chosen")
        };
        let c = fast.candidate(chosen);
        let lv: Vec<f64> = (k_min..=m).map(|k| err(k, chosen)).collect();
        e2.push(*lv.last().expect("level m"));
        prev.clone_from(&lv);
        levels.push(lv);
        z.push(c);
        prods.multiply(c, gamma);
    }
    Ok((Rule { n, z, e2 }, levels))
}

/// The embedded CBC by direct sums (the oracle of [`embedded`]).
pub fn embedded_naive(
    m: u32,
    k_min: u32,
    d: usize,
    weights: &[f64],
    alpha: u32,
) -> Result<(Rule, LevelErrors)> {
    check_embedded(m, k_min, d, alpha, weights)?;
    let n = 1u64 << m;
    let cands = canonical_units(n);
    guard_naive(n, cands.len() as u64, d, "the naive embedded CBC")?;
    let (mut z, mut e2, mut levels): (Vec<u64>, Vec<f64>, LevelErrors) =
        (Vec::new(), Vec::new(), Vec::new());
    for s in 0..d {
        // errors of every level for every candidate, straight from the definition
        let errs: Vec<Vec<f64>> = cands
            .par_iter()
            .map(|&c| {
                let mut v = z.clone();
                v.push(c);
                (k_min..=m)
                    .map(|k| {
                        let nk = 1u64 << k;
                        let vk: Vec<u64> = v.iter().map(|x| x % nk).collect();
                        worst_case_error2(nk, &vk, &weights[..=s], alpha)
                    })
                    .collect()
            })
            .collect();
        let chosen = if s == 0 {
            0
        } else if k_min == m {
            let vals: Vec<(u64, f64)> = cands.iter().zip(&errs).map(|(&c, e)| (c, e[0])).collect();
            let c = select(&vals, &z, 1e-13).0;
            cands.iter().position(|&x| x == c).expect("chosen")
        } else {
            let levels_n = (m - k_min + 1) as usize;
            let before = levels.last().expect("s > 0");
            let best: Vec<f64> = (0..levels_n)
                .map(|l| {
                    errs.iter()
                        .map(|e| e[l] - before[l])
                        .fold(f64::INFINITY, f64::min)
                })
                .collect();
            let vals: Vec<(u64, f64)> = cands
                .iter()
                .zip(&errs)
                .map(|(&c, e)| {
                    let worst = (0..levels_n)
                        .map(|l| (e[l] - before[l]) / best[l])
                        .fold(0.0, f64::max);
                    (c, worst)
                })
                .collect();
            let c = select(&vals, &z, RATIO_TIE).0;
            cands.iter().position(|&x| x == c).expect("chosen")
        };
        z.push(cands[chosen]);
        e2.push(*errs[chosen].last().expect("level m"));
        levels.push(errs[chosen].clone());
    }
    Ok((Rule { n, z, e2 }, levels))
}

/// The Korobov vector (1, a, a², …) mod n.
pub fn korobov_vector(a: u64, n: u64, d: usize) -> Vec<u64> {
    let mut z = Vec::with_capacity(d);
    let mut x = 1u64 % n.max(1);
    for _ in 0..d {
        z.push(x);
        x = ((x as u128 * a as u128) % n as u128) as u64;
    }
    z
}

/// The Korobov rule whose multiplier a (a unit, up to sign) minimises e²: exhaustive search,
/// O(n² d / 2), smallest a among ties.
pub fn korobov(n: u64, d: usize, weights: &[f64], alpha: u32) -> Result<Rule> {
    check(n, d, alpha, weights)?;
    let cands = canonical_units(n);
    guard_naive(n, cands.len() as u64, d, "the Korobov search")?;
    let w = &weights[..d];
    let vals: Vec<(u64, f64)> = cands
        .par_iter()
        .map(|&a| {
            let z = korobov_vector(a, n, d);
            let nf = n as f64;
            let mut sum = 0.0;
            let mut r = vec![0u64; d];
            for _ in 0..n {
                let mut prod = 1.0;
                for j in 0..d {
                    prod *= 1.0 + w[j] * omega(alpha, r[j] as f64 / nf);
                    r[j] += z[j];
                    if r[j] >= n {
                        r[j] -= n;
                    }
                }
                sum += prod;
            }
            (a, -1.0 + sum / nf)
        })
        .collect();
    // the sums' scale is Πⱼ (1 + γⱼ ω(0))
    let scale: f64 = w.iter().map(|g| 1.0 + g * omega(alpha, 0.0)).product();
    let (a, _) = select(&vals, &[], TIE * scale);
    let z = korobov_vector(a, n, d);
    let e2 = (1..=d)
        .map(|s| worst_case_error2(n, &z[..s], &w[..s], alpha))
        .collect();
    Ok(Rule { n, z, e2 })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn weights(d: usize) -> Vec<f64> {
        (1..=d).map(|j| 1.0 / (j * j) as f64).collect()
    }

    #[test]
    fn kernels_are_their_fourier_series() {
        // ω_α(x) = 2 Σ_{h≥1} cos(2πhx)/h^α, summed far enough for 1e-9
        for alpha in [2u32, 4, 6] {
            for x in [0.0, 0.1, 0.25, 0.5, 0.77, 1.0] {
                let series: f64 = (1..200_000)
                    .map(|h| 2.0 * (2.0 * PI * h as f64 * x).cos() / (h as f64).powi(alpha as i32))
                    .sum();
                let tol = if alpha == 2 { 2e-5 } else { 1e-12 };
                assert!((omega(alpha, x) - series).abs() < tol, "{alpha} {x}");
            }
        }
    }

    /// The fast CBC returns the naive CBC's vector and errors for every n and alpha given.
    fn fast_equals_naive(ns: &[u64], alphas: &[u32]) {
        let d = 20;
        let w = weights(d);
        for &n in ns {
            for &alpha in alphas {
                let fast = cbc(n, d, &w, alpha).unwrap();
                let slow = cbc_naive(n, d, &w, alpha).unwrap();
                assert_eq!(fast.z, slow.z, "n = {n}, alpha = {alpha}");
                for (a, b) in fast.e2.iter().zip(&slow.e2) {
                    assert!((a - b).abs() <= 1e-9 * b + 1e-14, "{a} {b}");
                }
            }
        }
    }

    #[test]
    fn fast_cbc_equals_naive_for_primes() {
        fast_equals_naive(&[3, 5, 7, 31, 101, 257, 1009], &[2, 4]);
    }

    #[test]
    fn fast_cbc_equals_naive_for_powers_of_two() {
        fast_equals_naive(&[8, 16, 64, 256, 1024], &[2, 6]);
    }

    #[test]
    fn errors_equal_the_definition() {
        for n in [1009u64, 1024, 4096] {
            let d = 10;
            let w = weights(d);
            let rule = cbc(n, d, &w, 2).unwrap();
            for s in 1..=d {
                let e = worst_case_error2(n, &rule.z[..s], &w[..s], 2);
                assert!(
                    (e - rule.e2[s - 1]).abs() <= 1e-9 * e + 1e-14,
                    "{n} {s}: {e} vs {}",
                    rule.e2[s - 1]
                );
            }
        }
    }

    #[test]
    fn embedded_equals_naive_and_its_levels_are_the_prefix_errors() {
        let (m, k_min, d) = (9u32, 4u32, 8usize);
        let w = weights(d);
        let (fast, fl) = embedded(m, k_min, d, &w, 2).unwrap();
        let (slow, sl) = embedded_naive(m, k_min, d, &w, 2).unwrap();
        assert_eq!(fast.z, slow.z);
        for (a, b) in fl.iter().flatten().zip(sl.iter().flatten()) {
            assert!((a - b).abs() <= 1e-9 * b + 1e-14, "{a} {b}");
        }
    }

    #[test]
    fn cbc_beats_most_random_vectors_and_korobov_is_exhaustive() {
        // the CBC error at n = 1021, d = 6 is below the mean over random vectors (Kuo 2003's
        // bound is on that mean); the Korobov search is the minimum over every a
        let (n, d) = (1021u64, 6usize);
        let w = weights(d);
        let rule = cbc(n, d, &w, 2).unwrap();
        let mut mean = 0.0;
        let mut state = 12345u64;
        for _ in 0..200 {
            let z: Vec<u64> = (0..d)
                .map(|_| {
                    state = crate::math::hash::mix64(state.wrapping_add(1));
                    1 + state % (n - 1)
                })
                .collect();
            mean += worst_case_error2(n, &z, &w, 2) / 200.0;
        }
        assert!(rule.e2[d - 1] < mean / 4.0, "{} vs {mean}", rule.e2[d - 1]);
        let kor = korobov(n, d, &w, 2).unwrap();
        let e = worst_case_error2(n, &kor.z, &w, 2);
        for a in 1..n {
            let other = worst_case_error2(n, &korobov_vector(a, n, d), &w, 2);
            assert!(e <= other * (1.0 + 1e-9), "a = {a}: {other} < {e}");
        }
    }

    #[test]
    fn bad_parameters_are_errors() {
        assert!(cbc(64, 2, &[1.0, 0.0], 2).is_err());
        assert!(cbc(64, 2, &[1.0, 1.0], 3).is_err());
        assert!(cbc_naive(1_000_000, 40, &weights(40), 2).is_err());
    }
}
