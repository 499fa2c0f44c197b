//! Generates the C header from the crate's `extern "C"` items into `OUT_DIR/samplekit.h`; the
//! header checked in at `include/samplekit.h` is a copy of it (a test diffs the two, and
//! `scripts/c-header.sh` copies it over after a change).

fn main() {
    let dir = std::env::var("CARGO_MANIFEST_DIR").unwrap();
    let out = std::path::PathBuf::from(std::env::var("OUT_DIR").unwrap()).join("samplekit.h");
    println!("cargo:rerun-if-changed=src");
    println!("cargo:rerun-if-changed=cbindgen.toml");
    let config = cbindgen::Config::from_file(format!("{dir}/cbindgen.toml"))
        .expect("cbindgen.toml is readable");
    cbindgen::Builder::new()
        .with_crate(&dir)
        .with_config(config)
        .generate()
        .expect("the C header generates")
        .write_to_file(out);
}
