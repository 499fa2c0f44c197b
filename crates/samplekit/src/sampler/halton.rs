//! `halton`: one Halton sequence spread over the whole image (pbrt 4th ed., §8.6). Dimension 0
//! (base 2) scaled by 2^j and dimension 1 (base 3) scaled by 3^k cover the image, with
//! 2^j ≥ width and 3^k ≥ height taken from the real resolution — not capped at 128 as in
//! pbrt-v4, whose pattern therefore repeats every 128 pixels on larger images. The sample
//! indices of a pixel (x, y) are h₀ + i·(2^j 3^k), where h₀ solves h₀ ≡ rev₂(x) (mod 2^j) and
//! h₀ ≡ rev₃(y) (mod 3^k) by the Chinese remainder theorem (rev: the digit reversal that
//! inverts the radical inverse). Dimensions 2, 3, … use the next primes with `scramble`
//! `none`, `permute` (random digit permutations, the default) or `owen`; the pixel dimensions
//! are left unscrambled so they stay in the pixel. Past the 10,000th prime, dimensions are
//! padded (see the module docs). Cost: one radical inverse per value, O(log_b index) digits.

use super::{f64_to_f32, padded_1d, Pattern, SamplerRequest};
use crate::error::Result;
use crate::lowdiscrepancy::radical_inverse::{
    inverse_radical_inverse, owen_radical_inverse, permuted_radical_inverse, radical_inverse,
};
use crate::math::hash::hash2;
use crate::math::primes::prime;
use std::sync::Arc;

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Kind {
    None,
    Permute,
    Owen,
}

/// The global Halton sampler (public for its index arithmetic, which the tests check).
pub struct Halton {
    spp: u32,
    seed: u64,
    kind: Kind,
    /// 2^j and 3^k, and their exponents.
    scale: [u64; 2],
    exp: [u32; 2],
    /// scale[1]·(scale[1]⁻¹ mod scale[0]) and scale[0]·(scale[0]⁻¹ mod scale[1]).
    crt: [u128; 2],
}

/// The inverse of a modulo m (a and m coprime), by the extended Euclidean algorithm.
fn inverse_mod(a: u64, m: u64) -> u64 {
    let (mut r0, mut r1) = (a as i128 % m as i128, m as i128);
    let (mut s0, mut s1) = (1i128, 0i128);
    while r1 != 0 {
        let q = r0 / r1;
        (r0, r1) = (r1, r0 - q * r1);
        (s0, s1) = (s1, s0 - q * s1);
    }
    s0.rem_euclid(m as i128) as u64
}

impl Halton {
    pub fn new(req: &SamplerRequest) -> Halton {
        let mut scale = [1u64, 1u64];
        let mut exp = [0u32, 0u32];
        for (axis, base) in [2u64, 3].into_iter().enumerate() {
            while scale[axis] < req.resolution[axis] as u64 {
                scale[axis] *= base;
                exp[axis] += 1;
            }
        }
        let crt = [
            scale[1] as u128 * inverse_mod(scale[1] % scale[0].max(1), scale[0]) as u128,
            scale[0] as u128 * inverse_mod(scale[0] % scale[1].max(1), scale[1]) as u128,
        ];
        let kind = match req.options.str_or("scramble", "permute") {
            "none" => Kind::None,
            "owen" => Kind::Owen,
            _ => Kind::Permute,
        };
        Halton {
            spp: req.spp,
            seed: req.seed,
            kind,
            scale,
            exp,
            crt,
        }
    }

    /// The number of consecutive indices that visit every pixel once: 2^j·3^k.
    pub fn stride(&self) -> u64 {
        self.scale[0] * self.scale[1]
    }

    /// The global index of sample `index` of `pixel`.
    pub fn global_index(&self, pixel: [u32; 2], index: u32) -> u64 {
        let a = inverse_radical_inverse(2, pixel[0] as u64, self.exp[0]) as u128;
        let b = inverse_radical_inverse(3, pixel[1] as u64, self.exp[1]) as u128;
        let stride = self.stride() as u128;
        let h0 = (a * self.crt[0] + b * self.crt[1]) % stride;
        (h0 + index as u128 * stride) as u64
    }

    /// The pixel a global index falls in (outside the image when the scales exceed it).
    pub fn pixel_of(&self, h: u64) -> [u64; 2] {
        [
            (radical_inverse(2, h) * self.scale[0] as f64) as u64,
            (radical_inverse(3, h) * self.scale[1] as f64) as u64,
        ]
    }

    fn dim(&self, h: u64, dim: u32, pixel: [u32; 2], index: u32) -> f32 {
        let Some(base) = prime(dim as usize) else {
            return padded_1d(pixel, index, dim, self.spp, self.seed);
        };
        let v = match self.kind {
            Kind::None => radical_inverse(base, h),
            Kind::Permute => permuted_radical_inverse(base, h, self.seed, dim as u64),
            Kind::Owen => owen_radical_inverse(base, h, hash2(self.seed, dim as u64)),
        };
        f64_to_f32(v)
    }
}

pub(super) fn build(req: &SamplerRequest) -> Result<Arc<dyn Pattern>> {
    Ok(Arc::new(Halton::new(req)))
}

impl Pattern for Halton {
    fn spp(&self) -> u32 {
        self.spp
    }
    fn pixel_2d(&self, pixel: [u32; 2], index: u32) -> [f32; 2] {
        let h = self.global_index(pixel, index);
        let off = |base: u32, axis: usize| {
            let v = radical_inverse(base, h) * self.scale[axis] as f64 - pixel[axis] as f64;
            f64_to_f32(v.clamp(0.0, 1.0))
        };
        [off(2, 0), off(3, 1)]
    }
    fn sample_1d(&self, pixel: [u32; 2], index: u32, dim: u32) -> f32 {
        self.dim(self.global_index(pixel, index), dim, pixel, index)
    }
    fn sample_2d(&self, pixel: [u32; 2], index: u32, dim: u32) -> [f32; 2] {
        let h = self.global_index(pixel, index);
        [
            self.dim(h, dim, pixel, index),
            self.dim(h, dim + 1, pixel, index),
        ]
    }
}
