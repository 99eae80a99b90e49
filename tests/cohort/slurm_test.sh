#!/usr/bin/env bash
# The cohort workflow on a real single-node Slurm : this
# script writes a slurm.conf for localhost into a scratch directory, starts munged, slurmctld
# and slurmd from Debian's munge and slurm-wlm there (their own socket, ports, state, spool
# and log files: nothing of a system Slurm or munge is used or touched), runs the workflow
# with `snakemake --slurm` on 4 sessions × 12 ε × 1 coordinator in 4 shards (each shard one
# sbatch job), checks the merged summary equals one single-process fhc-replay row for row
# (byte for byte) and that each shard ran as a Slurm job, and stops every daemon it started
# by its PID (trap on exit).
#
#   slurm_test.sh BIN_DIR SCRATCH_DIR
# Exit 77 (ctest: skipped) when not root: slurmd and munged here run as root (SlurmUser=root).
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
bin="$(cd "$1" && pwd)"
scratch="$2"
if [ "$(id -u)" -ne 0 ]; then
  echo "SKIP: the single-node Slurm test starts slurmd and munged as root; run it as root (CI does)"
  exit 77
fi
# shellcheck source=cohort_lib.sh
source "$here/cohort_lib.sh"
missing=()
for p in slurm-wlm munge snakemake; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "installing ${missing[*]} from Debian" >&2
  apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq \
    --no-install-recommends "${missing[@]}" >/dev/null || fhc_cohort_fail "apt-get install ${missing[*]}"
fi

rm -rf "$scratch"
s="$scratch/slurm"
mkdir -p "$s/state" "$s/spool" "$s/log" "$s/munge"
chmod 700 "$s/munge"
pids=()
stop_daemons() {
  local pid
  for pid in "${pids[@]}"; do kill "$pid" 2>/dev/null || true; done
  for pid in "${pids[@]}"; do
    for _ in $(seq 50); do kill -0 "$pid" 2>/dev/null || break; sleep 0.1; done
    kill -KILL "$pid" 2>/dev/null || true
  done
}
trap stop_daemons EXIT

# munged with its own key and socket, in the foreground (its PID is ours to stop).
dd if=/dev/urandom of="$s/munge/munge.key" bs=1024 count=1 status=none
chmod 400 "$s/munge/munge.key"
socket="$s/munge/munge.socket"
munged --foreground --force --key-file="$s/munge/munge.key" --socket="$socket" \
  --pid-file="$s/munge/munged.pid" --log-file="$s/log/munged.log" \
  --seed-file="$s/munge/munged.seed" 2>"$s/log/munged.stderr" &
pids+=($!)
for _ in $(seq 50); do [ -S "$socket" ] && break; sleep 0.1; done
[ -S "$socket" ] || fhc_cohort_fail "munged did not start: $(cat "$s/log/munged.stderr" "$s/log/munged.log" 2>/dev/null)"

# Ports of this run (two runs at once must not meet); the node as slurmd -C sees it.
port=$((20000 + ($$ % 10000) * 2))
node="$(slurmd -C | head -n1 | sed -e 's/^NodeName=[^ ]*/NodeName=localhost/' -e 's/ *UpTime=.*//')"
export SLURM_CONF="$s/slurm.conf"
cat >"$SLURM_CONF" <<CONF
ClusterName=fhctest
SlurmctldHost=localhost
SlurmctldPort=$port
SlurmdPort=$((port + 1))
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
AuthInfo=socket=$socket
CredType=cred/munge
StateSaveLocation=$s/state
SlurmdSpoolDir=$s/spool
SlurmctldPidFile=$s/slurmctld.pid
SlurmdPidFile=$s/slurmd.pid
SlurmctldLogFile=$s/log/slurmctld.log
SlurmdLogFile=$s/log/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
SchedulerType=sched/backfill
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
MpiDefault=none
SwitchType=switch/none
ReturnToService=2
MinJobAge=600
SlurmctldTimeout=30
SlurmdTimeout=30
$node State=UNKNOWN
PartitionName=fhc Nodes=localhost Default=YES MaxTime=INFINITE State=UP
CONF
slurmctld -D -i -f "$SLURM_CONF" >"$s/log/slurmctld.stderr" 2>&1 &
pids+=($!)
slurmd -D -N localhost -f "$SLURM_CONF" >"$s/log/slurmd.stderr" 2>&1 &
pids+=($!)
for _ in $(seq 150); do
  state="$(sinfo -h -n localhost -o %T 2>/dev/null || true)"
  [ "$state" = "idle" ] && break
  sleep 0.2
done
[ "$state" = "idle" ] || fhc_cohort_fail "the node is '$state', not idle: $(tail -n 20 "$s"/log/slurm*.log "$s"/log/*.stderr)"
echo "slurm up: $(sinfo -h -o '%P %D %c %T')"

eps="0.5,1,1.5,2,2.5,3,3.5,4,4.5,5,5.5,6"
fhc_cohort_setup "$bin" "$scratch" 4 "$eps" fuzzy
fhc_cohort_config "$scratch/config.yaml" "$scratch" "$eps" fuzzy 4 "$bin"
work="$scratch/work"
# snakemake --slurm reads $USER (to guess an account); a CI shell may not set it.
export USER="${USER:-$(id -un)}"
# The shards as Slurm jobs: status polled once a second (snakemake's --slurm default is
# once in 30 s), 4 shards may be queued at once (2 run at a time on 2 CPUs).
snakemake -s "$here/../../scripts/cohort/Snakefile" --directory "$work" \
  --configfile "$scratch/config.yaml" --slurm --jobs 4 --max-status-checks-per-second 1 \
  --default-resources slurm_partition=fhc runtime=10 mem_mb=200 --latency-wait 5 \
  >"$scratch/snakemake.log" 2>&1 || {
  cat "$scratch/snakemake.log"
  tail -n 30 "$s"/log/*.log
  fhc_cohort_fail "snakemake --slurm"
}
# Each shard was a Slurm job that completed (slurmctld keeps finished jobs MinJobAge s).
jobs="$(grep -c 'has been submitted with SLURM jobid' "$scratch/snakemake.log" || true)"
[ "$jobs" -eq 4 ] || fhc_cohort_fail "$jobs Slurm jobs submitted, want 4: $(cat "$scratch/snakemake.log")"
completed="$(scontrol show job 2>/dev/null | grep -c 'JobState=COMPLETED' || true)"
[ "$completed" -eq 4 ] || fhc_cohort_fail "$completed Slurm jobs COMPLETED, want 4: $(scontrol show job)"
fhc_cohort_check "$work" "$scratch" 48
echo "slurm: 48 runs in 4 Slurm jobs (shards) equal the single-process sweep row for row"
stop_daemons
trap - EXIT
rm -rf "$scratch"
