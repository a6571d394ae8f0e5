#!/usr/bin/python3
"""Summarise a `coop experiment` results folder into report.md, report.json and PNG plots.

Reads RESULTS_DIR/experiment.json, the lockstep baselines (RESULTS_DIR/baselines/<scenario>/)
and every repeat of every cell (RESULTS_DIR/cells/<cell id>/rep<r>/), aggregates each cell's
metrics over its successful repeats (median and min-max range) and writes the report into
RESULTS_DIR. It only reads what is already there, so it can be rerun at any time, also on a
partly finished experiment: missing or failed repeats are counted and listed, not fatal.
"""
import argparse
import json
import math
import os
import sys
from collections import defaultdict, namedtuple

try:
    import numpy as np
    import matplotlib
    matplotlib.use("Agg")  # headless: never needs a display
    import matplotlib.pyplot as plt
except ImportError as exc:  # reported after argparse so --help still works
    IMPORT_ERROR = exc
else:
    IMPORT_ERROR = None

# scripts/run_folder.py, beside this file, however this one is started or loaded; scripts/
# holds programs, so no __pycache__ is left beside them.
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
sys.dont_write_bytecode = True
import run_folder  # noqa: E402

PROG = "experiment_report.py"
# "Carries the object well": every one of these medians at or below its limit.
CARRY_LIMITS = {"object_max_mm": 10.0, "oscillation_growth": 2.0, "saturation_percent": 1.0}
MIN_ROWS_RECORDED_PERCENT = 90.0  # below this a run's object figures are not judged
PAPER_DELAY_S = 0.1       # the delay the paper's experiments tolerate
DEFAULT_CONTROL_HZ = 1000.0  # the scenarios' control rate, used only when no track says otherwise
# A second-quarter error below this is numerical noise; flooring it keeps the growth ratio
# finite (and small) for runs that track perfectly.
NOISE_FLOOR_M = 1e-9
# Deviations from the lockstep run below this (1 % of the 10 mm edge) count as no oscillation.
GROWTH_FLOOR_M = 1e-4
PLOT_FILES = ("latency_cdf.png", "error_vs_loss.png", "error_vs_delay.png",
              "error_vs_sensor_rate.png")
FIGSIZE, DPI = (8.0, 5.0), 100
MAIN_KINDS = ("state", "command")  # topic kinds the headline table and CDF plot show

# (metric key in report.json, headline column title)
HEADLINE_COLUMNS = (
    ("object_rms_mm", "object rms mm"),
    ("object_max_mm", "object max mm"),
    ("object_vs_lockstep_rms_mm", "vs lockstep rms mm"),
    ("worst_x_minus_xr_mm", "|x-x_r| max mm"),
    ("internal_force_rms_n", "f_int rms N"),
    ("saturation_percent", "sat %"),
    ("safe_torque_steps", "safe steps"),
    ("commands_in_period_percent", "cmds in period %"),
    ("rows_recorded_percent", "rows recorded %"),
    ("topic.state.p99_us", "state p99 µs"),
    ("topic.command.p99_us", "command p99 µs"),
    ("budget_violations", "budget viol."),
    ("samples_lost", "lost"),
    ("deadline_missed", "deadline miss"),
)
TOPIC_STATS = (("p50_us", "p50 µs"), ("p99_us", "p99 µs"), ("max_us", "max µs"),
               ("latency_budget_us", "budget µs"), ("budget_violations", "budget viol."),
               ("samples_lost", "lost"), ("deadline_missed", "deadline miss"))

Track = namedtuple("Track", "time desired actual")  # object position track, metres


class ReportError(Exception):
    """A problem with the input folder, reported as `<path>: <what>` without a traceback."""

    def __init__(self, path, what):
        super().__init__(f"{path}: {what}")


# ----------------------------------------------------------------------------- small helpers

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


def as_list(value):
    return value if isinstance(value, list) else []


def max_of(values):
    present = [v for v in map(number, values) if v is not None]
    return max(present) if present else None


def min_of(values):
    present = [v for v in map(number, values) if v is not None]
    return min(present) if present else None


def sum_of(values):
    present = [v for v in map(number, values) if v is not None]
    return sum(present) if present else None


def scaled(value, factor):
    value = number(value)
    return None if value is None else value * factor


def rms(values):
    return float(np.sqrt(np.mean(np.square(values))))


def read_json(path):
    try:
        with open(path, encoding="utf-8") as f:
            return json.load(f)
    except FileNotFoundError:
        raise ReportError(path, "missing") from None
    except ValueError as exc:  # JSONDecodeError and undecodable bytes
        raise ReportError(path, f"not valid JSON ({exc})") from None
    except OSError as exc:
        raise ReportError(path, exc.strerror or str(exc)) from None


# ----------------------------------------------------------------------------- experiment.json

def load_experiment(results_dir):
    """experiment.json, validated enough that the rest of the script can trust its shape."""
    if not os.path.isdir(results_dir):
        what = "not a folder" if os.path.exists(results_dir) else "no such folder"
        raise ReportError(results_dir, what)
    path = os.path.join(results_dir, "experiment.json")
    if not os.path.isfile(path):
        raise ReportError(path, "missing (not a `coop experiment` results folder?)")
    experiment = read_json(path)
    if not isinstance(experiment, dict):
        raise ReportError(path, "expected a JSON object")
    check_header(path, experiment)
    cells = experiment.get("cells")
    if not isinstance(cells, list):
        raise ReportError(path, "'cells' must be a list")
    for index, cell in enumerate(cells):
        check_cell(path, index, cell)
    ids = [cell["id"] for cell in cells]
    duplicates = sorted({i for i in ids if ids.count(i) > 1})
    if duplicates:
        raise ReportError(path, f"cell id '{duplicates[0]}' appears twice")
    return experiment


