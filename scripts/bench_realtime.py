#!/usr/bin/python3
"""The real-time mode as a user meets it: `coop launch --mode realtime` with a process per
participant, for each scenario, Fast DDS profile and machine load, beside cyclictest's timer floor
(measured at the same time, under the same load) and beside the scenario's lockstep run (`coop run`,
bit-identical to lockstep over DDS), which is what the real-time run would give with no timing
loss at all. Prints a Markdown table, the targets with PASS/MISS per cell, and the command line
that reproduces it.

Loads: idle (nothing added; whatever else runs on the machine still counts), stress
(stress-ng --cpu 2, both cores busy at normal priority, so SCHED_FIFO is what keeps the pace)
and disk (stress-ng --cpu 2 --hdd 1: the same, and a neighbour writing and reading files in the
output folder). Axes beside scenario, profile and load: the control rate (--rates) and the
number of arms (--arms, the ring scenarios of scripts/make_rings.py). --baseline runs a second
build (another checkout's coop, for instance the previous main in a worktree) in the same pass,
cell after cell, and --passes repeats the whole plan: the table gives each value's median over
the passes, and each build's figure beside the other's.

Besides the control quality, each cell gives each node's cost per control period: CPU time
(every thread, as the kernel counts it) and wake-ups (voluntary context switches: a thread
blocked and was woken), from the nodes' summary.json.

Run after scripts/build.sh, as root (cyclictest and SCHED_FIFO need it). The default, 30 s per
run over every cell, takes about six minutes; the table needs the machine to itself."""

import argparse
import csv
import json
import math
import os
import platform
import re
import shlex
import signal
import subprocess
import sys
import time
import xml.etree.ElementTree as ET

# scripts/run_folder.py, beside this file; scripts/ holds programs, so no __pycache__ beside them.
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
sys.dont_write_bytecode = True
import run_folder  # noqa: E402

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
COOP = os.path.join(ROOT, "build", "src", "programs", "coop")
SCENARIOS = ("centralized", "decentralized")
PROFILES = ("shm_best_effort", "udp_loopback")  # the default: the real-time sets
PROFILE_FILE = os.path.join(ROOT, "profiles", "coop.xml")
LOADS = ("idle", "stress", "disk")
# The neighbour each load starts (stress-ng arguments); the disk workers write in the out folder.
LOAD_ARGS = {"stress": ["--cpu", "2"], "disk": ["--cpu", "2", "--hdd", "1"]}
# The launcher starts these from its own folder, so a --coop without them cannot launch.
SIBLINGS = ("coop_simulator", "coop_agent", "coop_recorder")
FIRST_DOMAIN = 40
# Seconds a launch may take beyond its run: discovery (20 s at most, the launcher's default
# timeout), start-up and writing the run folder.
LAUNCH_SLACK_S = 60
# stress-ng outlives the cell by this much, so the load covers discovery and the run's end; it
# is stopped after the cell anyway and the timeout only matters if this script is killed hard.
STRESS_SLACK_S = 15

# The targets, by load. Under load, "jitter_ratio" bounds the simulator's p99 wake-up jitter as
# a multiple of cyclictest's p99 in the same cell; the worst agent's p99 is bounded by
# cyclictest's p99 plus the simulator's step p99 (its compute time): an agent runs below the
# simulator on the same two cores, so it may wait out a whole step of it.
TARGETS = {
    "idle": {"safe_torque_pct": 0.1, "commands_in_period_pct": 99.0, "rms_ratio": 1.05},
    "stress": {"safe_torque_pct": 1.0, "commands_in_period_pct": 97.0, "rms_ratio": 1.10,
               "jitter_ratio": 1.5},
}
TARGETS["disk"] = TARGETS["stress"]
# --arms N runs the ring of N arms made like each named scenario (scripts/make_rings.py).
RING_OF = {"centralized": "ring_{n}", "decentralized": "ring_{n}_decentralized"}


def say(text):
    """Progress and warnings go to stderr, so stdout is the report alone."""
    print(f"bench_realtime: {text}", file=sys.stderr, flush=True)


# ---- process groups ------------------------------------------------------------------------
# Every child starts in a session of its own: a Ctrl-C on the terminal then reaches this script
# only, which stops each group in its finally block in the order it chooses (the launcher gets a
# SIGTERM and time to stop its participants and remove their shared memory). Killing the whole
# group also reaches stress-ng's workers and the launcher's participants, not just the leaders.

LIVE = {}  # pid of a group leader -> its Popen, for every group not yet stopped


class Interrupted(Exception):
    """SIGTERM or SIGHUP: ends the bench through the same cleanup as a Ctrl-C."""


def _interrupted(signum, _frame):
    raise Interrupted(signal.Signals(signum).name)


def start(cmd, log_path):
    """Starts `cmd` as a new process group, its output (stdout and stderr) in log_path."""
    with open(log_path, "w") as log:
        proc = subprocess.Popen(cmd, stdin=subprocess.DEVNULL, stdout=log,
                                stderr=subprocess.STDOUT, cwd=ROOT, start_new_session=True)
    LIVE[proc.pid] = proc
    return proc


