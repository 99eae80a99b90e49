#!/usr/bin/env bash
# How fhc-fit's time and memory grow with the session: sim excitations of
# each duration (`fhc-fit excitation --duration D`, captured free-running with the
# neuro-fuzzy controllers and no coordinator, as README "fhc-fit" describes), plus a 20 s
# excitation followed by HOLD seconds of holding still (the 20 s trajectory captured with
# --duration 20+HOLD: the cuffs rest at its last point). Each session is captured once (not
# measured); `fhc-fit SESSION --out plant.yaml` (both robots, output error) runs REPS times
# under /usr/bin/time. Prints every run (wall, user+sys CPU, max RSS, verdict, segments
# used), a table of medians, and k, the exponent of time ∝ duration^k, pairwise and from a
# least-squares line through the log-log points of the plain excitations.
#
#   bench/fit_scaling.sh [BUILD_DIR] [REPS] [DURATIONS_S...]   (default build, 3, 20 200 1000)
#
# HOLD=S sets the hold (default 180; HOLD=0 skips that case). Disk: ~0.4 MB per second of
# session in $TMPDIR (1000 s: ~0.4 GB), removed at the end. The load average is printed
# before and after: quote it with the numbers.
set -euo pipefail
here="$(cd "$(dirname "$0")/.." && pwd)"
# shellcheck source=bench/lib.sh
source "$here/bench/lib.sh"
build="${1:-$here/build}"
reps="${2:-3}"
shift $(($# >= 2 ? 2 : $#))
durations=("$@")
((${#durations[@]})) || durations=(20 200 1000)
hold="${HOLD:-180}"
capture="$build/apps/fhc-capture"
fit="$build/apps/fhc-fit"
bench_require "$capture" "$fit"
[[ -x /usr/bin/time ]] || { echo "fit_scaling.sh: /usr/bin/time missing (Debian: time)" >&2; exit 69; }
work="$(mktemp -d "${TMPDIR:-/tmp}/fhc_fit_scaling.XXXXXX")"
trap 'rm -rf "$work"' EXIT

echo "load average before: $(cut -d' ' -f1-3 /proc/loadavg)"

# capture NAME TRAJECTORY_DURATION CAPTURE_DURATION: the session $work/NAME.
capture_session() {
  local name="$1" traj="$2" dur="$3"
  "$fit" excitation --duration "$traj" --out "$work/exc$traj.csv" --force -q
  "$capture" --exercise "$work/exc$traj.csv" --coordinator none --pace free \
    --duration "$dur" --out "$work/$name" --force -q
}

# measure SESSION: one fit under /usr/bin/time; prints "wall cpu rss_kB exit segments".
measure() {
  local session="$1" status=0
  /usr/bin/time -f '%e %U %S %M' -o "$work/time" "$fit" "$session" --out "$work/plant.yaml" \
    --force > "$work/out" 2> "$work/err" || status=$?
  if ((status != 0 && status != 65)); then
    echo "fit_scaling.sh: fhc-fit $session failed (exit $status)" >&2
    cat "$work/err" >&2
    exit 1
  fi
  local used
  used=$({ grep -o 'segments: [0-9]* of [^:]*: [0-9]* used' "$work/out" || true; } |
    sed -E 's/segments: ([0-9]+) of .*: ([0-9]+) used/\2\/\1/' | paste -sd, -)
  read -r wall user sys kb < <(tail -n 1 "$work/time")
  echo "$wall $(awk -v u="$user" -v s="$sys" 'BEGIN { print u + s }') $kb $status ${used:-none}"
}

cases=()
for d in "${durations[@]}"; do
  capture_session "s$d" "$d" "$d"
  cases+=("s$d")
done
if ((hold > 0)); then
  capture_session "hold" 20 $((20 + hold))
  cases+=("hold")
fi

printf '%-14s %8s %8s %9s %8s  %s\n' case "wall s" "CPU s" "RSS MB" verdict "segments used/total (robot 1,2)" \
  > "$work/table"
for c in "${cases[@]}"; do
  : > "$work/wall"; : > "$work/cpu"; : > "$work/rss"
  for ((i = 1; i <= reps; ++i)); do
    read -r wall cpu kb status used < <(measure "$work/$c")
    verdict=$([[ $status == 0 ]] && echo accepted || echo rejected)
    echo "$c rep $i: ${wall} s wall, ${cpu} s CPU, ${kb} kB, $verdict, segments $used"
    echo "$wall" >> "$work/wall"
    echo "$cpu" >> "$work/cpu"
    echo "$kb" >> "$work/rss"
  done
  label="$c"
  [[ $c == hold ]] && label="20+${hold} hold"
  [[ $c == s* ]] && label="${c#s} s"
  w=$(bench_median < "$work/wall")
  echo "$c $w $(bench_median < "$work/cpu")" >> "$work/medians"
  printf '%-14s %8.2f %8.2f %9.1f %8s  %s\n' "$label" "$w" "$(bench_median < "$work/cpu")" \
    "$(bench_median < "$work/rss" | awk '{ print $1 * 1.024e-3 }')" "$verdict" "$used" >> "$work/table"
done
echo "load average after: $(cut -d' ' -f1-3 /proc/loadavg)"
echo "medians of $reps:"
cat "$work/table"

# k: pairwise between consecutive durations and the least-squares slope of log t on log D.
awk -v list="${durations[*]}" '
  BEGIN { n = split(list, d, " ") }
  { wall[$1] = $2; cpu[$1] = $3 }
  END {
    for (i = 2; i <= n; ++i) {
      a = "s" d[i - 1]; b = "s" d[i]
      printf "k %s -> %s s: wall %.3f, CPU %.3f\n", d[i - 1], d[i],
        log(wall[b] / wall[a]) / log(d[i] / d[i - 1]), log(cpu[b] / cpu[a]) / log(d[i] / d[i - 1])
    }
    if (n >= 2) {
      for (m = 0; m < 2; ++m) {
        sx = sy = sxx = sxy = 0
        for (i = 1; i <= n; ++i) {
          x = log(d[i]); y = log(m == 0 ? wall["s" d[i]] : cpu["s" d[i]])
          sx += x; sy += y; sxx += x * x; sxy += x * y
        }
        slope[m] = (n * sxy - sx * sy) / (n * sxx - sx * sx)
      }
      printf "k (least squares over %s s): wall %.3f, CPU %.3f\n", list, slope[0], slope[1]
    }
    if (("hold" in wall) && (("s" d[1]) in wall))
      printf "hold / %s s: wall %.2fx, CPU %.2fx\n", d[1], wall["hold"] / wall["s" d[1]],
        cpu["hold"] / cpu["s" d[1]]
  }' "$work/medians"
