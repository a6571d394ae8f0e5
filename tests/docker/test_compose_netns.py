#!/usr/bin/python3
"""Runs the services of docker/docker-compose.yml as separate hosts without a Docker engine:
each service gets a network namespace with the compose file's address on one bridge (itself in
a namespace of its own, so no packet can leave this machine), and runs its compose command
with its compose environment. The run must finish, carry its traffic over that bridge (UDP,
profiles/containers.xml) and write the same time series as `coop run`. It is a few thousand
steps long, so that the readers' receive buffers are under the pressure of a real run; the
UDP datagrams each namespace dropped for a full receive buffer (RcvbufErrors of its
/proc/net/snmp) are printed.

Needs root (ip netns). Usage: test_compose_netns.py --build-dir BUILD [--seconds S]"""

import argparse
import filecmp
import os
import subprocess
import sys
import tempfile

import yaml

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
IMAGE_ROOT = "/opt/coop-dds"  # where docker/Dockerfile puts the repository


def sh(*cmd, check=True):
    done = subprocess.run(cmd, capture_output=True, text=True)
    if check and done.returncode != 0:
        sys.exit(f"test_compose_netns: {' '.join(cmd)} failed: {done.stderr.strip()}")
    return done.stdout


def compose_services():
    text = sh("docker-compose", "-f", os.path.join(ROOT, "docker", "docker-compose.yml"),
              "config")
    services = yaml.safe_load(text)["services"]
    if not services:
        sys.exit("test_compose_netns: docker-compose.yml defines no services")
    return services


def rcvbuf_errors(ns):
    """The UDP datagrams the namespace dropped because a socket's receive buffer was full."""
    lines = [line.split() for line in sh("ip", "netns", "exec", ns, "cat", "/proc/net/snmp")
             .splitlines() if line.startswith("Udp:")]
    names, values = lines[0], lines[1]
    return int(values[names.index("RcvbufErrors")])


def main():
    p = argparse.ArgumentParser(description=__doc__,
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--build-dir", required=True)
    p.add_argument("--seconds", type=float, default=4.0, help="simulated seconds")
    args = p.parse_args()
    programs = os.path.join(os.path.abspath(args.build_dir), "src", "programs")
    services = compose_services()
    tag = f"cn{os.getpid() % 100000}"
    hub = f"{tag}_hub"
    spaces = []
    work = tempfile.mkdtemp(prefix="coop_compose_")
    run_dir = os.path.join(work, "run")
    override = ["--set", f"timing.duration_s={args.seconds}"]
    try:
        sh("ip", "netns", "add", hub)
        sh("ip", "netns", "exec", hub, "ip", "link", "add", "br0", "type", "bridge")
        sh("ip", "netns", "exec", hub, "ip", "link", "set", "br0", "up")
        children = []
        names = []
        for i, (name, svc) in enumerate(sorted(services.items())):
            address = svc["networks"]["coopnet"]["ipv4_address"]
            ns = f"{tag}_{i}"
            sh("ip", "netns", "add", ns)
            spaces.append(ns)
            names.append(name)
            sh("ip", "link", "add", f"{tag}v{i}", "netns", ns, "type", "veth", "peer", "name",
               f"{tag}p{i}", "netns", hub)
            sh("ip", "netns", "exec", hub, "ip", "link", "set", f"{tag}p{i}", "master", "br0")
            sh("ip", "netns", "exec", hub, "ip", "link", "set", f"{tag}p{i}", "up")
            sh("ip", "netns", "exec", ns, "ip", "addr", "add", f"{address}/24", "dev",
               f"{tag}v{i}")
            sh("ip", "netns", "exec", ns, "ip", "link", "set", f"{tag}v{i}", "up")
            sh("ip", "netns", "exec", ns, "ip", "link", "set", "lo", "up")
            command = [str(c) for c in svc["command"]]
            if "--out" in command:
                command[command.index("--out") + 1] = run_dir
            env = dict(os.environ)
            for key, value in (svc.get("environment") or {}).items():
                env[key] = str(value).replace(IMAGE_ROOT, ROOT)
            exe = os.path.join(programs, command[0])
            log = open(os.path.join(work, f"{name}.log"), "w")
            children.append((name, log, subprocess.Popen(
                ["ip", "netns", "exec", ns, exe] + command[1:] + override, cwd=ROOT, env=env,
                stdout=log, stderr=subprocess.STDOUT)))
        failed = []
        for name, log, child in children:
            try:
                rc = child.wait(timeout=180)
            except subprocess.TimeoutExpired:
                child.kill()
                rc = "timeout"
            log.close()
            if rc != 0:
                with open(log.name) as f:
                    failed.append(f"{name} ({rc}): {f.read()[-1500:]}")
        drops = ", ".join(f"{name} {rcvbuf_errors(ns)}" for name, ns in zip(names, spaces))
        print(f"test_compose_netns: RcvbufErrors per namespace: {drops}")
        if failed:
            sys.exit("test_compose_netns: services failed:\n" + "\n".join(failed))
        # Frames the bridge forwarded arrive on its ports (br0's own counters see only frames
        # addressed to the bridge itself).
        packets = sum(int(sh("ip", "netns", "exec", hub, "cat",
                             f"/sys/class/net/{tag}p{i}/statistics/rx_packets"))
                      for i in range(len(spaces)))
        steps = int(args.seconds * 1000)
        if packets < steps:
            sys.exit(f"test_compose_netns: only {packets} packets crossed the bridge in "
                     f"{steps} steps")

        scenario = [str(c) for c in services["simulator"]["command"]][1]
        reference = os.path.join(work, "reference")
        sh(os.path.join(programs, "coop"), "run", os.path.join(ROOT, scenario), *override,
           "--out", reference, "--quiet")
        ours = os.path.join(run_dir, "timeseries.csv")
        if not filecmp.cmp(ours, os.path.join(reference, "timeseries.csv"), shallow=False):
            sys.exit(f"test_compose_netns: {ours} differs from the in-process run")
        print(f"test_compose_netns: {len(services)} services on {len(spaces)} namespaces, "
              f"{packets} packets over the bridge, time series identical to coop run")
    finally:
        for ns in spaces + [hub]:
            subprocess.run(["ip", "netns", "del", ns], capture_output=True)


if __name__ == "__main__":
    main()
