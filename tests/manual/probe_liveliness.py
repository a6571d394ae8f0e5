#!/usr/bin/python3
"""Does a liveliness lease find a killed simulator? A measurement of Fast DDS, not a test.

Writes a copy of profiles/coop.xml whose shm_best_effort writers and readers all declare
liveliness KIND with a lease of LEASE ms (AUTOMATIC writers announce every LEASE / 2), starts
the recorder, the three agents and the simulator of scenarios/decentralized.yaml in real time
with that file and --step-timeout 2, kills the simulator KILL seconds in and prints how each
agent found it lost. With Fast DDS 2.9.1, AUTOMATIC finds nothing (the agents count the dead
writer alive and find the silence after the 2 s step timeout) and MANUAL_BY_TOPIC finds it
one lease after the last state (docs/faults.md, Nodes lost).

Usage: probe_liveliness.py --build-dir BUILD [--kind AUTOMATIC|MANUAL_BY_TOPIC] [--lease-ms 20]
    [--kill-after 9] [--domain 191]"""

import argparse
import os
import re
import signal
import subprocess
import tempfile
import time

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


def profile_with_liveliness(kind, lease_ns, path):
    with open(os.path.join(ROOT, "profiles", "coop.xml")) as f:
        text = f.read()

    def add(match):
        block = match.group(0)
        announce = (f"<announcement_period><sec>0</sec><nanosec>{lease_ns // 2}</nanosec>"
                    "</announcement_period>"
                    if block.startswith("<data_writer") and kind == "AUTOMATIC" else "")
        lease = (f"<liveliness><kind>{kind}</kind><lease_duration><sec>0</sec>"
                 f"<nanosec>{lease_ns}</nanosec></lease_duration>{announce}</liveliness>")
        return block.replace("<qos>", "<qos>\n      " + lease, 1)

    text = re.sub(r'<data_(writer|reader) profile_name="shm_best_effort[^"]*">.*?</data_\1>',
                  add, text, flags=re.S)
    with open(path, "w") as f:
        f.write(text)


def main():
    p = argparse.ArgumentParser(description=__doc__,
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--build-dir", required=True)
    p.add_argument("--kind", choices=["AUTOMATIC", "MANUAL_BY_TOPIC"], default="AUTOMATIC")
    p.add_argument("--lease-ms", type=int, default=20)
    p.add_argument("--kill-after", type=float, default=9.0, help="seconds after the start")
    p.add_argument("--domain", type=int, default=191)
    args = p.parse_args()
    programs = os.path.join(os.path.abspath(args.build_dir), "src", "programs")
    work = tempfile.mkdtemp(prefix="coop_liveliness_")
    profile = os.path.join(work, "profiles.xml")
    profile_with_liveliness(args.kind, args.lease_ms * 1000000, profile)
    common = [os.path.join(ROOT, "scenarios", "decentralized.yaml"), "--mode", "realtime",
              "--profile", "shm_best_effort", "--profiles", profile, "--domain",
              str(args.domain), "--topic-prefix", f"probe_{os.getpid()}", "--step-timeout", "2",
              "--set", "timing.duration_s=20"]
    nodes = {"recorder": ["coop_recorder", "--out", os.path.join(work, "run")]}
    for i in (1, 2, 3):
        nodes[f"agent_{i}"] = ["coop_agent", "--agent", str(i)]
    nodes["simulator"] = ["coop_simulator"]
    children = {}
    for name, (program, *extra) in nodes.items():
        log = open(os.path.join(work, f"{name}.log"), "w")
        children[name] = subprocess.Popen([os.path.join(programs, program)] + common + extra,
                                          stdout=log, stderr=subprocess.STDOUT)
    time.sleep(args.kill_after)
    children["simulator"].send_signal(signal.SIGKILL)
    for child in children.values():
        try:
            child.wait(timeout=30)
        except subprocess.TimeoutExpired:
            child.kill()
    print(f"probe_liveliness: {args.kind}, lease {args.lease_ms} ms, logs in {work}")
    for i in (1, 2, 3):
        with open(os.path.join(work, f"agent_{i}.log")) as f:
            found = re.search(r"simulator lost \(([a-z ]+)\): .*?([0-9.]+) ms before the loss "
                              r"was found", f.read())
        print(f"  agent {i}: " + (f"{found.group(1)}, {found.group(2)} ms after its last state"
                                  if found else "did not report the simulator lost"))


if __name__ == "__main__":
    main()
