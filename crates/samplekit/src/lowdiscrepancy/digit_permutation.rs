//! Random digit permutations for scrambled radical inverses (Faure & Tezuka 2002; pbrt-v4
//! §8.6.2, "Random digit permutations").
//!
//! Digit position k of dimension j in base b is permuted by πⱼₖ, a pseudo-random permutation
//! of 0..b chosen by a hash of (seed, j, k). The permutation is a pure function evaluated by
//! [`crate::math::permutation::permute`]; [`DigitPermutations`] caches the tables for one
//! dimension when many points are generated.

use crate::math::hash::hash4;
use crate::math::permutation::permute;

/// The number of base-b digits needed so that the last one weighs less than 2^-53:
/// ⌈53 / log₂ b⌉ (53 for b = 2, 34 for b = 3, 4 for b ≈ 10^5).
pub fn digits_for_f64(base: u32) -> u32 {
    let mut k = 0;
    let mut w = 1.0f64;
    while w >= 1.0 / (1u64 << 53) as f64 {
        w /= base as f64;
        k += 1;
    }
    k
}

/// The permuted digit π(digit) for digit position `pos` of dimension `dim` in `base`.
#[inline]
pub fn permuted_digit(base: u32, seed: u64, dim: u64, pos: u32, digit: u32) -> u32 {
    permute(
        digit as u64,
        base as u64,
        hash4(seed, dim, pos as u64, 0x6469_6769_7473),
    ) as u32
}

/// Cached permutation tables of one dimension: `ndigits` permutations of 0..base.
#[derive(Debug, Clone)]
pub struct DigitPermutations {
    /// The base.
    pub base: u32,
    /// The number of digits permuted.
    pub ndigits: u32,
    table: Vec<u32>,
}

impl DigitPermutations {
    /// Tables for `base`, digit positions 0..digits_for_f64(base), chosen by (seed, dim).
    pub fn new(base: u32, seed: u64, dim: u64) -> Self {
        let ndigits = digits_for_f64(base);
        let mut table = Vec::with_capacity((ndigits * base) as usize);
        for pos in 0..ndigits {
            for d in 0..base {
                table.push(permuted_digit(base, seed, dim, pos, d));
            }
        }
        DigitPermutations {
            base,
            ndigits,
            table,
        }
    }

    /// π_pos(digit).
    #[inline]
    pub fn apply(&self, pos: u32, digit: u32) -> u32 {
        self.table[(pos * self.base + digit) as usize]
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    #[test]
    fn digit_counts() {
        assert_eq!(digits_for_f64(2), 54);
        assert_eq!(digits_for_f64(3), 34);
        assert_eq!(digits_for_f64(104_729), 4);
    }
    #[test]
    fn tables_are_permutations_matching_the_pure_function() {
        let p = DigitPermutations::new(7, 3, 5);
        for pos in 0..p.ndigits {
            let mut v: Vec<u32> = (0..7).map(|d| p.apply(pos, d)).collect();
            assert_eq!(p.apply(pos, 3), permuted_digit(7, 3, 5, pos, 3));
            v.sort();
            assert_eq!(v, (0..7).collect::<Vec<_>>());
        }
    }
}
