#!/usr/bin/env bash
# Starts the decentralized case in real time RUNS times, each a short run with an 8 s discovery
# timeout, and counts the launches that failed; keeps the log of each failed one (with Fast
# DDS's warnings, COOP_FASTDDS_LOG=warning) in OUT. docs/fastdds_versions.md, Shared memory on
# 3.1.2. In the Debian 13 root: scripts/test_debian13.sh --run "bash tests/manual/discovery_loop.sh 200"
#
#   tests/manual/discovery_loop.sh [RUNS [OUT [DOMAIN]]]    (200, /tmp/discovery_loop, 40)
set -uo pipefail
cd "$(dirname "$0")/../.."
runs=${1:-200}
out=${2:-/tmp/discovery_loop}
domain=${3:-40}
case $runs in '' | *[!0-9]*) echo "discovery_loop: error: RUNS '$runs' is not a count" >&2; exit 2 ;; esac
mkdir -p "$out"
failed=0
start=$(date +%s)
for i in $(seq 1 "$runs"); do
  log="$out/launch_$i.txt"
  COOP_FASTDDS_LOG=warning timeout 60 ./build/src/programs/coop launch scenarios/decentralized.yaml \
    --mode realtime --set timing.duration_s=0.3 --domain "$domain" --discovery-timeout 8 \
    --out "$out/run_$i" >"$log" 2>&1
  rc=$?
  if [ $rc -ne 0 ]; then
    failed=$((failed + 1))
    echo "discovery_loop: launch $i of $runs exited $rc: $(grep -m1 'discovery incomplete' "$log" | cut -c1-200)"
  else
    rm -rf "$log" "$out/run_$i"
  fi
  [ $((i % 50)) -eq 0 ] && echo "discovery_loop: $i of $runs launches, $failed failed ($(( $(date +%s) - start )) s)"
done
echo "discovery_loop: $failed of $runs launches failed"
