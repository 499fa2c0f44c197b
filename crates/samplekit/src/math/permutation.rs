//! Random-access permutations of 0..n−1.
//!
//! Kensler (2013, "Correlated Multi-Jittered Sampling", Pixar Technical Memo 13-01) permutes
//! an index without a table by *cycle walking*: apply a hash that is a bijection on the
//! k-bit integers (2^k ≥ n, so fewer than half of them lie outside 0..n) and repeat until
//! the result falls inside 0..n. The sequence of values visited stays inside one cycle of
//! the bijection, so the restriction to 0..n is itself a bijection. Expected iterations < 2.
//!
//! The bijection used here is built from steps that are each invertible on k-bit values:
//! xor with a constant, multiplication by an odd constant modulo 2^k, and xor-shift to the
//! right within the k-bit mask; shifts scale with k so small domains mix as well as large.

/// A pseudo-random permutation of `0..n` chosen by a seed, with its per-seed constants
/// computed once. [`Permutation::apply`] is O(1) expected time, no memory.
#[derive(Debug, Clone, Copy)]
pub struct Permutation {
    n: u64,
    mask: u64,
    s1: u32,
    s2: u32,
    s3: u32,
    p: u64,
    m1: u64,
}

impl Permutation {
    /// The permutation of 0..n for `seed`.
    pub fn new(n: u64, seed: u64) -> Self {
        let k = if n <= 1 {
            1
        } else {
            64 - (n - 1).leading_zeros()
        };
        let mask = if k == 64 { u64::MAX } else { (1u64 << k) - 1 };
        let p = crate::math::hash::mix64(seed ^ 0x5851_f42d_4c95_7f2d);
        Permutation {
            n,
            mask,
            s1: (k / 2).max(1),
            s2: (k / 3).max(1),
            s3: (k * 2 / 3).max(1),
            p,
            m1: (p >> 32) | 1,
        }
    }

    /// One round of the bijection on the k-bit integers (the cycle-walking step). `apply`
    /// repeats it until the value is below n.
    #[inline]
    pub fn round(&self, x: u64) -> u64 {
        let (mask, p) = (self.mask, self.p);
        let mut x = x;
        x ^= p;
        x = x.wrapping_mul(0xe170_893d_8f7a_3b25) & mask;
        x ^= x >> self.s1;
        x = x.wrapping_add(p >> 17);
        x = x.wrapping_mul(self.m1) & mask;
        x ^= x >> self.s2;
        x = x.wrapping_mul(0x0929_eb3f_6935_fa69) & mask;
        x ^= x >> self.s3;
        x ^= p >> 7;
        x = x.wrapping_mul(0x74dc_b303_9e50_1cc3) & mask;
        x ^ (x >> self.s1)
    }

    /// The size n.
    #[inline]
    pub fn len(&self) -> u64 {
        self.n
    }

    /// Whether the domain is empty.
    pub fn is_empty(&self) -> bool {
        self.n == 0
    }

    /// The image of `i` (requires i < n; 0 when n ≤ 1).
    #[inline]
    pub fn apply(&self, i: u64) -> u64 {
        if self.n <= 1 {
            return 0;
        }
        let mut x = i;
        loop {
            x = self.round(x);
            if x < self.n {
                return x;
            }
        }
    }
}

/// The image of `i` under the pseudo-random permutation of `0..n` chosen by `seed`
/// (`Permutation::new(n, seed).apply(i)`). Requires `i < n`; returns 0 when n ≤ 1.
#[inline]
pub fn permute(i: u64, n: u64, seed: u64) -> u64 {
    Permutation::new(n, seed).apply(i)
}

#[cfg(test)]
mod tests {
    use super::*;
    #[test]
    fn is_a_bijection_for_many_sizes_and_seeds() {
        for n in (1..300u64).chain([1000, 1024, 4097, 65536]) {
            for seed in 0..4 {
                let mut seen = vec![false; n as usize];
                for i in 0..n {
                    let j = permute(i, n, seed) as usize;
                    assert!(!seen[j], "n={n} seed={seed} repeats {j}");
                    seen[j] = true;
                }
            }
        }
    }
    #[test]
    fn seeds_give_different_permutations_and_large_n_works() {
        let a: Vec<u64> = (0..64).map(|i| permute(i, 64, 1)).collect();
        let b: Vec<u64> = (0..64).map(|i| permute(i, 64, 2)).collect();
        assert_ne!(a, b);
        let n = u64::MAX - 5;
        assert!(permute(12345, n, 9) < n);
        // The fraction of fixed points of a random permutation is ~1/n: a few, not many.
        let fixed = (0..4096u64).filter(|&i| permute(i, 4096, 3) == i).count();
        assert!(fixed < 10, "{fixed} fixed points");
    }
}