def check_header(path, experiment):
    repeats = experiment.get("repeats", 1)
    if isinstance(repeats, bool) or not isinstance(repeats, int) or repeats < 1:
        raise ReportError(path, f"'repeats' must be a positive integer (got {repeats!r})")
    if experiment.get("duration_s") is not None and number(experiment["duration_s"]) is None:
        raise ReportError(path, f"'duration_s' must be a number (got {experiment['duration_s']!r})")


def check_cell(path, index, cell):
    where = f"cells[{index}]"
    if not isinstance(cell, dict):
        raise ReportError(path, f"{where}: expected an object")
    # The id and the scenario name become folder names below RESULTS_DIR; refuse anything
    # that could lead out of it.
    if not is_folder_name(cell.get("id")):
        raise ReportError(path, f"{where}: 'id' must be a folder name (got {cell.get('id')!r})")
    if "scenario_name" in cell and not is_folder_name(cell["scenario_name"]):
        raise ReportError(path, f"{where}: 'scenario_name' must be a folder name "
                                f"(got {cell['scenario_name']!r})")
    if not isinstance(cell.get("conditions", {}), dict):
        raise ReportError(path, f"{where}: 'conditions' must be an object")
    varied = cell.get("varied", [])
    if not isinstance(varied, list) or not all(
            isinstance(p, list) and len(p) == 2 and all(isinstance(s, str) for s in p)
            for p in varied):
        raise ReportError(path, f"{where}: 'varied' must be a list of [key, value] strings")


def is_folder_name(name):
    return isinstance(name, str) and name not in ("", ".", "..") and "/" not in name


def baseline_name_of(cell):
    """The folder under baselines/ of the cell's lockstep reference (its scenario and variant)."""
    name = cell.get("baseline")
    if isinstance(name, str) and name and "/" not in name and name not in (".", ".."):
        return name
    return scenario_name_of(cell)


def scenario_name_of(cell):
    name = cell.get("scenario_name")
    if isinstance(name, str) and name:
        return name
    stem = os.path.splitext(os.path.basename(str(cell.get("scenario_file", ""))))[0]
    return stem or "scenario"


# ----------------------------------------------------------------------------- time series

# time_s, then the object's desired and actual positions (x, y, z each).
OBJECT_COLUMNS = [c for c in run_folder.timeseries_columns(0)
                  if c == "time_s" or c.startswith("object_")]


def read_object_track(path):
    """The object's desired and actual positions from a timeseries.csv; RunFolderError (its text
    names the file) if unusable."""
    cols = run_folder.read_columns(path, OBJECT_COLUMNS)
    data = np.column_stack([cols[c] for c in OBJECT_COLUMNS])
    return Track(time=data[:, 0], desired=data[:, 1:4], actual=data[:, 4:7])


def control_rate_of(track):
    """Rows per second; the median step ignores the gaps a real-time recorder leaves."""
    if track is None or len(track.time) < 2:
        return None
    step = float(np.median(np.diff(track.time)))
    return 1.0 / step if step > 0 else None


def lockstep_gap_m(track, baseline_track, control_rate):
    """(time, |actual - baseline actual|) at the steps both runs recorded, or None if none.

    Rows are matched by step index, not row number, because a real-time recorder can skip
    steps and its time stamps carry rounding noise.
    """
    run_steps = np.rint(track.time * control_rate).astype(np.int64)
    base_steps = np.rint(baseline_track.time * control_rate).astype(np.int64)
    _, run_rows, base_rows = np.intersect1d(run_steps, base_steps, return_indices=True)
    if len(run_rows) == 0:
        return None
    gap = np.linalg.norm(track.actual[run_rows] - baseline_track.actual[base_rows], axis=1)
    return track.time[run_rows], gap


def quarter_rms(time, values):
    """(RMS over the second quarter, RMS over the last quarter) of the time span, or None."""
    span = time[-1] - time[0]
    if span <= 0:
        return None
    phase = (time - time[0]) / span
    second, last = values[(phase >= 0.25) & (phase < 0.5)], values[phase >= 0.75]
    if len(second) == 0 or len(last) == 0:
        return None
    return rms(second), rms(last)


def oscillation_growth(track):
    """RMS |actual - desired| of the object over the last quarter over the second quarter."""
    quarters = quarter_rms(track.time, np.linalg.norm(track.actual - track.desired, axis=1))
    return None if quarters is None else quarters[1] / max(quarters[0], NOISE_FLOOR_M)


def lockstep_growth(time, gap):
    """The same ratio for the deviation from the lockstep run.

    The trajectory's moves and the force pulses make |actual - desired| change a lot in a
    healthy run (the lockstep baseline of centralized.yaml alone scores 2.2 over 3 s and 10
    over 12 s), so the raw ratio cannot tell an oscillation from the script. The deviation from
    the lockstep run shares none of that; below GROWTH_FLOOR_M it is noise, hence the floor.
    """
    quarters = quarter_rms(time, gap)
    if quarters is None:
        return None
    return max(quarters[1], GROWTH_FLOOR_M) / max(quarters[0], GROWTH_FLOOR_M)


# ----------------------------------------------------------------------------- baselines

