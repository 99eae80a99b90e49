# Sourced by the cohort workflow tests: a small cohort recorded on the simulated rig and the
# single-process sweep the workflow's merged summary must equal.
#
#   fhc_cohort_setup BIN DIR SESSIONS EPSILONS COORDS  # DIR/sessions/manifest.csv, DIR/single/
#   fhc_cohort_config FILE DIR EPSILONS COORDS SHARDS BIN  # a workflow config for that cohort
#   fhc_cohort_check WORK DIR ROWS                  # the workflow's outputs against DIR/single
fhc_cohort_fail() { echo "FAIL: $*" >&2; exit 1; }

# SESSIONS sessions of 2 s (each its own noise seed), alternately of subjects P01 and P02 (p01/day1, p02/day1,
# p01/day2, ...), in a manifest; then one fhc-replay over the manifest (the oracle).
fhc_cohort_setup() {
  local bin="$1" dir="$2" n="$3" eps="$4" coords="$5" i subject day
  mkdir -p "$dir/sessions"
  echo "session,subject" >"$dir/sessions/manifest.csv"
  for ((i = 0; i < n; i++)); do
    subject="P0$((i % 2 + 1))"
    day="day$((i / 2 + 1))"
    "$bin/fhc-capture" --exercise elbow_flexion -d 2 --pace free -q \
      --set "subject.id=$subject" --set subject.group=stroke --set "sim.seed=$((i + 1))" \
      -o "$dir/sessions/${subject,,}/$day" || fhc_cohort_fail "capture $subject/$day"
    echo "${subject,,}/$day,$subject" >>"$dir/sessions/manifest.csv"
  done
  "$bin/fhc-replay" --manifest "$dir/sessions/manifest.csv" --epsilon "$eps" \
    --coordinator "$coords" --keep summary --jobs 2 -q -o "$dir/single" ||
    fhc_cohort_fail "single-process sweep"
}

fhc_cohort_config() {
  local file="$1" dir="$2" eps="$3" coords="$4" shards="$5" bin="$6"
  cat >"$file" <<CONFIG
manifest: $dir/sessions/manifest.csv
mode: signal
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
  grep -q '^P01,stroke,signal,fuzzy,' "$work/table/cohort.csv" ||
    fhc_cohort_fail "no P01 fuzzy row in the cohort table"
  grep -q '^(all),' "$work/table/cohort.csv" || fhc_cohort_fail "no (all) row in the cohort table"
  grep -q '^# Cohort table of ' "$work/table/cohort.md" || fhc_cohort_fail "no cohort.md"
}
