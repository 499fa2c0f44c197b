//! Reconstruction filters and filter importance sampling (pbrt 4th ed., §8.8).
//!
//! Every filter here is separable, f(x, y) = f₁(x) f₁(y), with the same radius r on both axes
//! (f₁ is zero for |x| ≥ r). Offsets are in pixels from the pixel centre.
//!
//! | name | f₁(x) on \|x\| < r | default r | ∫ f₁ |
//! |---|---|---|---|
//! | `box` | 1 (on −r ≤ x < r, so box-filtered pixels partition the plane) | ½ | 2r |
//! | `triangle` | r − \|x\| | 1 | r² |
//! | `gaussian` | N(x; σ) − N(r; σ), N the normal density (σ = ½) | 3/2 | erf(r/σ√2) − 2r N(r; σ) |
//! | `mitchell` | M_{B,C}(2x/r), Mitchell & Netravali 1988 (B = C = ⅓) | 2 | r/2 (M has unit area) |
//! | `catmull-rom` | `mitchell` with B = 0, C = ½ | 2 | r/2 |
//! | `lanczos` | sinc(x) sinc(x/τ), the Lanczos-windowed sinc (τ = 3) | τ | Gauss–Legendre, once |
//! | `sinc` | sinc(x) = sin(πx)/(πx), the ideal low-pass filter cut at r | 4 | Gauss–Legendre, once |
//!
//! Integrals without a closed form are computed once at construction by a composite
//! 20-point Gauss–Legendre rule on panels of at most ¼ pixel split at every integer (error far
//! below 1e-12), never per call.
//!
//! **Importance sampling** ([`Filter::sample`]) maps u ∈ [0,1)² to an offset drawn with density
//! p ∝ |f| and the weight f/p, so that E\[weight\] = ∫f and negative lobes give negative weights.
//! `box`, `triangle` and `gaussian` are inverted analytically (the Gaussian's CDF by a
//! safeguarded Newton iteration) and have the constant weight ∫f; the others draw from a
//! piecewise-constant table of |f₁| averaged over 64 cells per pixel of radius. For a separable
//! filter, sampling each axis from its own table is the same distribution as pbrt's 2D table
//! of |f| and costs two 1D look-ups.

use crate::error::{Error, Result};
use crate::math::quadrature::Rule;
use crate::math::special::erf;
use crate::options::{OptionKind, OptionSpec, Options};
use std::f64::consts::{PI, SQRT_2};

/// A filter in the registry.
pub struct FilterInfo {
    /// The name the registry knows it by.
    pub name: &'static str,
    /// One line on what it is.
    pub summary: &'static str,
    /// Its options, with their defaults and ranges.
    pub options: &'static [OptionSpec],
}

macro_rules! opt {
    ($name:expr, $default:expr, $range:expr, $help:expr) => {
        OptionSpec {
            name: $name,
            kind: OptionKind::Float,
            default: $default,
            range: $range,
            help: $help,
        }
    };
}

const RADIUS_RANGE: &str = "0 < radius <= 32 pixels";
const MITCHELL_RANGE: &str = "-10..=10, usually 0..=1 (outside it a warning)";

