//! Hammersley set (Hammersley 1960): x₀(i) = i/n, xⱼ(i) = Φ_{p_(j−1)}(i) for j ≥ 1 — the Halton
//! sequence with its first coordinate replaced by the index fraction. A (0,m,2)-net in base 2
//! for d = 2 and n = 2^m.
//!
//! Randomizations as Halton (`none`, `permute`, `owen`); the first coordinate is the 64-bit
//! fixed-point fraction ⌊i·2^64/n⌋ scrambled in base 2 (xor mask for `permute`, hash-based Owen
//! for `owen`), which keeps the net property for n = 2^m. Cost: as Halton.

use super::halton::{base2_mask, fill_radical, SCRAMBLES};
use super::{count, fill_column, scramble_option, GenerateRequest, PointSet};
use crate::error::{Error, Result};
use crate::lowdiscrepancy::owen::{dimension_seed, owen64};
use crate::lowdiscrepancy::Scramble;
use crate::math::primes::{prime, PRIME_COUNT};

/// Key dimension of the first coordinate (distinct from the Halton dimensions).
const FIRST_DIM_KEY: u64 = u64::MAX;

/// The first coordinate i/n, randomized.
#[inline]
pub fn first_coordinate(i: u64, n: u64, scramble: Scramble, seed: u64, mask: u64) -> f64 {
    let fixed = ((i as u128) << 64) / n as u128;
    let fixed = fixed as u64;
    match scramble {
        Scramble::None => i as f64 / n as f64,
        Scramble::Permute => super::sobol::to_f64(fixed ^ mask),
        _ => super::sobol::to_f64(owen64(
            fixed,
            dimension_seed(seed, FIRST_DIM_KEY, 0x6861_6d6d),
        )),
    }
}

pub(crate) fn run(req: &GenerateRequest, _: &crate::cancel::Cancel) -> Result<PointSet> {
    let scramble = scramble_option(req, Scramble::Permute, SCRAMBLES)?;
    count(req.n)?;
    if req.d > PRIME_COUNT + 1 {
        return Err(Error::range(
            "d",
            req.d,
            format!("1..={} for hammersley", PRIME_COUNT + 1),
        ));
    }
    let n = req.n.max(1);
    // Columns 1.. are Halton dimensions 0..; column 0 is overwritten with i/n below.
    let bases: Vec<u32> = (0..req.d)
        .map(|j| {
            if j == 0 {
                2
            } else {
                prime(j - 1).expect("checked above")
            }
        })
        .collect();
    let keys: Vec<u64> = (0..req.d as u64).map(|j| j.saturating_sub(1)).collect();
    let mut data = fill_radical(
        req.n,
        req.d,
        req.memory_limit,
        0,
        &bases,
        &keys,
        scramble,
        req.seed,
    )?;
    let mask = base2_mask(req.seed, FIRST_DIM_KEY);
    fill_column(&mut data, req.d, 0, 0, |first, col| {
        for r in 0..col.len() {
            col.set(
                r,
                first_coordinate(first + r as u64, n, scramble, req.seed, mask),
            );
        }
    });
    Ok(PointSet {
        n: req.n as usize,
        d: req.d,
        data,
    })
}
