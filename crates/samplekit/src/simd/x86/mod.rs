//! The kernels written with x86 intrinsics, each the twin of a portable body it must equal bit
//! for bit (its module names it; the tests compare them on every level the host has). Every
//! function here is `unsafe` only because it needs its CPU features: call it only where
//! [`super::avx512`] (or, for [`gfni`], [`super::gfni`]) holds — except the SSE2 kernels of
//! [`owen`] and [`affine`], which every x86-64 CPU has, and [`affine`]'s AVX2 one, called at
//! the AVX2 level.

pub(crate) mod affine;
pub(crate) mod gfni;
pub(crate) mod l2;
pub(crate) mod owen;
pub(crate) mod poisson;
