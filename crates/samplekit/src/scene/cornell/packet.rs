//! The Cornell box's paths eight at a time: [`radiance_body`](super::radiance_body)'s
//! arithmetic with the eight samples of a packet in the lanes of every quantity
//! ([`crate::simd::lanes`]), so the vector units trace eight rays per instruction. The room
//! is small enough that every ray tests every surface, so lanes never wait on one another's
//! branches: a branch becomes a lane mask. Each lane does the scalar path's IEEE operations
//! in the scalar path's order (no fused multiply-adds, the same `min` and `max`), so a lane's
//! radiance has the scalar path's bits; the tests compare the two for every sampler on every
//! instruction-set level.
//!
//! A pixel's paths are traced together, up to [`CHUNK`] at a time, one bounce at a time
//! (a small wavefront): the state of every path sits in arrays over slots, eight slots load
//! as a packet's lanes, and after each intersection and each bounce the paths that ended (by
//! the open front, or with a direction of no density) are finished and the others packed to
//! the front, so the packets stay full as paths end. The sampler's values are drawn per
//! bounce for the paths still going only: the light's and the BSDF's 2D pairs of those
//! samples at once through [`StatelessSampler::pairs_all`] (the values the cursor's `get_2d`
//! gives, with the per-pixel work shared), or for a block sampler (halton owen) from each
//! sample's blocks as its cursor keeps them. A path that ends early leaves its later values
//! undrawn, as the scalar path never asks for them; the light-choice dimension is skipped (one
//! light: its value is never used, only its dimension is consumed).

use super::{
    Blocks, Cornell, Room, Triangle, ALBEDO, BACK, CEILING, EMISSION, EPS, GREEN, LIGHT,
    LIGHT_CORNER, LIGHT_U, LIGHT_V, MAX_DEPTH, RED, V, WHITE,
};
use crate::sampler::{Sample, StatelessSampler, BLOCK};
use crate::simd::lanes::{F8, LANES as W, M8};

/// A point or direction per lane, by axis.
type P = [F8; 3];
/// No surface (the lane's ray left by the open front, or missed).
const NONE: u32 = u32::MAX;
/// 1 mm short of the left wall's least x (549.6 mm): no ray meets the wall before it.
const LEFT_BOUND: f32 = 548.6;

#[inline(always)]
fn splat(v: V) -> P {
    v.map(F8::splat)
}
#[inline(always)]
fn add(a: P, b: P) -> P {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}
#[inline(always)]
fn sub(a: P, b: P) -> P {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}
#[inline(always)]
fn scale(a: P, s: F8) -> P {
    [a[0] * s, a[1] * s, a[2] * s]
}
#[inline(always)]
fn dot(a: P, b: P) -> F8 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}
/// `dot(splat(a), b)` with the constant's products in the scalar order (a·b, not b·a: the
/// same bits either way, IEEE products commute).
#[inline(always)]
fn dot_c(a: V, b: P) -> F8 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}
#[inline(always)]
fn cross(a: P, b: P) -> P {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}
#[inline(always)]
fn normalize(a: P) -> P {
    scale(a, 1.0 / dot(a, a).sqrt())
}
#[inline(always)]
fn select(m: M8, a: P, b: P) -> P {
    [
        m.select(a[0], b[0]),
        m.select(a[1], b[1]),
        m.select(a[2], b[2]),
    ]
}

/// The nearest surface per lane so far: distance, normal, material ([`NONE`]: none yet, or
/// the open front).
struct Nearest {
    t: F8,
    n: P,
    material: [u32; W],
}

impl Nearest {
    /// [`Room::intersect_inside`]'s `consider` in the lanes of `m`.
    #[inline(always)]
    fn consider(&mut self, m: M8, t: F8, n: P, material: u32) {
        let take = m & t.lt(self.t);
        self.t = take.select(t, self.t);
        self.n = select(take, n, self.n);
        self.material = take.select_u32([material; W], self.material);
    }
}

