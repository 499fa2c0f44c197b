//! The radical inverse Φ_b(i) = Σₖ aₖ b^-(k+1) for i = Σₖ aₖ bᵏ (van der Corput 1935 for
//! b = 2; Halton 1960 for the prime bases), its inverse, the digit-permuted and the Owen-
//! scrambled versions, and a table-driven evaluator for bulk generation.
//!
//! Fast paths: base 2 is a bit reversal (no division); other bases use precomputed tables of
//! the contribution of a block of k digits (bᵏ ≤ 4096 entries), so one integer division
//! handles k digits; digits of 32-bit remainders are divided by reciprocal multiplication.

use super::digit_permutation::{digits_for_f64, permuted_digit, DigitPermutations};
use crate::math::hash::hash2;
use crate::math::permutation::permute;

const ONE_MINUS_EPS: f64 = 1.0 - f64::EPSILON / 2.0;

/// Φ_b(i) by the definition: the digits of i in base b mirrored about the radix point.
/// Exact to the rounding of the final product (the reversed digits are accumulated as an
/// integer, then scaled once).
pub fn radical_inverse(base: u32, mut i: u64) -> f64 {
    if base == 2 {
        return (i.reverse_bits() >> 11) as f64 * (1.0 / (1u64 << 53) as f64);
    }
    // reversed < b^k with b^(k-1) <= i < 2^64, so both stay below 2^96 for any u32 base; the
    // quotient is correctly rounded whenever both are below 2^53.
    let b = base as u128;
    let mut reversed: u128 = 0;
    let mut power: u128 = 1;
    while i > 0 {
        let digit = (i % base as u64) as u128;
        i /= base as u64;
        reversed = reversed * b + digit;
        power *= b;
    }
    (reversed as f64 / power as f64).min(ONE_MINUS_EPS)
}

/// The inverse of the radical inverse on `ndigits` digits: given the integer whose base-b
/// digits are those of Φ_b(i)·b^ndigits, returns i. `inverse_radical_inverse(b,
/// ⌊Φ_b(i)·b^n⌋, n) = i` for i < b^n.
pub fn inverse_radical_inverse(base: u32, mut reversed: u64, ndigits: u32) -> u64 {
    let mut index = 0u64;
    for _ in 0..ndigits {
        let digit = reversed % base as u64;
        reversed /= base as u64;
        index = index.wrapping_mul(base as u64).wrapping_add(digit);
    }
    index
}

/// Φ_b(i) with digit position k permuted by the random permutation π_{dim,k}, for every
/// digit position down to 2^-53 (leading zeros included, so the result is uniformly
/// distributed in each elementary interval, not only the nonzero digits).
pub fn permuted_radical_inverse(base: u32, i: u64, seed: u64, dim: u64) -> f64 {
    let ndigits = digits_for_f64(base);
    let inv = 1.0 / base as f64;
    let mut scale = inv;
    let mut value = 0.0;
    let mut rest = i;
    for pos in 0..ndigits {
        let digit = (rest % base as u64) as u32;
        rest /= base as u64;
        value += permuted_digit(base, seed, dim, pos, digit) as f64 * scale;
        scale *= inv;
    }
    value.min(ONE_MINUS_EPS)
}

/// Owen-scrambled Φ_b(i): digit k is permuted by a random permutation of 0..b chosen by a
/// hash of the seed and the k digits before it (the digits above it in the fraction),
/// down to 2^-53 (Owen 1995, "Randomly permuted (t,m,s)-nets and (t,s)-sequences").
pub fn owen_radical_inverse(base: u32, i: u64, seed: u64) -> f64 {
    let ndigits = digits_for_f64(base);
    let inv = 1.0 / base as f64;
    let mut scale = inv;
    let mut value = 0.0;
    let mut rest = i;
    let mut prefix = hash2(seed, 0x6f77_656e);
    for _ in 0..ndigits {
        let digit = rest % base as u64;
        rest /= base as u64;
        value += permute(digit, base as u64, prefix) as f64 * scale;
        prefix = hash2(prefix, digit);
        scale *= inv;
    }
    value.min(ONE_MINUS_EPS)
}

