//! `padded-sobol`: per pixel, each dimension pair is its own Owen-scrambled (0,2)-sequence
//! (Sobol' dimensions 0 and 1), decorrelated from the other pairs by shuffling the sample
//! index: sample i uses point π(i) with π a nested uniform scramble of i as an m-bit number
//! (m = log₂ spp), so every power-of-two prefix of the spp samples is an aligned block of the
//! sequence and hence a (0, k, 2)-net, in the pixel offsets and in every later pair (Burley
//! 2020, "Practical hash-based Owen scrambling"; pbrt-v4's PaddedSobolSampler uses a plain
//! random permutation, which keeps only the full set a net). Scrambles and shuffles are
//! hashed from (pixel, dimension, seed). spp must be a power of two (rounded up).

use super::sobol::sobol_bits;
use super::{to_f32, Pattern, SamplerRequest};
use crate::error::Result;
use crate::lowdiscrepancy::owen::owen32;
use crate::math::hash::{hash4, mix64};
use std::sync::Arc;

struct PaddedSobol {
    spp: u32,
    m: u32,
    seed: u64,
}

pub(super) fn build(req: &SamplerRequest) -> Result<Arc<dyn Pattern>> {
    Ok(Arc::new(PaddedSobol {
        spp: req.spp,
        m: req.spp.trailing_zeros(),
        seed: req.seed,
    }))
}

impl PaddedSobol {
    /// (shuffled index, scramble key) of a pair.
    #[inline]
    fn setup(&self, pixel: [u32; 2], index: u32, dim: u32) -> (u64, u64) {
        let h = hash4(
            self.seed,
            pixel[0] as u64 | (pixel[1] as u64) << 32,
            dim as u64,
            0x7073_6f62,
        );
        let j = if self.m == 0 {
            0
        } else {
            owen32(index << (32 - self.m), h as u32) >> (32 - self.m)
        };
        (j as u64, mix64(h))
    }
}

impl Pattern for PaddedSobol {
    fn spp(&self) -> u32 {
        self.spp
    }
    fn pixel_2d(&self, pixel: [u32; 2], index: u32) -> [f32; 2] {
        self.sample_2d(pixel, index, 0)
    }
    fn sample_1d(&self, pixel: [u32; 2], index: u32, dim: u32) -> f32 {
        let (j, key) = self.setup(pixel, index, dim);
        to_f32(owen32(sobol_bits(j, 0), key as u32))
    }
    fn sample_2d(&self, pixel: [u32; 2], index: u32, dim: u32) -> [f32; 2] {
        let (j, key) = self.setup(pixel, index, dim);
        [
            to_f32(owen32(sobol_bits(j, 0), key as u32)),
            to_f32(owen32(sobol_bits(j, 1), (key >> 32) as u32)),
        ]
    }
}
