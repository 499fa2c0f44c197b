//! Axis ticks: round steps (1, 2 or 5 × 10ᵏ) on linear axes, powers on log axes, their
//! labels, and the axes' extents.

use super::{Axis, Scale};

pub(super) fn extent(axis: &Axis, values: &[f64]) -> (f64, f64) {
    if let Some((a, b)) = axis.range {
        return (axis.map(a), axis.map(b));
    }
    let lo = values.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = values.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    if !lo.is_finite() || !hi.is_finite() {
        return (0.0, 1.0);
    }
    if hi - lo < 1e-12 * lo.abs().max(1e-300) {
        let p = if lo == 0.0 { 1.0 } else { lo.abs() * 0.1 };
        return (lo - p, hi + p);
    }
    let p = (hi - lo) * 0.04;
    (lo - p, hi + p)
}

pub(super) struct Tick {
    /// Position in the axis' transformed coordinates.
    pub at: f64,
    /// Markup (may hold a superscript `<tspan>`); empty for minor ticks.
    pub label: String,
    pub major: bool,
}

/// 1, 2 or 5 × 10ᵏ: the round step nearest above `raw` (> 0).
pub(crate) fn nice_step(raw: f64) -> f64 {
    let p = 10f64.powf(raw.log10().floor());
    [1.0, 2.0, 5.0, 10.0]
        .iter()
        .map(|m| m * p)
        .find(|s| *s >= raw * 0.999)
        .unwrap_or(10.0 * p)
}

/// A number for a tick label: fixed with the step's decimals, or 2×10⁻⁵ style when tiny or
/// huge; the minus sign is U+2212.
pub(super) fn number(v: f64, step: f64) -> String {
    let v = if v.abs() < step * 1e-6 { 0.0 } else { v };
    let a = v.abs();
    let text = if a != 0.0 && !(1e-3..1e5).contains(&a) {
        let e = a.log10().floor() as i32;
        let m = v / 10f64.powi(e);
        let m = format!("{m:.2}");
        let m = m.trim_end_matches('0').trim_end_matches('.');
        format!("{m}×10{}", sup(e))
    } else {
        let decimals = (-(step.log10().floor()) as i32).max(0) as usize;
        format!("{v:.decimals$}")
    };
    text.replace('-', "\u{2212}")
}

pub(super) fn sup(e: i32) -> String {
    format!(
        "<tspan dy=\"-5\" font-size=\"9\">{}</tspan>",
        e.to_string().replace('-', "\u{2212}")
    )
}

/// Four significant digits, for hover text.
pub(super) fn sig(v: f64) -> String {
    if v == 0.0 || !v.is_finite() {
        return format!("{v}");
    }
    let a = v.abs();
    if v.fract() == 0.0 && a < 1e9 {
        format!("{v}")
    } else if !(1e-3..1e6).contains(&a) {
        format!("{v:.3e}")
    } else {
        let decimals = (3 - a.log10().floor() as i32).max(0) as usize;
        format!("{v:.decimals$}")
    }
}

/// How many labels fit along `length` px at `per` px each (2 to 9).
pub(super) fn room(length: f64, per: f64) -> f64 {
    (length / per).clamp(2.0, 9.0)
}

/// The ticks of an axis over [lo, hi] (its coordinates), about `most` of them labelled at
/// most: an axis' length in px over the room a label needs.
pub(super) fn ticks(axis: &Axis, lo: f64, hi: f64, most: f64) -> Vec<Tick> {
    let mut out = Vec::new();
    match axis.scale {
        Scale::Linear => {
            let step = nice_step((hi - lo) / most);
            if !(step.is_finite() && step > 0.0) {
                return out; // an empty range: no ticks rather than an endless loop
            }
            let first = (lo / step).ceil() as i64;
            let last = (hi / step).floor() as i64;
            for k in first..=last {
                let v = k as f64 * step;
                out.push(Tick {
                    at: v,
                    label: number(v, step),
                    major: true,
                });
            }
        }
        Scale::Log2 => {
            let (a, b) = (lo.ceil() as i32, hi.floor() as i32);
            let stride = ((b - a + 1) as f64 / most).ceil().max(1.0) as i32;
            for e in a..=b {
                let major = (e - a) % stride == 0;
                let label = if !major {
                    String::new()
                } else if (0..=30).contains(&e) {
                    format!("{}", 1u64 << e)
                } else {
                    format!("2{}", sup(e))
                };
                out.push(Tick {
                    at: e as f64,
                    label,
                    major,
                });
            }
        }
        Scale::Log10 => {
            let (a, b) = (lo.ceil() as i32, hi.floor() as i32);
            if b - a >= 1 {
                let stride = ((b - a + 1) as f64 / most).ceil().max(1.0) as i32;
                for e in (lo.floor() as i32)..=b {
                    if e >= a && (e - a) % stride == 0 {
                        let label = match e {
                            0 => "1".to_string(),
                            1 => "10".to_string(),
                            _ => format!("10{}", sup(e)),
                        };
                        out.push(Tick {
                            at: e as f64,
                            label,
                            major: true,
                        });
                    }
                    if b - a <= 6 {
                        for m in 2..10 {
                            let at = e as f64 + (m as f64).log10();
                            if at > lo && at < hi {
                                out.push(Tick {
                                    at,
                                    label: String::new(),
                                    major: false,
                                });
                            }
                        }
                    }
                }
            } else {
                // less than a decade: 1, 2, 5 × 10ᵏ (or every step of 1..9 × 10ᵏ)
                for e in (lo.floor() as i32)..=(hi.ceil() as i32) {
                    for m in 1..10 {
                        let v = m as f64 * 10f64.powi(e);
                        let at = v.log10();
                        if at >= lo && at <= hi {
                            let labelled = hi - lo < 0.5 || matches!(m, 1 | 2 | 5);
                            out.push(Tick {
                                at,
                                label: if labelled {
                                    number(v, 10f64.powi(e))
                                } else {
                                    String::new()
                                },
                                major: labelled,
                            });
                        }
                    }
                }
            }
        }
    }
    out
}
