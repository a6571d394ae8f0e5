#!/usr/bin/env bash
# Runs the timing tests (ctest label `timing`: every test whose verdict depends on a real-time
# loop keeping its period) again and again beside a machine load, and fails on the first test
# that fails. The tests are meant to pass every time; this is how that is shown.
#
#   scripts/soak_timing_tests.sh [--load idle|stress|disk] [--runs N] [--build DIR]
#
# Loads: idle (nothing added), stress (stress-ng --cpu 2: both cores busy at normal priority)
# and disk (stress-ng --cpu 2 --hdd 1: the same and a neighbour writing and reading files, in a
# temporary folder), on this 2-core machine the loads idle, cpu and disk of `coop experiment`. Default: --load stress --runs 20
# --build build. Run as root after scripts/build.sh (SCHED_FIFO needs it).
set -euo pipefail
cd "$(dirname "$0")/.."

usage() {
  sed -n '2,12p' "$0" | sed 's/^# \{0,1\}//'
}
fail_usage() {
  echo "soak_timing_tests: $1" >&2
  echo "usage: scripts/soak_timing_tests.sh [--load idle|stress|disk] [--runs N] [--build DIR]" >&2
  exit 2
}

load=stress
runs=20
build=build
while [[ $# -gt 0 ]]; do
  case "$1" in
    -h | --help) usage; exit 0 ;;
    --load) [[ $# -ge 2 ]] || fail_usage "--load needs a value"; load="$2"; shift 2 ;;
    --runs) [[ $# -ge 2 ]] || fail_usage "--runs needs a value"; runs="$2"; shift 2 ;;
    --build) [[ $# -ge 2 ]] || fail_usage "--build needs a value"; build="$2"; shift 2 ;;
    *) fail_usage "unknown argument '$1'" ;;
  esac
done
case "$load" in
  idle) stress_args=() ;;
  stress) stress_args=(--cpu 2) ;;
  disk) stress_args=(--cpu 2 --hdd 1) ;;
  *) fail_usage "--load '$load' is not one of idle, stress, disk" ;;
esac
[[ "$runs" =~ ^[1-9][0-9]*$ ]] || fail_usage "--runs '$runs' is not a positive whole number"
[[ -f "$build/CTestTestfile.cmake" ]] || fail_usage "'$build' is not a build folder (run scripts/build.sh)"

scratch=$(mktemp -d)
stress_pid=""
cleanup() {
  if [[ -n "$stress_pid" ]]; then
    kill -- -"$stress_pid" 2>/dev/null || kill "$stress_pid" 2>/dev/null || true
    wait "$stress_pid" 2>/dev/null || true
  fi
  rm -rf "$scratch"
}
trap cleanup EXIT
if [[ ${#stress_args[@]} -gt 0 ]]; then
  command -v stress-ng > /dev/null || fail_usage "stress-ng is not installed (scripts/setup.sh)"
  setsid stress-ng "${stress_args[@]}" --temp-path "$scratch" --quiet &
  stress_pid=$!
fi

echo "soak_timing_tests: the timing tests $runs times each, load $load (stress-ng ${stress_args[*]:-none})"
start=$(date +%s)
status=0
ctest --test-dir "$build" -L timing --repeat until-fail:"$runs" --timeout 300 --output-on-failure ||
  status=$?
echo "soak_timing_tests: $(($(date +%s) - start)) s, load $load, $runs runs each:" \
  "$([[ $status -eq 0 ]] && echo "no failure" || echo "FAILED")"
exit "$status"
