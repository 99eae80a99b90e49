#!/usr/bin/env bash
# The reproduction's report page in a real browser (ctest ReportPageChromium):
#
#   report-page-test.sh SOURCE_DIR BIN_DIR WORK_DIR
#
# Runs scripts/reproduce-paper.sh --quick with the tools in BIN_DIR into WORK_DIR/out, checks
# that OUT/report.html references no other file and no network address, opens it in headless
# Chromium (Debian chromium, installed here when missing) and requires from the DOM it dumps
# after the load event: as many <figure> images as OUT/figures has SVGs, every one decoded
# (naturalWidth > 0, a non-empty box), no script error; and no console error or blocked
# request in Chromium's log. Then takes a 1280×4000 screenshot (WORK_DIR/report.png) and
# checks it is a PNG of that size. Chromium is started in its own process group and that
# group (its PID) is killed at the end if it is still running.
set -euo pipefail
src="$1"
bin="$2"
work="$3"
fail() { echo "report-page-test: FAIL: $*" >&2; exit 1; }

# shellcheck source=../../scripts/deps.sh
source "$src/scripts/deps.sh"
fhc_install_packages "${FHC_BROWSER_PACKAGES[@]}" || fail "cannot install ${FHC_BROWSER_PACKAGES[*]}"
browser="$(command -v chromium)" || fail "chromium is not installed"

rm -rf "$work"
mkdir -p "$work"
out="$work/out"
start=$(date +%s.%N)
bash "$src/scripts/reproduce-paper.sh" --quick --bin "$bin" "$out" >"$work/reproduce.log" 2>&1 ||
  { tail -n 40 "$work/reproduce.log" >&2; fail "reproduce-paper.sh --quick failed"; }
echo "reproduce-paper.sh --quick: $(awk -v a="$start" -v b="$(date +%s.%N)" 'BEGIN { printf "%.1f", b - a }') s"
page="$out/report.html"
[ -s "$page" ] || fail "$page missing"

# Self-contained: every src/href is a data: URI or an in-page anchor; no url(...) in styles.
if grep -Eo '(src|href)="[^"]*"' "$page" | grep -Ev '^(src="data:|href="#)' | head -5 | grep .; then
  fail "report.html references another file or the network (above)"
fi
grep -q 'url(' "$page" && fail "report.html has a url(...) reference"
svgs=$(find "$out/figures" -name '*.svg' | wc -l)
[ "$svgs" -ge 12 ] || fail "only $svgs SVG figures in $out/figures"

pids=()
cleanup() {
  local p
  for p in "${pids[@]}"; do kill -- "-$p" 2>/dev/null || true; done
}
trap cleanup EXIT
# Runs chromium in its own session (process group = its PID) with `timeout_s` to finish.
run_browser() {
  local timeout_s="$1" log="$2" stdout="$3"
  shift 3
  local profile
  profile="$(mktemp -d "$work/profile.XXXXXX")"
  setsid "$browser" --headless --no-sandbox --disable-gpu --disable-quic --no-first-run \
    --disable-background-networking --disable-component-update --disable-sync \
    --user-data-dir="$profile" --enable-logging=stderr --v=0 "$@" >"$stdout" 2>"$log" &
  local pid=$!
  pids+=("$pid")
  local waited=0
  while kill -0 "$pid" 2>/dev/null; do
    if [ "$waited" -ge $((timeout_s * 10)) ]; then
      kill -- "-$pid" 2>/dev/null || true
      fail "chromium $* did not finish in $timeout_s s"
    fi
    sleep 0.1
    waited=$((waited + 1))
  done
  wait "$pid" || fail "chromium $* exited with $? (log: $log)"
  kill -- "-$pid" 2>/dev/null || true  # any helper it left behind
}

run_browser 60 "$work/dom.log" "$work/dom.html" --virtual-time-budget=10000 --dump-dom "file://$page"
html_tag="$(grep -o '<html[^>]*>' "$work/dom.html" | head -1)"
echo "DOM: $html_tag"
attr() { sed -n "s/.* $1=\"\\([0-9]*\\)\".*/\\1/p" <<<"$html_tag"; }
figures="$(attr data-figures)"
loaded="$(attr data-figures-loaded)"
errors="$(attr data-errors)"
[ -n "$figures" ] && [ -n "$loaded" ] || fail "the page's load check did not run (no data-figures)"
[ "$figures" = "$svgs" ] || fail "$figures figures on the page, $svgs SVG files"
[ "$loaded" = "$figures" ] || fail "only $loaded of $figures figures decoded"
[ "$errors" = 0 ] || fail "$errors script errors on the page"
# Console messages (errors, CSP violations of a blocked request) are logged as CONSOLE lines.
if grep -E 'CONSOLE|Uncaught|Refused to|net::ERR' "$work/dom.log"; then
  fail "console errors or blocked requests (above)"
fi

rm -f "$work/report.png"
run_browser 60 "$work/shot.log" "$work/shot.out" --window-size=1280,4000 --hide-scrollbars \
  --virtual-time-budget=10000 --screenshot="$work/report.png" "file://$page"
[ -s "$work/report.png" ] || fail "no screenshot"
# The PNG signature and the IHDR width and height (big-endian, bytes 16-23).
[ "$(od -An -tx1 -N8 "$work/report.png" | tr -d ' \n')" = 89504e470d0a1a0a ] ||
  fail "the screenshot is not a PNG"
read -r w h < <(od -An -tu1 -j16 -N8 "$work/report.png" |
  awk '{ print $1 * 16777216 + $2 * 65536 + $3 * 256 + $4, $5 * 16777216 + $6 * 65536 + $7 * 256 + $8 }')
size="${w}x${h}"
[ "$size" = 1280x4000 ] || fail "screenshot is $size, expected 1280x4000"
echo "report-page-test: ok: $loaded/$figures figures loaded, no console errors; screenshot $work/report.png ($size)"
