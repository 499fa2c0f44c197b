//! `lhs`: a Latin hypercube per pixel. In every dimension the spp samples of a pixel fall one
//! per stratum [k/spp, (k+1)/spp), the stratum of sample i being a random-access permutation
//! (hashed from pixel, dimension and seed) of i; dimensions are permuted independently
//! (McKay, Beckman & Conover 1979; pbrt's padding in every dimension). `jitter=false` puts
//! each sample at its stratum's centre. Cost: one permutation and one hash per value.

use super::{
    dim_hash, pairs_sharing, pixel_hash, stratum_1d, stratum_in, Sample, SamplerRequest,
    StatelessSampler,
};
use crate::error::Result;
use crate::math::permutation::Permutation;
use std::sync::Arc;

struct Lhs {
    spp: u32,
    seed: u64,
    jitter: bool,
}

pub(super) fn build(req: &SamplerRequest) -> Result<Arc<dyn StatelessSampler>> {
    Ok(Arc::new(Lhs {
        spp: req.spp,
        seed: req.seed,
        jitter: req.opts()?.bool("jitter")?,
    }))
}

impl StatelessSampler for Lhs {
    fn spp(&self) -> u32 {
        self.spp
    }
    fn key(&self, pixel: [u32; 2], _index: u32) -> u64 {
        pixel_hash(self.seed, pixel, 0x6c6873)
    }
    fn pixel_2d(&self, s: &Sample) -> [f32; 2] {
        [self.sample_1d(s, 0), self.sample_1d(s, 1)]
    }
    fn sample_1d(&self, s: &Sample, dim: u32) -> f32 {
        stratum_1d(s.key, s.index, dim, self.spp, self.jitter)
    }
    fn sample_2d(&self, s: &Sample, dim: u32) -> [f32; 2] {
        [self.sample_1d(s, dim), self.sample_1d(s, dim + 1)]
    }
    fn pairs_all(&self, samples: &[Sample], dim: u32, out: &mut [[f32; 2]]) {
        // the key is the pixel's: one hash and permutation per pixel and dimension
        let same_key = |a: &Sample, b: &Sample| a.key == b.key;
        pairs_sharing(self, samples, dim, out, same_key, |first, out| {
            let (h0, h1) = (dim_hash(first.key, dim), dim_hash(first.key, dim + 1));
            let n = self.spp as u64;
            let (p0, p1) = (Permutation::new(n, h0), Permutation::new(n, h1));
            for (o, s) in out.iter_mut().zip(samples) {
                *o = [
                    stratum_in(&p0, h0, s.index, self.jitter),
                    stratum_in(&p1, h1, s.index, self.jitter),
                ];
            }
        })
    }
}
