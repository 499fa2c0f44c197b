//! Latin hypercube sampling (McKay, Beckman & Conover 1979): xⱼ(i) = (πⱼ(i) + uᵢⱼ)/n with an
//! independent random permutation πⱼ of 0..n per axis (Kensler's random-access [`permute`],
//! so no table is stored) and uᵢⱼ uniform (`centered = false`) or ½ (`centered = true`).
//!
//! `strength = 2`: orthogonal-array-based LHS (Owen 1992; Tang 1993) for n = p², p prime and
//! d ≤ p + 1, from the Bose array OA(p², p+1, p, 2): row i = (a, b) = (⌊i/p⌋, i mod p), column 0
//! is a, column 1 is b, column c ≥ 2 is a + (c−1)·b mod p. Each column's levels are relabelled
//! by a random permutation, and the p rows sharing a level are spread over that level's p
//! sub-strata by another. Every 2D projection then has one point in each cell of the p × p
//! grid as well as one per stratum of each axis.
//!
//! Cost: O(1) expected per coordinate, no allocation beyond the output.

use super::{allocate, count, fill_rows, generate_blocked, in_stratum, GenerateRequest, PointSet};
use crate::error::{Error, Result};
use crate::math::hash::{hash3, stream_bits, stream_key, to_unit, uniform};
use crate::math::permutation::{permute, Permutation};

fn is_prime(p: u64) -> bool {
    p >= 2
        && (2..)
            .take_while(|d| d * d <= p)
            .all(|d| !p.is_multiple_of(d))
}

/// Column values (π(i) + u_i)/n for i = first.. in passes the compiler vectorizes: one round
/// of the permutation for all rows, the rare cycle-walking continuations, the jitter and the
/// division, then the rare nudges back into the stratum (see [`in_stratum`]).
fn lhs_column(perm: &Permutation, key: u64, centered: bool, first: u64, buf: &mut [f64]) {
    let n = perm.len();
    if n <= 1 {
        crate::simd::index_map(first, buf, |i| {
            if centered {
                0.5
            } else {
                to_unit(stream_bits(key, i))
            }
        });
        return;
    }
    let mut cells = [0u64; super::CHUNK_ROWS];
    let cells = &mut cells[..buf.len()];
    crate::simd::index_round(first, cells, |i| perm.round(i));
    if crate::simd::any_at_least(cells, n) {
        for c in cells.iter_mut() {
            while *c >= n {
                *c = perm.round(*c);
            }
        }
    }
    let nf = n as f64;
    crate::simd::index_map(first, buf, |i| {
        if centered {
            0.5
        } else {
            to_unit(stream_bits(key, i))
        }
    });
    crate::simd::add_div(buf, cells, nf);
    if !crate::simd::any_past_stratum(buf, cells, nf) {
        return;
    }
    for (r, (v, &c)) in buf.iter_mut().zip(cells.iter()).enumerate() {
        if *v * nf >= (c + 1) as f64 {
            let u = if centered {
                0.5
            } else {
                to_unit(stream_bits(key, first + r as u64))
            };
            *v = in_stratum(c, u, n);
        }
    }
}

pub(crate) fn run(req: &GenerateRequest, _: &crate::cancel::Cancel) -> Result<PointSet> {
    count(req.n)?;
    let n = req.n;
    let o = req.opts()?;
    let centered = o.bool("centered")?;
    let strength = o.int("strength")?;
    let seed = req.seed;
    let jitter = |i: u64, j: usize| {
        if centered {
            0.5
        } else {
            uniform(seed, j as u64, i)
        }
    };
    match strength {
        1 => {
            let make = |j: usize| {
                (
                    Permutation::new(n, hash3(seed, j as u64, 0x6c6873)),
                    stream_key(seed, j as u64),
                )
            };
            let data = generate_blocked(
                n,
                req.d,
                req.memory_limit,
                0,
                64,
                make,
                |(perm, key), _, first, buf| lhs_column(perm, *key, centered, first, buf),
            )?;
            Ok(PointSet {
                n: n as usize,
                d: req.d,
                data,
            })
        }
        2 => {
            let p = (n as f64).sqrt().round() as u64;
            if p * p != n || !is_prime(p) {
                let mut lo = (n as f64).sqrt().floor() as u64;
                while lo > 2 && !is_prime(lo) {
                    lo -= 1;
                }
                let mut hi = (n as f64).sqrt().ceil() as u64;
                while !is_prime(hi) {
                    hi += 1;
                }
                return Err(Error::invalid(
                    "n",
                    format!("n = {n} is not the square of a prime number; strength 2 needs n = p^2 (close values: {} or {})", lo * lo, hi * hi),
                ));
            }
            if req.d as u64 > p + 1 {
                return Err(Error::range(
                    "d",
                    req.d,
                    format!("at most p + 1 = {} for strength 2 with n = {n}", p + 1),
                ));
            }
            let mut data = allocate(n, req.d, req.memory_limit)?;
            fill_rows(&mut data, req.d, 0, |i, j| {
                let (a, b) = (i / p, i % p);
                let (level, rank) = match j {
                    0 => (a, b),
                    1 => (b, a),
                    c => ((a + (c as u64 - 1) * b) % p, a),
                };
                let level = permute(level, p, hash3(seed, j as u64, 0x6f61_6c76));
                let sub = permute(rank, p, hash3(seed, j as u64, 0x6f61_0000 + level));
                in_stratum(level * p + sub, jitter(i, j), n)
            });
            Ok(PointSet {
                n: n as usize,
                d: req.d,
                data,
            })
        }
        s => Err(Error::range("strength", s, "1 or 2")),
    }
}
