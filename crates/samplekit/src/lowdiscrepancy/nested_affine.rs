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
    /// Division by b and by b^L of 32-bit integers, by multiplication ([`Div32`]).
    div_base: Div32,
    div_lead: Div32,
}

/// Division of 32-bit integers by a fixed d ≥ 1 by one 64 × 64 → 128-bit multiplication
/// (Lemire, Kaser & Kurz, "Faster remainder by direct computation", 2019: with
/// m = ⌈2^64/d⌉, ⌊n/d⌋ = ⌊m·n/2^64⌋ for every n < 2^32), the remainder by a second product.
#[derive(Clone, Copy, Debug)]
struct Div32 {
    d: u64,
    /// ⌈2^64/d⌉, or 0 for d = 1 (2^64 does not fit; the quotient is then n itself).
    m: u64,
}

impl Div32 {
    fn new(d: u64) -> Div32 {
        assert!((1..1 << 32).contains(&d), "divisor {d} outside 1..2^32");
        Div32 {
            d,
            m: if d == 1 { 0 } else { u64::MAX / d + 1 },
        }
    }

    /// (⌊n/d⌋, n mod d) for n < 2^32.
    #[inline(always)]
    fn div_rem(self, n: u64) -> (u64, u64) {
        debug_assert!(n < 1 << 32);
        let q = if self.m == 0 {
            n
        } else {
            ((self.m as u128 * n as u128) >> 64) as u64
        };
        (q, n - q * self.d)
    }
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
            div_base: Div32::new(b),
            div_lead: Div32::new(lead_pow),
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
        if i < 1 << 32 && self.base < 1 << 16 {
            return self.eval_small(i);
        }
        self.finish(self.lead_part(i) + self.digit_sum(i, self.lead..self.digits) as f64)
    }

    /// [`Self::eval`] for i < 2^32 and b < 2^16, dividing by multiplications: every quantity
    /// divided is below 2^32 (i, its quotients, and a·d + c < b²), so [`Div32`] is exact and
    /// this is the integer definition step for step.
    #[inline(always)]
    fn eval_small(&self, i: u64) -> f32 {
        let (mut rest, mut prefix) = self.div_lead.div_rem(i);
        let lead = self.table[prefix as usize];
        let b = self.base;
        let mut pow = self.lead_pow;
        let mut n = 0u64;
        for k in self.lead..self.digits {
            let (q, d) = self.div_base.div_rem(rest);
            let (a, c) = affine(prefix as u32 ^ self.key[k], b);
            n += self.div_base.div_rem(a * d + c).1 * self.weight[k];
            prefix += d * pow;
            pow *= b;
            rest = q;
        }
        // n < b^K < 2^40: as a signed integer it converts in one instruction, to the same value
        self.finish(lead + n as i64 as f64)
    }

    /// ⌊N·2^24/b^K⌋·2^-24 (the product rounded once, then clamped below 1).
    #[inline(always)]
    fn finish(&self, n: f64) -> f32 {
        ((n * self.to_24) as i32).clamp(0, (1 << 24) - 1) as f32 * (1.0 / 16_777_216.0)
    }
}

/// Untabulated digits a block dimension may have (base 2: 24 − 12).
pub(crate) const DEPTH: usize = 12;

