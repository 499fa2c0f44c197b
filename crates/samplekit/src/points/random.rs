//! Independent uniform random points: xⱼ(i) = U(hash(seed, j, i)), the counter-based hash of
//! [`crate::math::hash`] mapped to 53-bit floats. A pure function of (index, dimension, seed);
//! integration error falls as O(n^-1/2). Cost: one 64-bit hash per coordinate.

use super::{count, generate_blocked, GenerateRequest, PointSet};
use crate::error::Result;
use crate::math::hash::{stream_bits, stream_key, to_unit, uniform};

/// The coordinate of point i in dimension j.
#[inline]
pub fn sample(i: u64, j: usize, seed: u64) -> f64 {
    uniform(seed, j as u64, i)
}

pub(crate) fn run(req: &GenerateRequest, _: &crate::cancel::Cancel) -> Result<PointSet> {
    count(req.n)?;
    let data = generate_blocked(
        req.n,
        req.d,
        req.memory_limit,
        req.start,
        8,
        |j| stream_key(req.seed, j as u64),
        |&key, _, first, buf| {
            crate::simd::index_map(first, buf, |i| to_unit(stream_bits(key, i)));
        },
    )?;
    Ok(PointSet {
        n: req.n as usize,
        d: req.d,
        data,
    })
}