impl Triangle {
    /// [`Triangle::hit`] per lane: whether the ray crosses it in (0, t_max), and where.
    #[inline(always)]
    fn hit8(&self, o: P, d: P, t_max: F8) -> (M8, F8) {
        let p = cross(d, splat(self.e2));
        let inv = 1.0 / dot_c(self.e1, p);
        let s = sub(o, splat(self.v0));
        let u = dot(s, p) * inv;
        let q = cross(s, splat(self.e1));
        let v = dot(d, q) * inv;
        let t = dot_c(self.e2, q) * inv;
        let zero = F8::splat(0.0);
        let ok = u.ge(zero) & v.ge(zero) & (u + v).le(F8::splat(1.0)) & t.gt(zero) & t.lt(t_max);
        (ok, t)
    }
}

impl Blocks {
    /// [`Blocks::enter`] per lane: whether the ray from outside enters a block before
    /// `t_max`, where, and the outward normal there.
    #[inline(always)]
    fn enter8(&self, o: P, d: P, inv: P, t_max: F8) -> (M8, F8, P) {
        let zero = F8::splat(0.0);
        let (mut near, mut far) = (zero, t_max);
        for k in 0..3 {
            let (a, b) = ((self.lo[k] - o[k]) * inv[k], (self.hi[k] - o[k]) * inv[k]);
            near = near.max(a.min(b));
            far = far.min(a.max(b));
        }
        let in_box = !near.gt(far);
        if !in_box.any() {
            return (in_box, zero, [zero; 3]);
        }
        let (flat, down) = (d[1].eq(zero), d[1].lt(zero));
        // block 1 is cut off at block 0's entry where that was found
        let (found, t0, n0) = self.prism8(0, o, d, inv, t_max, flat, down);
        let limit = found.select(t0, t_max);
        let (ok, t1, n1) = self.prism8(1, o, d, inv, limit, flat, down);
        let best_t = ok.select(t1, found.select(t0, zero));
        let best_n = select(ok, n1, select(found, n0, [zero; 3]));
        let found = found | ok;
        (in_box & found, best_t, best_n)
    }
}

impl Blocks {
    /// Block `b` of [`Blocks::enter`] per lane: whether the ray enters it before `limit`,
    /// where, and the normal there.
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    fn prism8(&self, b: usize, o: P, d: P, inv: P, limit: F8, flat: M8, down: M8) -> (M8, F8, P) {
        let zero = F8::splat(0.0);
        let top = self.top[b];
        // the top and the floor as the slab they bound (a level ray: inside it or not)
        let outside = flat & (o[1].lt(zero) | o[1].gt(F8::splat(top)));
        let t_top = (top - o[1]) * inv[1];
        let t_floor = -o[1] * inv[1];
        let enter = down.select(t_top, t_floor);
        let exit = down.select(t_floor, t_top);
        let has = !flat & enter.gt(zero);
        let mut s = Slab {
            near: has.select(enter, zero),
            far: flat.select(limit, limit.min(exit)),
            has,
            missed: M8::splat(false),
            n: [zero, down.select(F8::splat(1.0), F8::splat(-1.0)), zero],
        };
        // the four vertical planes, written out so that each one's constants are immediate
        self.plane8(4 * b, o, d, &mut s);
        self.plane8(4 * b + 1, o, d, &mut s);
        self.plane8(4 * b + 2, o, d, &mut s);
        self.plane8(4 * b + 3, o, d, &mut s);
        (!outside & s.has & !s.missed & s.near.le(s.far), s.near, s.n)
    }