static FILTERS: &[FilterInfo] = &[
    FilterInfo {
        name: "box",
        summary: "constant over the square of half-width r (the pixel average at r = 1/2)",
        options: &[opt!("radius", "0.5", RADIUS_RANGE, "half-width in pixels")],
    },
    FilterInfo {
        name: "triangle",
        summary: "tent r - |x| per axis",
        options: &[opt!("radius", "1", RADIUS_RANGE, "half-width in pixels")],
    },
    FilterInfo {
        name: "gaussian",
        summary: "normal density minus its value at the radius (goes to zero at r)",
        options: &[
            opt!("radius", "1.5", RADIUS_RANGE, "half-width in pixels"),
            opt!(
                "sigma",
                "0.5",
                "0 < sigma <= 32",
                "standard deviation in pixels"
            ),
        ],
    },
    FilterInfo {
        name: "mitchell",
        summary: "Mitchell-Netravali cubic with parameters B, C (negative lobes)",
        options: &[
            opt!("radius", "2", RADIUS_RANGE, "half-width in pixels"),
            opt!("b", "1/3", MITCHELL_RANGE, "blur parameter B"),
            opt!("c", "1/3", MITCHELL_RANGE, "ringing parameter C"),
        ],
    },
    FilterInfo {
        name: "catmull-rom",
        summary: "the Mitchell-Netravali cubic with B = 0, C = 1/2 (interpolating)",
        options: &[opt!("radius", "2", RADIUS_RANGE, "half-width in pixels")],
    },
    FilterInfo {
        name: "lanczos",
        summary: "sinc windowed by a wider sinc: sinc(x) sinc(x/tau)",
        options: &[
            opt!(
                "radius",
                "",
                RADIUS_RANGE,
                "half-width in pixels (default tau)"
            ),
            opt!("tau", "3", "0 < tau <= 32", "window width (Lanczos-tau)"),
        ],
    },
    FilterInfo {
        name: "sinc",
        summary: "the ideal low-pass filter sin(pi x)/(pi x), cut at the radius",
        options: &[opt!("radius", "4", RADIUS_RANGE, "half-width in pixels")],
    },
];

/// Every filter.
pub fn filters() -> &'static [FilterInfo] {
    FILTERS
}

/// The filter called `name` (`tent` is another name of `triangle`).
pub fn filter_info(name: &str) -> Result<&'static FilterInfo> {
    let name = if name == "tent" { "triangle" } else { name };
    FILTERS.iter().find(|f| f.name == name).ok_or_else(|| {
        let names: Vec<&str> = FILTERS.iter().map(|f| f.name).collect();
        Error::unknown("filter", name, &names)
    })
}

#[derive(Debug, Clone, Copy, PartialEq)]
enum Shape {
    Box,
    Triangle,
    /// σ and the subtracted edge value N(r; σ).
    Gaussian {
        sigma: f64,
        edge: f64,
    },
    /// The cubic's coefficients on [0, 1) and [1, 2), highest power first, divided by 6.
    Mitchell {
        near: [f64; 4],
        far: [f64; 4],
    },
    Lanczos {
        tau: f64,
    },
    Sinc,
}

/// An importance sample of a filter: the offset from the pixel centre and the weight f/p.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FilterSample {
    /// The offset from the pixel centre, in pixels.
    pub offset: [f64; 2],
    /// f/p (negative on a negative lobe).
    pub weight: f64,
}

/// A piecewise-constant density over [−r, r]: cell averages of |f₁| and their running sums.
#[derive(Debug, Clone)]
struct Table {
    cell: f64,
    values: Vec<f64>,
    /// cdf[k] = Σ_{j<k} values[j] · cell; cdf.len() = values.len() + 1.
    cdf: Vec<f64>,
}

