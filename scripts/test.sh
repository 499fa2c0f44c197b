#!/usr/bin/env bash
# Runs every test, Rust and Python, on a fresh machine, in six phases (one line each):
#  1. in the background, while Rust builds: a venv (.venv) with maturin, numpy, scipy, pytest
#     and pytest-xdist (the test files run on every core), Pillow (a test-only peer),
#     matplotlib (samplekit.plot), websocket-client (the browser test's DevTools client),
#     pandas, dask[distributed] and pyarrow (studies on a LocalCluster), cmake (the C++ package
#     test's find_package), and Debian's chromium
#     (the browser test), valgrind, gcc and g++ (the C and C++ clients) when missing;
#  2. one build, in the `quick` profile (release without LTO), of the core, the CLI, the C ABI
#     (its static library, for the C and C++ clients) and their tests;
#  3. the Rust tests and doctests;
#  4. under every other instruction-set level of this CPU (SAMPLEKIT_ISA), the tests that compare
#     levels: the core's unit tests (vector against portable kernels), the pinned hashes of every
#     pattern, sampler, metric, filter and render (the same output on every level), the sampler
#     and metric suites;
#  5. the Python wheel (maturin build, reusing phase 2's compiled crates), installed into .venv,
#     and the zone-plate example;
#  6. pytest (on every core, then the tests that bound a time alone), including a fresh venv
#     that installs that wheel with no Rust on PATH and every README code block, then the
#     docstrings' examples (--doctest-modules).
set -euo pipefail
cd "$(dirname "$0")/.."
START=$SECONDS
phase() { echo "== [$1/6] $2 (at $((SECONDS - START)) s)"; }
VENV="${SAMPLEKIT_VENV:-.venv}"
PROFILE=quick
mkdir -p target/test-artifacts
SETUP_LOG=target/test-artifacts/setup.log

phase 1 "Python packages into $VENV and Chromium, in the background (log: $SETUP_LOG)"
(
    set -euo pipefail
    if [ ! -x "$VENV/bin/python" ]; then
        python3 -m venv "$VENV"
    fi
    "$VENV/bin/python" -m pip install --quiet --upgrade pip
    "$VENV/bin/python" -m pip install --quiet --progress-bar off "maturin>=1.5,<2" "numpy>=1.22" \
        "scipy>=1.11" pytest pytest-xdist pillow "matplotlib>=3.5" websocket-client pandas "dask[distributed]" pyarrow cmake
    MISSING=()
    for tool in chromium valgrind gcc g++; do
        if ! command -v "$tool" >/dev/null 2>&1; then MISSING+=("$tool"); fi
    done
    if [ ${#MISSING[@]} -gt 0 ]; then
        SUDO=""
        if [ "$(id -u)" != 0 ]; then SUDO="sudo"; fi
        $SUDO apt-get update -qq
        DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${MISSING[@]}"
    fi
    echo "setup done"
) >"$SETUP_LOG" 2>&1 &
SETUP=$!

# Examples are not built here (clippy checks them in .ci/run); the zone-plate one runs in phase 5.
TARGETS=(--profile "$PROFILE" --lib --bins --tests)
phase 2 "build the core, the CLI and their tests: cargo test --no-run (about 9 min the first time on 2 cores)"
cargo test "${TARGETS[@]}" --no-run
# the libraries of the same package selection (so the same features: nothing is rebuilt but
# the C ABI's static and shared libraries, which the C and C++ clients link)
cargo build --profile "$PROFILE" --lib

phase 3 "Rust tests and doctests"
cargo test "${TARGETS[@]}"
cargo test --profile "$PROFILE" --doc

BIN="target/$PROFILE/samplekit"
BEST="$("$BIN" isa | sed -n 's/^in use: //p')"
phase 4 "the tests that compare instruction-set levels, under the others than $BEST"
for level in $("$BIN" isa | sed -n 's/^available: //p'); do
    if [ "$level" != "$BEST" ]; then
        echo "   SAMPLEKIT_ISA=$level"
        SAMPLEKIT_ISA="$level" cargo test --profile "$PROFILE" --lib --test pinned --test samplers \
            --test metrics --quiet
    fi
done

phase 5 "the Python wheel (maturin build --profile $PROFILE), into $VENV; the zone-plate example"
if ! wait "$SETUP"; then
    cat "$SETUP_LOG"
    echo "the set-up of phase 1 failed (above)"
    exit 1
fi
rm -rf target/test-wheel
VIRTUAL_ENV="$(cd "$VENV" && pwd)" PATH="$(cd "$VENV" && pwd)/bin:$PATH" \
    maturin build --profile "$PROFILE" --quiet --out target/test-wheel
WHEEL="$(ls target/test-wheel/samplekit-*.whl)"
"$VENV/bin/python" -m pip install --quiet --no-deps --force-reinstall "$WHEEL"
# the same package selection as phase 2 (no -p), so no feature set differs and nothing is rebuilt
cargo run --profile "$PROFILE" --quiet --example zoneplate -- zsobol 16 target/test-artifacts/zoneplate.pgm

phase 6 "pytest, and the docstrings' examples of the installed package"
# one worker per core, each taking whole files (a file's fixtures are built once); then the
# tests that bound a time in seconds (Ctrl-C stops within 1 s), alone, so no other test's load
# decides them
export SAMPLEKIT_CLI="$(pwd)/$BIN" SAMPLEKIT_WHEEL="$(pwd)/$WHEEL"
export SAMPLEKIT_C_LIB="$(pwd)/target/$PROFILE/libsamplekit_c.a"
"$VENV/bin/python" -m pytest -q -n "${SAMPLEKIT_PYTEST_WORKERS:-auto}" --dist loadfile \
    -m "not timing" tests/python
"$VENV/bin/python" -m pytest -q -m timing tests/python
"$VENV/bin/python" -m pytest -q --doctest-modules --pyargs samplekit
echo "== all tests passed in $((SECONDS - START)) s"
