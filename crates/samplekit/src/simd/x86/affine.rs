//! Eight nested-affine Owen-scrambled radical inverses at once (the kernels of
//! [`AffineBlock::eval`]): with AVX-512 for i < 2^50, dimension c in lane c of every vector;
//! and for i < 2^32, `digits`, written once for SSE2 pairs (the portable level) and AVX2 quads.

use crate::lowdiscrepancy::nested_affine::{AffineBlock, DEPTH, TWO52};
use std::arch::x86_64::*;

/// [`AffineBlock::eval`] for i < 2^50 with AVX-512 (the caller checks `simd::avx512()`). With x = i as f64, r_k = i mod b^k =
/// x − b^k·⌊x/b^k⌋, d_k = (r_(k+1) − r_k)/b^k, and (a·d + c) mod b likewise, all exact
/// integers below 2^53, so N = table part + Σ_j parts is exact; then the value as in
/// [`NestedAffine::finish`]. Each step runs over all the vectors before the next, so
/// their chains interleave; that is why the steps are one function and not one per digit.
#[target_feature(enable = "avx512f,avx512dq")]
pub(crate) unsafe fn eval(block: &AffineBlock, i: u64, out: &mut [f32; 8]) {
    // ⌊y⌋ for y = (x + ½)/p, which lies at least ½/p from every integer (and for x < 2^50
    // the fused x·(1/p) + (½/p − ½) errs by less), is y − ½ rounded to nearest: added to
    // and taken from 1.5·2^52, on either FP port (vrndscalepd needs two micro-ops on the
    // port the integer work uses)
    #[target_feature(enable = "avx512f")]
    #[inline]
    fn rem(x: __m512d, pw: __m512d, inv: __m512d, half: __m512d) -> __m512d {
        let magic = _mm512_set1_pd(6_755_399_441_055_744.0);
        let q = _mm512_sub_pd(_mm512_add_pd(_mm512_fmadd_pd(x, inv, half), magic), magic);
        _mm512_fnmadd_pd(q, pw, x)
    }
    // vpmuludq by hand: on operands it can prove zero-extended, LLVM turns the intrinsic
    // into the 64-bit vpmullq, several times slower here
    #[target_feature(enable = "avx512f")]
    #[inline]
    fn mul32(a: __m512i, b: __m512i) -> __m512i {
        let r: __m512i;
        // SAFETY: one register-to-register instruction of AVX-512 F (enabled here); no memory.
        unsafe {
            std::arch::asm!("vpmuludq {r}, {a}, {b}", r = lateout(zmm_reg) r, a = in(zmm_reg) a,
            b = in(zmm_reg) b, options(pure, nomem, nostack))
        };
        r
    }
    // SAFETY (both loads): 64 bytes read from an array of eight 8-byte lanes.
    let ld = |a: &[f64; 8]| unsafe { _mm512_loadu_pd(a.as_ptr()) };
    let ldi = |a: &[u64; 8]| unsafe { _mm512_loadu_si512(a.as_ptr() as *const _) };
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
    let (b, bf) = (ldi(&block.base_u), ld(&block.base));
    let (inv_b, half_b) = (ld(&block.inv_base), ld(&block.half_base));
    let b1 = _mm512_sub_epi64(b, one);
    let n = block.depth;
    let zero = _mm512_setzero_pd();
    let (mut r0, mut d, mut t) = ([zero; DEPTH], [zero; DEPTH], [zero; DEPTH]);
    let mut h = [_mm512_setzero_si512(); DEPTH];
    for j in 0..n {
        let inv = ld(&block.inv[j]);
        r0[j] = rem(x, ld(&block.pow[j]), inv, ld(&block.half[j]));
        let r1 = rem(
            x,
            ld(&block.pow1[j]),
            ld(&block.inv1[j]),
            ld(&block.half1[j]),
        );
        // (r1 − r0)/b^k is an integer up to rounding: nearest by the same 1.5·2^52
        let q = _mm512_mul_pd(_mm512_sub_pd(r1, r0[j]), inv);
        d[j] = _mm512_sub_pd(_mm512_add_pd(q, magic), magic);
    }
    // lowbias32 of prefix ⊕ key in the low words of the lanes (both below 2^32)
    for j in 0..n {
        let y = _mm512_xor_si512(_mm512_cvtpd_epu64(r0[j]), ldi(&block.key[j]));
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
        ld(&block.lead_pow),
        ld(&block.lead_inv),
        ld(&block.lead_half),
    );
    let idx = _mm512_add_epi64(_mm512_cvtpd_epu64(lead), ldi(&block.offset));
    // SAFETY: lane c reads tables[offset_c + (i mod b^L)], inside the lane's own table of
    // b^L entries (`AffineBlock::new` concatenates them at those offsets).
    let mut acc = unsafe { _mm512_i64gather_pd::<8>(idx, block.tables.as_ptr()) };
    for (tj, w) in t.iter().zip(&block.weight).take(n) {
        acc = _mm512_fmadd_pd(rem(*tj, bf, inv_b, half_b), ld(w), acc);
    }
    // ⌊N·2^24/b^K⌋ clamped to 2^24 − 1, times 2^-24 (the floor of a value ≥ 0 below 2^31
    // by truncation)
    let v = _mm512_min_pd(
        _mm512_mul_pd(acc, ld(&block.to_24)),
        _mm512_set1_pd(16_777_215.0),
    );
    let v = _mm512_cvttpd_epi32(v);
    let f = _mm256_mul_ps(_mm256_cvtepi32_ps(v), _mm256_set1_ps(1.0 / 16_777_216.0));
    // SAFETY: 32 bytes written to an array of eight f32.
    unsafe { _mm256_storeu_ps(out.as_mut_ptr(), f) };
}

