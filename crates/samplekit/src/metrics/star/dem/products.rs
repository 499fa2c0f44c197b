//! The products inside one cell of the decomposition: the corner coordinates each count of
//! partial points allows, the bounds that skip a cell before its lists are built, the (max, ×)
//! and (min, ×) convolutions over the coordinates, and the backtracking to a corner.

use super::Scratch;

/// The corner coordinates of one coordinate with m partial points that count none and one of
/// them (`first`, `second` the two nearest the cell's end `end`, which counts all): NaN for
/// one when m = 0.
pub(super) fn ends(m: usize, first: f64, second: f64, end: f64) -> [f64; 2] {
    match m {
        0 => [end, f64::NAN],
        1 => [first, end],
        _ => [first, second],
    }
}

/// An upper bound on a cell's best value(q, volume) over corners counting q partial points
/// (q from the cell's own end: none for open, all for closed): the exact best volume for q = 0
/// and q = 1 (the products [`conv`] forms for them), `vol_end` for q ≥ 2. `better` orders
/// volumes.
pub(super) fn bound(
    at: &[[f64; 2]],
    vol_end: f64,
    m: usize,
    value: impl Fn(usize, f64) -> f64,
    better: impl Fn(f64, f64) -> bool,
) -> f64 {
    let zero: f64 = at.iter().map(|a| a[0]).product();
    let mut b = value(0, zero);
    if m >= 1 && value(1, vol_end) <= b {
        return b;
    }
    if m >= 1 {
        let mut one = f64::NAN;
        for k in 0..at.len() {
            if at[k][1].is_nan() {
                continue;
            }
            let v: f64 = at
                .iter()
                .enumerate()
                .map(|(q, a)| if q == k { a[1] } else { a[0] })
                .product();
            if one.is_nan() || better(v, one) {
                one = v;
            }
        }
        b = b.max(value(1, one));
    }
    if m >= 2 {
        b = b.max(value(2, vol_end));
    }
    b
}

/// The corner coordinates each count of partial points allows, coordinate after coordinate,
/// into `s.vals` (coordinate k's in `s.offs[k]..s.offs[k + 1]`), in the order `order` says.
pub(super) fn choices(
    lists: &[Vec<f64>],
    end: impl Fn(usize) -> f64,
    order: Order,
    s: &mut Scratch,
) {
    s.vals.clear();
    s.offs.clear();
    s.offs.push(0);
    for (k, f) in lists.iter().enumerate() {
        match order {
            Order::Open => {
                s.vals.extend_from_slice(f);
                s.vals.push(end(k));
            }
            Order::Closed => {
                s.vals.push(end(k));
                s.vals.extend_from_slice(f);
            }
            Order::ClosedFromTop => {
                s.vals.extend(f.iter().rev());
                s.vals.push(end(k));
            }
        }
        s.offs.push(s.vals.len());
    }
}

/// How a coordinate's corner choices are listed: entry i counts i of its partial points.
#[derive(Clone, Copy)]
pub(super) enum Order {
    /// The partial coordinates ascending, then the cell's upper end (counting all).
    Open,
    /// The cell's lower end (counting none), then the partial coordinates ascending.
    Closed,
    /// [`Order::Closed`] reversed: entry i counts all but i.
    ClosedFromTop,
}

/// The largest value(j, a[j]) and the first j attaining it, or the last when `last`.
pub(super) fn argmax(a: &[f64], last: bool, value: impl Fn(usize, f64) -> f64) -> (f64, usize) {
    let mut best = (f64::NEG_INFINITY, 0);
    for step in 0..a.len() {
        let j = if last { a.len() - 1 - step } else { step };
        let v = value(j, a[j]);
        if v > best.0 {
            best = (v, j);
        }
    }
    best
}

