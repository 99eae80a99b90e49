#!/usr/bin/env bash
# Benchmark: Levenberg–Marquardt (with its compass polish) against the derivative-free compass
# search, the shipped tune (elbow_flexion + shoulder_sweep, whole exercises, configs/tune.yaml
# defaults) on the same rollouts; both tuned shapes on the held-out combined_reach and the ten
# claim-run variants (ε 2/4 mm, load −2 / 3.5 N·m, noise seeds 2 and 3), whole exercises.
# Prints both reports (verdicts, bound diagnoses), the rollouts and wall time per method and the
# start / LM / compass table; the ctest run (fhc_tune_compare_tests) is the same on 0–12 s.
#
#   bench/tune_methods.sh [TEST_BINARY]   (default: build/tests/tune/fhc_tune_compare_tests)
set -euo pipefail
here="$(cd "$(dirname "$0")/.." && pwd)"
bin="${1:-$here/build/tests/tune/fhc_tune_compare_tests}"
[[ -x "$bin" ]] || { echo "tune_methods: no executable $bin (build fhc_tune_compare_tests)" >&2; exit 66; }
load="$(cut -d' ' -f1-3 /proc/loadavg)"
start=$(date +%s.%N)
FHC_TUNE_COMPARE_FULL=1 "$bin"
end=$(date +%s.%N)
printf 'tune_methods: %.1f s wall, load average at start %s, %s cores\n' \
  "$(echo "$end - $start" | bc -l)" "$load" "$(nproc)"