/// Digits per table block for `base`: the largest k ≥ 1 with b^k ≤ 4096. A fixed function of
/// the base, so bulk (tabulated) and random-access evaluation give the same bits.
pub fn block_digits(base: u32) -> u32 {
    let mut k = 1u32;
    let mut block = base as u64;
    while block * base as u64 <= 4096 {
        block *= base as u64;
        k += 1;
    }
    k
}

/// The contribution of block j holding the k digits of c: Σ_q π_(jk+q)(digit_q(c)) b^-(q+1),
/// with π the identity when `perm` is None and digit positions past `ndigits` counted as 0.
#[inline]
fn block_value(
    base: u32,
    k: u32,
    j: u32,
    c: u64,
    ndigits: u32,
    perm: &impl Fn(u32, u32) -> u32,
    permuted: bool,
) -> f64 {
    let inv = 1.0 / base as f64;
    let mut rest = c;
    let mut scale = inv;
    let mut v = 0.0;
    for q in 0..k {
        let digit = (rest % base as u64) as u32;
        rest /= base as u64;
        let pos = j * k + q;
        let d = if !permuted {
            digit
        } else if pos < ndigits {
            perm(pos, digit)
        } else {
            0
        };
        v += d as f64 * scale;
        scale *= inv;
    }
    v
}

fn block_layout(base: u32, permuted: bool) -> (u32, u64, u32) {
    let k = block_digits(base);
    let block = (base as u64).pow(k);
    let nblocks = if permuted {
        digits_for_f64(base).div_ceil(k)
    } else {
        // enough blocks for every digit of a u64 index
        let mut x = u64::MAX;
        let mut nb = 0u32;
        while x > 0 {
            x /= block;
            nb += 1;
        }
        nb
    };
    (k, block, nblocks)
}

/// Φ_b(i), digit-permuted by π_(seed,dim) when `perm` is given, evaluated block by block
/// exactly as [`RadicalInverseTable::eval`] does (same bits), without a table.
pub fn blocked_radical_inverse(base: u32, mut i: u64, perm: Option<(u64, u64)>) -> f64 {
    let permuted = perm.is_some();
    let (k, block, nblocks) = block_layout(base, permuted);
    let ndigits = digits_for_f64(base);
    let (seed, dim) = perm.unwrap_or((0, 0));
    let pd = |pos: u32, digit: u32| permuted_digit(base, seed, dim, pos, digit);
    let inv_block = 1.0 / block as f64;
    let mut chunks = [0u64; 64];
    let mut n = 0usize;
    while i > 0 && n < nblocks as usize {
        chunks[n] = i % block;
        i /= block;
        n += 1;
    }
    let mut v = 0.0;
    for j in (n..nblocks as usize).rev() {
        v = v * inv_block + block_value(base, k, j as u32, 0, ndigits, &pd, permuted);
    }
    for j in (0..n).rev() {
        v = v * inv_block + block_value(base, k, j as u32, chunks[j], ndigits, &pd, permuted);
    }
    v.min(ONE_MINUS_EPS)
}

/// A table-driven evaluator of Φ_b (optionally digit-permuted) for bulk generation.
///
/// The digits are taken k = [`block_digits`]`(b)` at a time (c = bᵏ ≤ 4096 entries per
/// block); block j contributes `table[j][chunk] · c^-j`, combined Horner-style from the most
/// significant block down. For permuted digits, blocks past the index's last nonzero digit
/// still contribute their permuted zeros, summed once into `tail`. Gives the same bits as
/// [`blocked_radical_inverse`].
#[derive(Debug, Clone)]
pub struct RadicalInverseTable {
    block: u64,
    /// ⌊2^64 / block⌋ + 1: q·block ≤ x needs at most one correction of ⌊x·magic / 2^64⌋.
    magic: u64,
    /// The value of chunk c in block j at `tables[j·block + c]` (one flat array, so a lookup is
    /// one load).
    tables: Vec<f64>,
    nblocks: usize,
    /// (block^j, its magic) for j = 1..=nblocks, (0, 0) once block^j exceeds a u64: every
    /// ⌊i / block^j⌋ straight from i, so the chunks of an index do not wait on each other.
    powers: Vec<(u64, u64)>,
    /// tail[j] = value of blocks j.. all zero, Horner-combined
    tail: Vec<f64>,
    inv_block: f64,
}

