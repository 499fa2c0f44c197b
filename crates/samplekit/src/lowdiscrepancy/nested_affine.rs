//! Owen scrambling of the radical inverse Φ_b in a prime base b by nested random affine digit
//! permutations, at f32 precision, with every digit computed independently of the others.
//!
//! Digit k of the fraction (k = 0 the most significant; it is digit k of the index i from the
//! bottom) becomes π_k(d_k) = (a·d_k + c) mod b, where 1 ≤ a < b and 0 ≤ c < b are drawn from
//! lowbias32(key_k ⊕ (i mod b^k)) (Wellons' 32-bit hash): the seed and dimension through
//! key_k, the position k, and the k digits above it in the fraction (i mod b^k < b^(K−1) <
//! 2^24, so the 32-bit hash sees all of them). K digits are kept, the fewest with b^K ≥ 2^24,
//! and the value is N / b^K with N = Σ_k π_k(d_k)·b^(K−1−k), rounded down to 24 bits.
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
//! Evaluation. The leading L digits (the most with b^L ≤ 4096) depend on i mod b^L only, so
//! their part of N is tabulated. The other K − L digits (3 to 6 for the bases 5 … 61) are
//! independent work, since unlike a chained hash (digit k's permutation hashed from digit
//! k − 1's) every prefix i mod b^k is known at once. [`AffineBlock`] lays the remaining digits
//! of eight dimensions side by side in the lanes of at most twelve AVX-512 vectors (six for
//! the bases from 5 on) and
//! works on all of them at once, with exact f64 integer arithmetic (every quantity is an
//! integer below 2^53), so it gives the bits of the integer definition. One dimension alone
//! would be a chain of about 150 cycles that the out-of-order core barely overlaps with the
//! next call; eight side by side keep it busy.

use super::owen::lowbias32;
use crate::math::hash::hash3;

/// The most digits kept: base 2 needs 24 for 2^-24.
const MAX_DIGITS: usize = 24;
/// Leading digits are tabulated while b^L is at most this.
const TABLE_LIMIT: u64 = 4096;

/// The affine digit map (a, c) for y = prefix ⊕ key: with v = lowbias32(y) and t = v·b,
/// c = ⌊t/2^32⌋ and a = 1 + ⌊(t mod 2^32)·(b−1)/2^32⌋ (the remainder of the first draw is
/// uniform again: v ↦ v·b mod 2^32 is a bijection for odd b).
#[inline(always)]
fn affine(y: u32, b: u64) -> (u64, u64) {
    let t = lowbias32(y) as u64 * b;
    (1 + (((t & 0xffff_ffff) * (b - 1)) >> 32), t >> 32)
}

/// One scrambled dimension: its base, digit count, per-digit keys and the table of its
/// leading digits.
#[derive(Clone, Debug)]
pub struct NestedAffine {
    base: u64,
    digits: usize,
    /// L and b^L.
    lead: usize,
    lead_pow: u64,
    /// 2^24/b^K, rounded.
    to_24: f64,
    key: [u32; MAX_DIGITS],
    /// b^(K−1−k): the weight of digit k in N.
    weight: [u64; MAX_DIGITS],
    /// The part of N of the leading L digits, by i mod b^L.
    table: Vec<f64>,
}

impl NestedAffine {
    /// The scramble of base `base` (a prime, 2 ≤ b < 2^20) keyed by `seed`, with its leading
    /// digits tabulated (up to 4096 entries, built once).
    pub fn new(base: u32, seed: u64) -> NestedAffine {
        Self::with_table_limit(base, seed, TABLE_LIMIT)
    }

    /// The same scramble without a table, for a dimension evaluated now and then: the same
    /// values, at the cost of every digit per evaluation but none up front.
    pub fn untabulated(base: u32, seed: u64) -> NestedAffine {
        Self::with_table_limit(base, seed, 1)
    }

    fn with_table_limit(base: u32, seed: u64, limit: u64) -> NestedAffine {
        assert!((2..1 << 20).contains(&base), "base {base} outside 2..2^20");
        let b = base as u64;
        let (mut digits, mut scale) = (0usize, 1u64);
        while scale < 1 << 24 {
            scale *= b;
            digits += 1;
        }
        let (mut lead, mut lead_pow) = (0usize, 1u64);
        while lead_pow * b <= limit && lead + 1 < digits {
            lead_pow *= b;
            lead += 1;
        }
        let mut s = NestedAffine {
            base: b,
            digits,
            lead,
            lead_pow,
            to_24: 16_777_216.0 / scale as f64,
            key: [0; MAX_DIGITS],
            weight: [0; MAX_DIGITS],
            table: Vec::new(),
        };
        let mut w = scale;
        for k in 0..digits {
            s.key[k] = hash3(seed, k as u64, 0x6166_6669_6e65) as u32;
            w /= b;
            s.weight[k] = w;
        }
        s.table = (0..lead_pow)
            .map(|i| s.digit_sum(i, 0..lead) as f64)
            .collect();
        s
    }

