//! Bridson's algorithm (2007) in a slab of the domain, with the 2D candidate batches.

use super::grid::Grid;
use super::near::Near;
use super::{arr, PoissonConfig, Rng, GOLDEN};
use crate::cancel::Cancel;

/// cos and sin of 2πk/4096, k < 4096, computed once.
pub(crate) fn unit_circle() -> &'static [[f64; 2]] {
    static TABLE: std::sync::OnceLock<Vec<[f64; 2]>> = std::sync::OnceLock::new();
    TABLE.get_or_init(|| {
        (0..4096)
            .map(|k| {
                let (s, c) = (std::f64::consts::TAU * k as f64 / 4096.0).sin_cos();
                [c, s]
            })
            .collect()
    })
}

/// A uniform random unit vector (by rejection from the square in 2D, a normalised Gaussian
/// otherwise).
#[inline]
pub(crate) fn direction<const D: usize>(rng: &mut Rng) -> [f64; D] {
    if D == 2 {
        loop {
            let (x, y) = (2.0 * rng.unit() - 1.0, 2.0 * rng.unit() - 1.0);
            let q = x * x + y * y;
            if q <= 1.0 && q > 1e-12 {
                let s = 1.0 / q.sqrt();
                return arr(|j| if j == 0 { x * s } else { y * s });
            }
        }
    }
    let v: [f64; D] = arr(|_| rng.normal());
    let norm = v.iter().map(|x| x * x).sum::<f64>().sqrt().max(1e-300);
    v.map(|x| x / norm)
}

/// Bridson's algorithm in the slab slab.0 ≤ x₀ < slab.1 of the domain, into `grid`, until it
/// holds `target` points (see the module docs). One function, longer than most, because it is
/// one loop over the active list whose candidate draw, neighbour test and insertion share its
/// state (the active list, the random stream, the counts), inlined per dimension `D`.
#[inline(always)]
pub(crate) fn bridson_body<const D: usize>(
    grid: &mut Grid<D>,
    cfg: &PoissonConfig,
    slab: (f64, f64),
    rng: &mut Rng,
    target: u64,
    cancel: &Cancel,
) {
    let r = cfg.radius;
    let len: [f64; D] = arr(|j| cfg.upper[j] - cfg.lower[j]);
    let count = |g: &Grid<D>| g.pts.len() as u64;
    let first: [f64; D] = arr(|j| {
        if j == 0 {
            slab.0 + rng.unit() * (slab.1 - slab.0)
        } else {
            cfg.lower[j] + rng.unit() * len[j]
        }
    });
    grid.insert(first);
    let mut active: Vec<u32> = vec![0];
    let shell = (1u64 << D) as f64 - 1.0;
    let mut near = Near::<D>::default();
    let (lower, upper, r2) = (grid.lower, grid.upper, grid.r2);
    let wide = cfg!(target_arch = "x86_64") && D == 2 && crate::simd::avx512();
    // the candidate at `step` from `centre`, and whether it lies in the slab
    let place = |centre: &[f64; D], step: &[f64; D]| -> ([f64; D], bool) {
        let mut inside = true;
        let cand: [f64; D] = arr(|j| {
            let v = centre[j] + step[j];
            if cfg.toroidal {
                let w = (v - lower[j]).rem_euclid(len[j]) + lower[j];
                if w >= upper[j] {
                    lower[j]
                } else {
                    w
                }
            } else {
                let (lo, hi) = if j == 0 { slab } else { (lower[j], upper[j]) };
                inside &= v >= lo && v < hi;
                v
            }
        });
        (cand, inside)
    };
    while !active.is_empty() && count(grid) < target && !cancel.is_cancelled() {
        let a = crate::math::hash::below(rng.next(), active.len() as u64) as usize;
        let centre = grid.pts[active[a] as usize];
        // every candidate lies within 2r of the centre, so only samples within 3r can
        // conflict with it: gathered once per active point (2D dense grids), each candidate
        // is tested against that short list instead of its cell neighbourhood
        let local = grid.gather_near(&centre, &mut near);
        if local && D == 2 && !cfg.surface {
            // one random word per candidate, so a batch of candidates can be drawn and tested
            // against the list at once (with AVX-512 eight candidates per vector); the few that
            // pass are then taken in order, each also tested against those taken before it in
            // the batch: the candidates one at a time
            let mut left = cfg.ncandidates as usize;
            'batches: while left > 0 {
                let m = left.min(BATCH);
                left -= m;
                let mut cand = [[0.0f64; D]; BATCH];
                let mut ok = [false; BATCH];
                if wide {
                    #[cfg(target_arch = "x86_64")]
                    {
                        let bounds = [slab, (lower[D - 1], upper[D - 1])];
                        let ends = [centre[0], centre[D - 1]];
                        // SAFETY: `wide` includes simd::avx512(): every feature of the AVX-512
                        // level was detected.
                        let (cx, cy, free) = unsafe {
                            crate::simd::x86::poisson::batch(
                                rng.0,
                                m,
                                r,
                                ends,
                                bounds,
                                near.coords_2d(),
                                near.len,
                                r2,
                            )
                        };
                        rng.0 = rng.0.wrapping_add(GOLDEN.wrapping_mul(m as u64));
                        for c in 0..m {
                            cand[c] = arr(|j| if j == 0 { cx[c] } else { cy[c] });
                            ok[c] = free >> c & 1 == 1;
                        }
                    }
                } else {
                    for c in 0..m {
                        let step = annulus_step::<D>(rng.next(), r);
                        (cand[c], ok[c]) = place(&centre, &step);
                    }
                    for c in 0..m {
                        ok[c] &= !near.conflicts(&cand[c], r2);
                    }
                }
                let taken = near.len;
                for c in 0..m {
                    if ok[c] && !near.conflicts_after(taken, &cand[c], r2) {
                        near.push(&cand[c]);
                        grid.insert(cand[c]);
                        active.push((count(grid) - 1) as u32);
                        if count(grid) >= target {
                            break 'batches;
                        }
                    }
                }
            }
            active.swap_remove(a);
            continue;
        }
        for _ in 0..cfg.ncandidates {
            // offset = direction · ρ, with ρ uniform in the annulus volume: ρ^d uniform in
            // [r^d, (2r)^d]
            let step: [f64; D] = if D == 2 && !cfg.surface {
                annulus_step::<D>(rng.next(), r)
            } else {
                let dir = direction::<D>(rng);
                let rho = if cfg.surface {
                    r * (1.0 + 1e-12)
                } else {
                    r * (1.0 + rng.unit() * shell).powf(1.0 / D as f64)
                };
                dir.map(|x| x * rho)
            };
            let (cand, inside) = place(&centre, &step);
            let conflict = if local {
                near.conflicts(&cand, r2)
            } else {
                grid.conflicts(&cand)
            };
            if inside && !conflict {
                if local {
                    near.push(&cand);
                }
                grid.insert(cand);
                active.push((count(grid) - 1) as u32);
                if count(grid) >= target {
                    break;
                }
            }
        }
        active.swap_remove(a);
    }
}

