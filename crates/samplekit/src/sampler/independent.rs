//! `independent`: every value an independent uniform number, a counter-based hash of
//! (seed, pixel, sample index) mixed with the dimension. The baseline: no stratification,
//! error O(n^-½), white-noise error across pixels. Cost: one 64-bit mix per 2D value.

use super::{dim_hash, to_f32, Sample, SamplerRequest, StatelessSampler};
use crate::error::Result;
use crate::math::hash::hash3;
use std::sync::Arc;

struct Independent {
    spp: u32,
    seed: u64,
}

pub(super) fn build(req: &SamplerRequest) -> Result<Arc<dyn StatelessSampler>> {
    Ok(Arc::new(Independent {
        spp: req.spp,
        seed: req.seed,
    }))
}

impl StatelessSampler for Independent {
    fn spp(&self) -> u32 {
        self.spp
    }
    fn key(&self, pixel: [u32; 2], index: u32) -> u64 {
        hash3(
            self.seed,
            pixel[0] as u64 | (pixel[1] as u64) << 32,
            index as u64,
        )
    }
    fn sample_2d(&self, s: &Sample, dim: u32) -> [f32; 2] {
        // one hash gives both coordinates (24 bits each)
        let b = dim_hash(s.key, dim);
        [to_f32((b >> 32) as u32), to_f32(b as u32)]
    }
}
