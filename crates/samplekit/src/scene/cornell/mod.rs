//! The Cornell box, path traced: the scene that judges a sampler in the dimensions a renderer
//! spends on light transport, not only on the pixel.
//!
//! Geometry: the Cornell University Program of Computer Graphics' published measurements (mm):
//! the room (white floor, ceiling and back wall, red left wall, green right wall), the short
//! and the tall block, the 130 × 105 mm light in the ceiling (here 0.1 mm below it), and the
//! camera at (278, 273, −800) looking along +z with a 35 mm lens on a 25 mm film (a vertical
//! field of view of 2·atan(12.5/35) = 39.3°). Materials are Lambertian with the RGB
//! reflectances white (0.725, 0.71, 0.68), red (0.63, 0.065, 0.05), green (0.14, 0.45, 0.091),
//! and the light's radiance is (17, 12, 4): the usual RGB reduction of the published spectra
//! (the light's own surface reflects 0.78, as measured).
//!
//! The integrator is pbrt-v4's path tracer reduced to this scene: next-event estimation with
//! multiple importance sampling (power heuristic) between the light's area sampling and the
//! BSDF's cosine sampling, at most [`MAX_DEPTH`] bounces, no Russian roulette (so every
//! sampler sees the same dimensions). Dimensions in pbrt-v4's order: 0–1 the film position,
//! then per bounce the light choice (1D; one light, consumed for the alignment), the point on
//! the light (2D) and the BSDF direction (2D). A sample is a pure function of (sampler,
//! pixel, index): the image is the same on any number of threads.

use crate::sampler::{Sampler, StatelessSampler};
use std::ops::{Add, Div, Mul, Neg, Sub};

mod packet;

/// One line on the scene, for listings.
pub const SUMMARY: &str = "the Cornell box, path traced (RGB; NEE + MIS, depth 5): every sampler dimension from 2 on feeds light transport";

/// Bounces of a path: vertices after the camera at which light is gathered.
pub const MAX_DEPTH: u32 = 5;
/// Sampler dimensions a path reads: the film position and 5 per bounce.
pub const DIMENSIONS: u32 = 2 + 5 * MAX_DEPTH;

/// Offset of a ray's origin from the surface it leaves, mm.
const EPS: f32 = 1e-2;

type V = [f32; 3];

#[inline(always)]
fn sub(a: V, b: V) -> V {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}
#[inline(always)]
fn dot(a: V, b: V) -> f32 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}
#[inline(always)]
fn cross(a: V, b: V) -> V {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}
#[inline(always)]
fn scale(a: V, s: f32) -> V {
    [a[0] * s, a[1] * s, a[2] * s]
}
#[inline(always)]
fn add(a: V, b: V) -> V {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}
#[inline(always)]
fn normalize(a: V) -> V {
    scale(a, 1.0 / dot(a, a).sqrt())
}

/// Materials: reflectance of white, red, green and the light's surface.
const WHITE: usize = 0;
const RED: usize = 1;
const GREEN: usize = 2;
const LIGHT: usize = 3;
const ALBEDO: [V; 4] = [
    [0.725, 0.71, 0.68],
    [0.63, 0.065, 0.05],
    [0.14, 0.45, 0.091],
    [0.78, 0.78, 0.78],
];
/// The light's radiance (emitted downwards).
const EMISSION: V = [17.0, 12.0, 4.0];
/// The light's corner and edges (mm), 0.1 mm below the ceiling.
const LIGHT_CORNER: V = [343.0, 548.7, 227.0];
const LIGHT_U: V = [-130.0, 0.0, 0.0];
const LIGHT_V: V = [0.0, 0.0, 105.0];