/// The f64 and 64-bit integer lanes the kernel [`digits`] is written
/// against: two lanes with SSE2, four with AVX2. Every method is one or two instructions.
trait Lanes: Copy {
    const W: usize;
    type I: Copy;
    fn splat(v: f64) -> Self;
    fn splat_i(v: u64) -> Self::I;
    /// Lanes `at .. at + W` of an array of eight.
    fn load(a: &[f64; 8], at: usize) -> Self;
    fn load_i(a: &[u64; 8], at: usize) -> Self::I;
    fn store(self, a: &mut [f64; 8], at: usize);
    fn store_i(v: Self::I, a: &mut [u64; 8], at: usize);
    fn add(self, o: Self) -> Self;
    fn sub(self, o: Self) -> Self;
    fn mul(self, o: Self) -> Self;
    fn min(self, o: Self) -> Self;
    /// Truncated to an integer (|v| < 2^31).
    fn trunc(self) -> Self;
    /// The bits of integer-valued lanes below 2^52, and back.
    fn bits(self) -> Self::I;
    fn from_bits(v: Self::I) -> Self;
    fn xor(a: Self::I, b: Self::I) -> Self::I;
    fn and(a: Self::I, b: Self::I) -> Self::I;
    fn or(a: Self::I, b: Self::I) -> Self::I;
    fn add_i(a: Self::I, b: Self::I) -> Self::I;
    fn shr<const S: i32>(a: Self::I) -> Self::I;
    /// Each 32-bit half of a lane shifted right on its own (`psrld`), so nothing of the high
    /// half reaches the low one.
    fn shr32<const S: i32>(a: Self::I) -> Self::I;
    /// The 64-bit products of the lanes' low 32 bits (`pmuludq`).
    fn mul32(a: Self::I, b: Self::I) -> Self::I;
}

#[derive(Clone, Copy)]
struct Sse2(__m128d);

#[derive(Clone, Copy)]
struct Avx2(__m256d);

