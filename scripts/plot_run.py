#!/usr/bin/env python3
"""Turn simulation run folders into publication-style PNG figures.

Reproduces the kind of plots in section IV (Figs. 3-7) of Wan, Pan, Chen,
"Admittance-Based Non-Singular Terminal Sliding Mode Control of Multiple
Cooperative Manipulators" from a run's timeseries.csv and summary.json.
"""
import argparse
import csv
import json
import os
import re
import sys
import warnings
from functools import partial

try:
    import numpy as np
    import matplotlib
    matplotlib.use("Agg")  # headless: never needs a display
    import matplotlib.pyplot as plt
except ImportError as exc:  # reported after argparse so --help still works
    IMPORT_ERROR = exc
else:
    IMPORT_ERROR = None

AXES = ("x", "y", "z")
FORCE_EPS = 1e-9      # |F_e| above this counts as "force applied"
MAX_POINTS = 8000     # plot at most this many samples per line
SHADE = dict(color="0.85", alpha=0.6, lw=0, zorder=0)
FIGURES = ("external_forces", "agents_local", "world", "tracking_error",
           "torques", "internal_force")


class RunError(Exception):
    """A user-facing problem with the input (reported without traceback)."""


def required_columns(n_agents):
    """Every column the figures use, so all are checked before plotting."""
    cols = ["time_s"] + [f"external_force_{a}_n" for a in AXES]
    for k in range(1, n_agents + 1):
        cols += [f"a{k}_{q}_{fr}_{a}_m" for fr in ("local", "world")
                 for q in ("desired", "reference", "actual") for a in AXES]
        cols += [f"a{k}_tau_{q}_{j}_n_m" for q in ("cmd", "applied")
                 for j in (1, 2, 3)]
        cols += [f"a{k}_internal_force_{a}_n" for a in AXES]
    return cols


def load_run(run_dir):
    """Read one run folder; return (columns dict, agent count, meta dict).

    Validates up front so a bad file gives one clear message instead of a
    KeyError deep inside some plotting call.
    """
    path = os.path.join(run_dir, "timeseries.csv")
    if not os.path.isdir(run_dir):
        raise RunError(f"run folder not found: {run_dir}")
    if not os.path.isfile(path):
        raise RunError(f"missing {path}")
    with open(path, newline="") as f:
        header = [h.strip() for h in next(csv.reader(f), [])]
    if not header:
        raise RunError(f"{path}: file is empty (no header row)")
    agents = [int(m.group(1)) for m in map(re.compile(r"a(\d+)_").match,
                                           header) if m]
    if not agents:
        raise RunError(f"{path}: header has no agent columns (aK_...)")
    required = required_columns(max(agents))
    missing = [c for c in required if c not in header]
    if missing:
        more = f" (and {len(missing) - 1} more)" if len(missing) > 1 else ""
        raise RunError(f"{path}: missing column '{missing[0]}'{more}")
    try:
        with warnings.catch_warnings():  # "no data" is reported below
            warnings.simplefilter("ignore")
            data = np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2,
                              usecols=[header.index(c) for c in required])
    except ValueError:
        raise RunError(f"{path}: {find_bad_row(path, header, required)}") \
            from None
    if data.shape[0] < 2:
        raise RunError(f"{path}: needs at least two data rows")
    meta = {"scenario": os.path.basename(os.path.abspath(run_dir)),
            "controller": "unknown controller"}
    try:  # summary.json is optional: titles fall back to the folder name
        with open(os.path.join(run_dir, "summary.json")) as f:
            summary = json.load(f)
        meta.update({k: str(summary[k]) for k in meta if summary.get(k)})
    except (OSError, ValueError, AttributeError):
        pass
    return dict(zip(required, data.T)), max(agents), meta


def find_bad_row(path, header, wanted):
    """Describe the first bad line by its file line number (error path
    only: numpy's own messages count rows inconsistently)."""
    wanted = set(wanted)
    with open(path, newline="") as f:
        reader = csv.reader(f)
        next(reader)
        for line_no, row in enumerate(reader, start=2):
            if len(row) != len(header):
                return (f"malformed row at line {line_no}: {len(row)} "
                        f"fields, header has {len(header)}")
            for name, field in zip(header, row):
                try:
                    if name in wanted:
                        float(field)
                except ValueError:
                    return (f"malformed row at line {line_no}: column "
                            f"'{name}' is not a number: {field!r}")
    return "malformed row (numpy could not parse the file)"


def vec(cols, prefix, suffix):
    """Stack the x/y/z columns prefix{x,y,z}suffix into an (n, 3) array."""
    return np.column_stack([cols[f"{prefix}{a}{suffix}"] for a in AXES])


def force_intervals(cols):
    """Time intervals where the external force is on, for shading."""
    on = np.linalg.norm(vec(cols, "external_force_", "_n"), axis=1) > FORCE_EPS
    t = cols["time_s"]
    edges = np.flatnonzero(np.diff(np.r_[0, on.astype(np.int8), 0]))
    return [(t[s], t[min(e, len(t) - 1)])
            for s, e in zip(edges[::2], edges[1::2])]


