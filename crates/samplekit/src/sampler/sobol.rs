//! `sobol`: one Sobol' sequence spread over the whole image (pbrt 4th ed., §8.7). With
//! 2^m ≥ max(width, height), the first m bits of dimensions 0 and 1 say which pixel a sample
//! lands in; the map from the low 2m index bits to those 2m bits is a bijection over GF(2)
//! (dimensions 0–1 of Sobol' are a (0,2)-sequence), inverted once at construction, so the
//! index of sample i of pixel p is (i ≪ 2m) | M⁻¹·(p ⊕ the contribution of i ≪ 2m): the
//! interval-to-index mapping of Grünschloß et al. The pixel offsets of every pixel form a
//! (0, log₂ spp, 2)-net. Dimensions 2, … take `scramble` none, shift, owen (default) or
//! owen-exact, per dimension; past 21,201 dimensions they are padded.
//!
//! Also home of [`sobol_bits`], the fast random-access Sobol' value used by the Sobol'-based
//! samplers: byte-indexed tables of the 64-bit-index columns for the first 64 dimensions (one
//! xor per nonzero index byte), a loop over index bits above that.

use super::{padded_1d, to_f32, Pattern, SamplerRequest};
use crate::error::Result;
use crate::lowdiscrepancy::owen::{dimension_seed, owen32, owen_exact32};
use crate::lowdiscrepancy::sobol_matrices::{columns64, SOBOL_MAX_DIM};
use std::sync::{Arc, OnceLock};

/// Dimensions with byte tables.
const TABLE_DIMS: usize = 64;

/// tables[dim][byte position][byte value] = xor of the top 32 bits of the columns selected.
fn tables() -> &'static [[[u32; 256]; 8]] {
    static T: OnceLock<Vec<[[u32; 256]; 8]>> = OnceLock::new();
    T.get_or_init(|| {
        (0..TABLE_DIMS)
            .map(|d| {
                let cols = columns64(d);
                let mut t = [[0u32; 256]; 8];
                for (b, tb) in t.iter_mut().enumerate() {
                    for (v, slot) in tb.iter_mut().enumerate() {
                        let mut x = 0u64;
                        for bit in 0..8 {
                            if v >> bit & 1 == 1 {
                                x ^= cols[b * 8 + bit];
                            }
                        }
                        *slot = (x >> 32) as u32;
                    }
                }
                t
            })
            .collect()
    })
}

/// The unscrambled Sobol' coordinate of `index` in dimension `dim` (< 21,201), as a 32-bit
/// fraction.
#[inline]
pub fn sobol_bits(index: u64, dim: usize) -> u32 {
    if dim < TABLE_DIMS {
        let t = &tables()[dim];
        let mut x = t[0][(index & 255) as usize]
            ^ t[1][(index >> 8 & 255) as usize]
            ^ t[2][(index >> 16 & 255) as usize]
            ^ t[3][(index >> 24 & 255) as usize];
        if index >> 32 != 0 {
            for b in 4..8 {
                x ^= t[b][(index >> (8 * b) & 255) as usize];
            }
        }
        return x;
    }
    let cols = columns64(dim);
    let mut x = 0u64;
    let mut i = index;
    let mut c = 0;
    while i != 0 {
        if i & 1 == 1 {
            x ^= cols[c];
        }
        i >>= 1;
        c += 1;
    }
    (x >> 32) as u32
}

/// A base-2 scrambling of a 32-bit fraction, keyed per dimension.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Scrambler {
    None,
    Shift,
    Owen,
    OwenExact,
}

impl Scrambler {
    pub(crate) fn parse(name: &str) -> Scrambler {
        match name {
            "none" => Scrambler::None,
            "shift" => Scrambler::Shift,
            "owen-exact" => Scrambler::OwenExact,
            _ => Scrambler::Owen,
        }
    }
    #[inline]
    pub(crate) fn apply(self, x: u32, key: u64) -> u32 {
        match self {
            Scrambler::None => x,
            Scrambler::Shift => x ^ (key >> 32) as u32,
            Scrambler::Owen => owen32(x, key as u32),
            Scrambler::OwenExact => owen_exact32(x, key),
        }
    }
}

/// The global Sobol' sampler.
pub struct GlobalSobol {
    spp: u32,
    seed: u64,
    m: u32,
    scrambler: Scrambler,
    /// M⁻¹ as 2m columns of 2m bits.
    inverse: Vec<u64>,
}

