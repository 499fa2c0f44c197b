//! `lhs`: a Latin hypercube per pixel. In every dimension the spp samples of a pixel fall one
//! per stratum [k/spp, (k+1)/spp), the stratum of sample i being a random-access permutation
//! (hashed from pixel, dimension and seed) of i; dimensions are permuted independently
//! (McKay, Beckman & Conover 1979; pbrt's padding in every dimension). `jitter=false` puts
//! each sample at its stratum's centre. Cost: one permutation and one hash per value.

use super::{stratum_1d, Pattern, SamplerRequest};
use crate::error::Result;
use std::sync::Arc;

struct Lhs {
    spp: u32,
    seed: u64,
    jitter: bool,
}

pub(super) fn build(req: &SamplerRequest) -> Result<Arc<dyn Pattern>> {
    Ok(Arc::new(Lhs {
        spp: req.spp,
        seed: req.seed,
        jitter: req.options.bool_or("jitter", true),
    }))
}

impl Pattern for Lhs {
    fn spp(&self) -> u32 {
        self.spp
    }
    fn pixel_2d(&self, pixel: [u32; 2], index: u32) -> [f32; 2] {
        [
            self.sample_1d(pixel, index, 0),
            self.sample_1d(pixel, index, 1),
        ]
    }
    fn sample_1d(&self, pixel: [u32; 2], index: u32, dim: u32) -> f32 {
        stratum_1d(pixel, index, dim, self.spp, self.seed, self.jitter)
    }
    fn sample_2d(&self, pixel: [u32; 2], index: u32, dim: u32) -> [f32; 2] {
        [
            self.sample_1d(pixel, index, dim),
            self.sample_1d(pixel, index, dim + 1),
        ]
    }
}
