//! Owen scrambling of the radical inverse Φ_b in a prime base b by nested random affine digit
//! permutations, at f32 precision, with every digit computed independently of the others.
//!
//! Digit k of the fraction (k = 0 the most significant; it is digit k of the index i from the
//! bottom) becomes π_k(d_k) = (a·d_k + c) mod b, where 1 ≤ a < b and 0 ≤ c < b come from a
//! hash of (key_k, i mod b^k): the seed and dimension through key_k, the position k, and the
//! k digits above it in the fraction. K digits are kept, the fewest with b^K ≥ 2^24, and the
//! value is N / b^K with N = Σ_k π_k(d_k)·b^(K−1−k), rounded down to 24 bits.
//!
//! Why affine maps suffice: the variance of a scrambled net depends only on the joint law of
//! pairs of scrambled points (Owen 1997, "Monte Carlo variance of scrambled net quadrature",
//! SIAM J. Numer. Anal. 34(5)). Two indices that agree in their first k digits get the same
//! π_0 … π_k; at the first digit where they differ, (a·d + c, a·d′ + c) is a uniform pair of
//! distinct digits, because the affine maps of the field Z_b form a sharply 2-transitive group;
//! below it their permutations come from different prefixes, hence independent. That is the
//! law under Owen's uniform random permutations, so the variance results carry over (compare
//! Owen 2003, "Variance with alternative scramblings of digital nets", ACM TOMACS 13(4)).
//!
//! Unlike a chained hash (the permutation of digit k hashed from that of digit k − 1), the
//! prefix i mod b^k is known for every k at once, so all digits are independent work: the
//! AVX-512 kernel computes eight per vector, with exact f64 integer arithmetic (every quantity
//! is an integer below 2^53), and gives the bits of the scalar definition.

use crate::math::hash::hash3;

/// The most digits kept: base 2 needs 24 for 2^-24.
const MAX_DIGITS: usize = 24;

/// The mixer of (key_k ⊕ prefix): two multiply–xorshift rounds.
#[inline(always)]
fn mix(x: u64) -> u64 {
    let mut h = x.wrapping_mul(0xd6e8_feb8_6659_fd93);
    h ^= h >> 32;
    h = h.wrapping_mul(0x9e37_79b9_7f4a_7c15);
    h ^ (h >> 32)
}

/// The affine digit map drawn by hash `h`: a = 1 + ⌊lo32(h)·(b−1)/2^32⌋, c = ⌊hi32(h)·b/2^32⌋.
#[inline(always)]
fn affine(h: u64, b: u64) -> (u64, u64) {
    (
        1 + (((h & 0xffff_ffff) * (b - 1)) >> 32),
        ((h >> 32) * b) >> 32,
    )
}

/// One scrambled dimension: its base, digit count and per-digit keys, with the powers the
/// vector kernel reads.
#[derive(Clone, Debug)]
pub struct NestedAffine {
    base: u64,
    digits: usize,
    /// 2^24/b^K, rounded.
    to_24: f64,
    key: [u64; MAX_DIGITS],
    /// b^k for k = 0..=K (1.0 past K), and 1/b^k rounded.
    pow: [f64; MAX_DIGITS + 1],
    inv_pow: [f64; MAX_DIGITS + 1],
    /// b^(K−1−k) for k < K, 0 past K: the weight of digit k in N.
    weight: [f64; MAX_DIGITS],
    simd: bool,
}

impl NestedAffine {
    /// The scramble of base `base` (a prime, 2 ≤ b < 2^20) keyed by `seed`.
    pub fn new(base: u32, seed: u64) -> NestedAffine {
        assert!((2..1 << 20).contains(&base), "base {base} outside 2..2^20");
        let b = base as u64;
        let mut digits = 0usize;
        let mut scale = 1u64;
        while scale < 1 << 24 {
            scale *= b;
            digits += 1;
        }
        let mut s = NestedAffine {
            base: b,
            digits,
            to_24: 16_777_216.0 / scale as f64,
            key: [0; MAX_DIGITS],
            pow: [1.0; MAX_DIGITS + 1],
            inv_pow: [1.0; MAX_DIGITS + 1],
            weight: [0.0; MAX_DIGITS],
            simd: crate::simd::has_avx512(),
        };
        let mut p = 1u64;
        for k in 0..=digits {
            s.pow[k] = p as f64;
            s.inv_pow[k] = 1.0 / p as f64;
            if k < digits {
                s.key[k] = hash3(seed, k as u64, 0x6166_6669_6e65);
                s.weight[k] = (scale / p / b) as f64;
                p *= b;
            }
        }
        s
    }

