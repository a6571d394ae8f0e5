"""The experiment report's figures: latency CDFs and the error against loss, delay and sensor
rate, per group of cells.
"""
import os
from collections import defaultdict

try:
    import numpy as np
    import matplotlib
    matplotlib.use("Agg")  # headless: never needs a display
    import matplotlib.pyplot as plt
except ImportError as exc:  # experiment_report.py reports it after argparse, so --help works
    IMPORT_ERROR = exc
else:
    IMPORT_ERROR = None

# Beside this file: experiment_report.py put scripts/ on the path.
from experiment_groups import condition_varies, groups_of
from experiment_results import (CARRY_LIMITS, DEFAULT_CONTROL_HZ, MAIN_KINDS,
                                merge_histograms)

PAPER_DELAY_S = 0.1       # the delay the paper's experiments tolerate
FIGSIZE, DPI = (8.0, 5.0), 100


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
