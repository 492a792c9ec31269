#!/usr/bin/env bash
# Builds the benchmark programs in Release and runs them (bench/README.md explains the figures).
#
#   scripts/run-benchmarks.sh [benchmark options...]
#
# e.g. scripts/run-benchmarks.sh --benchmark_filter=Residual --benchmark_repetitions=5
# Environment: PARASIM_BENCH_BUILD_DIR (default <source>/build-bench), PARASIM_BENCH_JOBS
# (parallel compile jobs, default 2).
set -euo pipefail

source_dir="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build_dir="${PARASIM_BENCH_BUILD_DIR:-${source_dir}/build-bench}"
jobs="${PARASIM_BENCH_JOBS:-2}"
targets=(parasim_sm1_bench parasim_sm2_bench parasim_output_bench parasim_lockstep_bench parasim_server_scaling_bench parasim_fanout_bench parasim_ctl_latency_bench)

generator=()
if [[ ! -f "${build_dir}/CMakeCache.txt" ]] && command -v ninja >/dev/null; then
  generator=(-G Ninja)
fi

"${source_dir}/scripts/build-sundials.sh"
echo "== configure (Release) in ${build_dir}"
cmake -S "${source_dir}" -B "${build_dir}" "${generator[@]}" -DCMAKE_BUILD_TYPE=Release \
  -DPARASIM_SUNDIALS=bundled -DPARASIM_BUILD_BENCH=ON -DPARASIM_BUILD_TESTS=OFF >/dev/null
echo "== build ${targets[*]}"
cmake --build "${build_dir}" --target "${targets[@]}" -j "${jobs}"

echo "== run parasim_sm1_bench"
"${build_dir}/bench/parasim_sm1_bench" --benchmark_counters_tabular=true "$@"
echo "== run parasim_sm2_bench"
"${build_dir}/bench/parasim_sm2_bench" --benchmark_counters_tabular=true "$@"
echo "== run parasim_output_bench"
"${build_dir}/bench/parasim_output_bench" --repetitions 6
# The server benchmarks start real processes over loopback; they print their own tables.
echo "== run parasim_lockstep_bench"
"${build_dir}/bench/parasim_lockstep_bench" --steps 10000
echo "== run parasim_server_scaling_bench"
"${build_dir}/bench/parasim_server_scaling_bench" --sessions 100,200,300,400 --seconds 8
echo "== run parasim_ctl_latency_bench"
"${build_dir}/bench/parasim_ctl_latency_bench" --runs 20
echo "== run parasim_fanout_bench"
"${build_dir}/bench/parasim_fanout_bench" --subscribers 8 --rate 1000 --seconds 10
