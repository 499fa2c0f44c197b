//! Heinrich's (1996) divide and conquer for the `l2star` double sum, O(n logᵈ⁻¹ n).

use crate::cancel::Cancel;
use crate::error::Result;
use crate::math::sum::Sum;
use crate::metrics::Points;

/// Heinrich's algorithm is cheaper roughly when n·(log₂ n)^(d−1)·16 < n²d/2.
pub(super) fn heinrich_is_cheaper(n: usize, d: usize) -> bool {
    if n < 2048 {
        return false;
    }
    let lg = (n as f64).log2();
    let heinrich = 16.0 * lg.powi(d as i32 - 1);
    let direct = n as f64 * d as f64 / 2.0;
    heinrich < direct
}

/// A point taking part in a weighted subproblem.
#[derive(Clone, Copy)]
struct Item {
    idx: u32,
    w: f64,
}

/// Below this many pairs a subproblem is summed directly.
const BRUTE_PAIRS: usize = 64;
/// Above this many points the halves run in parallel.
const PAR_MIN: usize = 8192;

struct Heinrich<'a> {
    cols: Vec<Vec<f64>>,
    cancel: &'a Cancel,
}

pub(super) fn heinrich_pair_sum(points: &Points, cancel: &Cancel) -> Result<Sum> {
    let d = points.d();
    let n = points.n();
    let cols: Vec<Vec<f64>> = (0..d).map(|k| points.column(k)).collect();
    let last = &cols[d - 1];
    // every list stays sorted by the last coordinate (stable partitions), so the final
    // one-dimensional sweeps need no sorting
    let mut order: Vec<u32> = (0..n as u32).collect();
    order.sort_by(|&a, &b| key(last, a).partial_cmp(&key(last, b)).expect("finite"));
    let h = Heinrich { cols, cancel };
    let items: Vec<Item> = order.iter().map(|&idx| Item { idx, w: 1.0 }).collect();
    let dims: Vec<usize> = (0..d).collect();
    h.mono(&items, &dims)
}

/// A strict total order on points by one coordinate: (value, index).
#[inline]
pub(super) fn key(col: &[f64], i: u32) -> (f64, u32) {
    (col[i as usize], i)
}

