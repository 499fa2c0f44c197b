//! Test scenes: image functions L(x, y) on the continuous image plane with ground truth.
//!
//! Coordinates are pixels: the image covers [0, w] × [0, h], y downwards, pixel (i, j) has its
//! centre at (i + ½, j + ½) (pbrt's convention c = d + ½). Values are linear, in [0, 1].
//!
//! | name | L(x, y) | ground truth |
//! |---|---|---|
//! | `zoneplate` | ½(1 + cos(k ρ²)), ρ the distance to the centre; the local frequency k ρ/π grows linearly to `frequency` cycles/pixel at ρ = min(w, h)/2 | exact for every filter (separable, 1D quadratures) |
//! | `checkerboard` | ½(1 + s(x) s(y)), s a ±1 square wave of `frequency` cycles/pixel | exact for every filter (separable, piecewise) |
//! | `siemens` | ½(1 + sign sin(n θ)), θ the angle about the centre, n = `spokes` | high-spp render |
//! | `disk` | 1 inside a disk of radius `radius`·min(w, h) about the centre, else 0 | high-spp render |
//! | `edge` | 1 on one side of a line through the centre at `angle` degrees from vertical | exact for the box filter (clipped area), else high-spp |
//!
//! A separable scene is a sum of products a + Σ_t c_t g_t(x) h_t(y); its filtered value at a
//! pixel is a + Σ_t c_t (∫f₁(x−cx) g_t(x) dx)(∫f₁(y−cy) h_t(y) dy) / (∫f₁)², each 1D integral by
//! a 20-point Gauss–Legendre rule on panels of at most ⅛ pixel split at the filter's kinks and
//! the scene's jumps: exact to rounding for the band-limited parts.

pub mod cornell;

use crate::error::{Error, Result};
use crate::options::{OptionKind, OptionSpec, Options};
use std::f64::consts::PI;

/// A scene in the registry.
pub struct SceneInfo {
    /// The name the registry knows it by.
    pub name: &'static str,
    /// One line on what it is.
    pub summary: &'static str,
    /// Its options, with their defaults and ranges.
    pub options: &'static [OptionSpec],
}

use crate::options::opt;

static SCENES: &[SceneInfo] = &[
    SceneInfo {
        name: "zoneplate",
        summary: "chirp 1/2(1 + cos(k r^2)) whose frequency grows with the distance to the centre",
        options: &[opt!(
            "frequency",
            OptionKind::Float,
            "1",
            "0 < frequency <= 8",
            "local frequency (cycles/pixel) at half the smaller side"
        )],
    },
    SceneInfo {
        name: "checkerboard",
        summary: "checks of 1/(2 frequency) pixels",
        options: &[opt!(
            "frequency",
            OptionKind::Float,
            "0.0625",
            "0 < frequency <= 8",
            "cycles per pixel (two checks per cycle)"
        )],
    },
    SceneInfo {
        name: "siemens",
        summary: "Siemens star: black and white sectors about the centre",
        options: &[opt!(
            "spokes",
            OptionKind::Int,
            "36",
            "1..=4096",
            "number of white sectors"
        )],
    },
    SceneInfo {
        name: "disk",
        summary: "a white disk on black",
        options: &[opt!(
            "radius",
            OptionKind::Float,
            "0.4",
            "0 < radius <= 4",
            "radius as a fraction of the smaller side"
        )],
    },
    SceneInfo {
        name: "edge",
        summary: "a slanted edge through the centre",
        options: &[opt!(
            "angle",
            OptionKind::Float,
            "5",
            "-90..=90",
            "degrees from vertical"
        )],
    },
];

/// Every scene.
pub fn scenes() -> &'static [SceneInfo] {
    SCENES
}

/// Every scene a render accepts, for listings: the image functions of [`scenes`] (name,
/// summary, options), then the path-traced [`cornell`] box (no options).
pub fn listing() -> impl Iterator<Item = (&'static str, &'static str, &'static [OptionSpec])> {
    SCENES
        .iter()
        .map(|s| (s.name, s.summary, s.options))
        .chain([("cornell", cornell::SUMMARY, &[][..])])
}

/// A batch of image-function evaluations: `out[i] = L(xy[i])` (one channel).
pub trait Signal: Sync {
    /// `out[i]` = L(`xy[i]`), positions in pixel coordinates.
    fn eval_batch(&self, xy: &[[f64; 2]], out: &mut [f64]);
}

