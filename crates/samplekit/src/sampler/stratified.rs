//! `stratified`: jittered stratification per pixel (pbrt 4th ed., §8.5). A 2D request uses an
//! x·y grid of strata with x·y = spp (x the largest divisor of spp not above √spp) and a 1D
//! request spp strata; sample i takes stratum π(i) of a random-access permutation hashed from
//! (pixel, dimension, seed), so dimensions are padded: independent of each other. Each sample
//! is jittered inside its stratum (`jitter=false`: the centre). Error O(n^-¾) for 2D
//! discontinuities, O(n^-1) for smooth 2D integrands (Mitchell 1996).

use super::{
    dim_hash, f64_to_f32, pairs_sharing, pixel_hash, stratum_1d, Sample, SamplerRequest,
    StatelessSampler,
};
use crate::error::Result;
use crate::math::hash::mix64;
use crate::math::permutation::Permutation;
use std::sync::Arc;

struct Stratified {
    spp: u32,
    nx: u32,
    ny: u32,
    seed: u64,
    jitter: bool,
}

pub(super) fn build(req: &SamplerRequest) -> Result<Arc<dyn StatelessSampler>> {
    let spp = req.spp;
    let mut nx = (spp as f64).sqrt() as u32;
    while !spp.is_multiple_of(nx) {
        nx -= 1;
    }
    Ok(Arc::new(Stratified {
        spp,
        nx,
        ny: spp / nx,
        seed: req.seed,
        jitter: req.opts()?.bool("jitter")?,
    }))
}

impl StatelessSampler for Stratified {
    fn spp(&self) -> u32 {
        self.spp
    }
    fn key(&self, pixel: [u32; 2], _index: u32) -> u64 {
        pixel_hash(self.seed, pixel, 0x7374_7261)
    }
    fn sample_1d(&self, s: &Sample, dim: u32) -> f32 {
        stratum_1d(s.key, s.index, dim, self.spp, self.jitter)
    }
    fn sample_2d(&self, s: &Sample, dim: u32) -> [f32; 2] {
        self.pair_with(dim_hash(s.key, dim) ^ 0x3241, s.index)
    }
    fn pairs_all(&self, samples: &[Sample], dim: u32, out: &mut [[f32; 2]]) {
        // the key is the pixel's: one hash and permutation per pixel and dimension
        let same_key = |a: &Sample, b: &Sample| a.key == b.key;
        pairs_sharing(self, samples, dim, out, same_key, |first, out| {
            let h = dim_hash(first.key, dim) ^ 0x3241;
            let perm = Permutation::new(self.spp as u64, h);
            for (o, s) in out.iter_mut().zip(samples) {
                *o = self.pair_in(&perm, h, s.index);
            }
        })
    }
}

impl Stratified {
    /// Sample `index`'s pair given the (pixel, dimension) hash `h`.
    #[inline]
    fn pair_with(&self, h: u64, index: u32) -> [f32; 2] {
        self.pair_in(&Permutation::new(self.spp as u64, h), h, index)
    }

    /// [`Self::pair_with`] given the permutation of the strata for `h`.
    #[inline(always)]
    fn pair_in(&self, perm: &Permutation, h: u64, index: u32) -> [f32; 2] {
        let st = perm.apply(index as u64) as u32;
        let (sx, sy) = (st % self.nx, st / self.nx);
        let (jx, jy) = if self.jitter {
            let r = mix64(h ^ (index as u64).wrapping_mul(0xd1b5_4a32_d192_ed03));
            (
                (r >> 40) as f64 / 16_777_216.0,
                ((r >> 16) & 0xff_ffff) as f64 / 16_777_216.0,
            )
        } else {
            (0.5, 0.5)
        };
        [
            f64_to_f32((sx as f64 + jx) / self.nx as f64),
            f64_to_f32((sy as f64 + jy) / self.ny as f64),
        ]
    }
}