    /// Σ_(k ∈ range) π_k(d_k)·b^(K−1−k), the definition, in integers.
    fn digit_sum(&self, i: u64, range: std::ops::Range<usize>) -> u64 {
        let b = self.base;
        let mut pow = b.pow(range.start as u32);
        let (mut prefix, mut rest) = (i % pow, i / pow);
        let mut n = 0u64;
        for k in range {
            let d = rest % b;
            let (a, c) = affine(prefix as u32 ^ self.key[k], b);
            n += (a * d + c) % b * self.weight[k];
            prefix += d * pow;
            pow = pow.saturating_mul(b);
            rest /= b;
        }
        n
    }

    /// N, the numerator of the scrambled value, by the definition.
    pub fn numerator(&self, i: u64) -> u64 {
        self.digit_sum(i, 0..self.digits)
    }

    /// The tabulated part of N.
    #[inline(always)]
    fn lead_part(&self, i: u64) -> f64 {
        self.table[(i % self.lead_pow) as usize]
    }

    /// The scrambled Φ_b(i) as an f32 in [0, 1), one dimension alone (integer arithmetic;
    /// [`AffineBlock`] evaluates several at once).
    pub fn eval(&self, i: u64) -> f32 {
        self.finish(self.lead_part(i) + self.digit_sum(i, self.lead..self.digits) as f64)
    }

    /// ⌊N·2^24/b^K⌋·2^-24 (the product rounded once, then clamped below 1).
    #[inline(always)]
    fn finish(&self, n: f64) -> f32 {
        ((n * self.to_24) as i32).clamp(0, (1 << 24) - 1) as f32 * (1.0 / 16_777_216.0)
    }
}

/// Untabulated digits a block dimension may have (base 2: 24 − 12).
const DEPTH: usize = 12;

/// Eight [`NestedAffine`] dimensions evaluated together: dimension c in lane c of every
/// vector, vector j holding its untabulated digit L_c + j (weight 0 past its last), the
/// tables of the eight concatenated so that one gather reads all leading parts.
#[derive(Clone, Debug)]
pub struct AffineBlock {
    depth: usize,
    /// Per vector j and lane c: b^k, 1/b^k, ½/b^k − ½ and the same for b^(k+1), the digit
    /// key and the weight b^(K−1−k) of digit k = L_c + j.
    pow: [[f64; 8]; DEPTH],
    inv: [[f64; 8]; DEPTH],
    half: [[f64; 8]; DEPTH],
    pow1: [[f64; 8]; DEPTH],
    inv1: [[f64; 8]; DEPTH],
    half1: [[f64; 8]; DEPTH],
    key: [[u64; 8]; DEPTH],
    weight: [[f64; 8]; DEPTH],
    /// Per lane: b, 1/b, ½/b − ½, b as an integer; b^L, 1/b^L, ½/b^L − ½; the lane's table
    /// offset; 2^24/b^K.
    base: [f64; 8],
    inv_base: [f64; 8],
    half_base: [f64; 8],
    base_u: [u64; 8],
    lead_pow: [f64; 8],
    lead_inv: [f64; 8],
    lead_half: [f64; 8],
    offset: [u64; 8],
    to_24: [f64; 8],
    tables: Vec<f64>,
    simd: bool,
}