impl RadicalInverseTable {
    /// A table for Φ_b, or for the permuted Φ_b when `perms` is given.
    pub fn new(base: u32, perms: Option<&DigitPermutations>) -> Self {
        let permuted = perms.is_some();
        let (k, block, nblocks) = block_layout(base, permuted);
        assert!(
            nblocks <= 16,
            "base {base}: {nblocks} blocks exceed horner_from's 16"
        );
        let ndigits = digits_for_f64(base);
        let pd = |pos: u32, digit: u32| perms.map_or(digit, |p| p.apply(pos, digit));
        let tables: Vec<Vec<f64>> = (0..nblocks)
            .map(|j| {
                (0..block)
                    .map(|c| block_value(base, k, j, c, ndigits, &pd, permuted))
                    .collect()
            })
            .collect();
        let inv_block = 1.0 / block as f64;
        let mut tail = vec![0.0; nblocks as usize + 1];
        for j in (0..nblocks as usize).rev() {
            tail[j] = tail[j + 1] * inv_block + tables[j][0];
        }
        RadicalInverseTable {
            block,
            magic: (u64::MAX / block).wrapping_add(1),
            tables: tables.concat(),
            nblocks: nblocks as usize,
            powers: (1..=nblocks)
                .map(|j| match block.checked_pow(j) {
                    Some(p) => (p, (u64::MAX / p).wrapping_add(1)),
                    None => (0, 0),
                })
                .collect(),
            tail,
            inv_block,
        }
    }

    /// Horner evaluation of the blocks j0.. holding the base-c digits of q.
    #[inline(always)]
    fn horner_from(&self, j0: usize, mut q: u64) -> f64 {
        // the table entries first (independent loads), then the Horner chain; a block holds
        // at least 6 bits (block ≥ 65 unless the base is smaller), so 11 blocks cover a u64
        let mut entries = [0.0f64; 16];
        let mut n = j0;
        let block = self.block as usize;
        while q > 0 && n < self.nblocks.min(16) {
            let next = self.div(q);
            entries[n] = self.tables[n * block + (q - next * self.block) as usize];
            q = next;
            n += 1;
        }
        let mut v = self.tail[n];
        for &e in entries[j0..n].iter().rev() {
            v = v * self.inv_block + e;
        }
        v
    }

    /// q / block without a division instruction: the multiply-high estimate is q/block or one
    /// more (its error is below q/2^64 < 1), corrected by one comparison.
    #[inline]
    fn div(&self, q: u64) -> u64 {
        let est = ((q as u128 * self.magic as u128) >> 64) as u64;
        if est as u128 * self.block as u128 > q as u128 {
            est - 1
        } else {
            est
        }
    }

    /// Φ_b(i) (permuted if the table was built with permutations).
    #[inline]
    pub fn eval(&self, i: u64) -> f64 {
        self.horner_from(0, i).min(ONE_MINUS_EPS)
    }

    /// The number of blocks that hold every index up to `max_index` (at least 1), for
    /// [`Self::eval_blocks`].
    pub fn blocks_for(&self, max_index: u64) -> usize {
        let mut n = 1;
        let mut q = max_index / self.block;
        while q > 0 && n < self.nblocks {
            q /= self.block;
            n += 1;
        }
        n
    }

    /// [`Self::eval`] for i up to the index `blocks` came from ([`Self::blocks_for`]), always
    /// through that many blocks: a loop of fixed length, so nothing mispredicts. The same bits
    /// as `eval` — a block of zero digits continues the Horner chain exactly as `tail` was
    /// built.
    #[inline(always)]
    pub fn eval_blocks(&self, i: u64, blocks: usize) -> f64 {
        debug_assert!(
            blocks >= self.blocks_for(i),
            "index {i} needs more than {blocks} blocks"
        );
        // unrolled for the usual counts, so the entries stay in registers
        match blocks.min(self.nblocks) {
            1 => self.eval_n::<1>(i),
            2 => self.eval_n::<2>(i),
            3 => self.eval_n::<3>(i),
            4 => self.eval_n::<4>(i),
            5 => self.eval_n::<5>(i),
            6 => self.eval_n::<6>(i),
            _ => self.eval(i),
        }
    }

