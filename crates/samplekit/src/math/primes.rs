//! The table of the first [`PRIME_COUNT`] primes (2, 3, 5, …, 104729), built once by a sieve of
//! Eratosthenes. Halton dimension j uses the j-th prime.

use std::sync::OnceLock;

/// How many primes the table holds: the first 10,000 (the largest is 104,729).
pub const PRIME_COUNT: usize = 10_000;

static PRIMES: OnceLock<Vec<u32>> = OnceLock::new();

/// The first [`PRIME_COUNT`] primes in increasing order.
pub fn primes() -> &'static [u32] {
    PRIMES.get_or_init(|| {
        // The 10,000th prime is 104,729; sieve just past it.
        let limit = 104_730usize;
        let mut composite = vec![false; limit];
        let mut out = Vec::with_capacity(PRIME_COUNT);
        for p in 2..limit {
            if !composite[p] {
                out.push(p as u32);
                let mut q = p * p;
                while q < limit {
                    composite[q] = true;
                    q += p;
                }
            }
        }
        out.truncate(PRIME_COUNT);
        out
    })
}

/// The prime for dimension `j` (0-based: `prime(0) = 2`), or `None` beyond the table.
pub fn prime(j: usize) -> Option<u32> {
    primes().get(j).copied()
}

#[cfg(test)]
mod tests {
    use super::*;
    #[test]
    fn table_is_the_primes() {
        let p = primes();
        assert_eq!(p.len(), PRIME_COUNT);
        assert_eq!(&p[..10], &[2, 3, 5, 7, 11, 13, 17, 19, 23, 29]);
        assert_eq!(p[999], 7919);
        assert_eq!(p[PRIME_COUNT - 1], 104_729);
        // Trial division on a sample of entries.
        for &q in p.iter().step_by(97) {
            assert!((2..).take_while(|d| d * d <= q).all(|d| q % d != 0), "{q}");
        }
        assert_eq!(prime(PRIME_COUNT), None);
    }
}
