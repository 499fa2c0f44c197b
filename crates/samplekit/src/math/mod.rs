//! Integer building blocks: bit tricks, primes, counter-based hashing, random-access
//! permutations, Gauss–Legendre quadrature. Everything here is a pure function.

pub mod bits;
pub mod hash;
pub mod permutation;
pub mod primes;
pub mod quadrature;
