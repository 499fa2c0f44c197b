//! Sobol' sequence (Sobol' 1967, "On the distribution of points in a cube and the approximate
//! evaluation of integrals"), direction numbers of Joe & Kuo (2008), all 21,201 dimensions.
//!
//! Point i, dimension j: xⱼ(i) = ⊕ₖ iₖ vⱼₖ, the xor of the generator-matrix columns selected by
//! the bits of i (natural order), or of gray(i) = i ⊕ ⌊i/2⌋ (Gray-code order, scipy's order).
//! Bulk generation splits i into its top bits (xor computed once per block of 1024 indices)
//! and its low 10 bits (a 1024-entry table built by a Gray-code walk): one xor per point.
//!
//! Randomizations ([`Scramble`]): `none`; `shift` (xor a random word per dimension); `lms`
//! (Matoušek's linear matrix scramble of the columns + shift; scipy's `scramble=True`);
//! `owen` (hash-based nested uniform scrambling, Burley 2020); `owen-exact` (one hash per bit).
//! `shuffle` is Burley's (2020) padding: dimension j uses Sobol' dimension j mod 4 with the
//! index itself Owen-scrambled by a seed of group ⌊j/4⌋, so any number of dimensions is
//! available and each group of 4 is an independent (0,2)-sequence in every pair 0–1.
//!
//! Guarantees: for n = 2^m, every 2D projection of dimensions 0 and 1 is a (0,m,2)-net, for
//! `none`, `shift`, `lms`, `owen`, `owen-exact`. Precision: `bits` ≤ 32 uses 32-bit words
//! (2^32 points at most, coordinates on a 2^-32 grid); `bits` > 32 uses 64-bit words
//! (coordinates keep 53 bits in f64). Cost: O(1) per point in bulk, O(bits) random access.

use super::{scramble_option, GenerateRequest, PointSet};
use crate::error::{Error, Result};
use crate::lowdiscrepancy::owen::{
    dimension_seed, lk_permute32, owen32, owen64, owen_exact32, owen_exact64,
};
use crate::lowdiscrepancy::sobol_matrices::{columns32, columns64, SOBOL_MAX_DIM};
use crate::lowdiscrepancy::Scramble;
use crate::math::hash::hash3;

const SALT_SHIFT: u64 = 0x7368696674;
const SALT_OWEN: u64 = 0x6f77_656e;
const SALT_LMS: u64 = 0x6c6d73;
const SALT_SHUFFLE: u64 = 0x7368_7566;

/// The scramble kinds Sobol' accepts.
pub const SCRAMBLES: &[Scramble] = &[
    Scramble::None,
    Scramble::Shift,
    Scramble::Lms,
    Scramble::Owen,
    Scramble::OwenExact,
];

/// A configured Sobol' generator: random access by (index, dimension).
#[derive(Debug, Clone)]
pub struct Sobol {
    bits: u32,
    wide: bool,
    scramble: Scramble,
    gray: bool,
    shuffle: bool,
    /// Columns per dimension (32 or 64 words each), already LMS-scrambled for `lms`.
    cols32: Vec<u32>,
    cols64: Vec<u64>,
    /// Per-dimension shift masks (shift, lms) or seeds (owen, owen-exact), left-aligned.
    dim_keys: Vec<u64>,
    /// Index-shuffling seeds of the groups of 4 dimensions (`shuffle`).
    group_keys: Vec<u64>,
    /// For 32-bit Owen: the columns bit-reversed, so a point's reversed bits are the xor of
    /// these and the scramble needs one reversal instead of two.
    rcols32: Vec<u32>,
    /// Byte-lookup tables of `rcols32` for random access, built on first use.
    bytes32: std::sync::OnceLock<Vec<[u32; 1024]>>,
}