def stop(proc, first=signal.SIGTERM, grace_s=5.0):
    """Stops a group: `first`, then SIGKILL after grace_s; returns the leader's exit code."""
    if proc.poll() is None:
        try:
            os.killpg(proc.pid, first)
        except ProcessLookupError:
            pass
        try:
            proc.wait(timeout=grace_s)
        except subprocess.TimeoutExpired:
            try:
                os.killpg(proc.pid, signal.SIGKILL)
            except ProcessLookupError:
                pass
            proc.wait()
    # A leader can exit before its children (a killed stress-ng leaves its workers): sweep.
    try:
        os.killpg(proc.pid, signal.SIGKILL)
    except (ProcessLookupError, PermissionError):
        pass
    LIVE.pop(proc.pid, None)
    return proc.returncode


def stop_all():
    """The backstop of an interrupted bench: whatever group is still up. The grace suits the
    launcher, which gives its participants 5 s before it kills them."""
    for proc in reversed(list(LIVE.values())):
        stop(proc, grace_s=10.0)


def finish(proc, timeout_s):
    """Waits for a group's leader; past timeout_s stops the group. (exit code, timed out)."""
    try:
        proc.wait(timeout=timeout_s)
        return stop(proc), False
    except subprocess.TimeoutExpired:
        return stop(proc, grace_s=10.0), True


def tail(path, lines=8):
    try:
        with open(path, errors="replace") as f:
            return [line.rstrip("\n") for line in f.readlines()[-lines:]]
    except OSError:
        return []


# ---- cyclictest ----------------------------------------------------------------------------

def parse_cyclictest(text):
    """Reads cyclictest's histogram output (-h US, -q): p50, p99 and max wake-up latency in us.

    Histogram lines are "BUCKET COUNT [COUNT ...]", one count per measuring thread (summed here);
    the summary lines start with '#'. Wake-ups past the histogram's last bucket are only counted
    ("# Histogram Overflows:"): a quantile that falls among them is known only as ">= the
    histogram's size", reported with its *_lower_bound flag set. The maximum is exact either way
    ("# Max Latencies:", the worst thread's)."""
    counts = {}
    maxima, overflows, buckets = [], 0, 0
    for line in text.splitlines():
        line = line.strip()
        if line.startswith("#"):
            m = re.match(r"#\s*Max Latencies:\s*(.*)", line)
            if m:
                maxima += [int(v) for v in m.group(1).split() if v.isdigit()]
            m = re.match(r"#\s*Histogram Overflows:\s*(.*)", line)
            if m:
                overflows += sum(int(v) for v in m.group(1).split() if v.isdigit())
            continue
        fields = line.split()
        if len(fields) >= 2 and all(f.isdigit() for f in fields):
            bucket = int(fields[0])
            counts[bucket] = counts.get(bucket, 0) + sum(int(f) for f in fields[1:])
            buckets = max(buckets, bucket + 1)
    total = sum(counts.values()) + overflows
    r = {"count": total, "overflows": overflows}
    if total == 0:
        return None
    for name, q in (("p50", 0.50), ("p99", 0.99)):
        seen, value = 0, None
        for us in sorted(counts):
            seen += counts[us]
            if seen >= q * total:
                value = us
                break
        r[name] = float(value if value is not None else buckets)
        r[f"{name}_lower_bound"] = value is None
    if maxima:
        r["max"] = float(max(maxima))
    else:  # an older cyclictest without the summary line: the last non-empty bucket
        r["max"] = float(buckets if overflows else max(us for us, c in counts.items() if c))
    return r


# ---- summary.json and timeseries.csv -------------------------------------------------------

def dig(tree, path):
    """The value at a dotted path ("runtime.agents.0.overruns"), None where any part is missing."""
    for key in path.split("."):
        if isinstance(tree, list) and key.isdigit() and int(key) < len(tree):
            tree = tree[int(key)]
        elif isinstance(tree, dict) and key in tree:
            tree = tree[key]
        else:
            return None
    return tree


def is_number(v):
    return isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)


def per_agent(v):
    """A per-agent list of numbers (a lone number taken as one agent), else None."""
    if is_number(v):
        return [v]
    if isinstance(v, list) and v and all(is_number(x) for x in v):
        return v
    return None


def read_json(path):
    try:
        with open(path) as f:
            return json.load(f)
    except (OSError, ValueError):
        return None


def read_summary(folder):
    """A run folder's summary.json, or None when it is missing or not one (run_folder.py)."""
    try:
        return run_folder.read_summary(folder)
    except run_folder.RunFolderError:
        return None


