#!/usr/bin/env python3
"""Checks a real-time run of separate nodes (containers, or network namespaces) against the
real-time targets of docs/containers.md, and prints one line of its figures.

    realtime_targets.py [--timing-reported] RUN_FOLDER REFERENCE_FOLDER [SCHED_FOLDER]

RUN_FOLDER holds the recorder's summary.json and each other node's statistics
(stats_<service>.json, written with --stats-out); REFERENCE_FOLDER the summary.json of `coop
run` of the same scenario (the lockstep result, which a real-time run would give with no timing
loss); SCHED_FOLDER, when given, one file per container as the host's /proc shows it: the
service's name, then a line "<rt_priority> <policy>" per thread (policy 1 is SCHED_FIFO).

Targets: the idle targets of experiments/realtime.yaml, where the real-time experiment keeps
them (the worst agent's commands in their period, its steps on the safe torque, the object's
RMS error against its desired trajectory over the reference's), no node counting another lost (the simulator's peers_lost, each agent's agents_lost: a slow
link, or a discovery server gone, must not reach the run), and every node with a SCHED_FIFO
thread at the priority it asked for. With --timing-reported the first three (the timing
targets) are printed and not judged: a run too short for them to mean much still shows that
nothing was lost and that every node ran at its priority. A node counted lost only for a moment
(each silence at most MOMENT_S, heard again by the end: a stall of the machine) is timing too,
printed and judged only without --timing-reported. Exit 0 when every target judged
holds, 1 when one is missed, 2 on unreadable input.
"""
import glob
import json
import os
import sys

import yaml

# scripts/run_folder.py, beside this file, reads summary.json; scripts/ holds programs, so no
# __pycache__ beside them.
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
sys.dont_write_bytecode = True
import run_folder  # noqa: E402

TARGETS_FILE = os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))),
                            "experiments", "realtime.yaml")


def idle_targets(path=TARGETS_FILE):
    """(commands in period min %, safe torque max %, object RMS ratio max) of the file's idle
    load; exits 2 naming the file and the key when one is missing."""
    try:
        with open(path) as f:
            idle = yaml.safe_load(f)["targets"]["idle"]
        return (float(idle["commands_in_period_percent_min"]),
                float(idle["safe_torque_percent_max"]), float(idle["object_rms_ratio_max"]))
    except (OSError, yaml.YAMLError, KeyError, TypeError, ValueError) as e:
        print("realtime_targets: %s: targets.idle: %s" % (path, e), file=sys.stderr)
        sys.exit(2)


def load(path):
    try:
        with open(path) as f:
            return json.load(f)
    except (OSError, ValueError) as e:
        print("realtime_targets: %s: %s" % (path, e), file=sys.stderr)
        sys.exit(2)


def read_summary(folder):
    """A run folder's summary.json through the run folder's reader; exits 2 when unusable."""
    try:
        return run_folder.read_summary(folder)
    except run_folder.RunFolderError as e:
        print("realtime_targets: %s" % e, file=sys.stderr)
        sys.exit(2)


def host_policies(folder):
    """{service: set of (priority, policy)} from the sampler's files."""
    seen = {}
    for path in glob.glob(os.path.join(folder, "*")):
        if path.endswith(".tmp"):
            continue
        with open(path) as f:
            lines = f.read().split("\n")
        service, threads = lines[0].strip(), set()
        for line in lines[1:]:
            fields = line.split()
            if len(fields) == 2:
                threads.add((int(fields[0]), int(fields[1])))
        if service:
            seen[service] = threads
    return seen


def asked_priorities(run, summary):
    """{service: the SCHED_FIFO priority the node asked for} from its own statistics."""
    asked = {"recorder": summary.get("recorder_scheduling", {}).get("priority")}
    for path in glob.glob(os.path.join(run, "stats_*.json")):
        service = os.path.basename(path)[len("stats_"):-len(".json")]
        asked[service] = load(path).get("priority")
    return asked


def when(loss):
    """The steps of a loss record in words, ' (silent at step 2638, back at 2655)'; '' when the
    record has none."""
    if "lost_at_step" not in loss:
        return ""
    back = loss.get("back_at_step", -1)
    return " (%s at step %s, %s)" % (loss.get("sign", "lost"), loss["lost_at_step"],
                                    "back at %s" % back if back >= 0 else "not back")


# A stop of this kind of VM lasts about 100 ms (docs/benchmarks.md, Soak): a node silent for
# no longer than this, and heard again before the run's end, was stalled, not lost.
MOMENT_S = 0.3