impl AffineBlock {
    /// The block of eight dimensions.
    pub fn new(dims: &[NestedAffine; 8]) -> AffineBlock {
        let depth = dims.iter().map(|s| s.digits - s.lead).max().unwrap_or(0);
        assert!(
            depth <= DEPTH,
            "{depth} untabulated digits, at most {DEPTH}"
        );
        let mut p = AffineBlock {
            depth,
            pow: [[1.0; 8]; DEPTH],
            inv: [[1.0; 8]; DEPTH],
            half: [[0.0; 8]; DEPTH],
            pow1: [[1.0; 8]; DEPTH],
            inv1: [[1.0; 8]; DEPTH],
            half1: [[0.0; 8]; DEPTH],
            key: [[0; 8]; DEPTH],
            weight: [[0.0; 8]; DEPTH],
            base: [0.0; 8],
            inv_base: [0.0; 8],
            half_base: [0.0; 8],
            base_u: [0; 8],
            lead_pow: [0.0; 8],
            lead_inv: [0.0; 8],
            lead_half: [0.0; 8],
            offset: [0; 8],
            to_24: [0.0; 8],
            tables: Vec::new(),
            simd: crate::simd::has_avx512(),
        };
        for (c, s) in dims.iter().enumerate() {
            let b = s.base as f64;
            (p.base[c], p.inv_base[c], p.half_base[c]) = (b, 1.0 / b, 0.5 / b - 0.5);
            p.base_u[c] = s.base;
            let lp = s.lead_pow as f64;
            (p.lead_pow[c], p.lead_inv[c], p.lead_half[c]) = (lp, 1.0 / lp, 0.5 / lp - 0.5);
            p.offset[c] = p.tables.len() as u64;
            p.tables.extend_from_slice(&s.table);
            p.to_24[c] = s.to_24;
            for (j, k) in (s.lead..s.digits).enumerate() {
                let (pw, pw1) = (s.base.pow(k as u32) as f64, s.base.pow(k as u32 + 1) as f64);
                (p.pow[j][c], p.inv[j][c], p.half[j][c]) = (pw, 1.0 / pw, 0.5 / pw - 0.5);
                (p.pow1[j][c], p.inv1[j][c], p.half1[j][c]) = (pw1, 1.0 / pw1, 0.5 / pw1 - 0.5);
                p.key[j][c] = s.key[k] as u64;
                p.weight[j][c] = s.weight[k] as f64;
            }
        }
        p
    }

    /// `out[c] = dims[c].eval(i)` for the eight dimensions the block was built from.
    pub fn eval(&self, dims: &[NestedAffine; 8], i: u64, out: &mut [f32; 8]) {
        #[cfg(target_arch = "x86_64")]
        if self.simd && i < 1 << 50 {
            // SAFETY: `simd` is set only when the kernel's features were detected.
            unsafe { self.eval_avx512(i, out) };
            return;
        }
        for (o, d) in out.iter_mut().zip(dims) {
            *o = d.eval(i);
        }
    }

