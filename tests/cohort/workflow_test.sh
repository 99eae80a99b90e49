#!/usr/bin/env bash
# The cohort Snakemake workflow (scripts/cohort/Snakefile) run locally with `snakemake
# --cores 2` on a small cohort (4 sessions of 2 subjects × 2 coordinators × 5 ε in 3 shards),
# the whole pipeline switched on: fit the rig (fhc-fit --manifest on an excitation capture),
# closed replay of the shards on the fitted plant, merge, figures, table, tune per subject
# (fhc-tune --manifest --subject, each subject's second session held out, a tiny budget) and
# the cohort report:
#  - the merged summary equals one fhc-replay --manifest --mode closed over the same
#    manifest (the fitted plant) byte for byte, and the shards' runs name that plant;
#  - the plant is the fit's (accepted), each subject has a tune, and the report lists the
#    figures, the cohort table, each tune's held-out result and marks what is not trustworthy;
#  - resumable: a shard's summary and one of its runs deleted and nothing downstream made
#    (a shard job lost midway), the workflow run again recomputes that one run only (no fit
#    or tune again) and merges to the same summary; a third run has nothing to do.
#
#   workflow_test.sh BIN_DIR SCRATCH_DIR
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
bin="$(cd "$1" && pwd)"
scratch="$2"
# shellcheck source=cohort_lib.sh
source "$here/cohort_lib.sh"
command -v snakemake >/dev/null || fhc_cohort_fail "snakemake is not installed (scripts/deps.sh)"
rm -rf "$scratch"
mkdir -p "$scratch"
eps="0.1,0.2,0.3,0.4,0.5"
# The rig: the shipped excitation captured (arm detached), fitted by the workflow into
# rigs/rig1/plant.yaml.
mkdir -p "$scratch/sessions/rigs"
"$bin/fhc-capture" --exercise excitation --coordinator none --pace free -q \
  -o "$scratch/sessions/rigs/exc1" || fhc_cohort_fail "excitation capture"
printf 'session,plant\nrigs/exc1,rigs/rig1/plant.yaml\n' >"$scratch/sessions/rigs.csv"
fhc_cohort_sessions "$bin" "$scratch" 4 rigs/rig1/plant.yaml
fhc_cohort_config "$scratch/config.yaml" "$scratch" "$eps" crisp,fuzzy 3 "$bin" closed
cat >>"$scratch/config.yaml" <<CONFIG
fit: true
fit_manifest: $scratch/sessions/rigs.csv
tune: true
tune_threads: 1
tune_args: ["--set", "solver.max_iterations=1", "--set", "solver.threads=1"]
CONFIG
work="$scratch/work"
snake=(snakemake -s "$here/../../scripts/cohort/Snakefile" --directory "$work"
       --configfile "$scratch/config.yaml" --cores 2 --printshellcmds)
"${snake[@]}" >"$scratch/snakemake1.log" 2>&1 || { cat "$scratch/snakemake1.log" "$work"/logs/*.log; fhc_cohort_fail "snakemake"; }
plant="$scratch/sessions/rigs/rig1/plant.yaml"
grep -q '^verdict: accepted' "$plant" || fhc_cohort_fail "the fitted plant: $(head -20 "$plant")"
# The oracle: one process over the manifest, on the plant the workflow fitted.
fhc_cohort_single "$bin" "$scratch" "$eps" crisp,fuzzy closed
fhc_cohort_check "$work" "$scratch" 40
grep -q '14 runs computed, 0 kept' "$work/logs/shard_1.log" ||
  fhc_cohort_fail "shard 1: $(cat "$work/logs/shard_1.log")"
run="$(find "$work/shards/1" -mindepth 1 -maxdepth 1 -type d -name '*eps*' | sort | head -n1)"
grep -q "$plant" "$run/session.yaml" || fhc_cohort_fail "$run did not run on the fitted plant"
# Tunes and the report.
for s in P01 P02; do
  [ -s "$work/tune/$s/coordinator.yaml" ] || fhc_cohort_fail "no tune of $s"
  grep -q '^Held-out objective: \(improved\|NOT improved\)' "$work/tune/$s/report.md" ||
    fhc_cohort_fail "tune $s was not validated on its held-out session"
  grep -q "| tune/$s | " "$work/report.md" || fhc_cohort_fail "the report has no row of tune $s"
done
for f in subject/sweep_tracking subject/sweep_coordination cohort/sweep_tracking; do
  grep -q "figures/$f.png" "$work/report.md" || fhc_cohort_fail "the report does not index $f"
done
grep -q '^## Cohort table' "$work/report.md" || fhc_cohort_fail "no cohort table in the report"
grep -q "| P01 | stroke | closed | fuzzy |" "$work/report.md" || fhc_cohort_fail "no P01 row in the report"
grep -q "| $plant | .* | accepted | robot 1 |" "$work/report.md" || fhc_cohort_fail "no plant in the report"
# Whatever a tune did not improve is marked at the top of both files.
for s in P01 P02; do
  if grep -q '^Held-out objective: NOT improved' "$work/tune/$s/report.md"; then
    grep -q "tune $s: the held-out objective was NOT improved" "$work/report.md" ||
      fhc_cohort_fail "tune $s NOT improved but not marked"
  fi
done
grep -q 'data-figures-loaded\|<img alt="subject/sweep_tracking"' "$work/report.html" ||
  fhc_cohort_fail "report.html has no figures"

# As if shard 2's job had died mid-run (so nothing after it ran): its summary and one of its
# runs missing, no merge, figures or table. Only that run is redone.
rm -r "$work/shards/2/summary.csv" "$work/cohort" "$work/figures" "$work/table"
victim="$(find "$work/shards/2" -mindepth 1 -maxdepth 1 -type d -name '*eps*' | sort | head -n1)"
rm -r "$victim"
"${snake[@]}" >"$scratch/snakemake2.log" 2>&1 || { cat "$scratch/snakemake2.log"; fhc_cohort_fail "snakemake (resume)"; }
grep -q '1 runs computed, 12 kept from an earlier sweep, of 13' "$work/logs/shard_2.log" ||
  fhc_cohort_fail "resumed shard 2: $(cat "$work/logs/shard_2.log")"
! grep -q '^rule \(fit\|tune\):' "$scratch/snakemake2.log" ||
  fhc_cohort_fail "the resume fitted or tuned again: $(grep '^rule' "$scratch/snakemake2.log")"
[ -s "$work/report.html" ] || fhc_cohort_fail "no report after the resume"
[ -d "$victim" ] || fhc_cohort_fail "the lost run was not recomputed"
fhc_cohort_check "$work" "$scratch" 40
snakemake -s "$here/../../scripts/cohort/Snakefile" --directory "$work" \
  --configfile "$scratch/config.yaml" --cores 2 --dry-run >"$scratch/snakemake3.log" 2>&1
grep -q 'Nothing to be done' "$scratch/snakemake3.log" ||
  fhc_cohort_fail "a finished workflow has work left: $(cat "$scratch/snakemake3.log")"
echo "cohort workflow: fit, 40 closed runs in 3 shards equal the single-process sweep, 2 tunes, report; resume recomputed 1 run"
rm -rf "$scratch"
