#!/usr/bin/env bash
# Peak resident memory (max RSS) and wall time of `fhc-plot export SESSION --out S.mat` (the
# streamed MATLAB v7.3 export) for sessions of each duration, to show memory does not grow
# with the session. Each session is a free-running capture of the elbow flexion, recorded
# once (not measured); the export runs REPS times under /usr/bin/time -f '%M %e'. Prints every
# repetition and a table of medians (MB = 10^6 bytes).
#
#   bench/export_memory.sh [BUILD_DIR] [REPS] [DURATIONS_S...]   (default build, 3, 60 600 3600)
#
# BEFORE_BUILD=DIR also runs DIR's fhc-plot export on the same sessions (a "before" column;
# a build that reads the session whole needs ~1.2 kB per row: 4.4 GB for 3600 s).
# Disk: ~0.4 MB per second of session for samples.csv plus ~0.45 MB per second for the .mat
# (3600 s: ~3 GB) in $TMPDIR, removed at the end.
set -euo pipefail
here="$(cd "$(dirname "$0")/.." && pwd)"
# shellcheck source=bench/lib.sh
source "$here/bench/lib.sh"
build="${1:-$here/build}"
reps="${2:-3}"
shift $(($# >= 2 ? 2 : $#))
durations=("$@")
((${#durations[@]})) || durations=(60 600 3600)
capture="$build/apps/fhc-capture"
plot="$build/apps/fhc-plot"
bench_require "$capture" "$plot"
before="${BEFORE_BUILD:+$BEFORE_BUILD/apps/fhc-plot}"
[[ -z "$before" ]] || bench_require "$before"
work="$(mktemp -d "${TMPDIR:-/tmp}/fhc_export_memory.XXXXXX")"
trap 'rm -rf "$work"' EXIT

# Runs `PLOT export SESSION` under /usr/bin/time; prints "max-RSS-kB wall-s .mat-bytes".
measure() {
  local tool="$1" session="$2"
  rm -f "$work/s.mat"
  echo "$(bench_measure '%M %e' "$work" "$tool" export "$session" --out "$work/s.mat" -q)" \
    "$(stat -c %s "$work/s.mat")"
}

header='%-8s %9s %11s %9s %8s %9s'
row='%-8s %9d %11.1f %9.1f %8.2f %9.1f'
if [[ -n "$before" ]]; then
  header+=' %10s %9s'
  row+=' %10.1f %9.2f'
fi
# shellcheck disable=SC2059
printf "$header\n" session rows "samples MB" "RSS MB" "wall s" "mat MB" \
  ${before:+"before RSS" "before s"} > "$work/table"
for d in "${durations[@]}"; do
  session="$work/s$d"
  "$capture" --exercise elbow_flexion --pace free --duration "$d" --out "$session" --force -q
  rows=$(($(wc -l < "$session/samples.csv") - 1))
  csv_bytes=$(stat -c %s "$session/samples.csv")
  : > "$work/rss" ; : > "$work/wall" ; : > "$work/brss" ; : > "$work/bwall"
  for ((i = 1; i <= reps; ++i)); do
    read -r kb s bytes < <(measure "$plot" "$session")
    echo "${d} s rep $i: ${kb} kB, ${s} s, .mat ${bytes} bytes"
    echo "$kb" >> "$work/rss"
    echo "$s" >> "$work/wall"
    if [[ -n "$before" ]]; then
      read -r bkb bs _ < <(measure "$before" "$session")
      echo "${d} s rep $i before: ${bkb} kB, ${bs} s"
      echo "$bkb" >> "$work/brss"
      echo "$bs" >> "$work/bwall"
    fi
  done
  args=("$d s" "$rows" "$(awk -v b="$csv_bytes" 'BEGIN { print b / 1e6 }')"
    "$(bench_median < "$work/rss" | awk '{ print $1 * 1.024e-3 }')"
    "$(bench_median < "$work/wall")" "$(awk -v b="$bytes" 'BEGIN { print b / 1e6 }')")
  if [[ -n "$before" ]]; then
    args+=("$(bench_median < "$work/brss" | awk '{ print $1 * 1.024e-3 }')"
      "$(bench_median < "$work/bwall")")
  fi
  # shellcheck disable=SC2059
  printf "$row\n" "${args[@]}" >> "$work/table"
  rm -rf "$session" "$work/s.mat"
done
echo "medians of $reps (max RSS, wall):"
cat "$work/table"
