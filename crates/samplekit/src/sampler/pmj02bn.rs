//! `pmj02bn`: progressive multi-jittered (0,2) samples per pixel with blue-noise
//! decorrelation across pixels (after Christensen, Kensler & Kilpatrick 2018 and Georgiev &
//! Fajardo 2016). At construction the sampler builds `SETS` PMJ02 sequences of spp points
//! (samplekit's own generator, seeded from the sampler's seed) and uses the fixed void-and-
//! cluster textures of [`crate::points::blue_noise`] (64×64, built once per process). Sample i
//! of a pixel, in dimension pair (k, k+1), is point i of sequence k mod `SETS`, digitally
//! shifted (xor of the 32-bit fractions) by the two texture values at the pixel, placed below
//! the first log₂ spp bits (textures and a toroidal offset chosen per dimension from the
//! seed). A digital shift maps elementary
//! intervals onto elementary intervals, so every power-of-two prefix of a pixel's samples
//! stays a (0, k, 2)-net; neighbouring pixels get well-spread shifts, so the error is a blue
//! noise across pixels. spp must be a power of two (rounded up), at most 2^16.

use super::{dim_hash, to_f32, Sample, SamplerRequest, StatelessSampler};
use crate::error::{Error, Result};
use crate::math::hash::{hash3, mix64};
use crate::points::blue_noise::blue_noise_texture;
use crate::points::{generate, GenerateRequest};
use std::sync::{Arc, OnceLock};

/// PMJ02 sequences per sampler.
const SETS: usize = 4;
/// Blue-noise textures and their side.
const TEXTURES: usize = 8;
const SIDE: usize = 64;
/// Largest spp.
pub const MAX_SPP: u32 = 1 << 16;

fn textures() -> &'static Vec<Vec<u32>> {
    static T: OnceLock<Vec<Vec<u32>>> = OnceLock::new();
    T.get_or_init(|| {
        (0..TEXTURES as u64)
            .map(|s| {
                blue_noise_texture(SIDE, 0x626c_7565 + s)
                    .expect("64 is a valid size")
                    .iter()
                    .map(|&v| (v * 4_294_967_296.0) as u32)
                    .collect()
            })
            .collect()
    })
}

struct Pmj02Bn {
    spp: u32,
    m: u32,
    seed_key: u64,
    /// SETS sequences of spp points as 32-bit fractions (x, y).
    sets: Vec<Vec<[u32; 2]>>,
}

pub(super) fn build(req: &SamplerRequest) -> Result<Arc<dyn StatelessSampler>> {
    if req.spp > MAX_SPP {
        return Err(Error::range(
            "spp",
            req.spp,
            format!("1..={MAX_SPP} for pmj02bn"),
        ));
    }
    let mut sets = Vec::with_capacity(SETS);
    for k in 0..SETS as u64 {
        let p = generate(
            &GenerateRequest::new("pmj02", req.spp as u64, 2).seed(hash3(req.seed, k, 0x706d6a)),
        )?;
        sets.push(
            (0..p.n)
                .map(|i| {
                    let r = p.row(i);
                    [
                        (r[0] * 4_294_967_296.0) as u32,
                        (r[1] * 4_294_967_296.0) as u32,
                    ]
                })
                .collect(),
        );
    }
    textures();
    Ok(Arc::new(Pmj02Bn {
        spp: req.spp,
        m: req.spp.trailing_zeros(),
        seed_key: mix64(req.seed ^ 0x626e),
        sets,
    }))
}

impl Pmj02Bn {
    /// The texture value of texture `t` at the pixel, offset per (seed, dim).
    #[inline]
    fn shift(&self, pixel: [u32; 2], h: u64, t: usize) -> u32 {
        let h = h >> (12 * (t & 1));
        let x = (pixel[0] as usize + (h & 63) as usize) % SIDE;
        let y = (pixel[1] as usize + (h >> 6 & 63) as usize) % SIDE;
        textures()[t][y * SIDE + x]
    }

    fn pair(&self, s: &Sample, dim: u32) -> [f32; 2] {
        let p = self.sets[dim as usize % SETS][s.index as usize];
        let t0 = (2 * dim as usize) % TEXTURES;
        let h = dim_hash(self.seed_key, dim);
        // the texture value enters below the first m bits: the top bits of a digital shift only
        // permute the strata of the net (the error hardly changes), the lower ones move every
        // point inside its finest elementary interval, so the error follows the blue-noise
        // value smoothly and inherits its spectrum
        let k = |v: u32| v.checked_shr(self.m).unwrap_or(0);
        [
            to_f32(p[0] ^ k(self.shift(s.pixel, h, t0))),
            to_f32(p[1] ^ k(self.shift(s.pixel, h, t0 + 1))),
        ]
    }
}

impl StatelessSampler for Pmj02Bn {
    fn spp(&self) -> u32 {
        self.spp
    }
    fn key(&self, _pixel: [u32; 2], _index: u32) -> u64 {
        0
    }
    fn sample_2d(&self, s: &Sample, dim: u32) -> [f32; 2] {
        self.pair(s, dim)
    }
}
