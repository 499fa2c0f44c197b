//! Exact per-bit Owen scrambling of 32-bit fractions with AVX-512 (the 32 bit positions of a
//! fraction hashed in two vectors of 16 lanes) and with baseline SSE2, the portable level on
//! x86-64 (four positions per vector).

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

/// The low 32 bits of the lane products `v · c` (SSE2 has no 32-bit lane multiply: the even
/// and the odd lanes are multiplied to 64 bits and their low halves interleaved).
#[target_feature(enable = "sse2")]
#[inline]
fn mul_lo(v: __m128i, c: __m128i) -> __m128i {
    let even = _mm_mul_epu32(v, c);
    let odd = _mm_mul_epu32(_mm_srli_epi64::<32>(v), c);
    _mm_unpacklo_epi32(
        _mm_shuffle_epi32::<0b1000>(even),
        _mm_shuffle_epi32::<0b1000>(odd),
    )
}

/// The top bits of `lowbias32` of four lanes, lane l as bit l. The top bit of v ⊕ (v ≫ 16) is
/// that of v, so the last round is left out, and the second product's top bits are read from
/// its even and odd 64-bit halves without interleaving them.
#[target_feature(enable = "sse2")]
#[inline]
fn lowbias32_top_bits(v: __m128i) -> u32 {
    let v = _mm_xor_si128(v, _mm_srli_epi32::<16>(v));
    let v = mul_lo(v, _mm_set1_epi32(0x7feb_352d));
    let v = _mm_xor_si128(v, _mm_srli_epi32::<15>(v));
    let c = _mm_set1_epi32(0x846c_a68bu32 as i32);
    // bit 31 of lane 0 and lane 2's products are bits 0 and 2 of the mask, likewise lanes 1, 3
    let even = _mm_movemask_ps(_mm_castsi128_ps(_mm_mul_epu32(v, c))) as u32 & 0b101;
    let odd = _mm_movemask_ps(_mm_castsi128_ps(_mm_mul_epu32(_mm_srli_epi64::<32>(v), c)));
    even | (odd as u32 & 0b101) << 1
}

/// `owen_exact32_scalar` (in `lowdiscrepancy::owen`) at positions LOW..HIGH (multiples of
/// 4) of N fractions with SSE2 alone, which every x86-64 CPU has: positions p = LOW + 4r + l
/// in lane l of vector r, so `x >> (p + 1)` is one per-lane shift done once, by LOW + 1 + l,
/// and then a shift by 4r common to the lanes (SSE2 has no per-lane shifts).
#[target_feature(enable = "sse2")]
#[inline]
pub(crate) fn owen_exact32_sse2<const N: usize, const LOW: u32, const HIGH: u32>(
    x: [u32; N],
    key: [u32; N],
) -> [u32; N] {
    const { assert!(LOW.is_multiple_of(4) && HIGH.is_multiple_of(4) && LOW < HIGH && HIGH <= 32) };
    let step = |p: u32| (p + 1).wrapping_mul(BIT_KEY_STEP) as i32;
    std::array::from_fn(|c| {
        let v = x[c];
        let y = _mm_setr_epi32(
            (v >> (LOW + 1)) as i32,
            (v >> (LOW + 2)) as i32,
            (v >> (LOW + 3)) as i32,
            (v >> (LOW + 4)) as i32,
        );
        let k = _mm_set1_epi32(key[c] as i32);
        let mut flips = 0u32;
        let mut above = y;
        let mut p = LOW;
        while p < HIGH {
            let kp = _mm_add_epi32(
                k,
                _mm_setr_epi32(step(p), step(p + 1), step(p + 2), step(p + 3)),
            );
            flips |= lowbias32_top_bits(_mm_xor_si128(above, kp)) << p;
            above = _mm_srli_epi32::<4>(above);
            p += 4;
        }
        v ^ flips
    })
}