    /// [`Self::eval_blocks`] of each index `indices` yields, `f(k, value)` for the k-th: the
    /// block count matched once for all of them, so the loop over the indices is tight (the
    /// independent lookups of successive indices overlap).
    #[inline(always)]
    pub fn eval_blocks_each(
        &self,
        blocks: usize,
        indices: impl Iterator<Item = u64>,
        mut f: impl FnMut(usize, f64),
    ) {
        macro_rules! each {
            ($n:literal) => {
                for (k, i) in indices.enumerate() {
                    f(k, self.eval_n::<$n>(i))
                }
            };
        }
        match blocks.min(self.nblocks) {
            1 => each!(1),
            2 => each!(2),
            3 => each!(3),
            4 => each!(4),
            5 => each!(5),
            6 => each!(6),
            _ => {
                for (k, i) in indices.enumerate() {
                    f(k, self.eval(i))
                }
            }
        }
    }

    /// [`Self::eval_blocks`] through exactly N blocks (N ≤ nblocks).
    #[inline(always)]
    fn eval_n<const N: usize>(&self, i: u64) -> f64 {
        let block = self.block as usize;
        let powers: &[(u64, u64); N] = self.powers[..N].try_into().expect("N blocks");
        let mut entries = [0.0f64; N];
        let mut q = i;
        for (j, e) in entries.iter_mut().enumerate() {
            // ⌊i / block^(j+1)⌋ from i itself (see `div`), not from the previous quotient
            let (p, magic) = powers[j];
            let next = if p == 0 {
                0
            } else {
                let est = ((i as u128 * magic as u128) >> 64) as u64;
                est - (est as u128 * p as u128 > i as u128) as u64
            };
            *e = self.tables[j * block + (q - next * self.block) as usize];
            q = next;
        }
        let mut v = self.tail[N];
        for &e in entries.iter().rev() {
            v = v * self.inv_block + e;
        }
        v.min(ONE_MINUS_EPS)
    }