    /// Vertical plane `p` cutting the slab: entering through it (den < 0) raises the near
    /// end, leaving (den > 0) lowers the far end, a ray along it outside misses.
    #[inline(always)]
    fn plane8(&self, p: usize, o: P, d: P, s: &mut Slab) {
        let zero = F8::splat(0.0);
        let den = self.nx[p] * d[0] + self.nz[p] * d[2];
        let dist = self.c[p] - (self.nx[p] * o[0] + self.nz[p] * o[2]);
        let t = dist / den;
        let level = den.eq(zero);
        s.missed = s.missed | level & dist.lt(zero);
        let into = den.lt(zero);
        let enters = !level & into & t.gt(s.near);
        let leaves = !level & !into & t.lt(s.far);
        s.near = enters.select(t, s.near);
        s.has = s.has | enters;
        s.n = select(
            enters,
            [F8::splat(self.nx[p]), zero, F8::splat(self.nz[p])],
            s.n,
        );
        s.far = leaves.select(t, s.far);
    }
}

/// A ray's interval inside one prism so far.
struct Slab {
    near: F8,
    far: F8,
    has: M8,
    missed: M8,
    n: P,
}

impl Room {
    /// [`Room::intersect_inside`] per lane.
    #[inline(always)]
    fn inside8(&self, o: P, d: P) -> Nearest {
        let zero = F8::splat(0.0);
        let mut near = Nearest {
            t: F8::splat(f32::INFINITY),
            n: [zero; 3],
            material: [NONE; W],
        };
        let inv: P = [1.0 / d[0], 1.0 / d[1], 1.0 / d[2]];
        // the planes it heads for; the front (NONE) is the way out
        let (down, up) = (d[1].lt(zero), d[1].gt(zero));
        near.consider(down, -o[1] * inv[1], splat([0.0, 1.0, 0.0]), WHITE as u32);
        let tc = (CEILING - o[1]) * inv[1];
        near.consider(up, tc, splat([0.0, -1.0, 0.0]), WHITE as u32);
        // the light, 0.1 mm below the ceiling
        let tl = (LIGHT_CORNER[1] - o[1]) * inv[1];
        let (x, z) = (o[0] + tl * d[0], o[2] + tl * d[2]);
        let on_light = up
            & F8::splat(213.0).le(x)
            & x.le(F8::splat(343.0))
            & F8::splat(227.0).le(z)
            & z.le(F8::splat(332.0));
        near.consider(on_light, tl, splat([0.0, -1.0, 0.0]), LIGHT as u32);
        let tb = (BACK - o[2]) * inv[2];
        near.consider(d[2].gt(zero), tb, splat([0.0, 0.0, -1.0]), WHITE as u32);
        near.consider(d[2].lt(zero), -o[2] * inv[2], splat([0.0, 0.0, 1.0]), NONE);
        near.consider(
            d[0].lt(zero),
            -o[0] * inv[0],
            splat([1.0, 0.0, 0.0]),
            GREEN as u32,
        );
        // the left wall lies in x ≥ 549.6: a ray from x < 548.6 that heads away from it, or
        // whose nearest surface so far comes before x = 548.6, cannot take it (a 1 mm margin,
        // far above the hit test's rounding); when no lane can, its triangles are skipped
        // (the same result, and the same bits)
        let bound = F8::splat(LEFT_BOUND);
        let reach = o[0].ge(bound) | d[0].gt(zero) & near.t.gt((bound - o[0]) / d[0]);
        if reach.any() {
            for (tri, n) in self.left.iter().zip(self.left_normal) {
                let (hit, t) = tri.hit8(o, d, F8::splat(f32::INFINITY));
                near.consider(dot_c(n, d).lt(zero) & hit, t, splat(n), RED as u32);
            }
        }
        let (hit, t, n) = self.blocks.enter8(o, d, inv, F8::splat(f32::INFINITY));
        near.consider(hit, t, n, WHITE as u32);
        near
    }

    /// [`Room::intersect_camera`] per lane.
    #[inline(always)]
    fn camera8(&self, o: P, d: P) -> Nearest {
        let t0 = -o[2] / d[2];
        let p = add(o, scale(d, t0));
        let (x, y) = (p[0], p[1]);
        let zero = F8::splat(0.0);
        let opening =
            x.ge(zero) & y.ge(zero) & y.le(F8::splat(CEILING)) & x.le(552.8 + 3.2 * y / CEILING);
        let mut near = self.inside8(p, d);
        near.t = near.t + t0;
        near.material = opening.select_u32(near.material, [NONE; W]);
        near
    }

