#!/usr/bin/env bash
# Installs the dependencies (Debian 12), builds parasim with warnings as errors and runs the
# whole test suite. This is what CI runs.
#   scripts/test.sh [BUILD_DIR]        (default: build-ci)
set -euo pipefail
cd "$(dirname "$0")/.."
build_dir=${1:-build-ci}
scripts/setup-debian.sh
cmake -S . -B "$build_dir" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DPARASIM_WERROR=ON
cmake --build "$build_dir" -j "$(nproc)"
ctest --test-dir "$build_dir" --output-on-failure -j "$(nproc)"
