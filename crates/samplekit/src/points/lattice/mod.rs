//! Rank-1 lattice rules and lattice sequences (Korobov 1959; Sloan & Joe 1994, "Lattice
//! Methods for Multiple Integration"): xⱼ(i) = frac(i·zⱼ/n + Δⱼ).
//!
//! **The default is an extensible lattice sequence** (Hickernell, Hong, L'Ecuyer & Lemieux
//! 2000, "Extensible lattice sequences for quasi-Monte Carlo quadrature"): point i is
//! xⱼ(i) = frac(φ₂(i)·zⱼ + Δⱼ), φ₂ the base-2 radical inverse, so for every k the first 2^k
//! points are the 2^k-point lattice with generating vector z mod 2^k, and `random(n)` can be
//! called again and again as with Sobol'. The vector z ([`sequence::GENERATOR`], 1024
//! components) was built by this crate's embedded fast CBC ([`cbc::embedded`]) for
//! n = 2^20, levels 2^4 … 2^20, product weights γⱼ = j⁻² (j = 1, 2, …) and α = 2; the examples
//! program `lattice_table` rebuilds it and a test checks its first components. Point indices
//! go up to 2^32 (φ₂ in 32 bits); past 2^20 every prefix 2^k is still a lattice, but z was not
//! optimised for those sizes.
//!
//! **Rules for one n** (`construction`):
//! - `cbc`: the fast component-by-component construction for this n (prime or a power of two,
//!   O(d n log n); other n by the naive O(d n²) search up to a work limit), for the weights
//!   (`weights`, default γⱼ = j^−`weight_decay`, decay 2) and smoothness `alpha` ∈ {2, 4, 6};
//! - `korobov`: z = (1, a, a², …) mod n with the multiplier a minimising the same figure of
//!   merit over every unit a (exhaustive, O(n² d), up to a work limit);
//! - `fibonacci`: d = 2 and n a Fibonacci number F_k: z = (1, F_(k−1));
//! - `generator = [z₁, …]`: the given vector.
//!
//! **Randomisation**: a Cranley–Patterson shift Δ from the seed (`shift = true`, default) or 0;
//! `replications = R` returns R·n rows, replication r (rows r·n …) shifted by its own Δ, for
//! error estimates from independent replications; `baker = true` then applies the baker's
//! (tent) transform x ↦ 1 − |2x − 1| to every coordinate (Hickernell 2002, "Obtaining
//! O(N^−2+ε) convergence for lattice quadrature rules"), which makes shifted lattices
//! integrate smooth non-periodic functions at about O(n⁻²) instead of O(n⁻¹) in the RMSE.
//!
//! Cost: the sequence O(1) per value (a bit reversal and a 32-bit product); `cbc` as above;
//! the points of a rule O(1) per value.

pub mod cbc;
pub mod sequence;

use super::{count, generate_blocked, GenerateRequest, PointSet};
use crate::error::{Error, Result};
use crate::math::hash::uniform;

/// The largest n of a constructed rule (`cbc`, `korobov`): 2^26.
pub const MAX_RULE_N: u64 = 1 << 26;

/// The product weights of a request: `weights` (d of them) or γⱼ = j^−decay.
pub fn weights_of(req: &GenerateRequest) -> Result<Vec<f64>> {
    if let Some(w) = req.options.float_list("weights") {
        if w.len() != req.d {
            return Err(Error::invalid(
                "weights",
                format!("has {} entries, d = {}", w.len(), req.d),
            ));
        }
        if let Some(bad) = w.iter().find(|x| !(x.is_finite() && **x > 0.0)) {
            return Err(Error::range("weight", bad, "finite and > 0"));
        }
        return Ok(w.to_vec());
    }
    let decay = req.opts()?.float("weight_decay")?;
    if !(decay.is_finite() && (0.0..=16.0).contains(&decay)) {
        return Err(Error::range("weight_decay", decay, "0..=16"));
    }
    Ok((1..=req.d).map(|j| (j as f64).powf(-decay)).collect())
}

/// The Fibonacci numbers F_k with F_k = n, if n is one (n ≥ 3): returns F_(k−1).
fn fibonacci_predecessor(n: u64) -> Option<u64> {
    let (mut a, mut b) = (1u64, 2u64);
    while b < n {
        (a, b) = (b, a.checked_add(b)?);
    }
    (b == n && n >= 3).then_some(a)
}

