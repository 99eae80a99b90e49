#!/usr/bin/env bash
# Each tool records only the shared libraries its own command uses (apps link with
# --as-needed and call their own Run…, not the registry): fhc-capture and fhc-replay start
# without OpenCV, cairo, matio or Ceres' solvers, fhc-fit and fhc-tune without OpenCV, cairo
# or matio, and fhc-plot without OpenCV's image codecs. Loading OpenCV's ~150 libraries cost every tool ~0.2 s per start (a sweep of
# short signal runs, or a workflow of many small jobs, pays it each time).
#
#   tool_libraries_test.sh BUILD_DIR
set -euo pipefail
apps="$1/apps"
status=0
needed() { objdump -p "$apps/$1" | awk '$1 == "NEEDED" { print $2 }'; }
refuse() {  # TOOL PATTERN...: TOOL must not need a library matching any PATTERN
  local tool="$1" lib pattern
  shift
  local libs
  libs="$(needed "$tool")"
  [[ -n "$libs" ]] || { echo "FAIL: objdump found no NEEDED entries in $apps/$tool"; exit 1; }
  for pattern in "$@"; do
    while read -r lib; do
      if [[ "$lib" == $pattern ]]; then
        echo "FAIL: $tool needs $lib"
        status=1
      fi
    done <<< "$libs"
  done
  echo "$tool: $(wc -l <<< "$libs") libraries: $(tr '\n' ' ' <<< "$libs")"
}
for tool in fhc-capture fhc-replay; do
  refuse "$tool" 'libopencv*' 'libcairo*' 'libmatio*' 'libceres*' 'libcholmod*'
done
for tool in fhc-fit fhc-tune; do
  refuse "$tool" 'libopencv*' 'libcairo*' 'libmatio*'
done
# fhc-plot writes PNG through libpng, not OpenCV's imgcodecs (~140 libraries with GDAL).
refuse fhc-plot 'libopencv_imgcodecs*' 'libgdal*'
# fhc-plot draws: it must still have what it draws with (the check above is not vacuous).
plot_libs="$(needed fhc-plot)"
for lib in libopencv_core libcairo libmatio libpng; do
  grep -q "^$lib" <<< "$plot_libs" || { echo "FAIL: fhc-plot does not need $lib"; status=1; }
done
# The libraries they no longer record were not needed: both still run.
for tool in fhc-capture fhc-replay; do
  "$apps/$tool" --help > /dev/null
done
exit "$status"