class Baseline:
    """The lockstep run of one base scenario: the reference the real-time runs are compared to."""

    def __init__(self, results_dir, scenario_name):
        self.folder = os.path.join(results_dir, "baselines", scenario_name)
        self.track, self.summary, self.problems = None, None, []
        self._read_track()
        self._read_summary()
        self.control_rate_hz = control_rate_of(self.track)

    def _read_track(self):
        try:
            self.track = read_object_track(os.path.join(self.folder, run_folder.TIMESERIES))
        except run_folder.RunFolderError as exc:
            self.problems.append(str(exc))

    def _read_summary(self):
        try:
            self.summary = run_folder.read_summary(self.folder)
        except run_folder.RunFolderError as exc:
            self.problems.append(str(exc))

    def to_json(self):
        obj = dig(self.summary, "object")
        return {"folder": self.folder, "control_rate_hz": self.control_rate_hz,
                "object_rms_mm": scaled(dig(obj, "object_rms_vs_desired_m"), 1e3),
                "object_max_mm": scaled(dig(obj, "object_max_vs_desired_m"), 1e3),
                "problems": self.problems}


# ----------------------------------------------------------------------------- one repeat

def summary_metrics(summary):
    """The scalar metrics a run's summary.json holds, in report units (mm, %, counts)."""
    obj = summary.get("object")
    agents = [a for a in as_list(summary.get("agents")) if isinstance(a, dict)]
    simulator = dig(summary, "runtime", "simulator") or {}
    runtime_agents = [a for a in as_list(dig(summary, "runtime", "agents")) if isinstance(a, dict)]
    return {
        "object_rms_mm": scaled(dig(obj, "object_rms_vs_desired_m"), 1e3),
        "object_max_mm": scaled(dig(obj, "object_max_vs_desired_m"), 1e3),
        "worst_x_minus_xr_mm": scaled(max_of(a.get("max_actual_vs_reference_m") for a in agents),
                                      1e3),
        "internal_force_rms_n": number(dig(obj, "internal_force_rms_n")),
        "internal_force_max_n": number(dig(obj, "internal_force_max_n")),
        "saturation_percent": scaled(max_of(a.get("saturation_fraction") for a in agents), 100.0),
        "safe_torque_steps": sum_of(as_list(simulator.get("safe_torque_steps"))),
        "safe_action_periods": sum_of(a.get("safe_action_periods") for a in runtime_agents),
        "commands_in_period_percent": commands_in_period_percent(simulator),
        "rows_recorded_percent": rows_recorded_percent(summary),
    }


def rows_recorded_percent(summary):
    """The share of the steps the recorder wrote: the object figures rest on these rows."""
    recorded, expected = number(summary.get("steps_recorded")), number(summary.get("steps_expected"))
    return 100.0 * recorded / expected if recorded is not None and expected else None


def commands_in_period_percent(simulator):
    """The worst agent's share of control steps whose command arrived within the period."""
    steps = number(simulator.get("steps"))
    worst = min_of(as_list(simulator.get("commands_in_period")))
    if not steps or worst is None:
        return None
    return 100.0 * worst / steps


def middleware_metrics(middleware):
    """Per topic kind latency and loss figures, per node resources, and totals over the kinds."""
    metrics = {}
    topics = dig(middleware, "topics")
    topics = topics if isinstance(topics, dict) else {}
    for kind, topic in topics.items():
        for stat in ("p50", "p99", "max"):
            metrics[f"topic.{kind}.{stat}_us"] = number(dig(topic, "one_way_us", stat))
        metrics[f"topic.{kind}.count"] = number(dig(topic, "one_way_us", "count"))
        for key in ("latency_budget_us", "budget_violations", "samples_lost", "deadline_missed"):
            metrics[f"topic.{kind}.{key}"] = number(dig(topic, key))
    # Totals over the control topics only: the handshake's (ready, progress) are not the loop.
    control = [kind for kind in topics if kind not in ("ready", "progress")]
    for key in ("budget_violations", "samples_lost", "deadline_missed"):
        metrics[key] = sum_of(metrics[f"topic.{kind}.{key}"] for kind in control)
    nodes = dig(middleware, "nodes")
    nodes = nodes if isinstance(nodes, dict) else {}
    if any(dig(node, "shared_process") is True for node in nodes.values()):
        # Every node a thread of one process: one usage, the process's, not one per node.
        nodes = {"process": next(iter(nodes.values()))}
    for name, node in nodes.items():
        metrics[f"node.{name}.cpu_percent"] = number(dig(node, "cpu_percent"))
        metrics[f"node.{name}.peak_rss_kib"] = number(dig(node, "peak_rss_kib"))
    return metrics


def histogram_upper_edges(histogram):
    """{bin upper edge in µs: count} of one latency histogram; {} if it is malformed.

    Keyed by edge value rather than bin index so histograms with different bin layouts can
    still be merged into one distribution.
    """
    first, ratio = number(dig(histogram, "first_us")), number(dig(histogram, "ratio"))
    bins = dig(histogram, "bins")
    if not first or first <= 0 or not ratio or ratio <= 1 or not isinstance(bins, dict):
        return {}
    edges = {}
    for index, count in bins.items():
        try:
            index = int(index)
        except ValueError:
            continue
        # Bin -1 holds everything below first_us, so its upper edge is first_us itself.
        edge = round(first * ratio ** (max(index, -1) + 1), 6)
        edges[edge] = edges.get(edge, 0) + (number(count) or 0)
    return edges


def latency_histograms(middleware):
    topics = dig(middleware, "topics")
    return {kind: histogram_upper_edges(dig(topic, "histogram"))
            for kind, topic in (topics if isinstance(topics, dict) else {}).items()}


