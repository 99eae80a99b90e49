#!/usr/bin/env bash
# Realtime 1 kHz sim capture for 60 s: wake latency p50/p99/p99.9/max,
# busy time and overruns, read from the session's summary. SCHED_FIFO and mlockall are used
# when permitted (fhc-capture says so when not).
#   bench/capture_realtime.sh [BUILD_DIR] [SECONDS]
set -euo pipefail
build=${1:-build}
seconds=${2:-60}
out=$(mktemp -d)/realtime
"$build/apps/fhc-capture" --exercise combined_reach --duration "$seconds" --pace realtime \
  --set safety.max_consecutive_overruns=1000000 --out "$out" -q || true
echo "realtime ${seconds} s at 1 kHz (combined_reach, sim backend):"
awk '/^summary:/{s=1; next} /^[a-z]/{s=0} s && /(latency_us|busy_us|overruns|samples|dropped)/' \
  "$out/session.yaml"
grep -A3 "kind: scheduling" "$out/session.yaml" || echo "  scheduling: SCHED_FIFO and mlockall granted"
rm -rf "$(dirname "$out")"
