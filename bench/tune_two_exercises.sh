#!/usr/bin/env bash
# Benchmark: fhc-tune on two 20 s exercises at 1 kHz on 2 cores, bar <= 60 s wall.
# Tunes all six shape parameters on elbow_flexion + shoulder_sweep with the shipped
# configs/tune.yaml (Levenberg–Marquardt up to 30 iterations, then the compass polish at the
# fd step; 2 rollout threads), validates on combined_reach, and prints the wall time, the load
# average at the start, the convergence verdict and the bar's verdict.
# FHC_TUNE_METHOD=compass runs the derivative-free baseline instead.
#
#   bench/tune_two_exercises.sh [FHC_TUNE_BINARY]     (default: build/apps/fhc-tune)
set -euo pipefail
here="$(cd "$(dirname "$0")/.." && pwd)"
bin="${1:-$here/build/apps/fhc-tune}"
[[ -x "$bin" ]] || { echo "tune_two_exercises: no executable $bin (build fhc-tune first)" >&2; exit 66; }
out="$(mktemp -d)"
trap 'rm -rf "$out"' EXIT
load="$(cut -d' ' -f1-3 /proc/loadavg)"
start=$(date +%s.%N)
"$bin" --exercise elbow_flexion --exercise shoulder_sweep --validate combined_reach \
  --method "${FHC_TUNE_METHOD:-lm}" --set solver.threads=2 --out "$out/tuned" -q
end=$(date +%s.%N)
wall=$(echo "$end - $start" | bc -l)
grep -E "^Total J|^\| (elbow_flexion|shoulder_sweep|combined_reach) |^Method:|^\*\*Verdict|binds:" \
  "$out/tuned/report.md"
printf 'tune_two_exercises: %.1f s wall (bar 60 s), load average at start %s, %s cores\n' \
  "$wall" "$load" "$(nproc)"
if (($(echo "$wall <= 60" | bc -l))); then echo "PASS"; else echo "FAIL: above the 60 s bar"; exit 1; fi