class RepeatResult:
    """One repeat's outcome: ok or the reason it failed, its metrics and latency histograms."""

    def __init__(self, repeat, folder):
        self.repeat, self.folder = repeat, folder
        self.ok, self.reason, self.notes = False, None, []
        self.exit_code, self.wall_s = None, None
        self.metrics, self.histograms = {}, {}

    def to_json(self):
        return {"repeat": self.repeat, "ok": self.ok, "reason": self.reason,
                "exit_code": self.exit_code, "wall_s": self.wall_s, "notes": self.notes,
                "metrics": self.metrics}


def evaluate_repeat(folder, repeat, baseline):
    result = RepeatResult(repeat, folder)
    if not os.path.isdir(folder):
        result.reason = "no run folder"
        return result
    read_run_info(result)
    if result.exit_code is None:
        # The runner writes run.json when a run ends: without it the run was interrupted.
        result.reason = "no run.json (interrupted)"
        return result
    if result.exit_code != 0:
        result.reason = f"exit code {result.exit_code}"
        return result
    try:
        summary = run_folder.read_summary(folder)
    except run_folder.RunFolderError as exc:
        result.reason = str(exc)
        return result
    result.ok = True
    result.metrics = summary_metrics(summary)
    result.metrics.update(track_metrics(result, baseline))
    result.metrics.update(middleware_metrics(summary.get("middleware")))
    result.histograms = latency_histograms(summary.get("middleware"))
    return result


def read_run_info(result):
    """exit_code and wall_s from run.json; its absence is noted but does not fail the repeat."""
    try:
        info = read_json(os.path.join(result.folder, "run.json"))
    except ReportError as exc:
        result.notes.append(str(exc))
        return
    result.exit_code = dig(info, "exit_code")
    result.wall_s = number(dig(info, "wall_s"))


def track_metrics(result, baseline):
    """Metrics that need the run's time series: growth of the oscillation, lockstep deviation."""
    try:
        track = read_object_track(os.path.join(result.folder, run_folder.TIMESERIES))
    except run_folder.RunFolderError as exc:
        result.notes.append(str(exc))
        return {}
    metrics = {"oscillation_growth": oscillation_growth(track)}
    if baseline.track is None:
        result.notes.append("no lockstep baseline to compare with")
        return metrics
    rate = baseline.control_rate_hz or control_rate_of(track) or DEFAULT_CONTROL_HZ
    matched = lockstep_gap_m(track, baseline.track, rate)
    if matched is None:
        result.notes.append("no step in common with the lockstep baseline")
        return metrics
    time, gap = matched
    metrics.update(object_vs_lockstep_rms_mm=rms(gap) * 1e3,
                   object_vs_lockstep_max_mm=float(gap.max()) * 1e3,
                   oscillation_growth_vs_lockstep=lockstep_growth(time, gap))
    return metrics


# ----------------------------------------------------------------------------- one cell

def aggregate(repeats):
    """{metric: {median, min, max, n}} over the successful repeats that have the metric."""
    values = defaultdict(list)
    for result in repeats:
        for key, value in result.metrics.items():
            if result.ok and value is not None:
                values[key].append(value)
    return {key: {"median": float(np.median(v)), "min": float(min(v)), "max": float(max(v)),
                  "n": len(v)} for key, v in values.items()}


def merge_histograms(histograms):
    """Sum {edge: count} histograms into one."""
    merged = defaultdict(float)
    for histogram in histograms:
        for edge, count in histogram.items():
            merged[edge] += count
    return dict(merged)


class CellResult:
    """One cell: its conditions, its repeats and their metrics aggregated over the good ones."""

    def __init__(self, cell, repeats, baseline):
        self.id = cell["id"]
        self.scenario_name = scenario_name_of(cell)
        self.profile = str(cell.get("profile", ""))
        self.conditions = cell.get("conditions", {})
        self.varied = [tuple(pair) for pair in cell.get("varied", [])]
        self.baseline = baseline
        self.repeats = repeats
        self.metrics = aggregate(repeats)
        self.carries_well = carries_well(self.metrics)

    @property
    def repeats_ok(self):
        return sum(r.ok for r in self.repeats)

    @property
    def status(self):
        if not self.repeats:
            return "not run"
        if self.repeats_ok == len(self.repeats):
            return "done"
        return "partial" if self.repeats_ok else "failed"

    def median(self, key):
        return dig(self.metrics, key, "median")

    def condition(self, key, default=0.0):
        value = number(self.conditions.get(key))
        return default if value is None else value

    def transport_label(self):
        return str(self.conditions.get("transport") or self.profile or "default")

    def histograms(self, kind):
        return merge_histograms(r.histograms.get(kind, {}) for r in self.repeats if r.ok)

    def to_json(self):
        return {"id": self.id, "scenario_name": self.scenario_name, "profile": self.profile,
                "conditions": self.conditions, "varied": [list(p) for p in self.varied],
                "status": self.status, "repeats_ok": self.repeats_ok,
                "repeats_failed": len(self.repeats) - self.repeats_ok,
                "carries_well": self.carries_well,
                "carries_well_growth_metric": growth_metric(self.metrics), "metrics": self.metrics,
                "repeats": [r.to_json() for r in self.repeats]}


def growth_metric(metrics):
    """The growth that decides "carries well": relative to the lockstep run where one exists."""
    preferred = "oscillation_growth_vs_lockstep"
    return preferred if preferred in metrics else "oscillation_growth"