#[derive(Debug, Clone, Copy, PartialEq)]
enum Kind {
    Zoneplate {
        k: f64,
    },
    Checkerboard {
        freq: f64,
    },
    Siemens {
        spokes: f64,
    },
    Disk {
        r2: f64,
    },
    /// Unit normal (nx, ny): L = 1 where n·(p − centre) ≥ 0.
    Edge {
        n: [f64; 2],
    },
}

/// A separable scene: the constant term and (coefficient, x factor, y factor) terms.
type Separable = (f64, Vec<(f64, Factor, Factor)>);

/// A scene bound to an image size.
#[derive(Debug, Clone)]
pub struct Scene {
    name: &'static str,
    kind: Kind,
    size: [u32; 2],
    centre: [f64; 2],
}

/// One factor of a separable scene along one axis.
#[derive(Debug, Clone, Copy)]
enum Factor {
    Cos,
    Sin,
    Square,
}

impl Scene {
    /// Scene `name` on an image of `size` = [w, h] pixels.
    pub fn new(name: &str, options: &Options, size: [u32; 2]) -> Result<Scene> {
        crate::simd::isa()?;
        let info = SCENES.iter().find(|s| s.name == name).ok_or_else(|| {
            let names: Vec<&str> = SCENES.iter().map(|s| s.name).collect();
            Error::unknown("scene", name, &names)
        })?;
        options.check_names(&format!("scene '{}'", info.name), info.options)?;
        crate::image::check_resolution(size)?;
        let half = size[0].min(size[1]) as f64 / 2.0;
        let o = options.with(info.options);
        let float = |key: &str, lo: f64, hi: f64, allowed: &str| -> Result<f64> {
            let v = o.float(key)?;
            if !(v > lo && v <= hi) {
                return Err(Error::range(key, v, allowed));
            }
            Ok(v)
        };
        let kind = match info.name {
            "zoneplate" => {
                let f = float("frequency", 0.0, 8.0, "0 < frequency <= 8 cycles/pixel")?;
                Kind::Zoneplate { k: PI * f / half }
            }
            "checkerboard" => Kind::Checkerboard {
                freq: float("frequency", 0.0, 8.0, "0 < frequency <= 8 cycles/pixel")?,
            },
            "siemens" => {
                let s = o.int("spokes")?;
                if !(1..=4096).contains(&s) {
                    return Err(Error::range("spokes", s, "1..=4096"));
                }
                Kind::Siemens { spokes: s as f64 }
            }
            "disk" => {
                let r = float(
                    "radius",
                    0.0,
                    4.0,
                    "0 < radius <= 4 (fraction of the smaller side)",
                )?;
                let r = r * 2.0 * half;
                Kind::Disk { r2: r * r }
            }
            _ => {
                let a = o.float("angle")?;
                if !(-90.0..=90.0).contains(&a) {
                    return Err(Error::range("angle", a, "-90..=90 degrees"));
                }
                let t = a.to_radians();
                Kind::Edge {
                    n: [t.cos(), -t.sin()],
                }
            }
        };
        Ok(Scene {
            name: info.name,
            kind,
            size,
            centre: [size[0] as f64 / 2.0, size[1] as f64 / 2.0],
        })
    }