/// The quads (corners in order) and their materials.
const QUADS: &[([V; 4], usize)] = &[
    // floor, ceiling, back wall
    (
        [
            [552.8, 0.0, 0.0],
            [0.0, 0.0, 0.0],
            [0.0, 0.0, 559.2],
            [549.6, 0.0, 559.2],
        ],
        WHITE,
    ),
    (
        [
            [556.0, 548.8, 0.0],
            [556.0, 548.8, 559.2],
            [0.0, 548.8, 559.2],
            [0.0, 548.8, 0.0],
        ],
        WHITE,
    ),
    (
        [
            [549.6, 0.0, 559.2],
            [0.0, 0.0, 559.2],
            [0.0, 548.8, 559.2],
            [556.0, 548.8, 559.2],
        ],
        WHITE,
    ),
    // right wall (green), left wall (red)
    (
        [
            [0.0, 0.0, 559.2],
            [0.0, 0.0, 0.0],
            [0.0, 548.8, 0.0],
            [0.0, 548.8, 559.2],
        ],
        GREEN,
    ),
    (
        [
            [552.8, 0.0, 0.0],
            [549.6, 0.0, 559.2],
            [556.0, 548.8, 559.2],
            [556.0, 548.8, 0.0],
        ],
        RED,
    ),
    // the light
    (
        [
            [343.0, 548.7, 227.0],
            [343.0, 548.7, 332.0],
            [213.0, 548.7, 332.0],
            [213.0, 548.7, 227.0],
        ],
        LIGHT,
    ),
    // short block
    (
        [
            [130.0, 165.0, 65.0],
            [82.0, 165.0, 225.0],
            [240.0, 165.0, 272.0],
            [290.0, 165.0, 114.0],
        ],
        WHITE,
    ),
    (
        [
            [290.0, 0.0, 114.0],
            [290.0, 165.0, 114.0],
            [240.0, 165.0, 272.0],
            [240.0, 0.0, 272.0],
        ],
        WHITE,
    ),
    (
        [
            [130.0, 0.0, 65.0],
            [130.0, 165.0, 65.0],
            [290.0, 165.0, 114.0],
            [290.0, 0.0, 114.0],
        ],
        WHITE,
    ),
    (
        [
            [82.0, 0.0, 225.0],
            [82.0, 165.0, 225.0],
            [130.0, 165.0, 65.0],
            [130.0, 0.0, 65.0],
        ],
        WHITE,
    ),
    (
        [
            [240.0, 0.0, 272.0],
            [240.0, 165.0, 272.0],
            [82.0, 165.0, 225.0],
            [82.0, 0.0, 225.0],
        ],
        WHITE,
    ),
    // tall block
    (
        [
            [423.0, 330.0, 247.0],
            [265.0, 330.0, 296.0],
            [314.0, 330.0, 456.0],
            [472.0, 330.0, 406.0],
        ],
        WHITE,
    ),
    (
        [
            [423.0, 0.0, 247.0],
            [423.0, 330.0, 247.0],
            [472.0, 330.0, 406.0],
            [472.0, 0.0, 406.0],
        ],
        WHITE,
    ),
    (
        [
            [472.0, 0.0, 406.0],
            [472.0, 330.0, 406.0],
            [314.0, 330.0, 456.0],
            [314.0, 0.0, 456.0],
        ],
        WHITE,
    ),
    (
        [
            [314.0, 0.0, 456.0],
            [314.0, 330.0, 456.0],
            [265.0, 330.0, 296.0],
            [265.0, 0.0, 296.0],
        ],
        WHITE,
    ),
    (
        [
            [265.0, 0.0, 296.0],
            [265.0, 330.0, 296.0],
            [423.0, 330.0, 247.0],
            [423.0, 0.0, 247.0],
        ],
        WHITE,
    ),
];

/// The two blocks: convex prisms, each the intersection of half-spaces n·x ≤ c (n outward):
/// the four vertical planes through its top quad's edges (lanes 4b..4b+4, structure of
/// arrays, so one vector division serves all eight), its top y ≤ top[b] and the floor y ≥ 0.
#[derive(Clone, Copy)]
struct Blocks {
    nx: [f32; 8],
    nz: [f32; 8],
    c: [f32; 8],
    top: [f32; 2],
    /// The box around both (a ray that misses it misses them).
    lo: V,
    hi: V,
}

impl Blocks {
    /// The prisms under the top quads `q` (corners at their height) down to the floor.
    fn new(quads: [[V; 4]; 2]) -> Blocks {
        let mut b = Blocks {
            nx: [0.0; 8],
            nz: [0.0; 8],
            c: [0.0; 8],
            top: [quads[0][0][1], quads[1][0][1]],
            lo: [f32::INFINITY, 0.0, f32::INFINITY],
            hi: [f32::NEG_INFINITY; 3],
        };
        for p in quads.iter().flatten() {
            for k in 0..3 {
                b.lo[k] = b.lo[k].min(p[k]);
                b.hi[k] = b.hi[k].max(p[k]);
            }
        }
        for (i, q) in quads.iter().enumerate() {
            let centre = scale(add(add(q[0], q[1]), add(q[2], q[3])), 0.25);
            for k in 0..4 {
                let (a, e) = (q[k], q[(k + 1) % 4]);
                let mut n = normalize(cross(sub(e, a), [0.0, 1.0, 0.0]));
                if dot(n, sub(centre, a)) > 0.0 {
                    n = scale(n, -1.0);
                }
                let l = 4 * i + k;
                (b.nx[l], b.nz[l], b.c[l]) = (n[0], n[2], dot(n, a));
            }
        }
        b
    }