// SAFETY (every method of both impls): SSE2 is baseline on x86-64, and `Avx2` values exist
// only inside `eval_avx2`, whose callers detected AVX2; the loads and stores touch W lanes
// of an array of eight at an offset below 8 − W + 1 (checked by the slice conversion).
impl Lanes for Sse2 {
    const W: usize = 2;
    type I = __m128i;
    #[inline(always)]
    fn splat(v: f64) -> Self {
        Sse2(unsafe { _mm_set1_pd(v) })
    }
    #[inline(always)]
    fn splat_i(v: u64) -> __m128i {
        unsafe { _mm_set1_epi64x(v as i64) }
    }
    #[inline(always)]
    fn load(a: &[f64; 8], at: usize) -> Self {
        let a: &[f64; 2] = a[at..at + 2].try_into().expect("two lanes");
        Sse2(unsafe { _mm_loadu_pd(a.as_ptr()) })
    }
    #[inline(always)]
    fn load_i(a: &[u64; 8], at: usize) -> __m128i {
        let a: &[u64; 2] = a[at..at + 2].try_into().expect("two lanes");
        unsafe { _mm_loadu_si128(a.as_ptr() as *const __m128i) }
    }
    #[inline(always)]
    fn store(self, a: &mut [f64; 8], at: usize) {
        let a: &mut [f64; 2] = (&mut a[at..at + 2]).try_into().expect("two lanes");
        unsafe { _mm_storeu_pd(a.as_mut_ptr(), self.0) }
    }
    #[inline(always)]
    fn store_i(v: __m128i, a: &mut [u64; 8], at: usize) {
        let a: &mut [u64; 2] = (&mut a[at..at + 2]).try_into().expect("two lanes");
        unsafe { _mm_storeu_si128(a.as_mut_ptr() as *mut __m128i, v) }
    }
    #[inline(always)]
    fn add(self, o: Self) -> Self {
        Sse2(unsafe { _mm_add_pd(self.0, o.0) })
    }
    #[inline(always)]
    fn sub(self, o: Self) -> Self {
        Sse2(unsafe { _mm_sub_pd(self.0, o.0) })
    }
    #[inline(always)]
    fn mul(self, o: Self) -> Self {
        Sse2(unsafe { _mm_mul_pd(self.0, o.0) })
    }
    #[inline(always)]
    fn min(self, o: Self) -> Self {
        Sse2(unsafe { _mm_min_pd(self.0, o.0) })
    }
    #[inline(always)]
    fn trunc(self) -> Self {
        Sse2(unsafe { _mm_cvtepi32_pd(_mm_cvttpd_epi32(self.0)) })
    }
    #[inline(always)]
    fn bits(self) -> __m128i {
        unsafe { _mm_castpd_si128(self.0) }
    }
    #[inline(always)]
    fn from_bits(v: __m128i) -> Self {
        Sse2(unsafe { _mm_castsi128_pd(v) })
    }
    #[inline(always)]
    fn xor(a: __m128i, b: __m128i) -> __m128i {
        unsafe { _mm_xor_si128(a, b) }
    }
    #[inline(always)]
    fn and(a: __m128i, b: __m128i) -> __m128i {
        unsafe { _mm_and_si128(a, b) }
    }
    #[inline(always)]
    fn or(a: __m128i, b: __m128i) -> __m128i {
        unsafe { _mm_or_si128(a, b) }
    }
    #[inline(always)]
    fn add_i(a: __m128i, b: __m128i) -> __m128i {
        unsafe { _mm_add_epi64(a, b) }
    }
    #[inline(always)]
    fn shr<const S: i32>(a: __m128i) -> __m128i {
        unsafe { _mm_srli_epi64::<S>(a) }
    }
    #[inline(always)]
    fn shr32<const S: i32>(a: __m128i) -> __m128i {
        unsafe { _mm_srli_epi32::<S>(a) }
    }
    // by hand: on operands it cannot prove zero-extended, LLVM turns the intrinsic into a
    // full 64-bit product of three multiplications
    #[inline(always)]
    fn mul32(a: __m128i, b: __m128i) -> __m128i {
        let mut r = a;
        unsafe {
            std::arch::asm!("pmuludq {r}, {b}", r = inout(xmm_reg) r, b = in(xmm_reg) b,
            options(pure, nomem, nostack))
        };
        r
    }
}

