#!/usr/bin/env python3
"""What an agent lost mid-carry did to the object: one row per faulted run folder.

Each faulted run (of a scenarios/faults/ file, by `coop run` or `coop launch --mode realtime`)
is compared with a run of the same scenario without the fault (its `extends:` base, by
`coop run`), row by row on the time column:

    coop run scenarios/four_arms.yaml --out /tmp/base4
    coop launch scenarios/faults/four_arms_release.yaml --mode realtime --out /tmp/f4r
    scripts/fault_report.py --baseline /tmp/base4 /tmp/f4r

Over the time after the loss (the scenario's faults.lost_agents[0].time_s):
  drop          largest z_baseline - z_faulted of the object [mm]
  deviation     largest distance of the object from the baseline's [mm]
  peak error    largest |p_o - p_od| [mm] (the baseline's over the same time in brackets)
  final error   |p_o - p_od| at the last row [mm]
  full load     time from the loss until the survivors' vertical grasp forces sum to within 5 %
                of what every arm carried in the 0.5 s before it, for 0.5 s [s]
  internal peak largest internal (null-space) force of an arm still holding [N] (baseline)
  detection     when the simulator and the survivors found the agent lost, after the kill [ms]
                (runtime statistics of summary.json; absent in process)

A run whose lost agent rejoined (faults.lost_agents[0].rejoin_after_s) gets a second table: the
step it rejoined, the largest step-to-step change of each arm's applied torque over the second
after it against the largest over [1 s, loss) of the same run, and the object's peak error over
that second (the baseline's over the same second in brackets).
"""

import argparse
import json
import math
import os
import sys

import yaml  # python3-yaml, Debian's

# scripts/run_folder.py, beside this file; scripts/ holds programs, so no __pycache__ beside them.
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
sys.dont_write_bytecode = True
import run_folder  # noqa: E402


def read_rows(folder):
    try:
        return run_folder.read_rows(os.path.join(folder, run_folder.TIMESERIES))
    except run_folder.RunFolderError as e:
        sys.exit(f"fault_report: {e}")


def read_summary(folder):
    try:
        return run_folder.read_summary(folder)
    except run_folder.RunFolderError as e:
        sys.exit(f"fault_report: {e}")


def read_scenario(folder):
    path = os.path.join(folder, "scenario.yaml")
    try:
        with open(path) as f:
            return yaml.safe_load(f)
    except OSError as e:
        sys.exit(f"fault_report: {path}: {e.strerror}")


def vec(row, prefix):
    return [float(row[f"{prefix}_{a}_m"]) for a in "xyz"]


def dist(a, b):
    return math.sqrt(sum((x - y) ** 2 for x, y in zip(a, b)))


def full_load_time(rows, t_loss, survivors, carriers, dt):
    """Seconds from the loss until the survivors carry what every carrier did before it."""
    before = [r for r in rows if t_loss - 0.5 <= float(r["time_s"]) < t_loss]
    if not before:
        return None
    load = sum(sum(float(r[f"a{i}_grasp_force_z_n"]) for i in carriers) for r in before)
    load /= len(before)
    steady_s, start = 0.0, None
    for r in rows:
        t = float(r["time_s"])
        if t < t_loss:
            continue
        carried = sum(float(r[f"a{i}_grasp_force_z_n"]) for i in survivors)
        if abs(carried - load) <= 0.05 * abs(load):
            start = t if start is None else start
            steady_s += dt
            if steady_s >= 0.5:
                return start - t_loss
        else:
            steady_s, start = 0.0, None
    return None


def internal_peak(rows, t_loss, arms):
    peak = 0.0
    for r in rows:
        if float(r["time_s"]) >= t_loss:
            for i in arms:
                f = [float(r[f"a{i}_internal_force_{a}_n"]) for a in "xyz"]
                peak = max(peak, math.sqrt(sum(x * x for x in f)))
    return peak


def torque_step(rows, arm, t0, t1):
    """Largest step-to-step change of arm's applied torque over [t0, t1) [N m]."""
    largest, previous = 0.0, None
    for r in rows:
        tau = [float(r[f"a{arm}_tau_applied_{j}_n_m"]) for j in (1, 2, 3)]
        t = float(r["time_s"])
        if previous is not None and t0 <= t < t1:
            largest = max(largest, max(abs(a - b) for a, b in zip(tau, previous)))
        previous = tau
    return largest


def rejoin_metrics(rows, baseline_rows, summary, lost, n, dt, t_loss):
    agents = (summary.get("runtime") or {}).get("agents") or []
    stats = agents[lost - 1] if len(agents) >= lost and isinstance(agents[lost - 1], dict) else {}
    step = stats.get("rejoined_at_step", -1)
    if step is None or step < 0:
        return None
    t0 = step * dt
    window = lambda rs: [r for r in rs if t0 <= float(r["time_s"]) < t0 + 1.0]
    err = lambda r, p: dist(vec(r, p + "_actual"), vec(r, p + "_desired"))
    return {
        "rejoined_at_s": t0,
        "torque_step_n_m": {a: torque_step(rows, a, t0, t0 + 1.0) for a in range(1, n + 1)},
        "normal_torque_step_n_m": {a: torque_step(rows, a, 1.0, t_loss) for a in range(1, n + 1)},
        "peak_error_mm": 1e3 * max(err(r, "object") for r in window(rows)),
        "baseline_peak_error_mm": 1e3 * max(err(r, "object") for r in window(baseline_rows)),
    }


