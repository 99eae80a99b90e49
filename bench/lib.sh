# Sourced by the bench/*.sh scripts: what they share.
#
#   bench_build_runs "$@"        BUILD_DIR and RUNS from the script's first two arguments
#                                (defaults: $here/build, 3) into $build and $runs
#   bench_scratch                a scratch directory in $out, removed when the script exits
#   bench_start NAME DETAIL      print "NAME: load average at start L1 L5 L15, N cores, DETAIL"
#   bench_require TOOL...        exit 66 naming the first tool that is not built
#   ... | bench_median           the median of the numbers on stdin (one per line)
#   bench_measure FMT DIR CMD... run CMD (stdout discarded) under /usr/bin/time -f FMT and
#                                print time's line; a failing CMD prints itself and its
#                                stderr and exits 1 (DIR holds the scratch files)
bench_build_runs() {
  build="${1:-$here/build}"
  runs="${2:-3}"
}
bench_scratch() {
  out="$(mktemp -d)"
  trap 'rm -rf "$out"' EXIT
}
bench_start() {
  echo "$1: load average at start $(cut -d' ' -f1-3 /proc/loadavg), $(nproc) cores, $2"
}
bench_require() {
  local tool
  for tool in "$@"; do
    [[ -x "$tool" ]] || { echo "$(basename "$0"): $tool not built" >&2; exit 66; }
  done
}
bench_median() {
  sort -g | awk '{ v[NR] = $1 } END { print (NR % 2) ? v[(NR + 1) / 2] : (v[NR / 2] + v[NR / 2 + 1]) / 2 }'
}
bench_measure() {
  local format="$1" dir="$2"
  shift 2
  [[ -x /usr/bin/time ]] || { echo "$(basename "$0"): /usr/bin/time missing (Debian: time)" >&2; exit 69; }
  /usr/bin/time -f "$format" -o "$dir/bench_time" "$@" > /dev/null 2> "$dir/bench_err" || {
    echo "$(basename "$0"): failed: $*" >&2
    cat "$dir/bench_err" >&2
    exit 1
  }
  tail -n 1 "$dir/bench_time"
}
