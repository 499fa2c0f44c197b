//! Upper bounds on D* by bracketing (Thiemard 2001, "An algorithm to compute bounds for the
//! star discrepancy"; Gnewuch 2008 on δ-covers and bracketing numbers), refined only where the
//! bound is not yet good enough: a branch and bound over brackets.
//!
//! A *bracket* is a pair of corners a ≤ b; it stands for every anchored box [0, t) or [0, t]
//! with a ≤ t ≤ b. Inside it the open side vol(t) − #open(t)/n is at most
//! vol(b) − #open(a)/n and the closed side #closed(t)/n − vol(t) at most #closed(b)/n − vol(a)
//! (volumes and counts grow with t), so the larger of the two, U, bounds every box of the
//! bracket. Its four corner boxes (open and closed at a and at b) are real boxes whose largest
//! value L is a lower bound; U − L is at most the volume gap vol(b) − vol(a), and at most the
//! bracket's points between the corners over n on each side. Brackets that tile the cube of
//! corners give D* ≤ max U and D* ≥ max L.
//!
//! The cube [0, 1]ᵈ is one bracket; a bracket is split in two along the coordinate k with the
//! largest ratio bₖ/aₖ (a zero aₖ first) at the geometric mean √(aₖbₖ) (bₖ/2 when aₖ = 0;
//! cutting where both halves' volume gaps are equal puts the cut next to bₖ when a is small in
//! the other coordinates, and took thousands of cuts to shrink a gap in 8D), until it is
//! *settled*: U ≤ T (it cannot hold the maximum above the round's threshold T) or U − L ≤ ε
//! (its bound is within ε of a box it holds). A round with tolerance ε and T = L₀ + ε (L₀ the best lower bound known before it,
//! threshold accepting's and the earlier rounds') leaves every settled bracket with
//! U ≤ L + ε, so it ends with upper − lower ≤ ε. Only brackets that could hold a larger value
//! are refined, which is why far fewer are needed than in a δ-cover of the whole cube: the
//! bracketing numbers of δ-covers grow like (e/δ)ᵈ (Gnewuch 2008).
//!
//! Each bracket keeps the list of its points that are in [0, b] but not in [0, a) — the only
//! ones whose membership its boxes can change — and its halves filter that list, so a bracket
//! costs time in proportion to the points near its boundary. The walk is depth first (memory:
//! one list per level of the current path), the first levels in parallel by `rayon::join`.
//!
//! Rounds run with ε = 0.5, 0.25, ... down to the tolerance asked. A round is kept only when
//! it finishes within the work budget (`max_seconds` turned into estimated nanoseconds of one
//! core by the calibrated cost of a bracket; the first round may take half a second even when
//! the budget is smaller, so that the upper bound is below 1), so every kept round, and the
//! result, is the same on any number of threads and any machine load; the work of a round cut
//! short is lost. Upper is 1 only when even the first round does not fit.

use super::{Best, Points};
use crate::cancel::Cancel;
use crate::error::Result;
use std::sync::atomic::{AtomicU64, Ordering};

/// Estimated nanoseconds of one core per bracket, and per point and coordinate of its list
/// (20–30% above the time measured with `samplekit-bench`'s `star_bounds` example:
/// `docs/estimates.md`).
const NS_PER_BRACKET: f64 = 60.0;
const NS_PER_COORDINATE: f64 = 6.0;

/// The least budget of the first round (ε = 0.5): half a second of one core, estimated.
const FIRST_ROUND_NS: f64 = 5e8;

/// Levels of the walk below which the two halves run in parallel (2¹⁰ tasks at most).
const PARALLEL_LEVELS: usize = 10;

/// Work is added to the shared budget in steps of this many nanoseconds.
const FLUSH_NS: u64 = 1 << 20;

/// What the rounds established.
pub(super) struct Bracketing {
    /// The best box found (the seed's or a bracket corner's).
    pub best: Best,
    /// An upper bound on D*.
    pub upper: f64,
    /// Whether upper − lower reached the tolerance asked.
    pub met: bool,
}

