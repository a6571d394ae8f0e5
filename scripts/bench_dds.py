#!/usr/bin/python3
"""The DDS runtime's bench, in one run: latency of the project's path beside a raw Fast DDS
ping-pong of the same sample and profile, real-time wake-up jitter beside cyclictest's floor,
and the lockstep real-time factor with the participants as threads of one process and as
separate processes. With --repeat N, N passes and a table of medians and ranges (this VM is
noisy: quote medians). Prints a table and writes results/bench/bench.json.

Run after scripts/build.sh, as root (cyclictest and SCHED_FIFO need it)."""

import argparse
import json
import os
import statistics
import subprocess
import sys
import time

# scripts/experiment_realtime.py, beside this file, reads cyclictest's histogram; scripts/ holds
# programs, so no __pycache__ beside them.
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
sys.dont_write_bytecode = True
import experiment_realtime  # noqa: E402
import run_folder  # noqa: E402

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
BIN = os.path.join(ROOT, "build", "src", "programs")
SCENARIO = os.path.join(ROOT, "scenarios", "centralized.yaml")


def run(cmd, **kw):
    """Runs a command, failing loudly with its output."""
    done = subprocess.run(cmd, capture_output=True, text=True, **kw)
    if done.returncode != 0:
        sys.exit(f"bench_dds: {' '.join(cmd)} failed ({done.returncode}):\n{done.stderr[-2000:]}")
    return done.stdout


def pingpong(profile, processes, domain, samples, keyed=False):
    """Raw ping-pong one-way latency (us) of an AgentStateMsg (or its keyed variant)."""
    exe = os.path.join(BIN, "coop_bench_pingpong")
    common = ["--profile", profile, "--domain", str(domain), "--samples", str(samples),
              "--topic-prefix", f"bench_{domain}"] + (["--keyed"] if keyed else [])
    if not processes:
        return json.loads(run([exe, "--role", "both"] + common))["one_way_us"]
    pong = subprocess.Popen([exe, "--role", "pong"] + common, stdout=subprocess.DEVNULL,
                            stderr=subprocess.PIPE, text=True)
    try:
        return json.loads(run([exe, "--role", "ping"] + common))["one_way_us"]
    finally:
        pong.wait(timeout=30)


def launch(out, domain, duration, mode="lockstep", in_process=False, profile=None):
    """One `coop launch` run; returns its summary.json."""
    cmd = [os.path.join(BIN, "coop"), "launch", SCENARIO, "--set", f"timing.duration_s={duration}",
           "--out", out, "--domain", str(domain), "--topic-prefix", f"bench_{domain}",
           "--mode", mode]
    if profile:
        cmd += ["--profile", profile]
    if in_process:
        cmd.append("--in-process")
    run(cmd)
    try:
        return run_folder.read_summary(out)
    except run_folder.RunFolderError as e:
        sys.exit(f"bench_dds: {e}")


def cyclictest(seconds):
    """The machine's timer floor: cyclictest at 1 kHz, SCHED_FIFO 80; p50, p99, max (us)."""
    loops = int(seconds * 1000)
    text = run(["cyclictest", "-m", "-p", "80", "-i", "1000", "-l", str(loops), "-h", "5000",
                "-q"])
    floor = experiment_realtime.parse_cyclictest(text)
    if floor is None:
        sys.exit("bench_dds: cyclictest gave no histogram:\n" + text[-2000:])
    # A quantile past the histogram is known only as a lower bound: no figure to compare with.
    return {key: float("nan") if floor.get(f"{key}_lower_bound") else floor[key]
            for key in ("p50", "p99", "max", "count")}


def pooled(summaries, key):
    """Worst agent's p50/p99/max of a per-agent statistic."""
    return {q: max(s[key][q] for s in summaries) for q in ("p50", "p99", "max")}


LOCKSTEP_PROFILES = ("reliable", "lockstep_best_effort")


