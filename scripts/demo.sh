#!/usr/bin/env bash
# The main job: `samplekit demo` on built-in defaults, writing ./samplekit-report/index.html.
# Builds the CLI first (the `quick` profile the tests use, so neither rebuilds the other).
set -euo pipefail
cd "$(dirname "$0")/.."
if [ ! -x target/quick/samplekit ]; then
    echo "== building samplekit (the first build takes about 6 min on 2 cores)"
fi
cargo build --profile quick -p samplekit-cli
exec target/quick/samplekit demo "$@"