def momentary(loss, period_s):
    """True when each recorded silence of the loss ended within MOMENT_S and the node was heard
    again by the run's end."""
    if loss.get("lost_at_end", True) or loss.get("back_at_step", -1) < 0:
        return False
    silences = [(loss.get("lost_at_step", -1), loss["back_at_step"]),
                (loss.get("last_lost_at_step", -1), loss.get("last_back_at_step", -1))]
    return all(0 <= lost <= back and (back - lost) * period_s <= MOMENT_S
               for lost, back in silences)


def step_period_s(run, summary):
    """The run's step period from its summary.json; exits 2 naming the key when unusable."""
    try:
        return float(summary["duration_s"]) / int(summary["steps"])
    except (KeyError, TypeError, ValueError, ZeroDivisionError) as e:
        print("realtime_targets: %s: no usable duration_s and steps (%s)" %
              (os.path.join(run, "summary.json"), e), file=sys.stderr)
        sys.exit(2)


def losses(run, simulator, period_s):
    """(each node another node counted lost during the run, those of them silent only for a
    moment), in words, with their steps."""
    found = [("the simulator lost %s%s" % (p.get("node", "?"), when(p)), momentary(p, period_s))
             for p in simulator.get("peers_lost", [])]
    for path in sorted(glob.glob(os.path.join(run, "stats_agent_*.json"))):
        stats = load(path)
        found += [("agent %s lost agent %s%s" % (stats.get("agent", "?"), a.get("agent", "?"),
                                                 when(a)), momentary(a, period_s))
                  for a in stats.get("agents_lost", [])]
    return [text for text, _ in found], [text for text, moment in found if moment]


def main(argv):
    timing_judged = "--timing-reported" not in argv
    argv = [a for a in argv if a != "--timing-reported"]
    if len(argv) not in (3, 4):
        print(__doc__, file=sys.stderr)
        return 2
    run, reference = argv[1], argv[2]
    summary, lockstep = read_summary(run), read_summary(reference)
    simulator = load(os.path.join(run, "stats_simulator.json"))
    steps = simulator["steps"]
    in_period = 100.0 * min(simulator["commands_in_period"]) / steps
    safe = 100.0 * max(simulator["safe_torque_steps"]) / steps
    rms = summary["object"]["object_rms_vs_desired_m"]
    rms_lockstep = lockstep["object"]["object_rms_vs_desired_m"]
    ratio = rms / rms_lockstep
    min_in_period, max_safe, max_ratio = idle_targets()
    missed = []
    if timing_judged and in_period < min_in_period:
        missed.append("commands in period %.3f %% < %g %%" % (in_period, min_in_period))
    if timing_judged and safe > max_safe:
        missed.append("safe torque %.3f %% > %g %%" % (safe, max_safe))
    if timing_judged and ratio > max_ratio:
        missed.append("object RMS %.3f of the reference's > %g" % (ratio, max_ratio))
    lost, moments = losses(run, simulator, step_period_s(run, summary))
    # A moment's silence is a stall: timing, judged with the timing targets.
    judged_lost = lost if timing_judged else [text for text in lost if text not in moments]
    if judged_lost:
        missed.append("nodes lost: " + ", ".join(judged_lost))
    stalled = "" if timing_judged or not moments else (
        "; silent for a moment (a stall, reported): " + ", ".join(moments))
    fifo = []
    if len(argv) == 4:
        seen = host_policies(argv[3])
        for service, priority in sorted(asked_priorities(run, summary).items()):
            threads = seen.get(service, set())
            if priority and (priority, 1) in threads:
                fifo.append("%s %d" % (service, priority))
            else:
                missed.append("%s has no SCHED_FIFO thread at priority %s (host /proc: %s)" %
                              (service, priority, sorted(threads)[:4] or "not sampled"))
    print("object RMS vs desired %.3f mm (reference %.3f mm, ratio %.3f); commands in period "
          "%.2f %%; safe torque %.2f %%; rows %d of %d; nodes lost %d; SCHED_FIFO from the "
          "host: %s%s" %
          (1e3 * rms, 1e3 * rms_lockstep, ratio, in_period, safe, summary["steps_recorded"],
           summary["steps_expected"], len(lost), ", ".join(fifo) or "not checked",
           ("" if timing_judged else " (timing reported, not judged)") + stalled +
           ("; MISSED: " + "; ".join(missed) if missed else "")))
    return 1 if missed else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
