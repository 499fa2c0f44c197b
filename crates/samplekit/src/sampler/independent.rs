//! `independent`: every value an independent uniform number, a counter-based hash of
//! (seed, pixel, sample index, dimension). The baseline: no stratification, error O(n^-½),
//! white-noise error across pixels. Cost: one 64-bit hash per value.

use super::{to_f32, Pattern, SamplerRequest};
use crate::error::Result;
use crate::math::hash::hash4;
use std::sync::Arc;

struct Independent {
    spp: u32,
    seed: u64,
}

pub(super) fn build(req: &SamplerRequest) -> Result<Arc<dyn Pattern>> {
    Ok(Arc::new(Independent {
        spp: req.spp,
        seed: req.seed,
    }))
}

impl Independent {
    #[inline]
    fn bits(&self, pixel: [u32; 2], index: u32, dim: u32) -> u64 {
        hash4(
            self.seed,
            pixel[0] as u64 | (pixel[1] as u64) << 32,
            index as u64,
            dim as u64,
        )
    }
}

impl Pattern for Independent {
    fn spp(&self) -> u32 {
        self.spp
    }
    fn pixel_2d(&self, pixel: [u32; 2], index: u32) -> [f32; 2] {
        self.sample_2d(pixel, index, 0)
    }
    fn sample_1d(&self, pixel: [u32; 2], index: u32, dim: u32) -> f32 {
        to_f32((self.bits(pixel, index, dim) >> 32) as u32)
    }
    fn sample_2d(&self, pixel: [u32; 2], index: u32, dim: u32) -> [f32; 2] {
        // one hash gives both coordinates (24 bits each)
        let b = self.bits(pixel, index, dim);
        [to_f32((b >> 32) as u32), to_f32(b as u32)]
    }
}