impl Lanes for Avx2 {
    const W: usize = 4;
    type I = __m256i;
    #[inline(always)]
    fn splat(v: f64) -> Self {
        Avx2(unsafe { _mm256_set1_pd(v) })
    }
    #[inline(always)]
    fn splat_i(v: u64) -> __m256i {
        unsafe { _mm256_set1_epi64x(v as i64) }
    }
    #[inline(always)]
    fn load(a: &[f64; 8], at: usize) -> Self {
        let a: &[f64; 4] = a[at..at + 4].try_into().expect("four lanes");
        Avx2(unsafe { _mm256_loadu_pd(a.as_ptr()) })
    }
    #[inline(always)]
    fn load_i(a: &[u64; 8], at: usize) -> __m256i {
        let a: &[u64; 4] = a[at..at + 4].try_into().expect("four lanes");
        unsafe { _mm256_loadu_si256(a.as_ptr() as *const __m256i) }
    }
    #[inline(always)]
    fn store(self, a: &mut [f64; 8], at: usize) {
        let a: &mut [f64; 4] = (&mut a[at..at + 4]).try_into().expect("four lanes");
        unsafe { _mm256_storeu_pd(a.as_mut_ptr(), self.0) }
    }
    #[inline(always)]
    fn store_i(v: __m256i, a: &mut [u64; 8], at: usize) {
        let a: &mut [u64; 4] = (&mut a[at..at + 4]).try_into().expect("four lanes");
        unsafe { _mm256_storeu_si256(a.as_mut_ptr() as *mut __m256i, v) }
    }
    #[inline(always)]
    fn add(self, o: Self) -> Self {
        Avx2(unsafe { _mm256_add_pd(self.0, o.0) })
    }
    #[inline(always)]
    fn sub(self, o: Self) -> Self {
        Avx2(unsafe { _mm256_sub_pd(self.0, o.0) })
    }
    #[inline(always)]
    fn mul(self, o: Self) -> Self {
        Avx2(unsafe { _mm256_mul_pd(self.0, o.0) })
    }
    #[inline(always)]
    fn min(self, o: Self) -> Self {
        Avx2(unsafe { _mm256_min_pd(self.0, o.0) })
    }
    #[inline(always)]
    fn trunc(self) -> Self {
        // one `vroundpd` (AVX) in place of the two conversions through i32 that SSE2 needs:
        // the same integer for every lane the kernel truncates (all are ≥ 0)
        Avx2(unsafe { _mm256_round_pd::<{ _MM_FROUND_TO_ZERO | _MM_FROUND_NO_EXC }>(self.0) })
    }
    #[inline(always)]
    fn bits(self) -> __m256i {
        unsafe { _mm256_castpd_si256(self.0) }
    }
    #[inline(always)]
    fn from_bits(v: __m256i) -> Self {
        Avx2(unsafe { _mm256_castsi256_pd(v) })
    }
    #[inline(always)]
    fn xor(a: __m256i, b: __m256i) -> __m256i {
        unsafe { _mm256_xor_si256(a, b) }
    }
    #[inline(always)]
    fn and(a: __m256i, b: __m256i) -> __m256i {
        unsafe { _mm256_and_si256(a, b) }
    }
    #[inline(always)]
    fn or(a: __m256i, b: __m256i) -> __m256i {
        unsafe { _mm256_or_si256(a, b) }
    }
    #[inline(always)]
    fn add_i(a: __m256i, b: __m256i) -> __m256i {
        unsafe { _mm256_add_epi64(a, b) }
    }
    #[inline(always)]
    fn shr<const S: i32>(a: __m256i) -> __m256i {
        unsafe { _mm256_srli_epi64::<S>(a) }
    }
    #[inline(always)]
    fn shr32<const S: i32>(a: __m256i) -> __m256i {
        unsafe { _mm256_srli_epi32::<S>(a) }
    }
    #[inline(always)]
    fn mul32(a: __m256i, b: __m256i) -> __m256i {
        unsafe { vpmuludq(a, b) }
    }
}