    /// [`Room::occluded`] per lane.
    #[inline(always)]
    fn occluded8(&self, o: P, d: P, t_max: F8) -> M8 {
        let inv: P = [1.0 / d[0], 1.0 / d[1], 1.0 / d[2]];
        let (mut blocked, _, _) = self.blocks.enter8(o, d, inv, t_max);
        // a segment with both ends at x < 548.6 stays clear of the left wall (x ≥ 549.6; a
        // shadow ray ends on the light, x ≤ 343): its triangles are tested only when a
        // lane's segment reaches past
        let bound = F8::splat(LEFT_BOUND);
        if (o[0].ge(bound) | (o[0] + t_max * d[0]).ge(bound)).any() {
            for (tri, &n) in self.left.iter().zip(&self.left_normal) {
                let (hit, _) = tri.hit8(o, d, t_max);
                blocked = blocked | dot_c(n, d).lt(F8::splat(0.0)) & hit;
            }
        }
        blocked
    }
}

/// [`super::basis`] per lane.
#[inline(always)]
fn basis8(n: P) -> (P, P) {
    super::basis_signed(n, F8::splat(1.0).copysign(n[2]))
}

/// [`super::cosine_hemisphere`] per lane, both of its branches computed and one kept.
#[inline(always)]
fn cosine_hemisphere8(u: [F8; 2]) -> P {
    let (x, y) = (2.0 * u[0] - 1.0, 2.0 * u[1] - 1.0);
    let wide = x.abs().gt(y.abs());
    let r = wide.select(x, y);
    let (s, c) = super::sin_cos(std::f32::consts::FRAC_PI_4 * wide.select(y / x, x / y));
    let zero = F8::splat(0.0);
    let centre = x.eq(zero) & y.eq(zero);
    let dx = centre.select(zero, wide.select(r * c, r * s));
    let dy = centre.select(zero, wide.select(r * s, r * c));
    [dx, dy, (1.0 - dx * dx - dy * dy).max(zero).sqrt()]
}

/// Paths traced together: a pixel's samples in chunks of at most this many (a multiple of
/// the lanes). After every intersection and every bounce the paths still going are packed to
/// the front, so their packets are full but for the last one.
const CHUNK: usize = 64;

/// A chunk's paths by slot, each quantity an array over the slots, so eight consecutive
/// slots load as the lanes of a packet. Slots from `len` on hold stale values that only the
/// idle lanes of the last packet read (and nothing they compute is kept).
struct Paths {
    len: usize,
    /// The sample (its position in the chunk) in each slot.
    id: [u32; CHUNK],
    o: [[f32; CHUNK]; 3],
    d: [[f32; CHUNK]; 3],
    beta: [[f32; CHUNK]; 3],
    rad: [[f32; CHUNK]; 3],
    /// The BSDF's density of the direction `d` (0 for the camera ray).
    pdf: [f32; CHUNK],
    /// The last intersection: distance, normal, material.
    t: [f32; CHUNK],
    n: [[f32; CHUNK]; 3],
    material: [u32; CHUNK],
}

#[inline(always)]
fn load(a: &[f32; CHUNK], k: usize) -> F8 {
    F8(a[k..k + W].try_into().expect("a packet of slots"))
}
#[inline(always)]
fn load3(a: &[[f32; CHUNK]; 3], k: usize) -> P {
    [load(&a[0], k), load(&a[1], k), load(&a[2], k)]
}
#[inline(always)]
fn store(a: &mut [f32; CHUNK], k: usize, v: F8) {
    a[k..k + W].copy_from_slice(&v.0);
}
#[inline(always)]
fn store3(a: &mut [[f32; CHUNK]; 3], k: usize, v: P) {
    for (a, v) in a.iter_mut().zip(v) {
        store(a, k, v);
    }
}

