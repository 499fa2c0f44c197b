//! Threshold accepting over critical boxes: a lower bound on D* from a randomised local
//! search, strong in practice in any dimension.

use super::{local_discrepancy, ta_iterations, Best, Points, StarOptions};
use crate::cancel::Cancel;
use crate::error::Result;
use crate::math::hash::{mix64, stream_bits, stream_key, to_unit};
use rayon::prelude::*;

/// Threshold accepting over critical boxes (Gnewuch, Wahlström & Winzen 2012, simplified):
/// `restarts` independent walks of `iterations` steps; a step moves a random subset of the
/// corner's coordinates by up to ±m grid positions (m shrinking from n/4 to 1), and is taken
/// unless it loses more than the threshold, which falls linearly to 0.
pub(super) fn threshold_accepting(
    points: &Points,
    opts: &StarOptions,
    cancel: &Cancel,
) -> Result<Best> {
    let d = points.d();
    let grids: Vec<Vec<f64>> = (0..d)
        .map(|k| {
            let mut g = points.column(k);
            g.push(1.0);
            g.sort_by(f64::total_cmp);
            g.dedup();
            g
        })
        .collect();
    let walks: Vec<Result<Best>> = (0..opts.restarts.max(1))
        .into_par_iter()
        .map(|r| walk(points, &grids, opts, r as u64, cancel))
        .collect();
    let mut best = Best::default();
    for w in walks {
        let w = w?;
        best.offer(w.value, || w.corner.clone(), w.closed);
    }
    Ok(best)
}

fn walk(
    points: &Points,
    grids: &[Vec<f64>],
    opts: &StarOptions,
    restart: u64,
    cancel: &Cancel,
) -> Result<Best> {
    let d = points.d();
    let key = stream_key(opts.seed, mix64(restart ^ 0x5354_4152));
    let mut draw = 0u64;
    let mut rnd = || {
        draw += 1;
        to_unit(stream_bits(key, draw))
    };
    let eval = |z: &[usize]| -> (f64, bool) {
        let t: Vec<f64> = z.iter().zip(grids).map(|(&i, g)| g[i]).collect();
        let (o, c) = local_discrepancy(points, &t);
        if c > o {
            (c, true)
        } else {
            (o, false)
        }
    };
    // start at a random critical box
    let mut z: Vec<usize> = grids
        .iter()
        .map(|g| (rnd() * g.len() as f64) as usize)
        .collect();
    let (mut cur, mut cur_closed) = eval(&z);
    let mut best = Best::default();
    best.offer(
        cur,
        || z.iter().zip(grids).map(|(&i, g)| g[i]).collect(),
        cur_closed,
    );
    let iters = ta_iterations(points.n(), d, opts);
    // initial threshold: a typical loss of a random step
    let mut losses = Vec::new();
    for _ in 0..16 {
        let y = neighbour(&z, grids, (grids[0].len() / 4).max(1), &mut rnd);
        losses.push((cur - eval(&y).0).abs());
    }
    losses.sort_by(f64::total_cmp);
    let t0 = losses[losses.len() / 2];
    for it in 0..iters {
        if it % 256 == 0 {
            cancel.check()?;
        }
        let frac = it as f64 / iters as f64;
        let reach = ((1.0 - frac) * grids[0].len() as f64 / 4.0).max(1.0) as usize;
        let y = neighbour(&z, grids, reach, &mut rnd);
        let (v, c) = eval(&y);
        if v - cur >= -t0 * (1.0 - frac) {
            z = y;
            cur = v;
            cur_closed = c;
            best.offer(
                cur,
                || z.iter().zip(grids).map(|(&i, g)| g[i]).collect(),
                cur_closed,
            );
        }
    }
    Ok(best)
}

fn neighbour(
    z: &[usize],
    grids: &[Vec<f64>],
    reach: usize,
    rnd: &mut impl FnMut() -> f64,
) -> Vec<usize> {
    let d = z.len();
    let mut y = z.to_vec();
    // move each coordinate with probability 1/2 (at least one)
    let forced = (rnd() * d as f64) as usize % d;
    for k in 0..d {
        if k == forced || rnd() < 0.5 {
            let len = grids[k].len();
            let r = reach.min(len);
            let step = (rnd() * (2 * r + 1) as f64) as isize - r as isize;
            y[k] = (z[k] as isize + step).clamp(0, len as isize - 1) as usize;
        }
    }
    y
}