def realtime_numbers(summary):
    """The table's numbers of one real-time run; None for each one summary.json cannot give, and
    the keys it lacked."""
    missing = []

    def get(path, want=is_number):
        v = dig(summary, path)
        if v is None or not want(v):
            missing.append(path)
            return None
        return v

    sim = "runtime.simulator."
    steps = get(sim + "steps")
    if steps is not None and steps <= 0:
        steps = None
    safe = per_agent(get(sim + "safe_torque_steps", per_agent))
    in_period = per_agent(get(sim + "commands_in_period", per_agent))
    overruns = get(sim + "overruns")
    agents = dig(summary, "runtime.agents")
    if not isinstance(agents, list) or not agents:
        missing.append("runtime.agents")
        agents = []
    agent_jitter = [get(f"runtime.agents.{i}.wake_up_jitter_us.p99") for i in range(len(agents))]
    state_missed = [get(f"runtime.agents.{i}.state_deadline_missed") for i in range(len(agents))]
    command_missed = per_agent(get(sim + "command_deadline_missed", per_agent))

    def pct(count):
        return None if count is None or steps is None else 100.0 * count / steps

    missed = None
    if command_missed is not None and agents and None not in state_missed:
        missed = int(sum(command_missed) + sum(state_missed))
    rms = get("object.object_rms_vs_desired_m")
    usage = {}
    for key in ("cpu_us_per_period", "wakeups_per_period"):
        nodes = dig(summary, "middleware.nodes") or {}
        agent_values = [get(f"middleware.nodes.{n}.{key}") for n in sorted(nodes)
                        if n.startswith("agent_")]
        usage[f"sim_{key}"] = get(f"middleware.nodes.simulator.{key}")
        usage[f"recorder_{key}"] = get(f"middleware.nodes.recorder.{key}")
        usage[f"agent_{key}"] = (max(agent_values) if agent_values and None not in agent_values
                                 else None)
    return {
        **usage,
        "steps": steps,
        # Worst agent: the most safe-torque steps, the fewest commands inside their period.
        "safe_torque_pct": pct(max(safe)) if safe else None,
        "commands_in_period_pct": pct(min(in_period)) if in_period else None,
        "overruns_pct": pct(overruns),
        "sim_jitter_p99_us": get(sim + "wake_up_jitter_us.p99"),
        "sim_step_p99_us": get(sim + "compute_us.p99"),
        "agent_jitter_p99_us": (max(agent_jitter) if agent_jitter and None not in agent_jitter
                                else None),
        "missed_deadlines": missed,
        "object_rms_mm": None if rms is None else 1e3 * rms,
        "sched_fifo": dig(summary, sim + "sched_fifo"),
        # The per-agent values behind the worst-agent columns, for the JSON.
        "per_agent": {"safe_torque_steps": safe, "commands_in_period": in_period,
                      "command_deadline_missed": command_missed,
                      "state_deadline_missed": state_missed, "wake_up_jitter_p99_us": agent_jitter},
    }, missing


def object_positions(path):
    """time (ms, rounded) -> actual object position, from a run's timeseries.csv; None if the
    file or its columns are missing. A row that does not parse (the cut-off last line of a
    stopped run) is skipped."""
    columns = ["time_s"] + [c for c in run_folder.timeseries_columns(0)
                            if c.startswith("object_actual_")]
    try:
        header = run_folder.read_header(path)
    except run_folder.RunFolderError:
        return None
    try:
        with open(path, newline="") as f:
            reader = csv.reader(f)
            next(reader, [])
            if not all(c in header for c in columns):
                return None
            at = [header.index(c) for c in columns]
            rows = {}
            for row in reader:
                try:
                    t, x, y, z = (float(row[i]) for i in at)
                except (ValueError, IndexError):
                    continue
                rows[round(t * 1e3)] = (x, y, z)
            return rows
    except OSError:
        return None


def deviation(realtime, lockstep):
    """RMS distance (mm) between the two runs' object positions at the times both recorded, and
    the share of the lockstep run's rows the real-time run matched (it may drop some)."""
    if not realtime or not lockstep:
        return None, None
    total, n = 0.0, 0
    for ms, p in realtime.items():
        q = lockstep.get(ms)
        if q is not None:
            total += sum((a - b) ** 2 for a, b in zip(p, q))
            n += 1
    if n == 0:
        return None, 0.0
    return 1e3 * math.sqrt(total / n), 100.0 * n / len(lockstep)


# ---- the runs ------------------------------------------------------------------------------

def scenario_name(name, arms):
    return RING_OF[name].format(n=arms) if arms else name


def scenario_file(name):
    return os.path.join(ROOT, "scenarios", f"{name}.yaml")


def overrides(args, rate_hz):
    out = ["--set", f"timing.duration_s={args.seconds:g}",
           "--set", f"timing.control_rate_hz={rate_hz:g}"]
    for s in args.set:
        out += ["--set", s]
    return out


def cell_name(c):
    """A cell's folder name: every axis that varies in this bench."""
    return "_".join([c["build"], c["scenario_file"], f"{c['rate_hz']:g}hz", c["profile"],
                     c["load"], f"p{c['pass']}"])


def lockstep_run(args, coop, name, rate_hz, folder):
    """The scenario's in-process run: the reference for the object error and for the path."""
    cmd = [coop, "run", scenario_file(name)] + overrides(args, rate_hz) + ["--out", folder,
                                                                          "--quiet"]
    log = folder + ".log"
    began, started = time.monotonic(), time.time()
    # In process, lockstep runs many times faster than real time; the bound only catches a hang.
    rc, timed_out = finish(start(cmd, log), max(120.0, 10.0 * args.seconds))
    r = {"command": shlex.join(cmd), "folder": folder, "exit_code": rc,
         "wall_s": time.monotonic() - began}
    summary_path = os.path.join(folder, run_folder.SUMMARY)
    summary = read_summary(folder) if rc == 0 else None
    if summary is not None and os.path.getmtime(summary_path) < started:
        summary = None  # an earlier bench's
    if summary is None:
        why = "timed out" if timed_out else f"exit code {rc}" if rc else "no fresh summary.json"
        r["error"] = why
        r["output_tail"] = tail(log)
        say(f"lockstep run of {name} FAILED ({why}); its columns are n/a. See {log}")
        return r, None
    rms = dig(summary, "object.object_rms_vs_desired_m")
    r["object_rms_mm"] = 1e3 * rms if is_number(rms) else None
    return r, object_positions(os.path.join(folder, run_folder.TIMESERIES))


