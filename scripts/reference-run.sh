#!/usr/bin/env bash
# Installs the dependencies (Debian 12) and builds SUNDIALS with optimisation (once, cached in
# .deps/), builds parasim and runs the ARD reference mission:
# event table and peak loads on the terminal, the 100 Hz time history in out/ard.csv and the
# figures in out/ard-plots/.
#   scripts/reference-run.sh [BUILD_DIR]   (default: build)
set -euo pipefail
cd "$(dirname "$0")/.."
build_dir=${1:-build}
scripts/setup-debian.sh
scripts/build-sundials.sh
cmake -S . -B "$build_dir" -G Ninja -DCMAKE_BUILD_TYPE=Release -DPARASIM_SUNDIALS=bundled
cmake --build "$build_dir" -j "$(nproc)" --target parasim
mkdir -p out
"$build_dir"/server/app/parasim run config/missions/ard.yaml --out out/ard.csv --plot out/ard-plots
