# Sourced by the cohort workflow tests: a small cohort recorded on the simulated rig and the
# single-process sweep the workflow's merged summary must equal.
#
#   fhc_cohort_setup BIN DIR SESSIONS EPSILONS COORDS  # DIR/sessions/manifest.csv, DIR/single/
#   fhc_cohort_sessions BIN DIR SESSIONS [PLANT]    # only the sessions and their manifest
#   fhc_cohort_single BIN DIR EPSILONS COORDS [MODE]  # only the oracle sweep, DIR/single/
#   fhc_cohort_config FILE DIR EPSILONS COORDS SHARDS BIN [MODE]  # a workflow config for that cohort
#   fhc_cohort_check WORK DIR ROWS                  # the workflow's outputs against DIR/single
fhc_cohort_fail() { echo "FAIL: $*" >&2; exit 1; }

# SESSIONS sessions of 2 s (each its own noise seed), alternately of subjects P01 and P02 (p01/day1, p02/day1,
# p01/day2, ...), in DIR/sessions/manifest.csv. With PLANT (relative to DIR/sessions) the
# manifest also has the plant column (every row PLANT) and tags: the rows after each subject's
# first day are tagged validate (held out by fhc-tune).
fhc_cohort_sessions() {
  local bin="$1" dir="$2" n="$3" plant="${4:-}" i subject day tags
  mkdir -p "$dir/sessions"
  if [ -n "$plant" ]; then
    echo "session,subject,plant,tags" >"$dir/sessions/manifest.csv"
  else
    echo "session,subject" >"$dir/sessions/manifest.csv"
  fi
  for ((i = 0; i < n; i++)); do
    subject="P0$((i % 2 + 1))"
    day="day$((i / 2 + 1))"
    "$bin/fhc-capture" --exercise elbow_flexion -d 2 --pace free -q \
      --set "subject.id=$subject" --set subject.group=stroke --set "sim.seed=$((i + 1))" \
      -o "$dir/sessions/${subject,,}/$day" || fhc_cohort_fail "capture $subject/$day"
    if [ -n "$plant" ]; then
      tags=""
      [ "$i" -ge 2 ] && tags=validate
      echo "${subject,,}/$day,$subject,$plant,$tags" >>"$dir/sessions/manifest.csv"
    else
      echo "${subject,,}/$day,$subject" >>"$dir/sessions/manifest.csv"
    fi
  done
}

# One fhc-replay over DIR/sessions/manifest.csv into DIR/single (the oracle).
fhc_cohort_single() {
  local bin="$1" dir="$2" eps="$3" coords="$4" mode="${5:-signal}"
  "$bin/fhc-replay" --manifest "$dir/sessions/manifest.csv" --epsilon "$eps" --mode "$mode" \
    --coordinator "$coords" --keep summary --jobs 2 -q -o "$dir/single" ||
    fhc_cohort_fail "single-process sweep"
}

fhc_cohort_setup() {
  fhc_cohort_sessions "$1" "$2" "$3"
  fhc_cohort_single "$1" "$2" "$4" "$5"
}

fhc_cohort_config() {
  local file="$1" dir="$2" eps="$3" coords="$4" shards="$5" bin="$6" mode="${7:-signal}"
  cat >"$file" <<CONFIG
manifest: $dir/sessions/manifest.csv
mode: $mode
coordinators: "$coords"
epsilon: "$eps"
shards: $shards
jobs_per_shard: 1
mem_mb_per_shard: 200
runtime_min_per_shard: 10
groups: [subject, cohort]
threshold_percent: 1
bin: $bin
CONFIG
}

# The workflow's outputs in WORK against the single-process sweep in DIR/single.
fhc_cohort_check() {
  local work="$1" dir="$2" rows="$3" g f
  cmp "$work/cohort/summary.csv" "$dir/single/summary.csv" ||
    fhc_cohort_fail "merged summary differs from the single-process sweep"
  [ "$(($(wc -l <"$work/cohort/summary.csv") - 1))" -eq "$rows" ] ||
    fhc_cohort_fail "merged summary has $(wc -l <"$work/cohort/summary.csv") lines, want $rows rows"
  for g in subject cohort; do
    for f in sweep_tracking sweep_coordination; do
      [ -s "$work/figures/$g/$f.png" ] && [ -s "$work/figures/$g/$f.svg" ] ||
        fhc_cohort_fail "no figure $g/$f"
    done
  done
  grep -q '^P01,stroke,[a-z]*,fuzzy,' "$work/table/cohort.csv" ||
    fhc_cohort_fail "no P01 fuzzy row in the cohort table"
  grep -q '^(all),' "$work/table/cohort.csv" || fhc_cohort_fail "no (all) row in the cohort table"
  grep -q '^# Cohort table of ' "$work/table/cohort.md" || fhc_cohort_fail "no cohort.md"
}