#[target_feature(enable = "avx2")]
#[inline]
fn vpmuludq(a: __m256i, b: __m256i) -> __m256i {
    let r: __m256i;
    // SAFETY: one register-to-register instruction of AVX2 (enabled here); no memory.
    unsafe {
        std::arch::asm!("vpmuludq {r}, {a}, {b}", r = lateout(ymm_reg) r, a = in(ymm_reg) a,
        b = in(ymm_reg) b, options(pure, nomem, nostack))
    };
    r
}

/// [`AffineBlock::eval`] for i < 2^32 with SSE2 alone (the portable level on x86-64), when
/// [`AffineBlock::chain`] holds: [`digits`] on pairs of lanes.
#[target_feature(enable = "sse2")]
pub(crate) fn eval_sse2(block: &AffineBlock, i: u64) -> [f32; 8] {
    digits::<Sse2>(block, i)
}

/// [`digits`] on groups of four lanes with AVX2 (the caller checks that the CPU has it), when
/// [`AffineBlock::chain`] holds and i < 2^32.
#[target_feature(enable = "avx2")]
pub(crate) unsafe fn eval_avx2(block: &AffineBlock, i: u64) -> [f32; 8] {
    digits::<Avx2>(block, i)
}

/// [`AffineBlock::eval`] for i < 2^32 when every base is below 2^16 and tabulates a digit,
/// without fused operations. Digit k of i is ⌊i/b^k⌋ − b·⌊i/b^(k+1)⌋ and its prefix
/// i mod b^k = i − b^k·⌊i/b^k⌋, each quotient computed from i itself, so no digit waits on
/// another. Lanes come in groups of W, each group running the most digits of its lanes
/// (past a lane's last, its weight is 0). The quotients are f64: ⌊x/m⌋ for x < 2^32 and
/// m ≥ 2 is (x + ½)·(1/m) truncated, since (x + ½)/m lies at least ½/m from every integer
/// and the two roundings err by at most 2^-52·(x + ½)/m < 2^-20/m. The rest is integer
/// work on the lanes' low 32 bits (`pmuludq` reads nothing else, so what the high halves
/// hold never reaches a result): the hash, the affine map a·d + c < b² from the 32 × 32 →
/// 64-bit products, its remainder mod b by [`AffineBlock::mod_mul`] when `block.int_mod`
/// holds (else by the f64 quotient), and N = Σ digit·weight in 64-bit sums. So it gives the
/// bits of the integer definition.
#[inline(always)]
fn digits<V: Lanes>(block: &AffineBlock, i: u64) -> [f32; 8] {
    if block.int_mod {
        digits_by::<V, true>(block, i)
    } else {
        digits_by::<V, false>(block, i)
    }
}

