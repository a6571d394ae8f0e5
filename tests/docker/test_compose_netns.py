#!/usr/bin/python3
"""Runs the services of docker/docker-compose.yml as separate hosts without a Docker engine:
each service gets a network namespace with the compose file's address on one bridge (itself in
a namespace of its own, so no packet can leave this machine), and runs its compose command
with its compose environment. The run must finish, carry its traffic over that bridge (UDP,
profiles/containers.xml) and write the same time series as `coop run`. It is a few thousand
steps long, so that the readers' receive buffers are under the pressure of a real run; the
UDP datagrams each namespace dropped for a full receive buffer (RcvbufErrors of its
/proc/net/snmp) are printed, and how long each node's discovery took.

--discovery-server adds docker/docker-compose.discovery-server.yml (two discovery servers, the
container_ds profile set: no peer list) and kills the first server; the run must still finish
and match. --kill-server during (the default) kills it --kill-server-after seconds after every
node's discovery, during the run: endpoints already matched need no server, so this shows only
that a lost server disturbs nothing. --kill-server before kills it before any node starts, so
that every node must discover every other through the backup alone: without a working backup
this one fails (measured by hand with both servers killed: docs/containers.md).

--secure adds docker/docker-compose.secure.yml (DDS Security, the container_secure set) with a
security folder made for the test by scripts/make_security.sh; the bind mount it declares is
stood in for by the host path itself.

--realtime adds docker/docker-compose.realtime.yml (COOP_MODE=realtime, the
container_udp_best_effort set): every node raises its loop to SCHED_FIFO as it would in its
container, writes its statistics, and the run is checked against the real-time targets of
docs/containers.md by scripts/realtime_targets.py, with `coop run` as the reference and every
thread's policy read from /proc while the run goes on. With --discovery-server it runs the
container_ds_best_effort set, and no node may count another lost when a server goes.
--timing-reported prints the timing targets' figures without judging them (a run too short for
them to mean much); nothing lost and every node at its priority are still judged.
--scenario picks the compose file's scenario (COOP_SCENARIO).

Needs root (ip netns). Usage: test_compose_netns.py --build-dir BUILD [--seconds S]
    [--scenario FILE] [--realtime [--timing-reported]]
    [--discovery-server [--kill-server during [--kill-server-after S]]
                        [--kill-server before [--kill-servers {1,2}]]] [--secure]"""

import argparse
import filecmp
import glob
import json
import os
import re
import shutil
import subprocess
import sys
import tempfile
import time

import yaml

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
IMAGE_ROOT = "/opt/coop-dds"  # where docker/Dockerfile puts the repository
PRIMARY_SERVER = "discovery_server"  # fast-discovery-server -i 0 in the compose file


def sh(*cmd, check=True):
    done = subprocess.run(cmd, capture_output=True, text=True)
    if check and done.returncode != 0:
        sys.exit(f"test_compose_netns: {' '.join(cmd)} failed: {done.stderr.strip()}")
    return done.stdout


def compose_services(extra_files, env):
    files = []
    for name in ["docker-compose.yml"] + extra_files:
        files += ["-f", os.path.join(ROOT, "docker", name)]
    done = subprocess.run(["docker-compose", *files, "config"], capture_output=True, text=True,
                          env=env)
    if done.returncode != 0:
        sys.exit(f"test_compose_netns: docker-compose config failed: {done.stderr.strip()}")
    text = done.stdout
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


def add_host(tag, hub, i, address):
    """Namespace i with `address` on a veth whose other end is a port of the hub's bridge."""
    ns = f"{tag}_{i}"
    sh("ip", "netns", "add", ns)
    sh("ip", "link", "add", f"{tag}v{i}", "netns", ns, "type", "veth", "peer", "name",
       f"{tag}p{i}", "netns", hub)
    sh("ip", "netns", "exec", hub, "ip", "link", "set", f"{tag}p{i}", "master", "br0")
    sh("ip", "netns", "exec", hub, "ip", "link", "set", f"{tag}p{i}", "up")
    sh("ip", "netns", "exec", ns, "ip", "addr", "add", f"{address}/24", "dev", f"{tag}v{i}")
    sh("ip", "netns", "exec", ns, "ip", "link", "set", f"{tag}v{i}", "up")
    sh("ip", "netns", "exec", ns, "ip", "link", "set", "lo", "up")
    return ns