    /// The scene's name.
    pub fn name(&self) -> &'static str {
        self.name
    }
    /// The image size it is bound to.
    pub fn size(&self) -> [u32; 2] {
        self.size
    }

    /// L(x, y).
    #[inline]
    pub fn eval(&self, x: f64, y: f64) -> f64 {
        let dx = x - self.centre[0];
        let dy = y - self.centre[1];
        match self.kind {
            Kind::Zoneplate { k } => 0.5 + 0.5 * cos_sin(k * (dx * dx + dy * dy)).0,
            Kind::Checkerboard { freq } => {
                let a = ((2.0 * freq * x).floor() as i64 + (2.0 * freq * y).floor() as i64) & 1;
                (1 - a) as f64
            }
            Kind::Siemens { spokes } => {
                if (spokes * dy.atan2(dx)).sin() >= 0.0 {
                    1.0
                } else {
                    0.0
                }
            }
            Kind::Disk { r2 } => f64::from(dx * dx + dy * dy <= r2),
            Kind::Edge { n } => f64::from(n[0] * dx + n[1] * dy >= 0.0),
        }
    }

    /// The constant term and (coefficient, x factor, y factor) of a separable scene.
    fn separable(&self) -> Option<Separable> {
        match self.kind {
            Kind::Zoneplate { .. } => Some((
                0.5,
                vec![
                    (0.5, Factor::Cos, Factor::Cos),
                    (-0.5, Factor::Sin, Factor::Sin),
                ],
            )),
            Kind::Checkerboard { .. } => Some((0.5, vec![(0.5, Factor::Square, Factor::Square)])),
            _ => None,
        }
    }

    fn factor(&self, f: Factor, t: f64, centre: f64) -> f64 {
        match (f, self.kind) {
            (Factor::Cos, Kind::Zoneplate { k }) => cos_sin(k * (t - centre) * (t - centre)).0,
            (Factor::Sin, Kind::Zoneplate { k }) => cos_sin(k * (t - centre) * (t - centre)).1,
            (Factor::Square, Kind::Checkerboard { freq }) => {
                if (2.0 * freq * t).floor() as i64 & 1 == 0 {
                    1.0
                } else {
                    -1.0
                }
            }
            _ => 0.0,
        }
    }

    /// Where the scene's factors jump inside [a, b] (the checkerboard's edges).
    fn jumps(&self, a: f64, b: f64) -> Vec<f64> {
        match self.kind {
            Kind::Checkerboard { freq } => {
                let step = 1.0 / (2.0 * freq);
                let first = (a / step).ceil() as i64;
                let last = (b / step).floor() as i64;
                if last - first > 100_000 {
                    return Vec::new();
                }
                (first..=last).map(|k| k as f64 * step).collect()
            }
            _ => Vec::new(),
        }
    }

    /// Whether [`Scene::exact`] is available with `filter`.
    pub fn has_exact(&self, filter: &crate::filter::Filter) -> bool {
        self.separable().is_some()
            || (matches!(self.kind, Kind::Edge { .. }) && filter.name() == "box")
    }

    /// The converged image of a film with `filter` (full filter support, as both film modes
    /// give): `Some` when it has a closed form (see the module docs), row-major f32.
    pub fn exact(&self, filter: &crate::filter::Filter) -> Option<Vec<f32>> {
        use crate::math::quadrature::Rule;
        use rayon::prelude::*;
        let [w, h] = self.size;
        if let Kind::Edge { n } = self.kind {
            if filter.name() != "box" {
                return None;
            }
            let r = filter.radius();
            let mut out = vec![0f32; w as usize * h as usize];
            out.par_chunks_mut(w as usize)
                .enumerate()
                .for_each(|(j, row)| {
                    for (i, v) in row.iter_mut().enumerate() {
                        let c = [
                            i as f64 + 0.5 - self.centre[0],
                            j as f64 + 0.5 - self.centre[1],
                        ];
                        *v = (half_plane_in_square(n, c, r) / (4.0 * r * r)) as f32;
                    }
                });
            return Some(out);
        }
        let (constant, terms) = self.separable()?;
        let rule = Rule::new(20);
        let r = filter.radius();
        let norm = filter.integral_1d();
        // The filter's kinks relative to the centre.
        let mut kinks: Vec<f64> = (-(r.ceil() as i64)..=r.ceil() as i64)
            .map(|k| k as f64)
            .collect();
        kinks.extend([-r / 2.0, r / 2.0]);
        let axis = |len: u32, centre: f64, f: Factor| -> Vec<f64> {
            (0..len)
                .into_par_iter()
                .map(|i| {
                    let c = i as f64 + 0.5;
                    let mut breaks: Vec<f64> = kinks.iter().map(|k| c + k).collect();
                    breaks.extend(self.jumps(c - r, c + r));
                    rule.integrate_pieces(
                        |t| filter.evaluate_1d(t - c) * self.factor(f, t, centre),
                        c - r,
                        c + r,
                        &breaks,
                        0.125,
                    ) / norm
                })
                .collect()
        };
        let tables: Vec<(f64, Vec<f64>, Vec<f64>)> = terms
            .iter()
            .map(|&(coef, fx, fy)| {
                (
                    coef,
                    axis(w, self.centre[0], fx),
                    axis(h, self.centre[1], fy),
                )
            })
            .collect();
        let mut out = vec![0f32; w as usize * h as usize];
        out.par_chunks_mut(w as usize)
            .enumerate()
            .for_each(|(j, row)| {
                for (i, v) in row.iter_mut().enumerate() {
                    let mut s = constant;
                    for (coef, xs, ys) in &tables {
                        s += coef * xs[i] * ys[j];
                    }
                    *v = s as f32;
                }
            });
        Some(out)
    }
}

