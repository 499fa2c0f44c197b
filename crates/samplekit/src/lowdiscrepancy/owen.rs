//! Base-2 scramblers of a fixed-point coordinate: digital shift, hash-based nested uniform
//! (Owen) scrambling, and exact per-bit Owen scrambling.
//!
//! Owen scrambling of a base-2 fraction x = 0.b₁b₂b₃… flips bit bₖ by a random function of
//! (b₁ … bₖ₋₁). With the bits of x held most significant first in a machine word, "depends
//! only on higher bits" becomes, after a bit reversal, "depends only on lower bits", which is
//! exactly what the operations x+c, x·odd and x ⊕ (x·even) guarantee (Laine & Karras 2011,
//! "Stratified sampling for stochastic transparency"; Burley 2020, "Practical Hash-based Owen
//! Scrambling", JCGT 9(4)). The per-round constants here are our own choice.

use crate::math::hash::{hash3, mix64};

/// A Laine–Karras-style permutation of 32-bit words in which output bit k depends only on
/// input bits 0..=k. Seeded; bijective.
#[inline]
pub fn lk_permute32(mut x: u32, seed: u32) -> u32 {
    x = x.wrapping_add(seed);
    x ^= x.wrapping_mul(0x6c50_b47c);
    x = x.wrapping_mul((seed >> 15) | 1);
    x ^= x.wrapping_mul(0xb82f_1e52);
    x ^= x.wrapping_mul(0xc7af_e638);
    x ^= x.wrapping_mul(0x8d22_f6e6);
    x
}

/// The 64-bit counterpart of [`lk_permute32`].
#[inline]
pub fn lk_permute64(mut x: u64, seed: u64) -> u64 {
    x = x.wrapping_add(seed);
    x ^= x.wrapping_mul(0x6c50_b47c_e3a1_9d2e);
    x = x.wrapping_mul((seed >> 31) | 1);
    x ^= x.wrapping_mul(0xb82f_1e52_5f4b_7a90);
    x ^= x.wrapping_mul(0xc7af_e638_d1a3_0c4c);
    x ^= x.wrapping_mul(0x8d22_f6e6_a9b1_54f8);
    x
}

/// Hash-based nested uniform scrambling of a 32-bit fraction (most significant bit first):
/// `reverse(lk(reverse(x)))`. Maps every elementary interval [k/2^m, (k+1)/2^m) onto another
/// one, so (t,m,s)-net properties are kept.
#[inline]
pub fn owen32(x: u32, seed: u32) -> u32 {
    lk_permute32(x.reverse_bits(), seed).reverse_bits()
}

/// Hash-based nested uniform scrambling of a 64-bit fraction.
#[inline]
pub fn owen64(x: u64, seed: u64) -> u64 {
    lk_permute64(x.reverse_bits(), seed).reverse_bits()
}

/// Exact Owen scrambling of the top `bits` bits of a 64-bit fraction: bit t (t = 0 the most
/// significant) is flipped by an independent hash of (seed, t, the t bits above it). Costs one
/// hash per bit; bits below `bits` are left as they are.
#[inline]
pub fn owen_exact64(x: u64, seed: u64, bits: u32) -> u64 {
    let mut out = x;
    for t in 0..bits.min(64) {
        let prefix = if t == 0 { 0 } else { x >> (64 - t) };
        let flip = hash3(seed, t as u64, prefix) >> 63;
        out ^= flip << (63 - t);
    }
    out
}

/// Exact Owen scrambling of a 32-bit fraction: the bit at position p (from the least
/// significant, p = 31 − t) is flipped by the top bit of a 32-bit hash of the bits above it,
/// `x >> (p + 1)`, xor a key of its own, k_p = key + (p + 1)·⌊2^32/φ⌋ with key from `seed`.
/// The hash is Wellons' `lowbias32` (xorshift–multiply rounds, bijective; "Hash function
/// prospector", 2018). The 32 bits are independent work: with AVX-512 they are hashed in
/// two vectors of 16 lanes, and the flips gathered from the lanes' sign bits.
#[inline]
pub fn owen_exact32(x: u32, seed: u64) -> u32 {
    owen_exact32_n::<1, 0, 32>([x], [seed])[0]
}

/// [`owen_exact32`] of two fractions with their own seeds, in one call.
#[inline]
pub fn owen_exact32_pair(x: [u32; 2], seeds: [u64; 2]) -> [u32; 2] {
    owen_exact32_n::<2, 0, 32>(x, seeds)
}

/// The top 24 bits of [`owen_exact32_pair`] (the low 8 bits as given): what an f32 in [0, 1)
/// keeps, for a quarter less work.
#[inline]
pub fn owen_exact32_pair_top24(x: [u32; 2], seeds: [u64; 2]) -> [u32; 2] {
    owen_exact32_n::<2, 8, 32>(x, seeds)
}

/// The top 24 bits of [`owen_exact32`] (the low 8 bits as given).
#[inline]
pub fn owen_exact32_top24(x: u32, seed: u64) -> u32 {
    owen_exact32_n::<1, 8, 32>([x], [seed])[0]
}

