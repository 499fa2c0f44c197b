//! Halton sequence (Halton 1960, "On the efficiency of certain quasi-random sequences of points
//! in evaluating multi-dimensional integrals"): xⱼ(i) = Φ_{pⱼ}(i), the radical inverse of i in
//! the j-th prime base, for j < 10,000 (the prime table; beyond it an error, never a wrap).
//!
//! Randomizations: `none`; `permute` (default; random digit permutations per dimension and
//! digit position, down to 2^-53, leading zeros included — pbrt-v4's scrambled Halton);
//! `owen` (nested uniform scrambling in base pⱼ: each digit permuted by a hash of the digits
//! above it). Base 2 is a bit reversal; `permute` there is an xor with a random mask and
//! `owen` the hash-based base-2 Owen scramble.
//!
//! Guarantee: for any n = pⱼᵏ, the n points stratify dimension j into n intervals.
//! Cost: bulk `none`/`permute` uses per-dimension digit-block tables (one division per ~log_b
//! 4096 digits); `owen` costs one small permutation per digit (~53/log₂ b digits).

use super::{allocate, count, fill_column, scramble_option, GenerateRequest, PointSet};
use crate::error::{Error, Result};
use crate::lowdiscrepancy::digit_permutation::{permuted_digit, DigitPermutations};
use crate::lowdiscrepancy::owen::{dimension_seed, owen64};
use crate::lowdiscrepancy::radical_inverse::{blocked_radical_inverse, owen_radical_inverse, permuted_radical_inverse, radical_inverse, RadicalInverseTable};
use crate::lowdiscrepancy::Scramble;
use crate::math::primes::{prime, PRIME_COUNT};

/// The scramble kinds Halton accepts.
pub const SCRAMBLES: &[Scramble] = &[Scramble::None, Scramble::Permute, Scramble::Owen];

/// The base-2 digit permutation of (seed, dim) as an xor mask: bit 63−k is π_k(0).
pub fn base2_mask(seed: u64, dim: u64) -> u64 {
    let mut m = 0u64;
    for k in 0..64 {
        m |= (permuted_digit(2, seed, dim, k, 0) as u64) << (63 - k);
    }
    m
}

/// Coordinate of point i in base `base`, randomized by `scramble` with key (seed, dim).
/// `mask2` must be `base2_mask(seed, dim)` when base = 2 and scramble = permute.
#[inline]
pub fn scrambled_radical_inverse(base: u32, i: u64, scramble: Scramble, seed: u64, dim: u64, mask2: u64) -> f64 {
    match (scramble, base) {
        (Scramble::Permute, 2) => super::sobol::to_f64(i.reverse_bits() ^ mask2),
        (Scramble::Owen, 2) => super::sobol::to_f64(owen64(i.reverse_bits(), dimension_seed(seed, dim, 0x6861_6c74))),
        (Scramble::Permute, b) if b <= 4096 => blocked_radical_inverse(base, i, Some((seed, dim))),
        (Scramble::Permute, _) => permuted_radical_inverse(base, i, seed, dim),
        (Scramble::Owen, _) => owen_radical_inverse(base, i, dimension_seed(seed, dim, 0x6861_6c74)),
        (_, b) if b <= 4096 => blocked_radical_inverse(base, i, None),
        _ => radical_inverse(base, i),
    }
}

/// The Halton point i, dimension j (< 10,000).
pub fn sample(i: u64, j: usize, scramble: Scramble, seed: u64) -> Result<f64> {
    let base = prime(j).ok_or_else(|| Error::range("d", j + 1, format!("1..={PRIME_COUNT} for halton (the prime table)")))?;
    let mask = if base == 2 && scramble == Scramble::Permute { base2_mask(seed, j as u64) } else { 0 };
    Ok(scrambled_radical_inverse(base, i, scramble, seed, j as u64, mask))
}

/// Fills column `j` (base `base`, key dimension `dim`) of a row-major array with indices
/// start.. .
pub(crate) fn fill_radical_column(out: &mut [f64], d: usize, j: usize, start: u64, base: u32, scramble: Scramble, seed: u64, dim: u64) {
    let mask2 = if base == 2 && scramble == Scramble::Permute { base2_mask(seed, dim) } else { 0 };
    let tabulate = base > 2 && base <= 4096 && matches!(scramble, Scramble::None | Scramble::Permute);
    if tabulate {
        let perms = (scramble == Scramble::Permute).then(|| DigitPermutations::new(base, seed, dim));
        let table = RadicalInverseTable::new(base, perms.as_ref());
        fill_column(out, d, j, start, |first, col| {
            for r in 0..col.len() {
                col.set(r, table.eval(first + r as u64));
            }
        });
    } else {
        fill_column(out, d, j, start, |first, col| {
            for r in 0..col.len() {
                col.set(r, scrambled_radical_inverse(base, first + r as u64, scramble, seed, dim, mask2));
            }
        });
    }
}

pub(crate) fn run(req: &GenerateRequest) -> Result<PointSet> {
    let scramble = scramble_option(req, Scramble::Permute, SCRAMBLES)?;
    count(req.n)?;
    let mut data = allocate(req.n, req.d, req.memory_limit)?;
    for j in 0..req.d {
        let base = prime(j).ok_or_else(|| Error::range("d", req.d, format!("1..={PRIME_COUNT}")))?;
        fill_radical_column(&mut data, req.d, j, req.start, base, scramble, req.seed, j as u64);
    }
    Ok(PointSet { n: req.n as usize, d: req.d, data })
}

#[cfg(test)]
mod tests {
    use super::*;
    #[test]
    fn bulk_equals_random_access() {
        for &scr in SCRAMBLES {
            let mut req = GenerateRequest::new("halton", 3000, 6).seed(3);
            req.options.set("scramble", crate::Value::Str(scr.name().into()));
            req.start = 17;
            let p = run(&req).unwrap();
            for i in (0..3000).step_by(7) {
                for j in 0..6 {
                    let e = sample(17 + i as u64, j, scr, 3).unwrap();
                    assert_eq!(p.row(i)[j], e, "{scr:?} i={i} j={j}");
                }
            }
        }
    }
    #[test]
    fn base2_permute_mask_is_the_digit_permutation() {
        for i in [0u64, 1, 5, 77, 1 << 40] {
            let a = scrambled_radical_inverse(2, i, Scramble::Permute, 9, 0, base2_mask(9, 0));
            let e = permuted_radical_inverse(2, i, 9, 0);
            assert!((a - e).abs() < 1e-15, "{i}: {a} {e}");
        }
    }
}
