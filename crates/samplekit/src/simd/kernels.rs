//! The dispatch macro and the small loops that several generators share.

/// Defines `$name`, which calls `$body` compiled for the level in use
/// ([`crate::simd::level`]): the body is `#[inline(always)]`, so each variant is the same
/// source vectorized for its instruction set.
macro_rules! dispatch {
    ($name:ident, $body:ident, ($($arg:ident : $ty:ty),*), [$($gen:tt)*]) => {
        $crate::simd::dispatch!($name, $body, ($($arg: $ty),*) -> (), [$($gen)*]);
    };
    ($name:ident, $body:ident, ($($arg:ident : $ty:ty),*) -> $ret:ty, [$($gen:tt)*]) => {
        #[allow(clippy::too_many_arguments)]
        #[inline]
        pub(crate) fn $name<$($gen)*>($($arg: $ty),*) -> $ret {
            #[cfg(target_arch = "x86_64")]
            {
                #[target_feature(enable = "avx512f,avx512vl,avx512dq,avx512bw,gfni,avx2,fma,bmi1,bmi2,popcnt")]
                #[allow(clippy::too_many_arguments)]
                unsafe fn wide<$($gen)*>($($arg: $ty),*) -> $ret { $body($($arg),*) }
                #[target_feature(enable = "avx2,fma,bmi1,bmi2,popcnt")]
                #[allow(clippy::too_many_arguments)]
                unsafe fn avx2<$($gen)*>($($arg: $ty),*) -> $ret { $body($($arg),*) }
                match $crate::simd::level() {
                    // SAFETY: level() is Avx512 only when Isa::Avx512.supported() detected
                    // every feature `wide` enables.
                    $crate::simd::Isa::Avx512 => return unsafe { wide($($arg),*) },
                    // SAFETY: level() is Avx2 only when Isa::Avx2.supported() detected every
                    // feature `avx2` enables.
                    $crate::simd::Isa::Avx2 => return unsafe { avx2($($arg),*) },
                    $crate::simd::Isa::Portable => {}
                }
            }
            $body($($arg),*)
        }
    };
}
pub(crate) use dispatch;

#[inline(always)]
fn xor_map_body<F: Fn(u32) -> u32>(
    hi: u32,
    low: &[u32],
    dst: &mut [f64],
    f: F,
    shift: u32,
    scale: f64,
) {
    for (v, &l) in dst.iter_mut().zip(low) {
        *v = (f(hi ^ l) >> shift) as f64 * scale;
    }
}

dispatch!(xor_map, xor_map_body, (hi: u32, low: &[u32], dst: &mut [f64], f: F, shift: u32, scale: f64), [F: Fn(u32) -> u32]);

#[inline(always)]
fn index_map_body<F: Fn(u64) -> f64>(first: u64, dst: &mut [f64], f: F) {
    for (r, v) in dst.iter_mut().enumerate() {
        *v = f(first + r as u64);
    }
}

dispatch!(index_map, index_map_body, (first: u64, dst: &mut [f64], f: F), [F: Fn(u64) -> f64]);

#[inline(always)]
fn index_round_body<F: Fn(u64) -> u64>(first: u64, dst: &mut [u64], f: F) {
    for (r, v) in dst.iter_mut().enumerate() {
        *v = f(first + r as u64);
    }
}

dispatch!(index_round, index_round_body, (first: u64, dst: &mut [u64], f: F), [F: Fn(u64) -> u64]);

#[inline(always)]
fn add_div_body(v: &mut [f64], cells: &[u64], n: f64) {
    for (x, &c) in v.iter_mut().zip(cells) {
        *x = (c as f64 + *x) / n;
    }
}

dispatch!(add_div, add_div_body, (v: &mut [f64], cells: &[u64], n: f64), []);

/// Whether any value is ≥ n (a branch-free reduction).
#[inline(always)]
fn any_at_least_body(v: &[u64], n: u64) -> bool {
    v.iter().fold(false, |a, &x| a | (x >= n))
}

#[inline(always)]
fn any_at_least_ret(v: &[u64], n: u64, out: &mut bool) {
    *out = any_at_least_body(v, n);
}

dispatch!(any_at_least_into, any_at_least_ret, (v: &[u64], n: u64, out: &mut bool), []);

pub(crate) fn any_at_least(v: &[u64], n: u64) -> bool {
    let mut out = false;
    any_at_least_into(v, n, &mut out);
    out
}

/// Whether any x = (c + u)/n was rounded into the next stratum: x·n ≥ c + 1.
#[inline(always)]
fn past_stratum_ret(v: &[f64], cells: &[u64], n: f64, out: &mut bool) {
    *out = v
        .iter()
        .zip(cells)
        .fold(false, |a, (&x, &c)| a | (x * n >= (c + 1) as f64));
}

dispatch!(past_stratum_into, past_stratum_ret, (v: &[f64], cells: &[u64], n: f64, out: &mut bool), []);

pub(crate) fn any_past_stratum(v: &[f64], cells: &[u64], n: f64) -> bool {
    let mut out = false;
    past_stratum_into(v, cells, n, &mut out);
    out
}