    /// Whether `o` lies inside block `b`.
    #[cfg(test)]
    fn inside(&self, b: usize, o: V) -> bool {
        (4 * b..4 * b + 4).all(|l| self.nx[l] * o[0] + self.nz[l] * o[2] <= self.c[l])
            && o[1] >= 0.0
            && o[1] <= self.top[b]
    }

    /// Where the ray from outside first enters a block before `t_max`: (t, outward normal).
    /// `inv` is 1/d by component.
    #[inline(always)]
    fn enter(&self, o: V, d: V, inv: V, t_max: f32) -> Option<(f32, V)> {
        // the box around both first (a NaN from 0·∞ is ignored by min/max: no rejection)
        let (mut near, mut far) = (0.0f32, t_max);
        for k in 0..3 {
            let (a, b) = ((self.lo[k] - o[k]) * inv[k], (self.hi[k] - o[k]) * inv[k]);
            near = near.max(a.min(b));
            far = far.min(a.max(b));
        }
        if near > far {
            return None;
        }
        let inv_dy = inv[1];
        let mut den = [0f32; 8];
        let mut dist = [0f32; 8];
        let mut t = [0f32; 8];
        for l in 0..8 {
            den[l] = self.nx[l] * d[0] + self.nz[l] * d[2];
            dist[l] = self.c[l] - (self.nx[l] * o[0] + self.nz[l] * o[2]);
            t[l] = dist[l] / den[l];
        }
        let mut best: Option<(f32, V)> = None;
        for b in 0..2 {
            let limit = best.map_or(t_max, |h| h.0);
            // the top (n = +y, c = top) and the floor (n = −y, c = 0) as the slab they bound
            let (mut near, mut far, mut normal) = (0.0f32, limit, None);
            if d[1] == 0.0 {
                if o[1] < 0.0 || o[1] > self.top[b] {
                    continue;
                }
            } else {
                let (t_top, t_floor) = ((self.top[b] - o[1]) * inv_dy, -o[1] * inv_dy);
                let (enter, exit, n) = if d[1] < 0.0 {
                    (t_top, t_floor, [0.0, 1.0, 0.0])
                } else {
                    (t_floor, t_top, [0.0, -1.0, 0.0])
                };
                if enter > near {
                    (near, normal) = (enter, Some(n));
                }
                far = far.min(exit);
            }
            let mut missed = false;
            for l in 4 * b..4 * b + 4 {
                if den[l] == 0.0 {
                    missed |= dist[l] < 0.0;
                } else if den[l] < 0.0 {
                    if t[l] > near {
                        (near, normal) = (t[l], Some([self.nx[l], 0.0, self.nz[l]]));
                    }
                } else if t[l] < far {
                    far = t[l];
                }
            }
            if let Some(n) = normal.filter(|_| !missed && near <= far) {
                best = Some((near, n));
            }
        }
        best
    }
}

/// A triangle for Möller–Trumbore: a vertex, two edges.
#[derive(Clone, Copy)]
struct Triangle {
    v0: V,
    e1: V,
    e2: V,
}

impl Triangle {
    /// The ray's parameter where it crosses the triangle, if in (0, t_max).
    #[inline(always)]
    fn hit(&self, o: V, d: V, t_max: f32) -> Option<f32> {
        let p = cross(d, self.e2);
        let inv = 1.0 / dot(self.e1, p);
        let s = sub(o, self.v0);
        let u = dot(s, p) * inv;
        let q = cross(s, self.e1);
        let v = dot(d, q) * inv;
        let t = dot(self.e2, q) * inv;
        (u >= 0.0 && v >= 0.0 && u + v <= 1.0 && t > 0.0 && t < t_max).then_some(t)
    }
}

/// The box's surfaces: the floor, ceiling, back and right walls are the planes y = 0,
/// y = 548.8, z = 559.2 and x = 0 (exactly, in the published data); the left wall is not
/// planar and is two triangles; the light a rectangle; the blocks convex prisms. The room is
/// convex (but for the left wall's 3 mm fold), so from inside it a ray's first wall is the
/// nearest of the planes it heads for, and one that heads out of the open front (z = 0)
/// leaves the scene.
struct Room {
    left: [Triangle; 2],
    left_normal: [V; 2],
    blocks: Blocks,
}

/// A ray's first surface: its distance, its unit normal (either side) and its material.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Hit {
    t: f32,
    normal: V,
    material: usize,
}

/// The height of the ceiling and the depth of the back wall, mm.
const CEILING: f32 = 548.8;
const BACK: f32 = 559.2;

