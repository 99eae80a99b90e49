# Sourced by the bench/*.sh scripts: what they share.
#
#   bench_require TOOL...        exit 66 naming the first tool that is not built
#   ... | bench_median           the median of the numbers on stdin (one per line)
bench_require() {
  local tool
  for tool in "$@"; do
    [[ -x "$tool" ]] || { echo "$(basename "$0"): $tool not built" >&2; exit 66; }
  done
}
bench_median() {
  sort -g | awk '{ v[NR] = $1 } END { print (NR % 2) ? v[(NR + 1) / 2] : (v[NR / 2] + v[NR / 2 + 1]) / 2 }'
}