    /// The scrambled Φ_b(i) as an f32 in [0, 1).
    #[inline]
    pub fn eval(&self, i: u64) -> f32 {
        #[cfg(target_arch = "x86_64")]
        if self.simd && i < 1 << 50 {
            // SAFETY: `simd` is set only when the kernel's features were detected.
            return self.finish(unsafe { self.numerator_avx512(i) });
        }
        self.finish(self.numerator(i) as f64)
    }

    /// ⌊N·2^24/b^K⌋·2^-24 (the product rounded once, then clamped below 1).
    #[inline(always)]
    fn finish(&self, n: f64) -> f32 {
        ((n * self.to_24) as i32).clamp(0, (1 << 24) - 1) as f32 * (1.0 / 16_777_216.0)
    }

    /// N = Σ_k π_k(d_k)·b^(K−1−k), the definition, in integers.
    pub fn numerator(&self, i: u64) -> u64 {
        let b = self.base;
        let (mut rest, mut prefix, mut pow, mut n) = (i, 0u64, 1u64, 0u64);
        for k in 0..self.digits {
            let d = rest % b;
            let (a, c) = affine(mix(prefix ^ self.key[k]), b);
            n += (a * d + c) % b * self.weight[k] as u64;
            prefix += d * pow;
            pow = pow.saturating_mul(b);
            rest /= b;
        }
        n
    }

