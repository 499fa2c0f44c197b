//! Eight f32 lanes and their masks, in plain Rust: each operation is a loop over the lanes
//! that a `dispatch!` body compiles to one vector instruction on AVX2 and AVX-512 (two on
//! SSE2), doing per lane the IEEE operation its scalar twin does, so code written on them
//! gives the scalar code's bits. Masks are all-ones or all-zero lanes, combined with `&`,
//! `|`, `!` and applied by [`M8::select`], so no lane needs a branch.

use std::ops::{Add, BitAnd, BitOr, Div, Mul, Neg, Not, Sub};

/// Lanes per vector.
pub(crate) const LANES: usize = 8;

/// Eight f32 lanes.
#[derive(Clone, Copy, Debug, PartialEq)]
#[repr(align(32))]
pub(crate) struct F8(pub [f32; LANES]);

/// A lane mask: each lane all ones (true) or zero (false).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[repr(align(32))]
pub(crate) struct M8(pub [u32; LANES]);

#[inline(always)]
fn map(f: impl Fn(usize) -> f32) -> F8 {
    let mut r = [0.0; LANES];
    for (l, v) in r.iter_mut().enumerate() {
        *v = f(l);
    }
    F8(r)
}

#[inline(always)]
fn test(f: impl Fn(usize) -> bool) -> M8 {
    let mut r = [0; LANES];
    for (l, v) in r.iter_mut().enumerate() {
        *v = if f(l) { u32::MAX } else { 0 };
    }
    M8(r)
}

impl F8 {
    /// Every lane `v`.
    #[inline(always)]
    pub fn splat(v: f32) -> F8 {
        F8([v; LANES])
    }
    /// Lane l from `f(l)`.
    #[inline(always)]
    pub fn from_fn(f: impl Fn(usize) -> f32) -> F8 {
        map(f)
    }
    #[inline(always)]
    pub fn sqrt(self) -> F8 {
        map(|l| self.0[l].sqrt())
    }
    #[inline(always)]
    pub fn abs(self) -> F8 {
        map(|l| self.0[l].abs())
    }
    /// `f32::copysign` per lane (the magnitude of `self`, the sign bit of `sign`), as bit
    /// operations, which vectorise where the per-lane call does not.
    #[inline(always)]
    pub fn copysign(self, sign: F8) -> F8 {
        map(|l| {
            let (m, s) = (self.0[l].to_bits(), sign.0[l].to_bits());
            f32::from_bits(m & 0x7fff_ffff | s & 0x8000_0000)
        })
    }
    /// `f32::min` per lane (a NaN lane gives the other operand).
    #[inline(always)]
    pub fn min(self, o: F8) -> F8 {
        map(|l| self.0[l].min(o.0[l]))
    }
    /// `f32::max` per lane.
    #[inline(always)]
    pub fn max(self, o: F8) -> F8 {
        map(|l| self.0[l].max(o.0[l]))
    }
    #[inline(always)]
    pub fn lt(self, o: F8) -> M8 {
        test(|l| self.0[l] < o.0[l])
    }
    #[inline(always)]
    pub fn le(self, o: F8) -> M8 {
        test(|l| self.0[l] <= o.0[l])
    }
    #[inline(always)]
    pub fn gt(self, o: F8) -> M8 {
        test(|l| self.0[l] > o.0[l])
    }
    #[inline(always)]
    pub fn ge(self, o: F8) -> M8 {
        test(|l| self.0[l] >= o.0[l])
    }
    #[inline(always)]
    pub fn eq(self, o: F8) -> M8 {
        test(|l| self.0[l] == o.0[l])
    }
}

impl M8 {
    /// Every lane `b`.
    #[inline(always)]
    pub fn splat(b: bool) -> M8 {
        M8([if b { u32::MAX } else { 0 }; LANES])
    }
    /// Lane l set where `f(l)`.
    #[inline(always)]
    pub fn from_fn(f: impl Fn(usize) -> bool) -> M8 {
        test(f)
    }
    /// Per lane: `a` where set, else `b`.
    #[inline(always)]
    pub fn select(self, a: F8, b: F8) -> F8 {
        let mut r = [0.0; LANES];
        for (l, v) in r.iter_mut().enumerate() {
            let m = self.0[l];
            *v = f32::from_bits(a.0[l].to_bits() & m | b.0[l].to_bits() & !m);
        }
        F8(r)
    }
    /// Per lane: `a` where set, else `b` (integer lanes).
    #[inline(always)]
    pub fn select_u32(self, a: [u32; LANES], b: [u32; LANES]) -> [u32; LANES] {
        let mut r = [0; LANES];
        for (l, v) in r.iter_mut().enumerate() {
            *v = a[l] & self.0[l] | b[l] & !self.0[l];
        }
        r
    }
    /// Whether any lane is set.
    #[inline(always)]
    pub fn any(self) -> bool {
        self.0.iter().fold(0, |a, &m| a | m) != 0
    }
    /// Whether lane `l` is set.
    #[cfg(test)]
    pub fn get(self, l: usize) -> bool {
        self.0[l] != 0
    }
}