/// Eight [`NestedAffine`] dimensions evaluated together: dimension c in lane c of every
/// vector, vector j holding its untabulated digit L_c + j (weight 0 past its last), the
/// tables of the eight concatenated so that one gather reads all leading parts.
#[derive(Clone, Debug)]
pub struct AffineBlock {
    pub(crate) depth: usize,
    /// Per vector j and lane c: b^k, 1/b^k, ½/b^k − ½ and the same for b^(k+1), the digit
    /// key and the weight b^(K−1−k) of digit k = L_c + j.
    pub(crate) pow: [[f64; 8]; DEPTH],
    pub(crate) inv: [[f64; 8]; DEPTH],
    pub(crate) half: [[f64; 8]; DEPTH],
    pub(crate) pow1: [[f64; 8]; DEPTH],
    pub(crate) inv1: [[f64; 8]; DEPTH],
    pub(crate) half1: [[f64; 8]; DEPTH],
    pub(crate) key: [[u64; 8]; DEPTH],
    pub(crate) weight: [[f64; 8]; DEPTH],
    /// The weights as integers (all below 2^24).
    pub(crate) weight_u: [[u64; 8]; DEPTH],
    /// Per lane: b, 1/b, ½/b − ½, b as an integer; b^L, 1/b^L, ½/b^L − ½; the lane's table
    /// offset; 2^24/b^K.
    pub(crate) base: [f64; 8],
    pub(crate) inv_base: [f64; 8],
    pub(crate) half_base: [f64; 8],
    pub(crate) base_u: [u64; 8],
    /// Per lane: b − 1, and M = ⌈2^32/b⌉, with which y mod b = ((M·y mod 2^32)·b) ≫ 32 for
    /// every y < b² when `int_mod` holds.
    pub(crate) base_m1: [u64; 8],
    pub(crate) mod_mul: [u64; 8],
    /// Whether that remainder is exact in every lane (Lemire, Kaser & Kurz 2019: with
    /// M·b = 2^32 + e, it needs e·y < 2^32; so for every prime below 1721 and some above).
    pub(crate) int_mod: bool,
    pub(crate) lead_pow: [f64; 8],
    pub(crate) lead_inv: [f64; 8],
    pub(crate) lead_half: [f64; 8],
    pub(crate) offset: [u64; 8],
    pub(crate) to_24: [f64; 8],
    pub(crate) tables: Vec<f64>,
    /// Every base below 2^16 (so [`NestedAffine::eval_small`] applies for i < 2^32).
    small: bool,
    /// Also every dimension with a tabulated digit (b^L ≥ 2): the kernels of the portable
    /// (x86-64) and AVX2 levels in `simd::x86::affine` apply for i < 2^32.
    pub(crate) fast32: bool,
    /// The untabulated digits of each lane.
    pub(crate) lane_depth: [usize; 8],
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
            base_m1: [0; 8],
            mod_mul: [0; 8],
            int_mod: true,
            weight_u: [[0; 8]; DEPTH],
            lead_pow: [0.0; 8],
            lead_inv: [0.0; 8],
            lead_half: [0.0; 8],
            offset: [0; 8],
            to_24: [0.0; 8],
            tables: Vec::new(),
            small: dims.iter().all(|s| s.base < 1 << 16),
            fast32: false,
            lane_depth: std::array::from_fn(|c| dims[c].digits - dims[c].lead),
        };
        p.fast32 = p.small && dims.iter().all(|s| s.lead > 0);
        for (c, s) in dims.iter().enumerate() {
            let b = s.base as f64;
            (p.base[c], p.inv_base[c], p.half_base[c]) = (b, 1.0 / b, 0.5 / b - 0.5);
            p.base_u[c] = s.base;
            p.base_m1[c] = s.base - 1;
            let m = (1u64 << 32).div_ceil(s.base);
            p.mod_mul[c] = m;
            // e·y < 2^32 for the largest y = b(b − 1) (for b ≥ 2^16 the block is not `small`
            // and the kernels never read this)
            let e = (m * s.base - (1 << 32)) as u128;
            p.int_mod &= e * (s.base as u128 * (s.base as u128 - 1)) < 1 << 32;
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
                p.weight_u[j][c] = s.weight[k];
            }
        }
        p
    }

    /// `out[c] = dims[c].eval(i)` for the eight dimensions the block was built from.
    pub fn eval(&self, dims: &[NestedAffine; 8], i: u64, out: &mut [f32; 8]) {
        if i < 1 << 50 {
            match crate::simd::level() {
                #[cfg(target_arch = "x86_64")]
                // the integer kernel on quads, where it applies, on AVX-512 too (fewer
                // operations than the f64 one)
                crate::simd::Isa::Avx2 | crate::simd::Isa::Avx512 if i < 1 << 32 && self.fast32 => {
                    // SAFETY: level() is Avx2 or Avx512 only when every feature of that level
                    // was detected, AVX2 among them (Avx512 requires Avx2's features).
                    *out = unsafe { crate::simd::x86::affine::eval_avx2(self, i) };
                }
                #[cfg(target_arch = "x86_64")]
                // SAFETY: level() is Avx512 only when every feature of that level was detected.
                crate::simd::Isa::Avx512 => unsafe { crate::simd::x86::affine::eval(self, i, out) },
                crate::simd::Isa::Avx2 => *out = block_lanes(self, i),
                #[cfg(target_arch = "x86_64")]
                _ if i < 1 << 32 && self.fast32 => {
                    // SAFETY: SSE2 is part of every x86-64 target's baseline (checked at
                    // compile time).
                    const { assert!(cfg!(target_feature = "sse2")) };
                    *out = unsafe { crate::simd::x86::affine::eval_sse2(self, i) };
                }
                _ if i < 1 << 32 && self.small => {
                    // inlined side by side, the eight digit loops overlap
                    for (o, d) in out.iter_mut().zip(dims) {
                        *o = d.eval_small(i);
                    }
                }
                _ => out.iter_mut().zip(dims).for_each(|(o, d)| *o = d.eval(i)),
            }
            return;
        }
        for (o, d) in out.iter_mut().zip(dims) {
            *o = d.eval(i);
        }
    }
}