def carries_well(metrics):
    """True/False by CARRY_LIMITS on the medians; None while any of them is unknown."""
    medians = {key: dig(metrics, key, "median") for key in CARRY_LIMITS}
    medians["oscillation_growth"] = dig(metrics, growth_metric(metrics), "median")
    if any(m is None for m in medians.values()):
        return None
    # The recorder, below the control path, may fall behind; with most rows missing the object
    # figures say nothing either way.
    recorded = dig(metrics, "rows_recorded_percent", "median")
    if recorded is not None and recorded < MIN_ROWS_RECORDED_PERCENT:
        return None
    return all(medians[key] <= limit for key, limit in CARRY_LIMITS.items())


def evaluate_cell(results_dir, cell, repeat_count, baseline):
    folder = os.path.join(results_dir, "cells", cell["id"])
    # A cell folder that does not exist yet is "not run" (an experiment still under way),
    # while a missing repeat inside an existing cell folder counts as a failed repeat.
    if not os.path.isdir(folder):
        return CellResult(cell, [], baseline)
    repeats = [evaluate_repeat(os.path.join(folder, f"rep{r}"), r, baseline)
               for r in range(1, repeat_count + 1)]
    return CellResult(cell, repeats, baseline)


# ----------------------------------------------------------------------------- grouping

def group_key(cell, excluded):
    """What a cell shares with the others of its line in a plot: everything but `excluded`."""
    others = tuple(sorted((k, json.dumps(v)) for k, v in cell.conditions.items() if k != excluded))
    return (cell.scenario_name, cell.profile, others)


# How a condition's value reads in a legend: words stand alone ("chain", "udp_loopback"),
# numbers with their unit.
CONDITION_LEGENDS = {
    "history_depth": lambda v: f"depth {v}",
    "deadline_ms": lambda v: f"deadline {v:g} ms",
    "sensor_rate_hz": lambda v: f"sensor {v:g} Hz",
    "loss_percent": lambda v: f"{v} % loss",
    "delay_mean_s": lambda v: f"delay {1e3 * v:g} ms",
    "delay_amplitude_s": lambda v: f"delay +/- {1e3 * v:g} ms",
    "cpu_load_workers": lambda v: f"{v} CPU load workers",
}


def condition_legend(key, value):
    if key in CONDITION_LEGENDS and isinstance(value, (int, float)):
        return CONDITION_LEGENDS[key](value)
    if isinstance(value, str):
        return value
    return f"{key.replace('_', ' ')} {value}"


def group_label(cell, excluded):
    pairs = [condition_legend(k, v) for k, v in cell.varied if k != excluded]
    return ", ".join(pairs) or "all cells"


def groups_of(cells, excluded):
    """{key: (label, [cells])}, in the order the cells come."""
    groups = {}
    for cell in cells:
        key = group_key(cell, excluded)
        groups.setdefault(key, (group_label(cell, excluded), []))[1].append(cell)
    labels = [label for label, _ in groups.values()]
    # Cells can differ in what `varied` does not name (e.g. one profile per sub-matrix); then
    # the label alone would show two lines under one name.
    return {key: (label + f" ({key[0]}, {key[1]})" if labels.count(label) > 1 else label, members)
            for key, (label, members) in groups.items()}


def condition_varies(cells, condition, x_of=None):
    x_of = x_of or (lambda c: c.condition(condition))
    return len({x_of(c) for c in cells}) > 1


# ----------------------------------------------------------------------------- delay margin

def delay_margins(cells):
    """Per group of cells that differ only in delay_mean_s: where carrying well stops."""
    margins = []
    for label, members in groups_of(cells, "delay_mean_s").values():
        if len({c.condition("delay_mean_s") for c in members}) < 2:
            continue  # one delay tried: no edge to look for
        points = sorted((c.condition("delay_mean_s"), c.carries_well) for c in members
                        if c.carries_well is not None)
        margin = describe_margin(points)
        margin.update(group=label, scenario_name=members[0].scenario_name,
                      profile=members[0].profile, delays_s=[d for d, _ in points],
                      carries_well=[w for _, w in points])
        margins.append(margin)
    return margins


def describe_margin(points):
    """points: sorted [(delay_s, carries_well)]. The edge is the first delay that fails."""
    failing = [d for d, well in points if not well]
    if not points:
        return {"last_good_s": None, "first_bad_s": None, "text": "no finished runs yet"}
    if not failing:
        return {"last_good_s": points[-1][0], "first_bad_s": None,
                "text": f"carries well up to the largest delay tried ({points[-1][0]:g} s)"}
    first_bad = failing[0]
    good_below = [d for d, well in points if well and d < first_bad]
    if good_below:
        text = f"the edge lies between {good_below[-1]:g} s and {first_bad:g} s"
    else:
        text = f"does not carry well even at the smallest delay tried ({first_bad:g} s)"
    recovered = [f"{d:g}" for d, well in points if well and d > first_bad]
    if recovered:  # not monotonic: say so rather than hide it behind one edge
        text += f" (but carries well again at {', '.join(recovered)} s)"
    return {"last_good_s": good_below[-1] if good_below else None, "first_bad_s": first_bad,
            "text": text}


# ----------------------------------------------------------------------------- plots

def new_figure(columns, title):
    fig, axes = plt.subplots(1, columns, figsize=FIGSIZE, dpi=DPI, squeeze=False)
    fig.suptitle(title)
    return fig, axes[0]


