#!/usr/bin/env python3
"""Samples every thread of every container of an engine's cgroup v1 `cpu` hierarchy.

    sample_threads.py OUT.csv [--cgroup DIR] [--interval-s S] [--seconds S]

Every S seconds (0.1 by default) it reads each container's thread ids from
DIR/<container id>/tasks (DIR: /sys/fs/cgroup/cpu/docker) and each thread's /proc/<tid>/schedstat
and comm, and writes one row per thread: the host's CLOCK_MONOTONIC time [s], the container id
(12 characters), the thread id and name, the time it ran [ns], the time it waited runnable [ns]
and its time slices, all three cumulative. A real-time group that spent its budget leaves its
threads runnable, so the waited time shows the throttled stops; the time run shows which
threads spent the budget. It stops when SIGTERM or SIGINT comes, or after --seconds.

It reads files only: no process is started per sample, so it perturbs the runs it watches little
(it runs SCHED_OTHER; the nodes' SCHED_FIFO threads preempt it).
"""

import argparse
import csv
import os
import signal
import sys
import time


def container_threads(cgroup_dir):
    """Yields (container id, thread id) for every container folder under cgroup_dir."""
    try:
        entries = os.listdir(cgroup_dir)
    except FileNotFoundError:
        return
    for entry in entries:
        tasks = os.path.join(cgroup_dir, entry, "tasks")
        try:
            with open(tasks) as f:
                tids = f.read().split()
        except (FileNotFoundError, NotADirectoryError):
            continue
        for tid in tids:
            yield entry[:12], tid


def thread_row(tid):
    """(name, run ns, wait ns, slices) of a thread, or None once it has gone."""
    try:
        with open(f"/proc/{tid}/schedstat") as f:
            run_ns, wait_ns, slices = f.read().split()
        with open(f"/proc/{tid}/comm") as f:
            name = f.read().strip()
    except (FileNotFoundError, ProcessLookupError, ValueError):
        return None
    return name, run_ns, wait_ns, slices


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("out", help="the CSV file to write")
    parser.add_argument("--cgroup", default="/sys/fs/cgroup/cpu/docker",
                        help="the folder holding one cgroup per container")
    parser.add_argument("--interval-s", type=float, default=0.1, help="seconds between samples")
    parser.add_argument("--seconds", type=float, default=3600.0, help="stop after this long")
    args = parser.parse_args()
    if not args.interval_s > 0.0:
        parser.error(f"--interval-s: expected a positive number of seconds, got {args.interval_s}")
    stop = []
    signal.signal(signal.SIGTERM, lambda *_: stop.append(1))
    signal.signal(signal.SIGINT, lambda *_: stop.append(1))
    end = time.monotonic() + args.seconds
    with open(args.out, "w", newline="") as f:
        out = csv.writer(f)
        out.writerow(["t_s", "container", "tid", "name", "run_ns", "wait_ns", "slices"])
        while not stop and time.monotonic() < end:
            now = time.monotonic()
            for container, tid in container_threads(args.cgroup):
                row = thread_row(tid)
                if row is not None:
                    out.writerow([f"{now:.3f}", container, tid, *row])
            f.flush()
            time.sleep(max(0.0, args.interval_s - (time.monotonic() - now)))
    return 0


if __name__ == "__main__":
    sys.exit(main())
