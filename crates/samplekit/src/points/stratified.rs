//! Stratified (jittered) sampling: the unit cube is cut into a product grid with sⱼ strata on
//! axis j (n = Π sⱼ) and point i lies in cell i (mixed radix, axis 0 slowest), at a uniform
//! random position in it (`jitter = true`) or at its centre (`jitter = false`).
//!
//! Padding (pbrt-v4 §8.5, "Padding"): with `padding = p`, the d axes are split into blocks of p
//! (the last may be smaller); each block is its own p-dimensional stratified pattern of the n
//! points, and block b visits its cells in the order of an independent random permutation of
//! 0..n (Kensler's [`permute`]), so the blocks are uncorrelated while each block stays fully
//! stratified. This needs n = k^p per block instead of n = k^d.
//!
//! Guarantee: every cell of each (block's) grid holds exactly one point. Variance for smooth
//! integrands O(n^(-1-2/d)). Cost: O(d) per point.

use super::{allocate, count, fill_rows, in_stratum, GenerateRequest, PointSet};
use crate::error::{Error, Result};
use crate::math::hash::{hash2, uniform};
use crate::math::permutation::permute;

/// The integer k with k^p = n, if there is one.
pub fn exact_root(n: u64, p: u32) -> Option<u64> {
    if p == 0 {
        return None;
    }
    let guess = (n as f64).powf(1.0 / p as f64).round() as u64;
    (guess.saturating_sub(1)..=guess + 1).find(|k| k.checked_pow(p) == Some(n))
}

fn root_error(n: u64, p: usize) -> Error {
    let k = (n as f64).powf(1.0 / p as f64).floor().max(1.0) as u64;
    let lo = k.saturating_pow(p as u32);
    let hi = (k + 1).saturating_pow(p as u32);
    Error::invalid(
        "n",
        format!("stratified needs n = k^{p} (nearest: {lo} or {hi}), or strata=[...] whose product is n = {n}"),
    )
}

/// Strata per axis for the request, validated.
fn strata(req: &GenerateRequest, dims: usize) -> Result<Vec<u64>> {
    if let Some(s) = req.options.int_list("strata") {
        if s.len() != dims {
            return Err(Error::invalid(
                "strata",
                format!("has {} entries; it needs one per axis ({dims})", s.len()),
            ));
        }
        if let Some(bad) = s.iter().find(|&&x| x < 1) {
            return Err(Error::range("strata entry", bad, "at least 1"));
        }
        let prod = s.iter().try_fold(1u64, |a, &x| a.checked_mul(x as u64));
        if prod != Some(req.n) {
            return Err(Error::invalid(
                "strata",
                format!(
                    "product {} differs from n = {}",
                    s.iter()
                        .map(|x| x.to_string())
                        .collect::<Vec<_>>()
                        .join("x"),
                    req.n
                ),
            ));
        }
        return Ok(s.iter().map(|&x| x as u64).collect());
    }
    let k = exact_root(req.n, dims as u32).ok_or_else(|| root_error(req.n, dims))?;
    Ok(vec![k; dims])
}

pub(crate) fn run(req: &GenerateRequest, _: &crate::cancel::Cancel) -> Result<PointSet> {
    count(req.n)?;
    let o = req.opts()?;
    let jitter = o.bool("jitter")?;
    let padding = o.int("padding")?;
    if padding < 0 || padding as usize > req.d {
        return Err(Error::range(
            "padding",
            padding,
            format!("0..={} (0: no padding)", req.d),
        ));
    }
    // blocks: (first axis, number of axes, strata per axis)
    let mut blocks: Vec<(usize, Vec<u64>)> = Vec::new();
    if padding == 0 {
        blocks.push((0, strata(req, req.d)?));
    } else {
        if req.options.int_list("strata").is_some() {
            return Err(Error::invalid("strata", "cannot be combined with padding"));
        }
        let p = padding as usize;
        let mut a = 0;
        while a < req.d {
            let w = p.min(req.d - a);
            let k = exact_root(req.n, w as u32).ok_or_else(|| root_error(req.n, w))?;
            blocks.push((a, vec![k; w]));
            a += w;
        }
    }
    let mut axis: Vec<(usize, u64, u64)> = Vec::with_capacity(req.d); // (block, stratum count, place value)
    for (b, (_, s)) in blocks.iter().enumerate() {
        let mut place = 1u64;
        let mut pv = vec![0u64; s.len()];
        for t in (0..s.len()).rev() {
            pv[t] = place;
            place *= s[t];
        }
        for t in 0..s.len() {
            axis.push((b, s[t], pv[t]));
        }
    }
    let padded = padding != 0;
    let n = req.n;
    let seed = req.seed;
    let mut data = allocate(n, req.d, req.memory_limit)?;
    fill_rows(&mut data, req.d, 0, |i, j| {
        let (b, s, place) = axis[j];
        let cell = if padded {
            permute(i, n, hash2(seed, b as u64 + 0x5374_7261))
        } else {
            i
        };
        let c = (cell / place) % s;
        let u = if jitter {
            uniform(seed, j as u64, i)
        } else {
            0.5
        };
        in_stratum(c, u, s)
    });
    Ok(PointSet {
        n: n as usize,
        d: req.d,
        data,
    })
}
