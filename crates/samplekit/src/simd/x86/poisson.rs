//! The Poisson disk sampler's AVX-512 kernels: the neighbour list gathered by compression,
//! the children of a live cell tested against one packed list, and the 2D candidate batch of
//! Bridson's step. Each equals the portable code it stands for (named in its doc) bit for bit;
//! the pinned points of `points::poisson_disk` check them on an AVX-512 host.

use crate::points::poisson_disk::bridson::{unit_circle, ANGLE_STEP, BATCH};
use crate::points::poisson_disk::grid::Grid;
use crate::points::poisson_disk::near::Near;
use crate::points::poisson_disk::{arr, GOLDEN};
use std::arch::x86_64::*;

/// The farther of |s − lo| and |hi − s| per lane, as `far` of `Grid::covered` computes it
/// (the second when the first is not greater, NaN included), for [`children`].
#[target_feature(enable = "avx512f")]
#[inline]
pub(crate) fn far(s: __m512d, lo: __m512d, hi: __m512d) -> __m512d {
    let a = _mm512_abs_pd(_mm512_sub_pd(s, lo));
    let b = _mm512_abs_pd(_mm512_sub_pd(hi, s));
    _mm512_mask_blend_pd(_mm512_cmp_pd_mask::<_CMP_GT_OQ>(a, b), b, a)
}
/// [`Near::gather`] by a masked load, a compare and a compression per axis and run.
#[target_feature(enable = "avx512f,popcnt")]
pub(crate) unsafe fn gather<const D: usize>(
    near: &mut Near<D>,
    coords: &[Vec<f64>; D],
    runs: impl Iterator<Item = (usize, usize)> + Clone,
    centre: &[f64; D],
    reach2: f64,
) {
    let mut room = 8;
    for (start, count) in runs.clone() {
        assert!(count <= 8 && coords.iter().all(|c| start + count <= c.len()));
        room += count;
    }
    // every kept sample, plus a whole vector written past the last
    near.reserve(room);
    let nan = _mm512_set1_pd(f64::NAN);
    let (c0, r2) = (centre.map(|c| _mm512_set1_pd(c)), _mm512_set1_pd(reach2));
    for (start, count) in runs {
        let m = ((1u32 << count) - 1) as __mmask8;
        let mut d2 = _mm512_setzero_pd();
        let mut q = [nan; D];
        for j in 0..D {
            // SAFETY: the masked load touches lanes start..start + count only, inside coords[j]
            // (asserted above).
            q[j] = unsafe { _mm512_maskz_loadu_pd(m, coords[j].as_ptr().add(start)) };
            let t = _mm512_sub_pd(q[j], c0[j]);
            d2 = _mm512_add_pd(d2, _mm512_mul_pd(t, t));
        }
        // ordered compare: an empty cell (NaN) is never kept
        let keep = _mm512_mask_cmp_pd_mask::<_CMP_LE_OQ>(m, d2, r2);
        for (c, &v) in near.coords.iter_mut().zip(&q) {
            // the kept lanes first, then NaN: the padding stays NaN
            let packed = _mm512_mask_compress_pd(nan, keep, v);
            // SAFETY: `reserve(room)` made every list at least len + 8 long: len grows by at most
            // `count` per run, and room is 8 + the sum of the counts.
            unsafe { _mm512_storeu_pd(c.as_mut_ptr().add(near.len), packed) };
        }
        near.len += keep.count_ones() as usize;
    }
    for c in &mut near.coords {
        // SAFETY: as above, len + 8 ≤ room ≤ the list's length.
        unsafe { _mm512_storeu_pd(c.as_mut_ptr().add(near.len), nan) };
    }
}
/// The uncovered children of the cell `lo` as `uncovered_children_body` finds them
/// through `Grid::gather_covering` and `Near::covers`, in one pass: the block's rows
/// compressed into a list on the stack, then each child tested against it, by the same
/// operations. Returns false (nothing done) where `gather_covering` does not apply.
#[target_feature(enable = "avx512f,popcnt")]
pub(crate) unsafe fn children<const D: usize>(
    g: &Grid<D>,
    lo: &[f64; D],
    half: [f64; D],
    out: &mut Vec<[f64; D]>,
) -> bool {
    let centre: [f64; D] = arr(|j| lo[j] + half[j]);
    if g.rows.len() != 5 {
        return false;
    }
    let Some(base) = g.row_base(&centre) else {
        return false;
    };
    let quarter2: f64 = half.iter().map(|h| 0.25 * h * h).sum();
    let reach = g.r2.sqrt() + quarter2.sqrt();
    let reach2 = _mm512_set1_pd(reach * reach * (1.0 + 1e-9));
    let nan = _mm512_set1_pd(f64::NAN);
    let c0 = centre.map(|c| _mm512_set1_pd(c));
    // the kept samples packed into one vector per axis (NaN past them) while they fit,
    // in registers: each row's kept lanes expanded behind those before
    let mut packed = [nan; D];
    let mut len = 0;
    let mut rows = [[nan; D]; 5];
    let mut keeps = [0 as __mmask8; 5];
    for (r, &row) in g.rows.iter().enumerate() {
        let s = (base + row) as usize;
        let mut d2 = _mm512_setzero_pd();
        for j in 0..D {
            // SAFETY: eight values read from a bounds-checked slice of eight.
            rows[r][j] = unsafe { _mm512_loadu_pd(g.coords[j][s..s + 8].as_ptr()) };
            let t = _mm512_sub_pd(rows[r][j], c0[j]);
            d2 = _mm512_add_pd(d2, _mm512_mul_pd(t, t));
        }
        keeps[r] = _mm512_cmp_pd_mask::<_CMP_LE_OQ>(d2, reach2);
        let k = keeps[r].count_ones() as usize;
        if keeps[r] != 0 && len + k <= 8 {
            let into = (((1u32 << k) - 1) << len) as __mmask8;
            for j in 0..D {
                let c = _mm512_maskz_compress_pd(keeps[r], rows[r][j]);
                packed[j] = _mm512_mask_expand_pd(packed[j], into, c);
            }
        }
        len += k;
    }
    let r2 = _mm512_set1_pd(g.r2);
    for child in 0..(1usize << D) {
        let clo: [f64; D] = arr(|j| lo[j] + if child >> j & 1 == 1 { half[j] } else { 0.0 });
        if (0..D).any(|j| clo[j] >= g.upper[j]) {
            continue;
        }
        let chi: [f64; D] = arr(|j| (clo[j] + half[j]).min(g.upper[j]));
        let (cl, ch) = (
            clo.map(|x| _mm512_set1_pd(x)),
            chi.map(|x| _mm512_set1_pd(x)),
        );
        let test = |v: &[__m512d; D], m: __mmask8| -> bool {
            let mut sum = _mm512_setzero_pd();
            for j in 0..D {
                let f = far(v[j], cl[j], ch[j]);
                sum = _mm512_add_pd(sum, _mm512_mul_pd(f, f));
            }
            _mm512_mask_cmp_pd_mask::<_CMP_LE_OQ>(m, sum, r2) != 0
        };
        let hit = if len <= 8 {
            test(&packed, 0xff)
        } else {
            // too many to pack: the kept lanes of each row
            (0..g.rows.len()).any(|r| keeps[r] != 0 && test(&rows[r], keeps[r]))
        };
        if !hit {
            out.push(clo);
        }
    }
    true
}
/// The 2D candidates of `bridson_body` from the next `m` ≤ `BATCH` words at `state`, by
/// the operations of `annulus_step` and its `place`, eight at a time, and the mask of those
/// inside `bounds` (per axis, [lo, hi)) with no listed sample closer than r; the candidates
/// in lanes, the `len` listed samples broadcast one by one.
#[target_feature(enable = "avx512f,avx512dq")]
#[allow(clippy::too_many_arguments)]
pub(crate) unsafe fn batch(
    state: u64,
    m: usize,
    r: f64,
    centre: [f64; 2],
    bounds: [(f64, f64); 2],
    near: (&[f64], &[f64]),
    len: usize,
    r2: f64,
) -> ([f64; BATCH], [f64; BATCH], u32) {
    const V: usize = BATCH / 8;
    assert!(m <= BATCH && len <= near.0.len() && len <= near.1.len());
    let table = unit_circle().as_ptr() as *const f64;
    let f = _mm512_set1_pd;
    let (c1, c2) = (
        _mm512_set1_epi64(0xbf58_476d_1ce4_e5b9u64 as i64),
        _mm512_set1_epi64(0x94d0_49bb_1331_11ebu64 as i64),
    );
    let low26 = _mm512_set1_epi64(0x3ff_ffff);
    let lane = _mm512_set_epi64(8, 7, 6, 5, 4, 3, 2, 1);
    let (mut cx, mut cy) = ([f(0.0); V], [f(0.0); V]);
    let mut inside = [0 as __mmask8; V];
    for v in 0..V {
        // word t = mix64(state + t·GOLDEN), t = 8v + 1 … 8v + 8
        let t = _mm512_add_epi64(lane, _mm512_set1_epi64(8 * v as i64));
        let g = _mm512_mullo_epi64(t, _mm512_set1_epi64(GOLDEN as i64));
        let mut x = _mm512_add_epi64(_mm512_set1_epi64(state as i64), g);
        x = _mm512_xor_si512(x, _mm512_srli_epi64::<30>(x));
        x = _mm512_mullo_epi64(x, c1);
        x = _mm512_xor_si512(x, _mm512_srli_epi64::<27>(x));
        x = _mm512_mullo_epi64(x, c2);
        x = _mm512_xor_si512(x, _mm512_srli_epi64::<31>(x));
        let idx = _mm512_slli_epi64::<1>(_mm512_srli_epi64::<52>(x));
        // SAFETY (both gathers): idx = 2·(x >> 52) ≤ 8190, so idx and idx + 1 index the 4096
        // [cos, sin] pairs (8192 values) of the table.
        let c0 = unsafe { _mm512_i64gather_pd::<8>(idx, table) };
        let one = _mm512_set1_epi64(1);
        let s0 = unsafe { _mm512_i64gather_pd::<8>(_mm512_add_epi64(idx, one), table) };
        let bits = |w: __m512i| _mm512_cvtepi64_pd(_mm512_and_si512(w, low26));
        let delta = _mm512_mul_pd(bits(_mm512_srli_epi64::<26>(x)), f(ANGLE_STEP));
        let cd = _mm512_sub_pd(f(1.0), _mm512_mul_pd(_mm512_mul_pd(f(0.5), delta), delta));
        let cube = _mm512_mul_pd(_mm512_mul_pd(delta, delta), delta);
        let sd = _mm512_sub_pd(delta, _mm512_div_pd(cube, f(6.0)));
        let u = _mm512_mul_pd(bits(x), f(1.0 / 67_108_864.0));
        let rho = _mm512_mul_pd(
            f(r),
            _mm512_sqrt_pd(_mm512_add_pd(f(1.0), _mm512_mul_pd(f(3.0), u))),
        );
        let px = _mm512_sub_pd(_mm512_mul_pd(c0, cd), _mm512_mul_pd(s0, sd));
        let py = _mm512_add_pd(_mm512_mul_pd(s0, cd), _mm512_mul_pd(c0, sd));
        cx[v] = _mm512_add_pd(f(centre[0]), _mm512_mul_pd(px, rho));
        cy[v] = _mm512_add_pd(f(centre[1]), _mm512_mul_pd(py, rho));
        let within = |p: __m512d, (lo, hi): (f64, f64)| {
            _mm512_cmp_pd_mask::<_CMP_GE_OQ>(p, f(lo)) & _mm512_cmp_pd_mask::<_CMP_LT_OQ>(p, f(hi))
        };
        inside[v] = within(cx[v], bounds[0]) & within(cy[v], bounds[1]);
    }
    let mut hit = [0 as __mmask8; V];
    for k in 0..len {
        // SAFETY: k < len ≤ the length of both lists (asserted above).
        let (sx, sy) = unsafe { (f(*near.0.get_unchecked(k)), f(*near.1.get_unchecked(k))) };
        for v in 0..V {
            let (tx, ty) = (_mm512_sub_pd(cx[v], sx), _mm512_sub_pd(cy[v], sy));
            let d2 = _mm512_add_pd(_mm512_mul_pd(tx, tx), _mm512_mul_pd(ty, ty));
            hit[v] |= _mm512_cmp_pd_mask::<_CMP_LT_OQ>(d2, f(r2));
        }
    }
    let (mut ox, mut oy) = ([0.0; BATCH], [0.0; BATCH]);
    let mut free = 0u32;
    for v in 0..V {
        // SAFETY: eight values at 8v, v < V = BATCH/8, inside the BATCH-long arrays.
        unsafe {
            _mm512_storeu_pd(ox.as_mut_ptr().add(8 * v), cx[v]);
            _mm512_storeu_pd(oy.as_mut_ptr().add(8 * v), cy[v]);
        }
        free |= u32::from(inside[v] & !hit[v]) << (8 * v);
    }
    let all = if m == 32 { u32::MAX } else { (1u32 << m) - 1 };
    (ox, oy, free & all)
}