impl Signal for Scene {
    fn eval_batch(&self, xy: &[[f64; 2]], out: &mut [f64]) {
        match self.kind {
            Kind::Zoneplate { k } if self.fast_trig(xy) => zoneplate_batch(k, self.centre, xy, out),
            _ => {
                for (p, o) in xy.iter().zip(out.iter_mut()) {
                    *o = self.eval(p[0], p[1]);
                }
            }
        }
    }
}

impl Scene {
    /// Whether every phase k ρ² of the batch stays where [`cos_sin`] reduces exactly.
    fn fast_trig(&self, xy: &[[f64; 2]]) -> bool {
        let Kind::Zoneplate { k } = self.kind else {
            return false;
        };
        xy.iter().all(|p| {
            let dx = p[0] - self.centre[0];
            let dy = p[1] - self.centre[1];
            k * (dx * dx + dy * dy) < 1e6
        })
    }
}

#[inline(always)]
fn zoneplate_body(k: f64, centre: [f64; 2], xy: &[[f64; 2]], out: &mut [f64]) {
    for (p, o) in xy.iter().zip(out.iter_mut()) {
        let dx = p[0] - centre[0];
        let dy = p[1] - centre[1];
        *o = 0.5 + 0.5 * reduced_cos_sin(k * (dx * dx + dy * dy)).0;
    }
}

crate::simd::dispatch!(zoneplate_batch, zoneplate_body, (k: f64, centre: [f64; 2], xy: &[[f64; 2]], out: &mut [f64]), []);

/// (cos x, sin x) without a libm call: Cody–Waite reduction by π/2 in three parts (fdlibm's
/// constants; exact products for |x| < 2^20·π/2), then Taylor series on [−π/4, π/4] to x¹⁷
/// (truncation below 1e-18). Beyond 10⁶ it defers to the standard library.
#[inline]
pub fn cos_sin(x: f64) -> (f64, f64) {
    // NaN fails the comparison and goes to the standard library too
    #[allow(clippy::neg_cmp_op_on_partial_ord)]
    if !(x.abs() < 1e6) {
        return (x.cos(), x.sin());
    }
    reduced_cos_sin(x)
}

/// [`cos_sin`] for |x| < 10⁶, branch-free (vectorizes).
#[inline(always)]
fn reduced_cos_sin(x: f64) -> (f64, f64) {
    const PIO2_1: f64 = 1.570_796_326_734_125_6;
    const PIO2_2: f64 = 6.077_100_506_303_966e-11;
    const PIO2_2T: f64 = 2.022_266_248_795_950_6e-21;
    let qf = x * std::f64::consts::FRAC_2_PI;
    let q = (qf + if qf >= 0.0 { 0.5 } else { -0.5 }) as i64;
    let qd = q as f64;
    let r = ((x - qd * PIO2_1) - qd * PIO2_2) - qd * PIO2_2T;
    let r2 = r * r;
    // sin r = r Σ (−1)^n r^{2n}/(2n+1)!, cos r = Σ (−1)^n r^{2n}/(2n)!
    let s = r
        * (1.0
            + r2 * (-1.0 / 6.0
                + r2 * (1.0 / 120.0
                    + r2 * (-1.0 / 5040.0
                        + r2 * (1.0 / 362_880.0
                            + r2 * (-1.0 / 39_916_800.0
                                + r2 * (1.0 / 6_227_020_800.0
                                    + r2 * (-1.0 / 1_307_674_368_000.0
                                        + r2 * (1.0 / 355_687_428_096_000.0)))))))));
    let c = 1.0
        + r2 * (-0.5
            + r2 * (1.0 / 24.0
                + r2 * (-1.0 / 720.0
                    + r2 * (1.0 / 40_320.0
                        + r2 * (-1.0 / 3_628_800.0
                            + r2 * (1.0 / 479_001_600.0
                                + r2 * (-1.0 / 87_178_291_200.0
                                    + r2 * (1.0 / 20_922_789_888_000.0))))))));
    // quadrant q: cos x = (c, −s, −c, s)[q mod 4], sin x = (s, c, −s, −c)[q mod 4]
    let odd = q & 1 != 0;
    let (cv, sv) = if odd { (s, c) } else { (c, s) };
    let cneg = (q + 1) & 2 != 0;
    let sneg = q & 2 != 0;
    (if cneg { -cv } else { cv }, if sneg { -sv } else { sv })
}