impl GlobalSobol {
    pub fn new(req: &SamplerRequest) -> GlobalSobol {
        let side = req.resolution[0].max(req.resolution[1]);
        let m = side.next_power_of_two().trailing_zeros();
        let inverse = invert(&forward_matrix(m), 2 * m);
        GlobalSobol {
            spp: req.spp,
            seed: req.seed,
            m,
            scrambler: Scrambler::parse(req.options.str_or("scramble", "owen")),
            inverse,
        }
    }

    /// The global index of sample `index` of `pixel`.
    pub fn global_index(&self, pixel: [u32; 2], index: u32) -> u64 {
        let m = self.m;
        if m == 0 {
            return index as u64;
        }
        let high = (index as u64) << (2 * m);
        let top = |x: u32| (x >> (32 - m)) as u64;
        let target = (pixel[0] as u64 ^ top(sobol_bits(high, 0)))
            | (pixel[1] as u64 ^ top(sobol_bits(high, 1))) << m;
        let mut low = 0u64;
        for (c, &col) in self.inverse.iter().enumerate() {
            if target >> c & 1 == 1 {
                low ^= col;
            }
        }
        high | low
    }

    fn value(&self, h: u64, dim: u32, pixel: [u32; 2], index: u32) -> f32 {
        if dim as usize >= SOBOL_MAX_DIM {
            return padded_1d(pixel, index, dim, self.spp, self.seed);
        }
        let key = dimension_seed(self.seed, dim as u64, 0x676c_6f62);
        to_f32(self.scrambler.apply(sobol_bits(h, dim as usize), key))
    }
}

/// The GF(2) matrix from the low 2m index bits to (first m bits of dimension 0) | (first m
/// bits of dimension 1) ≪ m, as 2m columns.
fn forward_matrix(m: u32) -> Vec<u64> {
    (0..2 * m)
        .map(|c| {
            let x = sobol_bits(1u64 << c, 0) >> (32 - m);
            let y = sobol_bits(1u64 << c, 1) >> (32 - m);
            x as u64 | (y as u64) << m
        })
        .collect()
}

/// The inverse of an invertible k×k GF(2) matrix given by columns, by Gauss–Jordan
/// elimination on [A | I].
fn invert(cols: &[u64], k: u32) -> Vec<u64> {
    let k = k as usize;
    // rows of A and of the identity
    let mut a: Vec<u64> = (0..k)
        .map(|r| (0..k).fold(0u64, |acc, c| acc | (cols[c] >> r & 1) << c))
        .collect();
    let mut inv: Vec<u64> = (0..k).map(|r| 1u64 << r).collect();
    for c in 0..k {
        let p = (c..k).find(|&r| a[r] >> c & 1 == 1).unwrap_or(c);
        a.swap(c, p);
        inv.swap(c, p);
        for r in 0..k {
            if r != c && a[r] >> c & 1 == 1 {
                a[r] ^= a[c];
                inv[r] ^= inv[c];
            }
        }
    }
    // back to columns
    (0..k)
        .map(|c| (0..k).fold(0u64, |acc, r| acc | (inv[r] >> c & 1) << r))
        .collect()
}

pub(super) fn build(req: &SamplerRequest) -> Result<Arc<dyn Pattern>> {
    Ok(Arc::new(GlobalSobol::new(req)))
}

impl Pattern for GlobalSobol {
    fn spp(&self) -> u32 {
        self.spp
    }
    fn pixel_2d(&self, pixel: [u32; 2], index: u32) -> [f32; 2] {
        let h = self.global_index(pixel, index);
        // the bits after the first m: the position inside the pixel
        let off = |x: u32| to_f32(x.checked_shl(self.m).unwrap_or(0));
        [off(sobol_bits(h, 0)), off(sobol_bits(h, 1))]
    }
    fn sample_1d(&self, pixel: [u32; 2], index: u32, dim: u32) -> f32 {
        self.value(self.global_index(pixel, index), dim, pixel, index)
    }
    fn sample_2d(&self, pixel: [u32; 2], index: u32, dim: u32) -> [f32; 2] {
        let h = self.global_index(pixel, index);
        [
            self.value(h, dim, pixel, index),
            self.value(h, dim + 1, pixel, index),
        ]
    }
}