impl Sobol {
    /// A generator for `d` dimensions. `bits` in 1..=64; `gray` selects Gray-code order.
    pub fn new(
        d: usize,
        bits: u32,
        scramble: Scramble,
        seed: u64,
        gray: bool,
        shuffle: bool,
    ) -> Result<Self> {
        if !(1..=64).contains(&bits) {
            return Err(Error::range("bits", bits, "1..=64"));
        }
        if !SCRAMBLES.contains(&scramble) {
            return Err(
                Scramble::parse(scramble.name(), "pattern 'sobol'", SCRAMBLES).unwrap_err(),
            );
        }
        if !shuffle && d > SOBOL_MAX_DIM {
            return Err(Error::range(
                "d",
                d,
                format!("1..={SOBOL_MAX_DIM} for sobol (Joe-Kuo tables); shuffle=true pads any d"),
            ));
        }
        if shuffle && scramble == Scramble::Lms {
            return Err(Error::invalid(
                "scramble",
                "shuffle=true works with none, shift, owen and owen-exact, not lms",
            ));
        }
        let wide = bits > 32;
        let src_dims = if shuffle { d.min(4) } else { d };
        let (mut cols32, mut cols64) = (Vec::new(), Vec::new());
        if wide {
            cols64.reserve(src_dims * 64);
            for j in 0..src_dims {
                cols64.extend_from_slice(&columns64(j));
            }
        } else {
            cols32.reserve(src_dims * 32);
            for j in 0..src_dims {
                cols32.extend_from_slice(&columns32(j));
            }
        }
        let salt = match scramble {
            Scramble::Owen | Scramble::OwenExact => SALT_OWEN,
            _ => SALT_SHIFT,
        };
        let dim_keys: Vec<u64> = (0..d as u64)
            .map(|j| dimension_seed(seed, j, salt))
            .collect();
        if scramble == Scramble::Lms {
            for j in 0..src_dims {
                if wide {
                    lms_scramble(&mut cols64[j * 64..(j + 1) * 64], 64, seed, j as u64);
                } else {
                    let mut w: Vec<u64> = cols32[j * 32..(j + 1) * 32]
                        .iter()
                        .map(|&c| (c as u64) << 32)
                        .collect();
                    lms_scramble(&mut w, 32, seed, j as u64);
                    for (k, c) in w.iter().enumerate() {
                        cols32[j * 32 + k] = (c >> 32) as u32;
                    }
                }
            }
        }
        let group_keys = if shuffle {
            (0..d.div_ceil(4) as u64)
                .map(|g| dimension_seed(seed, g, SALT_SHUFFLE))
                .collect()
        } else {
            Vec::new()
        };
        let rcols32 = if !wide && scramble == Scramble::Owen {
            cols32.iter().map(|c| c.reverse_bits()).collect()
        } else {
            Vec::new()
        };
        Ok(Sobol {
            bits,
            wide,
            scramble,
            gray,
            shuffle,
            cols32,
            cols64,
            dim_keys,
            group_keys,
            rcols32,
            bytes32: std::sync::OnceLock::new(),
        })
    }

    /// The number of dimensions.
    pub fn dims(&self) -> usize {
        self.dim_keys.len()
    }

    /// Index actually fed to the matrices and the source dimension, for (i, j).
    #[inline]
    fn source(&self, i: u64, j: usize) -> (u64, usize) {
        let idx = if self.gray { i ^ (i >> 1) } else { i };
        if self.shuffle {
            let g = self.group_keys[j / 4];
            let s = if self.wide {
                owen64(idx, g)
            } else {
                owen32(idx as u32, g as u32) as u64
            };
            (s, j % 4)
        } else {
            (idx, j)
        }
    }

    /// 32-bit Owen-scrambled coordinate in the bit-reversed domain: the reversed point is the
    /// xor of the reversed columns picked by the (shuffled) index — looked up a byte at a time
    /// in 4 × 256-entry tables when there are at most 4096 source dimensions — and
    /// owen32(x) = rev(lk(rev x)). The same value as `scramble32(xor32(source(i, j)))`.
    #[inline]
    fn owen32_fast(&self, i: u64, j: usize) -> u32 {
        let idx = (if self.gray { i ^ (i >> 1) } else { i }) as u32;
        let (src, s) = if self.shuffle {
            (j % 4, owen32(idx, self.group_keys[j / 4] as u32))
        } else {
            (j, idx)
        };
        let nsrc = self.rcols32.len() / 32;
        let xr = if nsrc <= 4096 {
            let t = &self.byte_tables()[src];
            t[(s & 255) as usize]
                ^ t[256 + ((s >> 8) & 255) as usize]
                ^ t[512 + ((s >> 16) & 255) as usize]
                ^ t[768 + (s >> 24) as usize]
        } else {
            let cols: &[u32; 32] = self.rcols32[src * 32..src * 32 + 32]
                .try_into()
                .expect("32 columns");
            let (mut bits, mut xr) = (s, 0u32);
            while bits != 0 {
                xr ^= cols[bits.trailing_zeros() as usize];
                bits &= bits - 1;
            }
            xr
        };
        lk_permute32(xr, self.dim_keys[j] as u32).reverse_bits()
    }