/// The exact Owen scrambling of the top 24 bits of a fraction ([`owen_exact32_top24`]) with
/// the flips of its top 8 positions tabulated: they depend on the top 8 bits alone (the
/// first 8 levels of the Owen tree, 255 nodes), so a 256-entry table of one seed's flips
/// replaces 8 of the 24 hashes per value. Built once per seed (2,048 hashes).
#[derive(Clone, Debug)]
pub struct OwenExactTop24 {
    seed: u64,
    top: Box<[u8; 256]>,
}

impl OwenExactTop24 {
    /// The scrambling of `seed` (the same as [`owen_exact32_top24`] with that seed).
    pub fn new(seed: u64) -> OwenExactTop24 {
        let mut top = Box::new([0u8; 256]);
        for (t, f) in top.iter_mut().enumerate() {
            let x = (t as u32) << 24;
            *f = ((owen_exact32(x, seed) ^ x) >> 24) as u8;
        }
        OwenExactTop24 { seed, top }
    }

    /// Two fractions with their own scramblings: [`owen_exact32_pair_top24`] of `x` with the
    /// two seeds.
    #[inline]
    pub fn pair(s: [&OwenExactTop24; 2], x: [u32; 2]) -> [u32; 2] {
        let seeds = [s[0].seed, s[1].seed];
        #[cfg(target_arch = "x86_64")]
        if crate::simd::avx512() {
            // all 32 positions in two vectors: the table saves nothing there
            return owen_exact32_pair_top24(x, seeds);
        }
        let mid = owen_exact32_n::<2, 8, 24>(x, seeds);
        [0, 1].map(|c| mid[c] ^ (s[c].top[(x[c] >> 24) as usize] as u32) << 24)
    }
}

/// Positions LOW..HIGH of [`owen_exact32`] for N fractions, the others as given: 0..32 (all
/// of them), 8..32 or 8..24, the ranges with a dispatched lanes body (any other is computed as
/// 8..24 off the portable level, so callers keep to these three).
#[inline(always)]
fn owen_exact32_n<const N: usize, const LOW: u32, const HIGH: u32>(
    x: [u32; N],
    seeds: [u64; N],
) -> [u32; N] {
    let keys = seeds.map(|s| (s ^ (s >> 32)) as u32);
    #[cfg(target_arch = "x86_64")]
    if crate::simd::avx512() {
        // SAFETY: avx512() holds only when every feature of the AVX-512 level was detected.
        let all = unsafe { crate::simd::x86::owen::owen_exact32(x, keys) };
        let mask = (u32::MAX >> (32 - (HIGH - LOW))) << LOW;
        return std::array::from_fn(|c| all[c] & mask | x[c] & !mask);
    }
    #[cfg(target_arch = "x86_64")]
    if crate::simd::level() == crate::simd::Isa::Portable {
        // SAFETY: SSE2 is part of every x86-64 target's baseline (checked at compile time).
        const { assert!(cfg!(target_feature = "sse2")) };
        return unsafe { crate::simd::x86::owen::owen_exact32_sse2::<N, LOW, HIGH>(x, keys) };
    }
    match (LOW, HIGH) {
        (0, 32) => exact32_lanes(x, keys),
        (8, 32) => exact32_top24_lanes(x, keys),
        _ => exact32_mid16_lanes(x, keys),
    }
}

/// [`owen_exact32_scalar`] at positions LOW..HIGH of N fractions, written for the vector
/// units: the positions of a fraction are lanes (shifts below 32 only), the flips collected
/// from the lanes' top bits.
#[inline(always)]
fn exact32_positions<const N: usize, const LOW: u32, const HIGH: u32>(
    x: [u32; N],
    keys: [u32; N],
) -> [u32; N] {
    let mut out = x;
    for c in 0..N {
        let mut flips = 0u32;
        for p in LOW..HIGH {
            let above = (x[c] >> p) >> 1;
            let k = keys[c].wrapping_add((p + 1).wrapping_mul(BIT_KEY_STEP));
            flips |= (lowbias32(above ^ k) >> 31) << p;
        }
        out[c] ^= flips;
    }
    out
}

#[inline(always)]
fn exact32_body<const N: usize>(x: [u32; N], keys: [u32; N]) -> [u32; N] {
    exact32_positions::<N, 0, 32>(x, keys)
}

#[inline(always)]
fn exact32_top24_body<const N: usize>(x: [u32; N], keys: [u32; N]) -> [u32; N] {
    exact32_positions::<N, 8, 32>(x, keys)
}

#[inline(always)]
fn exact32_mid16_body<const N: usize>(x: [u32; N], keys: [u32; N]) -> [u32; N] {
    exact32_positions::<N, 8, 24>(x, keys)
}

