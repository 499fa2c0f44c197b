//! The kernels written with x86 intrinsics, each the twin of a portable body it must equal bit
//! for bit (its module names it; the tests compare them on every level the host has). Every
//! function here is `unsafe` only because it needs its CPU features: call it only where
//! [`super::avx512`] (or, for [`gfni`], [`super::gfni`]) holds — except the SSE2 kernel of
//! [`owen`], which every x86-64 CPU has.

pub(crate) mod affine;
pub(crate) mod gfni;
pub(crate) mod l2;
pub(crate) mod owen;
pub(crate) mod poisson;
