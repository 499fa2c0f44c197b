#!/usr/bin/env bash
# The main job: `samplekit demo` on built-in defaults, writing ./samplekit-report/index.html.
set -euo pipefail
cd "$(dirname "$0")/.."
cargo run --release --quiet -- demo "$@"
