//! `zsobol`: Ahmed & Wonka (2020, "Screen-space blue-noise diffusion of Monte Carlo sampling
//! error via hierarchical ordering of pixels"). The samples of the whole image are one
//! Owen-scrambled Sobol' (0,2)-sequence indexed in Morton order: sample i of pixel p has
//! Morton index (morton(p) ≪ log₂ spp) | i. Before indexing the sequence, every base-4 digit
//! of that index is replaced through one of the 24 permutations of {0,1,2,3}, chosen by a hash
//! of the digits above it, the dimension and the seed (a binary digit last when log₂ spp is
//! odd). Neighbouring pixels thus take complementary parts of the sequence, which makes the
//! error a blue noise across pixels, while the spp samples of a pixel (whose Morton indices
//! share their high digits) remain an aligned block of the sequence, a (0, log₂ spp, 2)-net
//! in every dimension pair. spp must be a power of two (rounded up).

use super::sobol::{owen_pair, owen_pair_with};
use super::{dim_hash, pairs_sharing, to_f32, Sample, SamplerRequest, StatelessSampler};
use crate::error::Result;
use crate::math::bits::morton2;
use crate::math::hash::mix64;
#[cfg(target_arch = "x86_64")]
use crate::simd::x86::gfni::reverse_bits_gfni;
use std::sync::Arc;

/// The 24 permutations of {0, 1, 2, 3}, in lexicographic order.
const PERMUTATIONS: [[u8; 4]; 24] = {
    let mut out = [[0u8; 4]; 24];
    let mut k = 0;
    let mut code = 0u32;
    // code = 64·t₀ + 16·t₁ + 4·t₂ + t₃ runs through the 4-tuples t in lexicographic order
    while code < 256 {
        let t = [
            (code >> 6) as u8,
            (code >> 4 & 3) as u8,
            (code >> 2 & 3) as u8,
            (code & 3) as u8,
        ];
        let seen = 1u32 << t[0] | 1 << t[1] | 1 << t[2] | 1 << t[3];
        if seen == 15 {
            out[k] = t;
            k += 1;
        }
        code += 1;
    }
    out
};

/// The permutation (an index into [`PERMUTATIONS`]) of a digit whose higher digits are
/// `higher`, for the dimension of `salt`: ⌊24·h/2^64⌋ for the multiplicative hash
/// h = (higher ⊕ salt)·⌊2^64/φ⌋.
#[inline(always)]
fn digit_permutation(higher: u64, salt: u64) -> usize {
    let x = (higher ^ salt).wrapping_mul(0x9e37_79b9_7f4a_7c15);
    ((x as u128 * 24) >> 64) as usize
}

struct ZSobol {
    spp: u32,
    log2_spp: u32,
    base4_digits: u32,
    seed_key: u64,
    /// [`ZSobol::keys_of`] of the first `KEYED_DIMS` dimensions, computed once.
    keys: Vec<(u64, u64)>,
    /// Whether the CPU has BMI1, BMI2 and GFNI (for [`ZSobol::pair`]).
    bmi2: bool,
}

/// Dimensions whose hash keys are tabulated.
const KEYED_DIMS: u32 = 64;

pub(super) fn build(req: &SamplerRequest) -> Result<Arc<dyn StatelessSampler>> {
    let side = req.resolution[0].max(req.resolution[1]).next_power_of_two();
    let log2_spp = req.spp.trailing_zeros();
    Ok(Arc::new(ZSobol::new(
        req.spp,
        side.trailing_zeros() + log2_spp.div_ceil(2),
        mix64(req.seed ^ 0x7a73_6f62),
    )))
}

impl ZSobol {
    fn new(spp: u32, base4_digits: u32, seed_key: u64) -> ZSobol {
        let mut z = ZSobol {
            spp,
            log2_spp: spp.trailing_zeros(),
            base4_digits,
            seed_key,
            keys: Vec::new(),
            #[cfg(target_arch = "x86_64")]
            // gfni(): GFNI detected and a level with BMI1 and BMI2 (detected) in use
            bmi2: crate::simd::gfni(),
            #[cfg(not(target_arch = "x86_64"))]
            bmi2: false,
        };
        z.keys = (0..KEYED_DIMS).map(|d| z.keys_of(d)).collect();
        z
    }

