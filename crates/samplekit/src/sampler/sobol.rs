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

use super::{dim_hash, padded_1d, to_f32, Sample, SamplerRequest, StatelessSampler};
use crate::error::Result;
use crate::lowdiscrepancy::owen::{lk_permute32, owen32, owen_exact32_top24, OwenExactTop24};
use crate::lowdiscrepancy::sobol_matrices::{columns64, SOBOL_MAX_DIM};
use crate::lowdiscrepancy::Scramble;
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

/// The tables with bit-reversed columns: their xor is the reversed coordinate, which is what
/// the Laine–Karras step of Owen scrambling wants ([`owen_pair`], [`owen_bits`]).
fn reversed_tables() -> &'static [[[u32; 256]; 8]] {
    static T: OnceLock<Vec<[[u32; 256]; 8]>> = OnceLock::new();
    T.get_or_init(|| {
        tables()
            .iter()
            .map(|t| {
                let mut r = [[0u32; 256]; 8];
                for b in 0..8 {
                    for v in 0..256 {
                        r[b][v] = t[b][v].reverse_bits();
                    }
                }
                r
            })
            .collect()
    })
}

/// The xor of one table entry per index byte (the high four only when nonzero).
#[inline]
fn xor_bytes(t: &[[u32; 256]; 8], index: u64) -> u32 {
    let mut x = t[0][(index & 255) as usize]
        ^ t[1][(index >> 8 & 255) as usize]
        ^ t[2][(index >> 16 & 255) as usize]
        ^ t[3][(index >> 24 & 255) as usize];
    if index >> 32 != 0 {
        for (b, tb) in t.iter().enumerate().skip(4) {
            x ^= tb[(index >> (8 * b) & 255) as usize];
        }
    }
    x
}

/// `owen32(sobol_bits(index, dim), key)` for dim < 64 with one bit reversal fewer.
#[inline]
fn owen_bits(index: u64, dim: usize, key: u32) -> u32 {
    lk_permute32(xor_bytes(&reversed_tables()[dim], index), key).reverse_bits()
}

/// Owen-scrambled dimensions 0 and 1 of the (0,2)-sequence at `index`, with keys k0 and k1:
/// the same bits as `owen32(sobol_bits(index, d), k_d)` with one bit reversal fewer.
/// Dimension 0 is the van der Corput sequence, whose reversed table is the identity on the
/// index's low 32 bits, and one 64-bit reversal reverses both words.
#[inline]
pub fn owen_pair(index: u64, k0: u32, k1: u32) -> [u32; 2] {
    owen_pair_with(index, k0, k1, u64::reverse_bits)
}

/// [`owen_pair`] with the 64-bit reversal given.
#[inline(always)]
pub(crate) fn owen_pair_with(
    index: u64,
    k0: u32,
    k1: u32,
    reverse: impl Fn(u64) -> u64,
) -> [u32; 2] {
    let a = lk_permute32(index as u32, k0) as u64;
    let b = lk_permute32(xor_bytes(&reversed_tables()[1], index), k1) as u64;
    let r = reverse(b << 32 | a);
    [(r >> 32) as u32, r as u32]
}

