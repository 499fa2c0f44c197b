#!/usr/bin/env bash
# Runs every test, Rust and Python, on a fresh machine: creates its own venv, installs maturin,
# numpy, scipy, pytest, Pillow (a test-only peer), matplotlib (samplekit.plot), websocket-client
# (the browser test's DevTools client), pandas, dask[distributed] and pyarrow (studies on a
# LocalCluster) into it, installs Debian's chromium when missing, builds the extension, then
# runs cargo test and pytest.
set -euo pipefail
cd "$(dirname "$0")/.."
VENV="${SAMPLEKIT_VENV:-.venv}"
if [ ! -x "$VENV/bin/python" ]; then
    python3 -m venv "$VENV"
fi
"$VENV/bin/python" -m pip install --quiet --upgrade pip >/dev/null
"$VENV/bin/python" -m pip install --quiet "maturin>=1.5,<2" "numpy>=1.22" "scipy>=1.11" pytest pillow "matplotlib>=3.5" \
    websocket-client pandas "dask[distributed]" pyarrow
# The browser test needs headless Chromium: Debian's package, installed when missing.
if ! command -v chromium >/dev/null 2>&1; then
    SUDO=""
    if [ "$(id -u)" != 0 ]; then SUDO="sudo"; fi
    $SUDO apt-get update -qq >/dev/null
    DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends chromium >/dev/null
fi
# Rust: core and CLI (the PyO3 crate is exercised through pytest).
cargo test --release
# Again under every other instruction-set level this CPU has (SAMPLEKIT_ISA): the pinned
# outputs and the agreement tests must hold on each. The same package selection as above, so
# nothing is rebuilt.
BEST="$(./target/release/samplekit isa | sed -n 's/^in use: //p')"
for level in $(./target/release/samplekit isa | sed -n 's/^available: //p'); do
    if [ "$level" != "$BEST" ]; then
        echo "== Rust tests with SAMPLEKIT_ISA=$level"
        SAMPLEKIT_ISA="$level" cargo test --release --quiet
    fi
done
# Python: build the extension into the venv, then run the suite.
VIRTUAL_ENV="$(cd "$VENV" && pwd)" PATH="$(cd "$VENV" && pwd)/bin:$PATH" maturin develop --release --quiet
SAMPLEKIT_CLI="$(pwd)/target/release/samplekit" "$VENV/bin/python" -m pytest -q tests/python