def cell_run(args, i, c, lockstep, lockstep_rows):
    folder = os.path.join(args.out, cell_name(c))
    r = dict(c, folder=folder, domain=FIRST_DOMAIN + i % 150, status="ok", notes=[])
    load = c["load"]
    seconds = math.ceil(args.seconds)  # cyclictest and stress-ng take whole seconds
    stress = ct = launch = None
    began = time.monotonic()
    try:
        if load in LOAD_ARGS:
            stress = start(["stress-ng"] + LOAD_ARGS[load] +
                           ["--temp-path", args.out, "--timeout", f"{seconds + STRESS_SLACK_S}s"],
                           folder + ".stress-ng.log")
            time.sleep(1.0)  # the workers spin up before the run's discovery starts
            if stress.poll() is not None:
                r["status"] = "FAILED"
                r["error"] = f"stress-ng exited at once (exit code {stress.returncode})"
                r["output_tail"] = tail(folder + ".stress-ng.log")
                return r
        cmd = ([c["coop"], "launch", scenario_file(c["scenario_file"]), "--mode", "realtime",
                "--profile", c["profile"]] + overrides(args, c["rate_hz"]) +
               ["--out", folder, "--domain", str(r["domain"]), "--topic-prefix",
                f"bench_rt_{i}"])
        r["command"] = shlex.join(cmd)
        launched = time.time()
        launch = start(cmd, folder + ".log")
        # Together with the run, at the simulator's priority and period: the floor of this
        # machine under this load, which the run's jitter is compared with.
        interval_us = str(round(1e6 / c["rate_hz"]))
        ct = start(["cyclictest", "-m", "-q", "-p", "80", "-i", interval_us, "-D", f"{seconds}s",
                    "-h", "5000", "--policy=fifo"], folder + ".cyclictest.txt")
        rc, timed_out = finish(launch, args.seconds + LAUNCH_SLACK_S)
        r["exit_code"] = rc
        # A failed launch makes the floor moot: no need to sit out cyclictest's duration.
        ct_rc, _ = finish(ct, 30.0 if rc == 0 else 0.0)
        with open(folder + ".cyclictest.txt", errors="replace") as f:
            r["cyclictest_us"] = parse_cyclictest(f.read()) if ct_rc == 0 else None
        if r["cyclictest_us"] is None:
            r["notes"].append(f"cyclictest gave no histogram (exit code {ct_rc}): "
                              + " / ".join(tail(folder + ".cyclictest.txt", 3)))
        if stress is not None and stress.poll() is not None:
            r["notes"].append("stress-ng ended before the run did")
    finally:
        # The load goes last, so it does not slow the launcher's shutdown on an interrupt.
        for proc, grace_s in ((launch, 10.0), (ct, 5.0), (stress, 5.0)):
            if proc is not None:
                stop(proc, grace_s=grace_s)
    r["wall_s"] = time.monotonic() - began

    summary_path = os.path.join(folder, run_folder.SUMMARY)
    summary = read_summary(folder) if rc == 0 else None
    # A summary.json from an earlier bench is not this run's.
    if summary is not None and os.path.getmtime(summary_path) < launched:
        summary = None
    if summary is None:
        r["status"] = "FAILED"
        r["error"] = ("timed out" if timed_out else f"exit code {rc}" if rc
                      else "no fresh summary.json")
        r["output_tail"] = tail(folder + ".log")
        return r

    numbers, missing = realtime_numbers(summary)
    r.update(numbers)
    r["missing_keys"] = missing
    if numbers["sched_fifo"] is False:
        r["notes"].append("the simulator ran without SCHED_FIFO")
    floor = (r.get("cyclictest_us") or {})
    floor_p99 = None if floor.get("p99_lower_bound", True) else floor.get("p99")
    r["cyclictest_p99_us"] = floor.get("p99")
    for key in ("sim", "agent"):
        jitter = r[f"{key}_jitter_p99_us"]
        r[f"{key}_jitter_ratio"] = jitter / floor_p99 if jitter is not None and floor_p99 else None
    r["agent_jitter_bound_us"] = agent_jitter_bound(floor_p99, r["sim_step_p99_us"])
    r["lockstep_object_rms_mm"] = lockstep.get("object_rms_mm")
    a, b = r["object_rms_mm"], r["lockstep_object_rms_mm"]
    r["rms_ratio"] = a / b if a is not None and b else None
    r["object_vs_lockstep_rms_mm"], r["rows_matched_pct"] = deviation(
        object_positions(os.path.join(folder, run_folder.TIMESERIES)), lockstep_rows)
    if r["rows_matched_pct"] is not None and r["rows_matched_pct"] < 99.0:
        r["notes"].append(f"only {r['rows_matched_pct']:.1f} % of the lockstep rows matched")
    if not r["rows_matched_pct"]:  # nothing recorded: the summary's RMS of no rows is no figure
        r["object_rms_mm"] = r["rms_ratio"] = None
        r["notes"].append("no row of the lockstep run was recorded: no object RMS")
    r["targets"] = verdicts(r)
    return r


def agent_jitter_bound(cyclictest_p99_us, sim_step_p99_us):
    """The worst agent's p99 wake-up jitter target [us]: the machine's floor under the load plus
    one simulator step; None when either is unknown."""
    if cyclictest_p99_us is None or sim_step_p99_us is None:
        return None
    return cyclictest_p99_us + sim_step_p99_us