impl Paths {
    /// Keeps the slots where `keep(self, slot)`, in order, packed to the front; the others'
    /// paths are finished, their radiance goes to `out` (by sample).
    #[inline(always)]
    fn pack(&mut self, keep: impl Fn(&Paths, usize) -> bool, out: &mut [[f32; 3]]) {
        let mut w = 0;
        for k in 0..self.len {
            if keep(self, k) {
                if w != k {
                    self.id[w] = self.id[k];
                    self.pdf[w] = self.pdf[k];
                    self.t[w] = self.t[k];
                    self.material[w] = self.material[k];
                    for a in [
                        &mut self.o,
                        &mut self.d,
                        &mut self.beta,
                        &mut self.rad,
                        &mut self.n,
                    ] {
                        for axis in a.iter_mut() {
                            axis[w] = axis[k];
                        }
                    }
                }
                w += 1;
            } else {
                out[self.id[k] as usize] = self.radiance(k);
            }
        }
        self.len = w;
    }

    #[inline(always)]
    fn radiance(&self, k: usize) -> [f32; 3] {
        [self.rad[0][k], self.rad[1][k], self.rad[2][k]]
    }
}

/// The lanes of slots k.. that hold paths.
#[inline(always)]
fn lanes_in_use(paths: &Paths, k: usize) -> M8 {
    M8::from_fn(|l| k + l < paths.len)
}

/// The camera rays of the chunk's samples at film positions `pos`.
#[inline(always)]
fn start(scene: &Cornell, pos: &[[f64; 2]], paths: &mut Paths) {
    let [w, h] = scene.size;
    let aspect = w as f32 / h as f32;
    paths.len = pos.len();
    for k in (0..pos.len()).step_by(W) {
        let at = |l: usize| pos[(k + l).min(pos.len() - 1)];
        let sx = F8::from_fn(|l| (at(l)[0] as f32 / w as f32) * 2.0 - 1.0);
        let sy = F8::from_fn(|l| 1.0 - (at(l)[1] as f32 / h as f32) * 2.0);
        let d = normalize([
            -sx * scene.tan_half * aspect,
            sy * scene.tan_half,
            F8::splat(1.0),
        ]);
        store3(&mut paths.d, k, d);
        store3(&mut paths.o, k, splat([278.0, 273.0, -800.0]));
        store3(&mut paths.beta, k, [F8::splat(1.0); 3]);
        store3(&mut paths.rad, k, [F8::splat(0.0); 3]);
        store(&mut paths.pdf, k, F8::splat(0.0));
        for l in 0..W {
            paths.id[k + l] = (k + l) as u32;
        }
    }
}

/// Every path's ray to its nearest surface, and the light's emission if that is what it
/// sees: whole from the camera, else weighted against light sampling.
#[inline(always)]
fn intersect(scene: &Cornell, depth: u32, paths: &mut Paths) {
    let zero = F8::splat(0.0);
    for k in (0..paths.len).step_by(W) {
        let (o, d) = (load3(&paths.o, k), load3(&paths.d, k));
        let near = if depth == 0 {
            scene.room.camera8(o, d)
        } else {
            scene.room.inside8(o, d)
        };
        let seen = lanes_in_use(paths, k)
            & M8::from_fn(|l| near.material[l] == LIGHT as u32)
            & d[1].gt(zero);
        if seen.any() {
            let weight = if depth == 0 {
                F8::splat(1.0)
            } else {
                let (t, bsdf_pdf) = (near.t, load(&paths.pdf, k));
                let light_pdf = t * t / (d[1] * scene.light_area);
                bsdf_pdf * bsdf_pdf / (bsdf_pdf * bsdf_pdf + light_pdf * light_pdf)
            };
            let (beta, mut rad) = (load3(&paths.beta, k), load3(&paths.rad, k));
            for c in 0..3 {
                rad[c] = seen.select(rad[c] + beta[c] * EMISSION[c] * weight, rad[c]);
            }
            store3(&mut paths.rad, k, rad);
        }
        store(&mut paths.t, k, near.t);
        store3(&mut paths.n, k, near.n);
        paths.material[k..k + W].copy_from_slice(&near.material);
    }
}

