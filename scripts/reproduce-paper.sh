#!/usr/bin/env bash
# The paper's experiment, end to end, on the simulated rig (the README's main-job command).
#
#   scripts/reproduce-paper.sh [OUT]              # default OUT = out/paper
#   scripts/reproduce-paper.sh --quick OUT        # shortened exercises (what CI runs)
#   scripts/reproduce-paper.sh --bin DIR OUT      # use tools already built in DIR (no build)
#
# Steps: install missing Debian packages, build fhc (Release), capture the default exercise
# (elbow flexion-extension with its sudden load change) without and with the fuzzy
# coordinator at ε = 3 mm, sweep ε with fhc-replay, identify the plant from an excitation
# capture with fhc-fit, tune the membership functions on the fitted plant with fhc-tune and
# compare tuned vs paper-shaped on a held-out exercise, render every figure with fhc-plot,
# and write OUT/report.html (one self-contained page: every figure inline, the tables, the
# provenance) and OUT/report.md (the same, figures as links) with fhc-plot report.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"

quick=0
bin=""
out=""
while [ $# -gt 0 ]; do
  case "$1" in
    --quick) quick=1; shift ;;
    --bin) bin="$2"; shift 2 ;;
    -h|--help) sed -n '2,15p' "${BASH_SOURCE[0]}" | sed 's/^# \{0,1\}//'; exit 0 ;;
    -*) echo "reproduce-paper.sh: error: unknown option '$1'" >&2; exit 64 ;;
    *) out="$1"; shift ;;
  esac
done
out="${out:-$here/out/paper}"

if [ -z "$bin" ]; then
  # shellcheck source=deps.sh
  source "$here/scripts/deps.sh"
  fhc_install_deps
  build="$here/build-release"
  cmake -S "$here" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release -DFHC_BUILD_TESTS=OFF >/dev/null
  cmake --build "$build" -j "$(nproc 2>/dev/null || echo 2)"
  bin="$build/apps"
fi
for tool in fhc-capture fhc-replay fhc-fit fhc-tune fhc-plot; do
  [ -x "$bin/$tool" ] || { echo "reproduce-paper.sh: error: $bin/$tool not found" >&2; exit 66; }
done

start=$(date +%s)
mkdir -p "$out"
sessions="$out/sessions"
figures="$out/figures"
mkdir -p "$sessions" "$figures"
step() { printf '\n== %s (%ds)\n' "$*" "$(( $(date +%s) - start ))"; }

if [ "$quick" = 1 ]; then
  # 12 s: through the load change at t = 10 s; the excitation is shortened too.
  dur=(--duration 12)
  excitation_dur=(--duration 12)
  tune_opts=(--set window.start=9 --set window.end=12 --set solver.max_iterations=3)
  eps_range="1:1:6"
else
  dur=()
  excitation_dur=()
  tune_opts=()
  eps_range="0.5:0.5:6"
fi

# The coordinator and ε of each captured session: the capture commands and the report's
# tables both read them from here.
eps_mm=3
declare -A captured_with=([without]=none [with]=fuzzy)
commands=()
run() { commands+=("$*"); "$@"; }
for s in without with; do
  step "capture: elbow flexion, coordinator ${captured_with[$s]}, ε = $eps_mm mm"
  run "$bin/fhc-capture" --exercise elbow_flexion --coordinator "${captured_with[$s]}" \
    --epsilon "$eps_mm" --pace free "${dur[@]}" --out "$sessions/$s" --force -q
done

step "replay: ε sweep in closed loop, crisp and fuzzy"
run "$bin/fhc-replay" "$sessions/with" --epsilon-range "$eps_range" --mode closed \
  --coordinator crisp,fuzzy --out "$out/sweep" --force -q

step "capture: excitation (arm detached) for identification"
run "$bin/fhc-capture" --exercise excitation --coordinator none --pace free "${excitation_dur[@]}" \
  --out "$sessions/excitation" --force -q
