//! Decodes the Joe–Kuo direction numbers (`data/new-joe-kuo-6.21201.gz`, the published text
//! file gzip-compressed) into a binary table that the crate embeds, so that nothing is
//! decompressed or parsed at run time (see `src/lowdiscrepancy/sobol_matrices.rs`).
//!
//! Layout, all little-endian u32: the number of dimensions D it describes (2 … D + 1), then D
//! records (s, a, start: the polynomial's degree, its middle coefficients and the index of
//! its first direction number m₁), then every dimension's m₁ … m_s one after the other.

use std::io::Read;

fn main() {
    let src = "data/new-joe-kuo-6.21201.gz";
    println!("cargo:rerun-if-changed={src}");
    println!("cargo:rerun-if-changed=build.rs");
    let gz = std::fs::read(src).unwrap_or_else(|e| panic!("cannot read {src}: {e}"));
    let mut text = String::new();
    flate2::read::GzDecoder::new(&gz[..])
        .read_to_string(&mut text)
        .unwrap_or_else(|e| panic!("{src} is not gzip-compressed text: {e}"));
    let (mut records, mut m) = (Vec::new(), Vec::new());
    // header line "d s a m_i", then one line per dimension from 2
    for (row, line) in text.lines().enumerate().skip(1) {
        let v: Vec<u32> = line
            .split_ascii_whitespace()
            .map(|t| {
                t.parse()
                    .unwrap_or_else(|e| panic!("{src} line {}: {t:?}: {e}", row + 1))
            })
            .collect();
        if v.is_empty() {
            continue;
        }
        let (d, s, a) = (v[0], v[1], v[2]);
        assert_eq!(
            d as usize,
            records.len() + 2,
            "{src} line {}: dimension",
            row + 1
        );
        assert_eq!(
            v.len(),
            3 + s as usize,
            "{src} line {}: s = {s} numbers",
            row + 1
        );
        records.push([s, a, m.len() as u32]);
        m.extend_from_slice(&v[3..]);
    }
    let mut out = Vec::with_capacity(4 * (1 + 3 * records.len() + m.len()));
    out.extend_from_slice(&(records.len() as u32).to_le_bytes());
    for x in records.iter().flatten().chain(&m) {
        out.extend_from_slice(&x.to_le_bytes());
    }
    let dest =
        std::path::Path::new(&std::env::var("OUT_DIR").expect("OUT_DIR")).join("joe_kuo.bin");
    std::fs::write(&dest, out).unwrap_or_else(|e| panic!("cannot write {}: {e}", dest.display()));
}
