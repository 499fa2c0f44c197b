//! Numeric building blocks: bit tricks, primes, counter-based hashing, random-access
//! permutations, Gauss–Legendre quadrature, compensated and double-double sums, line fits and
//! special functions. Everything here is a pure function.

pub mod bits;
pub mod fit;
pub mod hash;
pub mod permutation;
pub mod primes;
pub mod quadrature;
pub mod special;
pub mod sum;