/// A reconstruction filter (see the module docs for the family).
///
/// ```
/// use samplekit::filter::Filter;
/// use samplekit::Options;
///
/// let tent = Filter::new("triangle", &Options::new())?;
/// assert_eq!(tent.radius(), 1.0);
/// assert_eq!(tent.evaluate(0.5, 0.0), 0.5); // (r − |x|)(r − |y|)
/// assert_eq!(tent.integral(), 1.0); // r² per axis, separable
/// // importance sampling: offsets drawn from |f|, weights f/p (constant for a tent)
/// let s = tent.sample([0.3, 0.9]);
/// assert!(s.offset.iter().all(|o| o.abs() < 1.0));
/// assert!((s.weight - tent.integral()).abs() < 1e-12);
/// // parameters are checked: a Gaussian's sigma must be positive
/// let bad = Options::from_texts("gaussian", samplekit::filter::filter_info("gaussian")?.options,
///                               &[("sigma".into(), "-1".into())]);
/// assert!(bad.and_then(|o| Filter::new("gaussian", &o)).is_err());
/// # Ok::<(), samplekit::Error>(())
/// ```
#[derive(Debug, Clone)]
pub struct Filter {
    name: &'static str,
    shape: Shape,
    radius: f64,
    params: Vec<(&'static str, f64)>,
    integral_1d: f64,
    table: Option<Table>,
    warnings: Vec<String>,
}

fn check_param(name: &str, v: f64, max: f64, allowed: &str) -> Result<f64> {
    if !v.is_finite() || v <= 0.0 || v > max {
        return Err(Error::range(name, crate::error::Num(v), allowed));
    }
    Ok(v)
}

/// sin(πx)/(πx), 1 at 0.
pub fn sinc(x: f64) -> f64 {
    let px = PI * x;
    if px.abs() < 1e-5 {
        1.0 - px * px / 6.0
    } else {
        px.sin() / px
    }
}

fn normal(x: f64, sigma: f64) -> f64 {
    (-(x * x) / (2.0 * sigma * sigma)).exp() / ((2.0 * PI).sqrt() * sigma)
}

#[inline(always)]
fn poly(c: &[f64; 4], x: f64) -> f64 {
    ((c[0] * x + c[1]) * x + c[2]) * x + c[3]
}

impl Filter {
    /// Builds filter `name` with validated options (radius, sigma, b, c, tau as listed by
    /// [`filters`]). Unusual Mitchell parameters (B or C outside [0, 1]) are accepted with a
    /// warning in [`Filter::warnings`].
    pub fn new(name: &str, options: &Options) -> Result<Filter> {
        crate::simd::isa()?;
        let info = filter_info(name)?;
        options.check_names(&format!("filter '{}'", info.name), info.options)?;
        let o = options.with(info.options);
        // Lanczos lists no default radius: it is tau (checked as tau)
        let radius = match o.float_opt("radius")? {
            Some(r) => r,
            None => check_param("tau", o.float("tau")?, 32.0, "0 < tau <= 32")?,
        };
        let radius = check_param("radius", radius, 32.0, RADIUS_RANGE)?;
        let mut params = vec![("radius", radius)];
        let mut warnings = Vec::new();
        let shape = match info.name {
            "box" => Shape::Box,
            "triangle" => Shape::Triangle,
            "gaussian" => {
                let sigma = check_param("sigma", o.float("sigma")?, 32.0, "0 < sigma <= 32")?;
                params.push(("sigma", sigma));
                Shape::Gaussian {
                    sigma,
                    edge: normal(radius, sigma),
                }
            }
            "mitchell" | "catmull-rom" => {
                let (b, c) = if info.name == "mitchell" {
                    (o.float("b")?, o.float("c")?)
                } else {
                    (0.0, 0.5)
                };
                for (k, v) in [("b", b), ("c", c)] {
                    // beyond ±10 the cubic's lobes dwarf its centre: no use as a filter, and
                    // at extreme values its coefficients overflow
                    if !(-10.0..=10.0).contains(&v) {
                        return Err(Error::range(k, crate::error::Num(v), MITCHELL_RANGE));
                    }
                    if !(0.0..=1.0).contains(&v) {
                        warnings.push(format!(
                            "mitchell {k} = {v} is outside the usual range [0, 1]; the filter may ring or blur strongly"
                        ));
                    }
                }
                if info.name == "mitchell" {
                    params.push(("b", b));
                    params.push(("c", c));
                }
                Shape::Mitchell {
                    near: [
                        (12.0 - 9.0 * b - 6.0 * c) / 6.0,
                        (-18.0 + 12.0 * b + 6.0 * c) / 6.0,
                        0.0,
                        (6.0 - 2.0 * b) / 6.0,
                    ],
                    far: [
                        (-b - 6.0 * c) / 6.0,
                        (6.0 * b + 30.0 * c) / 6.0,
                        (-12.0 * b - 48.0 * c) / 6.0,
                        (8.0 * b + 24.0 * c) / 6.0,
                    ],
                }
            }
            "lanczos" => {
                let tau = check_param("tau", o.float("tau")?, 32.0, "0 < tau <= 32")?;
                params.push(("tau", tau));
                Shape::Lanczos { tau }
            }
            _ => Shape::Sinc,
        };
        let mut f = Filter {
            name: info.name,
            shape,
            radius,
            params,
            integral_1d: 0.0,
            table: None,
            warnings,
        };
        f.integral_1d = match shape {
            Shape::Box => 2.0 * radius,
            Shape::Triangle => radius * radius,
            Shape::Gaussian { sigma, edge } => erf(radius / (sigma * SQRT_2)) - 2.0 * radius * edge,
            Shape::Mitchell { .. } => radius / 2.0,
            Shape::Lanczos { .. } | Shape::Sinc => f.quadrature(|x| x),
        };
        if matches!(
            shape,
            Shape::Mitchell { .. } | Shape::Lanczos { .. } | Shape::Sinc
        ) {
            f.table = Some(f.build_table());
        }
        Ok(f)
    }

