#!/usr/bin/env bash
# Installs the dependencies (Debian 12) and builds SUNDIALS with optimisation (once, cached in
# .deps/), builds parasim with warnings as errors and runs the
# whole test suite. This is what CI runs.
# Then builds the concurrent parts (the session manager and its scheduler, the server transport,
# the client library and the integration suite) again under ThreadSanitizer and runs their tests.
# Last, builds the libFuzzer harnesses with clang (docs/fuzzing.md) and runs each a fixed number
# of times over its seed corpus.
#   scripts/test.sh [BUILD_DIR]        (default: build-ci; the sanitizer builds: BUILD_DIR-tsan,
#                                       BUILD_DIR-fuzz)
set -euo pipefail
cd "$(dirname "$0")/.."
build_dir=${1:-build-ci}
scripts/setup-debian.sh
scripts/build-sundials.sh
cmake -S . -B "$build_dir" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DPARASIM_WERROR=ON \
  -DPARASIM_SUNDIALS=bundled
cmake --build "$build_dir" -j "$(nproc)"
ctest --test-dir "$build_dir" --output-on-failure -j "$(nproc)"

# ThreadSanitizer: the session and scheduler tests and `parasim run --out`'s writer thread, then
# the DDS tests of the server transport, the client library and the integration suite (real
# server processes, built in the sanitizer build too). Debian's Fast DDS is not instrumented:
# its pthread calls are seen, its atomics are not; tests/tsan.supp lists the reports that come
# from that, and cmake/tsan_clocklock.cc makes its timed mutex locks visible. A child process's
# reports fail the test that started it (tests/integration/process.h,
# tests/test_utilities/child_process.h).
tsan_dir="${build_dir}-tsan"
cmake -S . -B "$tsan_dir" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DPARASIM_WERROR=ON \
  -DPARASIM_SUNDIALS=bundled -DPARASIM_SANITIZE=thread -DPARASIM_BUILD_BENCH=OFF
cmake --build "$tsan_dir" -j "$(nproc)" \
  --target session_test session_manager_test session_manager_actor_test cpu_partition_test \
  background_csv_writer_test \
  conversion_test participant_test server_bridge_test dds_loopback_test client_unit_test \
  client_loopback_test client_liveliness_test client_tools_test server_integration_test
TSAN_OPTIONS="halt_on_error=1 second_deadlock_stack=1" \
  ctest --test-dir "$tsan_dir" \
  -R "^(Session(Test|ManagerTest|ManagerActorTest)|CpuPartitionTest|BackgroundCsvWriter)\\." \
  --output-on-failure -j "$(nproc)"
# The whole server integration suite but a few: it takes about 2 min here. Left out are
# ServerResourcesTest (its flood and churn take 7 min under the sanitizer; concurrent commands
# reach the server in ServerTest's two-client and several-session tests, SIGTERM with sessions
# open in ServerLifecycleTest, and DELETE during ticks and Stop with commands in flight are
# SessionManagerActorTest's) and TwoMonitorsSeeIdenticalStreams (its 1.5 s for two monitors to
# match is too short for two sanitizer-slowed processes), and
# RecordingsSurviveRepeatedKillsWithinTheFlushPolicy (seven server restarts: under the sanitizer a
# restarted server sometimes answers its first LIST after the test's 5 s; the gcc build runs it),
# and CtlListAnswersQuicklyOnAnIdleServer (a bound on wall time: the sanitizer makes parasim-ctl
# 3 to 4 times slower, 1.2 to 2.4 s at load 6 against the bound of 2 s; the gcc build runs it).
TSAN_OPTIONS="halt_on_error=0 second_deadlock_stack=1 suppressions=$PWD/tests/tsan.supp" \
  ctest --test-dir "$tsan_dir" --output-on-failure -j "$(nproc)" \
  -R "^(ConversionTest|ParticipantTest|ServerBridgeTest|DdsLoopbackTest|SubscriptionPlanTest|SampleFilterTest|ClientNamesTest|SampleKeyTest|FormatTest|ClientLoopbackTest|ClientLivelinessTest|ClientToolsTest|ServerTest|ServerLifecycleTest)\\." \
  -E "^(ServerTest\\.TwoMonitorsSeeIdenticalStreams|ServerTest\\.CtlListAnswersQuicklyOnAnIdleServer|ServerLifecycleTest\\.RecordingsSurviveRepeatedKillsWithinTheFlushPolicy)$"

# The fuzz harnesses (tests/fuzz): clang-14 with libFuzzer, AddressSanitizer and UBSan, only the
# harnesses and what they link; each smoke test runs its harness a fixed number of times from its
# seed corpus, the regression inputs of past findings included. Not with -Werror: the gcc build
# above is the warnings gate, and clang's set of warnings differs from gcc's.
fuzz_dir="${build_dir}-fuzz"
cmake -S . -B "$fuzz_dir" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_COMPILER=clang++-14 \
  -DPARASIM_FUZZ=ON -DPARASIM_BUILD_TESTS=OFF -DPARASIM_BUILD_BENCH=OFF -DPARASIM_SUNDIALS=bundled
cmake --build "$fuzz_dir" -j "$(nproc)" --target parasim_fuzzers
ctest --test-dir "$fuzz_dir" --output-on-failure -j "$(nproc)"