step "fit: plant parameters from the excitation"
run "$bin/fhc-fit" "$sessions/excitation" --out "$out/plant.yaml" --force -q

step "tune: membership functions on the fitted plant, held-out combined reach"
run "$bin/fhc-tune" --plant "$out/plant.yaml" --exercise elbow_flexion --exercise shoulder_sweep \
  --validate combined_reach "${tune_opts[@]}" --out "$out/tune" --force -q

step "plot: the paper's figures and the rest"
run "$bin/fhc-plot" paper --without "$sessions/without" --with "$sessions/with" --out "$figures" -q
run "$bin/fhc-plot" mf --out "$figures" -q
run "$bin/fhc-plot" sweep "$out/sweep/summary.csv" --out "$figures" -q
run "$bin/fhc-plot" fit "$out/plant.yaml" "$sessions/excitation" --out "$figures" -q

step "report"
# The metrics of the two captured sessions, from a signal replay at their own ε (signal mode
# recomputes nothing about the plant: for these sessions it reports the logged errors).
run "$bin/fhc-replay" "$sessions/without" "$sessions/with" --epsilon "$eps_mm" --mode signal \
  --coordinator fuzzy --out "$out/metrics" --force -q
# Provenance for the report: fhc's version and commit, the SHA-256 of every shipped config
# file the tools read (the data root they resolve: FHC_DATA_DIR, else this tree), and the
# commands in the order they ran (the report command itself last).
data_root="${FHC_DATA_DIR:-$here}"
commands+=("$bin/fhc-plot report $out -q")
{
  printf 'fhc version\t%s\n' "$("$bin/fhc-capture" --version | awk '{print $NF}')"
  printf 'git commit\t%s\n' "$(git -C "$here" describe --always --dirty --abbrev=10 2>/dev/null || echo unknown)"
  printf 'generated\t%s\n' "$(date -u +%Y-%m-%dT%H:%M:%SZ)"
  printf 'script\tscripts/reproduce-paper.sh%s\n' "$([ "$quick" = 1 ] && echo " --quick")"
  printf 'output directory\t%s\n' "$out"
  find "$data_root/configs" -type f -name '*.yaml' | LC_ALL=C sort | while read -r f; do
    printf 'config\t%s\t%s\n' "$(sha256sum "$f" | awk '{print $1}')" "$f"
  done
  for c in "${commands[@]}"; do printf 'command\t%s\n' "$c"; done
} > "$out/provenance.tsv.tmp"
mv -f "$out/provenance.tsv.tmp" "$out/provenance.tsv"
"$bin/fhc-plot" report "$out" -q

# The outputs must exist and be non-trivial: every paper figure, a report with its tables.
missing=0
for f in fig05_input_membership fig06_output_membership fig08_robot1_x_without fig09_robot1_x_with \
         fig10_robot1_y_without fig11_robot1_y_with fig12_robot2_x_without fig13_robot2_x_with \
         fig14_robot2_y_without fig15_robot2_y_with connection_error_with compensation_with; do
  for ext in png svg; do
    if [ ! -s "$figures/$f.$ext" ] || [ "$(stat -c %s "$figures/$f.$ext")" -lt 10000 ]; then
      echo "reproduce-paper.sh: error: $figures/$f.$ext is missing or suspiciously small" >&2
      missing=1
    fi
  done
done
grep -q "^| with |" "$out/report.md" && grep -q "^| with | closed | fuzzy |" "$out/report.md" &&
  grep -q "^| robot 1 | P1 |" "$out/report.md" && grep -q '<img alt="fig08_robot1_x_without"' "$out/report.html" ||
  { echo "reproduce-paper.sh: error: $out/report.md lacks its tables" >&2; missing=1; }
[ "$missing" = 0 ] || exit 70

step "done: $out/report.html and $out/report.md"
echo "figures: $(ls "$figures"/*.png | wc -l) PNG + $(ls "$figures"/*.svg 2>/dev/null | wc -l) SVG in $figures"