impl Room {
    fn new() -> Room {
        let l = QUADS[4].0;
        let tri = |a: V, b: V, c: V| Triangle {
            v0: a,
            e1: sub(b, a),
            e2: sub(c, a),
        };
        let left = [tri(l[0], l[1], l[2]), tri(l[0], l[2], l[3])];
        // the normals point into the room: only a ray against one can meet its triangle
        let left_normal = left.map(|t| {
            let n = normalize(cross(t.e1, t.e2));
            if dot(n, sub([278.0, 274.0, 280.0], t.v0)) < 0.0 {
                scale(n, -1.0)
            } else {
                n
            }
        });
        Room {
            left,
            left_normal,
            blocks: Blocks::new([QUADS[6].0, QUADS[11].0]),
        }
    }

    /// The first surface the ray o + t d from inside the room meets (None: it leaves by the
    /// open front).
    #[inline(always)]
    fn intersect_inside(&self, o: V, d: V) -> Option<Hit> {
        let mut best = f32::INFINITY;
        let mut hit = None;
        let mut consider = |t: f32, normal: V, material: usize| {
            if t < best {
                best = t;
                hit = (material != usize::MAX).then_some(Hit {
                    t,
                    normal,
                    material,
                });
            }
        };
        let inv = [1.0 / d[0], 1.0 / d[1], 1.0 / d[2]];
        // the planes it heads for; the front (material MAX) is the way out
        if d[1] < 0.0 {
            consider(-o[1] * inv[1], [0.0, 1.0, 0.0], WHITE);
        } else if d[1] > 0.0 {
            let t = (CEILING - o[1]) * inv[1];
            consider(t, [0.0, -1.0, 0.0], WHITE);
            // the light, 0.1 mm below the ceiling
            let tl = (LIGHT_CORNER[1] - o[1]) * inv[1];
            let (x, z) = (o[0] + tl * d[0], o[2] + tl * d[2]);
            if (213.0..=343.0).contains(&x) && (227.0..=332.0).contains(&z) {
                consider(tl, [0.0, -1.0, 0.0], LIGHT);
            }
        }
        if d[2] > 0.0 {
            consider((BACK - o[2]) * inv[2], [0.0, 0.0, -1.0], WHITE);
        } else if d[2] < 0.0 {
            consider(-o[2] * inv[2], [0.0, 0.0, 1.0], usize::MAX);
        }
        if d[0] < 0.0 {
            consider(-o[0] * inv[0], [1.0, 0.0, 0.0], GREEN);
        }
        for (tri, n) in self.left.iter().zip(self.left_normal) {
            if dot(n, d) < 0.0 {
                if let Some(t) = tri.hit(o, d, f32::INFINITY) {
                    consider(t, n, RED);
                }
            }
        }
        if let Some((t, n)) = self.blocks.enter(o, d, inv, f32::INFINITY) {
            consider(t, n, WHITE);
        }
        hit
    }

    /// The first surface of a camera ray (from in front of the room): None unless it passes
    /// through the open front.
    #[inline(always)]
    fn intersect_camera(&self, o: V, d: V) -> Option<Hit> {
        let t0 = -o[2] / d[2];
        let p = add(o, scale(d, t0));
        let opening =
            p[0] >= 0.0 && p[1] >= 0.0 && p[1] <= CEILING && p[0] <= 552.8 + 3.2 * p[1] / CEILING;
        if !opening {
            return None;
        }
        self.intersect_inside(p, d)
            .map(|h| Hit { t: h.t + t0, ..h })
    }

    /// Whether a block or the left wall lies on the segment o + t d, 0 < t < t_max (the only
    /// surfaces between two points of the room).
    #[inline(always)]
    fn occluded(&self, o: V, d: V, t_max: f32) -> bool {
        let inv = [1.0 / d[0], 1.0 / d[1], 1.0 / d[2]];
        if self.blocks.enter(o, d, inv, t_max).is_some() {
            return true;
        }
        for (tri, &n) in self.left.iter().zip(&self.left_normal) {
            if dot(n, d) < 0.0 && tri.hit(o, d, t_max).is_some() {
                return true;
            }
        }
        false
    }
}

/// An orthonormal basis with `n` as its third axis (Duff et al. 2017).
#[inline(always)]
fn basis(n: V) -> (V, V) {
    basis_signed(n, 1f32.copysign(n[2]))
}

/// [`basis`] given `sign` = ±1, the sign of n_z: for f32 and for lanes (the same operations).
#[inline(always)]
fn basis_signed<T>(n: [T; 3], sign: T) -> ([T; 3], [T; 3])
where
    T: Copy + Add<Output = T> + Mul<Output = T> + Neg<Output = T>,
    f32: Add<T, Output = T> + Div<T, Output = T>,
{
    let a = -1.0 / (sign + n[2]);
    let b = n[0] * n[1] * a;
    (
        [1.0 + sign * n[0] * n[0] * a, sign * b, -sign * n[0]],
        [b, sign + n[1] * n[1] * a, -n[1]],
    )
}