macro_rules! binary {
    ($tr:ident, $f:ident, $op:tt) => {
        impl $tr for F8 {
            type Output = F8;
            #[inline(always)]
            fn $f(self, o: F8) -> F8 {
                map(|l| self.0[l] $op o.0[l])
            }
        }
        impl $tr<f32> for F8 {
            type Output = F8;
            #[inline(always)]
            fn $f(self, o: f32) -> F8 {
                map(|l| self.0[l] $op o)
            }
        }
        impl $tr<F8> for f32 {
            type Output = F8;
            #[inline(always)]
            fn $f(self, o: F8) -> F8 {
                map(|l| self $op o.0[l])
            }
        }
    };
}
binary!(Add, add, +);
binary!(Sub, sub, -);
binary!(Mul, mul, *);
binary!(Div, div, /);

impl Neg for F8 {
    type Output = F8;
    #[inline(always)]
    fn neg(self) -> F8 {
        map(|l| -self.0[l])
    }
}

impl BitAnd for M8 {
    type Output = M8;
    #[inline(always)]
    fn bitand(self, o: M8) -> M8 {
        let mut r = self.0;
        for (v, &b) in r.iter_mut().zip(&o.0) {
            *v &= b;
        }
        M8(r)
    }
}

impl BitOr for M8 {
    type Output = M8;
    #[inline(always)]
    fn bitor(self, o: M8) -> M8 {
        let mut r = self.0;
        for (v, &b) in r.iter_mut().zip(&o.0) {
            *v |= b;
        }
        M8(r)
    }
}

impl Not for M8 {
    type Output = M8;
    #[inline(always)]
    fn not(self) -> M8 {
        M8(self.0.map(|v| !v))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lanes_do_the_scalar_operations() {
        // (black boxes: the operations at run time, as a kernel does them, not folded)
        let a = std::hint::black_box(F8([
            1.5,
            -0.0,
            0.0,
            f32::NAN,
            3.0,
            -2.0,
            f32::INFINITY,
            1e-30,
        ]));
        let b = std::hint::black_box(F8([2.0, 0.0, -0.0, 1.0, f32::NAN, -2.0, 5.0, 3e-30]));
        for l in 0..LANES {
            let (x, y) = std::hint::black_box((a.0[l], b.0[l]));
            // the same bits, or both NaN (Rust leaves a NaN's sign and payload open)
            let same = |v: F8, w: f32| {
                let u = v.0[l];
                assert!(
                    u.to_bits() == w.to_bits() || u.is_nan() && w.is_nan(),
                    "{u} {w}"
                );
            };
            same(a + b, x + y);
            same(a - b, x - y);
            same(a * b, x * y);
            same(a / b, x / y);
            same(a.min(b), x.min(y));
            same(a.max(b), x.max(y));
            same(-a, -x);
            same(a.sqrt(), x.sqrt());
            same(a.abs(), x.abs());
            // (copysign is defined on the bits, NaN's sign included)
            assert_eq!(a.copysign(b).0[l].to_bits(), x.copysign(y).to_bits());
            assert_eq!(b.copysign(a).0[l].to_bits(), y.copysign(x).to_bits());
            assert_eq!(a.lt(b).get(l), x < y);
            assert_eq!(a.le(b).get(l), x <= y);
            assert_eq!(a.gt(b).get(l), x > y);
            assert_eq!(a.ge(b).get(l), x >= y);
            assert_eq!(a.eq(b).get(l), x == y);
            let m = a.lt(b);
            same(m.select(a, b), if x < y { x } else { y });
            assert_eq!((!m).get(l), !m.get(l));
            assert!(!(m & a.gt(b)).get(l));
            assert_eq!((m | a.ge(b)).get(l), x < y || x >= y);
        }
        assert!(a.lt(b).any() && !M8::splat(false).any());
    }
}
