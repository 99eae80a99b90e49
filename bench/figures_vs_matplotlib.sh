#!/usr/bin/env bash
# The paper's Figs. 8-15 from two 20 s sim sessions (elbow flexion without and with the fuzzy
# coordinator): `fhc-plot paper --figures fig08..fig15 --format png` against the same 8
# figures drawn by bench/paper_figures_matplotlib.py (pandas read_csv + matplotlib Agg, PNG,
# same size and dpi). The two alternate, REPS runs each, whole processes timed (interpreter
# and library start-up included on both sides: that is what a user waits for). Prints every
# run, the medians and the ratio. Bar: fhc >= 5x faster.
#
#   bench/figures_vs_matplotlib.sh [BUILD_DIR] [REPS]   (default build, 5)
#
# Needs python3-pandas, python3-matplotlib, python3-yaml (Debian; PYTHON=... picks another
# interpreter than /usr/bin/python3); exits 69 naming them.
set -euo pipefail
here="$(cd "$(dirname "$0")/.." && pwd)"
# shellcheck source=bench/lib.sh
source "$here/bench/lib.sh"
build="${1:-$here/build}"
reps="${2:-5}"
capture="$build/apps/fhc-capture"
plot="$build/apps/fhc-plot"
bench_require "$capture" "$plot"
python="${PYTHON:-/usr/bin/python3}"
"$python" -c 'import pandas, matplotlib, yaml' 2> /dev/null || {
  echo "figures_vs_matplotlib.sh: needs python3-pandas python3-matplotlib python3-yaml" \
    "(apt-get install -y --no-install-recommends python3-pandas python3-matplotlib python3-yaml)" >&2
  exit 69
}
work="$(mktemp -d "${TMPDIR:-/tmp}/fhc_figures_vs_mpl.XXXXXX")"
trap 'rm -rf "$work"' EXIT
"$capture" --exercise elbow_flexion --coordinator none --pace free --out "$work/S0" -q
"$capture" --exercise elbow_flexion --pace free --out "$work/S1" -q
figures=fig08_robot1_x_without,fig09_robot1_x_with,fig10_robot1_y_without,fig11_robot1_y_with
figures+=,fig12_robot2_x_without,fig13_robot2_x_with,fig14_robot2_y_without,fig15_robot2_y_with
: > "$work/fhc" ; : > "$work/mpl"
for ((i = 1; i <= reps; ++i)); do
  rm -rf "$work/out_fhc" "$work/out_mpl"
  read -r f_wall f_user f_sys < <(bench_measure "%e %U %S" "$work" "$plot" paper \
    --without "$work/S0" --with "$work/S1" --figures "$figures" --format png \
    --out "$work/out_fhc" -q)
  read -r m_wall m_user m_sys < <(bench_measure "%e %U %S" "$work" "$python" \
    "$here/bench/paper_figures_matplotlib.py" "$work/S0" "$work/S1" "$work/out_mpl")
  n_fhc=$(find "$work/out_fhc" -name '*.png' | wc -l)
  n_mpl=$(find "$work/out_mpl" -name '*.png' | wc -l)
  [[ "$n_fhc" == 8 && "$n_mpl" == 8 ]] || {
    echo "figures_vs_matplotlib.sh: expected 8 PNGs each, got fhc $n_fhc, matplotlib $n_mpl" >&2
    exit 1
  }
  echo "rep $i: fhc-plot wall ${f_wall} s (cpu $(awk -v u="$f_user" -v s="$f_sys" 'BEGIN { print u + s }') s)," \
    "pandas+matplotlib wall ${m_wall} s (cpu $(awk -v u="$m_user" -v s="$m_sys" 'BEGIN { print u + s }') s)"
  echo "$f_wall" >> "$work/fhc"
  echo "$m_wall" >> "$work/mpl"
done
f=$(bench_median < "$work/fhc")
m=$(bench_median < "$work/mpl")
awk -v f="$f" -v m="$m" -v n="$reps" 'BEGIN {
  printf "medians of %d: fhc-plot %.3f s, pandas+matplotlib %.3f s: fhc %.1fx faster\n", n, f, m, m / f }'
echo "load average: $(cut -d' ' -f1-3 /proc/loadavg)"
