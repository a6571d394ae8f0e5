#!/usr/bin/env python3
"""One Fast DDS version's row of the version table (docs/fastdds_versions.md).

Runs, with the coop of BUILD_DIR, RUNS passes of: the centralized case in lockstep for 2 s over
shared memory and over UDP (real-time factor, state one-way latency p50/p99, and whether the
time series is byte-identical to `coop run`), and the decentralized case in real time for
4 s over the same two transports (CPU per node, commands answered in period, rows recorded).
Prints the medians as JSON. Run it natively for Fast DDS 2.9.1 and, with
`scripts/test_debian13.sh --run`, in the Debian 13 root for Fast DDS 3.1.2, one after the other.

    tests/manual/version_table.py --build-dir build --runs 3 --out /tmp/version_table
"""
import argparse
import filecmp
import json
import os
import statistics
import subprocess
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


def run(cmd):
    done = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    if done.returncode != 0:
        sys.exit("version_table: %s failed (%d):\n%s" % (" ".join(cmd), done.returncode,
                                                        done.stdout[-2000:]))
    return done.stdout


def state_latency(summary):
    topics = summary["middleware"]["topics"]
    state = topics.get("state", {}).get("one_way_us", {})
    return state.get("p50"), state.get("p99")


def lockstep(coop, out, transport, reference):
    run([coop, "launch", os.path.join(ROOT, "scenarios/centralized.yaml"), "--set",
         "timing.duration_s=2", "--transport", transport, "--out", out])
    with open(os.path.join(out, "summary.json")) as f:
        summary = json.load(f)
    p50, p99 = state_latency(summary)
    identical = filecmp.cmp(os.path.join(out, "timeseries.csv"),
                            os.path.join(reference, "timeseries.csv"), shallow=False)
    return {"real_time_factor": summary["real_time_factor"], "state_p50_us": p50,
            "state_p99_us": p99, "identical_to_coop_run": identical}


def realtime(coop, out, profile):
    run([coop, "launch", os.path.join(ROOT, "scenarios/decentralized.yaml"), "--mode",
         "realtime", "--profile", profile, "--set", "timing.duration_s=4", "--out", out])
    with open(os.path.join(out, "summary.json")) as f:
        summary = json.load(f)
    nodes = summary["middleware"]["nodes"]
    agents = summary["runtime"]["agents"]
    steps = 4000
    return {"simulator_cpu_percent": nodes["simulator"]["cpu_percent"],
            "agent_cpu_percent_max": max(nodes[n]["cpu_percent"] for n in nodes
                                         if n.startswith("agent_")),
            "commands_in_period_min_percent": min(100.0 * a["answered_in_period"] / steps
                                                  for a in agents),
            "safe_action_max_percent": max(100.0 * a["safe_action_periods"] / steps
                                           for a in agents),
            "rows_recorded_percent": 100.0 * summary["steps_recorded"] / steps,
            "object_rms_mm": 1e3 * summary["object"]["object_rms_vs_desired_m"]}


def medians(rows):
    keys = rows[0].keys()
    return {k: (statistics.median(r[k] for r in rows) if not isinstance(rows[0][k], bool)
                else all(r[k] for r in rows)) for k in keys}


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--build-dir", default=os.path.join(ROOT, "build"))
    parser.add_argument("--runs", type=int, default=3)
    parser.add_argument("--out", default="/tmp/version_table")
    a = parser.parse_args()
    if a.runs < 1:
        parser.error("--runs must be at least 1")
    coop = os.path.join(os.path.abspath(a.build_dir), "src", "programs", "coop")
    version = run([coop, "--version"]).strip()
    reference = os.path.join(a.out, "coop_run")
    run([coop, "run", os.path.join(ROOT, "scenarios/centralized.yaml"), "--set",
         "timing.duration_s=2", "--out", reference])
    cells = {"lockstep_shm": [], "lockstep_udp": [], "realtime_shm": [], "realtime_udp": []}
    for i in range(a.runs):
        print("version_table: pass %d of %d" % (i + 1, a.runs), file=sys.stderr)
        d = os.path.join(a.out, "pass%d" % i)
        cells["lockstep_shm"].append(lockstep(coop, d + "_ls_shm", "shared_memory", reference))
        cells["lockstep_udp"].append(lockstep(coop, d + "_ls_udp", "udp_loopback", reference))
        cells["realtime_shm"].append(realtime(coop, d + "_rt_shm", "shm_best_effort"))
        cells["realtime_udp"].append(realtime(coop, d + "_rt_udp", "udp_loopback"))
    print(json.dumps({"version": version, "runs": a.runs,
                      "medians": {k: medians(v) for k, v in cells.items()}}, indent=2))


if __name__ == "__main__":
    main()
