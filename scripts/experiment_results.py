"""The results of a `coop experiment` folder, read and reduced to metrics: experiment.json, the
lockstep baselines, each repeat's run folder and each cell's medians over its repeats
(experiment_report.py writes the report from them).
"""
import json
import math
import os
from collections import defaultdict

try:
    import numpy as np
except ImportError as exc:  # experiment_report.py reports it after argparse, so --help works
    np, IMPORT_ERROR = None, exc
else:
    IMPORT_ERROR = None

import run_folder  # beside this file: experiment_report.py put scripts/ on the path
from experiment_realtime import (dig, number, realtime_metrics, realtime_notes,  # noqa: E402
                                 verdicts)
from experiment_tracks import (control_rate_of, lockstep_gap_m, lockstep_growth,  # noqa: E402
                               oscillation_growth, read_object_track, rms)

# "Carries the object well": every one of these medians at or below its limit.
CARRY_LIMITS = {"object_max_mm": 10.0, "oscillation_growth": 2.0, "saturation_percent": 1.0}
MIN_ROWS_RECORDED_PERCENT = 90.0  # below this a run's object figures are not judged
DEFAULT_CONTROL_HZ = 1000.0  # the scenarios' control rate, used only when no track says otherwise
MAIN_KINDS = ("state", "command")  # topic kinds the headline table and CDF plot show



class ReportError(Exception):
    """A problem with the input folder, reported as `<path>: <what>` without a traceback."""

    def __init__(self, path, what):
        super().__init__(f"{path}: {what}")


# ----------------------------------------------------------------------------- small helpers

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

    @property
    def object_rms_mm(self):
        return scaled(dig(self.summary, "object", "object_rms_vs_desired_m"), 1e3)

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
    result.metrics.update(realtime_metrics(summary, folder, baseline.object_rms_mm))
    result.notes += realtime_notes(summary, folder)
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

    def __init__(self, cell, repeats, baseline, targets=()):
        self.id = cell["id"]
        self.scenario_name = scenario_name_of(cell)
        self.profile = str(cell.get("profile", ""))
        self.conditions = cell.get("conditions", {})
        self.varied = [tuple(pair) for pair in cell.get("varied", [])]
        self.baseline = baseline
        self.repeats = repeats
        self.metrics = aggregate(repeats)
        self.carries_well = carries_well(self.metrics)
        self.load = str(self.conditions.get("load") or "idle")
        self.verdicts = verdicts(self.load, {k: v["median"] for k, v in self.metrics.items()},
                                 targets)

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
                "targets": self.verdicts,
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


def evaluate_cell(results_dir, cell, repeat_count, baseline, targets=()):
    folder = os.path.join(results_dir, "cells", cell["id"])
    # A cell folder that does not exist yet is "not run" (an experiment still under way),
    # while a missing repeat inside an existing cell folder counts as a failed repeat.
    if not os.path.isdir(folder):
        return CellResult(cell, [], baseline, targets)
    repeats = [evaluate_repeat(os.path.join(folder, f"rep{r}"), r, baseline)
               for r in range(1, repeat_count + 1)]
    return CellResult(cell, repeats, baseline, targets)