def save_figure(fig, path):
    fig.tight_layout()
    fig.savefig(path, dpi=DPI)
    plt.close(fig)


def cdf_points(histogram):
    edges = sorted(histogram)
    counts = np.cumsum([histogram[e] for e in edges])
    return np.array(edges), counts / counts[-1]


def plot_latency_cdf(cells, path):
    """One line per transport: merged over its cells and repeats, from the histogram bins."""
    per_transport = defaultdict(lambda: defaultdict(list))
    for cell in cells:
        for kind in MAIN_KINDS:
            per_transport[cell.transport_label()][kind].append(cell.histograms(kind))
    merged = {t: {k: merge_histograms(h) for k, h in kinds.items()}
              for t, kinds in per_transport.items()}
    if not any(sum(h.values()) > 0 for kinds in merged.values() for h in kinds.values()):
        return False
    fig, axes = new_figure(len(MAIN_KINDS), "One-way latency per transport")
    for ax, kind in zip(axes, MAIN_KINDS):
        for transport, kinds in merged.items():
            if sum(kinds[kind].values()) > 0:
                edges, fraction = cdf_points(kinds[kind])
                ax.step(edges, fraction, where="post", label=transport)
        ax.set(xscale="log", title=f"{kind} topic", xlabel="one-way latency [µs]",
               ylabel="fraction of samples ≤ latency", ylim=(0, 1.02))
        ax.grid(True, which="both", alpha=0.3)
        if ax.get_legend_handles_labels()[0]:
            ax.legend(fontsize="small")
    save_figure(fig, path)
    return True


def series(members, metric, x_of):
    """Sorted (x, median, min, max) of the cells that have the metric."""
    points = [(x_of(c), c.metrics[metric]) for c in members if metric in c.metrics]
    return [(x, s["median"], s["min"], s["max"]) for x, s in sorted(points, key=lambda p: p[0])]


# A log axis only when the values span at least this ratio: below it a linear axis from zero
# shows a spread of a few percent as the few percent it is.
LOG_AXIS_MIN_SPAN = 10.0


def wants_log_axis(lows, highs):
    """Whether values from min(lows) to max(highs) read better on a log axis than a linear one
    from zero: all positive, and spanning at least LOG_AXIS_MIN_SPAN."""
    return bool(lows) and min(lows) > 0 and max(highs) / min(lows) >= LOG_AXIS_MIN_SPAN


def draw_metric(ax, cells, condition, metric, x_of):
    """One errorbar line per group; returns whether anything was drawn."""
    lows, highs = [], []
    for label, members in groups_of(cells, condition).values():
        points = series(members, metric, x_of)
        if not points:
            continue
        x, median, low, high = (np.array(v) for v in zip(*points))
        ax.errorbar(x, median, yerr=[median - low, high - median], marker="o", capsize=3,
                    label=label)
        lows.extend(low)
        highs.extend(high)
    if wants_log_axis(lows, highs):
        ax.set_yscale("log")
    elif lows:
        top = max(highs)
        ax.set_ylim(bottom=min(0.0, min(lows)), top=top * 1.08 if top > 0 else None)
    ax.grid(True, which="both", alpha=0.3)
    return bool(lows)


def plot_error_vs(cells, path, condition, x_of, xlabel, panels, title, decorate=None):
    """Object error panels [(metric, y label)] against one condition, if it varies."""
    if not condition_varies(cells, condition, x_of):
        return False
    if not any(m in c.metrics for c in cells for m, _ in panels):
        return False
    fig, axes = new_figure(len(panels), title)
    for ax, (metric, ylabel) in zip(axes, panels):
        draw_metric(ax, cells, condition, metric, x_of)
        ax.set(xlabel=xlabel, ylabel=ylabel)
        if decorate:
            decorate(ax, metric)
        if ax.get_legend_handles_labels()[0]:
            ax.legend(fontsize="small")
    save_figure(fig, path)
    return True


def mark_delay_references(ax, metric):
    ax.axvline(PAPER_DELAY_S, color="0.4", ls="--", label=f"paper: {PAPER_DELAY_S:g} s")
    if metric == "object_max_mm":
        ax.axhline(CARRY_LIMITS["object_max_mm"], color="C3", ls=":", label="10 mm edge")


def effective_sensor_rate(cell):
    """sensor_rate_hz 0 means "every control step": read it as the baseline's control rate."""
    rate = cell.condition("sensor_rate_hz")
    return rate if rate > 0 else (cell.baseline.control_rate_hz or DEFAULT_CONTROL_HZ)


def draw_plots(results_dir, cells):
    """Draw what the data allow; return the file names drawn."""
    object_panels = [("object_max_mm", "object max error vs desired [mm]"),
                     ("object_rms_mm", "object RMS error vs desired [mm]")]
    plots = {
        "latency_cdf.png": lambda p: plot_latency_cdf(cells, p),
        "error_vs_loss.png": lambda p: plot_error_vs(
            cells, p, "loss_percent", lambda c: c.condition("loss_percent"),
            "message loss [%]",
            [("object_vs_lockstep_rms_mm", "object vs lockstep RMS [mm]"),
             ("object_rms_mm", "object RMS error vs desired [mm]")],
            "Object error against message loss"),
        "error_vs_delay.png": lambda p: plot_error_vs(
            cells, p, "delay_mean_s", lambda c: c.condition("delay_mean_s"),
            "mean inter-agent delay [s]", object_panels, "Object error against delay",
            mark_delay_references),
        "error_vs_sensor_rate.png": lambda p: plot_error_vs(
            cells, p, "sensor_rate_hz", effective_sensor_rate, "sensor rate [Hz]",
            object_panels, "Object error against sensor rate",
            lambda ax, _: ax.set_xscale("log")),
    }
    drawn = []
    for name, draw in plots.items():
        path = os.path.join(results_dir, name)
        if draw(path):
            drawn.append(name)
        elif os.path.exists(path):
            os.remove(path)  # left from an earlier run of this script: would contradict the report
    return drawn