/// Candidates drawn and tested together by [`bridson_body`] in 2D.
pub(crate) const BATCH: usize = 32;

/// Rotation per unit of the 26 angle bits of [`annulus_step`].
pub(crate) const ANGLE_STEP: f64 = std::f64::consts::TAU / 4096.0 / 67_108_864.0;

/// A 2D offset uniform in the annulus [r, 2r] from one random word: 12 bits pick a tabulated
/// angle, 26 bits rotate within its 2π/4096 step (sin/cos by their 3rd-order series, error
/// below 1e-12), 26 bits give the radius ρ = r·√(1 + 3u) (ρ² uniform in [r², 4r²]).
#[inline(always)]
pub(crate) fn annulus_step<const D: usize>(bits: u64, r: f64) -> [f64; D] {
    let [c0, s0] = unit_circle()[(bits >> 52) as usize];
    let delta = ((bits >> 26) & 0x3ff_ffff) as f64 * ANGLE_STEP;
    let (cd, sd) = (
        1.0 - 0.5 * delta * delta,
        delta - delta * delta * delta / 6.0,
    );
    let u = (bits & 0x3ff_ffff) as f64 * (1.0 / 67_108_864.0);
    let rho = r * (1.0 + 3.0 * u).sqrt();
    let (x, y) = (c0 * cd - s0 * sd, s0 * cd + c0 * sd);
    arr(|j| if j == 0 { x * rho } else { y * rho })
}

// The hot loops compiled for the widest instruction set (the neighbour scans vectorize); the
// same IEEE operations in the same order on every variant, so the same points.
crate::simd::dispatch!(bridson, bridson_body, (grid: &mut Grid<D>, cfg: &PoissonConfig, slab: (f64, f64), rng: &mut Rng, target: u64, cancel: &Cancel), [const D: usize]);
