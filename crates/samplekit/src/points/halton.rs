//! Halton sequence (Halton 1960, "On the efficiency of certain quasi-random sequences of points
//! in evaluating multi-dimensional integrals"): xⱼ(i) = Φ_{pⱼ}(i), the radical inverse of i in
//! the j-th prime base, for j < 10,000 (the prime table; beyond it an error, never a wrap).
//!
//! Randomizations: `none`; `permute` (default; random digit permutations per dimension and
//! digit position, down to 2^-53, leading zeros included — pbrt-v4's scrambled Halton);
//! `owen` (nested uniform scrambling in base pⱼ: each digit permuted by a hash of the digits
//! above it). Base 2 is a bit reversal; `permute` there is an xor with a random mask and
//! `owen` the hash-based base-2 Owen scramble.
//!
//! Guarantee: for any n = pⱼᵏ, the n points stratify dimension j into n intervals.
//! Cost: bulk `none`/`permute` uses per-dimension digit-block tables (one division per ~log_b
//! 4096 digits); `owen` costs one small permutation per digit (~53/log₂ b digits).

use super::{count, scramble_option, GenerateRequest, PointSet};
use crate::error::{Error, Result};
use crate::lowdiscrepancy::digit_permutation::{permuted_digit, DigitPermutations};
use crate::lowdiscrepancy::owen::{dimension_seed, owen64};
use crate::lowdiscrepancy::radical_inverse::{
    blocked_radical_inverse, owen_radical_inverse, permuted_radical_inverse, radical_inverse,
    RadicalInverseTable,
};
use crate::lowdiscrepancy::Scramble;
use crate::math::primes::{prime, PRIME_COUNT};

/// The scramble kinds Halton accepts.
pub const SCRAMBLES: &[Scramble] = &[Scramble::None, Scramble::Permute, Scramble::Owen];

/// The base-2 digit permutation of (seed, dim) as an xor mask: bit 63−k is π_k(0).
pub fn base2_mask(seed: u64, dim: u64) -> u64 {
    let mut m = 0u64;
    for k in 0..64 {
        m |= (permuted_digit(2, seed, dim, k, 0) as u64) << (63 - k);
    }
    m
}

/// Coordinate of point i in base `base`, randomized by `scramble` with key (seed, dim).
/// `mask2` must be `base2_mask(seed, dim)` when base = 2 and scramble = permute.
#[inline]
pub fn scrambled_radical_inverse(
    base: u32,
    i: u64,
    scramble: Scramble,
    seed: u64,
    dim: u64,
    mask2: u64,
) -> f64 {
    match (scramble, base) {
        (Scramble::Permute, 2) => super::sobol::to_f64(i.reverse_bits() ^ mask2),
        (Scramble::Owen, 2) => super::sobol::to_f64(owen64(
            i.reverse_bits(),
            dimension_seed(seed, dim, 0x6861_6c74),
        )),
        (Scramble::Permute, b) if b <= 4096 => blocked_radical_inverse(base, i, Some((seed, dim))),
        (Scramble::Permute, _) => permuted_radical_inverse(base, i, seed, dim),
        (Scramble::Owen, _) => {
            owen_radical_inverse(base, i, dimension_seed(seed, dim, 0x6861_6c74))
        }
        (_, b) if b <= 4096 => blocked_radical_inverse(base, i, None),
        _ => radical_inverse(base, i),
    }
}

/// The Halton point i, dimension j (< 10,000).
pub fn sample(i: u64, j: usize, scramble: Scramble, seed: u64) -> Result<f64> {
    let base = prime(j).ok_or_else(|| {
        Error::range(
            "d",
            j + 1,
            format!("1..={PRIME_COUNT} for halton (the prime table)"),
        )
    })?;
    let mask = if base == 2 && scramble == Scramble::Permute {
        base2_mask(seed, j as u64)
    } else {
        0
    };
    Ok(scrambled_radical_inverse(
        base, i, scramble, seed, j as u64, mask,
    ))
}