/// 1.5·2^52: added to and taken from a value below 2^51 in magnitude, rounds it to an integer.
const ROUND: f64 = 6_755_399_441_055_744.0;
/// 2^52: the exponent of the doubles whose low 52 bits are an integer below 2^52.
pub(crate) const TWO52: f64 = 4_503_599_627_370_496.0;

/// An integer-valued double in [0, 2^52) as an integer (its low mantissa bits after adding
/// 2^52; no conversion instruction needed).
#[inline(always)]
fn to_u64(v: f64) -> u64 {
    (v + TWO52).to_bits() & ((1 << 52) - 1)
}

/// An integer below 2^52 as a double (by its bits, as [`to_u64`] backwards).
#[inline(always)]
fn to_f64(v: u64) -> f64 {
    f64::from_bits(v | TWO52.to_bits()) - TWO52
}

/// x mod p for an integer-valued x < 2^50 and p = b^k, given 1/p and ½/p − ½: the quotient
/// ⌊x/p⌋ is y − ½ rounded to nearest for y = (x + ½)/p, which lies at least ½/p from every
/// integer (the fused x·(1/p) + (½/p − ½) errs by less), and x − q·p is exact (fused).
#[inline(always)]
fn rem8(x: [f64; 8], p: &[f64; 8], inv: &[f64; 8], half: &[f64; 8]) -> [f64; 8] {
    std::array::from_fn(|c| {
        let q = (x[c].mul_add(inv[c], half[c]) + ROUND) - ROUND;
        (-q).mul_add(p[c], x[c])
    })
}

/// [`AffineBlock::eval`] in lanes of eight, for i < 2^50: the operations of the AVX-512
/// kernel (`simd::x86::affine`), written as plain loops for the vector units of any level
/// with FMA. Every quantity is an integer below 2^53, so it equals the integer definition.
#[inline(always)]
fn block_lanes_body(b: &AffineBlock, i: u64) -> [f32; 8] {
    let x = [i as f64; 8];
    let n = b.depth;
    let mut acc: [f64; 8] = {
        let lead = rem8(x, &b.lead_pow, &b.lead_inv, &b.lead_half);
        std::array::from_fn(|c| b.tables[(to_u64(lead[c]) + b.offset[c]) as usize])
    };
    // i mod b^k for the first untabulated digit; each step's i mod b^(k+1) is the next one's
    // (past a lane's last digit its weight is 0, so what it computes there does not count)
    let mut r0 = rem8(x, &b.pow[0], &b.inv[0], &b.half[0]);
    for j in 0..n {
        let r1 = rem8(x, &b.pow1[j], &b.inv1[j], &b.half1[j]);
        let mut t = [0.0f64; 8];
        for c in 0..8 {
            // digit k of i, an integer up to rounding: nearest by the same 1.5·2^52
            let d = ((r1[c] - r0[c]) * b.inv[j][c] + ROUND) - ROUND;
            let h = lowbias32(to_u64(r0[c]) as u32 ^ b.key[j][c] as u32) as u64;
            // 32 × 32 → 64-bit products (b < 2^20), which the vector units multiply directly
            let base = b.base_u[c] as u32 as u64;
            let tv = h * base;
            let a1 = ((tv & 0xffff_ffff) * (base - 1)) >> 32;
            // (a − 1)·d + (d + c) = a·d + c, exact
            t[c] = to_f64(a1).mul_add(d, d + to_f64(tv >> 32));
        }
        let digit = rem8(t, &b.base, &b.inv_base, &b.half_base);
        for c in 0..8 {
            acc[c] = digit[c].mul_add(b.weight[j][c], acc[c]);
        }
        r0 = r1;
    }
    std::array::from_fn(|c| {
        let v = (acc[c] * b.to_24[c]).min(16_777_215.0);
        (v as i32) as f32 * (1.0 / 16_777_216.0)
    })
}

