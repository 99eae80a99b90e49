#!/usr/bin/env bash
# ctest packaging.dependency_rules: the fhc library graph keeps DESIGN §2's directions.
#   check-deps.sh BUILD_DIR
# The forbidden links, all here: "FROM TO [except LIB...]", FROM '*' meaning every library.
# scripts/dep-graph.sh checks each through other libraries too (plot -> ident -> rig breaks
# "plot rig"), so a rule cannot be dodged by a detour.
set -euo pipefail
rules=(
  '* cli except commands'  # only lib/commands (and the apps) parse command lines
  'plot ident'             # plot draws the traces it is given; it does not fit plants
  'ident rig'              # identification does not run the capture loop's runtime
  'plot rig'               # plot uses session and coord only
)
args=()
for rule in "${rules[@]}"; do args+=(--forbid "$rule"); done
exec "$(dirname "${BASH_SOURCE[0]}")/../../scripts/dep-graph.sh" "${args[@]}" "$@"
