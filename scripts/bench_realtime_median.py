#!/usr/bin/env python3
"""Medians (and ranges) over separate scripts/bench_realtime.py runs.

Within one invocation the bench's --passes gives medians itself; this joins the --json files
of separate ones (runs on another day, or in the Debian 13 root), cell by cell:

    for r in 1 2 3; do scripts/bench_realtime.py --json /tmp/rt$r.json --out /tmp/rt$r; done
    scripts/bench_realtime_median.py /tmp/rt1.json /tmp/rt2.json /tmp/rt3.json
"""

import argparse
import json
import statistics
import sys

# (column title, key in a cell of the bench's JSON, digits)
COLUMNS = [
    ("safe torque % (worst agent)", "safe_torque_pct", 2),
    ("commands in period % (worst agent)", "commands_in_period_pct", 2),
    ("overruns %", "overruns_pct", 2),
    ("sim jitter p99 / cyclictest", "sim_jitter_ratio", 2),
    ("worst agent jitter p99 / cyclictest", "agent_jitter_ratio", 2),
    ("cyclictest p99 us", "cyclictest_p99_us", 0),
    ("missed deadlines", "missed_deadlines", 0),
    ("object RMS / lockstep", "rms_ratio", 3),
    ("object vs lockstep RMS mm", "object_vs_lockstep_rms_mm", 3),
    ("sim CPU us/period", "sim_cpu_us_per_period", 0),
    ("worst agent CPU us/period", "agent_cpu_us_per_period", 0),
    ("sim wake-ups/period", "sim_wakeups_per_period", 1),
    ("worst agent wake-ups/period", "agent_wakeups_per_period", 1),
]


def cell_key(cell):
    """The bench's axes; files from before the build and rate axes count as 'new' at 1 kHz."""
    return (cell.get("build", "new"), cell.get("scenario_file", cell["scenario"]),
            f"{cell.get('rate_hz', 1000.0):g}", cell["profile"], cell["load"])


def summary(values, digits):
    numbers = [v for v in values if isinstance(v, (int, float))]
    if not numbers:
        return "n/a"
    median = statistics.median(numbers)
    if len(numbers) == 1:
        return f"{median:.{digits}f}"
    return f"{median:.{digits}f} ({min(numbers):.{digits}f}-{max(numbers):.{digits}f})"


def main():
    parser = argparse.ArgumentParser(prog="bench_realtime_median", description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("json", nargs="+", help="files written by bench_realtime.py --json")
    args = parser.parse_args()
    runs = []
    for path in args.json:
        try:
            with open(path, encoding="utf-8") as f:
                runs.append(json.load(f))
        except (OSError, json.JSONDecodeError) as e:
            parser.error(f"{path}: {e}")
    cells = {}
    for run in runs:
        for cell in run.get("cells", []):
            cells.setdefault(cell_key(cell), []).append(cell)
    print(f"Medians (min-max) of {len(runs)} passes of scripts/bench_realtime.py "
          f"({runs[0].get('seconds', '?')} s per run)\n")
    print("| build | scenario | rate Hz | profile | load | " + " | ".join(c[0] for c in COLUMNS) +
          " |")
    print("| --- | --- | --- | --- | --- | " + " | ".join("---" for _ in COLUMNS) + " |")
    for key, group in cells.items():
        failed = sum(1 for c in group if c.get("status") != "ok")
        values = [summary([c.get(k) for c in group if c.get("status") == "ok"], d)
                  for _, k, d in COLUMNS]
        note = f" ({failed} of {len(group)} failed)" if failed else ""
        print("| " + " | ".join(key) + f"{note} | " + " | ".join(values) + " |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
