#!/usr/bin/env bash
# The cohort Snakemake workflow (scripts/cohort/Snakefile) run locally with `snakemake
# --cores 2` on a small cohort (4 sessions of 2 subjects × 2 coordinators × 5 ε in 3 shards):
#  - the merged summary equals one fhc-replay over the manifest, byte for byte, and the
#    figures of each grouping and the cohort table are made;
#  - resumable: a shard's summary and one of its runs deleted and nothing downstream made
#    (a shard job lost midway),
#    the workflow run again recomputes that one run only and merges to the same summary; a
#    third run has nothing to do.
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
eps="0.5,1,1.5,2,3"
fhc_cohort_setup "$bin" "$scratch" 4 "$eps" crisp,fuzzy
fhc_cohort_config "$scratch/config.yaml" "$scratch" "$eps" crisp,fuzzy 3 "$bin"
work="$scratch/work"
snake=(snakemake -s "$here/../../scripts/cohort/Snakefile" --directory "$work"
       --configfile "$scratch/config.yaml" --cores 2 --printshellcmds)
"${snake[@]}" >"$scratch/snakemake1.log" 2>&1 || { cat "$scratch/snakemake1.log"; fhc_cohort_fail "snakemake"; }
fhc_cohort_check "$work" "$scratch" 40
grep -q '14 runs computed, 0 kept' "$work/logs/shard_1.log" ||
  fhc_cohort_fail "shard 1: $(cat "$work/logs/shard_1.log")"

# As if shard 2's job had died mid-run (so nothing after it ran): its summary and one of its
# runs missing, no merge, figures or table. Only that run is redone.
rm -r "$work/shards/2/summary.csv" "$work/cohort" "$work/figures" "$work/table"
victim="$(find "$work/shards/2" -mindepth 1 -maxdepth 1 -type d -name '*eps*' | sort | head -n1)"
rm -r "$victim"
"${snake[@]}" >"$scratch/snakemake2.log" 2>&1 || { cat "$scratch/snakemake2.log"; fhc_cohort_fail "snakemake (resume)"; }
grep -q '1 runs computed, 12 kept from an earlier sweep, of 13' "$work/logs/shard_2.log" ||
  fhc_cohort_fail "resumed shard 2: $(cat "$work/logs/shard_2.log")"
[ -d "$victim" ] || fhc_cohort_fail "the lost run was not recomputed"
fhc_cohort_check "$work" "$scratch" 40
snakemake -s "$here/../../scripts/cohort/Snakefile" --directory "$work" \
  --configfile "$scratch/config.yaml" --cores 2 --dry-run >"$scratch/snakemake3.log" 2>&1
grep -q 'Nothing to be done' "$scratch/snakemake3.log" ||
  fhc_cohort_fail "a finished workflow has work left: $(cat "$scratch/snakemake3.log")"
echo "cohort workflow: 40 runs in 3 shards equal the single-process sweep; resume recomputed 1 run"
rm -rf "$scratch"
