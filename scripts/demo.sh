#!/usr/bin/env bash
# The main job: for now, generate 1024 Owen-scrambled Sobol' points and plot them.
set -euo pipefail
cd "$(dirname "$0")/.."
cargo run --release --quiet -- generate sobol -n 1024 -d 2 --plot sobol.png -o sobol.csv
echo "wrote sobol.csv and sobol.png"