    /// Per source dimension, the xors of the reversed columns selected by each byte of the
    /// index: entry 256q + b covers columns 8q..8q+8. Built on first use (4 KiB a dimension).
    fn byte_tables(&self) -> &[[u32; 1024]] {
        self.bytes32.get_or_init(|| {
            (0..self.rcols32.len() / 32)
                .map(|src| {
                    let mut t = [0u32; 1024];
                    for q in 0..4 {
                        for b in 1..256usize {
                            t[q * 256 + b] = t[q * 256 + (b & (b - 1))]
                                ^ self.rcols32[src * 32 + 8 * q + b.trailing_zeros() as usize];
                        }
                    }
                    t
                })
                .collect()
        })
    }

    #[inline]
    fn xor32(&self, src: usize, mut idx: u64) -> u32 {
        let cols: &[u32; 32] = self.cols32[src * 32..src * 32 + 32]
            .try_into()
            .expect("32 columns");
        let mut x = 0u32;
        idx &= 0xffff_ffff;
        while idx != 0 {
            x ^= cols[idx.trailing_zeros() as usize];
            idx &= idx - 1;
        }
        x
    }

    #[inline]
    fn xor64(&self, src: usize, mut idx: u64) -> u64 {
        let cols: &[u64; 64] = self.cols64[src * 64..src * 64 + 64]
            .try_into()
            .expect("64 columns");
        let mut x = 0u64;
        while idx != 0 {
            x ^= cols[idx.trailing_zeros() as usize];
            idx &= idx - 1;
        }
        x
    }

    #[inline]
    fn scramble32(&self, x: u32, j: usize) -> u32 {
        let key = self.dim_keys[j];
        match self.scramble {
            Scramble::None => x,
            Scramble::Shift | Scramble::Lms => x ^ (key >> 32) as u32,
            Scramble::Owen => owen32(x, key as u32),
            _ => owen_exact32(x, key),
        }
    }

    #[inline]
    fn scramble64(&self, x: u64, j: usize) -> u64 {
        let key = self.dim_keys[j];
        match self.scramble {
            Scramble::None => x,
            Scramble::Shift | Scramble::Lms => x ^ key,
            Scramble::Owen => owen64(x, key),
            _ => owen_exact64(x, key, 64),
        }
    }

    /// The coordinate as a left-aligned 64-bit fraction, truncated to `bits` bits.
    #[inline]
    pub fn sample_bits(&self, i: u64, j: usize) -> u64 {
        if !self.rcols32.is_empty() {
            return truncate((self.owen32_fast(i, j) as u64) << 32, self.bits);
        }
        let (idx, src) = self.source(i, j);
        let x = if self.wide {
            self.scramble64(self.xor64(src, idx), j)
        } else {
            (self.scramble32(self.xor32(src, idx), j) as u64) << 32
        };
        truncate(x, self.bits)
    }

    /// The coordinate of point i in dimension j, in [0, 1). Requires j < `dims()` (panics
    /// otherwise, like slice indexing) and i < 2^bits (higher index bits are ignored; the
    /// registry entry [`crate::generate`] checks n against 2^bits and returns an error).
    #[inline]
    pub fn sample(&self, i: u64, j: usize) -> f64 {
        if !self.rcols32.is_empty() {
            // 32-bit words convert exactly with one u32 → f64 conversion (same value as to_f64)
            let x = self.owen32_fast(i, j) & !(u32::MAX.checked_shr(self.bits).unwrap_or(0));
            return x as f64 * (1.0 / 4_294_967_296.0);
        }
        to_f64(self.sample_bits(i, j))
    }

