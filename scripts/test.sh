#!/usr/bin/env bash
# Installs the dependencies (Debian 12) and builds SUNDIALS with optimisation (once, cached in
# .deps/), builds parasim with warnings as errors and runs the
# whole test suite. This is what CI runs.
# Then builds the concurrent parts (the session manager and its scheduler) again under
# ThreadSanitizer and runs their tests there.
#   scripts/test.sh [BUILD_DIR]        (default: build-ci; the sanitizer build: BUILD_DIR-tsan)
set -euo pipefail
cd "$(dirname "$0")/.."
build_dir=${1:-build-ci}
scripts/setup-debian.sh
scripts/build-sundials.sh
cmake -S . -B "$build_dir" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DPARASIM_WERROR=ON \
  -DPARASIM_SUNDIALS=bundled
cmake --build "$build_dir" -j "$(nproc)"
ctest --test-dir "$build_dir" --output-on-failure -j "$(nproc)"

# ThreadSanitizer: the session and scheduler tests (the Debian libraries are not instrumented,
# so the DDS tests stay out of it).
tsan_dir="${build_dir}-tsan"
cmake -S . -B "$tsan_dir" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DPARASIM_WERROR=ON \
  -DPARASIM_SUNDIALS=bundled -DPARASIM_SANITIZE=thread -DPARASIM_BUILD_BENCH=OFF
cmake --build "$tsan_dir" -j "$(nproc)" \
  --target session_test session_manager_test session_manager_actor_test
TSAN_OPTIONS="halt_on_error=1 second_deadlock_stack=1" \
  ctest --test-dir "$tsan_dir" -R "^Session(Test|ManagerTest|ManagerActorTest)\\." \
  --output-on-failure -j "$(nproc)"