    /// ∫_{−r}^{r} g(f₁(x)) dx by composite Gauss–Legendre, panels ≤ ¼ split where f₁ has kinks.
    fn quadrature(&self, g: impl Fn(f64) -> f64) -> f64 {
        let r = self.radius;
        let mut breaks: Vec<f64> = (-(r.ceil() as i64)..=r.ceil() as i64)
            .map(|k| k as f64)
            .collect();
        if let Shape::Mitchell { .. } = self.shape {
            breaks.extend([-r / 2.0, 0.0, r / 2.0]);
        }
        Rule::new(20).integrate_pieces(|x| g(self.evaluate_1d(x)), -r, r, &breaks, 0.25)
    }

    fn build_table(&self) -> Table {
        let r = self.radius;
        let n = ((64.0 * r).ceil() as usize).max(16);
        let cell = 2.0 * r / n as f64;
        let rule = Rule::new(8);
        let values: Vec<f64> = (0..n)
            .map(|k| {
                let lo = -r + k as f64 * cell;
                rule.integrate(|x| self.evaluate_1d(x).abs(), lo, lo + cell, 1) / cell
            })
            .collect();
        let mut cdf = Vec::with_capacity(n + 1);
        let mut acc = 0.0;
        cdf.push(0.0);
        for v in &values {
            acc += v * cell;
            cdf.push(acc);
        }
        Table { cell, values, cdf }
    }

