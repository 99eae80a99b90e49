#!/usr/bin/env bash
# Fuzz fhc's parsers with libFuzzer under ASan + UBSan (clang; Debian clang + libfuzzer-14-dev).
#
#   scripts/fuzz.sh                    # every harness for 30 s
#   scripts/fuzz.sh --time 600         # longer: seconds per harness
#   scripts/fuzz.sh --time 60 session  # only the named harness(es)
#   scripts/fuzz.sh --runs 500         # CI: a fixed number of inputs from a fixed seed, so
#                                      # a run is repeatable (the same inputs every time)
#
# Harnesses and seed corpora: tests/fuzz (README 'Fuzzing'). The seeds are copied into
# build-fuzz/corpus/NAME, where the fuzzer adds what it finds, so the repository is never
# touched; a crash, leak, timeout or out-of-memory input is written to
# build-fuzz/artifacts/NAME/ and the script exits 1 naming it. Add such an input to
# tests/fuzz/corpus/NAME/ once fixed: FuzzCorpus.NAME then checks it in every build.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
# shellcheck source=deps.sh
source "$here/scripts/deps.sh"
FHC_DEBIAN_PACKAGES+=(clang libfuzzer-14-dev)
fhc_install_deps

limit=(-max_total_time=30)
case "${1:-}" in
  --time) limit=(-max_total_time="${2:?--time needs seconds}"); shift 2 ;;
  --runs) limit=(-runs="${2:?--runs needs a count}" -seed=1); shift 2 ;;
esac
harnesses=("$@")
[ ${#harnesses[@]} -gt 0 ] || harnesses=(config exercise session plant summary coordinator)

build_dir="${FHC_FUZZ_BUILD_DIR:-$here/build-fuzz}"
launcher=()
command -v ccache >/dev/null 2>&1 && launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache)
CXX=clang++ cmake -S "$here" -B "$build_dir" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DFHC_FUZZ=ON -DFHC_BUILD_TESTS=OFF -DFHC_BUILD_BENCH=OFF "${launcher[@]}" >/dev/null
targets=()
for h in "${harnesses[@]}"; do targets+=("fuzz_$h"); done
cmake --build "$build_dir" -j "$(nproc 2>/dev/null || echo 2)" --target "${targets[@]}"

export ASAN_OPTIONS="${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=1}"
export UBSAN_OPTIONS="${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}"
scratch="$(mktemp -d "${TMPDIR:-/tmp}/fhc-fuzz.XXXXXX")"
trap 'rm -rf "$scratch"' EXIT
failed=0
printf '%-12s %10s %8s %7s  %s\n' harness executions exec/s corpus result
for h in "${harnesses[@]}"; do
  corpus="$build_dir/corpus/$h"
  artifacts="$build_dir/artifacts/$h/"
  mkdir -p "$corpus" "$artifacts"
  cp -n "$here/tests/fuzz/corpus/$h/"* "$corpus/" 2>/dev/null || true
  log="$build_dir/fuzz_$h.log"
  rc=0
  # -rss_limit_mb / -malloc_limit_mb: a parser that allocates by what a file claims (a
  # trajectory sampled up to a far timestamp) is a finding, not a slow input.
  TMPDIR="$scratch" "$build_dir/tests/fuzz/fuzz_$h" "${limit[@]}" -timeout=10 \
    -rss_limit_mb=2048 -malloc_limit_mb=1024 -print_final_stats=1 \
    -artifact_prefix="$artifacts" "$corpus" >"$log" 2>&1 || rc=$?
  execs="$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -1)"
  rate="$(sed -n 's/^stat::average_exec_per_sec: *//p' "$log" | tail -1)"
  size="$(find "$corpus" -type f | wc -l)"
  result=ok
  if [ "$rc" -ne 0 ]; then
    failed=1
    result="FAILED (exit $rc): $(ls -t "$artifacts" | head -1) -- see $log"
  fi
  printf '%-12s %10s %8s %7s  %s\n' "$h" "${execs:-?}" "${rate:-?}" "$size" "$result"
done
exit "$failed"