crate::simd::dispatch!(exact32_lanes, exact32_body, (x: [u32; N], keys: [u32; N]) -> [u32; N], [const N: usize]);
crate::simd::dispatch!(exact32_top24_lanes, exact32_top24_body, (x: [u32; N], keys: [u32; N]) -> [u32; N], [const N: usize]);
crate::simd::dispatch!(exact32_mid16_lanes, exact32_mid16_body, (x: [u32; N], keys: [u32; N]) -> [u32; N], [const N: usize]);

/// Wellons' lowbias32.
#[inline(always)]
pub(crate) fn lowbias32(mut v: u32) -> u32 {
    v ^= v >> 16;
    v = v.wrapping_mul(0x7feb_352d);
    v ^= v >> 15;
    v = v.wrapping_mul(0x846c_a68b);
    v ^ (v >> 16)
}

pub(crate) const BIT_KEY_STEP: u32 = 0x9e37_79b9;

/// The definition of [`owen_exact32`], one bit at a time (the tests' oracle).
#[cfg(test)]
fn owen_exact32_scalar(x: u32, key: u32) -> u32 {
    let mut flips = 0u32;
    for p in 0..32u32 {
        let above = x.checked_shr(p + 1).unwrap_or(0);
        let k = key.wrapping_add((p + 1).wrapping_mul(BIT_KEY_STEP));
        flips |= (lowbias32(above ^ k) >> 31) << p;
    }
    x ^ flips
}

/// A per-dimension seed for base-2 scrambling, derived from the user seed and dimension.
#[inline]
pub fn dimension_seed(seed: u64, dim: u64, salt: u64) -> u64 {
    mix64(hash3(seed, dim, salt))
}

#[cfg(test)]
mod tests {
    use super::*;
    /// Checks that every elementary interval of length 2^-m maps onto one of the same length:
    /// the top m bits of the output depend only on the top m bits of the input.
    fn check_nested(f: impl Fn(u32) -> u32) {
        for m in 1..=12u32 {
            let mut image = std::collections::HashMap::new();
            for trial in 0..2000u32 {
                let x = trial.wrapping_mul(0x9e37_79b9) ^ (trial << 7);
                let top = x >> (32 - m);
                let out_top = f(x) >> (32 - m);
                let prev = image.insert(top, out_top);
                assert!(prev.is_none() || prev == Some(out_top), "m={m}");
            }
            let outs: std::collections::HashSet<u32> = image.values().copied().collect();
            assert_eq!(
                outs.len(),
                image.len(),
                "not injective on intervals at m={m}"
            );
        }
    }
    #[test]
    fn exact32_kernels_equal_the_definition_on_every_level() {
        for level in crate::simd::available() {
            crate::simd::with_level(level, exact32_equals_the_definition);
        }
    }

    fn exact32_equals_the_definition() {
        let top = |v: u32| v & !0xff;
        for t in 0..20_000u64 {
            let x = (mix64(t) >> 7) as u32 ^ (t as u32) << 29;
            let seed = mix64(t ^ 0x5eed);
            let key = (seed ^ (seed >> 32)) as u32;
            let exact = owen_exact32_scalar(x, key);
            let level = crate::simd::level();
            assert_eq!(owen_exact32(x, seed), exact, "x {x:#x}, {level}");
            let t24 = owen_exact32_top24(x, seed);
            assert_eq!((top(t24), t24 & 0xff), (top(exact), x & 0xff), "{level}");
            let (y, seed1) = (!x.rotate_left(7), seed.rotate_left(13));
            let (s0, s1) = (OwenExactTop24::new(seed), OwenExactTop24::new(seed1));
            let pair = OwenExactTop24::pair([&s0, &s1], [x, y]);
            assert_eq!(
                pair,
                owen_exact32_pair_top24([x, y], [seed, seed1]),
                "{level}"
            );
        }
        for x in [0u32, 1, u32::MAX, 1 << 31] {
            assert_eq!(owen_exact32(x, 5), owen_exact32_scalar(x, 5));
            let want = [owen_exact32_scalar(x, 5), owen_exact32_scalar(!x, 9)];
            assert_eq!(owen_exact32_pair([x, !x], [5, 9 << 32]), want);
            let t24 = owen_exact32_pair_top24([x, !x], [5, 9 << 32]);
            assert_eq!(t24.map(top), want.map(top));
        }
    }
    #[test]
    fn owen32_is_nested() {
        check_nested(|x| owen32(x, 0x1234_5678));
        check_nested(|x| owen_exact32(x, 99));
        check_nested(|x| (owen64((x as u64) << 32, 77) >> 32) as u32);
    }
    #[test]
    fn first_bit_flips_half_the_time() {
        // Over seeds, the top bit of a scrambled 0 is a fair coin: 4096 trials, sd = 32.
        let ones = (0..4096u64)
            .filter(|&s| owen32(0, mix64(s) as u32) >> 31 == 1)
            .count() as f64;
        assert!((ones - 2048.0).abs() < 5.0 * 32.0, "{ones}");
        let ones = (0..4096u64)
            .filter(|&s| owen_exact32(0, s) >> 31 == 1)
            .count() as f64;
        assert!((ones - 2048.0).abs() < 5.0 * 32.0, "{ones}");
    }
}