/// The (max, ×) or (min, ×) convolution over coordinates: `a[j]` for j below the returned
/// length is the best product of one value per coordinate (`vals[offs[k]..offs[k + 1]]`,
/// the i-th counting i points, the last the best single choice) over the choices counting j
/// in all. Products are formed coordinate after coordinate from 1, as a corner's volume is.
/// Only the counts that can still meet `need` are carried: after coordinate k, the whole
/// a[j] is at most (for min, at least) the best of a[..=j] so far (of all of a past its
/// end) times the product of the later coordinates' best choices, so the counts past the
/// last one whose bound meets `need[j]` (vol ≥ need for max, ≤ for min, with a margin for
/// rounding) are dropped; a count uses no entry past it. From 4D on (in 3D the bound costs
/// more than it saves). Returns 0 when none is left.
#[inline(always)]
fn conv<const MAX: bool>(
    vals: &[f64],
    offs: &[usize],
    need: &[f64],
    rest: &mut Vec<f64>,
    a: &mut Vec<f64>,
    b: &mut Vec<f64>,
) -> usize {
    let nk = offs.len() - 1;
    rest.clear();
    rest.resize(nk + 1, 1.0);
    for k in (0..nk).rev() {
        rest[k] = rest[k + 1] * vals[offs[k + 1] - 1];
    }
    let keep = |j: usize, vol: f64| {
        if MAX {
            vol * (1.0 + 1e-12) + 1e-15 >= need[j]
        } else {
            vol * (1.0 - 1e-12) - 1e-15 <= need[j]
        }
    };
    let mut cap = (0..need.len())
        .rposition(|j| keep(j, rest[0]))
        .map_or(0, |j| j + 1);
    if cap == 0 {
        return 0;
    }
    if a.len() < need.len() {
        a.resize(need.len(), 0.0);
        b.resize(need.len(), 0.0);
    }
    let init = if MAX { -1.0 } else { f64::INFINITY };
    a[0] = 1.0;
    let mut alen = 1;
    for k in 0..nk {
        let v = &vals[offs[k]..offs[k + 1]];
        let v = &v[..v.len().min(cap)];
        let len = (alen + v.len() - 1).min(cap);
        if let [t] = v {
            for q in &mut a[..alen] {
                *q *= *t;
            }
        } else {
            let (src, dst) = (&a[..alen], &mut b[..len]);
            let w0 = alen.min(len);
            for q in 0..w0 {
                dst[q] = src[q] * v[0];
            }
            dst[w0..].fill(init);
            for (i, &t) in v.iter().enumerate().skip(1) {
                let w = alen.min(len - i);
                let (src, out) = (&src[..w], &mut dst[i..i + w]);
                for q in 0..w {
                    let p = src[q] * t;
                    let better = if MAX { p > out[q] } else { p < out[q] };
                    out[q] = if better { p } else { out[q] };
                }
            }
            std::mem::swap(a, b);
        }
        alen = len;
        if nk >= 4 && k + 1 < nk {
            let mut run = init;
            let mut last = 0;
            for (j, &x) in a[..alen].iter().enumerate() {
                run = if MAX { run.max(x) } else { run.min(x) };
                if keep(j, run * rest[k + 1]) {
                    last = j + 1;
                }
            }
            // the counts past those so far are reached by the later coordinates
            if let Some(j) = (alen..cap).rev().find(|&j| keep(j, run * rest[k + 1])) {
                last = j + 1;
            }
            if last == 0 {
                return 0;
            }
            cap = last;
            alen = alen.min(cap);
        }
    }
    alen
}

/// [`conv`] with `max` as its const parameter, so each instruction-set variant holds both.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn conv_body(
    max: bool,
    vals: &[f64],
    offs: &[usize],
    need: &[f64],
    rest: &mut Vec<f64>,
    a: &mut Vec<f64>,
    b: &mut Vec<f64>,
) -> usize {
    if max {
        conv::<true>(vals, offs, need, rest, a, b)
    } else {
        conv::<false>(vals, offs, need, rest, a, b)
    }
}
crate::simd::dispatch!(conv_best, conv_body, (max: bool, vals: &[f64], offs: &[usize], need: &[f64], rest: &mut Vec<f64>, a: &mut Vec<f64>, b: &mut Vec<f64>) -> usize, []);

/// The corner whose coordinate k is one of `vals[offs[k]..offs[k + 1]]`, their indices
/// summing to j, with the best product in the order `better` (the products formed as
/// [`conv`] forms them, so the same value is found).
pub(super) fn backtrack(
    vals: &[f64],
    offs: &[usize],
    j: usize,
    better: impl Fn(f64, f64) -> bool,
) -> Vec<f64> {
    let choices: Vec<&[f64]> = offs.windows(2).map(|w| &vals[w[0]..w[1]]).collect();
    // layers[k][t]: the best product of coordinates 0..k counting t
    let mut layers: Vec<Vec<f64>> = vec![vec![1.0]];
    for ch in &choices {
        let prev = layers.last().unwrap();
        let mut next: Vec<Option<f64>> = vec![None; prev.len() + ch.len() - 1];
        for (i, &t) in ch.iter().enumerate() {
            for (q, &p) in prev.iter().enumerate() {
                let v = p * t;
                let slot = &mut next[i + q];
                if slot.is_none_or(|s| better(v, s)) {
                    *slot = Some(v);
                }
            }
        }
        layers.push(next.into_iter().map(|v| v.unwrap()).collect());
    }
    let mut corner = vec![0.0; choices.len()];
    let mut t = j;
    for k in (0..choices.len()).rev() {
        let want = layers[k + 1][t];
        let prev = &layers[k];
        let (i, v) = choices[k]
            .iter()
            .enumerate()
            .find(|&(i, &v)| i <= t && t - i < prev.len() && prev[t - i] * v == want)
            .map(|(i, &v)| (i, v))
            .expect("the DP's value has a decomposition");
        corner[k] = v;
        t -= i;
    }
    corner
}
