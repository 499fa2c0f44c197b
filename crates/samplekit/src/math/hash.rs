//! Counter-based random numbers: a 64-bit finalizing mixer applied to a combination of the
//! inputs, so that the value for `(seed, dimension, index)` needs no state and no sequence.
//!
//! The mixer is the splitmix64 finalizer (Steele, Lea & Flood 2014, "Fast splittable
//! pseudorandom number generators", with Stafford's "variant 13" constants): a bijection of
//! u64 with full avalanche. Inputs are combined by mixing each word into the running state
//! with a distinct odd multiplier, so permuting the arguments changes the result.

/// The splitmix64 finalizer: a bijective 64-bit mixer with full avalanche.
#[inline]
pub fn mix64(mut x: u64) -> u64 {
    x ^= x >> 30;
    x = x.wrapping_mul(0xbf58_476d_1ce4_e5b9);
    x ^= x >> 27;
    x = x.wrapping_mul(0x94d0_49bb_1331_11eb);
    x ^ (x >> 31)
}

const K1: u64 = 0x9e37_79b9_7f4a_7c15; // 2^64 / golden ratio
const K2: u64 = 0xc2b2_ae3d_27d4_eb4f;
const K3: u64 = 0x1656_67b1_9e37_79f9;

/// Hash of two words.
#[inline]
pub fn hash2(a: u64, b: u64) -> u64 {
    mix64(mix64(a.wrapping_add(K1)) ^ b.wrapping_mul(K2))
}

/// Hash of three words.
#[inline]
pub fn hash3(a: u64, b: u64, c: u64) -> u64 {
    mix64(hash2(a, b) ^ c.wrapping_mul(K3))
}

/// Hash of four words.
#[inline]
pub fn hash4(a: u64, b: u64, c: u64, d: u64) -> u64 {
    mix64(hash3(a, b, c) ^ d.wrapping_mul(K1))
}

/// Maps 64 random bits to a uniform f64 in [0, 1) with 53 random bits: ⌊x / 2^11⌋ · 2^-53.
#[inline]
pub fn to_unit(x: u64) -> f64 {
    (x >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
}

/// The key of the random stream of `(seed, dim)`: [`uniform`] is the splitmix64 sequence
/// started at this key.
#[inline]
pub fn stream_key(seed: u64, dim: u64) -> u64 {
    hash2(seed, dim)
}

/// Element `index` of the splitmix64 stream with key `key`: mix64(key + (index + 1)·γ),
/// γ = 2^64/φ. Splitmix64 passes BigCrush (Steele, Lea & Flood 2014); one mixer per number.
#[inline]
pub fn stream_bits(key: u64, index: u64) -> u64 {
    mix64(key.wrapping_add(index.wrapping_add(1).wrapping_mul(K1)))
}

/// The independent uniform random number for `(seed, dim, index)`, in [0, 1):
/// `to_unit(stream_bits(stream_key(seed, dim), index))`.
#[inline]
pub fn uniform(seed: u64, dim: u64, index: u64) -> f64 {
    to_unit(stream_bits(stream_key(seed, dim), index))
}

/// A uniform integer in `0..n` from 64 random bits, by Lemire's multiply-shift
/// (bias below n / 2^64).
#[inline]
pub fn below(x: u64, n: u64) -> u64 {
    ((x as u128 * n as u128) >> 64) as u64
}

#[cfg(test)]
mod tests {
    use super::*;
    #[test]
    fn mixer_known_values_and_spread() {
        // splitmix64 output for state 0 after one increment is mix64(K1).
        assert_eq!(mix64(0x9e37_79b9_7f4a_7c15), 0xe220_a839_7b1d_cdaf);
        assert_ne!(hash2(1, 2), hash2(2, 1));
        assert_ne!(hash3(0, 0, 1), hash3(0, 1, 0));
    }
    #[test]
    fn uniform_mean_and_variance() {
        // Mean 1/2 and variance 1/12; with n = 2^16 the standard error of the mean is
        // sqrt(1/12/n) ≈ 0.00113, test at 5 sigma.
        let n = 1 << 16;
        let xs: Vec<f64> = (0..n).map(|i| uniform(7, 3, i)).collect();
        let mean = xs.iter().sum::<f64>() / n as f64;
        let var = xs.iter().map(|x| (x - mean) * (x - mean)).sum::<f64>() / n as f64;
        assert!((mean - 0.5).abs() < 5.0 * (1.0 / 12.0 / n as f64).sqrt());
        // Var of the sample variance of U(0,1) is (1/80 - 1/144)/n.
        assert!((var - 1.0 / 12.0).abs() < 5.0 * ((1.0 / 80.0 - 1.0 / 144.0) / n as f64).sqrt());
        assert!(xs.iter().all(|&x| (0.0..1.0).contains(&x)));
    }
}