# ----------------------------------------------------------------------------- report.md

def fmt(value):
    if value is None:
        return "-"
    if value == int(value) and abs(value) < 1e6:
        return str(int(value))
    return f"{value:.0f}" if abs(value) >= 100 else f"{value:.3g}"


def fmt_stat(stat, show_range):
    if stat is None:
        return "-"
    text = fmt(stat["median"])
    if show_range and stat["n"] > 1:
        text += f" [{fmt(stat['min'])}–{fmt(stat['max'])}]"
    return text


def md_table(header, rows):
    def line(cells):  # a "|" inside a cell would end it early
        return "| " + " | ".join(str(c).replace("|", "\\|") for c in cells) + " |"
    return [line(header), line(["---"] * len(header))] + [line(r) for r in rows] + [""]


def varied_keys(cells):
    keys = []
    for cell in cells:
        keys += [k for k, _ in cell.varied if k not in keys]
    return keys


def cell_columns(cells):
    """The columns that tell cells apart: the varied conditions, or the id if none vary."""
    keys = varied_keys(cells)
    if not keys:
        return ["cell"], [[c.id] for c in cells]
    return keys, [[dict(c.varied).get(k, "") for k in keys] for c in cells]


def well_text(cell):
    return {True: "yes", False: "no", None: "-"}[cell.carries_well]


def md_headline(cells, show_range):
    keys, labels = cell_columns(cells)
    header = keys + ["runs ok"] + [title for _, title in HEADLINE_COLUMNS] + ["growth", "well"]
    rows = [label + [f"{c.repeats_ok}/{len(c.repeats)}" if c.repeats else "not run"]
            + [fmt_stat(c.metrics.get(key), show_range) for key, _ in HEADLINE_COLUMNS]
            + [fmt_stat(c.metrics.get(growth_metric(c.metrics)), show_range), well_text(c)]
            for c, label in zip(cells, labels)]
    return ["## Results", "",
            "Each number is the median over the cell's successful repeats"
            + (", with [min–max]." if show_range else "."),
            "\"well\" = object max ≤ 10 mm, oscillation growth ≤ 2 and saturation ≤ 1 % "
            "(medians). \"growth\" = RMS over the last quarter / RMS over the second quarter of "
            "the object's deviation from the lockstep run (deviations under 0.1 mm count as "
            "0.1 mm); without a baseline, of |actual - desired|, which the trajectory and the "
            "force pulses alone can push above 2. A cell whose recorder wrote under 90 % of "
            "the steps is not judged (\"-\"): its object figures rest on too few rows.", ""] + \
        md_table(header, rows)


def node_order(name):
    """simulator, agent_1, agent_2, ..., recorder, then anything else."""
    if name == "simulator":
        return (0, 0, name)
    if name.startswith("agent_") and name[6:].isdigit():
        return (1, int(name[6:]), name)
    return (2 if name == "recorder" else 3, 0, name)


def names_in(cells, prefix, suffix):
    names = {k[len(prefix):-len(suffix)] for c in cells for k in c.metrics
             if k.startswith(prefix) and k.endswith(suffix)}
    return names


def md_nodes(cells):
    nodes = sorted(names_in(cells, "node.", ".cpu_percent")
                   | names_in(cells, "node.", ".peak_rss_kib"), key=node_order)
    lines = ["## Nodes", ""]
    if not nodes:
        return lines + ["No node resource figures (the runs' summaries have no middleware block).",
                        ""]
    keys, labels = cell_columns(cells)
    rows = [label + [node_resources(cell, n) for n in nodes] for cell, label in zip(cells, labels)]
    return (lines + ["CPU % / peak RSS MiB, medians over repeats.", ""]
            + md_table(keys + nodes, rows))


def node_resources(cell, node):
    rss_mib = scaled(cell.median(f"node.{node}.peak_rss_kib"), 1 / 1024)
    return f"{fmt(cell.median(f'node.{node}.cpu_percent'))} % / {fmt(rss_mib)} MiB"


def topic_kinds(cells):
    kinds = names_in(cells, "topic.", ".p99_us") | names_in(cells, "topic.", ".samples_lost")
    return sorted(kinds, key=lambda k: (MAIN_KINDS.index(k) if k in MAIN_KINDS else 9, k))


def md_topics(cells, show_range):
    kinds = topic_kinds(cells)
    if not kinds:
        return []
    keys, labels = cell_columns(cells)
    rows = [label + [kind] + [fmt_stat(cell.metrics.get(f"topic.{kind}.{s}"), show_range)
                              for s, _ in TOPIC_STATS]
            for cell, label in zip(cells, labels) for kind in kinds]
    return (["## Topics", "", "One-way latency and delivery per topic kind (medians).", ""]
            + md_table(keys + ["topic"] + [t for _, t in TOPIC_STATS], rows))


def md_plots(plots):
    lines = ["## Plots", ""]
    if not plots:
        return lines + ["No plot: the data do not vary loss, delay or sensor rate and hold no "
                        "latency histograms.", ""]
    titles = {"latency_cdf.png": "Latency CDF", "error_vs_loss.png": "Error against loss",
              "error_vs_delay.png": "Error against delay",
              "error_vs_sensor_rate.png": "Error against sensor rate"}
    for name in plots:
        lines += [f"![{titles[name]}]({name})", ""]
    return lines


