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

use super::sobol::sobol_bits;
use super::{to_f32, Pattern, SamplerRequest};
use crate::error::Result;
use crate::lowdiscrepancy::owen::{dimension_seed, owen32};
use crate::math::bits::morton2;
use crate::math::hash::{hash3, mix64};
use std::sync::{Arc, OnceLock};

/// The 24 permutations of {0, 1, 2, 3}, in lexicographic order.
fn permutations() -> &'static [[u8; 4]; 24] {
    static P: OnceLock<[[u8; 4]; 24]> = OnceLock::new();
    P.get_or_init(|| {
        let mut out = [[0u8; 4]; 24];
        let mut k = 0;
        for a in 0..4u8 {
            for b in 0..4u8 {
                for c in 0..4u8 {
                    for d in 0..4u8 {
                        if a != b && a != c && a != d && b != c && b != d && c != d {
                            out[k] = [a, b, c, d];
                            k += 1;
                        }
                    }
                }
            }
        }
        out
    })
}

struct ZSobol {
    spp: u32,
    log2_spp: u32,
    base4_digits: u32,
    seed: u64,
}

pub(super) fn build(req: &SamplerRequest) -> Result<Arc<dyn Pattern>> {
    let side = req.resolution[0].max(req.resolution[1]).next_power_of_two();
    let log2_spp = req.spp.trailing_zeros();
    Ok(Arc::new(ZSobol {
        spp: req.spp,
        log2_spp,
        base4_digits: side.trailing_zeros() + log2_spp.div_ceil(2),
        seed: req.seed,
    }))
}

impl ZSobol {
    /// The permuted sequence index of (pixel, index) for dimension `dim`.
    fn sequence_index(&self, pixel: [u32; 2], index: u32, dim: u32) -> u64 {
        let morton = (morton2(pixel[0], pixel[1]) << self.log2_spp) | index as u64;
        let odd = self.log2_spp & 1;
        let perms = permutations();
        let salt = hash3(self.seed, dim as u64, 0x7a73_6f62);
        let mut out = 0u64;
        for t in (odd..self.base4_digits).rev() {
            let shift = 2 * t - odd;
            let digit = (morton >> shift) & 3;
            let higher = morton >> (shift + 2);
            let p = (mix64(higher ^ salt) >> 40) % 24;
            out |= (perms[p as usize][digit as usize] as u64) << shift;
        }
        if odd == 1 {
            out |= (morton & 1) ^ (mix64((morton >> 1) ^ salt ^ 0x6f64_64) & 1);
        }
        out
    }

    fn pair(&self, pixel: [u32; 2], index: u32, dim: u32) -> [f32; 2] {
        let j = self.sequence_index(pixel, index, dim);
        let k0 = dimension_seed(self.seed, dim as u64, 0x7a30);
        let k1 = dimension_seed(self.seed, dim as u64, 0x7a31);
        [
            to_f32(owen32(sobol_bits(j, 0), k0 as u32)),
            to_f32(owen32(sobol_bits(j, 1), k1 as u32)),
        ]
    }
}

impl Pattern for ZSobol {
    fn spp(&self) -> u32 {
        self.spp
    }
    fn pixel_2d(&self, pixel: [u32; 2], index: u32) -> [f32; 2] {
        self.pair(pixel, index, 0)
    }
    fn sample_1d(&self, pixel: [u32; 2], index: u32, dim: u32) -> f32 {
        self.pair(pixel, index, dim)[0]
    }
    fn sample_2d(&self, pixel: [u32; 2], index: u32, dim: u32) -> [f32; 2] {
        self.pair(pixel, index, dim)
    }
}
