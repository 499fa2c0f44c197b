//! Exact per-bit Owen scrambling of 32-bit fractions with AVX-512: the 32 bit positions of a
//! fraction hashed in two vectors of 16 lanes.

use crate::lowdiscrepancy::owen::BIT_KEY_STEP;
use std::arch::x86_64::*;

/// `owen_exact32_scalar` (in `lowdiscrepancy::owen`) of N fractions, bit positions 0..16 and 16..32 of each in the
/// lanes of two vectors.
#[target_feature(enable = "avx512f,avx512dq")]
pub(crate) unsafe fn owen_exact32<const N: usize>(x: [u32; N], key: [u32; N]) -> [u32; N] {
    let m1 = _mm512_set1_epi32(0x7feb_352d);
    let m2 = _mm512_set1_epi32(0x846c_a68bu32 as i32);
    let mut out = x;
    for half in 0..2i32 {
        // p + 1 for the 16 positions of this half, and (p + 1)·step
        let p1 = _mm512_add_epi32(
            _mm512_setr_epi32(1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16),
            _mm512_set1_epi32(16 * half),
        );
        let steps = _mm512_mullo_epi32(p1, _mm512_set1_epi32(BIT_KEY_STEP as i32));
        for c in 0..N {
            let k = _mm512_add_epi32(_mm512_set1_epi32(key[c] as i32), steps);
            // a shift by 32 (p = 31) gives 0, as the definition's
            let mut v = _mm512_xor_si512(_mm512_srlv_epi32(_mm512_set1_epi32(x[c] as i32), p1), k);
            v = _mm512_xor_si512(v, _mm512_srli_epi32::<16>(v));
            v = _mm512_mullo_epi32(v, m1);
            v = _mm512_xor_si512(v, _mm512_srli_epi32::<15>(v));
            v = _mm512_mullo_epi32(v, m2);
            // the top bit of v ^ (v >> 16) is the top bit of v
            out[c] ^= (_mm512_movepi32_mask(v) as u32) << (16 * half);
        }
    }
    out
}