/// The area of {p : n·p ≥ 0} inside the square of half-width r centred at c (Sutherland–Hodgman
/// clipping of the square by the half-plane, then the shoelace formula).
fn half_plane_in_square(n: [f64; 2], c: [f64; 2], r: f64) -> f64 {
    let square = [
        [c[0] - r, c[1] - r],
        [c[0] + r, c[1] - r],
        [c[0] + r, c[1] + r],
        [c[0] - r, c[1] + r],
    ];
    let side = |p: [f64; 2]| n[0] * p[0] + n[1] * p[1];
    let mut poly: Vec<[f64; 2]> = Vec::with_capacity(6);
    for k in 0..4 {
        let a = square[k];
        let b = square[(k + 1) % 4];
        let (sa, sb) = (side(a), side(b));
        if sa >= 0.0 {
            poly.push(a);
        }
        if (sa >= 0.0) != (sb >= 0.0) {
            let t = sa / (sa - sb);
            poly.push([a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1])]);
        }
    }
    let mut area = 0.0;
    for k in 0..poly.len() {
        let p = poly[k];
        let q = poly[(k + 1) % poly.len()];
        area += p[0] * q[1] - q[0] * p[1];
    }
    0.5 * area.abs()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::filter::Filter;

    fn brute(scene: &Scene, filter: &Filter, i: u32, j: u32) -> f64 {
        // Tensor Gauss–Legendre over the support: 64 panels per axis of 8 points.
        let (x, wts) = crate::math::quadrature::gauss_legendre(8);
        let r = filter.radius();
        let c = [i as f64 + 0.5, j as f64 + 0.5];
        let panels = 64;
        let h = 2.0 * r / panels as f64;
        let (mut num, mut den) = (0.0, 0.0);
        for py in 0..panels {
            for px in 0..panels {
                for (a, wa) in x.iter().zip(&wts) {
                    for (b, wb) in x.iter().zip(&wts) {
                        let ox = -r + (px as f64 + 0.5 + 0.5 * a) * h;
                        let oy = -r + (py as f64 + 0.5 + 0.5 * b) * h;
                        let f = filter.evaluate(ox, oy) * wa * wb;
                        num += f * scene.eval(c[0] + ox, c[1] + oy);
                        den += f;
                    }
                }
            }
        }
        num / den
    }

    #[test]
    fn exact_images_match_brute_force() {
        for (name, filter) in [
            ("zoneplate", "mitchell"),
            ("zoneplate", "box"),
            ("checkerboard", "triangle"),
        ] {
            let mut o = Options::new();
            if name == "checkerboard" {
                o.set("frequency", crate::Value::Float(0.25)); // jumps on panel edges of the brute force
            }
            let s = Scene::new(name, &o, [40, 30]).unwrap();
            let f = Filter::new(filter, &Options::new()).unwrap();
            let img = s.exact(&f).unwrap();
            for (i, j) in [(0, 0), (39, 29), (20, 15), (33, 4), (7, 22)] {
                let b = brute(&s, &f, i, j);
                let e = img[(j * 40 + i) as usize] as f64;
                assert!(
                    (b - e).abs() < 2e-4,
                    "{name}/{filter} ({i},{j}): {e} vs brute {b}"
                );
            }
        }
    }

    #[test]
    fn cos_sin_matches_std() {
        let mut worst: f64 = 0.0;
        for i in 0..200_000 {
            let x = (i as f64 - 100_000.0) * 0.0371 + (i % 7) as f64 * 1e-3;
            let (c, s) = cos_sin(x);
            worst = worst.max((c - x.cos()).abs()).max((s - x.sin()).abs());
        }
        let big = 98_765.432_1;
        assert!((cos_sin(big).0 - f64::cos(big)).abs() < 1e-11);
        assert!(worst < 5e-15, "{worst}");
    }

    #[test]
    fn edge_box_area() {
        // A vertical edge (angle 0): the half-plane x >= centre.
        assert!((half_plane_in_square([1.0, 0.0], [0.25, 0.0], 0.5) - 0.75).abs() < 1e-15);
        assert!((half_plane_in_square([1.0, 0.0], [-1.0, 0.0], 0.5)).abs() < 1e-15);
        let s = Scene::new("edge", &Options::new(), [16, 16]).unwrap();
        let f = Filter::new("box", &Options::new()).unwrap();
        let img = s.exact(&f).unwrap();
        for (i, j) in [(7u32, 3u32), (8, 8), (9, 14)] {
            let b = brute(&s, &f, i, j);
            assert!((b - img[(j * 16 + i) as usize] as f64).abs() < 2e-3);
        }
    }
}