def measure(seconds, out, domain):
    """One pass of every measurement; returns them (also written to out/bench.json)."""
    os.makedirs(out, exist_ok=True)
    samples = int(seconds * 1000)
    r = {"date": time.strftime("%Y-%m-%d %H:%M:%S"), "seconds": seconds, "raw": {},
         "lockstep": {}}
    for profile in LOCKSTEP_PROFILES:
        for processes in (False, True):
            where = "processes" if processes else "threads"
            print(f"bench_dds: raw ping-pong, {profile}, {where} ...", flush=True)
            r["raw"][f"{profile}/{where}"] = pingpong(profile, processes, domain, samples)
            domain += 1
    print("bench_dds: keyed topic against a topic per agent (shm_best_effort, two processes) ...",
          flush=True)
    r["unkeyed_data_sharing_two_processes"] = pingpong("shm_best_effort", True, domain, samples)
    r["keyed_two_processes"] = pingpong("shm_best_effort", True, domain + 1, samples, keyed=True)
    domain += 2
    for profile in LOCKSTEP_PROFILES:
        for processes in (False, True):
            where = "processes" if processes else "threads"
            print(f"bench_dds: lockstep, {profile}, {where} ...", flush=True)
            s = launch(os.path.join(out, f"lockstep_{profile}_{where}"), domain, seconds,
                       in_process=not processes, profile=profile)
            domain += 1
            runtime = s["runtime"]
            r["lockstep"][f"{profile}/{where}"] = {
                "real_time_factor": runtime["simulator"]["real_time_factor"],
                "state_one_way_us": pooled(runtime["agents"], "state_one_way_us"),
                "command_one_way_us": {
                    q: max(c[q] for c in runtime["simulator"]["command_one_way_us"])
                    for q in ("p50", "p99", "max")},
            }
    print("bench_dds: real time, a process per participant ...", flush=True)
    rt = launch(os.path.join(out, "realtime_processes"), domain, seconds, mode="realtime")
    print("bench_dds: cyclictest ...", flush=True)
    r["cyclictest_us"] = cyclictest(seconds)
    r["realtime_processes"] = {
        "simulator_jitter_us": rt["runtime"]["simulator"]["wake_up_jitter_us"],
        "agent_jitter_us": pooled(rt["runtime"]["agents"], "wake_up_jitter_us"),
        "safe_torque_steps": rt["runtime"]["simulator"]["safe_torque_steps"],
        "sched_fifo": rt["runtime"]["simulator"]["sched_fifo"],
    }
    with open(os.path.join(out, "bench.json"), "w") as f:
        json.dump(r, f, indent=2)
    return r


def rows(r):
    """The report's rows of one pass: (quantity, project, baseline or None, target)."""
    out = []
    for key, run_stats in r["lockstep"].items():
        raw = r["raw"][key]
        for q in ("p50", "p99"):
            out.append((f"lockstep {key}: state one-way us ({q})",
                        run_stats["state_one_way_us"][q], raw[q], "<= 1.2x raw"))
        out.append((f"lockstep {key}: command one-way us (p50)",
                    run_stats["command_one_way_us"]["p50"], raw["p50"], "<= 1.2x raw"))
    for q in ("p50", "p99"):
        out.append((f"real time: simulator wake-up jitter us ({q})",
                    r["realtime_processes"]["simulator_jitter_us"][q], r["cyclictest_us"][q],
                    "p99 <= 1.5x cyclictest"))
        out.append((f"real time: agent wake-up jitter us ({q}, worst agent)",
                    r["realtime_processes"]["agent_jitter_us"][q], r["cyclictest_us"][q],
                    "p99 <= 1.5x cyclictest"))
    for q in ("p50", "p99"):
        out.append((f"keyed topic one-way us ({q}) vs a topic per agent (data sharing)",
                    r["keyed_two_processes"][q], r["unkeyed_data_sharing_two_processes"][q],
                    "measure"))
    for key, run_stats in r["lockstep"].items():
        target = ">= 10" if key.endswith("processes") else ">= 30"
        out.append((f"lockstep real-time factor, {key}", run_stats["real_time_factor"], None,
                    target))
    return out


def main():
    p = argparse.ArgumentParser(description=__doc__,
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--seconds", type=float, default=10.0,
                   help="simulated seconds per run (default %(default)s)")
    p.add_argument("--repeat", type=int, default=1,
                   help="passes; the table shows the median and the range (default %(default)s)")
    p.add_argument("--out", default=os.path.join(ROOT, "results", "bench"),
                   help="folder for bench.json and the runs (default %(default)s)")
    args = p.parse_args()
    if args.seconds <= 0:
        p.error("--seconds must be positive")
    if args.repeat < 1:
        p.error("--repeat must be at least 1")
    passes = []
    for n in range(args.repeat):
        print(f"bench_dds: pass {n + 1} of {args.repeat}", flush=True)
        out = args.out if args.repeat == 1 else os.path.join(args.out, f"pass_{n + 1}")
        passes.append(measure(args.seconds, out, 101 + 20 * n))
    table = [rows(r) for r in passes]
    with open(os.path.join(args.out, "bench.json"), "w") as f:
        json.dump({"passes": passes}, f, indent=2)

    def fmt(values):
        mid = statistics.median(values)
        return f"{mid:.1f}" if len(values) == 1 else f"{mid:.1f} ({min(values):.1f}-{max(values):.1f})"

    print(f"\nmeasured {passes[0]['date']}, {args.seconds:g} s per run, {args.repeat} pass(es): "
          "median (range)\n")
    print("| quantity | project | baseline | ratio | target |")
    print("| --- | --- | --- | --- | --- |")
    for i, (label, _, baseline, target) in enumerate(table[0]):
        project = [t[i][1] for t in table]
        if baseline is None:
            print(f"| {label} | {fmt(project)} | | | {target} |")
            continue
        base = [t[i][2] for t in table]
        ratio = [t[i][1] / t[i][2] if t[i][2] else float("nan") for t in table]
        print(f"| {label} | {fmt(project)} | {fmt(base)} | {fmt(ratio)} | {target} |")
    print(f"\nbench_dds: wrote {os.path.join(args.out, 'bench.json')}")


if __name__ == "__main__":
    main()
