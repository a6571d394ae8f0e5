#!/usr/bin/env bash
# Starts the five nodes of the decentralized case in real time over shared memory RUNS times,
# each node in a PID namespace of its own (`unshare -p -f`, as a container without `pid: host`
# has) or, with --shared-pid, all in this one; one /dev/shm for all. Prints each run's exit
# codes (simulator, agents 1-3, recorder) and keeps the folder of every run that did not exit 0
# everywhere, with its logs and core files, in OUT. docs/containers.md, the start-up crash.
# Needs root. In the Debian 13 root (Fast DDS 3.1.2):
#   scripts/test_debian13.sh --run "bash tests/manual/pid_namespaces.sh 40"
#
#   tests/manual/pid_namespaces.sh [--shared-pid] [RUNS [OUT]]    (40, /tmp/pid_namespaces)
set -uo pipefail
cd "$(dirname "$0")/../.."
repo=$(pwd)
wrap=(unshare -p -f)
if [ "${1:-}" = --shared-pid ]; then
  wrap=()
  shift
fi
runs=${1:-40}
out=${2:-/tmp/pid_namespaces}
case $runs in '' | *[!0-9]*) echo "pid_namespaces: error: RUNS '$runs' is not a count" >&2; exit 2 ;; esac
[ "$(id -u)" -eq 0 ] || { echo "pid_namespaces: error: needs root (unshare -p)" >&2; exit 2; }
programs=$repo/build/src/programs
scenario=$repo/scenarios/decentralized.yaml
common=(--mode realtime --profile shm_best_effort --discovery-timeout 60 --set timing.duration_s=3)
export FASTRTPS_DEFAULT_PROFILES_FILE=$repo/profiles/coop.xml
ulimit -c unlimited
mkdir -p "$out"
failed=0
for i in $(seq 1 "$runs"); do
  run=$out/run_$i
  mkdir -p "$run"
  pids=()
  start_node() {  # start_node LOG PROGRAM ARGS...
    local log=$1
    shift
    (cd "$run" && exec "${wrap[@]}" "$@") >"$run/$log" 2>&1 &
    pids+=($!)
  }
  start_node simulator.log "$programs/coop_simulator" "$scenario" "${common[@]}"
  for agent in 1 2 3; do
    start_node "agent_$agent.log" "$programs/coop_agent" "$scenario" --agent "$agent" "${common[@]}"
  done
  start_node recorder.log "$programs/coop_recorder" "$scenario" "${common[@]}" --out "$run/out"
  codes=""
  for pid in "${pids[@]}"; do
    wait "$pid"
    codes+=" $?"
  done
  echo "run $i of $runs: exit codes$codes"
  if [ "$codes" = " 0 0 0 0 0" ]; then
    rm -rf "$run"
  else
    failed=$((failed + 1))
  fi
done
echo "pid_namespaces: $failed of $runs runs failed ($([ ${#wrap[@]} -eq 0 ] && echo "one PID namespace" || echo "a PID namespace per node")); kept in $out"