def verdicts(r):
    """PASS/MISS of each targeted value of a cell (None where the value is n/a)."""
    t = TARGETS[r["load"]]
    checks = {
        "safe_torque_pct": ("<=", t["safe_torque_pct"], r["safe_torque_pct"]),
        "commands_in_period_pct": (">=", t["commands_in_period_pct"],
                                   r["commands_in_period_pct"]),
        "rms_ratio": ("<=", t["rms_ratio"], r["rms_ratio"]),
    }
    if "jitter_ratio" in t:
        checks["sim_jitter_ratio"] = ("<=", t["jitter_ratio"], r["sim_jitter_ratio"])
        checks["agent_jitter_p99_us"] = ("<=", r.get("agent_jitter_bound_us"),
                                         r["agent_jitter_p99_us"])
    out = {}
    for key, (op, limit, value) in checks.items():
        ok = (None if value is None or limit is None
              else value <= limit if op == "<=" else value >= limit)
        out[key] = {"value": value, "op": op, "limit": limit,
                    "verdict": None if ok is None else "PASS" if ok else "MISS"}
    return out


# ---- the report ----------------------------------------------------------------------------

def fmt(v, digits):
    return "n/a" if v is None else f"{v:.{digits}f}"


def jitter_cell(us, ratio):
    if us is None:
        return "n/a"
    return f"{us:.0f} (x{ratio:.2f})" if ratio is not None else f"{us:.0f}"


def floor_cell(r):
    floor = r.get("cyclictest_us")
    if not floor:
        return "n/a"
    return (">=" if floor["p99_lower_bound"] else "") + f"{floor['p99']:.0f}"


HEADER = ("build", "scenario", "rate Hz", "profile", "load", "passes ok",
          "safe torque % (worst agent)", "commands in period % (worst agent)",
          "overruns % of steps", "sim jitter p99 us (x cyclictest)",
          "worst agent jitter p99 us (x cyclictest)", "cyclictest p99 us", "missed deadlines",
          "object RMS mm", "lockstep object RMS mm", "ratio (rt/lockstep)",
          "object vs lockstep RMS mm", "CPU us/period sim / worst agent / recorder",
          "wake-ups/period sim / worst agent / recorder")
KEY_COLUMNS = 6  # build .. passes ok


def per_node(r, key, digits):
    return " / ".join(fmt(r.get(f"{node}_{key}"), digits)
                      for node in ("sim", "agent", "recorder"))


def row(r):
    head = [r["build"], r["scenario_file"], f"{r['rate_hz']:g}", r["profile"], r["load"],
            f"{r['passes_ok']} of {r['passes']}"]
    if r["status"] != "ok":
        return head + [f"FAILED ({r['error']})"] + [""] * (len(HEADER) - KEY_COLUMNS - 1)
    return head + [
        fmt(r["safe_torque_pct"], 2), fmt(r["commands_in_period_pct"], 2),
        fmt(r["overruns_pct"], 2),
        jitter_cell(r["sim_jitter_p99_us"], r["sim_jitter_ratio"]),
        jitter_cell(r["agent_jitter_p99_us"], r["agent_jitter_ratio"]),
        floor_cell(r), "n/a" if r["missed_deadlines"] is None else f"{r['missed_deadlines']:g}",
        fmt(r["object_rms_mm"], 3), fmt(r["lockstep_object_rms_mm"], 3),
        fmt(r["rms_ratio"], 3), fmt(r["object_vs_lockstep_rms_mm"], 3),
        per_node(r, "cpu_us_per_period", 0), per_node(r, "wakeups_per_period", 1)]


# The numbers a cell's passes are summed up by: each one's median over the passes that ran.
MEDIAN_KEYS = ("safe_torque_pct", "commands_in_period_pct", "overruns_pct", "sim_jitter_p99_us",
               "agent_jitter_p99_us", "sim_jitter_ratio", "agent_jitter_ratio",
               "sim_step_p99_us", "agent_jitter_bound_us",
               "missed_deadlines", "object_rms_mm", "lockstep_object_rms_mm", "rms_ratio",
               "object_vs_lockstep_rms_mm", "rows_matched_pct", "cyclictest_p99_us",
               "sim_cpu_us_per_period", "agent_cpu_us_per_period",
               "recorder_cpu_us_per_period", "sim_wakeups_per_period",
               "agent_wakeups_per_period", "recorder_wakeups_per_period")
AXES = ("build", "scenario_file", "rate_hz", "profile", "load")


def median(values):
    v = sorted(x for x in values if is_number(x))
    if not v:
        return None
    mid = len(v) // 2
    return v[mid] if len(v) % 2 else 0.5 * (v[mid - 1] + v[mid])


def merge_passes(runs):
    """One table cell from its passes: the medians of the passes that completed."""
    ok = [r for r in runs if r["status"] == "ok"]
    m = {k: runs[0][k] for k in AXES + ("scenario",)}
    m.update(passes=len(runs), passes_ok=len(ok), notes=[], folders=[r["folder"] for r in runs])
    if not ok:
        m.update(status="FAILED", error=runs[0].get("error", "?"),
                 output_tail=runs[0].get("output_tail", []), folder=runs[0]["folder"])
        return m
    m["status"] = "ok"
    for k in MEDIAN_KEYS:
        m[k] = median(r.get(k) for r in ok)
    floors = [r["cyclictest_us"] for r in ok if r.get("cyclictest_us")]
    m["cyclictest_us"] = ({"p99": m["cyclictest_p99_us"],
                           "p99_lower_bound": any(f["p99_lower_bound"] for f in floors)}
                          if floors else None)
    for r in ok:
        m["notes"] += [f"pass {r['pass']}: {n}" for n in r["notes"]]
    for r in runs:
        if r["status"] != "ok":
            m["notes"].append(f"pass {r['pass']} FAILED ({r['error']}); see {r['folder']}.log")
    m["missing_keys"] = sorted({k for r in ok for k in r.get("missing_keys", [])})
    m["targets"] = verdicts(m)
    return m


