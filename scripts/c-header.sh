#!/usr/bin/env bash
# Regenerates include/samplekit.h from crates/samplekit-c/src/lib.rs (cbindgen runs in the
# crate's build script; this copies its output over the checked-in header).
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --profile quick --lib --quiet
cp "$(ls -t target/quick/build/samplekit-c-*/out/samplekit.h | head -1)" include/samplekit.h
echo "include/samplekit.h regenerated"