    /// Writes points start..start+n (rows) into a row-major n × dims array.
    pub fn fill(&self, out: &mut [f64], start: u64) {
        self.fill_uninit(super::as_uninit(out), start)
    }

    /// [`Self::fill`] into possibly-uninitialized memory (every element is written).
    pub(crate) fn fill_uninit(&self, out: &mut [std::mem::MaybeUninit<f64>], start: u64) {
        if self.shuffle {
            self.fill_shuffled(out, start)
        } else if self.wide {
            self.fill_wide(out, start)
        } else {
            self.fill_narrow(out, start)
        }
    }

    /// [`Self::fill_uninit`] with the index shuffle: one point at a time.
    fn fill_shuffled(&self, out: &mut [std::mem::MaybeUninit<f64>], start: u64) {
        super::fill_blocked(
            out,
            self.dims(),
            start,
            1,
            |_| (),
            |_, j, first, buf| {
                for (r, v) in buf.iter_mut().enumerate() {
                    *v = self.sample(first + r as u64, j);
                }
            },
        );
    }

    /// [`Self::fill_uninit`] for more than 32 bits: 64-bit words, tables of the low 10 bits.
    fn fill_wide(&self, out: &mut [std::mem::MaybeUninit<f64>], start: u64) {
        super::fill_blocked(
            out,
            self.dims(),
            start,
            8 << 10,
            |j| low_table(&self.cols64[j * 64..j * 64 + 10]),
            |low, j, first, buf| {
                self.runs(first, buf.len(), |r0, hi_idx, t0, len| {
                    let hi = self.xor64(j, hi_idx);
                    for (k, v) in buf[r0..r0 + len].iter_mut().enumerate() {
                        let t = self.low_index(first + (r0 + k) as u64, t0 + k as u64);
                        *v = to_f64(truncate(self.scramble64(hi ^ low[t], j), self.bits));
                    }
                });
            },
        );
    }

    /// [`Self::fill_uninit`] for at most 32 bits: 32-bit words, one kernel per scramble.
    fn fill_narrow(&self, out: &mut [std::mem::MaybeUninit<f64>], start: u64) {
        let d = self.dims();
        let shift = 32 - self.bits;
        let scale = 1.0 / (1u64 << self.bits) as f64;
        // Owen scrambling works on the bit-reversed word (x → rev(lk(rev x))); as reversal is
        // linear over xor, the tables are stored reversed and the kernel saves one reversal.
        let reversed = self.scramble == Scramble::Owen;
        let make = |j: usize| -> Vec<u32> {
            let cols: Vec<u64> = self.cols32[j * 32..j * 32 + 10]
                .iter()
                .map(|&c| c as u64)
                .collect();
            low_table(&cols)
                .into_iter()
                .map(|x| {
                    if reversed {
                        (x as u32).reverse_bits()
                    } else {
                        x as u32
                    }
                })
                .collect()
        };
        // One kernel per scramble kind, so the hot loop has no branch on the kind.
        macro_rules! kernel {
            ($f:expr) => {
                super::fill_blocked(
                    out,
                    d,
                    start,
                    4 << 10,
                    make,
                    |low: &Vec<u32>, j, first, buf| {
                        let f = $f(j);
                        self.runs(first, buf.len(), |r0, hi_idx, t0, len| {
                            let hi = self.xor32(j, hi_idx);
                            let hi = if reversed { hi.reverse_bits() } else { hi };
                            let dst = &mut buf[r0..r0 + len];
                            if self.gray {
                                for (k, v) in dst.iter_mut().enumerate() {
                                    let t = self.low_index(first + (r0 + k) as u64, t0 + k as u64);
                                    *v = (f(hi ^ low[t]) >> shift) as f64 * scale;
                                }
                            } else {
                                crate::simd::xor_map(
                                    hi,
                                    &low[t0 as usize..t0 as usize + len],
                                    dst,
                                    &f,
                                    shift,
                                    scale,
                                );
                            }
                        });
                    },
                )
            };
        }
        let keys = &self.dim_keys;
        match self.scramble {
            Scramble::None => kernel!(|_j: usize| |x: u32| x),
            Scramble::Shift | Scramble::Lms => kernel!(|j: usize| {
                let s = (keys[j] >> 32) as u32;
                move |x: u32| x ^ s
            }),
            Scramble::Owen => kernel!(|j: usize| {
                let s = keys[j] as u32;
                move |xr: u32| lk_permute32(xr, s).reverse_bits()
            }),
            _ => kernel!(|j: usize| {
                let s = keys[j];
                move |x: u32| owen_exact32(x, s)
            }),
        }
    }