crate::simd::dispatch!(block_lanes, block_lanes_body, (b: &AffineBlock, i: u64) -> [f32; 8], []);

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::hash::hash2;
    use crate::math::primes::prime;

    #[test]
    fn tables_and_blocks_equal_the_integer_definition_on_every_level() {
        for level in crate::simd::available() {
            crate::simd::with_level(level, blocks_equal_the_definition);
        }
    }

    /// The multiply-instead-of-divide path (i < 2^32, b < 2^16) on both sides of its limits,
    /// and the integer path beyond them, against the definition.
    #[test]
    fn one_dimension_equals_the_definition_at_the_limits_of_its_fast_path() {
        for (base, seed) in [
            (2u32, 1u64),
            (3, 2),
            (4093, 3),
            (65521, 4),
            (65537, 5),
            (1_000_003, 6),
        ] {
            for d in [
                NestedAffine::new(base, seed),
                NestedAffine::untabulated(base, seed),
            ] {
                for t in 0..3000u64 {
                    let i = match t % 3 {
                        0 => t,
                        1 => (1 << 32) - 1500 + t / 3,
                        _ => hash2(t, 9) >> (t % 40),
                    };
                    let exact = d.finish(d.numerator(i) as f64);
                    assert_eq!(d.eval(i).to_bits(), exact.to_bits(), "base {base}, i {i}");
                }
            }
        }
        let d = Div32::new(7);
        for n in [0u64, 6, 7, 8, (1 << 32) - 1] {
            assert_eq!(d.div_rem(n), (n / 7, n % 7));
        }
        assert_eq!(Div32::new(1).div_rem((1 << 32) - 1), ((1 << 32) - 1, 0));
    }

    /// The kernels' remainder y mod b = ((M·y mod 2^32)·b) ≫ 32, M = ⌈2^32/b⌉, for every
    /// y < b² of the bases whose block says it holds: all of them for the primes up to 211
    /// and the largest prime below 1721 (the first it fails for) and 4051; and the flag is
    /// off for 1721 and 4093.
    #[test]
    fn the_integer_remainder_holds_where_the_block_uses_it() {
        let block_of = |b: u32| {
            let dims: [NestedAffine; 8] = std::array::from_fn(|_| NestedAffine::new(b, 1));
            AffineBlock::new(&dims)
        };
        let bases = (0..47).map(|d| prime(d).unwrap()).chain([1709, 4051]);
        for b in bases {
            let block = block_of(b);
            assert!(block.int_mod, "base {b}");
            let (m, b) = (block.mod_mul[0], b as u64);
            assert_eq!(m, (1u64 << 32).div_ceil(b));
            for y in 0..b * b {
                assert_eq!(
                    (((m * y) & 0xffff_ffff) * b) >> 32,
                    y % b,
                    "base {b}, y {y}"
                );
            }
        }
        assert!(!block_of(1721).int_mod && !block_of(4093).int_mod);
    }

    fn blocks_equal_the_definition() {
        let dims: Vec<NestedAffine> = (0..40)
            .map(|d| NestedAffine::new(prime(d).unwrap(), hash2(7, d as u64)))
            .collect();
        // the largest bases that tabulate a digit (b ≤ 4096), for the kernels' i < 2^32
        let large: Vec<NestedAffine> = [4091u32, 4093, 4049, 4051, 4057, 4073, 4079, 4021]
            .iter()
            .map(|&b| NestedAffine::new(b, hash2(8, b as u64)))
            .collect();
        // blocks from dimension 2 on (bases 5, 7, …), and from bases 2 and 3
        for first in [2usize, 3, 10, 24, 31, 0, 40] {
            let block: &[NestedAffine; 8] = match first {
                40 => large[..].try_into().unwrap(),
                _ => dims[first..first + 8].try_into().unwrap(),
            };
            let layout = AffineBlock::new(block);
            let mut out = [0.0f32; 8];
            for t in 0..2000u64 {
                // small indices, and large ones up to 2^53 (the vector path takes i < 2^50)
                let i = if t < 1000 {
                    t
                } else {
                    hash2(t, 3) >> (11 + t % 40)
                };
                let i = match t % 7 {
                    0 => (1 << 50) - 1 - (t >> 3),
                    // both sides of the 32-bit kernels' limit
                    3 => (1 << 32) - 1 - (t >> 3),
                    5 => (1 << 32) + (t >> 3),
                    _ => i,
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
                        "dim {}, i {i}, {}",
                        first + c,
                        crate::simd::level()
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
