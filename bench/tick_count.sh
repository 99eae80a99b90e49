#!/usr/bin/env bash
# Instructions per rig period and per closed-loop tick (callgrind, differences of two runs
# so setup cancels). Deterministic: the same build gives the same numbers on any load.
#   bench/tick_count.sh [BUILD_DIR]
set -euo pipefail
here="$(cd "$(dirname "$0")/.." && pwd)"
build="${1:-$here/build}"
tool="$build/bench/tick_count"
[[ -x "$tool" ]] || { echo "tick_count.sh: $tool not built" >&2; exit 66; }
ir() {
  valgrind --tool=callgrind --callgrind-out-file=/dev/null "$tool" "$@" 2>&1 |
    sed -n 's/.*Collected : \([0-9]*\).*/\1/p'
}
a=$(ir rig 2000); b=$(ir rig 4000)
echo "rig period: $(( (b - a) / 2000 )) instructions"
a=$(ir exercise 5); b=$(ir exercise 10)
echo "closed-loop tick: $(( (b - a) / 5000 )) instructions"