    /// Splits rows first..first+rows into runs over which the matrix index's bits above the
    /// low 10 are constant: calls `f(row offset, high part of the index, low part of the
    /// first index, run length)`.
    #[inline]
    fn runs(&self, first: u64, rows: usize, mut f: impl FnMut(usize, u64, u64, usize)) {
        let mut r = 0usize;
        while r < rows {
            let i = first + r as u64;
            let len = ((1024 - (i & 1023)) as usize).min(rows - r);
            let idx = if self.gray { i ^ (i >> 1) } else { i };
            f(r, idx & !1023, i & 1023, len);
            r += len;
        }
    }

    /// The low 10 bits of the matrix index of point i (whose own low bits are t).
    #[inline]
    fn low_index(&self, i: u64, t: u64) -> usize {
        if self.gray {
            ((i ^ (i >> 1)) & 1023) as usize
        } else {
            t as usize
        }
    }
}

/// The xor of the first `cols.len()` (10) columns selected by t, for t in 0..1024, built by
/// clearing the lowest set bit: table[t] = table[t & (t − 1)] ⊕ col[ctz t].
fn low_table(cols: &[u64]) -> Vec<u64> {
    let size = 1usize << cols.len();
    let mut t = vec![0u64; size];
    for k in 1..size {
        t[k] = t[k & (k - 1)] ^ cols[k.trailing_zeros() as usize];
    }
    t
}

/// Keeps the top `bits` bits of a left-aligned fraction.
#[inline]
fn truncate(x: u64, bits: u32) -> u64 {
    if bits >= 64 {
        x
    } else {
        x & !(u64::MAX >> bits)
    }
}

/// A left-aligned 64-bit fraction as f64, rounded down to 53 bits (stays below 1).
/// Computed as two exact u32 → f64 conversions (vectorizable without AVX-512), equal to
/// ⌊x / 2^11⌋ · 2^-53.
#[inline]
pub fn to_f64(x: u64) -> f64 {
    ((x >> 32) as u32) as f64 * (1.0 / 4_294_967_296.0)
        + (((x >> 11) as u32) & 0x1f_ffff) as f64 * (1.0 / (1u64 << 53) as f64)
}

/// Multiplies the W-bit columns (left-aligned in u64) by a random lower-triangular matrix with
/// unit diagonal, L: output digit t (t = 0 most significant) = digit t ⊕ (⊕_{s<t} L_ts digit s).
/// L is a pure function of (seed, dim).
fn lms_scramble(cols: &mut [u64], w: u32, seed: u64, dim: u64) {
    // Row t: random bits strictly above position t (more significant digits), plus the diagonal.
    let rows: Vec<u64> = (0..w)
        .map(|t| {
            let above = if t == 0 { 0 } else { !(u64::MAX >> t) };
            (hash3(seed, dim, SALT_LMS.wrapping_add(t as u64)) & above) | (1u64 << (63 - t))
        })
        .collect();
    for c in cols.iter_mut() {
        let v = *c;
        let mut out = 0u64;
        for (t, &row) in rows.iter().enumerate() {
            out |= (((row & v).count_ones() & 1) as u64) << (63 - t);
        }
        *c = out;
    }
}

