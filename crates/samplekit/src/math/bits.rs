//! Bit manipulation: reversal, Gray code, Morton (Z-order) codes.

/// Reverses the 32 bits of `x`: bit k moves to bit 31 − k. `reverse32(i) · 2^-32` is the
/// base-2 radical inverse Φ₂(i) of a 32-bit index (van der Corput 1935).
#[inline]
pub fn reverse32(x: u32) -> u32 {
    x.reverse_bits()
}

/// Reverses the 64 bits of `x`: bit k moves to bit 63 − k.
#[inline]
pub fn reverse64(x: u64) -> u64 {
    x.reverse_bits()
}

/// The binary reflected Gray code g(i) = i ⊕ ⌊i/2⌋: consecutive codes differ in exactly one
/// bit, the lowest set bit of i + 1 (Gray 1953).
#[inline]
pub fn gray(i: u64) -> u64 {
    i ^ (i >> 1)
}

/// Spreads the low 32 bits of `x` to the even bit positions (bit k → bit 2k).
#[inline]
pub fn spread_bits(x: u32) -> u64 {
    let mut v = x as u64;
    v = (v | (v << 16)) & 0x0000_ffff_0000_ffff;
    v = (v | (v << 8)) & 0x00ff_00ff_00ff_00ff;
    v = (v | (v << 4)) & 0x0f0f_0f0f_0f0f_0f0f;
    v = (v | (v << 2)) & 0x3333_3333_3333_3333;
    v = (v | (v << 1)) & 0x5555_5555_5555_5555;
    v
}

/// The 2D Morton (Z-order) code: bits of x at even positions, bits of y at odd ones
/// (Morton 1966).
#[inline]
pub fn morton2(x: u32, y: u32) -> u64 {
    spread_bits(x) | (spread_bits(y) << 1)
}

/// The smallest k with 2^k ≥ n (k = 0 for n ≤ 1).
#[inline]
pub fn log2_ceil(n: u64) -> u32 {
    if n <= 1 {
        0
    } else {
        64 - (n - 1).leading_zeros()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    #[test]
    fn reversal_is_involution_and_matches_definition() {
        for x in [0u32, 1, 2, 3, 0x8000_0000, 0x1234_5678, u32::MAX] {
            let mut r = 0u32;
            for k in 0..32 {
                r |= ((x >> k) & 1) << (31 - k);
            }
            assert_eq!(reverse32(x), r);
            assert_eq!(reverse32(reverse32(x)), x);
        }
        assert_eq!(reverse64(1), 1 << 63);
    }
    #[test]
    fn gray_neighbours_differ_in_one_bit() {
        for i in 0..4096u64 {
            let d = gray(i) ^ gray(i + 1);
            assert_eq!(d.count_ones(), 1);
            assert_eq!(d, 1 << (i + 1).trailing_zeros());
        }
    }
    #[test]
    fn morton_interleaves() {
        assert_eq!(morton2(0b11, 0), 0b0101);
        assert_eq!(morton2(0, 0b11), 0b1010);
        assert_eq!(morton2(u32::MAX, u32::MAX), u64::MAX);
        assert_eq!(log2_ceil(1), 0);
        assert_eq!(log2_ceil(5), 3);
        assert_eq!(log2_ceil(8), 3);
    }
}
