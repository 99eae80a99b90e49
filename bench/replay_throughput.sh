#!/usr/bin/env bash
# Sweep throughput, summary-only: signal and closed replay of one 20 s sim session over
# 100 ε (0.1:0.1:10 mm) with --keep summary and --jobs 2. Prints every repetition (wall,
# user+sys CPU, CPU utilisation = CPU/wall), the medians, and checks that summary.csv is
# byte-identical to the one the same sweep writes with --keep samples (whole runs).
# Bars: signal <= 0.5 s wall, closed <= 3 s wall.
#
#   bench/replay_throughput.sh [BUILD_DIR] [REPS] [EPS_RANGE]   (default build, 5, 0.1:0.1:10)
set -euo pipefail
here="$(cd "$(dirname "$0")/.." && pwd)"
build="${1:-$here/build}"
reps="${2:-5}"
range="${3:-0.1:0.1:10}"
capture="$build/apps/fhc-capture"
replay="$build/apps/fhc-replay"
for tool in "$capture" "$replay"; do
  [[ -x "$tool" ]] || { echo "replay_throughput.sh: $tool not built" >&2; exit 66; }
done
work="$(mktemp -d "${TMPDIR:-/tmp}/fhc_replay_throughput.XXXXXX")"
trap 'rm -rf "$work"' EXIT
"$capture" --exercise elbow_flexion --pace free --duration 20 --out "$work/session" -q
# shellcheck source=lib.sh
source "$here/bench/lib.sh"
median() { bench_median; }

for mode in signal closed; do
  : > "$work/times"
  for ((i = 1; i <= reps; ++i)); do
    /usr/bin/time -f "%e %U %S" -o "$work/t" \
      "$replay" "$work/session" --mode "$mode" --epsilon-range "$range" --jobs 2 \
      --keep summary --out "$work/$mode" --force -q > /dev/null
    read -r wall user sys < "$work/t"
    awk -v m="$mode" -v i="$i" -v w="$wall" -v u="$user" -v s="$sys" 'BEGIN {
      printf "%s rep %d: wall %.2f s, cpu %.2f s, utilisation %.2f\n", m, i, w, u + s, (u + s) / w }'
    echo "$wall $(awk -v u="$user" -v s="$sys" 'BEGIN { print u + s }')" >> "$work/times"
  done
  wall=$(cut -d' ' -f1 "$work/times" | median)
  cpu=$(cut -d' ' -f2 "$work/times" | median)
  runs=$(($(wc -l < "$work/$mode/summary.csv") - 1))
  awk -v m="$mode" -v w="$wall" -v c="$cpu" -v n="$runs" 'BEGIN {
    printf "%s: %d runs, median wall %.2f s, median cpu %.2f s, utilisation %.2f, %.0f runs/h\n",
           m, n, w, c, c / w, 3600 * n / w }'
  "$replay" "$work/session" --mode "$mode" --epsilon-range "$range" --jobs 2 --keep samples \
    --out "$work/$mode-samples" --force -q > /dev/null
  cmp "$work/$mode/summary.csv" "$work/$mode-samples/summary.csv" \
    && echo "$mode: summary.csv identical to --keep samples" \
    || { echo "$mode: summary.csv differs from --keep samples" >&2; exit 1; }
done