/// Per-dimension state of a bulk fill.
pub(crate) enum Column {
    /// Tabulated Φ_b, plain or permuted.
    Table(RadicalInverseTable),
    /// Base 2 permuted: xor mask of the reversed index.
    Mask(u64),
    /// Evaluated point by point (Owen, or bases above 4096).
    Direct { base: u32, mask2: u64 },
}

impl Column {
    /// The state for dimension key `dim` in `base`.
    pub(crate) fn new(base: u32, scramble: Scramble, seed: u64, dim: u64) -> Self {
        match (scramble, base) {
            (Scramble::Permute, 2) => Column::Mask(base2_mask(seed, dim)),
            (Scramble::None | Scramble::Permute, b) if (3..=4096).contains(&b) => {
                let perms = (scramble == Scramble::Permute)
                    .then(|| DigitPermutations::new(base, seed, dim));
                Column::Table(RadicalInverseTable::new(base, perms.as_ref()))
            }
            _ => Column::Direct { base, mask2: 0 },
        }
    }

    /// Values for indices first..first+out.len().
    pub(crate) fn fill(
        &self,
        first: u64,
        out: &mut [f64],
        scramble: Scramble,
        seed: u64,
        dim: u64,
    ) {
        match self {
            Column::Table(t) => t.fill(first, out),
            Column::Mask(m) => {
                let mut r = 0;
                while r < out.len() {
                    let i = first + r as u64;
                    let len = ((1024 - (i & 1023)) as usize).min(out.len() - r);
                    let hi = (i & !1023).reverse_bits() ^ m;
                    let t0 = i & 1023;
                    for (k, v) in out[r..r + len].iter_mut().enumerate() {
                        *v = super::sobol::to_f64(hi ^ (t0 + k as u64).reverse_bits());
                    }
                    r += len;
                }
            }
            Column::Direct { base, mask2 } => {
                for (r, v) in out.iter_mut().enumerate() {
                    *v = scrambled_radical_inverse(
                        *base,
                        first + r as u64,
                        scramble,
                        seed,
                        dim,
                        *mask2,
                    );
                }
            }
        }
    }

    /// Approximate bytes of state.
    pub(crate) fn bytes(base: u32) -> usize {
        if base <= 4096 {
            5 * 4096 * 8
        } else {
            64
        }
    }
}

/// Fills columns of a row-major array with radical inverses: column j uses base `bases[j]`
/// and key dimension `keys[j]`, indices start.. .
#[allow(clippy::too_many_arguments)] // the generator's whole description, passed through
pub(crate) fn fill_radical(
    n: u64,
    d: usize,
    limit: u64,
    start: u64,
    bases: &[u32],
    keys: &[u64],
    scramble: Scramble,
    seed: u64,
) -> Result<Vec<f64>> {
    super::generate_blocked(
        n,
        d,
        limit,
        start,
        Column::bytes(bases.iter().copied().min().unwrap_or(2)),
        |j| Column::new(bases[j], scramble, seed, keys[j]),
        |col, j, first, buf| col.fill(first, buf, scramble, seed, keys[j]),
    )
}

/// The unscrambled radical inverse as scipy computes it: the digits of `i` in base `b`
/// from the lowest, each times b2r summed in floating point, with b2r = 1/b divided by b per
/// digit. Within an ulp of [`radical_inverse`](crate::lowdiscrepancy::radical_inverse) (which
/// rounds the exact value once); kept for `samplekit.qmc.Halton(scramble=False)`, which must
/// give scipy's bits.
pub fn digit_sum_radical_inverse(b: u32, mut i: u64) -> f64 {
    let (b64, mut b2r, mut sum) = (b as u64, 1.0 / b as f64, 0.0);
    while i > 0 {
        sum += (i % b64) as f64 * b2r;
        b2r /= b as f64;
        i /= b64;
    }
    sum
}