impl Heinrich<'_> {
    #[inline]
    fn g(&self, k: usize, i: u32) -> f64 {
        1.0 - self.cols[k][i as usize]
    }

    /// Σᵢ Σⱼ Πₖ (1 − max(xᵢₖ, xⱼₖ)) over all ordered pairs of `p` (weights all 1).
    fn mono(&self, p: &[Item], dims: &[usize]) -> Result<Sum> {
        if p.len() * p.len() <= BRUTE_PAIRS * 4 {
            return Ok(self.brute(p, p, dims));
        }
        if dims.len() == 1 {
            // sorted by the only coordinate: the j-th smallest is the maximum of 2j + 1
            // ordered pairs (itself and j smaller ones, both orders)
            let k = dims[0];
            let mut s = Sum::default();
            for (j, it) in p.iter().enumerate() {
                s.add(self.g(k, it.idx) * (2 * j + 1) as f64);
            }
            return Ok(s);
        }
        let k = dims[0];
        let (lo, hi) = self.split(p, &[], k).0;
        let hi_w: Vec<Item> = hi
            .iter()
            .map(|it| Item {
                idx: it.idx,
                w: self.g(k, it.idx),
            })
            .collect();
        let par = p.len() >= PAR_MIN;
        let (a, (b, c)) = join(
            par,
            || self.mono(&lo, dims),
            || {
                join(
                    par,
                    || self.mono(&hi, dims),
                    || self.bi(&lo, &hi_w, &dims[1..]),
                )
            },
        );
        let mut s = a?.merge(b?);
        let c = c?;
        s = s.merge(c).merge(c);
        Ok(s)
    }

    /// Σ_{a∈A} Σ_{b∈B} w_a w_b Πₖ (1 − max(x_ak, x_bk)), A and B disjoint.
    fn bi(&self, a: &[Item], b: &[Item], dims: &[usize]) -> Result<Sum> {
        if a.is_empty() || b.is_empty() {
            return Ok(Sum::default());
        }
        if dims.is_empty() {
            let sa: Sum = a.iter().map(|x| x.w).sum();
            let sb: Sum = b.iter().map(|x| x.w).sum();
            let mut s = Sum::default();
            s.add(sa.value() * sb.value());
            return Ok(s);
        }
        if a.len() * b.len() <= BRUTE_PAIRS {
            return Ok(self.brute(a, b, dims));
        }
        if dims.len() == 1 {
            return Ok(self.sweep(a, b, dims[0]));
        }
        if a.len() + b.len() >= 4096 {
            self.cancel.check()?;
        }
        let k = dims[0];
        let ((al, au), (bl, bu)) = self.split(a, b, k);
        let weigh = |v: &[Item]| -> Vec<Item> {
            v.iter()
                .map(|it| Item {
                    idx: it.idx,
                    w: it.w * self.g(k, it.idx),
                })
                .collect()
        };
        let bu_w = weigh(&bu);
        let au_w = weigh(&au);
        let rest = &dims[1..];
        let par = a.len() + b.len() >= PAR_MIN;
        let ((s1, s2), (s3, s4)) = join(
            par,
            || join(par, || self.bi(&al, &bl, dims), || self.bi(&au, &bu, dims)),
            || {
                join(
                    par,
                    || self.bi(&al, &bu_w, rest),
                    || self.bi(&au_w, &bl, rest),
                )
            },
        );
        Ok(s1?.merge(s2?).merge(s3?).merge(s4?))
    }

    /// Splits A ∪ B at the median of coordinate k into lower and upper parts of each, keeping
    /// the order of the lists.
    #[allow(clippy::type_complexity)]
    fn split(
        &self,
        a: &[Item],
        b: &[Item],
        k: usize,
    ) -> ((Vec<Item>, Vec<Item>), (Vec<Item>, Vec<Item>)) {
        let col = &self.cols[k];
        let mut keys: Vec<(f64, u32)> = a.iter().chain(b).map(|it| key(col, it.idx)).collect();
        let mid = keys.len() / 2;
        let (_, pivot, _) =
            keys.select_nth_unstable_by(mid, |x, y| x.partial_cmp(y).expect("finite"));
        let pivot = *pivot;
        let part = |v: &[Item]| -> (Vec<Item>, Vec<Item>) {
            v.iter().partition(|it| key(col, it.idx) < pivot)
        };
        (part(a), part(b))
    }

    /// One coordinate left, both lists sorted by it: each element pairs with the elements of
    /// the other list below it, for which it is the maximum.
    fn sweep(&self, a: &[Item], b: &[Item], k: usize) -> Sum {
        let col = &self.cols[k];
        let (mut i, mut j) = (0, 0);
        let (mut wa, mut wb) = (Sum::default(), Sum::default());
        let mut s = Sum::default();
        while i < a.len() || j < b.len() {
            let take_a = j == b.len() || (i < a.len() && key(col, a[i].idx) < key(col, b[j].idx));
            if take_a {
                s.add(a[i].w * (1.0 - col[a[i].idx as usize]) * wb.value());
                wa.add(a[i].w);
                i += 1;
            } else {
                s.add(b[j].w * (1.0 - col[b[j].idx as usize]) * wa.value());
                wb.add(b[j].w);
                j += 1;
            }
        }
        s
    }

    fn brute(&self, a: &[Item], b: &[Item], dims: &[usize]) -> Sum {
        let mut s = Sum::default();
        for x in a {
            for y in b {
                let mut p = x.w * y.w;
                for &k in dims {
                    p *= 1.0 - self.cols[k][x.idx as usize].max(self.cols[k][y.idx as usize]);
                }
                s.add(p);
            }
        }
        s
    }
}

pub(super) fn join<A: Send, B: Send>(
    par: bool,
    a: impl FnOnce() -> A + Send,
    b: impl FnOnce() -> B + Send,
) -> (A, B) {
    if par {
        rayon::join(a, b)
    } else {
        (a(), b())
    }
}
