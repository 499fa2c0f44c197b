//! `padded-sobol`: per pixel, each dimension pair is its own Owen-scrambled (0,2)-sequence
//! (Sobol' dimensions 0 and 1), decorrelated from the other pairs by shuffling the sample
//! index: sample i uses point π(i) with π a nested uniform scramble of i as an m-bit number
//! (m = log₂ spp), so every power-of-two prefix of the spp samples is an aligned block of the
//! sequence and hence a (0, k, 2)-net, in the pixel offsets and in every later pair (Burley
//! 2020, "Practical hash-based Owen scrambling"; pbrt-v4's PaddedSobolSampler uses a plain
//! random permutation, which keeps only the full set a net). Scrambles and shuffles are
//! hashed from (pixel, dimension, seed). spp must be a power of two (rounded up).

use super::sobol::owen_pair;
use super::{
    dim_hash, pairs_sharing, pixel_hash, to_f32, Sample, SamplerRequest, StatelessSampler,
};
use crate::error::Result;
use crate::lowdiscrepancy::owen::owen32;
use std::sync::Arc;

struct PaddedSobol {
    spp: u32,
    m: u32,
    seed: u64,
}

pub(super) fn build(req: &SamplerRequest) -> Result<Arc<dyn StatelessSampler>> {
    Ok(Arc::new(PaddedSobol {
        spp: req.spp,
        m: req.spp.trailing_zeros(),
        seed: req.seed,
    }))
}

impl PaddedSobol {
    /// The pair of sample `index` given the (pixel, dimension) hash `h`: the index shuffled,
    /// then the point of the scrambled (0,2)-sequence.
    #[inline(always)]
    fn pair_with(&self, h: u64, index: u32) -> [f32; 2] {
        let j = if self.m == 0 {
            0
        } else {
            owen32(index << (32 - self.m), h as u32) >> (32 - self.m)
        };
        let key = h.wrapping_mul(0xd1b5_4a32_d192_ed03) ^ (h >> 29);
        owen_pair(j as u64, key as u32, (key >> 32) as u32).map(to_f32)
    }
}

impl StatelessSampler for PaddedSobol {
    fn spp(&self) -> u32 {
        self.spp
    }
    fn key(&self, pixel: [u32; 2], _index: u32) -> u64 {
        pixel_hash(self.seed, pixel, 0x7073_6f62)
    }
    fn sample_2d(&self, s: &Sample, dim: u32) -> [f32; 2] {
        self.pair_with(dim_hash(s.key, dim), s.index)
    }
    fn pairs_all(&self, samples: &[Sample], dim: u32, out: &mut [[f32; 2]]) {
        // the key is the pixel's: one hash per pixel and dimension
        let same_key = |a: &Sample, b: &Sample| a.key == b.key;
        pairs_sharing(self, samples, dim, out, same_key, |first, out| {
            let h = dim_hash(first.key, dim);
            for (o, s) in out.iter_mut().zip(samples) {
                *o = self.pair_with(h, s.index);
            }
        })
    }
}
