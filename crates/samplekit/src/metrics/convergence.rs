//! Convergence studies: the root-mean-square integration error of a pattern over K
//! randomisations at n = 2^a, …, 2^b, and the slope of log₂ RMSE against log₂ n (least squares,
//! with its standard error). Expected slopes: −½ for independent points; about −1 for
//! randomised QMC on smooth integrands (−1.5 for Owen-scrambled nets on smooth ones, Owen 1997);
//! −0.75 in 2D for discontinuities along a curve with stratified or scrambled sets (Mitchell
//! 1996, pbrt §8.2).
//!
//! `stratified` without a `strata` option gets 2^m strata split as evenly as possible over the
//! axes (it needs a product of per-axis counts). Randomisation k uses seed `mix64(seed ⊕ k)`; every (n, k) task is independent and the
//! result is the same on any number of threads.

use super::integrands::Integrand;
use super::Cancel;
use crate::error::{Error, Result};
use crate::math::fit::fit_line;
use crate::math::hash::mix64;
use crate::points::{generate, GenerateRequest};
use rayon::prelude::*;

/// The result of [`convergence`].
#[derive(Debug, Clone, PartialEq)]
pub struct Convergence {
    /// The point counts 2^a..=2^b.
    pub n: Vec<u64>,
    /// The RMSE over the randomisations at each n.
    pub rmse: Vec<f64>,
    /// The fitted exponent: RMSE ∝ n^slope.
    pub slope: f64,
    /// Its standard error.
    pub slope_se: f64,
}

/// For `stratified` without explicit strata and a power-of-two n = 2^m: 2^m strata split as
/// evenly as possible over the axes (2^⌈m/d⌉ on the first m mod d axes, 2^⌊m/d⌋ on the rest).
pub fn split_strata(req: &mut GenerateRequest) {
    if req.pattern != "stratified"
        || req.options.get("strata").is_some()
        || !req.n.is_power_of_two()
    {
        return;
    }
    let (m, d) = (req.n.trailing_zeros(), req.d as u32);
    let strata: Vec<i64> = (0..d)
        .map(|k| 1i64 << (m / d + u32::from(k < m % d)))
        .collect();
    req.options.set("strata", crate::Value::IntList(strata));
}

/// RMSE of `integrand` estimated with `pattern` (`req` gives pattern, d and options; its n and
/// seed are replaced) at n = 2^a..=2^b over `seeds` randomisations.
///
/// ```
/// use samplekit::cancel::NEVER;
/// use samplekit::metrics::convergence::convergence;
/// use samplekit::metrics::integrands::Integrand;
/// use samplekit::GenerateRequest;
///
/// let f = Integrand::new("product", 2)?;
/// let mc = convergence(&GenerateRequest::new("random", 0, 2), &f, (4, 12), 32, 1, &NEVER)?;
/// let qmc = convergence(&GenerateRequest::new("sobol", 0, 2), &f, (4, 12), 32, 1, &NEVER)?;
/// assert!((mc.slope + 0.5).abs() < 0.15); // Monte Carlo: n^(-1/2)
/// assert!(qmc.slope < -1.2); // scrambled Sobol' on a smooth integrand: about n^(-3/2)
/// # Ok::<(), samplekit::Error>(())
/// ```
pub fn convergence(
    req: &GenerateRequest,
    integrand: &Integrand,
    log2_n: (u32, u32),
    seeds: usize,
    seed: u64,
    cancel: &Cancel,
) -> Result<Convergence> {
    let (a, b) = log2_n;
    if a > b || b > 24 {
        return Err(Error::invalid(
            "log2_n",
            format!("needs a ≤ b ≤ 24, got [{a}, {b}]"),
        ));
    }
    if seeds == 0 || seeds > 100_000 {
        return Err(Error::range("seeds", seeds, "1..=100000"));
    }
    let exact = integrand.integral();
    let tasks: Vec<(u32, usize)> = (a..=b)
        .flat_map(|m| (0..seeds).map(move |k| (m, k)))
        .collect();
    let errors: Vec<Result<f64>> = tasks
        .par_iter()
        .map(|&(m, k)| {
            cancel.check()?;
            let mut r = req.clone();
            r.n = 1u64 << m;
            split_strata(&mut r);
            r.seed = mix64(seed ^ k as u64);
            let set = generate(&r)?;
            Ok(integrand.estimate(&set.data) - exact)
        })
        .collect();
    let mut n = Vec::new();
    let mut rmse = Vec::new();
    for (i, m) in (a..=b).enumerate() {
        let mut sq = 0.0;
        for e in &errors[i * seeds..(i + 1) * seeds] {
            let e = e.as_ref().map_err(Clone::clone)?;
            sq += e * e;
        }
        n.push(1u64 << m);
        rmse.push((sq / seeds as f64).sqrt());
    }
    let (slope, slope_se) = if n.len() >= 2 {
        let x: Vec<f64> = n.iter().map(|&v| (v as f64).log2()).collect();
        let y: Vec<f64> = rmse
            .iter()
            .map(|&v| v.max(f64::MIN_POSITIVE).log2())
            .collect();
        let (s, _, se) = fit_line(&x, &y);
        (s, se)
    } else {
        (f64::NAN, f64::NAN)
    };
    Ok(Convergence {
        n,
        rmse,
        slope,
        slope_se,
    })
}
