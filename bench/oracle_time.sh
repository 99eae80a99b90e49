#!/usr/bin/env bash
# Benchmark: the bound (fhc-tune bound) per shipped exercise, median wall time of N runs, and
# the bound's numbers of the last run. The fine grid (the default) is a continuation: the
# coarse grid first (knots every 20 ms for 0.3 s after the load change, then 100 ms; p = 8,
# 32, 4 iterations each), its R carried onto the fine grid (10 ms for 0.4 s, then 50 ms; p =
# 8, 16, 32, 6 iterations each, then the outside-ε stage if time outside is left); the best
# of the none / crisp / fuzzy / predictive starts optimised; 2 threads. With the fine grid it
# also prints where the coarse pass ended (max |e_A| and seconds), i.e. coarse against fine
# in one run. Prints the load average at the start: other work on the machine slows it.
#
#   bench/oracle_time.sh [BUILD_DIR] [RUNS] [GRID]     (defaults: build 3 fine)
set -euo pipefail
here="$(cd "$(dirname "$0")/.." && pwd)"
. "$here/bench/lib.sh"
bench_build_runs "$@"
grid="${3:-fine}"
bin="$build/apps/fhc-tune"
bench_require "$bin"
bench_scratch
bench_start oracle_time "grid $grid, $runs runs"
for exercise in elbow_flexion shoulder_sweep combined_reach; do
  : > "$out/times"
  for ((i = 0; i < runs; ++i)); do
    start=$(date +%s.%N)
    "$bin" bound --exercise "$exercise" --grid "$grid" --out "$out/$exercise" --force -q
    end=$(date +%s.%N)
    echo "$end - $start" | bc -l >> "$out/times"
  done
  yaml="$out/$exercise/bound.yaml"
  median=$(bench_median < "$out/times")
  max=$(awk '/^bound_by_max:/ {f = 1} f && /max_abs_e_a_mm/ {print $2; exit}' "$yaml")
  time_out=$(awk '/^bound_by_time:/ {f = 1} f && /time_outside_epsilon_ms/ {print $2; exit}' "$yaml")
  conv=$(awk '/^converged:/ {print $2}' "$yaml")
  start_name=$(awk '/^bound_by_max:/ {f = 1} f && /start:/ {print $2; exit}' "$yaml")
  # The last stage of the coarse pass (grid: coarse): its true max and the seconds it ended at.
  coarse=$(grep 'grid: coarse' "$yaml" | tail -1 |
    sed -E 's/.*max_abs_e_a_mm: ([0-9.]+).*seconds: ([0-9.]+).*/\1 mm at \2 s/' || true)
  printf 'oracle_time: %-15s median %.1f s wall (%s runs: %s)  bound max |e_A| %s mm (from %s), outside ε %s ms, converged %s%s\n' \
    "$exercise" "$median" "$runs" "$(paste -sd' ' "$out/times" | xargs printf '%.1f ')" "$max" \
    "$start_name" "$time_out" "$conv" "${coarse:+; coarse pass ended at $coarse}"
done
