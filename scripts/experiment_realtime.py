"""The real-time figures of a `coop experiment` folder: each run's timing and cost from its
summary.json, the timer floor cyclictest measured beside it (cyclictest.txt), the ratios between
them, and each cell's verdicts on the experiment file's targets.

The targets come from experiment.json as `coop experiment` wrote them from the file: a load, a
metric, "<=" or ">=", a limit. The metrics they may name are the ones this module and
experiment_results.py compute; the C++ loader's table (targetMetricRows) lists the same names,
and docs/experiments.md's table of them is checked against both.
"""
import math
import os
import re

CYCLICTEST_FILE = "cyclictest.txt"
VERDICT_WORDS = ("PASS", "MISS", "n/a")


def number(value):
    """A finite float, or None for anything else (absent keys, strings, NaN, booleans)."""
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        return None
    return float(value) if math.isfinite(value) else None


def dig(tree, *keys):
    """tree[k1][k2]... or None when any level is missing or not a dict."""
    for key in keys:
        if not isinstance(tree, dict):
            return None
        tree = tree.get(key)
    return tree


def _numbers(values):
    """The finite numbers of a list; a lone number counts as a list of one."""
    if number(values) is not None:
        return [float(values)]
    if not isinstance(values, list):
        return []
    return [v for v in map(number, values) if v is not None]


def _ratio(a, b):
    return a / b if a is not None and b else None


# ----------------------------------------------------------------------------- cyclictest

def parse_cyclictest(text):
    """cyclictest's histogram output (-h N -q): {"count", "overflows", "p50", "p99", "max",
    "p50_lower_bound", "p99_lower_bound"} in us, or None when it holds no sample.

    Histogram lines are "BUCKET COUNT [COUNT ...]", one count per measuring thread (summed);
    summary lines start with '#'. Wake-ups past the last bucket are only counted ("# Histogram
    Overflows:"): a quantile among them is known only as at least the histogram's size, and its
    *_lower_bound flag says so. The maximum ("# Max Latencies:") is exact either way."""
    counts, maxima, overflows, buckets = {}, [], 0, 0
    for line in text.splitlines():
        line = line.strip()
        if line.startswith("#"):
            found = re.match(r"#\s*Max Latencies:\s*(.*)", line)
            if found:
                maxima += [int(v) for v in found.group(1).split() if v.isdigit()]
            found = re.match(r"#\s*Histogram Overflows:\s*(.*)", line)
            if found:
                overflows += sum(int(v) for v in found.group(1).split() if v.isdigit())
            continue
        fields = line.split()
        if len(fields) >= 2 and all(f.isdigit() for f in fields):
            bucket = int(fields[0])
            counts[bucket] = counts.get(bucket, 0) + sum(int(f) for f in fields[1:])
            buckets = max(buckets, bucket + 1)
    total = sum(counts.values()) + overflows
    if total == 0:
        return None
    floor = {"count": total, "overflows": overflows}
    for name, share in (("p50", 0.50), ("p99", 0.99)):
        seen, value = 0, None
        for us in sorted(counts):
            seen += counts[us]
            if seen >= share * total:
                value = us
                break
        floor[name] = float(value if value is not None else buckets)
        floor[f"{name}_lower_bound"] = value is None
    last_bucket = max((us for us, c in counts.items() if c), default=0)
    floor["max"] = float(max(maxima)) if maxima else float(buckets if overflows else last_bucket)
    return floor


def read_cyclictest(folder):
    """The floor measured beside a run, None when the run had none or it holds no histogram."""
    try:
        with open(os.path.join(folder, CYCLICTEST_FILE), errors="replace") as f:
            return parse_cyclictest(f.read())
    except OSError:
        return None


# ----------------------------------------------------------------------------- one run

def _node_usage(summary, key):
    """(simulator, the highest agent, recorder) of one middleware.nodes usage key."""
    nodes = dig(summary, "middleware", "nodes")
    nodes = nodes if isinstance(nodes, dict) else {}
    agents = [number(dig(node, key)) for name, node in nodes.items() if name.startswith("agent_")]
    agents = [a for a in agents if a is not None]
    return (number(dig(nodes, "simulator", key)), max(agents) if agents else None,
            number(dig(nodes, "recorder", key)))


