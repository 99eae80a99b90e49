#!/usr/bin/env bash
# ctest packaging.consumer: fhc used as an installed package by a project outside it.
#  1. a shared-library build of this source tree (tests, benchmarks off) that builds only
#     fhc_coord and what it links;
#  2. `cmake --install --component` of just those components (scripts/dep-graph.sh --closure)
#     and of the package files ("cmake") into a temp prefix;
#  3. tests/packaging/consumer (find_package(fhc REQUIRED COMPONENTS coord)) configured with
#     Ceres, OpenCV and yaml-cpp disabled, built and run; its binary must not need them;
#  4. find_package(fhc COMPONENTS nonexistent) must fail naming it, a component that is not
#     installed must fail naming what is missing, and find_package(fhc) without components
#     must load the installed ones.
#
#   consumer-test.sh SOURCE_DIR WORK_DIR [GENERATOR [CXX_COMPILER [COMPILER_LAUNCHER]]]
#
# The temp dir is made under WORK_DIR (in the build tree, where ccache's base_dir makes the
# objects of one run hits for the next) and removed at the end; FHC_PACKAGING_KEEP=1 keeps it.
set -euo pipefail
if [ $# -lt 2 ]; then
  sed -n '2,17p' "${BASH_SOURCE[0]}" | sed 's/^# \{0,1\}//' >&2
  exit 64
fi
source_dir="$(cd "$1" && pwd)"
mkdir -p "$2"
work_dir="$(cd "$2" && pwd)"
generator="${3:-Ninja}"
cxx="${4:-}"
launcher="${5:-}"
if [ -z "$launcher" ] && command -v ccache > /dev/null; then launcher=ccache; fi
jobs="${FHC_PACKAGING_JOBS:-2}"

tmp="$(mktemp -d "$work_dir/consumer-test.XXXXXX")"
cleanup() {
  if [ "${FHC_PACKAGING_KEEP:-0}" = 1 ]; then
    echo "kept $tmp"
  else
    rm -rf "$tmp"
  fi
}
trap cleanup EXIT
build="$tmp/fhc-build"
prefix="$tmp/prefix"

fail() {
  echo "FAIL: $*" >&2
  exit 1
}
# run NAME COMMAND...: COMMAND's output goes to $tmp/NAME.log, shown when it fails.
run() {
  local name="$1"
  shift
  if ! "$@" > "$tmp/$name.log" 2>&1; then
    cat "$tmp/$name.log" >&2
    fail "$name: $*"
  fi
}
step() { printf '[%3ds] %s\n' "$SECONDS" "$*"; }

common=(-G "$generator" -DCMAKE_BUILD_TYPE=Release)
if [ -n "$cxx" ]; then common+=(-DCMAKE_CXX_COMPILER="$cxx"); fi
if [ -n "$launcher" ]; then common+=(-DCMAKE_CXX_COMPILER_LAUNCHER="$launcher"); fi
# What the consumer of fhc::coord must not need.
not_needed=(-DCMAKE_DISABLE_FIND_PACKAGE_Ceres=ON -DCMAKE_DISABLE_FIND_PACKAGE_OpenCV=ON
            -DCMAKE_DISABLE_FIND_PACKAGE_yaml-cpp=ON)

step "configure fhc (shared libraries) in $build"
run configure cmake -S "$source_dir" -B "$build" "${common[@]}" -DBUILD_SHARED_LIBS=ON \
  -DFHC_BUILD_TESTS=OFF -DFHC_BUILD_BENCH=OFF -DCMAKE_INSTALL_PREFIX="$prefix"

step "build fhc_coord and what it links"
run build cmake --build "$build" --target fhc_coord --parallel "$jobs"

read -r -a components <<< "$("$source_dir/scripts/dep-graph.sh" --closure coord "$build")"
step "install components: ${components[*]} cmake"
for component in "${components[@]}" cmake; do
  run "install-$component" cmake --install "$build" --component "$component"
done

config="$(find "$prefix" -name fhcConfig.cmake)"
[ -n "$config" ] || fail "no fhcConfig.cmake installed under $prefix"
cmake_dir="$(dirname "$config")"
lib_dir="$(dirname "$(dirname "$cmake_dir")")"
installed="$(find "$cmake_dir" -name 'fhc_*Targets.cmake' -printf '%f\n' \
  | sed 's/^fhc_\(.*\)Targets.cmake$/\1/' | sort | xargs)"
expected="$(printf '%s\n' "${components[@]}" | sort | xargs)"
[ "$installed" = "$expected" ] || fail "installed target files for '$installed', expected '$expected'"
if grep -n -E -e '-W(all|error)|-fsanitize|build_flags' "$cmake_dir"/*.cmake; then
  fail "the installed targets carry fhc's build flags to their consumers"
fi
# shellcheck disable=SC2016  # a literal $ORIGIN
grep -q 'R.*PATH.*\$ORIGIN/\.\./' <<<"$(readelf -d "$lib_dir/libfhc_coord.so")" \
  || fail "libfhc_coord.so has no \$ORIGIN-relative RUNPATH: $(readelf -d "$lib_dir/libfhc_coord.so" | grep PATH)"

step "configure, build and run tests/packaging/consumer (Ceres, OpenCV, yaml-cpp disabled)"
run consumer-configure cmake -S "$source_dir/tests/packaging/consumer" -B "$tmp/consumer" \
  "${common[@]}" -DCMAKE_PREFIX_PATH="$prefix" "${not_needed[@]}"
run consumer-build cmake --build "$tmp/consumer" --parallel "$jobs"
consumer="$tmp/consumer/fhc_consumer"
"$consumer" || fail "fhc_consumer: the coordinator step is wrong"

needed="$(readelf -d "$consumer" | sed -n 's/.*(NEEDED).*\[\(.*\)\]/\1/p' | xargs)"
echo "fhc_consumer NEEDED: $needed"
case " $needed " in
  *" libfhc_coord.so"*) ;;
  *) fail "fhc_consumer does not link the shared libfhc_coord" ;;
esac
loaded="$(ldd "$consumer")"
if grep -E -i 'ceres|opencv|yaml-cpp' <<< "$loaded"; then
  fail "fhc_consumer loads Ceres, OpenCV or yaml-cpp"
fi
if grep 'not found' <<< "$loaded"; then fail "fhc_consumer misses libraries"; fi
grep -q "libfhc_fuzzy.*=> $lib_dir/" <<< "$loaded" \
  || fail "libfhc_fuzzy is not loaded from the install prefix: $loaded"

step "find_package(fhc) with an unknown, a missing and no component"
find_only=(cmake -S "$source_dir/tests/packaging/find-only" "${common[@]}"
           -DCMAKE_PREFIX_PATH="$prefix" "${not_needed[@]}")
if "${find_only[@]}" -B "$tmp/unknown" -DFHC_COMPONENTS="coord;nonexistent" > "$tmp/unknown.log" 2>&1; then
  fail "find_package(fhc COMPONENTS coord nonexistent) succeeded"
fi
# CMake wraps the message: match on the log with its line breaks folded. (grep -q reads
# here-strings, not pipes: under pipefail a grep -q that exits at its first match fails the
# pipeline when the writer then gets SIGPIPE.)
folded() { tr -s ' \n' '  ' < "$1"; }
grep -q "unknown component 'nonexistent'" <<<"$(folded "$tmp/unknown.log")" \
  || { cat "$tmp/unknown.log"; fail "no clear message for an unknown component"; }
grep -A3 "unknown component" "$tmp/unknown.log" | sed 's/^/  | /'
if "${find_only[@]}" -B "$tmp/missing" -DFHC_COMPONENTS=plot > "$tmp/missing.log" 2>&1; then
  fail "find_package(fhc COMPONENTS plot) succeeded with plot not installed"
fi
grep -q "component 'plot' needs component(s) .* plot, which are not installed" \
  <<<"$(folded "$tmp/missing.log")" \
  || { cat "$tmp/missing.log"; fail "no clear message for a component that is not installed"; }
run default "${find_only[@]}" -B "$tmp/default"
grep "imported targets:" "$tmp/default.log" | sed 's/^-- /  /'
for target in fhc::core fhc::fuzzy fhc::coord; do
  grep -q "imported targets:.* $target\b" "$tmp/default.log" || fail "find_package(fhc) did not load $target"
done
if grep -q "imported targets:.*fhc::\(plot\|ident\|session\)\b" "$tmp/default.log"; then
  fail "find_package(fhc) defined targets of components that are not installed"
fi

step "ok"