/// Every path's bounce at its intersection: next-event estimation with the light's pair
/// `light[slot]`, then the BSDF's direction from `bsdf[slot]`.
#[inline(always)]
fn bounce(scene: &Cornell, light: &[[f32; 2]], bsdf: &[[f32; 2]], paths: &mut Paths) {
    let zero = F8::splat(0.0);
    for k in (0..paths.len).step_by(W) {
        let pick = |v: &[[f32; 2]]| -> [F8; 2] {
            let at = |l: usize| v[(k + l).min(paths.len - 1)];
            [F8::from_fn(|l| at(l)[0]), F8::from_fn(|l| at(l)[1])]
        };
        let active = lanes_in_use(paths, k);
        let (o, d, t) = (load3(&paths.o, k), load3(&paths.d, k), load(&paths.t, k));
        let (mut beta, mut rad) = (load3(&paths.beta, k), load3(&paths.rad, k));
        let near_n = load3(&paths.n, k);
        let material = &paths.material[k..k + W];
        let x = add(o, scale(d, t));
        let n = select(
            dot(near_n, d).gt(zero),
            scale(near_n, F8::splat(-1.0)),
            near_n,
        );
        let albedo: P = std::array::from_fn(|c| {
            F8::from_fn(|l| ALBEDO[(material[l] as usize).min(ALBEDO.len() - 1)][c])
        });
        let origin = add(x, scale(n, F8::splat(EPS)));
        // next-event estimation: a point on the light
        let ul = pick(light);
        let q: P =
            std::array::from_fn(|c| LIGHT_CORNER[c] + (LIGHT_U[c] * ul[0] + LIGHT_V[c] * ul[1]));
        let to = sub(q, origin);
        let dist2 = dot(to, to);
        let dist = dist2.sqrt();
        let wi = scale(to, 1.0 / dist);
        let cos_p = dot(wi, n);
        let cos_l = -dot_c([0.0, -1.0, 0.0], wi);
        let reach = active & cos_p.gt(zero) & cos_l.gt(zero);
        if reach.any() {
            let lit = reach & !scene.room.occluded8(origin, wi, dist * (1.0 - 1e-4));
            let light_pdf = dist2 / (cos_l * scene.light_area);
            let b_pdf = cos_p * std::f32::consts::FRAC_1_PI;
            let weight = light_pdf * light_pdf / (light_pdf * light_pdf + b_pdf * b_pdf);
            let g = cos_p * std::f32::consts::FRAC_1_PI * weight / light_pdf;
            for c in 0..3 {
                rad[c] = lit.select(rad[c] + beta[c] * albedo[c] * EMISSION[c] * g, rad[c]);
            }
        }
        // the BSDF's direction: cosine-distributed, so the weight f cos / p is the albedo
        let local = cosine_hemisphere8(pick(bsdf));
        let (s, tb) = basis8(n);
        let d = normalize(add(
            add(scale(s, local[0]), scale(tb, local[1])),
            scale(n, local[2]),
        ));
        for c in 0..3 {
            beta[c] = beta[c] * albedo[c];
        }
        store3(&mut paths.o, k, origin);
        store3(&mut paths.d, k, d);
        store3(&mut paths.beta, k, beta);
        store3(&mut paths.rad, k, rad);
        store(&mut paths.pdf, k, local[2] * std::f32::consts::FRAC_1_PI);
    }
}

/// The pairs of bounce `depth` (the light's, dimension 3 + 5·depth, and the BSDF's, 5 +
/// 5·depth; the light choice, 2 + 5·depth, is skipped) of the samples in the slots.
struct Values<'a> {
    pattern: &'a dyn StatelessSampler,
    samples: &'a [Sample],
    /// The samples in the slots (reused).
    live: Vec<Sample>,
    light: [[f32; 2]; CHUNK],
    bsdf: [[f32; 2]; CHUNK],
    /// A block sampler's block of each sample and the first dimension it holds (u32::MAX:
    /// none yet), kept across bounces as its cursor keeps it.
    blocks: Vec<([f32; BLOCK], u32)>,
}

