//! Eight nested-affine Owen-scrambled radical inverses at once with AVX-512 (the kernel of
//! [`AffineBlock::eval`]): dimension c in lane c of every vector.

use crate::lowdiscrepancy::nested_affine::{AffineBlock, DEPTH};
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
