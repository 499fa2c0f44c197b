//! Tileable blue-noise dither textures by void-and-cluster (Ulichney 1993, "The
//! void-and-cluster method for dither array generation", SPIE 1913).
//!
//! Every texel gets a rank 0..N−1 (N = size²), written as the threshold (rank + ½)/N, so any
//! threshold t turns on a fraction t of the texels in a well-spread (blue-noise) pattern. The
//! "energy" of a binary pattern is its convolution with a toroidal Gaussian (σ = 1.5 texels);
//! the tightest cluster is the set texel of highest energy, the largest void the empty texel of
//! lowest. Construction: (0) a random pattern of N/10 texels is relaxed by moving its tightest
//! cluster into its largest void until that changes nothing; (1) from it, tightest clusters are
//! removed one by one, ranks counting down; (2) from it again, largest voids are filled, ranks
//! counting up, to N/2; (3) beyond half, the roles swap: the tightest cluster of *empty*
//! texels is filled (with a kernel of constant sum that is again the lowest-energy void). The Gaussian is truncated at 4σ (weights below e⁻⁸), so each step
//! updates 13² energies and scans N for the extremum: O(N²) in all, about a second at 256².
//! Ties break towards the lowest index; the random start comes from the seed, so a texture is a
//! pure function of (size, seed).

use crate::cancel::{Cancel, NEVER};
use crate::error::{Error, Result};
use crate::math::hash::uniform;

/// Largest texture side.
pub const MAX_SIZE: usize = 256;

const SIGMA: f64 = 1.5;
const RADIUS: i64 = 6;

struct Field {
    size: usize,
    on: Vec<bool>,
    energy: Vec<f64>,
    kernel: Vec<f64>,
}

impl Field {
    fn new(size: usize) -> Field {
        let w = (2 * RADIUS + 1) as usize;
        let mut kernel = vec![0.0; w * w];
        for dy in -RADIUS..=RADIUS {
            for dx in -RADIUS..=RADIUS {
                kernel[((dy + RADIUS) as usize) * w + (dx + RADIUS) as usize] =
                    (-((dx * dx + dy * dy) as f64) / (2.0 * SIGMA * SIGMA)).exp();
            }
        }
        Field {
            size,
            on: vec![false; size * size],
            energy: vec![0.0; size * size],
            kernel,
        }
    }

    /// Sets (sign = 1) or clears (sign = −1) texel `at`, updating the energies.
    fn toggle(&mut self, at: usize, sign: f64) {
        self.on[at] = sign > 0.0;
        let s = self.size as i64;
        let (x, y) = ((at % self.size) as i64, (at / self.size) as i64);
        let w = (2 * RADIUS + 1) as usize;
        for dy in -RADIUS..=RADIUS {
            let yy = (y + dy).rem_euclid(s) as usize;
            for dx in -RADIUS..=RADIUS {
                let xx = (x + dx).rem_euclid(s) as usize;
                self.energy[yy * self.size + xx] +=
                    sign * self.kernel[((dy + RADIUS) as usize) * w + (dx + RADIUS) as usize];
            }
        }
    }

    /// The texel with `on == state` of highest (`max`) or lowest energy.
    fn extreme(&self, state: bool, max: bool) -> usize {
        let mut best = usize::MAX;
        let mut val = if max {
            f64::NEG_INFINITY
        } else {
            f64::INFINITY
        };
        for (i, (&o, &e)) in self.on.iter().zip(&self.energy).enumerate() {
            if o == state && ((max && e > val) || (!max && e < val)) {
                best = i;
                val = e;
            }
        }
        best
    }
}

/// The threshold texture: `size`×`size` values (rank + ½)/size², row-major, for `seed`.
pub fn blue_noise_texture(size: usize, seed: u64) -> Result<Vec<f64>> {
    blue_noise_texture_with(size, seed, &NEVER)
}

/// [`blue_noise_texture`], stopped with [`Error::Cancelled`] once `cancel` is set (polled
/// every 256 texels).
pub fn blue_noise_texture_with(size: usize, seed: u64, cancel: &Cancel) -> Result<Vec<f64>> {
    if !(4..=MAX_SIZE).contains(&size) {
        return Err(Error::range("size", size, format!("4..={MAX_SIZE}")));
    }
    let n = size * size;
    let mut f = Field::new(size);
    // (0) a random start of n/10 texels, relaxed
    let ones = (n / 10).max(1);
    let mut placed = 0;
    let mut k = 0u64;
    while placed < ones {
        let at = (uniform(seed, 0x626e, k) * n as f64) as usize;
        k += 1;
        if !f.on[at] {
            f.toggle(at, 1.0);
            placed += 1;
        }
    }
    for i in 0..10 * n {
        if i % 256 == 0 {
            cancel.check()?;
        }
        let cluster = f.extreme(true, true);
        f.toggle(cluster, -1.0);
        let void = f.extreme(false, false);
        if void == cluster {
            f.toggle(cluster, 1.0);
            break;
        }
        f.toggle(void, 1.0);
    }
    let start_on = f.on.clone();
    let start_energy = f.energy.clone();
    let mut rank = vec![0usize; n];
    // (1) remove clusters: ranks ones-1 .. 0
    for r in (0..ones).rev() {
        if r % 256 == 0 {
            cancel.check()?;
        }
        let c = f.extreme(true, true);
        f.toggle(c, -1.0);
        rank[c] = r;
    }
    // (2) fill voids up to half, then (3) fill the tightest clusters of empty texels: the
    // energy of the empty pattern is ΣK − E_on (the truncated kernel has a constant sum), so
    // its highest value among empty texels is again the lowest E_on: one loop serves both
    f.on = start_on;
    f.energy = start_energy;
    for r in ones..n {
        if r % 256 == 0 {
            cancel.check()?;
        }
        let v = f.extreme(false, false);
        f.toggle(v, 1.0);
        rank[v] = r;
    }
    Ok(rank.iter().map(|&r| (r as f64 + 0.5) / n as f64).collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_rank_once_and_deterministic() {
        let t = blue_noise_texture(16, 3).unwrap();
        let mut ranks: Vec<usize> = t.iter().map(|v| (v * 256.0) as usize).collect();
        ranks.sort_unstable();
        assert_eq!(ranks, (0..256).collect::<Vec<_>>());
        assert_eq!(t, blue_noise_texture(16, 3).unwrap());
        assert_ne!(t, blue_noise_texture(16, 4).unwrap());
        assert!(blue_noise_texture(2, 0).is_err());
        assert!(blue_noise_texture(300, 0).is_err());
    }
}