def trace(ax, t, y, **style):
    """Plot every k-th sample only, so a 40 s, 1 kHz run renders fast."""
    step = max(1, len(t) // MAX_POINTS)
    ax.plot(t[::step], y[::step], **style)


def new_figure(rows, cols, title, width=11.0, row_h=2.1):
    """Grid of axes with a shared time axis and a title on top."""
    fig, axs = plt.subplots(rows, cols, sharex=True, squeeze=False,
                            figsize=(width, 1.3 + row_h * rows))
    # fig.text, not suptitle: tight_layout would reserve space twice
    fig.text(0.5, 1 - 0.12 / fig.get_figheight(), title, fontsize=12,
             ha="center", va="top")
    for ax in axs.flat:
        ax.grid(True, lw=0.4, alpha=0.5)
        ax.tick_params(labelsize=8)
    for ax in axs[-1]:
        ax.set_xlabel("time (s)")
    return fig, axs


def finish(fig, axs, spans, path, dpi, legend=True):
    """Shade force pulses, add one legend, lay out and save the figure."""
    for ax in axs.flat:
        for a, b in spans:
            ax.axvspan(a, b, **SHADE)
        ax.margins(x=0)
    height = fig.get_figheight()
    top = 1 - 0.45 / height  # below the title
    if legend:
        handles, labels = axs.flat[0].get_legend_handles_labels()
        if spans:
            handles.append(plt.Rectangle((0, 0), 1, 1, fc=SHADE["color"]))
            labels.append(r"$F_e \neq 0$")
        # wrap the legend so long run labels never run off the figure
        item_in = 0.7 + 0.075 * max(len(lab) for lab in labels)
        ncol = max(1, min(len(labels), int(fig.get_figwidth() // item_in)))
        fig.legend(handles, labels, loc="upper center", ncol=ncol,
                   fontsize=8, frameon=False, bbox_to_anchor=(0.5, top))
        top -= 0.22 * -(-len(labels) // ncol) / height
    fig.tight_layout(rect=(0, 0, 1, top), h_pad=0.6)
    fig.savefig(path, dpi=dpi)
    plt.close(fig)
    print(f"wrote {path}")


def plot_external(cols, n, title, spans, path, dpi):
    """Fig. 3: the external force components applied to the object."""
    fig, axs = new_figure(3, 1, title, width=8.0, row_h=1.6)
    for i, a in enumerate(AXES):
        trace(axs[i, 0], cols["time_s"], cols[f"external_force_{a}_n"],
              color="C3", lw=1.2)
        axs[i, 0].set_ylabel(f"$F_{{e,{a}}}$ (N)")
    finish(fig, axs, spans, path, dpi, legend=False)


def plot_positions(cols, n, title, spans, path, dpi, frame):
    """Figs. 4-7: desired/reference/actual tip positions per agent/axis."""
    fig, axs = new_figure(n, 3, title)
    styles = {"desired": dict(color="k", ls="--", lw=1.0, zorder=4),
              "reference": dict(color="C1", ls=":", lw=1.6, zorder=3),
              "actual": dict(color="C0", ls="-", lw=1.1, zorder=2)}
    for k in range(1, n + 1):
        for i, a in enumerate(AXES):
            for q, style in styles.items():
                trace(axs[k - 1, i], cols["time_s"],
                      cols[f"a{k}_{q}_{frame}_{a}_m"] * 1e3, label=q,
                      **style)
            axs[k - 1, i].set_ylabel(f"agent {k}: ${a}$ (mm)")
            axs[0, i].set_title(f"{a} ({frame} frame)", fontsize=10)
    finish(fig, axs, spans, path, dpi)


def plot_errors(cols, n, title, spans, path, dpi):
    """Tracking error norms on a log scale to separate the controllers."""
    fig, axs = new_figure(n, 1, title, width=8.0, row_h=1.8)
    for k in range(1, n + 1):
        act = vec(cols, f"a{k}_actual_world_", "_m")
        for q, color in (("reference", "C1"), ("desired", "k")):
            err = np.linalg.norm(
                act - vec(cols, f"a{k}_{q}_world_", "_m"), axis=1) * 1e3
            err[err <= 0] = np.nan  # log axis: drop exact zeros
            trace(axs[k - 1, 0], cols["time_s"], err, color=color, lw=1.0,
                  label=f"|actual - {q}|")
        axs[k - 1, 0].set_yscale("log")
        axs[k - 1, 0].set_ylabel(f"agent {k} error (mm)")
    finish(fig, axs, spans, path, dpi)


def plot_torques(cols, n, title, spans, path, dpi):
    """Commanded vs applied joint torque, so saturation shows as clipping."""
    fig, axs = new_figure(n, 3, title)
    for k in range(1, n + 1):
        for j in range(1, 4):
            ax = axs[k - 1, j - 1]
            trace(ax, cols["time_s"], cols[f"a{k}_tau_cmd_{j}_n_m"],
                  color="C1", lw=0.7, label="commanded")
            trace(ax, cols["time_s"], cols[f"a{k}_tau_applied_{j}_n_m"],
                  color="C0", lw=1.0, label="applied (saturated)")
            ax.set_ylabel(f"agent {k}: $\\tau_{j}$ (N·m)")
            axs[0, j - 1].set_title(f"joint {j}", fontsize=10)
    finish(fig, axs, spans, path, dpi)


def plot_internal(cols, n, title, spans, path, dpi):
    """Internal (squeezing) force magnitude of every agent in one panel."""
    fig, axs = new_figure(1, 1, title, width=8.0, row_h=3.0)
    for k in range(1, n + 1):
        trace(axs[0, 0], cols["time_s"], np.linalg.norm(
            vec(cols, f"a{k}_internal_force_", "_n"), axis=1),
            lw=0.8, label=f"agent {k}")
    axs[0, 0].set_ylabel("internal force norm (N)")
    finish(fig, axs, spans, path, dpi)


def plot_run(out_dir, dpi, run):
    """Write the six per-run figures (names in FIGURES) for a loaded run."""
    cols, n, meta = run
    title = f"{meta['scenario']} ({meta['controller']})"
    spans = force_intervals(cols)
    os.makedirs(out_dir, exist_ok=True)
    jobs = (("external force", plot_external),
            ("tip positions, agent frames",
             partial(plot_positions, frame="local")),
            ("tip positions, world frame",
             partial(plot_positions, frame="world")),
            ("tracking error", plot_errors), ("joint torques", plot_torques),
            ("internal forces", plot_internal))
    for name, (sub, plotter) in zip(FIGURES, jobs):
        plotter(cols, n, f"{title}: {sub}", spans,
                os.path.join(out_dir, f"{name}.png"), dpi)


def plot_comparison(runs, labels, out_dir, dpi):
    """Agent 1's world-frame tracking error, actual minus desired, of every run.

    Errors rather than positions: runs may differ in their desired trajectories (case 3 rotates
    the object, which moves the grasp points). The shading comes from the first run.
    """
    fig, axs = new_figure(1, 3, "Comparison: agent 1 tip minus desired, "
                          "world frame", width=12.0, row_h=3.2)
    first = runs[0][0]
    for i, a in enumerate(AXES):
        ax = axs[0, i]
        ax.axhline(0.0, color="k", ls="--", lw=1.0, zorder=4)
        for r, ((cols, _, _), label) in enumerate(zip(runs, labels)):
            error = cols[f"a1_actual_world_{a}_m"] - cols[f"a1_desired_world_{a}_m"]
            trace(ax, cols["time_s"], error * 1e3, color=f"C{r % 10}", lw=1.0,
                  label=label)
        ax.set_ylabel(f"$\\Delta {a}$ (mm)")
        ax.set_title(a, fontsize=10)
    finish(fig, axs, force_intervals(first),
           os.path.join(out_dir, "comparison_world.png"), dpi)


def unique_labels(runs, dirs):
    """Scenario names, made unique so the comparison legend is unambiguous."""
    labels = [m["scenario"] for _, _, m in runs]
    if len(set(labels)) < len(labels):
        labels = [f"{m['scenario']} ({m['controller']})" for _, _, m in runs]
    if len(set(labels)) < len(labels):
        labels = [f"{lab} [{d}]" for lab, d in zip(labels, dirs)]
    return labels


def parse_args(argv):
    """Command line; --help documents inputs and outputs."""
    p = argparse.ArgumentParser(description=(
        "Plot cooperative-manipulator simulation runs. Reads "
        "RUN_DIR/timeseries.csv (required) and RUN_DIR/summary.json "
        "(optional: scenario and controller names for titles). Writes "
        + ", ".join(f"{f}.png" for f in FIGURES) + " into each RUN_DIR "
        "(into --out instead when a single run is given). With two or more "
        "runs also writes --out/comparison_world.png. "
        "Shaded time intervals mark where the external force is non-zero."))
    p.add_argument("runs", nargs="+", metavar="RUN_DIR",
                   help="simulation output folder")
    p.add_argument("--out", metavar="DIR",
                   help="one run: folder for its figures; several runs: folder "
                        "for the comparison figure (required then)")
    p.add_argument("--dpi", type=int, default=150,
                   help="PNG resolution (default: %(default)s)")
    args = p.parse_args(argv)
    if len(args.runs) > 1 and not args.out:
        p.error("--out is required when several RUN_DIRs are given")
    if args.dpi <= 0:
        p.error("--dpi must be positive")
    return args


def main(argv=None):
    """Load every run first (fail fast), then plot; exit 2 on bad input."""
    args = parse_args(argv)
    try:
        if IMPORT_ERROR is not None:
            raise RunError(f"{IMPORT_ERROR}; needs numpy and matplotlib "
                           "(Debian: python3-matplotlib)")
        runs = [load_run(d) for d in args.runs]
        for i, run in enumerate(runs):
            single = len(runs) == 1 and args.out
            plot_run(args.out if single else args.runs[i], args.dpi, run)
        if len(runs) > 1:
            plot_comparison(runs, unique_labels(runs, args.runs), args.out,
                            args.dpi)
    except (RunError, OSError) as exc:
        print(f"plot_run.py: error: {exc}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
