//! The samples near one active point or cell, listed by axis and padded with NaN to whole
//! vectors of eight, so the neighbour tests run branch-free over the list.

use super::arr;

/// The samples near one active point, by axis, padded with NaN to whole vectors of eight.
pub(crate) struct Near<const D: usize> {
    pub(crate) coords: [Vec<f64>; D],
    pub(crate) len: usize,
}

impl<const D: usize> Default for Near<D> {
    fn default() -> Self {
        Near {
            coords: std::array::from_fn(|_| Vec::new()),
            len: 0,
        }
    }
}

impl<const D: usize> Near<D> {
    pub(crate) fn clear(&mut self) {
        self.len = 0;
    }

    /// The first and last coordinates of the list (the two of a 2D list).
    pub(crate) fn coords_2d(&self) -> (&[f64], &[f64]) {
        (&self.coords[0], &self.coords[D - 1])
    }

    /// The listed samples and the NaN after them: whole vectors of eight.
    #[inline(always)]
    pub(crate) fn padded(&self) -> usize {
        self.len.div_ceil(8) * 8
    }

    /// Makes the buffers (kept between uses, values past `padded` stale) hold `n` values.
    pub(crate) fn reserve(&mut self, n: usize) {
        for c in &mut self.coords {
            if c.len() < n {
                c.resize(n.div_ceil(8) * 8, f64::NAN);
            }
        }
    }

    pub(crate) fn push(&mut self, p: &[f64; D]) {
        self.reserve(self.len + 8);
        for (c, &v) in self.coords.iter_mut().zip(p) {
            if self.len.is_multiple_of(8) {
                c[self.len..self.len + 8].fill(f64::NAN);
            }
            c[self.len] = v;
        }
        self.len += 1;
    }

    /// Replaces the list by the samples, in order, of the runs (start, count ≤ 8) of
    /// consecutive cells of a dense grid (`coords`, NaN when empty) within squared distance
    /// `reach2` of `centre`.
    #[inline(always)]
    pub(crate) fn gather(
        &mut self,
        coords: &[Vec<f64>; D],
        runs: impl Iterator<Item = (usize, usize)> + Clone,
        centre: &[f64; D],
        reach2: f64,
    ) {
        self.clear();
        #[cfg(target_arch = "x86_64")]
        if crate::simd::avx512() {
            // SAFETY: avx512() held (every feature of the AVX-512 level, POPCNT included, was
            // detected); the kernel checks the runs' bounds itself.
            return unsafe {
                crate::simd::x86::poisson::gather(self, coords, runs, centre, reach2)
            };
        }
        for (start, count) in runs {
            for k in start..start + count {
                let q: [f64; D] = arr(|j| coords[j][k]);
                let d2: f64 = (0..D)
                    .map(|j| (q[j] - centre[j]) * (q[j] - centre[j]))
                    .sum();
                if d2 <= reach2 {
                    self.push(&q);
                }
            }
        }
    }

    /// Whether a sample listed at or after `from` lies closer than r to p (the predicate of
    /// [`Near::conflicts`], one sample at a time: few are checked).
    #[inline(always)]
    pub(crate) fn conflicts_after(&self, from: usize, p: &[f64; D], r2: f64) -> bool {
        (from..self.len).any(|k| {
            let mut sum = 0.0;
            for (j, col) in self.coords.iter().enumerate() {
                sum += (p[j] - col[k]) * (p[j] - col[k]);
            }
            sum < r2
        })
    }

    /// Whether `accept(Σⱼ term(j, sⱼ))` holds for a listed sample s, branch-free over the
    /// list (the NaN padding is accepted by none of the predicates used).
    #[inline(always)]
    pub(crate) fn any_listed(
        &self,
        term: impl Fn(usize, f64) -> f64,
        accept: impl Fn(f64) -> bool,
    ) -> bool {
        let mut hit = [false; 8];
        for k in (0..self.padded()).step_by(8) {
            let mut sum = [0.0f64; 8];
            for (j, col) in self.coords.iter().enumerate() {
                let c: &[f64; 8] = col[k..k + 8].try_into().expect("eight");
                for l in 0..8 {
                    sum[l] += term(j, c[l]);
                }
            }
            for l in 0..8 {
                hit[l] |= accept(sum[l]);
            }
        }
        hit.iter().fold(false, |a, &b| a | b)
    }

    /// Whether a listed sample lies closer than r (r2 = r²) to p: the same test as
    /// [`Grid::conflicts`].
    #[inline(always)]
    pub(crate) fn conflicts(&self, p: &[f64; D], r2: f64) -> bool {
        self.any_listed(|j, s| (p[j] - s) * (p[j] - s), |d2| d2 < r2)
    }
}

impl<const D: usize> Near<D> {
    /// Whether one listed sample's disk contains the box [lo, hi]: the predicate of
    /// [`Grid::covered`] (without wrap-around), with the same operations.
    #[inline(always)]
    pub(crate) fn covers(&self, lo: &[f64; D], hi: &[f64; D], r2: f64) -> bool {
        let far = |a: f64, b: f64| if a > b { a } else { b };
        self.any_listed(
            |j, s| far((s - lo[j]).abs(), (hi[j] - s).abs()).powi(2),
            |d2| d2 <= r2,
        )
    }
}