/// The generating vector of a rule for this n (every construction but `sequence`).
fn rule_vector(req: &GenerateRequest, construction: &str) -> Result<Vec<u64>> {
    let (n, d) = (req.n, req.d);
    if let Some(g) = req.options.int_list("generator") {
        if g.len() != d {
            return Err(Error::invalid(
                "generator",
                format!("has {} entries, d = {d}", g.len()),
            ));
        }
        let top = n.max(2) - 1;
        if let Some(bad) = g.iter().find(|&&x| x < 1 || x as u64 > top) {
            return Err(Error::range(
                "generator entry",
                bad,
                format!("1..={top} (n = {n})"),
            ));
        }
        return Ok(g.iter().map(|&x| x as u64).collect());
    }
    if n > MAX_RULE_N {
        return Err(Error::range(
            "n",
            n,
            format!("1..={MAX_RULE_N} for construction = {construction} (the sequence takes up to 2^32)"),
        ));
    }
    let alpha = alpha_of(req)?;
    if n <= 1 {
        // no choice to make: the one point is the origin
        return Ok(vec![1; d]);
    }
    match construction {
        "fibonacci" => {
            let f = fibonacci_predecessor(n).filter(|_| d == 2).ok_or_else(|| {
                Error::invalid(
                    "construction",
                    format!(
                        "fibonacci needs d = 2 and n a Fibonacci number >= 3, got d = {d}, n = {n}"
                    ),
                )
            })?;
            Ok(vec![1, f])
        }
        "korobov" => Ok(cbc::korobov(n, d, &weights_of(req)?, alpha)?.z),
        _ => Ok(cbc::cbc(n, d, &weights_of(req)?, alpha)?.z),
    }
}

fn alpha_of(req: &GenerateRequest) -> Result<u32> {
    let a = req.opts()?.int("alpha")?;
    if !cbc::ALPHAS.iter().any(|&x| x as i64 == a) {
        return Err(Error::range("alpha", a, "2, 4 or 6"));
    }
    Ok(a as u32)
}

/// How a point's integer coordinate is turned into [0, 1).
#[derive(Clone, Copy)]
struct Map {
    shift: f64,
    baker: bool,
}

impl Map {
    #[inline(always)]
    fn apply(self, x: f64) -> f64 {
        let mut y = x + self.shift;
        if y >= 1.0 {
            y -= 1.0;
        }
        if self.baker {
            y = 1.0 - (2.0 * y - 1.0).abs();
        }
        y
    }
}

/// u / 2^32, exactly, through a signed conversion (which every x86-64 level has in its vector
/// units).
#[inline(always)]
fn u32_to_unit(u: u32) -> f64 {
    ((u ^ 0x8000_0000) as i32 as f64 + 2147483648.0) * (1.0 / 4294967296.0)
}

/// The lattice sequence's limits: its table's own figure of merit (the listed defaults) may
/// be stated, other weights not; d and start + n within the table.
fn check_sequence(req: &GenerateRequest, o: &crate::options::Resolved) -> Result<()> {
    let (n, d) = (req.n, req.d);
    // the table's own figure of merit (the listed defaults) may be stated; others not
    let differs = [
        ("weights", o.is_set("weights")),
        ("weight_decay", o.float("weight_decay")? != 2.0),
        ("alpha", o.int("alpha")? != 2),
    ];
    for (key, differs) in differs {
        if differs {
            return Err(Error::invalid(
                key,
                "the lattice sequence is tabulated for weights j^-2 and alpha = 2; use construction = cbc for other weights",
            ));
        }
    }
    if d > sequence::GENERATOR.len() {
        return Err(Error::range(
            "d",
            d,
            format!(
                "1..={} for the lattice sequence (construction = cbc goes further)",
                sequence::GENERATOR.len()
            ),
        ));
    }
    if req.start.saturating_add(n) > 1 << 32 {
        return Err(Error::range(
            "start + n",
            format!("{} + {n}", req.start),
            "at most 2^32 for the lattice sequence",
        ));
    }
    Ok(())
}

/// The per-replication, per-coordinate maps: a Cranley–Patterson shift (when `shift`) and the
/// baker's transform (when `baker`).
fn shift_maps(seed: u64, reps: u64, d: usize, shift: bool, baker: bool) -> Vec<Map> {
    (0..reps * d as u64)
        .map(|t| {
            let (r, j) = (t / d as u64, t % d as u64);
            let shift = if shift {
                uniform(seed, j | r << 32, 0x6c61_7474)
            } else {
                0.0
            };
            Map { shift, baker }
        })
        .collect()
}

