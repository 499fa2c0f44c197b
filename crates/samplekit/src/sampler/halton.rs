//! `halton`: one Halton sequence spread over the whole image (pbrt 4th ed., §8.6). Dimension 0
//! (base 2) scaled by 2^j and dimension 1 (base 3) scaled by 3^k cover the image, with
//! 2^j ≥ width and 3^k ≥ height taken from the real resolution — not capped at 128 as in
//! pbrt-v4, whose pattern therefore repeats every 128 pixels on larger images. The sample
//! indices of a pixel (x, y) are h₀ + i·(2^j 3^k), where h₀ solves h₀ ≡ rev₂(x) (mod 2^j) and
//! h₀ ≡ rev₃(y) (mod 3^k) by the Chinese remainder theorem (rev: the digit reversal that
//! inverts the radical inverse). Dimensions 2, 3, … use the next primes with `scramble`
//! `none`, `permute` (random digit permutations, the default) or `owen` (nested random affine
//! digit permutations at f32 precision, [`NestedAffine`]: the same pair law as Owen's uniform
//! permutations, all digits computed in parallel); the pixel dimensions are left unscrambled so
//! they stay in the pixel. Past the 10,000th prime, dimensions are padded (see the module docs).
//! Cost: the global index once per sample; per value a blocked table lookup (dimensions below
//! 32, `none`/`permute`) or a digit loop; with `owen`, dimensions 2 … 25 come in blocks of
//! eight evaluated together ([`AffineBlock`]), which the cursor computes at the first of them
//! a renderer asks for.

use super::{f64_to_f32, padded_1d, Sample, SamplerRequest, StatelessSampler, BLOCK};
use crate::error::Result;
use crate::lowdiscrepancy::digit_permutation::DigitPermutations;
use crate::lowdiscrepancy::nested_affine::{AffineBlock, NestedAffine};
use crate::lowdiscrepancy::radical_inverse::{
    permuted_radical_inverse, radical_inverse, RadicalInverseTable,
};
use crate::lowdiscrepancy::Scramble;

/// Dimensions (from 2) with tabulated radical inverses.
const TABLE_DIMS: usize = 30;
use crate::math::hash::hash2;
use crate::math::primes::prime;
use std::sync::Arc;

/// The scramblings of the Halton sampler.
const SCRAMBLES: [Scramble; 3] = [Scramble::None, Scramble::Permute, Scramble::Owen];

/// The global Halton sampler (public for its index arithmetic, which the tests check).
pub struct Halton {
    spp: u32,
    seed: u64,
    kind: Scramble,
    /// Tabulated (permuted) radical inverses of dimensions 2..2 + TABLE_DIMS (none, permute).
    tables: Vec<RadicalInverseTable>,
    /// The Owen scrambles of dimensions 2..2 + TABLE_DIMS (owen), and the blocks of BLOCK of
    /// them from dimension 2 on (dimensions 2..10, 10..18, …).
    owen: Vec<NestedAffine>,
    owen_blocks: Vec<AffineBlock>,
    /// Blocks each table needs for the largest global index (stride · spp − 1).
    blocks: Vec<usize>,
    /// 2^j and 3^k, and their exponents.
    scale: [u64; 2],
    exp: [u32; 2],
    /// (2^j)⁻¹ mod 3^k, for h₀ = a + 2^j·((b − a)·(2^j)⁻¹ mod 3^k).
    inv2: u64,
    /// Φ₃, tabulated (the pixel offset in y).
    base3: RadicalInverseTable,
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
    /// The Halton sampler of a request (the scales 2^j ≥ width and 3^k ≥ height of its
    /// resolution).
    pub fn new(req: &SamplerRequest) -> Result<Halton> {
        let mut scale = [1u64, 1u64];
        let mut exp = [0u32, 0u32];
        for (axis, base) in [2u64, 3].into_iter().enumerate() {
            while scale[axis] < req.resolution[axis] as u64 {
                scale[axis] *= base;
                exp[axis] += 1;
            }
        }
        let inv2 = inverse_mod(scale[0] % scale[1], scale[1]);
        let kind = Scramble::parse(
            req.opts()?.choice("scramble")?,
            "the halton sampler",
            &SCRAMBLES,
        )?;
        let tables = if kind == Scramble::Owen {
            Vec::new()
        } else {
            (2..2 + TABLE_DIMS as u64)
                .map(|d| {
                    let base = prime(d as usize).unwrap_or(2);
                    let perms = (kind == Scramble::Permute)
                        .then(|| DigitPermutations::new(base, req.seed, d));
                    RadicalInverseTable::new(base, perms.as_ref())
                })
                .collect()
        };
        let owen = if kind == Scramble::Owen {
            (2..2 + TABLE_DIMS as u32)
                .map(|d| {
                    NestedAffine::new(prime(d as usize).unwrap_or(2), hash2(req.seed, d as u64))
                })
                .collect()
        } else {
            Vec::new()
        };
        let owen_blocks = owen
            .chunks_exact(BLOCK)
            .map(|c| AffineBlock::new(c.try_into().expect("a block")))
            .collect();
        let max_index = (scale[0] * scale[1]).saturating_mul(req.spp.max(1) as u64) - 1;
        let blocks = tables.iter().map(|t| t.blocks_for(max_index)).collect();
        Ok(Halton {
            blocks,
            spp: req.spp,
            seed: req.seed,
            kind,
            tables,
            owen,
            owen_blocks,
            scale,
            exp,
            inv2,
            base3: RadicalInverseTable::new(3, None),
        })
    }

    /// The number of consecutive indices that visit every pixel once: 2^j·3^k.
    pub fn stride(&self) -> u64 {
        self.scale[0] * self.scale[1]
    }

