#!/usr/bin/env bash
# Installs samplekit's C and C++ interface into PREFIX: include/samplekit.h and samplekit.hpp,
# lib/libsamplekit_c.a and lib/libsamplekit_c.so, and the CMake package
# lib/cmake/samplekit/ (find_package(samplekit) with PREFIX on CMAKE_PREFIX_PATH).
#   scripts/install-c.sh [--profile release|quick] PREFIX
set -euo pipefail
cd "$(dirname "$0")/.."
PROFILE=release
if [ "${1:-}" = "--profile" ]; then PROFILE="$2"; shift 2; fi
if [ $# -ne 1 ]; then
    echo "usage: scripts/install-c.sh [--profile release|quick] PREFIX" >&2
    exit 2
fi
PREFIX="$1"
# the workspace's default libraries (the core, the CLI's, the C ABI's): the package selection
# scripts/test.sh builds, so the same features and nothing rebuilt there
cargo build --profile "$PROFILE" --lib --quiet
VERSION="$(sed -n 's/^version = "\(.*\)"/\1/p' Cargo.toml | head -1)"
mkdir -p "$PREFIX/include" "$PREFIX/lib/cmake/samplekit"
cp include/samplekit.h include/samplekit.hpp "$PREFIX/include/"
cp "target/$PROFILE/libsamplekit_c.a" "target/$PROFILE/libsamplekit_c.so" "$PREFIX/lib/"
cp cmake/samplekitConfig.cmake "$PREFIX/lib/cmake/samplekit/"
sed "s/@VERSION@/$VERSION/" cmake/samplekitConfigVersion.cmake.in >"$PREFIX/lib/cmake/samplekit/samplekitConfigVersion.cmake"
echo "samplekit $VERSION installed into $PREFIX"
