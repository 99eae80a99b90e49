#!/usr/bin/env bash
# kill -9 trials (README "Faults and signals"): SIGKILL at random times during a realtime
# capture and during a closed-loop sweep, then every reader on what is left.
#
#   bench/kill_trials.sh [BUILD_DIR] [TRIALS] [SEED]     (default build, 20, random seed)
#
# Capture: each trial records combined_reach in real time and is killed 0.15-3 s after
# its session opened. Lost data = (kill time - session start_time_utc, which is tick 0's)
# - t of the last row on disk - the loop's lag at that row (its wake-up latency): what the
# loop had logged and the file does not hold. Corrupt rows = rows of samples.csv whose
# field count is not the header's, other than a torn last line; the session must then read
# back (unfinished) through fhc-replay (--allow-unfinished) and fhc-plot session.
# Sweep: each trial starts a 12-run closed sweep, kills it at a random time, resumes it
# (--resume), and compares summary.csv with an uninterrupted sweep byte for byte; "runs
# recomputed" counts the runs the kill cost (computed by the resume although they had been
# started before the kill).
# Exit 1 if any trial loses more than 100 ms, leaves a corrupt row, or a reader or the
# resume fails; prints every trial and the median / max lost.
set -euo pipefail
here="$(cd "$(dirname "$0")/.." && pwd)"
build="${1:-$here/build}"
trials="${2:-20}"
seed="${3:-$RANDOM}"
bin="$build/apps"
for tool in fhc-capture fhc-replay fhc-plot fhc-fit; do
  [[ -x "$bin/$tool" ]] || { echo "kill_trials.sh: $bin/$tool not built" >&2; exit 66; }
done
work="$(mktemp -d "${TMPDIR:-/tmp}/fhc_kill_trials.XXXXXX")"
trap 'rm -rf "$work"' EXIT
RANDOM=$seed
echo "kill_trials: $trials trials each, seed $seed"
fail=0
now() { date +%s.%N; }
median() { sort -g | awk '{ v[NR] = $1 } END { print (NR % 2) ? v[(NR + 1) / 2] : (v[NR / 2] + v[NR / 2 + 1]) / 2 }'; }