LABELS = {"safe_torque_pct": ("safe torque", " %", 2),
          "commands_in_period_pct": ("in period", " %", 2),
          "rms_ratio": ("RMS ratio", "", 3),
          "sim_jitter_ratio": ("sim jitter", "x cyclictest", 2),
          "agent_jitter_p99_us": ("agent jitter", " us", 0)}


def cell_line(r):
    name = " / ".join([r["build"], r["scenario_file"], f"{r['rate_hz']:g} Hz", r["profile"],
                       r["load"]])
    if r["status"] != "ok":
        lines = [f"- {name}: FAILED ({r['error']}); last lines of its output:"]
        return "\n".join(lines + [f"      {line}" for line in r.get("output_tail", [])])
    parts = []
    for key, v in r["targets"].items():
        label, unit, digits = LABELS[key]
        if v["verdict"] is None:
            parts.append(f"{label} n/a")
        else:
            value = f"x{v['value']:.{digits}f}" if unit == "x cyclictest" \
                else f"{v['value']:.{digits}f}{unit}"
            if unit == " us":  # a bound of this cell's own: say it
                value += f" (<= {v['limit']:.{digits}f})"
            parts.append(f"{label} {value} {v['verdict']}")
    line = f"- {name}: " + "; ".join(parts)
    extra = list(r["notes"])
    if r.get("missing_keys"):
        extra.append("missing from summary.json: " + ", ".join(r["missing_keys"]))
    return line + "".join(f"\n    ({note})" for note in extra)


def reproduce(args):
    """The command line that gives this table again, every choice spelled out."""
    cmd = [os.path.join(ROOT, "scripts", "bench_realtime.py"), "--seconds", f"{args.seconds:g}",
           "--scenarios", ",".join(args.scenarios), "--profiles", ",".join(args.profiles),
           "--loads", ",".join(args.loads), "--rates", ",".join(f"{r:g}" for r in args.rates),
           "--passes", str(args.passes), "--out", args.out, "--coop", args.coop]
    if args.arms:
        cmd += ["--arms", ",".join(str(n) for n in args.arms)]
    if args.baseline:
        cmd += ["--baseline", args.baseline]
    for s in args.set:
        cmd += ["--set", s]
    if args.label:
        cmd += ["--label", args.label]
    if args.json:
        cmd += ["--json", args.json]
    return shlex.join(cmd)


def report(args, date, lockstep, cells):
    title = f"Real-time bench{': ' + args.label if args.label else ''}"
    print(f"\n## {title}\n")
    builds = f"new = {args.coop}" + (f", baseline = {args.baseline}" if args.baseline else "")
    print(f"{date}, {platform.node()}, Linux {platform.release()}, {os.cpu_count()} CPUs; "
          f"{args.seconds:g} s per run, medians of {args.passes} pass(es); {builds}; "
          "realtime = `coop launch --mode realtime`, a process per participant; cyclictest -p 80 "
          "at the control period during the run, under the same load"
          + (f"; --set {' '.join(args.set)}" if args.set else "") + "\n")
    print("| " + " | ".join(HEADER) + " |")
    print("|" + " --- |" * len(HEADER))
    for r in cells:
        print("| " + " | ".join(row(r)) + " |")
    print("\nTargets: idle: safe torque <= 0.1 %, commands in period >= 99 %, object RMS within "
          "5 % of lockstep (ratio <= 1.05); stress: safe torque <= 1 %, commands in period "
          ">= 97 %, ratio <= 1.10, simulator jitter p99 <= 1.5x cyclictest, worst agent jitter "
          "p99 <= cyclictest p99 + the simulator's step p99; disk as stress.\n")
    for r in cells:
        print(cell_line(r))
    verdicts_seen = [v["verdict"] for r in cells if r["status"] == "ok"
                     for v in r["targets"].values()]
    failed = sum(r["status"] != "ok" for r in cells)
    print(f"\n{verdicts_seen.count('PASS')} PASS, {verdicts_seen.count('MISS')} MISS, "
          f"{verdicts_seen.count(None)} n/a; {failed} of {len(cells)} cells FAILED")
    for name, ref in lockstep.items():
        if "error" in ref:
            print(f"lockstep reference {' '.join(map(str, name))} FAILED ({ref['error']}): "
                  f"{ref['command']}")
            for line in ref.get("output_tail", []):
                print(f"      {line}")
    print(f"\nReproduce: {reproduce(args)}")


# ---- options -------------------------------------------------------------------------------

def profile_sets(path):
    """The profile sets a file declares: the names of its participant profiles."""
    root = ET.parse(path).getroot()
    return tuple(e.get("profile_name") for e in root.iter()
                 if e.tag.split("}")[-1] == "participant" and e.get("profile_name"))


