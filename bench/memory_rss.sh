#!/usr/bin/env bash
# Peak resident memory (max RSS, /usr/bin/time -f %M) of the three tools whose memory used to
# grow with the session: fhc-capture (--pace free) recording a session of each duration,
# fhc-replay --mode signal (3 ε, --keep summary, --jobs 2) and fhc-plot session on it. Prints
# every repetition and a table of medians in MB (10^6 bytes).
#
#   bench/memory_rss.sh [BUILD_DIR] [REPS] [DURATIONS_S...]   (default build, 3, 60 600 1800)
#
# Disk: a 1 kHz session takes ~0.4 MB per second of samples.csv (1800 s: ~0.75 GB) in
# $TMPDIR, removed at the end.
set -euo pipefail
here="$(cd "$(dirname "$0")/.." && pwd)"
# shellcheck source=bench/lib.sh
source "$here/bench/lib.sh"
build="${1:-$here/build}"
reps="${2:-3}"
shift $(($# >= 2 ? 2 : $#))
durations=("$@")
((${#durations[@]})) || durations=(60 600 1800)
capture="$build/apps/fhc-capture"
replay="$build/apps/fhc-replay"
plot="$build/apps/fhc-plot"
bench_require "$capture" "$replay" "$plot"
work="$(mktemp -d "${TMPDIR:-/tmp}/fhc_memory_rss.XXXXXX")"
trap 'rm -rf "$work"' EXIT
median() { bench_median; }

# Runs "$@" under /usr/bin/time; prints its max RSS in kB (the command must succeed).
rss_kb() { bench_measure %M "$work" "$@"; }

printf '%-10s %12s %12s %12s\n' "session" "capture MB" "replay MB" "plot MB" > "$work/table"
for d in "${durations[@]}"; do
  session="$work/s$d"
  : > "$work/capture" ; : > "$work/replay" ; : > "$work/plot"
  for ((i = 1; i <= reps; ++i)); do
    c=$(rss_kb "$capture" --exercise elbow_flexion --pace free --duration "$d" --out "$session" \
      --force -q)
    r=$(rss_kb "$replay" "$session" --mode signal --epsilon 1,2,3 --keep summary --jobs 2 \
      --out "$work/replay_out" --force -q)
    rm -rf "$work/plot_out"
    p=$(rss_kb "$plot" session "$session" --out "$work/plot_out" -q)
    echo "${d} s rep $i: capture ${c} kB, replay ${r} kB, plot ${p} kB"
    echo "$c" >> "$work/capture"
    echo "$r" >> "$work/replay"
    echo "$p" >> "$work/plot"
  done
  awk -v d="$d" -v c="$(median < "$work/capture")" -v r="$(median < "$work/replay")" \
    -v p="$(median < "$work/plot")" \
    'BEGIN { printf "%-10s %12.1f %12.1f %12.1f\n", d " s", c * 1.024e-3, r * 1.024e-3, p * 1.024e-3 }' \
    >> "$work/table"
  rm -rf "$session" "$work/replay_out" "$work/plot_out"
done
echo "medians of $reps (max RSS):"
cat "$work/table"