    /// [`AffineBlock::eval`] for i < 2^50. With x = i as f64, r_k = i mod b^k =
    /// x − b^k·⌊x/b^k⌋, d_k = (r_(k+1) − r_k)/b^k, and (a·d + c) mod b likewise, all exact
    /// integers below 2^53, so N = table part + Σ_j parts is exact; then the value as in
    /// [`NestedAffine::finish`]. Each step runs over all the vectors before the next, so
    /// their chains interleave.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx512f,avx512dq")]
    unsafe fn eval_avx512(&self, i: u64, out: &mut [f32; 8]) {
        use std::arch::x86_64::*;
        // ⌊y⌋ for y = (x + ½)/p, which lies at least ½/p from every integer (and for x < 2^50
        // the fused x·(1/p) + (½/p − ½) errs by less), is y − ½ rounded to nearest: added to
        // and taken from 1.5·2^52, on either FP port (vrndscalepd needs two micro-ops on the
        // port the integer work uses)
        #[target_feature(enable = "avx512f")]
        #[inline]
        unsafe fn rem(x: __m512d, pw: __m512d, inv: __m512d, half: __m512d) -> __m512d {
            let magic = _mm512_set1_pd(6_755_399_441_055_744.0);
            let q = _mm512_sub_pd(_mm512_add_pd(_mm512_fmadd_pd(x, inv, half), magic), magic);
            _mm512_fnmadd_pd(q, pw, x)
        }
        // vpmuludq by hand: on operands it can prove zero-extended, LLVM turns the intrinsic
        // into the 64-bit vpmullq, several times slower here
        #[target_feature(enable = "avx512f")]
        #[inline]
        unsafe fn mul32(a: __m512i, b: __m512i) -> __m512i {
            let r: __m512i;
            std::arch::asm!("vpmuludq {r}, {a}, {b}", r = lateout(zmm_reg) r, a = in(zmm_reg) a,
                b = in(zmm_reg) b, options(pure, nomem, nostack));
            r
        }
        let ld = |a: &[f64; 8]| _mm512_loadu_pd(a.as_ptr());
        let ldi = |a: &[u64; 8]| _mm512_loadu_si512(a.as_ptr() as *const _);
        // converted in the vector unit: a scalar u64 → f64 conversion merges into a register
        // LLVM believes idle, which can be the previous call's late temporary, and so would
        // chain every call to the one before
        let x = _mm512_cvtepu64_pd(_mm512_set1_epi64(i as i64));
        let magic = _mm512_set1_pd(6_755_399_441_055_744.0);
        let low = _mm512_set1_epi64(0xffff_ffff);
        let one = _mm512_srli_epi64::<31>(low);
        let (m1, m2) = (
            _mm512_set1_epi64(0x7feb_352d),
            _mm512_set1_epi64(0x846c_a68b),
        );
        let (b, bf) = (ldi(&self.base_u), ld(&self.base));
        let (inv_b, half_b) = (ld(&self.inv_base), ld(&self.half_base));
        let b1 = _mm512_sub_epi64(b, one);
        let n = self.depth;
        let zero = _mm512_setzero_pd();
        let (mut r0, mut d, mut t) = ([zero; DEPTH], [zero; DEPTH], [zero; DEPTH]);
        let mut h = [_mm512_setzero_si512(); DEPTH];
        for j in 0..n {
            let inv = ld(&self.inv[j]);
            r0[j] = rem(x, ld(&self.pow[j]), inv, ld(&self.half[j]));
            let r1 = rem(x, ld(&self.pow1[j]), ld(&self.inv1[j]), ld(&self.half1[j]));
            // (r1 − r0)/b^k is an integer up to rounding: nearest by the same 1.5·2^52
            let q = _mm512_mul_pd(_mm512_sub_pd(r1, r0[j]), inv);
            d[j] = _mm512_sub_pd(_mm512_add_pd(q, magic), magic);
        }
        // lowbias32 of prefix ⊕ key in the low words of the lanes (both below 2^32)
        for j in 0..n {
            let y = _mm512_xor_si512(_mm512_cvtpd_epu64(r0[j]), ldi(&self.key[j]));
            h[j] = _mm512_xor_si512(y, _mm512_srli_epi64::<16>(y));
        }
        for hj in h.iter_mut().take(n) {
            *hj = _mm512_and_si512(mul32(*hj, m1), low);
            *hj = _mm512_xor_si512(*hj, _mm512_srli_epi64::<15>(*hj));
        }
        for hj in h.iter_mut().take(n) {
            *hj = _mm512_and_si512(mul32(*hj, m2), low);
            *hj = _mm512_xor_si512(*hj, _mm512_srli_epi64::<16>(*hj));
        }
        for j in 0..n {
            let tv = mul32(h[j], b);
            let c = _mm512_srli_epi64::<32>(tv);
            // a − 1; the 1 enters as (a − 1)·d + (d + c), exact (LLVM builds an integer 1 from
            // an all-ones vpternlogd, a false dependency on an old register)
            let a1 = _mm512_srli_epi64::<32>(mul32(tv, b1));
            t[j] = _mm512_fmadd_pd(
                _mm512_cvtepu64_pd(a1),
                d[j],
                _mm512_add_pd(d[j], _mm512_cvtepu64_pd(c)),
            );
        }
        // the leading digits' part, gathered from the tables at offset + i mod b^L
        let lead = rem(
            x,
            ld(&self.lead_pow),
            ld(&self.lead_inv),
            ld(&self.lead_half),
        );
        let idx = _mm512_add_epi64(_mm512_cvtpd_epu64(lead), ldi(&self.offset));
        let mut acc = _mm512_i64gather_pd::<8>(idx, self.tables.as_ptr());
        for (tj, w) in t.iter().zip(&self.weight).take(n) {
            acc = _mm512_fmadd_pd(rem(*tj, bf, inv_b, half_b), ld(w), acc);
        }
        // ⌊N·2^24/b^K⌋ clamped to 2^24 − 1, times 2^-24 (the floor of a value ≥ 0 below 2^31
        // by truncation)
        let v = _mm512_min_pd(
            _mm512_mul_pd(acc, ld(&self.to_24)),
            _mm512_set1_pd(16_777_215.0),
        );
        let v = _mm512_cvttpd_epi32(v);
        let f = _mm256_mul_ps(_mm256_cvtepi32_ps(v), _mm256_set1_ps(1.0 / 16_777_216.0));
        _mm256_storeu_ps(out.as_mut_ptr(), f);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::hash::hash2;
    use crate::math::primes::prime;

    #[test]
    fn tables_and_blocks_equal_the_integer_definition() {
        let dims: Vec<NestedAffine> = (0..40)
            .map(|d| NestedAffine::new(prime(d).unwrap(), hash2(7, d as u64)))
            .collect();
        // blocks from dimension 2 on (bases 5, 7, …), and from bases 2 and 3
        for first in [2usize, 3, 10, 24, 31, 0] {
            let block: &[NestedAffine; 8] = dims[first..first + 8].try_into().unwrap();
            let layout = AffineBlock::new(block);
            let mut out = [0.0f32; 8];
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
                layout.eval(block, i, &mut out);
                for (c, d) in block.iter().enumerate() {
                    let exact = d.finish(d.numerator(i) as f64);
                    assert_eq!(
                        d.eval(i).to_bits(),
                        exact.to_bits(),
                        "dim {}, i {i}",
                        first + c
                    );
                    assert_eq!(
                        out[c].to_bits(),
                        exact.to_bits(),
                        "dim {}, i {i}",
                        first + c
                    );
                }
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
