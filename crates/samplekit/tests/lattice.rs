//! Lattice rules and the lattice sequence against theory, their own construction and Sobol'.

use samplekit::cancel::NEVER;
use samplekit::metrics::convergence::{convergence, Convergence};
use samplekit::metrics::integrands::Integrand;
use samplekit::points::lattice::{cbc, sequence};
use samplekit::points::GenerateRequest;
use samplekit::Value;

fn weights(d: usize) -> Vec<f64> {
    (1..=d).map(|j| 1.0 / (j * j) as f64).collect()
}

fn study(
    pattern: &str,
    d: usize,
    opts: &[(&str, Value)],
    f: &str,
    log2: (u32, u32),
    k: usize,
) -> Convergence {
    let mut req = GenerateRequest::new(pattern, 1, d);
    for (key, v) in opts {
        req.options.set(key, v.clone());
    }
    convergence(&req, &Integrand::new(f, d).unwrap(), log2, k, 77, &NEVER).unwrap()
}

#[test]
fn the_table_is_what_the_embedded_cbc_builds() {
    let d = 8;
    let (rule, levels) = cbc::embedded(sequence::M, sequence::K_MIN, d, &weights(d), 2).unwrap();
    let table: Vec<u64> = sequence::GENERATOR[..d].iter().map(|&z| z as u64).collect();
    assert_eq!(rule.z, table);
    // every level's error is the definition's, for the prefix 2^k with z mod 2^k
    for (k, &e) in (sequence::K_MIN..=12).zip(levels[d - 1].iter()) {
        let nk = 1u64 << k;
        let zk: Vec<u64> = table.iter().map(|z| z % nk).collect();
        let direct = cbc::worst_case_error2(nk, &zk, &weights(d), 2);
        assert!(
            (direct - e).abs() <= 1e-9 * direct + 1e-14,
            "k = {k}: {direct} vs {e}"
        );
    }
    // odd (a unit mod every 2^k), canonical, and no component repeated
    let all: std::collections::HashSet<u32> = sequence::GENERATOR.iter().copied().collect();
    assert_eq!(all.len(), sequence::GENERATOR.len());
    assert!(sequence::GENERATOR
        .iter()
        .all(|&z| z % 2 == 1 && z < 1 << 19));
}

#[test]
fn embedded_prefixes_are_close_to_their_own_cbc() {
    // each prefix 2^k of the sequence has a worst-case error within 1.5x of the plain fast CBC
    // for that n (Cools, Kuo & Nuyens report such small factors for embedded rules)
    let d = 16;
    let table: Vec<u64> = sequence::GENERATOR[..d].iter().map(|&z| z as u64).collect();
    for k in [6u32, 8, 10, 12, 14] {
        let nk = 1u64 << k;
        let zk: Vec<u64> = table.iter().map(|z| z % nk).collect();
        let seq = cbc::worst_case_error2(nk, &zk, &weights(d), 2);
        let own = cbc::cbc(nk, d, &weights(d), 2).unwrap().e2[d - 1];
        assert!(seq <= 1.5 * 1.5 * own, "k = {k}: {seq} vs {own}");
    }
}

#[test]
fn shifted_lattice_sequence_converges_fast_on_periodic_functions() {
    // f = Π(1 + γⱼ 2π² B₂(xⱼ)) has Fourier coefficients γ/h², so the shift-averaged squared
    // error is the α = 4 figure of merit with weights γ², O(n^(−4+ε)): RMSE slope near −2 (with
    // log factors at d = 8). 16 shifts give log₂ RMSE a standard error near 0.2·log₂e per n,
    // about 0.1 on a slope over 9 sizes, so −1.4 leaves a wide margin.
    let r = study("lattice", 8, &[], "korobov", (8, 16), 16);
    assert!(r.slope <= -1.4, "slope {} ± {}", r.slope, r.slope_se);
}

#[test]
fn the_bakers_transform_speeds_up_non_periodic_integrands() {
    // Genz's Gaussian (off-centre, so its periodisation jumps at the faces): a shifted lattice
    // converges at about O(n⁻¹); tent-transformed at about O(n⁻²) (Hickernell 2002; Dick, Nuyens
    // & Pillichshammer 2014), reached over n = 2^8 … 2^16 in d = 2 and 4 (measured −1.9 and
    // −1.5; at d = 8, where the integrand is isotropic, about −1.2: pre-asymptotic, as Owen-
    // scrambled Sobol' is at −1.2 there against its −1.5). Standard errors of the slopes are
    // 0.05–0.18.
    for d in [2usize, 4] {
        let plain = study("lattice", d, &[], "genz-gaussian", (8, 16), 16);
        let baked = study(
            "lattice",
            d,
            &[("baker", Value::Bool(true))],
            "genz-gaussian",
            (8, 16),
            16,
        );
        assert!(
            baked.slope <= -1.4,
            "d = {d}: baker slope {} ± {}",
            baked.slope,
            baked.slope_se
        );
        assert!(
            (-1.25..=-0.75).contains(&plain.slope),
            "d = {d}: plain slope {} ± {}",
            plain.slope,
            plain.slope_se
        );
        assert!(baked.rmse.last() < plain.rmse.last());
    }
}

#[test]
fn the_lattice_sequence_beats_scrambled_sobol_on_the_korobov_integrand() {
    for d in (2..=32).step_by(3).chain([32]) {
        let lat = study("lattice", d, &[], "korobov", (12, 12), 32);
        let sob = study("sobol", d, &[], "korobov", (12, 12), 32);
        assert!(
            lat.rmse[0] <= sob.rmse[0],
            "d = {d}: lattice {} vs sobol {}",
            lat.rmse[0],
            sob.rmse[0]
        );
    }
}

#[test]
fn korobov_search_is_not_degenerate() {
    // n = 4096, d = 8: the old sampled search returned a = 3, a vector of small multipliers
    // whose points lie on a few hyperplanes; the exhaustive search is within a small factor of
    // CBC
    let w = weights(8);
    let kor = cbc::korobov(4096, 8, &w, 2).unwrap();
    let c = cbc::cbc(4096, 8, &w, 2).unwrap();
    assert_ne!(kor.z[1], 3);
    assert!(
        kor.e2[7] < 2.0 * c.e2[7],
        "korobov {} vs cbc {}",
        kor.e2[7],
        c.e2[7]
    );
    let bad = cbc::worst_case_error2(4096, &cbc::korobov_vector(3, 4096, 8), &w, 2);
    assert!(bad > 10.0 * kor.e2[7]);
}

/// The tabulated sequence accepts its own figure of merit stated explicitly (the listed
/// defaults) and refuses any other, pointing to cbc.
#[test]
fn the_sequence_refuses_other_weights() {
    for (key, value) in [
        ("weight_decay", Value::Float(3.0)),
        ("alpha", Value::Int(4)),
        ("weights", Value::FloatList(vec![1.0, 0.5])),
    ] {
        let mut o = samplekit::Options::new();
        o.set(key, value);
        let req = GenerateRequest::new("lattice", 64, 2).options(o);
        let e = samplekit::generate(&req).unwrap_err().to_string();
        assert!(e.contains(key) && e.contains("construction = cbc"), "{e}");
    }
}
