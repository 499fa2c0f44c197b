//! Bit reversal by GFNI.

use std::arch::x86_64::*;

/// `x.reverse_bits()` in three instructions: GFNI reverses the bits of every byte (the affine
/// map whose matrix has row j = bit j), then the bytes are swapped.
#[target_feature(enable = "gfni,sse2")]
#[inline]
pub(crate) fn reverse_bits_gfni(x: u64) -> u64 {
    let v = _mm_cvtsi64_si128(x as i64);
    let r = _mm_gf2p8affine_epi64_epi8::<0>(v, _mm_set1_epi64x(0x8040_2010_0804_0201u64 as i64));
    (_mm_cvtsi128_si64(r) as u64).swap_bytes()
}