def md_delay_margin(margins):
    if margins is None:
        return []
    lines = ["## Delay margin", ""]
    if not margins:
        lines.append("No group of cells differs in delay_mean_s alone.")
    for margin in margins:
        lines.append(f"- {margin['scenario_name']} / {margin['profile']} ({margin['group']}): "
                     f"{margin['text']}.")
    return lines + [""]


def md_baselines(baselines):
    rows = [[name, fmt(b.control_rate_hz), fmt(b.to_json()["object_rms_mm"]),
             fmt(b.to_json()["object_max_mm"]), "; ".join(b.problems) or "none"]
            for name, b in baselines.items()]
    header = ["scenario", "control rate Hz", "object rms mm", "object max mm", "problems"]
    return ["## Lockstep baselines", ""] + md_table(header, rows)


def md_failures(cells):
    failed = [(c, r) for c in cells for r in c.repeats if not r.ok]
    if not failed:
        return []
    return ["## Failed repeats", ""] + [f"- {c.id} rep{r.repeat}: {r.reason}"
                                         for c, r in failed] + [""]


def md_header(experiment, counts):
    title = experiment.get("name") or "experiment"
    lines = [f"# Experiment report: {title}", ""]
    if experiment.get("description"):
        lines += [str(experiment["description"]), ""]
    lines += [f"- Experiment file: `{experiment.get('file') or '-'}`",
              f"- Duration {fmt(number(experiment.get('duration_s')))} s per run, "
              f"{experiment.get('repeats', 1)} repeat(s) per cell",
              f"- Cells: {counts['cells']} — {counts['cells_done']} done, "
              f"{counts['cells_partial']} with failed repeats, {counts['cells_failed']} failed, "
              f"{counts['cells_not_run']} not run",
              f"- Repeats: {counts['repeats_ok']} ok, {counts['repeats_failed']} failed", ""]
    return lines


def render_markdown(report):
    show_range = report["experiment"]["repeats"] > 1
    cells = report["_cells"]
    lines = (md_header(report["experiment"], report["counts"]) + md_headline(cells, show_range)
             + md_nodes(cells) + md_topics(cells, show_range) + md_plots(report["plots"])
             + md_delay_margin(report["delay_margin"]) + md_baselines(report["_baselines"])
             + md_failures(cells))
    return "\n".join(lines)


# ----------------------------------------------------------------------------- the report

def count_cells(cells):
    statuses = [c.status for c in cells]
    return {"cells": len(cells), "cells_done": statuses.count("done"),
            "cells_partial": statuses.count("partial"), "cells_failed": statuses.count("failed"),
            "cells_not_run": statuses.count("not run"),
            "repeats_ok": sum(c.repeats_ok for c in cells),
            "repeats_failed": sum(len(c.repeats) - c.repeats_ok for c in cells)}


def build_report(results_dir):
    experiment = load_experiment(results_dir)
    repeats = experiment.get("repeats", 1)
    baselines = {}
    for cell in experiment["cells"]:
        name = baseline_name_of(cell)
        if name not in baselines:
            baselines[name] = Baseline(results_dir, name)
    cells = [evaluate_cell(results_dir, cell, repeats, baselines[baseline_name_of(cell)])
             for cell in experiment["cells"]]
    header = {key: experiment.get(key) for key in ("name", "description", "file", "duration_s")}
    header.update(repeats=repeats, results_dir=os.path.abspath(results_dir))
    return {"experiment": header, "counts": count_cells(cells),
            "carry_limits": CARRY_LIMITS,
            "baselines": {name: b.to_json() for name, b in baselines.items()},
            "cells": [c.to_json() for c in cells],
            "delay_margin": delay_margins(cells) if condition_varies(cells, "delay_mean_s")
            else None,
            "plots": [], "_cells": cells, "_baselines": baselines}


def write_text(path, text):
    try:
        with open(path, "w", encoding="utf-8") as f:
            f.write(text)
    except OSError as exc:
        raise ReportError(path, exc.strerror or str(exc)) from None


def generate(results_dir):
    """Build and write the whole report; returns the path of report.md."""
    report = build_report(results_dir)
    try:
        report["plots"] = draw_plots(results_dir, report["_cells"])
    except OSError as exc:
        raise ReportError(results_dir, f"cannot write a plot ({exc})") from None
    public = {k: v for k, v in report.items() if not k.startswith("_")}
    write_text(os.path.join(results_dir, "report.json"), json.dumps(public, indent=2) + "\n")
    md_path = os.path.join(results_dir, "report.md")
    write_text(md_path, render_markdown(report))
    return md_path


def main(argv=None):
    parser = argparse.ArgumentParser(prog=PROG, description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("results_dir", metavar="RESULTS_DIR",
                        help="the folder `coop experiment` wrote (holds experiment.json)")
    args = parser.parse_args(argv)
    if IMPORT_ERROR is not None:
        print(f"{PROG}: error: needs numpy and matplotlib ({IMPORT_ERROR}); "
              "use /usr/bin/python3", file=sys.stderr)
        return 2
    try:
        md_path = generate(args.results_dir)
    except ReportError as exc:
        print(f"{PROG}: error: {exc}", file=sys.stderr)
        return 2
    print(md_path)
    return 0


if __name__ == "__main__":
    sys.exit(main())