pub(crate) fn run(req: &GenerateRequest, _: &crate::cancel::Cancel) -> Result<PointSet> {
    let (n, d) = (req.n, req.d);
    count(n)?;
    let o = req.opts()?;
    let explicit = req.options.int_list("generator").is_some();
    let construction = match (o.is_set("construction"), explicit) {
        (true, true) => {
            return Err(Error::invalid(
                "construction",
                "give either generator or construction, not both",
            ))
        }
        (false, true) => "given",
        (_, false) => o.choice("construction")?,
    };
    let reps = o.int("replications")?;
    if !(1..=1 << 20).contains(&reps) {
        return Err(Error::range("replications", reps, "1..=2^20"));
    }
    let reps = reps as u64;
    let shift = o.bool("shift")?;
    let baker = o.bool("baker")?;
    let sequence = construction == "sequence";
    if sequence {
        check_sequence(req, &o)?;
    } else if req.start > 0 {
        return Err(Error::invalid(
            "start",
            format!("construction = {construction} builds a rule for its n; only the sequence can be fast-forwarded"),
        ));
    }
    let rows = n
        .checked_mul(reps)
        .ok_or_else(|| Error::range("n * replications", n, "fits in memory"))?;
    super::check_output_size(rows, d, req.memory_limit)?;
    let z: Vec<u64> = if sequence {
        sequence::GENERATOR[..d].iter().map(|&x| x as u64).collect()
    } else {
        rule_vector(req, construction)?
    };
    let maps = shift_maps(req.seed, reps, d, shift, baker);
    let start = req.start;
    let nn = n.max(1);
    let data = generate_blocked(
        rows,
        d,
        req.memory_limit,
        0,
        16,
        |j| j,
        |&j, _, first, buf| {
            // rows first..first + buf.len(); row = r·n + (i − start)
            let mut row = first;
            let mut k = 0;
            while k < buf.len() {
                let (r, off) = (row / nn, row % nn);
                let run = ((nn - off) as usize).min(buf.len() - k);
                let map = maps[(r * d as u64) as usize + j];
                let out = &mut buf[k..k + run];
                if sequence {
                    let zj = z[j] as u32;
                    crate::simd::index_map(start + off, out, move |i| {
                        let u = (i as u32).reverse_bits().wrapping_mul(zj);
                        map.apply(u32_to_unit(u))
                    });
                } else {
                    let zj = z[j] % nn;
                    let mut v = ((off as u128 * zj as u128) % nn as u128) as u64;
                    let inv = 1.0 / nn as f64;
                    for x in out.iter_mut() {
                        *x = map.apply(v as f64 * inv);
                        v += zj;
                        if v >= nn {
                            v -= nn;
                        }
                    }
                }
                k += run;
                row += run as u64;
            }
        },
    )?;
    Ok(PointSet {
        n: rows as usize,
        d,
        data,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::options::Value;
    use crate::points::generate;

    fn gen(n: u64, d: usize, opts: &[(&str, Value)]) -> Result<PointSet> {
        let mut req = GenerateRequest::new("lattice", n, d).seed(5);
        for (k, v) in opts {
            req.options.set(k, v.clone());
        }
        generate(&req)
    }

    #[test]
    fn sequence_prefixes_are_lattices() {
        // unshifted, every prefix 2^k is closed under addition mod 1 and equals the rule with
        // z mod 2^k
        let d = 6;
        let all = gen(1 << 12, d, &[("shift", Value::Bool(false))]).unwrap();
        for k in [0u32, 1, 3, 7, 12] {
            let nk = 1u64 << k;
            let ints: std::collections::HashSet<Vec<u64>> = (0..nk as usize)
                .map(|i| all.row(i).iter().map(|&x| (x * nk as f64) as u64).collect())
                .collect();
            assert_eq!(ints.len() as u64, nk, "distinct points at k = {k}");
            for i in (0..nk as usize).step_by(7) {
                for l in (0..nk as usize).step_by(5) {
                    let sum: Vec<u64> = (0..d)
                        .map(|j| ((all.row(i)[j] + all.row(l)[j]) * nk as f64) as u64 % nk)
                        .collect();
                    assert!(ints.contains(&sum), "k = {k}: {i} + {l}");
                }
            }
            // every coordinate of the prefix lies on the grid 1/2^k
            for i in 0..nk as usize {
                for &x in all.row(i) {
                    assert_eq!(x, ((x * nk as f64) as u64) as f64 / nk as f64);
                }
            }
        }
        // points of the prefix equal {i z mod 2^k / 2^k} as sets
        let nk = 1u64 << 9;
        let z: Vec<u64> = sequence::GENERATOR[..d]
            .iter()
            .map(|&x| x as u64 % nk)
            .collect();
        let mut want: Vec<Vec<u64>> = (0..nk)
            .map(|i| z.iter().map(|&zj| i * zj % nk).collect())
            .collect();
        let mut got: Vec<Vec<u64>> = (0..nk as usize)
            .map(|i| all.row(i).iter().map(|&x| (x * nk as f64) as u64).collect())
            .collect();
        want.sort();
        got.sort();
        assert_eq!(got, want);
    }

    #[test]
    fn sequence_continues_with_start() {
        let whole = gen(3000, 5, &[]).unwrap();
        let mut req = GenerateRequest::new("lattice", 1000, 5).seed(5);
        req.start = 2000;
        let tail = generate(&req).unwrap();
        assert_eq!(&whole.data[2000 * 5..], &tail.data[..]);
    }

    #[test]
    fn replications_baker_and_shift() {
        let one = gen(64, 3, &[]).unwrap();
        let three = gen(64, 3, &[("replications", Value::Int(3))]).unwrap();
        assert_eq!(three.n, 192);
        assert_eq!(&three.data[..192], &one.data[..]);
        assert_ne!(&three.data[192..384], &one.data[..]);
        // each replication is the same lattice with another shift: the differences between
        // consecutive rows agree mod 1
        for r in 1..3 {
            for i in 0..63 {
                for j in 0..3 {
                    let a = one.data[(i + 1) * 3 + j] - one.data[i * 3 + j];
                    let b = three.data[(r * 64 + i + 1) * 3 + j] - three.data[(r * 64 + i) * 3 + j];
                    let diff = (a - b).rem_euclid(1.0);
                    assert!(!(1e-12..=1.0 - 1e-12).contains(&diff));
                }
            }
        }
        let baked = gen(64, 3, &[("baker", Value::Bool(true))]).unwrap();
        for (b, x) in baked.data.iter().zip(&one.data) {
            assert_eq!(*b, 1.0 - (2.0 * x - 1.0).abs());
        }
        let plain = gen(8, 2, &[("shift", Value::Bool(false))]).unwrap();
        assert_eq!(plain.row(0), &[0.0, 0.0]);
    }

    #[test]
    fn constructions_and_their_errors() {
        let fib = gen(
            89,
            2,
            &[
                ("construction", Value::Str("fibonacci".into())),
                ("shift", Value::Bool(false)),
            ],
        )
        .unwrap();
        assert_eq!(fib.row(1), &[1.0 / 89.0, 55.0 / 89.0]);
        assert!(gen(90, 2, &[("construction", Value::Str("fibonacci".into()))]).is_err());
        let c = gen(
            1021,
            4,
            &[
                ("construction", Value::Str("cbc".into())),
                ("shift", Value::Bool(false)),
            ],
        )
        .unwrap();
        let w: Vec<f64> = (1..=4).map(|j| 1.0 / (j * j) as f64).collect();
        let rule = cbc::cbc(1021, 4, &w, 2).unwrap();
        for j in 0..4 {
            assert_eq!(c.row(1)[j], rule.z[j] as f64 / 1021.0);
        }
        let bad = |opts: &[(&str, Value)]| gen(64, 2, opts).unwrap_err().to_string();
        assert!(bad(&[("generator", Value::IntList(vec![0, 3]))]).contains("1..=63"));
        assert!(
            bad(&[("weights", Value::FloatList(vec![1.0, 0.5]))]).contains("construction = cbc")
        );
        assert!(bad(&[
            ("construction", Value::Str("cbc".into())),
            ("alpha", Value::Int(3))
        ])
        .contains("alpha"));
        assert!(bad(&[
            ("construction", Value::Str("cbc".into())),
            ("weights", Value::FloatList(vec![1.0, -1.0]))
        ])
        .contains("weight"));
        for n in [0u64, 1] {
            let cbc = Value::Str("cbc".into());
            let set = gen(
                n,
                3,
                &[("construction", cbc), ("shift", Value::Bool(false))],
            )
            .unwrap();
            assert_eq!(set.data, vec![0.0; n as usize * 3]);
        }
        assert!(cbc::cbc(64, 3, &[1.0], 2)
            .unwrap_err()
            .to_string()
            .contains("d = 3"));
        assert!(cbc::cbc(0, 3, &[1.0; 3], 2).is_err());
        let mut req = GenerateRequest::new("lattice", 64, 2);
        req.options.set("construction", Value::Str("cbc".into()));
        req.start = 3;
        assert!(generate(&req)
            .unwrap_err()
            .to_string()
            .contains("fast-forwarded"));
    }
}