def host_path(value, svc):
    """`value` with a bind mount's container path replaced by its host path: the namespaces
    share this machine's file system, so the host path is what the container would see."""
    for volume in svc.get("volumes") or []:
        if isinstance(volume, dict):
            if volume.get("type", "bind") != "bind":
                continue
            source, target = volume.get("source"), volume.get("target")
        else:
            parts = volume.split(":")
            if len(parts) < 2:
                continue  # an anonymous volume: nothing on the host to point to
            source, target = parts[0], parts[1]
        if source and target and (value == target or value.startswith(target + "/")):
            return source + value[len(target):]
    return value


def start(ns, name, svc, programs, run_dir, override, log, realtime):
    """The service's compose command in its namespace, with its compose environment. A node
    program comes from the build tree, any other (the discovery server) from PATH. In real
    time each node other than the recorder (whose summary holds them) writes its statistics
    into the run folder, as scripts/test_containers.sh has it do."""
    command = [host_path(str(c), svc) for c in svc["command"]]
    node = command[0].startswith("coop_")
    if "--out" in command:
        command[command.index("--out") + 1] = run_dir
    if realtime and node and "--out" not in command:
        command += ["--stats-out", os.path.join(run_dir, f"stats_{name}.json")]
    env = dict(os.environ)
    for key, value in (svc.get("environment") or {}).items():
        env[key] = host_path(str(value), svc).replace(IMAGE_ROOT, ROOT)
    exe = os.path.join(programs, command[0]) if node else shutil.which(command[0])
    if exe is None:
        sys.exit(f"test_compose_netns: {command[0]} is not installed")
    args = command[1:] + (override if node else [])
    return subprocess.Popen(["ip", "netns", "exec", ns, exe] + args, cwd=ROOT, env=env,
                            stdout=log, stderr=subprocess.STDOUT)


def thread_policies(pid):
    """Every thread's (real-time priority, policy) of process `pid` as /proc shows it (policy 1
    is SCHED_FIFO); empty once it has gone."""
    seen = set()
    for task in glob.glob(f"/proc/{pid}/task/*/stat"):
        try:
            with open(task) as f:
                fields = f.read().rsplit(")", 1)[1].split()
        except (OSError, IndexError):
            continue
        # Fields 40 and 41 of proc(5); the list starts at field 3, after the command's name.
        seen.add((int(fields[37]), int(fields[38])))
    return seen


def sample_policies(nodes, sched_dir):
    """Writes each running node's thread policies into sched_dir in realtime_targets.py's
    format: the service's name, then a line "<priority> <policy>" per distinct pair. The
    namespace's `ip netns exec` runs the program in its own process, so its pid is the node's."""
    for name, _, child in nodes:
        seen = thread_policies(child.pid)
        if seen:
            with open(os.path.join(sched_dir, name), "w") as f:
                f.write(name + "\n" + "".join(f"{p} {q}\n" for p, q in sorted(seen)))


def wait_nodes(nodes, kill, kill_after_s, discovered, sched_dir=None):
    """Waits for every node. With a process to `kill`: kills it kill_after_s after every node
    finished its discovery (`discovered()` names them all), while the nodes still run, else
    the kill proved nothing. With a sched_dir, samples every node's thread policies once
    discovery is over. Returns the failures."""
    failed = []
    done_at = None
    sampled = sched_dir is None
    while (kill is not None or not sampled) and any(c.poll() is None for _, _, c in nodes):
        if done_at is None and len(discovered()) == len(nodes):
            done_at = time.monotonic()
        if not sampled and done_at is not None and time.monotonic() - done_at >= 0.5:
            sample_policies(nodes, sched_dir)
            sampled = True
        if kill is not None and done_at is not None and time.monotonic() - done_at >= kill_after_s:
            kill.kill()
            print(f"test_compose_netns: killed discovery_server {kill_after_s} s after the "
                  "nodes' discovery, during the run")
            kill = None
        time.sleep(0.05)
    if kill is not None:
        failed.append("the nodes ended before the discovery server could be killed")
    for name, log, child in nodes:
        try:
            rc = child.wait(timeout=180)
        except subprocess.TimeoutExpired:
            child.kill()
            rc = "timeout"
        log.close()
        if rc != 0:
            with open(log.name) as f:
                failed.append(f"{name} ({rc}): {f.read()[-1500:]}")
    return failed


