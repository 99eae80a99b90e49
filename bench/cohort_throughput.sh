#!/usr/bin/env bash
# Cohort throughput, summary-only: SESSIONS sim sessions of DURATION s (two subjects, in a
# manifest) × the ε list, signal and closed replay with --keep summary, as one workflow shard
# computes them (fhc-replay --manifest --jobs 2). Prints every repetition (wall, user+sys
# CPU), the medians, bytes per run (the run directories and summary.csv on disk, du -sb) and
# runs per second, and projects a cohort of 200 sessions × 50 ε (10,000 runs) on 2 cores and
# on N nodes of 2 cores (shards are independent: the projection divides by N; reading each
# session once per shard is in the measured time).
#
#   bench/cohort_throughput.sh [BUILD_DIR] [REPS] [SESSIONS] [EPS_RANGE] [DURATION]
#   (defaults: build, 3, 8, 0.5:0.5:10 (20 ε), 20 s)
set -euo pipefail
here="$(cd "$(dirname "$0")/.." && pwd)"
# shellcheck source=lib.sh
source "$here/bench/lib.sh"
build="${1:-$here/build}"
reps="${2:-3}"
sessions="${3:-8}"
range="${4:-0.5:0.5:10}"
duration="${5:-20}"
capture="$build/apps/fhc-capture"
replay="$build/apps/fhc-replay"
bench_require "$capture" "$replay"
work="$(mktemp -d "${TMPDIR:-/tmp}/fhc_cohort_throughput.XXXXXX")"
trap 'rm -rf "$work"' EXIT
echo "session,subject" > "$work/manifest.csv"
for ((i = 0; i < sessions; ++i)); do
  subject="P0$((i % 2 + 1))"
  "$capture" --exercise elbow_flexion --pace free --duration "$duration" -q \
    --set "subject.id=$subject" --out "$work/s$i"
  echo "s$i,$subject" >> "$work/manifest.csv"
done

for mode in signal closed; do
  : > "$work/times"
  for ((i = 1; i <= reps; ++i)); do
    rm -rf "$work/out_$mode"
    /usr/bin/time -f "%e %U %S" -o "$work/t" \
      "$replay" --manifest "$work/manifest.csv" --mode "$mode" --epsilon-range "$range" \
      --jobs 2 --keep summary --out "$work/out_$mode" -q > /dev/null
    read -r wall user sys < "$work/t"
    cpu=$(awk -v u="$user" -v s="$sys" 'BEGIN { printf "%.2f", u + s }')
    echo "$mode rep $i: wall ${wall} s, cpu ${cpu} s"
    echo "$wall $cpu" >> "$work/times"
  done
  runs=$(($(wc -l < "$work/out_$mode/summary.csv") - 1))
  bytes=$(du -sb "$work/out_$mode" | cut -f1)
  wall=$(cut -d' ' -f1 "$work/times" | bench_median)
  cpu=$(cut -d' ' -f2 "$work/times" | bench_median)
  awk -v m="$mode" -v runs="$runs" -v bytes="$bytes" -v wall="$wall" -v cpu="$cpu" 'BEGIN {
    rps = runs / wall
    printf "%s: %d runs, median wall %.2f s, median cpu %.2f s: %.1f runs/s, %.3f CPU s/run, %.1f kB/run\n",
      m, runs, wall, cpu, rps, cpu / runs, bytes / runs / 1000
    n = 10000
    printf "%s: 200 sessions x 50 eps (%d runs): %.0f s (%.1f min) on 2 cores, %.1f GB;", m, n,
      n / rps, n / rps / 60, n * bytes / runs / 1e9
    split("4 10 50", nodes, " ")
    for (k = 1; k <= 3; ++k) printf " %d nodes x 2 cores %.0f s;", nodes[k], n / rps / nodes[k]
    printf "\n"
  }'
done
