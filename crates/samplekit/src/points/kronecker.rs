//! Kronecker sequence with Roberts' R_d generator (Roberts 2018, "The unreasonable
//! effectiveness of quasirandom sequences"): xⱼ(i) = frac(sⱼ + i·αⱼ), αⱼ = φ_d^-(j+1), where
//! φ_d is the positive root of x^(d+1) = x + 1 (φ₁ = golden ratio, φ₂ = plastic number).
//!
//! Computed in 64-bit fixed point: αⱼ and the shift are rounded once to multiples of 2^-64 and
//! i·αⱼ is taken modulo 2^64 exactly, so no precision is lost for large i (floating-point
//! `i * alpha % 1` loses log₂ i bits). `shift = true` (default) draws sⱼ from the seed
//! (Cranley–Patterson rotation); false uses sⱼ = 0. Cost: one multiply per coordinate.

use super::{allocate, count, fill_rows, GenerateRequest, PointSet};
use crate::error::Result;
use crate::math::hash::hash3;

/// φ_d, the positive root of x^(d+1) = x + 1, by Newton's method.
pub fn phi(d: usize) -> f64 {
    let e = d as f64 + 1.0;
    let mut x = 2.0f64;
    for _ in 0..200 {
        let f = x.powf(e) - x - 1.0;
        let df = e * x.powf(e - 1.0) - 1.0;
        let next = x - f / df;
        if (next - x).abs() < 1e-17 {
            break;
        }
        x = next;
    }
    x
}

/// The generator αⱼ = φ_d^-(j+1) as 64-bit fixed-point fractions, j < d.
pub fn alphas(d: usize) -> Vec<u64> {
    let g = phi(d);
    (0..d)
        .map(|j| (g.powi(-(j as i32 + 1)).fract() * 18_446_744_073_709_551_616.0) as u64)
        .collect()
}

pub(crate) fn run(req: &GenerateRequest, _: &crate::cancel::Cancel) -> Result<PointSet> {
    count(req.n)?;
    let a = alphas(req.d);
    let shift = req.opts()?.bool("shift")?;
    let s: Vec<u64> = (0..req.d as u64)
        .map(|j| {
            if shift {
                hash3(req.seed, j, 0x6b72_6f6e)
            } else {
                0
            }
        })
        .collect();
    let mut data = allocate(req.n, req.d, req.memory_limit)?;
    fill_rows(&mut data, req.d, req.start, |i, j| {
        super::sobol::to_f64(s[j].wrapping_add(i.wrapping_mul(a[j])))
    });
    Ok(PointSet {
        n: req.n as usize,
        d: req.d,
        data,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    #[test]
    fn phi_is_the_root() {
        assert!((phi(1) - (1.0 + 5f64.sqrt()) / 2.0).abs() < 1e-15);
        assert!((phi(2) - 1.324_717_957_244_746).abs() < 1e-15);
        for d in 1..20 {
            let x = phi(d);
            assert!((x.powi(d as i32 + 1) - x - 1.0).abs() < 1e-12);
        }
    }
}