def primary_first(servers):
    """The servers in the order they are killed: server id 0 (the one started with `-i 0`)
    first, so that its backup is the one left."""
    return sorted(servers, key=lambda s: s[0] != PRIMARY_SERVER)


def kill_before_the_nodes(servers):
    """Kills `servers` half a second after they were started (time to bind their port), before
    any node starts: the nodes must discover through what is left."""
    time.sleep(0.5)
    for name, child in servers:
        if child.poll() is not None:
            sys.exit(f"test_compose_netns: {name} ended before it could be killed")
        child.kill()
        child.wait()
        print(f"test_compose_netns: killed {name} before any node started")


def discovery_times(work, names):
    """Each node's `discovery complete after S s` line, by name."""
    times = {}
    for name in names:
        with open(os.path.join(work, f"{name}.log")) as f:
            m = re.search(r"discovery complete after ([0-9.]+) s", f.read())
        if m:
            times[name] = float(m.group(1))
    return times


def reference_run(services, programs, override, work):
    """`coop run` of the services' scenario with the same overrides: its run folder."""
    scenario = [str(c) for c in services["simulator"]["command"]][1]
    reference = os.path.join(work, "reference")
    sh(os.path.join(programs, "coop"), "run", os.path.join(ROOT, scenario), *override,
       "--out", reference, "--quiet")
    return reference


def check_no_profile_errors(work, names):
    """The compose files name the profile file in Fast DDS's own variable as well; neither
    Fast DDS's own load of it nor the nodes' may log an error (2.9 did, for the elements
    written as Fast DDS 3 reads them)."""
    for name in names:
        with open(os.path.join(work, f"{name}.log")) as f:
            errors = [line for line in f if "XMLPARSER" in line]
        if errors:
            sys.exit(f"test_compose_netns: {name} logged profile errors: {errors[0].strip()}")


def check_against_coop_run(services, programs, override, work, run_dir):
    reference = reference_run(services, programs, override, work)
    ours = os.path.join(run_dir, "timeseries.csv")
    if not filecmp.cmp(ours, os.path.join(reference, "timeseries.csv"), shallow=False):
        sys.exit(f"test_compose_netns: {ours} differs from the in-process run")


def check_realtime_targets(services, programs, override, work, run_dir, sched_dir,
                           timing_reported):
    """scripts/realtime_targets.py over the run, against `coop run` (the lockstep result)."""
    reference = reference_run(services, programs, override, work)
    flags = ["--timing-reported"] if timing_reported else []
    done = subprocess.run([sys.executable, os.path.join(ROOT, "scripts", "realtime_targets.py"),
                           *flags, run_dir, reference, sched_dir], capture_output=True, text=True)
    report = (done.stdout + done.stderr).strip()
    print(f"test_compose_netns: real time: {report}")
    if done.returncode != 0:
        sys.exit("test_compose_netns: the real-time targets are missed")


def check_profile(run_dir, expected):
    """The run used the set asked for: a secure set never runs without its plugins (a node
    refuses a secure set whose files it lacks), so this says the samples were protected."""
    with open(os.path.join(run_dir, "summary.json")) as f:
        used = json.load(f)["profile"]
    if used != expected:
        sys.exit(f"test_compose_netns: the run used profile set {used}, not {expected}")