/// The rounds of bracketing down to `target` (0: as far as the budget goes) within `budget_ns`
/// estimated nanoseconds of one core, starting from the lower bound `seed`.
pub(super) fn bracketing(
    points: &Points,
    target: f64,
    seed: Best,
    budget_ns: f64,
    cancel: &Cancel,
) -> Result<Bracketing> {
    let mut out = Bracketing {
        best: seed,
        upper: 1.0,
        met: false,
    };
    // rounds ε = target·2^j, largest first, from the first at most 0.5
    let floor = target.max(1e-6);
    let mut eps = floor;
    while eps * 2.0 <= 0.5 {
        eps *= 2.0;
    }
    // the first round may overrun a small budget, so that the upper bound says something
    let mut left = most_ns(budget_ns) as u64;
    let mut first = true;
    loop {
        let lower = out.best.value.max(0.0);
        // the threshold rounded down, so that a bracket at or below it is within ε of lower
        let mut t = lower + eps;
        while t - lower > eps {
            t = t.next_down();
        }
        let round = Round {
            x: points.data(),
            d: points.d(),
            n: points.n() as f64,
            t,
            eps,
            budget: left,
            spent: AtomicU64::new(0),
            cancel,
        };
        let r = round.run()?;
        let Some((found, spent)) = r else {
            break;
        };
        left = if first {
            (budget_ns.max(0.0) as u64).saturating_sub(spent)
        } else {
            left - spent
        };
        first = false;
        out.upper = out.upper.min(found.upper.max(lower));
        out.best.offer(
            found.best.value,
            || found.best.corner.clone(),
            found.best.closed,
        );
        out.upper = out.upper.max(out.best.value);
        let gap = out.upper - out.best.value;
        if gap <= target {
            out.met = true;
            break;
        }
        if eps <= floor {
            break;
        }
        eps = (eps / 2.0).min(gap / 2.0).max(floor);
    }
    Ok(out)
}

/// The most estimated nanoseconds the rounds take with a budget of `budget_ns`.
pub(super) fn most_ns(budget_ns: f64) -> f64 {
    budget_ns.max(FIRST_ROUND_NS)
}

/// Estimated bytes of the walk for n points: per thread, the point lists (4-byte ids and 1-byte
/// tags) of one path, whose lower halves add up to a few n (measured in
/// `tests/metric_memory.rs`), with room for the vectors' doubling.
pub(super) fn memory_bytes(n: usize, d: usize, threads: usize) -> f64 {
    threads as f64 * (5.0 * n as f64 * (6.0 + 2.0 * d as f64) + 8192.0)
}

/// One round: its threshold, tolerance and share of the budget.
struct Round<'a> {
    /// The points, row by row.
    x: &'a [f64],
    d: usize,
    n: f64,
    t: f64,
    eps: f64,
    budget: u64,
    spent: AtomicU64,
    cancel: &'a Cancel,
}

/// What a part of the walk found.
struct Found {
    upper: f64,
    best: Best,
    /// Estimated nanoseconds not yet added to the shared count.
    pending: u64,
}

impl Found {
    fn new() -> Self {
        Found {
            upper: f64::NEG_INFINITY,
            best: Best::default(),
            pending: 0,
        }
    }

    /// Takes in what a later part of the walk found (ties keep the earlier box).
    fn absorb(&mut self, other: Found) {
        self.upper = self.upper.max(other.upper);
        self.best
            .offer(other.best.value, || other.best.corner, other.best.closed);
        self.pending += other.pending;
    }
}

/// Why a walk stopped early.
enum Stop {
    Budget,
    Cancelled(crate::error::Error),
}

/// A bracket's point lists, each after its parent's: the point ids and, once the bracket is
/// scanned, per point the one coordinate j with xⱼ ≥ aⱼ (`MANY` when there are more).
#[derive(Default)]
struct Lists {
    ids: Vec<u32>,
    tag: Vec<u8>,
}

const MANY: u8 = u8::MAX;

impl Lists {
    fn len(&self) -> usize {
        self.ids.len()
    }

    fn push(&mut self, id: u32) {
        self.ids.push(id);
        self.tag.push(MANY);
    }

    fn truncate(&mut self, len: usize) {
        self.ids.truncate(len);
        self.tag.truncate(len);
    }

    fn split_off(&mut self, at: usize) -> Lists {
        Lists {
            ids: self.ids.split_off(at),
            tag: self.tag.split_off(at),
        }
    }
}