impl Values<'_> {
    fn draw(&mut self, depth: u32, paths: &Paths) {
        let len = paths.len;
        let (dl, db) = (3 + 5 * depth, 5 + 5 * depth);
        if self.pattern.blocks() {
            for k in 0..len {
                let i = paths.id[k] as usize;
                self.light[k] = self.block_pair(i, dl);
                self.bsdf[k] = self.block_pair(i, db);
            }
            return;
        }
        self.live.clear();
        self.live
            .extend(paths.id[..len].iter().map(|&i| self.samples[i as usize]));
        self.pattern
            .pairs_all(&self.live, dl, &mut self.light[..len]);
        self.pattern
            .pairs_all(&self.live, db, &mut self.bsdf[..len]);
    }

    /// Dimensions d, d + 1 of sample i from its block, computed when it does not hold them
    /// (a pair past the blocks, or across two, one value at a time).
    fn block_pair(&mut self, i: usize, d: u32) -> [f32; 2] {
        let (block, lo) = &mut self.blocks[i];
        let inside = |lo: u32| lo != u32::MAX && d >= lo && d + 1 < lo + BLOCK as u32;
        if !inside(*lo) {
            *lo = self
                .pattern
                .block(&self.samples[i], d, block)
                .unwrap_or(u32::MAX);
        }
        if inside(*lo) {
            let k = (d - *lo) as usize;
            [block[k], block[k + 1]]
        } else {
            self.pattern.sample_2d(&self.samples[i], d)
        }
    }
}

/// The radiance of the chunk's samples at film positions `pos` into `out`.
#[inline(always)]
fn chunk_body(
    scene: &Cornell,
    pattern: &dyn StatelessSampler,
    samples: &[Sample],
    pos: &[[f64; 2]],
    out: &mut [[f32; 3]],
) {
    let mut paths = Paths {
        len: 0,
        id: [0; CHUNK],
        o: [[0.0; CHUNK]; 3],
        d: [[0.0; CHUNK]; 3],
        beta: [[0.0; CHUNK]; 3],
        rad: [[0.0; CHUNK]; 3],
        pdf: [0.0; CHUNK],
        t: [0.0; CHUNK],
        n: [[0.0; CHUNK]; 3],
        material: [NONE; CHUNK],
    };
    let mut values = Values {
        pattern,
        samples,
        live: Vec::with_capacity(samples.len()),
        light: [[0.0; 2]; CHUNK],
        bsdf: [[0.0; 2]; CHUNK],
        blocks: if pattern.blocks() {
            vec![([0.0; BLOCK], u32::MAX); samples.len()]
        } else {
            Vec::new()
        },
    };
    start(scene, pos, &mut paths);
    for depth in 0..=MAX_DEPTH {
        intersect(scene, depth, &mut paths);
        if depth == MAX_DEPTH {
            break;
        }
        // the paths that left by the open front are done
        paths.pack(|p, k| p.material[k] != NONE, out);
        if paths.len == 0 {
            return;
        }
        values.draw(depth, &paths);
        bounce(scene, &values.light, &values.bsdf, &mut paths);
        // as are those whose direction has no density (a NaN one goes on, as in the scalar
        // path, which stops at pdf ≤ 0)
        paths.pack(|p, k| p.pdf[k] > 0.0 || p.pdf[k].is_nan(), out);
    }
    for k in 0..paths.len {
        out[paths.id[k] as usize] = paths.radiance(k);
    }
}

crate::simd::dispatch!(chunk, chunk_body, (scene: &Cornell, pattern: &dyn StatelessSampler, samples: &[Sample], pos: &[[f64; 2]], out: &mut [[f32; 3]]), []);