    /// The digit-permutation salt and the Owen scrambling keys of dimension `dim`.
    #[inline]
    fn keys_of(&self, dim: u32) -> (u64, u64) {
        (
            dim_hash(self.seed_key, dim),
            dim_hash(self.seed_key ^ 0x7a30, dim),
        )
    }

    #[inline(always)]
    fn keys(&self, dim: u32) -> (u64, u64) {
        match self.keys.get(dim as usize) {
            Some(&k) => k,
            None => self.keys_of(dim),
        }
    }

    /// The permuted sequence index of a Morton index for the dimension of `salt`.
    #[inline(always)]
    fn sequence_index(&self, morton: u64, salt: u64) -> u64 {
        // the digits below and above `split` in one loop, and the binary digit
        self.digits(morton, salt, 0, self.base4_digits) | self.low_digits(morton, salt, 0)
    }

    /// The first base-4 digit position (from the bottom) that lies wholly above the sample
    /// index bits: digits from here up depend on the pixel alone.
    #[inline(always)]
    fn split(&self) -> u32 {
        (self.log2_spp + (self.log2_spp & 1)) / 2
    }

    /// The permuted base-4 digits t in lo..hi of `morton` (t counted as in the module docs),
    /// for the dimension whose salt is `salt`.
    #[inline(always)]
    fn digits(&self, morton: u64, salt: u64, lo: u32, hi: u32) -> u64 {
        let odd = self.log2_spp & 1;
        let first = lo.max(odd);
        if first >= hi {
            return 0;
        }
        // from the lowest digit up: m holds the digits from t on, and each permuted digit is
        // or-ed in at bit 2t − odd
        let mut m = morton >> (2 * first - odd);
        let mut out = 0u64;
        let mut pos = 2 * first - odd;
        for _ in first..hi {
            let higher = m >> 2;
            let p = digit_permutation(higher, salt);
            out |= (PERMUTATIONS[p][(m & 3) as usize] as u64) << pos;
            pos += 2;
            m = higher;
        }
        out
    }

    /// The digits below `split`, and the binary digit when log₂ spp is odd.
    #[inline(always)]
    fn low_digits(&self, morton: u64, salt: u64, split: u32) -> u64 {
        let mut out = self.digits(morton, salt, 0, split);
        if self.log2_spp & 1 == 1 {
            let x = ((morton >> 1) ^ salt).wrapping_mul(0xd1b5_4a32_d192_ed03);
            out |= (morton & 1) ^ (x >> 63);
        }
        out
    }

    fn pair(&self, s: &Sample, dim: u32) -> [f32; 2] {
        #[cfg(target_arch = "x86_64")]
        if self.bmi2 {
            // SAFETY: `bmi2` is simd::gfni() at construction: GFNI detected, and a level at
            // or above AVX2, whose detection includes BMI1 and BMI2.
            return unsafe { self.pair_bmi2(s, dim) };
        }
        self.pair_with(s, dim, u64::reverse_bits)
    }

    /// [`Self::pair_with`] compiled with BMI2 (one-instruction variable shifts) and the bit
    /// reversal by GFNI.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "bmi1,bmi2,gfni,sse2")]
    unsafe fn pair_bmi2(&self, s: &Sample, dim: u32) -> [f32; 2] {
        self.pair_with(s, dim, |x| reverse_bits_gfni(x))
    }

    #[inline(always)]
    fn pair_with(&self, s: &Sample, dim: u32, reverse: impl Fn(u64) -> u64) -> [f32; 2] {
        let (salt, k) = self.keys(dim);
        let j = self.sequence_index(s.key, salt);
        owen_pair_with(j, k as u32, (k >> 32) as u32, reverse).map(to_f32)
    }
}

