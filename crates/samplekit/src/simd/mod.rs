//! The instruction-set levels and the one place that chooses between them.
//!
//! Three levels: [`Isa::Portable`] (baseline x86-64, SSE2, or any other architecture),
//! [`Isa::Avx2`] (AVX2, FMA, BMI1, BMI2, POPCNT) and [`Isa::Avx512`] (AVX-512 F, VL, DQ, BW
//! and GFNI on top of the AVX2 level: Ice Lake, Zen 4 and later; an AVX-512 CPU without GFNI,
//! such as Skylake-SP, runs the AVX2 level). The level is the best the CPU has, or the one
//! `SAMPLEKIT_ISA=portable|avx2|avx512` asks for, read once per process; [`isa`] reports an
//! unknown value or a level the CPU lacks as an error naming the levels available, and the
//! entry points return that error: [`crate::points::generate`], [`crate::sampler::build`],
//! [`crate::metrics::Points::new`] (every metric), [`crate::filter::Filter::new`] and
//! [`crate::scene::Scene::new`].
//!
//! Kernels are written once, in plain Rust over small arrays (`#[inline(always)]` bodies), and
//! the `dispatch!` macro compiles each body for every level and calls the one in use; the
//! compiler vectorizes the same code for each, so every level gives the same bits (integer
//! arithmetic, or the same IEEE operations in the same order, fused where the body says
//! `mul_add`). The kernels written with AVX-512 intrinsics (where the compiler's vectorization
//! was measurably slower) live in `simd::x86`, each naming the portable code it must equal,
//! and run only when the level in use is `Avx512`. Tests compare every level the host has
//! with the portable one (bit for bit; the L2 pair sums, which add in another order, to a few
//! ulps), and `scripts/test.sh` runs the core's suite under each.

mod kernels;
pub(crate) mod lanes;
#[cfg(target_arch = "x86_64")]
pub(crate) mod x86;

pub(crate) use kernels::*;

use crate::error::{Error, Result};
use std::sync::OnceLock;

/// An instruction-set level (ordered: a CPU with one has every lower one).
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Isa {
    /// No vector extension beyond the target's baseline.
    Portable,
    /// AVX2 with FMA, BMI1, BMI2 and POPCNT.
    Avx2,
    /// AVX-512 F, VL, DQ, BW and GFNI, with everything of `Avx2`.
    Avx512,
}

impl Isa {
    /// Every level, lowest first.
    pub const ALL: [Isa; 3] = [Isa::Portable, Isa::Avx2, Isa::Avx512];

    /// `portable`, `avx2` or `avx512`.
    pub fn name(self) -> &'static str {
        match self {
            Isa::Portable => "portable",
            Isa::Avx2 => "avx2",
            Isa::Avx512 => "avx512",
        }
    }

    /// Whether this CPU can run the level.
    pub fn supported(self) -> bool {
        match self {
            Isa::Portable => true,
            #[cfg(target_arch = "x86_64")]
            Isa::Avx2 => {
                std::arch::is_x86_feature_detected!("avx2")
                    && std::arch::is_x86_feature_detected!("fma")
                    && std::arch::is_x86_feature_detected!("bmi1")
                    && std::arch::is_x86_feature_detected!("bmi2")
                    && std::arch::is_x86_feature_detected!("popcnt")
            }
            #[cfg(target_arch = "x86_64")]
            Isa::Avx512 => {
                Isa::Avx2.supported()
                    && std::arch::is_x86_feature_detected!("avx512f")
                    && std::arch::is_x86_feature_detected!("avx512vl")
                    && std::arch::is_x86_feature_detected!("avx512dq")
                    && std::arch::is_x86_feature_detected!("avx512bw")
                    && std::arch::is_x86_feature_detected!("gfni")
            }
            #[cfg(not(target_arch = "x86_64"))]
            _ => false,
        }
    }
}