    /// The filter's name.
    pub fn name(&self) -> &'static str {
        self.name
    }
    /// Its parameters (radius first), as used.
    pub fn params(&self) -> &[(&'static str, f64)] {
        &self.params
    }
    /// The radius r in pixels (the same on both axes).
    pub fn radius(&self) -> f64 {
        self.radius
    }
    /// Warnings about unusual parameters, for the adapters to show.
    pub fn warnings(&self) -> &[String] {
        &self.warnings
    }
    /// ∫ f₁ over [−r, r].
    pub fn integral_1d(&self) -> f64 {
        self.integral_1d
    }
    /// ∫∫ f over the square of half-width r.
    pub fn integral(&self) -> f64 {
        self.integral_1d * self.integral_1d
    }

    /// f₁(x).
    #[inline]
    pub fn evaluate_1d(&self, x: f64) -> f64 {
        let r = self.radius;
        let a = x.abs();
        if a >= r {
            return if self.shape == Shape::Box && x == -r {
                1.0
            } else {
                0.0
            };
        }
        match self.shape {
            Shape::Box => 1.0,
            Shape::Triangle => r - a,
            Shape::Gaussian { sigma, edge } => (normal(x, sigma) - edge).max(0.0),
            Shape::Mitchell { near, far } => {
                let t = 2.0 * a / r;
                if t < 1.0 {
                    poly(&near, t)
                } else {
                    poly(&far, t)
                }
            }
            Shape::Lanczos { tau } => sinc(x) * sinc(x / tau),
            Shape::Sinc => sinc(x),
        }
    }

    /// `xs[k] ← f₁(xs[k])` in place, the shape dispatched once and the common shapes
    /// branch-free (the loop vectorizes).
    #[inline(always)]
    pub fn evaluate_many(&self, xs: &mut [f64]) {
        let r = self.radius;
        match self.shape {
            Shape::Mitchell { near, far } => {
                let s = 2.0 / r;
                let [n0, n1, n2, n3] = near;
                let [f0, f1, f2, f3] = far;
                for x in xs.iter_mut() {
                    // Both pieces, then bit-mask selects: the same values as the branches of
                    // `evaluate_1d`, but LLVM vectorizes masks where it keeps selects scalar.
                    let t = f64::from_bits(x.to_bits() & !(1u64 << 63)) * s;
                    let a = ((n0 * t + n1) * t + n2) * t + n3;
                    let b = ((f0 * t + f1) * t + f2) * t + f3;
                    let near_mask = 0u64.wrapping_sub(u64::from(t < 1.0));
                    let inside = 0u64.wrapping_sub(u64::from(t < 2.0));
                    let v = (a.to_bits() & near_mask) | (b.to_bits() & !near_mask);
                    *x = f64::from_bits(v & inside);
                }
            }
            Shape::Triangle => {
                for x in xs.iter_mut() {
                    *x = (r - x.abs()).max(0.0);
                }
            }
            _ => {
                for x in xs.iter_mut() {
                    *x = self.evaluate_1d(*x);
                }
            }
        }
    }

    /// f(x, y) = f₁(x) f₁(y).
    #[inline]
    pub fn evaluate(&self, x: f64, y: f64) -> f64 {
        self.evaluate_1d(x) * self.evaluate_1d(y)
    }

    /// One axis: (offset, f₁(offset)/p₁(offset)) for u ∈ [0, 1).
    fn sample_1d(&self, u: f64) -> (f64, f64) {
        let r = self.radius;
        let u = u.clamp(0.0, 1.0 - f64::EPSILON / 2.0);
        match self.shape {
            Shape::Box => (-r + 2.0 * r * u, 2.0 * r),
            Shape::Triangle => {
                let x = if u < 0.5 {
                    -r + r * (2.0 * u).sqrt()
                } else {
                    r - r * (2.0 - 2.0 * u).sqrt()
                };
                (x.clamp(-r, r), r * r)
            }
            Shape::Gaussian { sigma, edge } => {
                (self.invert_gaussian(u, sigma, edge), self.integral_1d)
            }
            _ => {
                let t = self.table.as_ref().expect("tabulated filters have a table");
                let total = t.cdf[t.values.len()];
                let target = u * total;
                // The last k with cdf[k] <= target and a non-empty cell.
                let mut k = t.cdf.partition_point(|&c| c <= target).saturating_sub(1);
                k = k.min(t.values.len() - 1);
                while t.values[k] == 0.0 && k > 0 {
                    k -= 1;
                }
                let within = ((target - t.cdf[k]) / (t.values[k] * t.cell)).clamp(0.0, 1.0);
                let x = (-r + (k as f64 + within) * t.cell).clamp(-r, r);
                let pdf = t.values[k] / total;
                (x, self.evaluate_1d(x) / pdf)
            }
        }
    }

    /// The x in [−r, r] where the CDF of the edge-subtracted Gaussian equals u.
    fn invert_gaussian(&self, u: f64, sigma: f64, edge: f64) -> f64 {
        let r = self.radius;
        let s = sigma * SQRT_2;
        let phi = |x: f64| 0.5 * erf(x / s);
        let cdf = |x: f64| (phi(x) - phi(-r) - edge * (x + r)) / self.integral_1d;
        let (mut lo, mut hi) = (-r, r);
        let mut x = 0.0;
        for _ in 0..60 {
            let g = cdf(x) - u;
            if g > 0.0 {
                hi = x;
            } else {
                lo = x;
            }
            let d = (normal(x, sigma) - edge) / self.integral_1d;
            let mut next = if d > 0.0 { x - g / d } else { f64::NAN };
            if !(next > lo && next < hi) {
                next = 0.5 * (lo + hi);
            }
            if (next - x).abs() < 1e-14 * r {
                return next;
            }
            x = next;
        }
        x
    }

    /// An offset drawn with density ∝ |f| and its weight f/p (E\[weight\] = [`Filter::integral`]).
    pub fn sample(&self, u: [f64; 2]) -> FilterSample {
        let (x, wx) = self.sample_1d(u[0]);
        let (y, wy) = self.sample_1d(u[1]);
        FilterSample {
            offset: [x, y],
            weight: wx * wy,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn all() -> Vec<Filter> {
        let mut v: Vec<Filter> = FILTERS
            .iter()
            .map(|i| Filter::new(i.name, &Options::new()).unwrap())
            .collect();
        let mut o = Options::new();
        o.set("radius", crate::Value::Float(2.5));
        o.set("tau", crate::Value::Float(2.0));
        v.push(Filter::new("lanczos", &o).unwrap());
        let mut o = Options::new();
        o.set("sigma", crate::Value::Float(1.0));
        o.set("radius", crate::Value::Float(2.0));
        v.push(Filter::new("gaussian", &o).unwrap());
        v
    }

    #[test]
    fn integrals_match_quadrature() {
        // An independent rule (adaptive midpoint-free: 40-point panels of 1/16) against the
        // closed forms and the construction-time values.
        let rule = Rule::new(40);
        for f in all() {
            let r = f.radius();
            let q = rule.integrate(|x| f.evaluate_1d(x), -r, r, (32.0 * r).ceil() as usize);
            assert!(
                (q - f.integral_1d()).abs() < 1e-6 * q.abs().max(1.0),
                "{}: {q} vs {}",
                f.name(),
                f.integral_1d()
            );
        }
    }

    #[test]
    fn mitchell_is_continuous_with_unit_area_kernel() {
        let f = Filter::new("mitchell", &Options::new()).unwrap();
        // continuity at t = 1 (|x| = r/2) and zero at the radius
        assert!((f.evaluate_1d(0.999_999_999) - f.evaluate_1d(1.000_000_001)).abs() < 1e-8);
        assert!(f.evaluate_1d(1.999_999_999).abs() < 1e-8);
        // B = C = 1/3: M(0) = (6 - 2B)/6 = 8/9
        assert!((f.evaluate_1d(0.0) - 8.0 / 9.0).abs() < 1e-15);
    }

    #[test]
    fn gaussian_inversion_is_the_cdf() {
        let f = Filter::new("gaussian", &Options::new()).unwrap();
        let rule = Rule::new(20);
        for &u in &[0.01, 0.2, 0.5, 0.77, 0.999] {
            let x = f.sample([u, 0.5]).offset[0];
            let c = rule.integrate(|t| f.evaluate_1d(t), -f.radius(), x, 8) / f.integral_1d();
            assert!((c - u).abs() < 1e-10, "u={u}: cdf(x)={c}");
        }
    }

    #[test]
    fn bad_parameters() {
        let mut o = Options::new();
        o.set("radius", crate::Value::Float(f64::NAN));
        assert!(Filter::new("box", &o)
            .unwrap_err()
            .to_string()
            .contains("radius = NaN"));
        o.set("radius", crate::Value::Float(0.0));
        assert!(Filter::new("box", &o).is_err());
        assert!(Filter::new("mitchel", &Options::new())
            .unwrap_err()
            .to_string()
            .contains("did you mean 'mitchell'"));
        let mut o = Options::new();
        o.set("b", crate::Value::Float(2.0));
        assert_eq!(Filter::new("mitchell", &o).unwrap().warnings().len(), 1);
    }
}
