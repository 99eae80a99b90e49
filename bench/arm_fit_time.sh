#!/usr/bin/env bash
# Benchmark: fhc-fit arm per shipped exercise, median wall and CPU time of N runs on a 20 s
# free-paced sim capture (coordinator none), with the robots' true dynamics (--sim-truth;
# a fitted plant.yaml costs the same: only the load-torque estimate reads it), 2 threads,
# and the last run's verdict and held-out NRMSE. Prints the load average at the start:
# other work on the machine slows it.
#
#   bench/arm_fit_time.sh [BUILD_DIR] [RUNS]     (defaults: build 3)
set -euo pipefail
here="$(cd "$(dirname "$0")/.." && pwd)"
. "$here/bench/lib.sh"
bench_build_runs "$@"
fit="$build/apps/fhc-fit"
capture="$build/apps/fhc-capture"
bench_require "$fit"
bench_require "$capture"
bench_scratch
bench_start arm_fit_time "$runs runs"
for exercise in elbow_flexion shoulder_sweep combined_reach; do
  "$capture" --exercise "$exercise" --coordinator none --pace free --out "$out/$exercise" -q
  : > "$out/wall"
  : > "$out/cpu"
  for ((i = 0; i < runs; ++i)); do
    /usr/bin/time -f "%e %U %S" -o "$out/t" \
      "$fit" arm "$out/$exercise" --sim-truth --out "$out/arm_$exercise" --force -q > /dev/null
    awk '{print $1}' "$out/t" >> "$out/wall"
    awk '{print $2 + $3}' "$out/t" >> "$out/cpu"
  done
  wall=$(bench_median < "$out/wall")
  cpu=$(bench_median < "$out/cpu")
  verdict=$(awk '/^verdict:/ {print $2}' "$out/arm_$exercise/arm.yaml")
  nrmse=$(awk '/nrmse_percent:/ {printf "%.2f", $2}' "$out/arm_$exercise/arm.yaml")
  printf 'arm_fit_time: %-15s median %.2f s wall, %.2f s CPU (%s runs: %s s wall)  verdict %s, held-out NRMSE %s %%\n' \
    "$exercise" "$wall" "$cpu" "$runs" "$(paste -sd' ' "$out/wall")" "$verdict" "$nrmse"
done
