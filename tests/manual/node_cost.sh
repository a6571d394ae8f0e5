#!/usr/bin/env bash
# What each node of a real-time run costs per control period: system calls, context switches and
# CPU, counted by `perf stat` over 2 s of a 7 s run of the decentralized case (1 kHz), medians of
# RUNS runs. Run from the host: with --in-root the run goes into the Debian 13 root (Fast DDS
# 3.1.2) and perf stays outside, on the same processes. docs/fastdds_versions.md, What a node
# costs per period.
#
#   tests/manual/node_cost.sh [--in-root] [--profile SET] [--runs N] [--out DIR]
#
# COOP_EXP_NO_LEASE=1 with a scratch build of tests/manual/workarounds_off.patch runs the nodes
# without the liveliness lease (the variable reaches the nodes in the root too).
set -euo pipefail
cd "$(dirname "$0")/../.."
in_root=0 profile=udp_loopback runs=3 out=/tmp/node_cost
while [ $# -gt 0 ]; do
  case $1 in
    --in-root) in_root=1; shift ;;
    --profile) profile=${2:?--profile needs a set}; shift 2 ;;
    --runs) runs=${2:?--runs needs a count}; shift 2 ;;
    --out) out=${2:?--out needs a folder}; shift 2 ;;
    -h | --help) sed -n '2,11p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) echo "node_cost: error: unknown argument '$1' (see --help)" >&2; exit 2 ;;
  esac
done
case $runs in '' | *[!0-9]* | 0) echo "node_cost: error: --runs '$runs' is not a count" >&2; exit 2 ;; esac
command -v perf >/dev/null || { echo "node_cost: error: needs perf (linux-perf)" >&2; exit 1; }
domain=47
mkdir -p "$out"
for i in $(seq 1 "$runs"); do
  d="$out/run_$i"
  rm -rf "$d"; mkdir -p "$d"
  launch="${COOP_EXP_NO_LEASE:+COOP_EXP_NO_LEASE=1 }./build/src/programs/coop launch scenarios/decentralized.yaml --mode realtime --profile $profile --set timing.duration_s=7 --domain $domain --out $d/run"
  if [ $in_root -eq 1 ]; then
    bash scripts/test_debian13.sh --run "$launch" >"$d/launch.txt" 2>&1 &
  else
    bash -c "$launch" >"$d/launch.txt" 2>&1 &
  fi
  sleep 3.5  # discovery done, the loop running
  for node in simulator agent recorder; do
    case $node in
      simulator) pattern="coop_simulator.*--domain $domain " ;;
      agent) pattern="coop_agent.*--domain $domain .*--agent 2 " ;;
      recorder) pattern="coop_recorder.*--domain $domain " ;;
    esac
    pid=$(pgrep -f "$pattern" | head -1)
    [ -n "$pid" ] || { echo "node_cost: error: no $node running (see $d/launch.txt)" >&2; exit 1; }
    perf stat -e raw_syscalls:sys_enter,context-switches,task-clock -p "$pid" -o "$d/$node.stat" \
      -- sleep 2 >/dev/null 2>&1 &
  done
  wait
  echo "node_cost: run $i of $runs done" >&2
done
python3 - "$out" "$runs" <<'EOF'
import re, statistics, sys
out, runs = sys.argv[1], int(sys.argv[2])
periods = 2000  # 2 s at 1 kHz
print("node       syscalls/period  switches/period  CPU [%% of a core]  (median of %d runs)" % runs)
for node in ("simulator", "agent", "recorder"):
    rows = []
    for i in range(1, runs + 1):
        text = open("%s/run_%d/%s.stat" % (out, i, node)).read()
        number = lambda pattern: float(re.search(pattern, text).group(1).replace(",", ""))
        rows.append((number(r"([\d,]+)\s+raw_syscalls"), number(r"([\d,]+)\s+context-switches"),
                     number(r"([\d.,]+)\s+msec task-clock")))
    med = [statistics.median(r[k] for r in rows) for k in range(3)]
    print("%-10s %15.1f  %15.1f  %17.1f" % (node, med[0] / periods, med[1] / periods, med[2] / 20.0))
EOF
