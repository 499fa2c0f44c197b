//! Runtime CPU dispatch for the hot loops. Each kernel is one generic `#[inline(always)]` loop,
//! compiled three times — baseline x86-64 (SSE2), AVX2+FMA, AVX-512 — and the widest one the
//! CPU supports is called. The compiler auto-vectorizes the same scalar code, so every variant
//! gives the same bits (integer arithmetic, and the same IEEE operations in the same order).

/// Calls `body` compiled for the best instruction set available.
macro_rules! dispatch {
    ($name:ident, $body:ident, ($($arg:ident : $ty:ty),*), [$($gen:tt)*]) => {
        #[allow(clippy::too_many_arguments)]
        pub(crate) fn $name<$($gen)*>($($arg: $ty),*) {
            #[cfg(target_arch = "x86_64")]
            {
                #[target_feature(enable = "avx512f,avx512vl,avx512dq,avx512bw,gfni,avx2,fma,bmi2")]
                #[allow(clippy::too_many_arguments)]
                unsafe fn wide<$($gen)*>($($arg: $ty),*) { $body($($arg),*) }
                #[target_feature(enable = "avx2,fma,bmi2")]
                #[allow(clippy::too_many_arguments)]
                unsafe fn avx2<$($gen)*>($($arg: $ty),*) { $body($($arg),*) }
                if std::arch::is_x86_feature_detected!("avx512f")
                    && std::arch::is_x86_feature_detected!("avx512vl")
                    && std::arch::is_x86_feature_detected!("avx512dq")
                    && std::arch::is_x86_feature_detected!("avx512bw")
                    && std::arch::is_x86_feature_detected!("gfni")
                {
                    // SAFETY: the features this variant is compiled for were detected above.
                    return unsafe { wide($($arg),*) };
                }
                if std::arch::is_x86_feature_detected!("avx2")
                    && std::arch::is_x86_feature_detected!("fma")
                    && std::arch::is_x86_feature_detected!("bmi2")
                {
                    // SAFETY: as above.
                    return unsafe { avx2($($arg),*) };
                }
            }
            $body($($arg),*)
        }
    };
}
pub(crate) use dispatch;

/// Whether the CPU has AVX-512 F and DQ, for the kernels written with intrinsics (checked once).
pub(crate) fn has_avx512() -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        static HAS: std::sync::OnceLock<bool> = std::sync::OnceLock::new();
        *HAS.get_or_init(|| {
            std::arch::is_x86_feature_detected!("avx512f")
                && std::arch::is_x86_feature_detected!("avx512dq")
        })
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        false
    }
}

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