/// The unscrambled Sobol' coordinate of `index` in dimension `dim` (< 21,201), as a 32-bit
/// fraction.
#[inline]
pub fn sobol_bits(index: u64, dim: usize) -> u32 {
    if dim < TABLE_DIMS {
        return xor_bytes(&tables()[dim], index);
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

/// The scramblings of the global Sobol' sampler (dimensions 2 and up).
pub(crate) const SCRAMBLES: [Scramble; 4] = [
    Scramble::None,
    Scramble::Shift,
    Scramble::Owen,
    Scramble::OwenExact,
];

/// `x` scrambled by `kind` (one of [`SCRAMBLES`]) with the dimension's `key`; the exact Owen
/// scrambling of the 24 bits an f32 keeps.
#[inline]
pub(crate) fn scramble32(kind: Scramble, x: u32, key: u64) -> u32 {
    match kind {
        Scramble::Shift => x ^ (key >> 32) as u32,
        Scramble::Owen => owen32(x, key as u32),
        Scramble::OwenExact => owen_exact32_top24(x, key),
        _ => x,
    }
}

/// The global Sobol' sampler.
pub struct GlobalSobol {
    spp: u32,
    seed: u64,
    /// Scramble keys of the tabulated dimensions.
    keys: Vec<u64>,
    m: u32,
    scrambler: Scramble,
    /// With `owen-exact`, the tabulated dimensions' scramblings (their top 8 positions
    /// tabulated); empty otherwise.
    exact: Vec<OwenExactTop24>,
    /// M⁻¹ applied to each byte of the 2m-bit target: inverse[b][v].
    inverse: Vec<[u64; 256]>,
}

impl GlobalSobol {
    /// The global Sobol' sampler of a request.
    pub fn new(req: &SamplerRequest) -> Result<GlobalSobol> {
        let side = req.resolution[0].max(req.resolution[1]);
        let m = side.next_power_of_two().trailing_zeros();
        let cols = invert(&forward_matrix(m), 2 * m);
        let inverse = (0..(2 * m as usize).div_ceil(8))
            .map(|b| {
                let mut t = [0u64; 256];
                for (v, slot) in t.iter_mut().enumerate() {
                    for bit in 0..8 {
                        if v >> bit & 1 == 1 {
                            if let Some(c) = cols.get(b * 8 + bit) {
                                *slot ^= c;
                            }
                        }
                    }
                }
                t
            })
            .collect();
        let keys: Vec<u64> = (0..TABLE_DIMS as u32)
            .map(|d| dim_hash(req.seed, d))
            .collect();
        let scrambler = Scramble::parse(
            req.opts()?.choice("scramble")?,
            "the sobol sampler",
            &SCRAMBLES,
        )?;
        let exact = match scrambler {
            Scramble::OwenExact => keys.iter().map(|&k| OwenExactTop24::new(k)).collect(),
            _ => Vec::new(),
        };
        Ok(GlobalSobol {
            spp: req.spp,
            seed: req.seed,
            keys,
            m,
            scrambler,
            exact,
            inverse,
        })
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
        for (b, t) in self.inverse.iter().enumerate() {
            low ^= t[(target >> (8 * b) & 255) as usize];
        }
        high | low
    }

    fn value(&self, s: &Sample, dim: u32) -> f32 {
        if dim as usize >= SOBOL_MAX_DIM {
            return padded_1d(s, dim, self.spp, self.seed);
        }
        let d = dim as usize;
        if let Some(&key) = self.keys.get(d) {
            if self.scrambler == Scramble::Owen {
                return to_f32(owen_bits(s.key, d, key as u32));
            }
            return to_f32(scramble32(self.scrambler, sobol_bits(s.key, d), key));
        }
        let key = dim_hash(self.seed, dim);
        to_f32(scramble32(self.scrambler, sobol_bits(s.key, d), key))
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

pub(super) fn build(req: &SamplerRequest) -> Result<Arc<dyn StatelessSampler>> {
    Ok(Arc::new(GlobalSobol::new(req)?))
}

impl StatelessSampler for GlobalSobol {
    fn spp(&self) -> u32 {
        self.spp
    }
    fn key(&self, pixel: [u32; 2], index: u32) -> u64 {
        self.global_index(pixel, index)
    }
    fn pixel_2d(&self, s: &Sample) -> [f32; 2] {
        // the bits after the first m: the position inside the pixel
        let off = |x: u32| to_f32(x.checked_shl(self.m).unwrap_or(0));
        [off(sobol_bits(s.key, 0)), off(sobol_bits(s.key, 1))]
    }
    fn sample_1d(&self, s: &Sample, dim: u32) -> f32 {
        self.value(s, dim)
    }
    fn sample_2d(&self, s: &Sample, dim: u32) -> [f32; 2] {
        let d = dim as usize;
        if d + 1 >= TABLE_DIMS {
            return [self.value(s, dim), self.value(s, dim + 1)];
        }
        // both dimensions tabulated: the tables and keys looked up once, no per-value checks
        let (k0, k1) = (self.keys[d], self.keys[d + 1]);
        match self.scrambler {
            Scramble::Owen => [
                to_f32(owen_bits(s.key, d, k0 as u32)),
                to_f32(owen_bits(s.key, d + 1, k1 as u32)),
            ],
            Scramble::None | Scramble::Shift | Scramble::Lms | Scramble::Permute => {
                // (Lms and Permute are refused by `new`)
                let t = tables();
                let shift = |k: u64| {
                    if self.scrambler == Scramble::Shift {
                        (k >> 32) as u32
                    } else {
                        0
                    }
                };
                [
                    to_f32(xor_bytes(&t[d], s.key) ^ shift(k0)),
                    to_f32(xor_bytes(&t[d + 1], s.key) ^ shift(k1)),
                ]
            }
            Scramble::OwenExact => {
                let t = tables();
                let bits = [xor_bytes(&t[d], s.key), xor_bytes(&t[d + 1], s.key)];
                OwenExactTop24::pair([&self.exact[d], &self.exact[d + 1]], bits).map(to_f32)
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::lowdiscrepancy::sobol_matrices::columns32;

    #[cfg(target_arch = "x86_64")]
    #[test]
    fn gfni_reversal_equals_reverse_bits() {
        use crate::simd::x86::gfni::reverse_bits_gfni;
        if !crate::simd::gfni() {
            return;
        }
        for t in 0..10_000u64 {
            let x = crate::math::hash::mix64(t);
            // SAFETY: simd::gfni() held: GFNI was detected.
            assert_eq!(unsafe { reverse_bits_gfni(x) }, x.reverse_bits());
        }
    }

    #[test]
    fn fused_pairs_equal_the_values_one_at_a_time() {
        for scramble in ["none", "shift", "owen", "owen-exact"] {
            let mut options = crate::options::Options::new();
            options.set("scramble", crate::options::Value::Str(scramble.into()));
            let g = GlobalSobol::new(
                &SamplerRequest::new("sobol", 8)
                    .resolution([37, 20])
                    .seed(5)
                    .options(options)
                    .round_spp(true),
            )
            .unwrap();
            for (pixel, index) in [([0u32, 0u32], 0u32), ([36, 19], 7), ([5, 11], 3)] {
                let s = Sample {
                    pixel,
                    index,
                    key: g.key(pixel, index),
                };
                for dim in 2..70 {
                    let pair = g.sample_2d(&s, dim);
                    let one = [g.value(&s, dim), g.value(&s, dim + 1)];
                    assert_eq!(
                        pair.map(f32::to_bits),
                        one.map(f32::to_bits),
                        "{scramble} {dim}"
                    );
                }
            }
        }
    }

    #[test]
    fn fast_paths_equal_the_definition() {
        for index in [
            0u64,
            1,
            2,
            77,
            255,
            256,
            65_537,
            (1 << 32) + 5,
            u64::MAX >> 9,
        ] {
            for dim in [0usize, 1, 5, 63, 64, 300] {
                let cols = columns64(dim);
                let x = (0..64)
                    .filter(|&c| index >> c & 1 == 1)
                    .fold(0u64, |a, c| a ^ cols[c]);
                assert_eq!(sobol_bits(index, dim), (x >> 32) as u32, "{index} {dim}");
                if index < 1 << 32 {
                    let c32 = columns32(dim);
                    let y = (0..32)
                        .filter(|&c| index >> c & 1 == 1)
                        .fold(0u32, |a, c| a ^ c32[c]);
                    assert_eq!(sobol_bits(index, dim), y);
                }
            }
            let p = owen_pair(index, 11, 12);
            assert_eq!(
                p,
                [
                    owen32(sobol_bits(index, 0), 11),
                    owen32(sobol_bits(index, 1), 12)
                ]
            );
        }
        let m = forward_matrix(5);
        let inv = invert(&m, 10);
        for v in 0..1024u64 {
            let apply = |cols: &[u64], x: u64| {
                (0..10)
                    .filter(|&c| x >> c & 1 == 1)
                    .fold(0, |a, c| a ^ cols[c])
            };
            assert_eq!(apply(&inv, apply(&m, v)), v);
        }
    }
}