def choices(allowed, what):
    """A comma list whose items are all in `allowed` (order kept, duplicates dropped)."""
    def parse(text):
        items = [s.strip() for s in text.split(",") if s.strip()]
        if not items:
            raise argparse.ArgumentTypeError(f"no {what} given")
        bad = [s for s in items if s not in allowed]
        if bad:
            raise argparse.ArgumentTypeError(
                f"unknown {what} {', '.join(bad)} (choose from {', '.join(allowed)})")
        return list(dict.fromkeys(items))
    return parse


def positive_seconds(text):
    try:
        v = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"not a number: {text!r}") from None
    if not math.isfinite(v) or v <= 0:
        raise argparse.ArgumentTypeError(f"must be a positive number of seconds, not {text}")
    return v


def number_list(what, low, high, integer=False):
    """A comma list of numbers in [low, high] (order kept, duplicates dropped)."""
    def parse(text):
        out = []
        for item in (t.strip() for t in text.split(",")):
            try:
                v = int(item) if integer else float(item)
            except ValueError:
                raise argparse.ArgumentTypeError(f"{what}: not a number: {item!r}") from None
            if not math.isfinite(v) or not low <= v <= high:
                raise argparse.ArgumentTypeError(f"{what} must be in {low:g} .. {high:g}, not "
                                                 f"{item}")
            out.append(v)
        return list(dict.fromkeys(out))
    return parse


def override(text):
    key, sep, value = text.partition("=")
    if not sep or not key.strip() or not value.strip():
        raise argparse.ArgumentTypeError(f"expected KEY=VALUE, not {text!r}")
    if key.strip() == "timing.duration_s":
        raise argparse.ArgumentTypeError("set the duration with --seconds")
    return text


def parse_args():
    p = argparse.ArgumentParser(prog="bench_realtime", description=__doc__,
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--seconds", type=positive_seconds, default=30.0,
                   help="duration of every run, lockstep and real time (default %(default)g)")
    p.add_argument("--scenarios", type=choices(SCENARIOS, "scenario"), default=list(SCENARIOS),
                   help=f"comma list of scenarios/<name>.yaml (default {','.join(SCENARIOS)})")
    p.add_argument("--profiles", type=choices(profile_sets(PROFILE_FILE), "profile"), default=list(PROFILES),
                   help=f"comma list of Fast DDS profiles (default {','.join(PROFILES)})")
    p.add_argument("--loads", type=choices(LOADS, "load"), default=list(LOADS),
                   help=f"comma list of machine loads (default {','.join(LOADS)})")
    p.add_argument("--rates", type=number_list("rate", 10, 10000), default=[1000.0],
                   help="comma list of control rates [Hz] (default 1000)")
    p.add_argument("--arms", type=number_list("arms", 2, 24, integer=True), default=[],
                   help="comma list of arm counts: each scenario's ring of that many arms "
                        "(scenarios/ring_N*.yaml, made by scripts/make_rings.py)")
    p.add_argument("--passes", type=number_list("passes", 1, 20, integer=True), default=[1],
                   help="how often the whole plan runs; the table gives medians (default 1)")
    p.add_argument("--baseline", metavar="COOP",
                   help="a second build's coop program, run beside --coop cell by cell (for "
                        "instance the previous main built in a worktree)")
    p.add_argument("--out", default=os.path.join(ROOT, "results", "bench_realtime"),
                   help="folder for the run folders and logs (default %(default)s)")
    p.add_argument("--coop", default=COOP,
                   help="the coop program; coop_simulator, coop_agent and coop_recorder must be "
                        "beside it (default %(default)s)")
    p.add_argument("--set", type=override, action="append", default=[], metavar="KEY=VALUE",
                   help="scenario override for every coop run, e.g. "
                        "realtime.participant_threads=set_after (repeatable)")
    p.add_argument("--json", metavar="FILE", help="also write every number to FILE as JSON")
    p.add_argument("--label", default="", help="text for the table's title")
    args = p.parse_args()
    if len(args.passes) != 1:
        p.error("--passes takes one number")
    args.passes = args.passes[0]
    args.coop = os.path.abspath(args.coop)
    args.baseline = os.path.abspath(args.baseline) if args.baseline else None
    for n in args.arms:
        for name in args.scenarios:
            ring = scenario_name(name, n)
            if not os.path.exists(scenario_file(ring)):
                p.error(f"no scenarios/{ring}.yaml for --arms {n} (make it with "
                        f"scripts/make_rings.py {n})")
    args.out = os.path.abspath(args.out)
    args.json = os.path.abspath(args.json) if args.json else None
    for coop in [args.coop] + ([args.baseline] if args.baseline else []):
        if not os.access(coop, os.X_OK):
            p.error(f"no coop program at {coop} (build with scripts/build.sh, or pass --coop)")
        here = os.path.dirname(coop)
        lacking = [s for s in SIBLINGS if not os.access(os.path.join(here, s), os.X_OK)]
        if lacking:
            p.error(f"{', '.join(lacking)} missing beside {coop}; coop launch needs them there")
    needed = ["cyclictest"] + (["stress-ng"] if set(args.loads) & set(LOAD_ARGS) else [])
    for tool in needed:
        if not any(os.access(os.path.join(d, tool), os.X_OK)
                   for d in os.environ.get("PATH", "").split(os.pathsep) if d):
            p.error(f"{tool} not found on PATH (apt-get install rt-tests stress-ng)")
    return args