def realtime_metrics(summary, folder, baseline_object_rms_mm):
    """The real-time figures of one run: shares of its steps, jitter, its cost per period, the
    floor beside it and the ratios the targets judge. Lockstep runs lack most of them."""
    simulator = dig(summary, "runtime", "simulator") or {}
    agents = dig(summary, "runtime", "agents")
    agents = [a for a in agents if isinstance(a, dict)] if isinstance(agents, list) else []
    steps = number(simulator.get("steps"))
    steps = steps if steps and steps > 0 else None

    def percent(count):
        return None if count is None or steps is None else 100.0 * count / steps

    safe = _numbers(simulator.get("safe_torque_steps"))
    agent_jitter = [number(dig(a, "wake_up_jitter_us", "p99")) for a in agents]
    agent_jitter = [j for j in agent_jitter if j is not None]
    m = {"safe_torque_percent": percent(max(safe)) if safe else None,
         "overruns_percent": percent(number(simulator.get("overruns"))),
         "sim_jitter_p99_us": number(dig(simulator, "wake_up_jitter_us", "p99")),
         "sim_step_p99_us": number(dig(simulator, "compute_us", "p99")),
         "agent_jitter_p99_us": max(agent_jitter) if agent_jitter else None}
    for key, name in (("cpu_us_per_period", "cpu_us_per_period"),
                      ("wakeups_per_period", "wakeups_per_period")):
        m[f"sim_{name}"], m[f"agent_{name}"], m[f"recorder_{name}"] = _node_usage(summary, key)
    # With no row recorded the summary's RMS is over nothing: no figure, not a perfect one.
    object_rms_mm = number(dig(summary, "object", "object_rms_vs_desired_m"))
    if not number(summary.get("steps_recorded")):
        object_rms_mm = None
    m["object_rms_ratio"] = _ratio(None if object_rms_mm is None else 1e3 * object_rms_mm,
                                   baseline_object_rms_mm)
    m.update(floor_metrics(read_cyclictest(folder), m))
    return {k: v for k, v in m.items() if v is not None}


def realtime_notes(summary, folder):
    """What makes a real-time run's figures weaker than they look, in words."""
    notes = []
    for node, block in [("the simulator", dig(summary, "runtime", "simulator"))] + [
            (f"agent {k + 1}", a) for k, a in enumerate(dig(summary, "runtime", "agents") or [])]:
        if isinstance(block, dict) and block.get("sched_fifo") is False:
            notes.append(f"{node} ran without SCHED_FIFO")
    if os.path.exists(os.path.join(folder, CYCLICTEST_FILE)) and read_cyclictest(folder) is None:
        notes.append(f"{CYCLICTEST_FILE} holds no histogram (cyclictest needs root): no floor")
    return notes


def floor_metrics(floor, m):
    """cyclictest's p99 and what is judged against it. A p99 known only as a lower bound gives
    no ratio: dividing by it would flatter the run."""
    if floor is None:
        return {}
    p99 = None if floor["p99_lower_bound"] else floor["p99"]
    bound = None if p99 is None or m["sim_step_p99_us"] is None else p99 + m["sim_step_p99_us"]
    return {"cyclictest_p99_us": floor["p99"], "cyclictest_max_us": floor["max"],
            "cyclictest_p99_lower_bound": 1.0 if floor["p99_lower_bound"] else 0.0,
            "sim_jitter_x_cyclictest": _ratio(m["sim_jitter_p99_us"], p99),
            "agent_jitter_bound_us": bound,
            "agent_jitter_vs_bound": _ratio(m["agent_jitter_p99_us"], bound)}


# ----------------------------------------------------------------------------- targets

def targets_of(experiment):
    """The experiment's targets as experiment.json holds them; malformed entries are skipped."""
    targets = experiment.get("targets")
    out = []
    for t in targets if isinstance(targets, list) else []:
        if (isinstance(t, dict) and isinstance(t.get("load"), str)
                and isinstance(t.get("metric"), str) and t.get("op") in ("<=", ">=")
                and number(t.get("limit")) is not None):
            out.append(t)
    return out


def verdicts(load, medians, targets):
    """Each target of the cell's load on its medians: value, op, limit and PASS, MISS or n/a."""
    out = []
    for t in targets:
        if t["load"] != load:
            continue
        value = number(medians.get(t["metric"]))
        if value is None:
            verdict = "n/a"
        else:
            ok = value <= t["limit"] if t["op"] == "<=" else value >= t["limit"]
            verdict = "PASS" if ok else "MISS"
        out.append({"metric": t["metric"], "op": t["op"], "limit": t["limit"], "value": value,
                    "verdict": verdict})
    return out


def verdict_counts(cells):
    seen = [v["verdict"] for c in cells for v in c.verdicts]
    return {word: seen.count(word) for word in VERDICT_WORDS}