    /// Φ_b(first + r) into out\[r\], with the same bits as [`Self::eval`]: the blocks above the
    /// lowest are evaluated once per bᵏ consecutive indices, so each value costs one lookup,
    /// one multiply and one add.
    pub fn fill(&self, first: u64, out: &mut [f64]) {
        let t0 = &self.tables[..self.block as usize];
        let mut q = first / self.block;
        let mut c = (first - q * self.block) as usize;
        let mut h = self.horner_from(1, q);
        let mut r = 0;
        while r < out.len() {
            let len = (self.block as usize - c).min(out.len() - r);
            for (v, &t) in out[r..r + len].iter_mut().zip(&t0[c..c + len]) {
                *v = (h * self.inv_block + t).min(ONE_MINUS_EPS);
            }
            r += len;
            c = 0;
            q += 1;
            h = self.horner_from(1, q);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fixed_block_evaluation_equals_eval() {
        for base in [3u32, 5, 7, 67, 4093] {
            for perms in [None, Some(DigitPermutations::new(base, 9, 4))] {
                let t = RadicalInverseTable::new(base, perms.as_ref());
                for max in [0u64, 1, 5000, 1 << 25, u64::MAX] {
                    let nb = t.blocks_for(max);
                    // small indices, then evenly spread ones up to max itself
                    let probes = (0..50u64.min(max + 1)).chain((1..=200).map(|k| max / 200 * k));
                    for i in probes.chain([max]) {
                        assert_eq!(t.eval_blocks(i, nb).to_bits(), t.eval(i).to_bits(), "{i}");
                    }
                }
            }
        }
    }

    #[test]
    fn table_division_is_exact() {
        for base in [3u32, 5, 7, 11, 101, 4093] {
            let t = RadicalInverseTable::new(base, None);
            for q in [
                0u64,
                1,
                2,
                t.block - 1,
                t.block,
                t.block + 1,
                12345678901234,
                u64::MAX - 1,
                u64::MAX,
            ] {
                assert_eq!(t.div(q), q / t.block, "base {base} q {q}");
            }
            for k in 0..1000u64 {
                let q = k.wrapping_mul(0x9e37_79b9_7f4a_7c15);
                assert_eq!(t.div(q), q / t.block);
            }
        }
    }
    #[test]
    fn van_der_corput_closed_form() {
        // Φ₂(1)=1/2, Φ₂(2)=1/4, Φ₂(3)=3/4, Φ₂(6)=3/8; Φ₃(1)=1/3, Φ₃(5)=7/9 (5 = 12₃).
        assert_eq!(radical_inverse(2, 0), 0.0);
        assert_eq!(radical_inverse(2, 1), 0.5);
        assert_eq!(radical_inverse(2, 2), 0.25);
        assert_eq!(radical_inverse(2, 3), 0.75);
        assert_eq!(radical_inverse(2, 6), 0.375);
        assert!((radical_inverse(3, 1) - 1.0 / 3.0).abs() < 1e-16);
        assert!((radical_inverse(3, 5) - 7.0 / 9.0).abs() < 1e-16);
        // Φ_b(b^k) = b^-(k+1)
        for b in [2u32, 3, 5, 7, 104_729] {
            let mut p = 1u64;
            for k in 0..(40 / (32 - b.leading_zeros())) {
                let expect = 1.0 / (p as f64 * b as f64);
                assert!(
                    (radical_inverse(b, p) - expect).abs() <= 1e-15 * expect,
                    "b={b} k={k}"
                );
                p *= b as u64;
            }
        }
    }
    #[test]
    fn inverse_undoes_the_radical_inverse() {
        for b in [2u32, 3, 5, 13] {
            let n = 6;
            let bn = (b as u64).pow(n);
            for i in (0..bn).step_by(7) {
                let r = (radical_inverse(b, i) * bn as f64).round() as u64;
                assert_eq!(inverse_radical_inverse(b, r, n), i);
            }
        }
    }
    #[test]
    fn table_matches_definition() {
        for b in [3u32, 5, 7, 11, 97, 7919] {
            // The table and the blocked random-access function agree bit for bit; both agree
            // with the definition to a few ulps.
            let t = RadicalInverseTable::new(b, None);
            for i in (0..100_000u64).step_by(37).chain([u64::MAX, u64::MAX / 3]) {
                let a = t.eval(i);
                assert_eq!(a, blocked_radical_inverse(b, i, None));
                let e = radical_inverse(b, i);
                assert!((a - e).abs() <= 1e-15, "b={b} i={i} {a} {e}");
            }
            let mut buf = vec![0.0; 20_000];
            t.fill(123_456, &mut buf);
            for (r, &v) in buf.iter().enumerate() {
                assert_eq!(v, t.eval(123_456 + r as u64));
            }
            let p = DigitPermutations::new(b, 42, 1);
            let t = RadicalInverseTable::new(b, Some(&p));
            for i in (0..100_000u64).step_by(41) {
                let a = t.eval(i);
                assert_eq!(a, blocked_radical_inverse(b, i, Some((42, 1))));
                let e = permuted_radical_inverse(b, i, 42, 1);
                assert!((a - e).abs() <= 1e-15, "perm b={b} i={i} {a} {e}");
            }
        }
    }
    #[test]
    fn scrambled_inverses_stratify_base_b() {
        // The first b^2 values of a permuted or Owen-scrambled Φ_b fall one per interval
        // [k/b^2, (k+1)/b^2).
        for b in [3u32, 5] {
            let n = (b * b) as usize;
            for f in [
                &(|i| permuted_radical_inverse(b, i, 9, 2)) as &dyn Fn(u64) -> f64,
                &(|i| owen_radical_inverse(b, i, 9)),
            ] {
                let mut seen = vec![false; n];
                for i in 0..n as u64 {
                    let k = (f(i) * n as f64) as usize;
                    assert!(!seen[k]);
                    seen[k] = true;
                }
            }
        }
    }
}
