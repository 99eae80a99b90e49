#!/usr/bin/env bash
# Replay benchmark: closed-mode replay of a 20 s sim session over 24 ε values
# (0.25:0.25:6 mm), with 1 and with 2 jobs. Bar: ≤ 3 s wall with 2 jobs on 2 cores, and a
# 2-job speed-up ≥ 1.7×. Prints every repetition (wall, user+sys CPU) and the medians.
#
#   bench/replay_sweep.sh [BUILD_DIR] [REPS]      (default build-replay, 5 repetitions)
set -euo pipefail
here="$(cd "$(dirname "$0")/.." && pwd)"
build="${1:-$here/build-replay}"
reps="${2:-5}"
capture="$build/apps/fhc-capture"
replay="$build/apps/fhc-replay"
for tool in "$capture" "$replay"; do
  [[ -x "$tool" ]] || { echo "replay_sweep.sh: $tool not built" >&2; exit 66; }
done
work="$(mktemp -d "${TMPDIR:-/tmp}/fhc_replay_bench.XXXXXX")"
trap 'rm -rf "$work"' EXIT

"$capture" --exercise elbow_flexion --pace free --duration 20 --out "$work/session" -q
# shellcheck source=lib.sh
source "$here/bench/lib.sh"
median() { bench_median; }

declare -A wall_median
for jobs in 1 2; do
  : > "$work/times_$jobs"
  for ((i = 1; i <= reps; ++i)); do
    /usr/bin/time -f "%e %U %S" -o "$work/t" \
      "$replay" "$work/session" --mode closed --epsilon-range 0.25:0.25:6 --jobs "$jobs" \
      --out "$work/out_$jobs" --force -q > /dev/null
    read -r wall user sys < "$work/t"
    cpu=$(awk -v u="$user" -v s="$sys" 'BEGIN { printf "%.2f", u + s }')
    echo "jobs $jobs rep $i: wall ${wall} s, cpu ${cpu} s"
    echo "$wall $cpu" >> "$work/times_$jobs"
  done
  wall_median[$jobs]=$(cut -d' ' -f1 "$work/times_$jobs" | median)
  cpu_median=$(cut -d' ' -f2 "$work/times_$jobs" | median)
  echo "jobs $jobs: median wall ${wall_median[$jobs]} s, median cpu ${cpu_median} s"
done
rows=$(($(wc -l < "$work/out_2/summary.csv") - 1))
speedup=$(awk -v a="${wall_median[1]}" -v b="${wall_median[2]}" 'BEGIN { printf "%.2f", a / b }')
echo "runs per sweep: $rows; 2-job speed-up (median wall): ${speedup}x (bar >= 1.7x);" \
     "2-job median wall ${wall_median[2]} s (bar <= 3 s)"
cmp -s <(cut -d, -f1-18 "$work/out_1/summary.csv") <(cut -d, -f1-18 "$work/out_2/summary.csv") \
  && echo "summary.csv identical for 1 and 2 jobs" || { echo "summary.csv differs" >&2; exit 1; }