def detection_ms(summary, lost_agent, loss_step, dt):
    """(simulator, earliest survivor, latest survivor) detection delays [ms], or None."""
    rt = summary.get("runtime")
    if not rt:
        return None
    sim = [p["lost_at_step"] for p in rt["simulator"].get("peers_lost", [])
           if p.get("node") == f"agent {lost_agent}"]
    agents = [p["lost_at_step"] for a in rt.get("agents", []) if isinstance(a, dict)
              for p in a.get("agents_lost", []) if p.get("agent") == lost_agent]
    ms = lambda step: 1e3 * (step - loss_step) * dt
    return (ms(sim[0]) if sim else None, ms(min(agents)) if agents else None,
            ms(max(agents)) if agents else None)


def measure(baseline_rows, folder):
    scenario = read_scenario(folder)
    faults = (scenario.get("faults") or {}).get("lost_agents") or []
    if not faults:
        sys.exit(f"fault_report: {folder}/scenario.yaml: no faults.lost_agents")
    fault = faults[0]
    lost, t_loss, variant = int(fault["agent"]), float(fault["time_s"]), fault["variant"]
    n = len(scenario["agents"])
    dt = 1.0 / float(scenario["timing"]["control_rate_hz"])
    rows = read_rows(folder)
    base = {round(float(r["time_s"]), 9): r for r in baseline_rows}
    drop = deviation = peak = base_peak = 0.0
    for r in rows:
        t = float(r["time_s"])
        b = base.get(round(t, 9))
        if t < t_loss or b is None:
            continue
        p, pb = vec(r, "object_actual"), vec(b, "object_actual")
        drop = max(drop, pb[2] - p[2])
        deviation = max(deviation, dist(p, pb))
        peak = max(peak, dist(p, vec(r, "object_desired")))
        base_peak = max(base_peak, dist(pb, vec(b, "object_desired")))
    last = rows[-1]
    survivors = [i for i in range(1, n + 1) if i != lost]
    holding = survivors if variant == "release" else list(range(1, n + 1))
    # An in-process run may leave no summary.json; a malformed one is the reader's error.
    has_summary = os.path.exists(os.path.join(folder, run_folder.SUMMARY))
    summary = read_summary(folder) if has_summary else {}
    return {
        "run": folder,
        "scenario": scenario.get("name"),
        "mode": summary.get("mode", "distributed" if summary.get("runtime") else "?"),
        "variant": variant,
        "lost_agent": lost,
        "end_s": float(last["time_s"]),
        "drop_mm": 1e3 * drop,
        "deviation_mm": 1e3 * deviation,
        "peak_error_mm": 1e3 * peak,
        "baseline_peak_error_mm": 1e3 * base_peak,
        "final_error_mm": 1e3 * dist(vec(last, "object_actual"), vec(last, "object_desired")),
        "full_load_s": full_load_time(rows, t_loss, survivors, range(1, n + 1), dt),
        "internal_peak_n": internal_peak(rows, t_loss, holding),
        "baseline_internal_peak_n": internal_peak(baseline_rows, t_loss, holding),
        "detection_ms": detection_ms(summary, lost, round(t_loss / dt), dt),
        "rejoin": rejoin_metrics(rows, baseline_rows, summary, lost, n, dt, t_loss),
    }


def text(value, digits=3):
    if value is None:
        return "-"
    if isinstance(value, (tuple, list)):
        return " / ".join(text(v, 0) for v in value)
    return f"{value:.{digits}f}"


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--baseline", required=True,
                        help="run folder of the scenario without the fault (coop run)")
    parser.add_argument("runs", nargs="+", help="run folders of faulted runs")
    parser.add_argument("--json", help="also write the rows to this file")
    args = parser.parse_args()
    baseline = read_rows(args.baseline)
    rows = [measure(baseline, run) for run in args.runs]
    print("| run | variant | drop [mm] | deviation [mm] | peak error [mm] (no fault) | "
          "final error [mm] | full load [s] | internal peak [N] (no fault) | "
          "detection sim / first / last agent [ms] |")
    print("|---|---|---|---|---|---|---|---|---|")
    for r in rows:
        print(f"| {r['run']} | {r['variant']} | {text(r['drop_mm'])} | {text(r['deviation_mm'])} | "
              f"{text(r['peak_error_mm'])} ({text(r['baseline_peak_error_mm'])}) | "
              f"{text(r['final_error_mm'])} | {text(r['full_load_s'])} | "
              f"{text(r['internal_peak_n'])} ({text(r['baseline_internal_peak_n'])}) | "
              f"{text(r['detection_ms'])} |")
    rejoined = [r for r in rows if r["rejoin"]]
    if rejoined:
        print()
        print("| run | rejoined at [s] | largest torque step per step after it, arm 1 .. N "
              "[mN m] (before the loss) | peak error in that second [mm] (no fault) |")
        print("|---|---|---|---|")
        for r in rejoined:
            j = r["rejoin"]
            steps = ", ".join(f"{1e3 * j['torque_step_n_m'][a]:.2f} "
                              f"({1e3 * j['normal_torque_step_n_m'][a]:.2f})"
                              for a in sorted(j["torque_step_n_m"]))
            print(f"| {r['run']} | {j['rejoined_at_s']:.3f} | {steps} | "
                  f"{j['peak_error_mm']:.3f} ({j['baseline_peak_error_mm']:.3f}) |")
    if args.json:
        with open(args.json, "w") as f:
            json.dump(rows, f, indent=2)


if __name__ == "__main__":
    main()
