#!/usr/bin/env bash
# Runs the libFuzzer harnesses of tests/fuzz (docs/fuzzing.md) for a while, each on a corpus kept
# outside the repository, so that every run starts where the last one stopped.
#
#   scripts/fuzz.sh [-t SECONDS] [-j JOBS] [-c CORPUS_DIR] [-b BUILD_DIR] [HARNESS...]
#
#   HARNESS     mission_loader, table_io, server_config, command (or the names with _fuzzer);
#               default: all four, one after the other
#   -t SECONDS  how long each harness runs (default 600)
#   -j JOBS     fuzzing processes per harness (default 1); the run goes on after a finding
#   -c DIR      corpus folder (default $PARASIM_FUZZ_DIR, else ~/.cache/parasim-fuzz): inputs in
#               DIR/<harness>/corpus, seeded from tests/fuzz/corpus/<harness>; findings (crash-*,
#               timeout-*, leak-*, oom-*) in DIR/<harness>/findings; the log in DIR/<harness>.log
#   -b DIR      the fuzz build (default build-fuzz): configured with clang and -DPARASIM_FUZZ=ON
#               if it does not exist yet, then its harnesses are built
#
# A finding is reproduced by running the harness on the file (BUILD_DIR/tests/fuzz/<harness>
# FILE); PARASIM_FUZZ_VERBOSE=1 prints the errors the inputs get. Fix it, then copy the file to
# tests/fuzz/corpus/<harness>/regression-<what> so that the smoke test keeps it fixed.
set -euo pipefail
cd "$(dirname "$0")/.."

seconds=600
jobs=1
corpus_root=${PARASIM_FUZZ_DIR:-${HOME}/.cache/parasim-fuzz}
build_dir=build-fuzz
while getopts "t:j:c:b:h" opt; do
  case $opt in
    t) seconds=$OPTARG ;;
    j) jobs=$OPTARG ;;
    c) corpus_root=$OPTARG ;;
    b) build_dir=$OPTARG ;;
    *) sed -n '2,18p' "$0"; exit 2 ;;
  esac
done
shift $((OPTIND - 1))
harnesses=("$@")
[ ${#harnesses[@]} -gt 0 ] || harnesses=(mission_loader table_io server_config command)

if [ ! -f "$build_dir/CMakeCache.txt" ]; then
  scripts/build-sundials.sh
  cmake -S . -B "$build_dir" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
    -DCMAKE_CXX_COMPILER=clang++-14 -DPARASIM_FUZZ=ON -DPARASIM_BUILD_TESTS=OFF \
    -DPARASIM_BUILD_BENCH=OFF -DPARASIM_SUNDIALS=bundled
fi
cmake --build "$build_dir" --target parasim_fuzzers

status=0
for h in "${harnesses[@]}"; do
  name=${h%_fuzzer}_fuzzer
  short=${name%_fuzzer}
  exe="$build_dir/tests/fuzz/$name"
  [ -x "$exe" ] || { echo "fuzz.sh: no harness $name (in $build_dir/tests/fuzz)" >&2; exit 2; }
  work="$corpus_root/$name"
  mkdir -p "$work/corpus" "$work/findings"
  dict=()
  [ -f "tests/fuzz/$short.dict" ] && dict=("-dict=tests/fuzz/$short.dict")
  echo "fuzz.sh: $name for ${seconds} s, ${jobs} job(s); corpus $work/corpus, log $work.log"
  # Fork mode: a finding is saved and the run goes on (-ignore_*); an input slower than 10 s is a
  # timeout, a process above 2 GiB an out-of-memory finding.
  "$exe" -fork="$jobs" -ignore_crashes=1 -ignore_timeouts=1 -ignore_ooms=1 \
    -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 -print_final_stats=1 \
    "${dict[@]}" -artifact_prefix="$work/findings/" \
    "$work/corpus" "tests/fuzz/corpus/$name" > "$work.log" 2>&1 || true
  grep -E "^#[0-9]+: cov|^INFO: fuzzed for|DONE|stat::" "$work.log" | tail -3 || true
  found=$(find "$work/findings" -type f | wc -l)
  if [ "$found" -gt 0 ]; then
    echo "fuzz.sh: $name: $found finding(s) in $work/findings:"
    ls -1 "$work/findings" | sed 's/^/  /'
    status=1
  fi
done
exit $status
