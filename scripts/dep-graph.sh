#!/usr/bin/env bash
# The fhc library graph of a configured build: for each library, the fhc libraries it links
# itself (PUBLIC and PRIVATE), then every fhc library it links directly or through others.
#
#   scripts/dep-graph.sh [BUILD_DIR]                  # BUILD_DIR: $FHC_BUILD_DIR or build/
#   scripts/dep-graph.sh --closure coord [BUILD_DIR]  # coord and what it needs, dependencies
#                                                     # first: the components to install
#   scripts/dep-graph.sh --forbid 'plot ident' --forbid '* cli except commands' [BUILD_DIR]
#       prints the graph, then checks each rule "FROM TO [except LIB...]" (FROM '*': every
#       library but TO and the exceptions): FROM must not link TO, directly or through other
#       libraries. Each violation is printed with its path; exit 1 if there is one.
#
# The graph comes from BUILD_DIR/fhc-deps.txt, which configuring fhc writes
# (fhc_install_package in cmake/FhcHelpers.cmake); a build configured before it existed is
# re-configured once.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"

usage() {  # usage [EXIT_CODE]: 0 prints to stdout (--help), else to stderr
  if [ "${1:-64}" = 0 ]; then
    sed -n '2,15p' "${BASH_SOURCE[0]}" | sed 's/^# \{0,1\}//'
  else
    sed -n '2,15p' "${BASH_SOURCE[0]}" | sed 's/^# \{0,1\}//' >&2
  fi
  exit "${1:-64}"
}

closure=()
rules=()
build_dir=""
while [ $# -gt 0 ]; do
  case "$1" in
    --closure) [ $# -ge 2 ] || usage; closure+=("$2"); shift 2 ;;
    --forbid) [ $# -ge 2 ] || usage; rules+=("$2"); shift 2 ;;
    -h | --help) usage 0 ;;
    -*) echo "dep-graph.sh: error: unknown option '$1'" >&2; usage ;;
    *) [ -z "$build_dir" ] || usage; build_dir="$1"; shift ;;
  esac
done
build_dir="${build_dir:-${FHC_BUILD_DIR:-$here/build}}"
deps_file="$build_dir/fhc-deps.txt"
if [ ! -f "$deps_file" ]; then
  if [ -f "$build_dir/CMakeCache.txt" ]; then
    cmake "$build_dir" > /dev/null
  fi
  if [ ! -f "$deps_file" ]; then
    echo "dep-graph.sh: error: no $deps_file; configure first: cmake -S $here -B $build_dir" >&2
    exit 66
  fi
fi

# fhc-deps.txt lists the libraries in dependency order: "direct NAME DEPS...", "all NAME DEPS...".
libs=()
declare -A direct all
while read -r kind name rest; do
  case "$kind" in
    direct) libs+=("$name"); direct[$name]="$rest" ;;
    all) all[$name]="$rest" ;;
  esac
done < <(grep -v '^#' "$deps_file")

if [ ${#closure[@]} -gt 0 ]; then
  declare -A wanted
  for name in "${closure[@]}"; do
    if [ -z "${direct[$name]+known}" ]; then
      echo "dep-graph.sh: error: no library '$name' in $deps_file (there are: ${libs[*]})" >&2
      exit 65
    fi
    for dep in ${all[$name]} "$name"; do wanted[$dep]=1; done
  done
  out=()
  for name in "${libs[@]}"; do
    if [ -n "${wanted[$name]+yes}" ]; then out+=("$name"); fi
  done
  echo "${out[*]}"
  exit 0
fi

width=0
for name in "${libs[@]}"; do
  if [ "${#name}" -gt "$width" ]; then width=${#name}; fi
done
print_graph() {  # print_graph ARRAY_NAME
  local -n edges="$1"
  local name
  for name in "${libs[@]}"; do
    printf '  %-*s -> %s\n' "$width" "$name" "${edges[$name]}"
  done
}
echo "fhc libraries, each with the fhc libraries it links itself ($deps_file):"
print_graph direct
echo "and with every fhc library it links, directly or through others:"
print_graph all

[ ${#rules[@]} -gt 0 ] || exit 0

# A shortest chain of direct links from $1 to $2 ("plot -> ident -> rig").
link_path() {
  local from="$1" to="$2" node dep i=0
  local -A parent=(["$from"]="")
  local queue=("$from")
  while [ $i -lt ${#queue[@]} ]; do
    node="${queue[$i]}"
    i=$((i + 1))
    for dep in ${direct[$node]}; do
      [ -z "${parent[$dep]+seen}" ] || continue
      parent[$dep]="$node"
      queue+=("$dep")
      if [ "$dep" = "$to" ]; then
        local path="$to"
        node="$to"
        while [ "$node" != "$from" ]; do
          node="${parent[$node]}"
          path="$node -> $path"
        done
        echo "$path"
        return
      fi
    done
  done
}

echo "forbidden links:"
violations=0
for rule in "${rules[@]}"; do
  read -r -a words <<< "$rule"
  from="${words[0]}"
  to="${words[1]:-}"
  except=()
  if [ ${#words[@]} -gt 2 ]; then
    if [ "${words[2]}" != "except" ] || [ ${#words[@]} -lt 4 ]; then
      echo "dep-graph.sh: error: bad rule '$rule' (want 'FROM TO [except LIB...]')" >&2
      exit 64
    fi
    except=("${words[@]:3}")
  fi
  if [ -z "$to" ]; then
    echo "dep-graph.sh: error: bad rule '$rule' (want 'FROM TO [except LIB...]')" >&2
    exit 64
  fi
  if [ -z "${direct[$to]+known}" ]; then
    echo "  rule '$rule': no library '$to' in this build, nothing to check"
    continue
  fi
  sources=()
  if [ "$from" = "*" ]; then
    for name in "${libs[@]}"; do
      [ "$name" != "$to" ] || continue
      for skip in "${except[@]}"; do
        [ "$name" != "$skip" ] || continue 2
      done
      sources+=("$name")
    done
  elif [ -z "${direct[$from]+known}" ]; then
    echo "  rule '$rule': no library '$from' in this build, nothing to check"
    continue
  else
    sources=("$from")
  fi
  broken=0
  for name in "${sources[@]}"; do
    for dep in ${all[$name]}; do
      if [ "$dep" = "$to" ]; then
        echo "  VIOLATION of '$rule': $(link_path "$name" "$to")"
        broken=$((broken + 1))
      fi
    done
  done
  if [ $broken -eq 0 ]; then echo "  ok: '$rule'"; fi
  violations=$((violations + broken))
done
if [ $violations -gt 0 ]; then
  echo "dep-graph.sh: $violations forbidden link(s)" >&2
  exit 1
fi