impl Round<'_> {
    /// The round's brackets, or None when it needs more than its budget.
    fn run(&self) -> Result<Option<(Found, u64)>> {
        macro_rules! walk {
            ($($d:literal)*) => {
                match self.d {
                    $($d => self.walk::<$d>(),)*
                    _ => self.walk::<0>(),
                }
            };
        }
        let mut found = Found::new();
        match walk!(1 2 3 4 5 6 7 8 9 10 11 12) {
            Ok(f) => found.absorb(f),
            Err(Stop::Budget) => return Ok(None),
            Err(Stop::Cancelled(e)) => return Err(e),
        }
        let spent = self.spent.load(Ordering::Relaxed) + found.pending;
        // kept only if the whole round fits: the same answer however the work was scheduled
        Ok((spent <= self.budget).then_some((found, spent)))
    }

    /// The walk from the whole cube, with D coordinates (0: `self.d`, not known at compile
    /// time).
    fn walk<const D: usize>(&self) -> std::result::Result<Found, Stop> {
        let d = self.d;
        let (mut a, mut b) = (vec![0.0; d], vec![1.0; d]);
        let mut lists = Lists::default();
        for i in 0..(self.x.len() / d) as u32 {
            lists.push(i);
        }
        let mut found = Found::new();
        self.visit::<D>(&mut a, &mut b, 0, &mut lists, 0, 0, &mut found)?;
        Ok(found)
    }

    #[inline(always)]
    fn dims<const D: usize>(&self) -> usize {
        if D == 0 {
            self.d
        } else {
            D
        }
    }

    #[inline(always)]
    fn row<const D: usize>(&self, i: u32) -> &[f64] {
        let d = self.dims::<D>();
        &self.x[i as usize * d..][..d]
    }

    /// Counts the work of one bracket; stops the walk past the budget or on cancellation.
    fn charge(&self, list: usize, found: &mut Found) -> std::result::Result<(), Stop> {
        found.pending += (NS_PER_BRACKET + NS_PER_COORDINATE * (list * self.d) as f64) as u64;
        if found.pending >= FLUSH_NS {
            let total = self.spent.fetch_add(found.pending, Ordering::Relaxed) + found.pending;
            found.pending = 0;
            if total > self.budget {
                return Err(Stop::Budget);
            }
            self.cancel.check().map_err(Stop::Cancelled)?;
        }
        Ok(())
    }

    /// The bracket [a, b] whose list (points in [0, b] not in [0, a)) is `lists[start..]`,
    /// with `base` points in [0, a): its bounds, then its halves until it is settled.
    #[allow(clippy::too_many_arguments)]
    fn visit<const D: usize>(
        &self,
        a: &mut [f64],
        b: &mut [f64],
        base: usize,
        lists: &mut Lists,
        start: usize,
        level: usize,
        found: &mut Found,
    ) -> std::result::Result<(), Stop> {
        let end = lists.len();
        let va: f64 = a.iter().product();
        let vb: f64 = b.iter().product();
        let n = self.n;
        let open_a = base as f64 / n;
        let closed_b = (base + end - start) as f64 / n;
        let u = (vb - open_a).max(closed_b - va);
        if u <= self.t {
            // settled by its volumes and counts alone
            found.upper = found.upper.max(u);
            return self.charge(0, found);
        }
        self.charge(end - start, found)?;
        let l = self.corners::<D>(a, b, va, vb, base, lists, start, &mut found.best);
        let cut = if u - l <= self.eps { None } else { split(a, b) };
        let Some((k, s)) = cut else {
            found.upper = found.upper.max(u);
            return Ok(());
        };
        if level < PARALLEL_LEVELS {
            // each half its own lists, the two walked in parallel
            self.lower_half::<D>(lists, start, end, k, s);
            let mut low_lists = lists.split_off(end);
            let moved = self.upper_half::<D>(lists, start, k, s);
            let mut high_lists = lists.split_off(start);
            let (mut la, mut lb) = (a.to_vec(), b.to_vec());
            lb[k] = s;
            let (mut ha, mut hb) = (a.to_vec(), b.to_vec());
            ha[k] = s;
            let (mut low, mut high) = (Found::new(), Found::new());
            let (r1, r2) = rayon::join(
                || {
                    self.visit::<D>(
                        &mut la,
                        &mut lb,
                        base,
                        &mut low_lists,
                        0,
                        level + 1,
                        &mut low,
                    )
                },
                || {
                    let hb = &mut hb;
                    self.visit::<D>(
                        &mut ha,
                        hb,
                        base + moved,
                        &mut high_lists,
                        0,
                        level + 1,
                        &mut high,
                    )
                },
            );
            r1?;
            r2?;
            found.absorb(low);
            found.absorb(high);
            return Ok(());
        }
        // each half's lists after this bracket's, one half at a time
        self.lower_half::<D>(lists, start, end, k, s);
        let old = b[k];
        b[k] = s;
        let r = self.visit::<D>(a, b, base, lists, end, level + 1, found);
        b[k] = old;
        r?;
        lists.truncate(end);
        // the upper half's list replaces this bracket's, which is no longer needed
        let moved = self.upper_half::<D>(lists, start, k, s);
        let old = a[k];
        a[k] = s;
        let r = self.visit::<D>(a, b, base + moved, lists, start, level + 1, found);
        a[k] = old;
        r
    }

    /// The largest value of the bracket's four corner boxes (open and closed at a and at b),
    /// each offered to `best` and formed as [`super::local_discrepancy`] forms it; tags the
    /// points of the list.
    #[allow(clippy::too_many_arguments)]
    fn corners<const D: usize>(
        &self,
        a: &[f64],
        b: &[f64],
        va: f64,
        vb: f64,
        base: usize,
        lists: &mut Lists,
        start: usize,
        best: &mut Best,
    ) -> f64 {
        let d = self.dims::<D>();
        let (a, b) = (&a[..d], &b[..d]);
        let (mut open_b, mut closed_a) = (0usize, 0usize);
        let end = lists.len();
        for i in start..end {
            let row = self.row::<D>(lists.ids[i]);
            let (mut below_b, mut within_a) = (true, true);
            let (mut over, mut at) = (0u32, 0usize);
            for j in 0..d {
                below_b &= row[j] < b[j];
                within_a &= row[j] <= a[j];
                let o = row[j] >= a[j];
                over += o as u32;
                at = if o { j } else { at };
            }
            lists.tag[i] = if over == 1 { at as u8 } else { MANY };
            open_b += below_b as usize;
            closed_a += within_a as usize;
        }
        let n = self.n;
        let corners = [
            (vb - (base + open_b) as f64 / n, b, false),
            (va - base as f64 / n, a, false),
            ((base + end - start) as f64 / n - vb, b, true),
            ((base + closed_a) as f64 / n - va, a, true),
        ];
        let mut l = f64::NEG_INFINITY;
        for (v, t, closed) in corners {
            best.offer(v, || t.to_vec(), closed);
            l = l.max(v);
        }
        l
    }

    /// Appends the list of the lower half [a, b with bₖ = s]: the points of
    /// `lists[start..end]` with xₖ ≤ s.
    fn lower_half<const D: usize>(
        &self,
        lists: &mut Lists,
        start: usize,
        end: usize,
        k: usize,
        s: f64,
    ) {
        // written without a branch: every point stored, the next slot taken only if it is in
        lists.ids.resize(2 * end - start, 0);
        let mut w = end;
        for i in start..end {
            let q = lists.ids[i];
            lists.ids[w] = q;
            w += (self.row::<D>(q)[k] <= s) as usize;
        }
        lists.ids.truncate(w);
        lists.tag.resize(w, MANY);
    }

    /// Whether point `q`, tagged `tag`, is inside [0, a with aₖ = s): below a in every
    /// coordinate but k (by its tag) and below s in k.
    #[inline(always)]
    fn joins_base<const D: usize>(&self, q: u32, tag: u8, k: usize, s: f64) -> bool {
        (tag == k as u8) & (self.row::<D>(q)[k] < s)
    }

    /// The list of the upper half [a with aₖ = s, b] in place of the bracket's list
    /// `lists[start..]`: the points not inside [0, a with aₖ = s); returns how many are inside
    /// (they join the half's base count).
    fn upper_half<const D: usize>(
        &self,
        lists: &mut Lists,
        start: usize,
        k: usize,
        s: f64,
    ) -> usize {
        let end = lists.len();
        let mut keep = start;
        for i in start..end {
            let (q, tag) = (lists.ids[i], lists.tag[i]);
            lists.ids[keep] = q;
            keep += !self.joins_base::<D>(q, tag, k, s) as usize;
        }
        lists.truncate(keep);
        end - keep
    }
}

/// Where to cut [a, b]: the coordinate k with the largest bₖ/aₖ (a zero aₖ first, the largest
/// bₖ among them) at the geometric mean √(aₖbₖ) (bₖ/2 when aₖ = 0), or None when the bracket
/// cannot be cut (s not strictly between aₖ and bₖ).
fn split(a: &[f64], b: &[f64]) -> Option<(usize, f64)> {
    let d = a.len();
    let mut k = 0;
    for j in 1..d {
        let better = match (a[j] == 0.0, a[k] == 0.0) {
            (true, true) => b[j] > b[k],
            (true, false) => true,
            (false, true) => false,
            (false, false) => b[j] * a[k] > b[k] * a[j],
        };
        if better {
            k = j;
        }
    }
    let s = if a[k] == 0.0 {
        0.5 * b[k]
    } else {
        (a[k] * b[k]).sqrt()
    };
    (s > a[k] && s < b[k]).then_some((k, s))
}