impl std::fmt::Display for Isa {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// The levels this CPU supports, lowest first.
pub fn available() -> Vec<Isa> {
    Isa::ALL.into_iter().filter(|l| l.supported()).collect()
}

/// The best level this CPU supports.
pub fn detected() -> Isa {
    *available().last().unwrap_or(&Isa::Portable)
}

/// The level `text` names, if this CPU supports it.
pub fn parse(text: &str) -> Result<Isa> {
    let names: Vec<&str> = Isa::ALL.iter().map(|l| l.name()).collect();
    let level = Isa::ALL
        .into_iter()
        .find(|l| l.name() == text.trim().to_ascii_lowercase())
        .ok_or_else(|| Error::unknown("SAMPLEKIT_ISA level", text, &names))?;
    if !level.supported() {
        let have: Vec<&str> = available().iter().map(|l| l.name()).collect();
        return Err(Error::invalid(
            "SAMPLEKIT_ISA",
            format!(
                "this CPU does not support {level}; available: {}",
                have.join(", ")
            ),
        ));
    }
    Ok(level)
}

/// The level in use: `SAMPLEKIT_ISA` when set (and valid), else [`detected`]; decided once.
pub fn isa() -> Result<Isa> {
    static ISA: OnceLock<Result<Isa>> = OnceLock::new();
    ISA.get_or_init(|| match std::env::var("SAMPLEKIT_ISA") {
        Ok(v) if !v.trim().is_empty() => parse(&v),
        _ => Ok(detected()),
    })
    .clone()
}

#[cfg(test)]
thread_local! {
    static FORCED: std::cell::Cell<Option<Isa>> = const { std::cell::Cell::new(None) };
}

/// Runs `f` on this thread with the level forced to `level` (tests of the agreement between
/// levels; other threads keep the process's level).
#[cfg(test)]
pub(crate) fn with_level<T>(level: Isa, f: impl FnOnce() -> T) -> T {
    assert!(level.supported(), "{level} is not supported here");
    let old = FORCED.with(|c| c.replace(Some(level)));
    let out = f();
    FORCED.with(|c| c.set(old));
    out
}

/// The level the kernels use: [`isa`], or the portable level when `SAMPLEKIT_ISA` is invalid
/// (the entry points report that error before any kernel runs).
#[inline]
pub(crate) fn level() -> Isa {
    #[cfg(test)]
    if let Some(l) = FORCED.with(|c| c.get()) {
        return l;
    }
    static LEVEL: OnceLock<Isa> = OnceLock::new();
    *LEVEL.get_or_init(|| isa().unwrap_or(Isa::Portable))
}

/// Whether the AVX-512 kernels may run (every feature of [`Isa::Avx512`] was detected).
#[inline]
pub(crate) fn avx512() -> bool {
    level() == Isa::Avx512
}

/// Whether the GFNI kernels may run: the CPU has GFNI and the level is above portable.
#[inline]
pub(crate) fn gfni() -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        static HAS: OnceLock<bool> = OnceLock::new();
        level() >= Isa::Avx2 && *HAS.get_or_init(|| std::arch::is_x86_feature_detected!("gfni"))
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        false
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_parse_and_unsupported_levels_are_errors() {
        for l in available() {
            assert_eq!(parse(l.name()).unwrap(), l);
            assert_eq!(parse(&l.name().to_ascii_uppercase()).unwrap(), l);
        }
        let e = parse("sse9").unwrap_err().to_string();
        assert!(
            e.contains("sse9") && e.contains("portable, avx2, avx512"),
            "{e}"
        );
        for l in Isa::ALL {
            if !l.supported() {
                let e = parse(l.name()).unwrap_err().to_string();
                assert!(
                    e.contains(l.name()) && e.contains("available: portable"),
                    "{e}"
                );
            }
        }
        assert_eq!(available()[0], Isa::Portable);
        assert!(Isa::Portable < Isa::Avx2 && Isa::Avx2 < Isa::Avx512);
    }

    #[test]
    fn forcing_a_level_is_seen_by_the_kernels() {
        for l in available() {
            assert_eq!(with_level(l, level), l);
        }
    }
}