def parse_args():
    p = argparse.ArgumentParser(description=__doc__,
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--build-dir", required=True)
    p.add_argument("--seconds", type=float, default=4.0, help="simulated seconds")
    p.add_argument("--discovery-server", action="store_true",
                   help="discover through docker-compose.discovery-server.yml's two servers")
    p.add_argument("--kill-server", choices=["during", "before"],
                   help="with --discovery-server: kill the first server during the run "
                        "(the default) or before any node starts")
    p.add_argument("--kill-servers", type=int, choices=[1, 2],
                   help="with --kill-server before: how many servers to kill (default 1; 2: "
                        "the control, which must fail)")
    p.add_argument("--kill-server-after", type=float,
                   help="with --kill-server during: kill the first server this long after "
                        "every node's discovery [s] (default 0.5)")
    p.add_argument("--secure", action="store_true",
                   help="DDS Security between the services (docker-compose.secure.yml)")
    p.add_argument("--realtime", action="store_true",
                   help="real time (docker-compose.realtime.yml), checked against the targets")
    p.add_argument("--timing-reported", action="store_true",
                   help="with --realtime: print the timing targets' figures, judge only that "
                        "nothing was lost and every node ran at its priority")
    p.add_argument("--scenario", help="the services' scenario, relative to the repository "
                   "(default: the compose file's)")
    args = p.parse_args()
    if args.seconds <= 0:
        p.error(f"--seconds {args.seconds} is not a positive duration")
    if args.scenario and not os.path.isfile(os.path.join(ROOT, args.scenario)):
        p.error(f"--scenario {args.scenario}: no such file in {ROOT}")
    if args.timing_reported and not args.realtime:
        p.error("--timing-reported needs --realtime")
    if args.realtime and args.secure:
        p.error("--realtime and --secure are separate variants")
    # A kill option that would do nothing is a mistake: the run would pass as the plain one.
    if args.secure and args.discovery_server:
        p.error("--secure and --discovery-server are separate variants")
    if not args.discovery_server and (args.kill_server or args.kill_servers or
                                      args.kill_server_after is not None):
        p.error("--kill-server, --kill-servers and --kill-server-after need --discovery-server")
    args.kill_server = args.kill_server or "during"
    if args.kill_server == "during" and args.kill_servers:
        p.error("--kill-servers needs --kill-server before")
    if args.kill_server == "before" and args.kill_server_after is not None:
        p.error("--kill-server-after needs --kill-server during")
    args.kill_servers = args.kill_servers or 1
    args.kill_server_after = 0.5 if args.kill_server_after is None else args.kill_server_after
    return args


def variant(args, work):
    """The compose files added to docker-compose.yml and the environment they are read with."""
    env = dict(os.environ)
    if args.scenario:
        env["COOP_SCENARIO"] = args.scenario
    extra = []
    if args.realtime:
        env["COOP_MODE"] = "realtime"
        env["COOP_PROFILE"] = "container_udp_best_effort"
        extra.append("docker-compose.realtime.yml")
    if args.discovery_server:
        env["COOP_PROFILE"] = "container_ds_best_effort" if args.realtime else "container_ds"
        return extra + ["docker-compose.discovery-server.yml"], env
    if args.secure:
        env["COOP_SECURITY_DIR"] = os.path.join(work, "security")
        sh(os.path.join(ROOT, "scripts", "make_security.sh"), "--out", env["COOP_SECURITY_DIR"],
           "--agents", "4", "--days", "2")
        return ["docker-compose.secure.yml"], env
    return extra, env


def start_services(args, services, tag, hub, work, programs, run_dir, override, spaces):
    """Every service in a namespace of its own, the discovery servers first (a client that
    starts before its server only retries later), killing servers before the nodes when asked.
    Returns the services in their order, the nodes (name, log, process) and the servers."""
    ordered = sorted(services.items(), key=lambda kv: (not kv[0].startswith("discovery"),
                                                       kv[0]))
    server_count = len([n for n in services if n.startswith("discovery")])
    nodes, servers = [], []
    for i, (name, svc) in enumerate(ordered):
        ns = add_host(tag, hub, i, svc["networks"]["coopnet"]["ipv4_address"])
        spaces.append(ns)
        log = open(os.path.join(work, f"{name}.log"), "w")
        child = start(ns, name, svc, programs, run_dir, override, log, args.realtime)
        if name.startswith("discovery"):
            servers.append((name, child))
            if args.kill_server == "before" and len(servers) == server_count:
                kill_before_the_nodes(primary_first(servers)[:args.kill_servers])
        else:
            nodes.append((name, log, child))
    return ordered, nodes, servers


def check_traffic(hub, tag, spaces, seconds):
    """Frames the bridge forwarded arrive on its ports (br0's own counters see only frames
    addressed to the bridge itself): at least one per step, or the run did not cross it."""
    packets = sum(int(sh("ip", "netns", "exec", hub, "cat",
                         f"/sys/class/net/{tag}p{i}/statistics/rx_packets"))
                  for i in range(len(spaces)))
    steps = int(seconds * 1000)
    if packets < steps:
        sys.exit(f"test_compose_netns: only {packets} packets crossed the bridge in {steps} steps")
    return packets


def main():
    args = parse_args()
    programs = os.path.join(os.path.abspath(args.build_dir), "src", "programs")
    work = tempfile.mkdtemp(prefix="coop_compose_")
    extra, env = variant(args, work)
    services = compose_services(extra, env)
    tag = f"cn{os.getpid() % 100000}"
    hub = f"{tag}_hub"
    spaces, servers = [], []
    run_dir = os.path.join(work, "run")
    override = ["--set", f"timing.duration_s={args.seconds}"]
    try:
        sh("ip", "netns", "add", hub)
        sh("ip", "netns", "exec", hub, "ip", "link", "add", "br0", "type", "bridge")
        sh("ip", "netns", "exec", hub, "ip", "link", "set", "br0", "up")
        ordered, nodes, servers = start_services(args, services, tag, hub, work, programs,
                                                 run_dir, override, spaces)
        names = [name for name, _, _ in nodes]
        first_server = (primary_first(servers)[0][1]
                        if servers and args.kill_server == "during" else None)
        sched_dir = os.path.join(work, "sched") if args.realtime else None
        if sched_dir:
            os.makedirs(sched_dir)
        failed = wait_nodes(nodes, first_server, args.kill_server_after,
                            lambda: discovery_times(work, names), sched_dir)
        drops = ", ".join(f"{name} {rcvbuf_errors(ns)}" for name, ns in zip(
            [n for n, _ in ordered], spaces))
        print(f"test_compose_netns: RcvbufErrors per namespace: {drops}")
        if failed:
            sys.exit("test_compose_netns: services failed:\n" + "\n".join(failed))
        check_no_profile_errors(work, names)
        times = discovery_times(work, names)
        print("test_compose_netns: discovery took " +
              ", ".join(f"{n} {t:.3f} s" for n, t in sorted(times.items())) +
              (f"; slowest {max(times.values()):.3f} s" if times else ""))
        packets = check_traffic(hub, tag, spaces, args.seconds)
        if args.realtime:
            check_realtime_targets(services, programs, override, work, run_dir, sched_dir,
                                   args.timing_reported)
            verdict = ("no node lost, every node at its priority" if args.timing_reported
                       else "real-time targets met, no node lost")
        else:
            check_against_coop_run(services, programs, override, work, run_dir)
            verdict = "time series identical to coop run"
        if args.secure:
            check_profile(run_dir, "container_secure")
        print(f"test_compose_netns: {len(services)} services on {len(spaces)} namespaces, "
              f"{packets} packets over the bridge, {verdict}")
    finally:
        for _, child in servers:
            if child.poll() is None:
                child.kill()
                child.wait()
        for ns in spaces + [hub]:
            subprocess.run(["ip", "netns", "del", ns], capture_output=True)
        # The identities' private keys are the test's own: they go with it.
        shutil.rmtree(os.path.join(work, "security"), ignore_errors=True)


if __name__ == "__main__":
    main()
