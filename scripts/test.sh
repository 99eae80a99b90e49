#!/usr/bin/env bash
# Build fhc and run its test suite: the README's test command.
#
#   scripts/test.sh                 # Release-with-debug-info build in build/, all tests
#   scripts/test.sh --sanitize      # AddressSanitizer + UBSan build in build-asan/
#   scripts/test.sh --tsan          # ThreadSanitizer: the replay tests whose workers share
#                                   # per-session state, in build-tsan/ (not in CI)
#   scripts/test.sh -R Fuzzy        # extra arguments go to ctest (here: one test group)
#
# Installs missing Debian packages first (apt-get as root or via sudo).
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
# shellcheck source=deps.sh
source "$here/scripts/deps.sh"
fhc_install_deps
# The report-page test's browser: installed here, before the suite, so no test spends its
# timeout on apt-get.
fhc_install_packages "${FHC_BROWSER_PACKAGES[@]}"

build_dir="${FHC_BUILD_DIR:-$here/build}"
cmake_args=(-DCMAKE_BUILD_TYPE=RelWithDebInfo -DFHC_WERROR=ON)
sanitize_skip=()
if [ "${1:-}" = "--sanitize" ]; then
  shift
  build_dir="${FHC_BUILD_DIR:-$here/build-asan}"
  # Optimised (-O2 -g) so the Ceres and closed-loop tests stay fast under ASan + UBSan.
  # (Warnings are enforced by the main build; sanitizer instrumentation makes GCC emit
  # spurious -Wmaybe-uninitialized, so no -Werror here.)
  cmake_args=(-DCMAKE_BUILD_TYPE=RelWithDebInfo -DFHC_SANITIZE=ON -DFHC_BUILD_BENCH=OFF)
  export ASAN_OPTIONS="${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=1}"
  export UBSAN_OPTIONS="${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}"
  export LSAN_OPTIONS="${LSAN_OPTIONS:-suppressions=$here/scripts/lsan.supp:print_suppressions=0}"
  # The long numerical searches (the designed excitation's drawn-truth table and its
  # time-budgeted CLI run, the oracle's 13-run bound table, the LM-vs-compass tune table, the
  # arm fits on the three shipped exercises, on wrong plants and on a wrong prior, the arm's
  # load-time profile, the causal bound's two oracle runs on elbow_flexion, 29 s plain) run
  # in the plain build only:
  # under ASan + UBSan they pass their ctest timeouts and time budgets (measured: > 600 s and a
  # budget stop; the tune table 870 s at load 8; the arm fits > 300 s each, 20-40x their
  # plain time). Their code (Ceres, the worker threads) runs under the sanitizers in the
  # shorter tests (MultiExperiment.*, OracleReplay.*, TuneBoundCommand.*, TuneCompare.ABox*,
  # TuneCommand.*, ArmFit.InertiaSigmaByTheDeltaMethod*, ArmFit.ADetachedArmSession*).
  sanitize_skip=(-E '^(Designed\.StaysInside|OracleBound\.ClaimTable|ExcitationCommand\.OptimalCsv|TuneCompare\.LmAndCompass|ArmFit\.RecoversTheSimArm|ArmFit\.AWrongPlant|ArmFit\.APriorOffBy30Percent|ArmFit\.TheTruePrior|ArmFit\.EstimatesTheLoadEventTime|OracleCausalBound\.LiesBetween)')
fi
build_targets=()
if [ "${1:-}" = "--tsan" ]; then
  shift
  build_dir="${FHC_BUILD_DIR:-$here/build-tsan}"
  # Only fhc_replay_tests, and of it only the sweeps that run on several workers (--jobs): the
  # closed runs share their session's ClosedSession (plant, trajectory, checks) across
  # workers, the streamed signal sweep one pass of the file. Ceres and the system libraries
  # are not instrumented, so the tests that run them on threads are not TSan's to judge.
  tsan=-fsanitize=thread
  cmake_args=(-DCMAKE_BUILD_TYPE=RelWithDebInfo -DFHC_BUILD_BENCH=OFF "-DCMAKE_CXX_FLAGS=$tsan"
              "-DCMAKE_C_FLAGS=$tsan" "-DCMAKE_EXE_LINKER_FLAGS=$tsan"
              "-DCMAKE_SHARED_LINKER_FLAGS=$tsan")
  build_targets=(--target fhc_replay_tests)
  export TSAN_OPTIONS="${TSAN_OPTIONS:-halt_on_error=1 second_deadlock_stack=1}"
  sanitize_skip=(-R '^Replay\.(ParallelSweepsEqualSerialOnes|ClosedRunsFromSharedSessionState|StreamedSignalSweep|CommandLineRunsASweep)')
fi
jobs="$(nproc 2>/dev/null || echo 2)"

cmake -S "$here" -B "$build_dir" -G Ninja "${cmake_args[@]}"
cmake --build "$build_dir" -j "$jobs" "${build_targets[@]}"
cd "$build_dir"
ctest --output-on-failure -j "$jobs" "${sanitize_skip[@]}" "$@"