    /// [`Self::numerator`] eight digits per vector, for i < 2^50: with x = i as f64,
    /// r_k = i mod b^k = x − b^k·⌊x/b^k⌋ (the quotient from the rounded reciprocal, see `rem`),
    /// d_k = (r_(k+1) − r_k)/b^k, and (a·d + c) mod b likewise; all exact integers below 2^53,
    /// so the sum is exact in any order.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx512f,avx512dq")]
    unsafe fn numerator_avx512(&self, i: u64) -> f64 {
        use std::arch::x86_64::*;
        // ⌊x/p⌋ as ⌊(x + ½)/p⌋: x + ½ is at least ½/p from every multiple of p, and for
        // x < 2^50 the fused x·(1/p) + ½·(1/p) errs by less, so the floor is exact
        #[target_feature(enable = "avx512f")]
        #[inline]
        unsafe fn rem(x: __m512d, pw: __m512d, inv: __m512d, half_inv: __m512d) -> __m512d {
            let q = _mm512_roundscale_pd::<0x09>(_mm512_fmadd_pd(x, inv, half_inv));
            _mm512_fnmadd_pd(q, pw, x)
        }
        let x = _mm512_set1_pd(i as f64);
        let bf = _mm512_set1_pd(self.base as f64);
        let inv_b = _mm512_set1_pd(1.0 / self.base as f64);
        let half_inv_b = _mm512_set1_pd(0.5 / self.base as f64);
        let half = _mm512_set1_pd(0.5);
        let b = _mm512_set1_epi64(self.base as i64);
        let b1 = _mm512_set1_epi64(self.base as i64 - 1);
        let one = _mm512_set1_epi64(1);
        let m1 = _mm512_set1_epi64(0xd6e8_feb8_6659_fd93u64 as i64);
        let m2 = _mm512_set1_epi64(0x9e37_79b9_7f4a_7c15u64 as i64);
        let mut acc = _mm512_setzero_pd();
        for v in (0..self.digits).step_by(8) {
            let pw = _mm512_loadu_pd(self.pow.as_ptr().add(v));
            let inv = _mm512_loadu_pd(self.inv_pow.as_ptr().add(v));
            let r0 = rem(x, pw, inv, _mm512_mul_pd(inv, half));
            let inv1 = _mm512_loadu_pd(self.inv_pow.as_ptr().add(v + 1));
            let pw1 = _mm512_loadu_pd(self.pow.as_ptr().add(v + 1));
            let r1 = rem(x, pw1, inv1, _mm512_mul_pd(inv1, half));
            let d = _mm512_roundscale_pd::<0x08>(_mm512_mul_pd(_mm512_sub_pd(r1, r0), inv));
            let key = _mm512_loadu_si512(self.key.as_ptr().add(v) as *const _);
            let mut h = _mm512_xor_si512(_mm512_cvtpd_epu64(r0), key);
            h = _mm512_mullo_epi64(h, m1);
            h = _mm512_xor_si512(h, _mm512_srli_epi64::<32>(h));
            h = _mm512_mullo_epi64(h, m2);
            h = _mm512_xor_si512(h, _mm512_srli_epi64::<32>(h));
            let a = _mm512_add_epi64(one, _mm512_srli_epi64::<32>(_mm512_mul_epu32(h, b1)));
            let c = _mm512_srli_epi64::<32>(_mm512_mul_epu32(_mm512_srli_epi64::<32>(h), b));
            let t = _mm512_fmadd_pd(_mm512_cvtepu64_pd(a), d, _mm512_cvtepu64_pd(c));
            let m = rem(t, bf, inv_b, half_inv_b);
            acc = _mm512_fmadd_pd(m, _mm512_loadu_pd(self.weight.as_ptr().add(v)), acc);
        }
        _mm512_reduce_add_pd(acc)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::hash::hash2;
    use crate::math::primes::prime;

    #[test]
    fn vector_kernel_equals_the_integer_definition() {
        for d in 0..40 {
            let base = prime(d).unwrap();
            let s = NestedAffine::new(base, hash2(7, d as u64));
            for t in 0..2000u64 {
                // small indices, and large ones up to 2^53 (the vector path takes i < 2^50)
                let i = if t < 1000 {
                    t
                } else {
                    hash2(t, 3) >> (11 + t % 40)
                };
                let i = if t % 7 == 0 {
                    (1 << 50) - 1 - (t >> 3)
                } else {
                    i
                };
                let exact = s.finish(s.numerator(i) as f64);
                assert_eq!(s.eval(i).to_bits(), exact.to_bits(), "base {base}, i {i}");
            }
        }
    }

    /// The first b^m indices fill every interval [j/b^m, (j+1)/b^m) once: the nested
    /// permutations map the m leading digits bijectively.
    #[test]
    fn leading_digits_are_permuted_bijectively() {
        for (base, m) in [(2u32, 12u32), (3, 7), (5, 5), (7, 4), (13, 3), (104_729, 1)] {
            let s = NestedAffine::new(base, 42);
            let n = (base as u64).pow(m);
            let mut seen = vec![false; n as usize];
            for i in 0..n {
                let v = s.numerator(i) as f64 / (base as f64).powi(s.digits as i32);
                let cell = (v * n as f64) as usize;
                assert!(!seen[cell], "base {base}: cell {cell} twice");
                seen[cell] = true;
                assert!((0.0..1.0).contains(&s.eval(i)));
            }
        }
    }

    /// Over seeds, a fixed index lands uniformly: its first digit is uniform on 0..b
    /// (chi-square with b − 1 degrees of freedom, below its 0.1% point); two indices that share
    /// their first k digits share the first k scrambled digits and never the next one.
    #[test]
    fn scrambled_digits_are_uniform_over_seeds() {
        let seeds = 20_000u64;
        let mut count = [0f64; 5];
        for seed in 0..seeds {
            let s = NestedAffine::new(5, seed);
            // scrambled digit j of index i, from the exact numerator (K = 11 digits)
            let digit = |i: u64, j: u32| s.numerator(i) / 5u64.pow(10 - j) % 5;
            count[digit(17, 0) as usize] += 1.0;
            // 17 = 32₅ and 18 = 33₅ differ in digit 0
            assert_ne!(digit(17, 0), digit(18, 0));
            // 17 = 032₅ and 42 = 132₅ share digits 0 and 1 and differ at 2
            assert_eq!(digit(17, 0), digit(42, 0));
            assert_eq!(digit(17, 1), digit(42, 1));
            assert_ne!(digit(17, 2), digit(42, 2));
        }
        let e = seeds as f64 / 5.0;
        let chi2: f64 = count.iter().map(|c| (c - e) * (c - e) / e).sum();
        assert!(chi2 < 18.5, "chi2 {chi2}"); // 0.1% point of chi-square(4)
    }
}
