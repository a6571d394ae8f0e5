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
import os
import sys

# The modules beside this file, however it is started or loaded; scripts/ holds programs, so no
# __pycache__ is left beside them.
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
sys.dont_write_bytecode = True
from experiment_groups import condition_varies, delay_margins  # noqa: E402
from experiment_plots import IMPORT_ERROR, draw_plots  # noqa: E402
from experiment_realtime import targets_of, verdict_counts  # noqa: E402
from experiment_results import (CARRY_LIMITS, MAIN_KINDS, Baseline, ReportError,  # noqa: E402
                                baseline_name_of, evaluate_cell, growth_metric,
                                dig, load_experiment, number, scaled)
# What the tests reach through this module (tests/scripts/test_experiment_report.py).
from experiment_groups import condition_legend, describe_margin  # noqa: E402,F401
from experiment_plots import wants_log_axis  # noqa: E402,F401
from experiment_results import (RepeatResult, aggregate, carries_well,  # noqa: E402,F401
                                histogram_upper_edges, middleware_metrics,
                                rows_recorded_percent)

PROG = "experiment_report.py"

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


# (title, metric, digits, the metric it is shown with as "value (xratio)" or None)
REALTIME_COLUMNS = (
    ("safe torque % (worst agent)", "safe_torque_percent", 2, None),
    ("cmds in period % (worst agent)", "commands_in_period_percent", 2, None),
    ("overruns %", "overruns_percent", 2, None),
    ("sim jitter p99 µs (x cyclictest)", "sim_jitter_p99_us", 0, "sim_jitter_x_cyclictest"),
    ("worst agent jitter p99 µs (x bound)", "agent_jitter_p99_us", 0, "agent_jitter_vs_bound"),
    ("cyclictest p99 µs", "cyclictest_p99_us", 0, None),
    ("object rms ratio (rt/lockstep)", "object_rms_ratio", 3, None),
    ("vs lockstep rms mm", "object_vs_lockstep_rms_mm", 3, None),
)
# Per node: simulator / the highest agent / recorder.
USAGE_COLUMNS = (("CPU µs/period sim / agent / recorder", "cpu_us_per_period", 0),
                 ("wake-ups/period sim / agent / recorder", "wakeups_per_period", 1))


def fixed(value, digits):
    return "-" if value is None else f"{value:.{digits}f}"


def realtime_cell(cell, metric, digits, ratio):
    text = fixed(cell.median(metric), digits)
    if metric == "cyclictest_p99_us" and dig(cell.metrics, "cyclictest_p99_lower_bound", "max"):
        text = "≥" + text  # past the histogram: a lower bound
    if ratio is not None and cell.median(ratio) is not None:
        text += f" (x{cell.median(ratio):.2f})"
    return text


def md_realtime(cells):
    """The timing and cost of the real-time cells, beside the floor measured with them."""
    timed = [c for c in cells if c.median("sim_jitter_p99_us") is not None]
    if not timed:
        return []
    keys, labels = cell_columns(timed)
    header = keys + [t for t, _, _, _ in REALTIME_COLUMNS] + [t for t, _, _ in USAGE_COLUMNS]
    rows = [label + [realtime_cell(c, m, d, r) for _, m, d, r in REALTIME_COLUMNS]
            + [" / ".join(fixed(c.median(f"{node}_{key}"), d)
                          for node in ("sim", "agent", "recorder")) for _, key, d in USAGE_COLUMNS]
            for c, label in zip(timed, labels)]
    return ["## Real time", "",
            "Medians over the repeats. The jitter ratios divide by cyclictest's p99, measured "
            "during the run at the simulator's priority and period under the same load; an "
            "agent's bound is that p99 plus the simulator's step p99. \"≥\" marks a p99 past "
            "cyclictest's histogram in some repeat, which gives that repeat no ratio.", ""] + md_table(header, rows)


def md_targets(cells, targets):
    if not targets:
        return []
    lines = ["## Targets", ""]
    for load in dict.fromkeys(t["load"] for t in targets):
        limits = ", ".join(f"{t['metric']} {t['op']} {t['limit']:g}"
                           for t in targets if t["load"] == load)
        lines.append(f"- {load}: {limits}")
    lines.append("")
    keys, labels = cell_columns(cells)
    for cell, label in zip(cells, labels):
        judged = "; ".join(f"{v['metric']} {fmt(v['value'])} {v['verdict']}"
                           for v in cell.verdicts) or "no target for its load"
        load = "" if "load" in keys else f" ({cell.load})"  # a column already names it
        lines.append(f"- {', '.join(label)}{load}: {judged}")
    counts = verdict_counts(cells)
    return lines + ["", f"{counts['PASS']} PASS, {counts['MISS']} MISS, {counts['n/a']} n/a.", ""]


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
    noted = [(c, r, n) for c in cells for r in c.repeats if r.ok for n in r.notes]
    lines = []
    if failed:
        lines += ["## Failed repeats", ""] + [f"- {c.id} rep{r.repeat}: {r.reason}"
                                               for c, r in failed] + [""]
    if noted:
        lines += ["## Notes", ""] + [f"- {c.id} rep{r.repeat}: {n}" for c, r, n in noted] + [""]
    return lines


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
              f"- Repeats: {counts['repeats_ok']} ok, {counts['repeats_failed']} failed"]
    builds = experiment.get("builds")
    if isinstance(builds, list) and len(builds) > 1:
        lines.append("- Builds: " + ", ".join(f"{dig(b, 'name')} = `{dig(b, 'coop')}`"
                                              for b in builds))
    if experiment.get("overrides"):
        lines.append("- Overrides: " + " ".join(f"`--set {o}`" for o in experiment["overrides"]))
    return lines + [""]


def render_markdown(report):
    show_range = report["experiment"]["repeats"] > 1
    cells = report["_cells"]
    lines = (md_header(report["experiment"], report["counts"]) + md_headline(cells, show_range)
             + md_realtime(cells) + md_targets(cells, report["targets"]) + md_nodes(cells) + md_topics(cells, show_range) + md_plots(report["plots"])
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
    targets = targets_of(experiment)
    cells = [evaluate_cell(results_dir, cell, repeats, baselines[baseline_name_of(cell)], targets)
             for cell in experiment["cells"]]
    header = {key: experiment.get(key)
              for key in ("name", "description", "file", "duration_s", "builds", "overrides")}
    header.update(repeats=repeats, results_dir=os.path.abspath(results_dir))
    return {"experiment": header, "counts": count_cells(cells),
            "carry_limits": CARRY_LIMITS, "targets": targets,
            "verdicts": verdict_counts(cells),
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