/// The registry entry: parses options, checks the count, generates.
pub(crate) fn run(req: &GenerateRequest, _: &crate::cancel::Cancel) -> Result<PointSet> {
    let scramble = scramble_option(req, Scramble::Owen, SCRAMBLES)?;
    let o = req.opts()?;
    let bits = o.int("bits")?;
    if !(1..=64).contains(&bits) {
        return Err(Error::range("bits", bits, "1..=64"));
    }
    let bits = bits as u32;
    let gray = o.choice("order")? == "gray";
    let shuffle = o.bool("shuffle")?;
    if bits < 64 {
        let max = 1u128 << bits;
        if req.start as u128 + req.n as u128 > max {
            return Err(Error::range(
                "n",
                req.n,
                format!("at most 2^bits = {max} points for bits = {bits} (start = {}); raise bits (up to 64)", req.start),
            ));
        }
    }
    let gen = Sobol::new(req.d, bits, scramble, req.seed, gray, shuffle)?;
    let data = super::allocate_filled(req.n, req.d, req.memory_limit, |out| {
        gen.fill_uninit(out, req.start)
    })?;
    Ok(PointSet {
        n: req.n as usize,
        d: req.d,
        data,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    #[test]
    fn bulk_equals_random_access() {
        for &scr in SCRAMBLES {
            for (bits, gray) in [(32, false), (30, true), (64, false), (52, true)] {
                let g = Sobol::new(5, bits, scr, 11, gray, false).unwrap();
                let n = 5000;
                let mut out = vec![0.0; n * 5];
                g.fill(&mut out, 1234);
                for i in (0..n).step_by(13) {
                    for j in 0..5 {
                        assert_eq!(
                            out[i * 5 + j],
                            g.sample(1234 + i as u64, j),
                            "{scr:?} bits={bits} i={i} j={j}"
                        );
                    }
                }
            }
        }
    }
    #[test]
    fn owen_fast_path_equals_the_composition() {
        for (gray, shuffle) in [(false, false), (true, false), (false, true), (true, true)] {
            let g = Sobol::new(9, 32, Scramble::Owen, 5, gray, shuffle).unwrap();
            for i in (0..100_000u64).step_by(97).chain([u32::MAX as u64]) {
                for j in 0..9 {
                    let (idx, src) = g.source(i, j);
                    let slow = g.scramble32(g.xor32(src, idx), j);
                    assert_eq!(
                        g.owen32_fast(i, j),
                        slow,
                        "gray={gray} shuffle={shuffle} i={i} j={j}"
                    );
                }
            }
        }
    }

    #[test]
    fn first_points_of_the_unscrambled_sequence() {
        // Dimension 0 is van der Corput; dimension 1 (s=1, m1=1): m = 1, 3, 5: 0, 1/2, 3/4, 1/4, 5/8, 1/8
        let g = Sobol::new(2, 32, Scramble::None, 0, false, false).unwrap();
        let d0: Vec<f64> = (0..4).map(|i| g.sample(i, 0)).collect();
        let d1: Vec<f64> = (0..6).map(|i| g.sample(i, 1)).collect();
        assert_eq!(d0, vec![0.0, 0.5, 0.25, 0.75]);
        assert_eq!(d1, vec![0.0, 0.5, 0.75, 0.25, 0.625, 0.125]);
    }
    #[test]
    fn lms_matrix_is_nonsingular() {
        // L (unit lower triangular) times C (nonsingular) is nonsingular: rank 64 over GF(2),
        // and so are its leading m x m blocks of rows (which keeps the net property).
        let g = Sobol::new(3, 64, Scramble::Lms, 5, false, false).unwrap();
        for j in 0..3 {
            let cols = &g.cols64[j * 64..(j + 1) * 64];
            assert_ne!(cols, &columns64(j)[..]);
            for m in [8u32, 20, 64] {
                // rows = top m digits of each of the first m columns
                let mut rows: Vec<u64> = (0..m as usize)
                    .map(|k| {
                        if m == 64 {
                            cols[k]
                        } else {
                            cols[k] >> (64 - m)
                        }
                    })
                    .collect();
                let mut rank = 0;
                for bit in (0..m).rev() {
                    if let Some(p) = (rank..rows.len()).find(|&r| rows[r] >> bit & 1 == 1) {
                        rows.swap(rank, p);
                        for r in 0..rows.len() {
                            if r != rank && rows[r] >> bit & 1 == 1 {
                                rows[r] ^= rows[rank];
                            }
                        }
                        rank += 1;
                    }
                }
                assert_eq!(rank, m as usize, "dim {j} m {m}");
            }
        }
    }
}