impl StatelessSampler for ZSobol {
    fn spp(&self) -> u32 {
        self.spp
    }
    fn key(&self, pixel: [u32; 2], index: u32) -> u64 {
        (morton2(pixel[0], pixel[1]) << self.log2_spp) | index as u64
    }
    fn sample_2d(&self, s: &Sample, dim: u32) -> [f32; 2] {
        self.pair(s, dim)
    }
    fn pixel_2d_all(&self, pixel: [u32; 2], out: &mut Vec<[f32; 2]>) {
        let start = out.len();
        out.resize(start + self.spp as usize, [0.0; 2]);
        self.pairs_of_pixel(pixel, 0..self.spp, 0, &mut out[start..]);
    }
    fn pairs_all(&self, samples: &[Sample], dim: u32, out: &mut [[f32; 2]]) {
        // samples of one pixel (samples_all's, or any of them): its digits once
        let same_pixel = |a: &Sample, b: &Sample| a.pixel == b.pixel;
        pairs_sharing(self, samples, dim, out, same_pixel, |first, out| {
            self.pairs_of_pixel(first.pixel, samples.iter().map(|s| s.index), dim, out)
        })
    }
}

impl ZSobol {
    /// Dimensions dim, dim + 1 of the samples `indices` of `pixel`: the digits above the
    /// sample index are the pixel's, so they are permuted once.
    fn pairs_of_pixel(
        &self,
        pixel: [u32; 2],
        indices: impl Iterator<Item = u32>,
        dim: u32,
        out: &mut [[f32; 2]],
    ) {
        let split = self.split();
        let base = morton2(pixel[0], pixel[1]) << self.log2_spp;
        let (salt, k) = self.keys(dim);
        let high = self.digits(base, salt, split, self.base4_digits);
        for (i, o) in indices.zip(out.iter_mut()) {
            let j = high | self.low_digits(base | i as u64, salt, split);
            *o = owen_pair(j, k as u32, (k >> 32) as u32).map(to_f32);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The digit permutation as the module docs define it, digit by digit from the top.
    fn digits_by_definition(z: &ZSobol, morton: u64, dim: u32, lo: u32, hi: u32) -> u64 {
        let odd = z.log2_spp & 1;
        let salt = dim_hash(z.seed_key, dim);
        let mut out = 0u64;
        for t in (lo.max(odd)..hi).rev() {
            let shift = 2 * t - odd;
            let digit = (morton >> shift) & 3;
            let p = digit_permutation(morton >> (shift + 2), salt);
            out |= (PERMUTATIONS[p][digit as usize] as u64) << shift;
        }
        out
    }

    #[test]
    fn permutation_table_is_the_24_permutations_in_order() {
        let mut lex = Vec::new();
        for c in 0..256u32 {
            let t = [c >> 6, c >> 4 & 3, c >> 2 & 3, c & 3].map(|v| v as u8);
            if t.iter().collect::<std::collections::HashSet<_>>().len() == 4 {
                lex.push(t);
            }
        }
        assert_eq!(lex.len(), 24);
        assert_eq!(PERMUTATIONS.to_vec(), lex);
        assert!(lex.windows(2).all(|w| w[0] < w[1]));
    }

    #[test]
    fn shifted_digit_loop_equals_the_definition() {
        for (side, spp) in [
            (1u32, 1u32),
            (64, 2),
            (1024, 16),
            (65536, 1 << 11),
            (65536, 1 << 24),
        ] {
            let z = ZSobol::new(
                spp,
                side.trailing_zeros() + spp.trailing_zeros().div_ceil(2),
                mix64(3 ^ 0x7a73_6f62),
            );
            let mut m = 0x1234_5678_9abc_def1u64;
            for dim in 0..20 {
                m = mix64(m) >> (64 - 2 * z.base4_digits.max(1));
                let split = z.split();
                for (lo, hi) in [(0, split), (split, z.base4_digits), (0, z.base4_digits)] {
                    assert_eq!(
                        z.digits(m, z.keys(dim).0, lo, hi),
                        digits_by_definition(&z, m, dim, lo, hi),
                        "side {side} spp {spp} dim {dim} lo {lo} hi {hi}"
                    );
                }
            }
        }
    }
}