def make_plan(args):
    """Every run, pass after pass; within a pass each cell's builds one after the other, so a
    slow minute of the machine hits both."""
    builds = [("new", args.coop)] + ([("baseline", args.baseline)] if args.baseline else [])
    plan = []
    for n_pass in range(1, args.passes + 1):
        for name in args.scenarios:
            for arms in args.arms or [0]:
                for rate in args.rates:
                    for profile in args.profiles:
                        for load in args.loads:
                            for build, coop in builds:
                                plan.append({"pass": n_pass, "build": build, "coop": coop,
                                             "scenario": name, "arms": arms,
                                             "scenario_file": scenario_name(name, arms),
                                             "rate_hz": rate, "profile": profile,
                                             "load": load})
    return plan


def lockstep_key(c):
    return (c["build"], c["scenario_file"], c["rate_hz"])


def merge_cells(runs):
    """The passes of each cell merged, in the plan's order."""
    groups = {}
    for r in runs:
        groups.setdefault(tuple(r[k] for k in AXES), []).append(r)
    return [merge_passes(g) for g in groups.values()]


def clean(value):
    """JSON has no NaN: non-finite numbers become null."""
    if isinstance(value, float) and not math.isfinite(value):
        return None
    if isinstance(value, dict):
        return {k: clean(v) for k, v in value.items()}
    if isinstance(value, list):
        return [clean(v) for v in value]
    return value


def main():
    args = parse_args()
    if os.geteuid() != 0:
        say("not root: cyclictest and SCHED_FIFO will likely fail or fall back")
    signal.signal(signal.SIGTERM, _interrupted)
    signal.signal(signal.SIGHUP, _interrupted)
    os.makedirs(args.out, exist_ok=True)
    date = time.strftime("%Y-%m-%d %H:%M:%S")
    plan = make_plan(args)
    # First guesses, replaced by the measured times as the bench goes: a launch costs its run,
    # about 5 s of discovery and shutdown and 1 s of stress-ng warm-up; lockstep runs in process
    # several times faster than real time.
    cell_s, lockstep_s = [], []
    guess_cell, guess_lockstep = args.seconds + 6.0, args.seconds / 5.0 + 2.0
    references = sorted({lockstep_key(c) for c in plan})
    lockstep, lockstep_rows, runs = {}, {}, []

    def left(done_cells):
        per_cell = sum(cell_s) / len(cell_s) if cell_s else guess_cell
        per_lockstep = sum(lockstep_s) / len(lockstep_s) if lockstep_s else guess_lockstep
        s = (len(plan) - done_cells) * per_cell + (len(references) - len(lockstep)) * per_lockstep
        return f"{s / 60:.1f} min" if s >= 90 else f"{s:.0f} s"

    say(f"{len(plan)} runs and {len(references)} lockstep references, about {left(0)}; "
        f"runs and logs in {args.out}")
    interrupted = None
    try:
        for i, c in enumerate(plan):
            key = lockstep_key(c)
            if key not in lockstep:
                say(f"lockstep reference of {key[1]} at {key[2]:g} Hz, {key[0]} build "
                    f"(about {left(i)} left)")
                folder = os.path.join(args.out, f"{key[0]}_{key[1]}_{key[2]:g}hz_lockstep")
                try:
                    lockstep[key], lockstep_rows[key] = lockstep_run(args, c["coop"], key[1],
                                                                     key[2], folder)
                    lockstep_s.append(lockstep[key]["wall_s"])
                except OSError as e:  # e.g. a rebuild removed the program meanwhile
                    lockstep[key], lockstep_rows[key] = {"error": str(e), "command": ""}, None
            say(f"run {i + 1} of {len(plan)}: {cell_name(c)} (about {left(i)} left)")
            try:
                r = cell_run(args, i, c, lockstep[key], lockstep_rows[key])
            except OSError as e:
                r = dict(c, status="FAILED", error=str(e), notes=[],
                         folder=os.path.join(args.out, cell_name(c)))
            if r["status"] != "ok":
                say(f"run {i + 1} FAILED ({r['error']}); see {r['folder']}.log")
            if "wall_s" in r:
                cell_s.append(r["wall_s"])
            runs.append(r)
    except (KeyboardInterrupt, Interrupted) as e:
        interrupted = str(e) or "SIGINT"
    finally:
        # A second Ctrl-C must not cut the cleanup short and leave stress-ng spinning.
        for signum in (signal.SIGINT, signal.SIGTERM, signal.SIGHUP):
            signal.signal(signum, signal.SIG_IGN)
        stop_all()
    cells = merge_cells(runs)
    if interrupted:
        say(f"interrupted ({interrupted}); every process it started is stopped")
        if not cells:
            return 130
        say(f"the table has the {len(runs)} finished runs of {len(plan)}")
    report(args, date, lockstep, cells)
    if args.json:
        with open(args.json, "w") as f:
            json.dump(clean({"date": date, "host": platform.node(), "kernel": platform.release(),
                             "command": reproduce(args), "seconds": args.seconds,
                             "set": args.set, "label": args.label, "targets": TARGETS,
                             "lockstep": [dict(v, key=list(k)) for k, v in lockstep.items()],
                             "cells": cells, "runs": runs}), f, indent=2)
        say(f"wrote {args.json}")
    if interrupted:
        return 130
    return 1 if any(r["status"] != "ok" for r in cells) else 0


if __name__ == "__main__":
    sys.exit(main())