# --- realtime capture ----------------------------------------------------------------------
: > "$work/lost"
for ((i = 1; i <= trials; ++i)); do
  s="$work/capture$i"
  after_ms=$((150 + RANDOM % 2851))
  "$bin/fhc-capture" --exercise combined_reach --duration 6 --pace realtime --out "$s" -q \
    --set safety.max_consecutive_overruns=1000000 2> "$work/capture.err" &
  pid=$!
  for ((w = 0; w < 200; ++w)); do [[ -s "$s/session.yaml" ]] && break; sleep 0.05; done
  [[ -s "$s/session.yaml" ]] || { echo "capture $i: no session.yaml after 10 s" >&2; cat "$work/capture.err" >&2; exit 1; }
  sleep "$(awk -v ms="$after_ms" 'BEGIN { printf "%.3f", ms / 1000 }')"
  killed_at=$(now)
  kill -KILL "$pid"
  wait "$pid" 2> /dev/null && { echo "capture $i: ended before the kill (raise --duration)" >&2; exit 1; } || true
  start=$(sed -n 's/^ *start_time_utc: *"\{0,1\}\([^"]*\)"\{0,1\}$/\1/p' "$s/session.yaml" | head -1)
  start_epoch=$(date -d "$start" +%s.%N)
  # Field counts: the header's, for every row but a torn last line.
  read -r rows corrupt torn last_t last_lat < <(awk -F, '
    NR == 1 { n = NF; for (i = 1; i <= NF; ++i) if ($i == "latency_us") lc = i; next }
    { if (prev != "") { rows++; if (pnf != n) corrupt++; else { lt = pt; ll = pl } }
      prev = $0; pnf = NF; pt = $1; pl = $lc }
    END { if (prev != "") { if (pnf == n) { rows++; lt = pt; ll = pl } else torn = 1 }
          printf "%d %d %d %s %s\n", rows, corrupt + 0, torn + 0, lt, ll }' "$s/samples.csv")
  # The loop's lag behind the wall clock at its last kept tick (its wake-up latency) is time
  # the loop had not yet reached, not data it logged and lost.
  lost_ms=$(awk -v k="$killed_at" -v s="$start_epoch" -v t="$last_t" -v l="$last_lat" \
    'BEGIN { printf "%.0f", (k - s - t - l * 1e-6) * 1000 }')
  lag_ms=$(awk -v l="$last_lat" 'BEGIN { printf "%.1f", l * 1e-3 }')
  echo "$lost_ms" >> "$work/lost"
  readers=ok
  "$bin/fhc-replay" "$s" --mode signal --epsilon 3 --allow-unfinished --keep summary \
    --out "$work/replay$i" -q > /dev/null 2>&1 || readers="fhc-replay failed"
  "$bin/fhc-plot" session "$s" --out "$work/plot$i" -q > /dev/null 2>&1 || readers="fhc-plot failed"
  printf 'capture %2d: killed %4d ms after open, %5d rows, last t %.3f s (loop lag %s ms), lost %4d ms, corrupt %d, torn %d, readers %s\n' \
    "$i" "$after_ms" "$rows" "$last_t" "$lag_ms" "$lost_ms" "$corrupt" "$torn" "$readers"
  if (( lost_ms > 100 )) || (( corrupt > 0 )) || [[ $readers != ok ]]; then fail=1; fi
  rm -rf "$s" "$work/replay$i" "$work/plot$i"
done
echo "capture: lost median $(median < "$work/lost") ms, max $(sort -g "$work/lost" | tail -1) ms over $trials trials"

# --- closed sweep --------------------------------------------------------------------------
"$bin/fhc-capture" --exercise elbow_flexion --duration 12 --pace free --out "$work/s12" -q
sweep=("$bin/fhc-replay" "$work/s12" --mode closed --epsilon-range 1:1:6 --coordinator crisp,fuzzy
       --jobs 2 --keep summary)
t0=$(now)
"${sweep[@]}" --out "$work/reference" -q > /dev/null
full_ms=$(awk -v a="$t0" -v b="$(now)" 'BEGIN { printf "%.0f", (b - a) * 1000 }')
echo "sweep: uninterrupted 12 runs in $full_ms ms"
: > "$work/recomputed"
for ((i = 1; i <= trials; ++i)); do
  out="$work/sweep$i"
  after_ms=$((RANDOM % full_ms))
  "${sweep[@]}" --out "$out" -q > /dev/null 2>&1 &
  pid=$!
  sleep "$(awk -v ms="$after_ms" 'BEGIN { printf "%.3f", ms / 1000 }')"
  kill -KILL "$pid" 2> /dev/null || true
  wait "$pid" 2> /dev/null || true
  done_before=$({ find "$out" -mindepth 2 -maxdepth 2 -name summary.csv 2> /dev/null || true; } | wc -l)
  partial=$({ find "$out" -mindepth 1 -maxdepth 1 -name '.partial-*' 2> /dev/null || true; } | wc -l)
  if [[ -d "$out" ]]; then
    "${sweep[@]}" --out "$out" --resume -v > /dev/null 2> "$work/resume.err" || { echo "sweep $i: resume failed" >&2; cat "$work/resume.err" >&2; fail=1; }
  else
    "${sweep[@]}" --out "$out" > /dev/null 2> "$work/resume.err" || fail=1  # killed before it created --out
  fi
  computed=$(sed -n 's/.* \([0-9]*\) runs computed.*/\1/p' "$work/resume.err" | tail -1)
  same=yes
  cmp -s "$out/summary.csv" "$work/reference/summary.csv" || { same=no; fail=1; }
  echo "$partial" >> "$work/recomputed"
  printf 'sweep %2d: killed %5d ms in, %2d runs complete, %d in flight (recomputed), resume computed %s, summary identical %s\n' \
    "$i" "$after_ms" "$done_before" "$partial" "${computed:-all}" "$same"
  rm -rf "$out"
done
echo "sweep: runs in flight at the kill (recomputed on resume): median $(median < "$work/recomputed"), max $(sort -g "$work/recomputed" | tail -1) over $trials trials"
[[ $fail = 0 ]] && echo "kill_trials: all trials pass" || { echo "kill_trials: FAILED" >&2; exit 1; }