/// Points start..start+n of the unscrambled Halton sequence by
/// [`digit_sum_radical_inverse`] (scipy's values), n × d row-major.
pub fn digit_sum_halton(n: u64, d: usize, start: u64, memory_limit: u64) -> Result<PointSet> {
    count(n)?;
    if d == 0 || d > PRIME_COUNT {
        return Err(Error::range(
            "d",
            d,
            format!("1..={PRIME_COUNT} for halton (the prime table)"),
        ));
    }
    if start.checked_add(n).is_none() {
        return Err(Error::range(
            "start + n",
            format!("{start} + {n}"),
            "at most 2^64 - 1",
        ));
    }
    let bases: Vec<u32> = (0..d).map(|j| prime(j).expect("checked above")).collect();
    let mut data = super::allocate(n, d, memory_limit)?;
    super::fill_rows(&mut data, d, start, |i, j| {
        digit_sum_radical_inverse(bases[j], i)
    });
    Ok(PointSet {
        n: n as usize,
        d,
        data,
    })
}

pub(crate) fn run(req: &GenerateRequest, _: &crate::cancel::Cancel) -> Result<PointSet> {
    let scramble = scramble_option(req, Scramble::Permute, SCRAMBLES)?;
    count(req.n)?;
    if req.d > PRIME_COUNT {
        return Err(Error::range(
            "d",
            req.d,
            format!("1..={PRIME_COUNT} for halton (the prime table)"),
        ));
    }
    let bases: Vec<u32> = (0..req.d)
        .map(|j| prime(j).expect("checked above"))
        .collect();
    let keys: Vec<u64> = (0..req.d as u64).collect();
    let data = fill_radical(
        req.n,
        req.d,
        req.memory_limit,
        req.start,
        &bases,
        &keys,
        scramble,
        req.seed,
    )?;
    Ok(PointSet {
        n: req.n as usize,
        d: req.d,
        data,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The digit sums are the exactly rounded radical inverse to within two ulps, and not
    /// always equal to it (scipy's bits are checked against scipy in the Python suite).
    #[test]
    fn digit_sums_are_the_radical_inverse_within_an_ulp() {
        let set = digit_sum_halton(5000, 4, 17, 1 << 30).unwrap();
        let mut differ = 0;
        for i in 0..5000u64 {
            for j in 0..4 {
                let exact = crate::lowdiscrepancy::radical_inverse::radical_inverse(
                    prime(j).unwrap(),
                    i + 17,
                );
                let v = set.data[i as usize * 4 + j];
                assert!(
                    (v - exact).abs() <= exact * f64::EPSILON * 2.0,
                    "{i} {j}: {v} {exact}"
                );
                differ += (v != exact) as usize;
            }
        }
        // the recurrence rounds at every digit: some values differ from the exact rounding
        assert!(differ > 0);
        assert_eq!(digit_sum_radical_inverse(10, 5), 0.5);
        assert_eq!(digit_sum_radical_inverse(3, 0), 0.0);
        assert!(digit_sum_halton(4, 0, 0, 1 << 20).is_err());
        assert!(digit_sum_halton(4, 2, u64::MAX, 1 << 20).is_err());
    }
    #[test]
    fn bulk_equals_random_access() {
        for &scr in SCRAMBLES {
            let mut req = GenerateRequest::new("halton", 3000, 6).seed(3);
            req.options
                .set("scramble", crate::Value::Str(scr.name().into()));
            req.start = 17;
            let p = run(&req, &crate::cancel::NEVER).unwrap();
            for i in (0..3000).step_by(7) {
                for j in 0..6 {
                    let e = sample(17 + i as u64, j, scr, 3).unwrap();
                    assert_eq!(p.row(i)[j], e, "{scr:?} i={i} j={j}");
                }
            }
        }
    }
    #[test]
    fn base2_permute_mask_is_the_digit_permutation() {
        for i in [0u64, 1, 5, 77, 1 << 40] {
            let a = scrambled_radical_inverse(2, i, Scramble::Permute, 9, 0, base2_mask(9, 0));
            let e = permuted_radical_inverse(2, i, 9, 0);
            assert!((a - e).abs() < 1e-15, "{i}: {a} {e}");
        }
    }
}
