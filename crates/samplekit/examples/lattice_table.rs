//! Rebuilds the generating vector of the default lattice sequence
//! (`src/points/lattice/sequence.rs`) with the embedded fast CBC: n = 2^20, levels 2^4 … 2^20,
//! product weights γⱼ = j⁻², α = 2.
//!
//! `cargo run --release -p samplekit --example lattice_table -- [DIMS] [OUT]`
//! (default 1024 dimensions, written to the source file; a few minutes on 2 cores).

use samplekit::points::lattice::{cbc, sequence};
use std::time::Instant;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let d: usize = args
        .get(1)
        .map_or(1024, |s| s.parse().expect("DIMS is a number"));
    let out = args.get(2).cloned().unwrap_or_else(|| {
        concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/src/points/lattice/sequence.rs"
        )
        .to_string()
    });
    let weights: Vec<f64> = (1..=d).map(|j| 1.0 / (j * j) as f64).collect();
    let t = Instant::now();
    let (rule, levels) =
        cbc::embedded(sequence::M, sequence::K_MIN, d, &weights, 2).expect("valid parameters");
    eprintln!("{d} components in {:.1} s", t.elapsed().as_secs_f64());
    let last = levels.last().expect("d >= 1");
    for (k, e) in (sequence::K_MIN..=sequence::M).zip(last) {
        eprintln!("n = 2^{k:2}: worst-case error {:.4e}", e.sqrt());
    }
    // keep the file's text above the table
    let old = std::fs::read_to_string(&out).unwrap_or_default();
    let keep = old.find("pub static GENERATOR").unwrap_or(old.len());
    let mut src = old[..keep].to_string();
    src.push_str(&format!("pub static GENERATOR: [u32; {d}] = [\n"));
    for row in rule.z.chunks(8) {
        let items: Vec<String> = row.iter().map(|z| z.to_string()).collect();
        src.push_str(&format!("    {},\n", items.join(", ")));
    }
    src.push_str("];\n");
    let tmp = format!("{out}.tmp");
    std::fs::write(&tmp, src).expect("write the table");
    std::fs::rename(&tmp, &out).expect("rename the table");
}