/// sin and cos of |a| ≤ π/4 by their Taylor polynomials (to a few ulps of f32): plain
/// arithmetic, so the same bits on every CPU and instruction set (libm's sinf/cosf are not);
/// for f32 and for lanes.
#[inline(always)]
fn sin_cos<T>(a: T) -> (T, T)
where
    T: Copy + Mul<Output = T> + Div<f32, Output = T>,
    f32: Sub<T, Output = T>,
{
    let a2 = a * a;
    let sin = a * (1.0 - a2 / 6.0 * (1.0 - a2 / 20.0 * (1.0 - a2 / 42.0 * (1.0 - a2 / 72.0))));
    let cos = 1.0
        - a2 / 2.0 * (1.0 - a2 / 12.0 * (1.0 - a2 / 30.0 * (1.0 - a2 / 56.0 * (1.0 - a2 / 90.0))));
    (sin, cos)
}

/// A cosine-distributed direction about +z from u in [0, 1)² (concentric disk, Shirley–Chiu):
/// the disk point r (cos φ, sin φ) with φ within π/4 of an axis.
#[inline(always)]
fn cosine_hemisphere(u: [f32; 2]) -> V {
    let (x, y) = (2.0 * u[0] - 1.0, 2.0 * u[1] - 1.0);
    let (dx, dy) = if x == 0.0 && y == 0.0 {
        (0.0, 0.0)
    } else if x.abs() > y.abs() {
        // φ = π/4 · y/x
        let (s, c) = sin_cos(std::f32::consts::FRAC_PI_4 * (y / x));
        (x * c, x * s)
    } else {
        // φ = π/2 − α, α = π/4 · x/y: (cos φ, sin φ) = (sin α, cos α)
        let (s, c) = sin_cos(std::f32::consts::FRAC_PI_4 * (x / y));
        (y * s, y * c)
    };
    [dx, dy, (1.0 - dx * dx - dy * dy).max(0.0).sqrt()]
}

/// The shipped reference's size, filter (box, splat) and samples per pixel (two halves).
pub const REFERENCE_SIZE: [u32; 2] = [64, 64];
/// Samples per pixel of each of the reference's two halves (seeds 1 and 2, Owen-scrambled
/// Sobol').
pub const REFERENCE_SPP: u32 = 16384;
/// The RMS standard error of the reference's pixel values, from its two halves.
pub const REFERENCE_STANDARD_ERROR: f64 = 1.5e-4;

/// The shipped reference image (`data/cornell-64x64.exr`, made by the `cornell_reference`
/// example): [`REFERENCE_SIZE`], box filter, linear RGB.
pub fn reference() -> crate::Result<crate::image::Image> {
    static EXR: &[u8] = include_bytes!("../../../data/cornell-64x64.exr");
    let [w, h] = REFERENCE_SIZE;
    let bad = |e: exr::error::Error| crate::Error::Invalid {
        name: "the shipped Cornell reference".into(),
        message: e.to_string(),
    };
    use exr::prelude::{ReadChannels, ReadLayers};
    let width = w as usize;
    let image = exr::prelude::read()
        .no_deep_data()
        .largest_resolution_level()
        .rgba_channels(
            |size, _| vec![0f32; size.width() * size.height() * 3],
            move |data: &mut Vec<f32>,
                  pos: exr::math::Vec2<usize>,
                  (r, g, b, _): (f32, f32, f32, f32)| {
                let p = (pos.y() * width + pos.x()) * 3;
                data[p..p + 3].copy_from_slice(&[r, g, b]);
            },
        )
        .first_valid_layer()
        .all_attributes()
        .from_buffered(std::io::Cursor::new(EXR))
        .map_err(bad)?;
    crate::image::Image::from_vec(w, h, 3, image.layer_data.channel_data.pixels)
}

/// The Cornell box for an image of a given size.
pub struct Cornell {
    room: Room,
    size: [u32; 2],
    tan_half: f32,
    light_area: f32,
}

impl Cornell {
    /// The scene for an image of `size` pixels (the field of view is the vertical one; a wide
    /// image sees more on the sides).
    pub fn new(size: [u32; 2]) -> Cornell {
        Cornell {
            room: Room::new(),
            size,
            tan_half: 12.5 / 35.0,
            light_area: 130.0 * 105.0,
        }
    }

    /// The image size.
    pub fn size(&self) -> [u32; 2] {
        self.size
    }