    /// The global index of sample `index` of `pixel`.
    pub fn global_index(&self, pixel: [u32; 2], index: u32) -> u64 {
        // h₀ ≡ a (mod 2^j), h₀ ≡ b (mod 3^k): h₀ = a + 2^j·t with t ≡ (b − a)(2^j)⁻¹ (mod 3^k);
        // every product stays below 3^22 < 2^64
        // digit reversals with constant bases (no run-time division)
        let a = if self.exp[0] == 0 {
            0
        } else {
            (pixel[0].reverse_bits() >> (32 - self.exp[0])) as u64
        };
        let mut b = 0u64;
        let mut y = pixel[1] as u64;
        for _ in 0..self.exp[1] {
            b = b * 3 + y % 3;
            y /= 3;
        }
        let m3 = self.scale[1];
        let diff = (b + m3 - a % m3) % m3;
        let t = diff * self.inv2 % m3;
        let h0 = a + self.scale[0] * t;
        h0 + index as u64 * self.stride()
    }

    /// The pixel a global index falls in (outside the image when the scales exceed it).
    pub fn pixel_of(&self, h: u64) -> [u64; 2] {
        [
            (radical_inverse(2, h) * self.scale[0] as f64) as u64,
            (radical_inverse(3, h) * self.scale[1] as f64) as u64,
        ]
    }

    #[inline(always)]
    fn dim(&self, s: &Sample, dim: u32) -> f32 {
        let h = s.key;
        if let Some(t) = self.tables.get(dim as usize - 2) {
            return f64_to_f32(t.eval_blocks(h, self.blocks[dim as usize - 2]));
        }
        if let Some(o) = self.owen.get(dim as usize - 2) {
            return o.eval(h);
        }
        let Some(base) = prime(dim as usize) else {
            return padded_1d(s, dim, self.spp, self.seed);
        };
        let v = match self.kind {
            // (only None, Permute and Owen pass `new`)
            Scramble::None | Scramble::Shift | Scramble::Lms | Scramble::OwenExact => {
                radical_inverse(base, h)
            }
            Scramble::Permute => permuted_radical_inverse(base, h, self.seed, dim as u64),
            // past the tabulated dimensions: no table built per value
            Scramble::Owen => {
                return NestedAffine::untabulated(base, hash2(self.seed, dim as u64)).eval(h)
            }
        };
        f64_to_f32(v)
    }
}

pub(super) fn build(req: &SamplerRequest) -> Result<Arc<dyn StatelessSampler>> {
    Ok(Arc::new(Halton::new(req)?))
}

impl StatelessSampler for Halton {
    fn spp(&self) -> u32 {
        self.spp
    }
    fn key(&self, pixel: [u32; 2], index: u32) -> u64 {
        self.global_index(pixel, index)
    }
    fn pixel_2d(&self, s: &Sample) -> [f32; 2] {
        // Φ_b(h)·b^k = (the pixel coordinate) + Φ_b(h div b^k): the offset is exact
        [
            f64_to_f32(radical_inverse(2, s.key >> self.exp[0])),
            f64_to_f32(self.base3.eval(s.key / self.scale[1])),
        ]
    }
    fn sample_1d(&self, s: &Sample, dim: u32) -> f32 {
        self.dim(s, dim)
    }
    fn blocks(&self) -> bool {
        self.kind == Scramble::Owen
    }
    fn block(&self, s: &Sample, dim: u32, out: &mut [f32; BLOCK]) -> Option<u32> {
        let q = (dim as usize - 2) / BLOCK;
        let b = self.owen_blocks.get(q)?;
        let dims = self.owen[q * BLOCK..(q + 1) * BLOCK]
            .try_into()
            .expect("a block");
        b.eval(dims, s.key, out);
        Some((2 + q * BLOCK) as u32)
    }
    fn sample_2d(&self, s: &Sample, dim: u32) -> [f32; 2] {
        [self.dim(s, dim), self.dim(s, dim + 1)]
    }
    fn pairs_all(&self, samples: &[Sample], dim: u32, out: &mut [[f32; 2]]) {
        let d = dim as usize - 2;
        let (Some(x), Some(y)) = (self.tables.get(d), self.tables.get(d + 1)) else {
            for (o, s) in out.iter_mut().zip(samples) {
                *o = self.sample_2d(s, dim);
            }
            return;
        };
        // both dimensions tabulated: each column's table and block count looked up once
        for (axis, t) in [x, y].into_iter().enumerate() {
            let keys = samples.iter().take(out.len()).map(|s| s.key);
            t.eval_blocks_each(self.blocks[d + axis], keys, |k, v| {
                out[k][axis] = f64_to_f32(v)
            });
        }
    }
    fn samples_all(&self, pixel: [u32; 2], out: &mut Vec<Sample>) {
        // h_i = h₀ + i·2^j·3^k: the CRT once per pixel
        let h0 = self.global_index(pixel, 0);
        let stride = self.stride();
        out.extend((0..self.spp).map(|i| Sample {
            pixel,
            index: i,
            key: h0 + i as u64 * stride,
        }));
    }
    fn pixel_2d_all(&self, pixel: [u32; 2], out: &mut Vec<[f32; 2]>) {
        // h_i = h₀ + i·2^j·3^k, so h_i ≫ j = (h₀ ≫ j) + i·3^k and h_i div 3^k = (h₀ div 3^k)
        // + i·2^j exactly: the CRT and the divisions once per pixel
        let h0 = self.global_index(pixel, 0);
        let (x0, y0) = (h0 >> self.exp[0], h0 / self.scale[1]);
        for i in 0..self.spp as u64 {
            out.push([
                f64_to_f32(radical_inverse(2, x0 + i * self.scale[1])),
                f64_to_f32(self.base3.eval(y0 + i * self.scale[0])),
            ]);
        }
    }
}
