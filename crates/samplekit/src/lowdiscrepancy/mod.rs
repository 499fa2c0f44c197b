//! The low-discrepancy core: radical inverses in any base with digit permutations and Owen
//! scrambling, base-2 scramblers, Sobol' generator matrices from the Joe–Kuo data, and the
//! randomization kinds as values.

pub mod digit_permutation;
pub mod nested_affine;
pub mod owen;
pub mod radical_inverse;
pub mod scramble;
pub mod sobol_matrices;

pub use scramble::Scramble;
