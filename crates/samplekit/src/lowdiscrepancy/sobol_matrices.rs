//! Sobol' generator matrices from the Joe–Kuo direction numbers.
//!
//! Data: S. Joe and F. Y. Kuo, "Constructing Sobol sequences with better two-dimensional
//! projections", SIAM J. Sci. Comput. 30 (2008) 2635–2654; file `new-joe-kuo-6.21201`
//! (primitive polynomials and initial direction numbers for dimensions 2..21201, published at
//! <https://web.maths.unsw.edu.au/~fkuo/sobol/>), stored gzip-compressed in `data/`.
//!
//! Dimension 1 is the van der Corput sequence (all mₖ = 1). For dimension j with a primitive
//! polynomial x^s + a₁x^(s−1) + … + a_(s−1)x + 1 (the file's `a` holds a₁…a_(s−1), a₁ the most
//! significant bit) and initial m₁…m_s, the recurrence (Bratley & Fox 1988) is
//! mₖ = 2a₁mₖ₋₁ ⊕ 2²a₂mₖ₋₂ ⊕ … ⊕ 2^(s−1)a_(s−1)mₖ₋ₛ₊₁ ⊕ 2^s mₖ₋ₛ ⊕ mₖ₋ₛ, and column k (0-based)
//! of the generator matrix is vₖ = mₖ₊₁ / 2^(k+1), stored as a W-bit fraction.

/// Dimensions available: 21,201.
pub const SOBOL_MAX_DIM: usize = 21_201;

/// The direction numbers as `build.rs` decodes them from `data/new-joe-kuo-6.21201.gz`:
/// little-endian u32s, the dimension count, (s, a, start) per dimension from 2, then the m's.
static TABLE: &[u8] = include_bytes!(concat!(env!("OUT_DIR"), "/joe_kuo.bin"));

/// Word `i` of [`TABLE`].
#[inline]
fn word(i: usize) -> u32 {
    let b = &TABLE[4 * i..4 * i + 4];
    u32::from_le_bytes([b[0], b[1], b[2], b[3]])
}

/// (s, a, index of m₁ among the m's) of dimension `dim` (0-based, ≥ 1).
fn record(dim: usize) -> (usize, u32, usize) {
    let r = 1 + 3 * (dim - 1);
    (word(r) as usize, word(r + 1), word(r + 2) as usize)
}

/// m_(k+1) of the dimension whose first is at `start`.
fn m(start: usize, k: usize) -> u32 {
    word(1 + 3 * (SOBOL_MAX_DIM - 1) + start + k)
}

/// The direction integers m₁..m_W of dimension `dim` (0-based), W ≤ 64.
fn direction_integers(dim: usize, w: usize) -> Vec<u128> {
    let mut mk = vec![0u128; w];
    if dim == 0 {
        mk.iter_mut().for_each(|x| *x = 1);
        return mk;
    }
    let (s, a, start) = record(dim);
    for k in 0..s.min(w) {
        mk[k] = m(start, k) as u128;
    }
    for k in s..w {
        let mut v = mk[k - s] ^ (mk[k - s] << s);
        for q in 1..s {
            if (a >> (s - 1 - q)) & 1 == 1 {
                v ^= mk[k - q] << q;
            }
        }
        mk[k] = v;
    }
    mk
}

/// The 32 columns of dimension `dim`'s generator matrix as 32-bit fractions: column k
/// multiplies bit k of the index. Computed from the direction numbers on demand (32·s xors).
pub fn columns32(dim: usize) -> [u32; 32] {
    let mk = direction_integers(dim, 32);
    let mut out = [0u32; 32];
    for (k, &m) in mk.iter().enumerate() {
        out[k] = (m << (31 - k)) as u32;
    }
    out
}

/// The 64 columns of dimension `dim`'s generator matrix as 64-bit fractions.
pub fn columns64(dim: usize) -> [u64; 64] {
    let mk = direction_integers(dim, 64);
    let mut out = [0u64; 64];
    for (k, &m) in mk.iter().enumerate() {
        out[k] = (m << (63 - k)) as u64;
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    #[test]
    fn data_has_every_dimension_and_known_values() {
        assert_eq!(word(0) as usize, SOBOL_MAX_DIM - 1);
        // the table ends with the last dimension's m's
        let (s, a, start) = record(SOBOL_MAX_DIM - 1);
        assert_eq!(TABLE.len(), 4 * (1 + 3 * (SOBOL_MAX_DIM - 1) + start + s));
        // first, second and last rows of new-joe-kuo-6.21201
        assert_eq!(record(1), (1, 0, 0));
        assert_eq!(m(0, 0), 1);
        let (s2, a2, start2) = record(2);
        assert_eq!((s2, a2, start2), (2, 1, 1));
        assert_eq!((m(start2, 0), m(start2, 1)), (1, 3));
        assert_eq!((s, a), (18, 131_059));
        assert_eq!(m(start, 0), 1);
        assert_eq!(m(start, 17), 86_317);
        // every dimension's m's are odd and mₖ < 2^k (the direction numbers' definition)
        for dim in 1..SOBOL_MAX_DIM {
            let (s, _, start) = record(dim);
            for k in 0..s {
                let v = m(start, k);
                assert!(v % 2 == 1 && v < 2 << k, "dim {dim}, m{} = {v}", k + 1);
            }
        }
    }
    #[test]
    fn columns_are_upper_triangular_with_unit_diagonal() {
        // mₖ₊₁ is odd and below 2^(k+1): column k has bit 31-k set and no lower bit, and no bit
        // above 31. The matrix (row t = bit 31-t) is upper triangular with a unit diagonal,
        // hence nonsingular.
        for dim in [0usize, 1, 2, 39, 1110, 21_200] {
            let m = columns32(dim);
            for k in 0..32 {
                let v = m[k];
                assert_eq!(v.trailing_zeros(), 31 - k as u32, "dim {dim} col {k}");
            }
        }
        for dim in [0usize, 5, 21_200] {
            let (m, m64) = (columns32(dim), columns64(dim));
            for k in 0..64 {
                assert_eq!(m64[k].trailing_zeros(), 63 - k as u32);
                if k < 32 {
                    assert_eq!((m64[k] >> 32) as u32, m[k]);
                }
            }
        }
    }
}
