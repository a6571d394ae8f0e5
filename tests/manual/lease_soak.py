#!/usr/bin/env python3
"""False losses over a long real-time run (docs/faults.md, Nodes lost).

Runs the decentralized case in real time over shared memory for SECONDS, idle or beside
`stress-ng --cpu 2` (with --stress), and prints, as JSON, every loss of a live node the run
counted: the simulator's peers_lost and each agent's agents_lost (an agent that counted the
simulator lost would have stopped the run), with the rule that found them (liveliness lease or
silence) and each reader's lapsed leases. A run without a killed node must count none.

    tests/manual/lease_soak.py --build-dir build --seconds 600 [--stress]
"""
import argparse
import json
import os
import subprocess
import sys
import tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


def lapsed_leases(summary):
    """Lapses per topic kind over every node's readers (counted even when no loss followed)."""
    lapses = {}
    for kind, topic in summary.get("middleware", {}).get("topics", {}).items():
        if topic.get("liveliness_lost", 0):
            lapses[kind] = topic["liveliness_lost"]
    return lapses


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--build-dir", default=os.path.join(ROOT, "build"))
    parser.add_argument("--seconds", type=float, default=600.0)
    parser.add_argument("--stress", action="store_true", help="beside stress-ng --cpu 2")
    args = parser.parse_args()
    if args.seconds <= 0:
        sys.exit("lease_soak: --seconds must be positive, found %g" % args.seconds)
    coop = os.path.join(args.build_dir, "src/programs/coop")
    out = tempfile.mkdtemp(prefix="lease_soak_")
    stress = subprocess.Popen(["stress-ng", "--cpu", "2", "--quiet"]) if args.stress else None
    try:
        done = subprocess.run(
            [coop, "launch", os.path.join(ROOT, "scenarios/decentralized.yaml"), "--mode",
             "realtime", "--set", "timing.duration_s=%g" % args.seconds, "--out", out],
            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    finally:
        if stress:
            stress.terminate()
            stress.wait()
    with open(os.path.join(out, "summary.json")) as f:
        summary = json.load(f)
    runtime = summary["runtime"]
    simulator = runtime["simulator"]
    report = {
        "exit_code": done.returncode,
        "seconds": args.seconds,
        "stress": args.stress,
        "fastdds_version": summary.get("fastdds_version"),
        "losses_found_by": simulator.get("losses_found_by"),
        "simulator_peers_lost": simulator["peers_lost"],
        "agents_lost": {str(i + 1): a["agents_lost"] for i, a in enumerate(runtime["agents"])},
        "lapsed_leases_by_topic": lapsed_leases(summary),
        "out": out,
    }
    print(json.dumps(report, indent=1))
    if done.returncode != 0:
        sys.stderr.write(done.stdout[-3000:])


if __name__ == "__main__":
    main()