/// The radiance of the samples of `pixel` at film positions `pos` (sample i at `pos[i]`),
/// drawn from `pattern`, into `out` (RGB per sample): the values [`Cornell::radiance`] gives
/// one sample at a time through a cursor.
pub(super) fn pixel(
    scene: &Cornell,
    pattern: &dyn StatelessSampler,
    pixel: [u32; 2],
    pos: &[[f64; 2]],
    out: &mut [[f32; 3]],
) {
    let mut samples: Vec<Sample> = Vec::with_capacity(pattern.spp() as usize);
    pattern.samples_all(pixel, &mut samples);
    let n = samples.len().min(pos.len()).min(out.len());
    for i in (0..n).step_by(CHUNK) {
        let end = (i + CHUNK).min(n);
        chunk(
            scene,
            pattern,
            &samples[i..end],
            &pos[i..end],
            &mut out[i..end],
        );
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Rays from anywhere in the room, a third of them from within 8 mm of the left wall
    /// (where it folds, and where the skipped tests matter): every lane's nearest surface
    /// and occlusion have the scalar functions' bits.
    /// The left wall leans out as it rises (x = 552.8 at the floor's front, 556 at the
    /// ceiling), so a ray from near its top heading down and very slightly away (d_x < 0)
    /// still meets it: the skip must not assume d_x > 0.
    #[test]
    fn a_ray_heading_slightly_away_from_the_left_wall_can_still_meet_it() {
        let room = Room::new();
        let o = [555.0, 500.0, 100.0];
        let d = super::super::normalize([-0.001, -1.0, 0.0]);
        assert_eq!(room.intersect_inside(o, d).map(|h| h.material), Some(RED));
        let near = room.inside8(splat(o), splat(d));
        assert_eq!(near.material, [RED as u32; W]);
    }

    #[test]
    fn lanes_hit_and_occlude_as_the_scalar_tests_do() {
        let room = Room::new();
        let mut k = 0u64;
        let mut r = || {
            k += 1;
            (crate::math::hash::mix64(k ^ 0xc0ffee) >> 40) as f32 / (1u64 << 24) as f32
        };
        for level in crate::simd::available() {
            crate::simd::with_level(level, || {
                for round in 0..3000 {
                    let mut o: P = [F8::splat(0.0); 3];
                    let mut d: P = [F8::splat(0.0); 3];
                    let mut t_max = F8::splat(0.0);
                    for l in 0..W {
                        let x = if round % 3 == 0 {
                            548.0 + 8.0 * r()
                        } else {
                            5.0 + 540.0 * r()
                        };
                        let (oo, dd) = (
                            [x, 5.0 + 538.0 * r(), 5.0 + 550.0 * r()],
                            super::super::normalize([r() - 0.5, r() - 0.5, r() - 0.5]),
                        );
                        for a in 0..3 {
                            (o[a].0[l], d[a].0[l]) = (oo[a], dd[a]);
                        }
                        t_max.0[l] = 600.0 * r();
                    }
                    let near = room.inside8(o, d);
                    let blocked = room.occluded8(o, d, t_max);
                    for l in 0..W {
                        let lane = |p: P| [p[0].0[l], p[1].0[l], p[2].0[l]];
                        let (ol, dl) = (lane(o), lane(d));
                        match room.intersect_inside(ol, dl) {
                            Some(h) => {
                                assert_eq!(near.material[l] as usize, h.material, "{ol:?} {dl:?}");
                                assert_eq!(near.t.0[l].to_bits(), h.t.to_bits());
                                assert_eq!(
                                    lane(near.n).map(f32::to_bits),
                                    h.normal.map(f32::to_bits)
                                );
                            }
                            None => assert_eq!(near.material[l], NONE, "{ol:?} {dl:?}"),
                        }
                        assert_eq!(
                            blocked.get(l),
                            room.occluded(ol, dl, t_max.0[l]),
                            "{ol:?} {dl:?} on {level}"
                        );
                    }
                }
            })
        }
    }
}