    /// The radiance (RGB) arriving through film position `pos` (pixel coordinates), reading
    /// the path's dimensions from `sampler`, started at dimension 2 of the sample.
    pub fn radiance(&self, pos: [f64; 2], sampler: &mut dyn Sampler) -> [f32; 3] {
        radiance_of(self, pos, sampler)
    }

    /// The radiance of samples 0..pos.len() of `pixel` of `pattern` at film positions `pos`
    /// into `out` (RGB per sample): what [`Cornell::radiance`] gives for each through a
    /// cursor at (pixel, i, dimension 2), traced eight paths at a time.
    pub fn radiance_pixel(
        &self,
        pattern: &dyn StatelessSampler,
        pixel: [u32; 2],
        pos: &[[f64; 2]],
        out: &mut [[f32; 3]],
    ) {
        packet::pixel(self, pattern, pixel, pos, out)
    }
}

crate::simd::dispatch!(radiance_of, radiance_body, (scene: &Cornell, pos: [f64; 2], sampler: &mut dyn Sampler) -> [f32; 3], []);

/// [`Cornell::radiance`], compiled for each instruction-set level (the same arithmetic, so
/// the same bits: no fused multiply-adds are formed).
#[inline(always)]
fn radiance_body(scene: &Cornell, pos: [f64; 2], sampler: &mut dyn Sampler) -> [f32; 3] {
    let [w, h] = scene.size;
    let aspect = w as f32 / h as f32;
    let sx = (pos[0] as f32 / w as f32) * 2.0 - 1.0;
    let sy = 1.0 - (pos[1] as f32 / h as f32) * 2.0;
    let mut o: V = [278.0, 273.0, -800.0];
    let mut d = normalize([-sx * scene.tan_half * aspect, sy * scene.tan_half, 1.0]);
    let mut beta: V = [1.0; 3];
    let mut l: V = [0.0; 3];
    let mut bsdf_pdf = 0.0f32; // of the last bounce's direction; 0 for the camera ray
    let light_n: V = [0.0, -1.0, 0.0];
    for depth in 0..=MAX_DEPTH {
        let hit = if depth == 0 {
            scene.room.intersect_camera(o, d)
        } else {
            scene.room.intersect_inside(o, d)
        };
        let Some(Hit {
            t,
            normal,
            material,
        }) = hit
        else {
            break;
        };
        let p = add(o, scale(d, t));
        if material == LIGHT && d[1] > 0.0 {
            // the light seen: whole at the camera, else weighted against light sampling
            let weight = if depth == 0 {
                1.0
            } else {
                let cos_l = d[1];
                let light_pdf = t * t / (cos_l * scene.light_area);
                bsdf_pdf * bsdf_pdf / (bsdf_pdf * bsdf_pdf + light_pdf * light_pdf)
            };
            for c in 0..3 {
                l[c] += beta[c] * EMISSION[c] * weight;
            }
        }
        if depth == MAX_DEPTH {
            break;
        }
        let mut n = normal;
        if dot(n, d) > 0.0 {
            n = scale(n, -1.0);
        }
        let albedo = ALBEDO[material];
        let origin = add(p, scale(n, EPS));
        // next-event estimation: a point on the light
        let _choice = sampler.get_1d();
        let ul = sampler.get_2d();
        let q = add(
            LIGHT_CORNER,
            add(scale(LIGHT_U, ul[0]), scale(LIGHT_V, ul[1])),
        );
        let to = sub(q, origin);
        let dist2 = dot(to, to);
        let dist = dist2.sqrt();
        let wi = scale(to, 1.0 / dist);
        let cos_p = dot(wi, n);
        let cos_l = -dot(wi, light_n);
        if cos_p > 0.0 && cos_l > 0.0 && !scene.room.occluded(origin, wi, dist * (1.0 - 1e-4)) {
            let light_pdf = dist2 / (cos_l * scene.light_area);
            let b_pdf = cos_p * std::f32::consts::FRAC_1_PI;
            let weight = light_pdf * light_pdf / (light_pdf * light_pdf + b_pdf * b_pdf);
            let g = cos_p * std::f32::consts::FRAC_1_PI * weight / light_pdf;
            for c in 0..3 {
                l[c] += beta[c] * albedo[c] * EMISSION[c] * g;
            }
        }
        // the BSDF's direction: cosine-distributed, so the weight f cos / p is the albedo
        let local = cosine_hemisphere(sampler.get_2d());
        let (s, tb) = basis(n);
        d = normalize(add(
            add(scale(s, local[0]), scale(tb, local[1])),
            scale(n, local[2]),
        ));
        bsdf_pdf = local[2] * std::f32::consts::FRAC_1_PI;
        if bsdf_pdf <= 0.0 {
            break;
        }
        for c in 0..3 {
            beta[c] *= albedo[c];
        }
        o = origin;
    }
    l
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The packets give every sample the bits of the scalar path through a cursor: every
    /// sampler and choice-option value, a pixel's samples in whole and partial packets and
    /// in one or two chunks (spp 100: 64 + 36, or 128 where a sampler rounds to a power of
    /// two), the paths packed as they end, on every instruction-set level the host has.
    #[test]
    fn packets_of_paths_equal_the_scalar_path_on_every_level() {
        use crate::options::{OptionKind, Options, Value};
        use crate::sampler::{build, samplers, Cursor, SamplerRequest};
        let scene = Cornell::new([7, 5]);
        let mut cases = Vec::new();
        for info in samplers() {
            cases.push((info.name, Options::new()));
            for spec in info.options {
                if let OptionKind::Choice(values) = spec.kind {
                    for v in values.iter().filter(|v| **v != spec.default) {
                        let mut o = Options::new();
                        o.set(spec.name, Value::Str(v.to_string()));
                        cases.push((info.name, o));
                    }
                }
            }
        }
        for level in crate::simd::available() {
            crate::simd::with_level(level, || {
                for (name, options) in &cases {
                    for spp in [11, 16, 100] {
                        let req = SamplerRequest::new(name, spp)
                            .resolution(scene.size())
                            .seed(9)
                            .options(options.clone())
                            .round_spp(true);
                        let pattern = build(&req).unwrap();
                        let mut cursor = Cursor::new(pattern.clone(), scene.size());
                        let n = pattern.spp() as usize;
                        for (y, x) in (0..5).flat_map(|y| (0..7).map(move |x| (y, x))) {
                            let pos: Vec<[f64; 2]> = (0..n)
                                .map(|i| [x as f64 + (i as f64 + 0.5) / n as f64, y as f64 + 0.5])
                                .collect();
                            let mut got = vec![[0f32; 3]; n];
                            scene.radiance_pixel(pattern.as_ref(), [x, y], &pos, &mut got);
                            for (i, p) in pos.iter().enumerate() {
                                cursor.start_pixel_sample([x, y], i as u32, 2).unwrap();
                                let want = scene.radiance(*p, &mut cursor);
                                assert_eq!(
                                    got[i].map(f32::to_bits),
                                    want.map(f32::to_bits),
                                    "{name} {options:?} spp {n} pixel ({x}, {y}) sample {i} on {level}"
                                );
                            }
                        }
                    }
                }
            })
        }
    }

    #[test]
    fn sin_cos_and_the_cosine_hemisphere_are_trigonometry_to_a_few_ulps() {
        for k in 0..=1000 {
            let a = std::f32::consts::FRAC_PI_4 * (k as f32 / 500.0 - 1.0);
            let (s, c) = sin_cos(a);
            assert!(
                (s as f64 - (a as f64).sin()).abs() < 2e-7
                    && (c as f64 - (a as f64).cos()).abs() < 2e-7
            );
        }
        for i in 0..64 {
            for j in 0..64 {
                let u = [(i as f32 + 0.5) / 64.0, (j as f32 + 0.5) / 64.0];
                let v = cosine_hemisphere(u);
                assert!((dot(v, v) - 1.0).abs() < 1e-6 && v[2] >= 0.0);
                // the concentric map's disk point, in f64 trigonometry
                let (x, y) = (2.0 * u[0] as f64 - 1.0, 2.0 * u[1] as f64 - 1.0);
                let (r, phi) = if x.abs() > y.abs() {
                    (x, std::f64::consts::FRAC_PI_4 * y / x)
                } else {
                    (
                        y,
                        std::f64::consts::FRAC_PI_2 - std::f64::consts::FRAC_PI_4 * x / y,
                    )
                };
                assert!(
                    (v[0] as f64 - r * phi.cos()).abs() < 3e-7
                        && (v[1] as f64 - r * phi.sin()).abs() < 3e-7
                );
            }
        }
    }

    #[test]
    fn a_camera_ray_hits_inside_the_room_unless_it_passes_outside_its_open_front() {
        let scene = Cornell::new([32, 32]);
        let o = [278.0, 273.0, -800.0];
        let mut hits = 0;
        for y in 0..32 {
            for x in 0..32 {
                let (sx, sy) = ((x as f32 + 0.5) / 16.0 - 1.0, 1.0 - (y as f32 + 0.5) / 16.0);
                let d = normalize([-sx * scene.tan_half, sy * scene.tan_half, 1.0]);
                // where the ray crosses the front (z = 0): inside the opening or not
                let f = add(o, scale(d, 800.0 / d[2]));
                let opening =
                    f[0] > 0.0 && f[1] > 0.0 && f[1] < 548.8 && f[0] < 552.8 + 3.2 * f[1] / 548.8;
                let want = brute(o, d, 0..QUADS.len());
                match scene.room.intersect_camera(o, d) {
                    Some(h) => {
                        assert!(
                            opening,
                            "pixel ({x}, {y}) hits {h:?} from outside the opening"
                        );
                        let (t, q) = want.expect("the triangles are hit too");
                        assert!((h.t as f64 - t).abs() < 1e-3 * t && h.material == QUADS[q].1);
                        hits += 1;
                    }
                    None => assert!(!opening, "pixel ({x}, {y}) misses through the opening"),
                }
            }
        }
        // the room fills the view but for a rim along the bottom and the sides (941 of 1024)
        assert!(hits > 900, "{hits}");
    }

    /// The nearest of the published quads' triangles `quads` hit by the ray, one at a time in
    /// f64 from the same f32 data: (t, quad).
    fn brute(o: V, d: V, quads: impl Iterator<Item = usize>) -> Option<(f64, usize)> {
        let f = |v: V| [v[0] as f64, v[1] as f64, v[2] as f64];
        let x = |a: [f64; 3], b: [f64; 3]| {
            [
                a[1] * b[2] - a[2] * b[1],
                a[2] * b[0] - a[0] * b[2],
                a[0] * b[1] - a[1] * b[0],
            ]
        };
        let dt = |a: [f64; 3], b: [f64; 3]| a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
        let (o, d) = (f(o), f(d));
        let mut best: Option<(f64, usize)> = None;
        for i in quads {
            let q = QUADS[i].0;
            for tri in [[q[0], q[1], q[2]], [q[0], q[2], q[3]]] {
                let (a, b, c) = (f(tri[0]), f(tri[1]), f(tri[2]));
                let e1 = [b[0] - a[0], b[1] - a[1], b[2] - a[2]];
                let e2 = [c[0] - a[0], c[1] - a[1], c[2] - a[2]];
                let p = x(d, e2);
                let det = dt(e1, p);
                let s = [o[0] - a[0], o[1] - a[1], o[2] - a[2]];
                let u = dt(s, p) / det;
                let qv = x(s, e1);
                let v = dt(d, qv) / det;
                let t = dt(e2, qv) / det;
                if u >= 0.0
                    && v >= 0.0
                    && u + v <= 1.0
                    && t > 0.0
                    && best.is_none_or(|(bt, _)| t < bt)
                {
                    best = Some((t, i));
                }
            }
        }
        best
    }

    #[test]
    fn the_planes_and_prisms_hit_what_the_published_quads_hit() {
        let room = Room::new();
        let mut k = 0u64;
        let mut r = || {
            k += 1;
            (crate::math::hash::mix64(k) >> 40) as f32 / (1u64 << 24) as f32
        };
        let (mut checked, mut blocked) = (0, 0);
        while checked < 5000 {
            let o = [5.0 + 540.0 * r(), 5.0 + 538.0 * r(), 5.0 + 550.0 * r()];
            let d = normalize([r() - 0.5, r() - 0.5, r() - 0.5]);
            let t_max = 600.0 * r();
            if (0..2).any(|b| room.blocks.inside(b, o)) {
                continue; // inside a block
            }
            checked += 1;
            let got = room.intersect_inside(o, d);
            match (got, brute(o, d, 0..QUADS.len())) {
                // a ray may leave by the open front (z = 0): then neither finds a hit
                (None, None) => {}
                (Some(h), Some((t, q))) => {
                    assert!(
                        (h.t as f64 - t).abs() < 1e-3 * t.max(1.0),
                        "{h:?} vs {t} from {o:?} along {d:?}"
                    );
                    assert_eq!(h.material, QUADS[q].1, "{h:?} vs quad {q}");
                }
                other => panic!("{other:?} from {o:?} along {d:?}"),
            }
            // occlusion: the blocks (quads 6..16) and the left wall (4)
            let occluders = brute(o, d, [4].into_iter().chain(6..16));
            let want = occluders.is_some_and(|(t, _)| t < t_max as f64);
            // (a hit within 1e-3 of t_max could fall either way)
            if occluders.is_none_or(|(t, _)| (t - t_max as f64).abs() > 1e-3) {
                assert_eq!(
                    room.occluded(o, d, t_max),
                    want,
                    "from {o:?} along {d:?} to {t_max}"
                );
                blocked += want as u32;
            }
        }
        assert!(blocked > 500, "{blocked}");
    }
}