/// [`digits`], the remainder mod b by the integer multiply (`INT_MOD`) or by the f64 quotient.
#[inline(always)]
fn digits_by<V: Lanes, const INT_MOD: bool>(block: &AffineBlock, i: u64) -> [f32; 8] {
    let two52 = V::splat(TWO52);
    let half = V::splat(0.5);
    let low = V::splat_i(0xffff_ffff);
    let (m1, m2) = (V::splat_i(0x7feb_352d), V::splat_i(0x846c_a68b));
    let quot = |x: V, inv: V| x.add(half).mul(inv).trunc();
    // integers below 2^52 between the two forms, by the bits of x + 2^52: the low 32 bits of
    // `bits` hold the integer, the high ones the exponent (harmless, as above)
    let to_f64 = |v: V::I| V::from_bits(V::or(v, two52.bits())).sub(two52);
    let bits = |v: V| v.add(two52).bits();
    let x = V::splat(i as u32 as f64);
    // x + 2^52: prefix + 2^52 = (x + 2^52) − b^k·⌊x/b^k⌋ exactly, its bits the prefix
    let x52 = x.add(two52);
    let xh = x.add(half);
    let groups = 8 / V::W;
    // the most untabulated digits of a group's lanes
    let depth: [usize; 4] = std::array::from_fn(|g| {
        let lanes = block.lane_depth.iter().skip(g * V::W).take(V::W);
        lanes.copied().max().unwrap_or(0)
    });
    // per group: (⌊i/b^k⌋ for its next digit k, N so far)
    let mut s = [(x, V::splat_i(0)); 4];
    let mut idx = [0u64; 8];
    for (g, s) in s.iter_mut().enumerate().take(groups) {
        let rest = quot(x, V::load(&block.lead_inv, g * V::W));
        let prefix = x52.sub(rest.mul(V::load(&block.lead_pow, g * V::W)));
        V::store_i(V::and(prefix.bits(), low), &mut idx, g * V::W);
        *s = (rest, V::splat_i(0));
    }
    let lead: [f64; 8] = std::array::from_fn(|c| block.tables[(idx[c] + block.offset[c]) as usize]);
    let step = |s: &mut (V, V::I), at: usize, j: usize| {
        let (rest, n) = *s;
        let bf = V::load(&block.base, at);
        let bu = V::load_i(&block.base_u, at);
        // ⌊i/b^(k+1)⌋ and i mod b^k from i itself, so the digits do not wait on each other
        let q = xh.mul(V::load(&block.inv1[j], at)).trunc();
        let d = bits(rest.sub(q.mul(bf)));
        let prefix = x52.sub(rest.mul(V::load(&block.pow[j], at)));
        // the hash on the lanes' low halves: its shifts are 32-bit ones, so the high halves
        // (the bits of 2^52, the products' high words) never reach them
        let mut h = V::xor(prefix.bits(), V::load_i(&block.key[j], at));
        h = V::xor(h, V::shr32::<16>(h));
        h = V::mul32(h, m1);
        h = V::xor(h, V::shr32::<15>(h));
        h = V::mul32(h, m2);
        h = V::xor(h, V::shr32::<16>(h));
        // t = h·b; c = t ≫ 32, a − 1 = ((t mod 2^32)·(b − 1)) ≫ 32
        let t = V::mul32(h, bu);
        let c = V::shr::<32>(t);
        let a1 = V::shr::<32>(V::mul32(t, V::load_i(&block.base_m1, at)));
        // y = (a − 1)·d + (d + c) = a·d + c < b² in the low 32 bits, then mod b
        let y = V::add_i(V::mul32(a1, d), V::add_i(d, c));
        let digit = if INT_MOD {
            V::shr::<32>(V::mul32(V::mul32(y, V::load_i(&block.mod_mul, at)), bu))
        } else {
            let y = to_f64(V::and(y, low));
            bits(y.sub(quot(y, V::load(&block.inv_base, at)).mul(bf)))
        };
        let w = V::load_i(&block.weight_u[j], at);
        *s = (q, V::add_i(n, V::mul32(digit, w)));
    };
    for (g, s) in s.iter_mut().enumerate().take(groups) {
        for j in 0..depth[g] {
            step(s, g * V::W, j);
        }
    }
    let mut v = [0.0f64; 8];
    for (g, s) in s.iter().enumerate().take(groups) {
        // N < 2^40
        let sum = V::load(&lead, g * V::W).add(to_f64(s.1));
        sum.mul(V::load(&block.to_24, g * V::W))
            .min(V::splat(16_777_215.0))
            .store(&mut v, g * V::W);
    }
    std::array::from_fn(|c| (v[c] as i32) as f32 * (1.0 / 16_777_216.0))
}
