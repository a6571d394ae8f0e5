#!/usr/bin/env python3
"""Turn simulation run folders into publication-style figures (PNG, PDF or SVG).

Reproduces the kind of plots in section IV (Figs. 3-7) of Wan, Pan, Chen,
"Admittance-Based Non-Singular Terminal Sliding Mode Control of Multiple
Cooperative Manipulators" from a run's timeseries.csv, scenario.yaml and
summary.json.
"""
import argparse
import os
import re
import sys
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

# scripts/run_folder.py, beside this file, however this one is started or loaded; scripts/
# holds programs, so no __pycache__ is left beside them.
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
sys.dont_write_bytecode = True
import run_folder  # noqa: E402

try:
    import yaml  # Debian: python3-yaml
except ImportError:
    yaml = None  # scenario.yaml is then read by read_scenario_fallback

AXES = ("x", "y", "z")
FORMATS = ("png", "pdf", "svg")
FORCE_EPS = 1e-9      # |F_e| above this counts as "force applied"
MAX_POINTS = 8000     # plot at most this many samples per line
SHADE = dict(color="0.85", alpha=0.6, lw=0, zorder=0)
# Log axis of the tracking error: its floor is a decade below this percentile of the non-zero
# errors, so the round-off values of the first steps (1e-14 mm) do not squash the plot.
ERROR_FLOOR_PERCENTILE = 1.0
EMPTY_FORCE_RANGE_N = 1.0  # y half-range of a force panel whose signal is zero throughout
FIGURES = ("object", "external_forces", "agents_local", "world",
           "tracking_error", "torques", "internal_force")
# Panel notes: above the middle, where a zero signal's line is not, on a light box.
NOTE = dict(ha="center", va="center", fontsize=9, color="0.3", zorder=5,
            bbox=dict(fc="white", ec="none", alpha=0.8, pad=1.5))


class RunError(Exception):
    """A user-facing problem with the input (reported without traceback)."""


def required_columns(n_agents):
    """Every column the figures use, so all are checked before plotting."""
    cols = ["time_s"] + [f"object_{q}_{a}_m" for q in ("desired", "actual")
                         for a in AXES]
    cols += [f"external_force_{a}_n" for a in AXES]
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
    if not os.path.isdir(run_dir):
        raise RunError(f"run folder not found: {run_dir}")
    path = os.path.join(run_dir, run_folder.TIMESERIES)
    try:
        header = run_folder.read_header(path)
        agents = [int(m.group(1)) for m in map(re.compile(r"a(\d+)_").match, header) if m]
        if not agents:
            raise RunError(f"{path}: header has no agent columns (aK_...)")
        required = required_columns(max(agents))
        cols = run_folder.read_columns(path, required)
    except run_folder.RunFolderError as e:
        raise RunError(str(e)) from None
    if len(cols["time_s"]) < 2:
        raise RunError(f"{path}: needs at least two data rows")
    return cols, max(agents), load_meta(run_dir)


def load_meta(run_dir):
    """Names for titles and the torque limits, from summary.json and scenario.yaml.

    Both files are optional (titles fall back to the folder name, torque plots go without
    limit lines); a file that is there but malformed is an error.
    """
    meta = {"scenario": os.path.basename(os.path.abspath(run_dir)),
            "controller": "unknown controller", "description": "",
            "torque_limits_n_m": None}
    try:
        summary = run_folder.read_summary(run_dir)
        meta.update({k: str(summary[k]) for k in ("scenario", "controller")
                     if summary.get(k)})
    except run_folder.RunFolderError:
        pass
    path = os.path.join(run_dir, "scenario.yaml")
    if os.path.isfile(path):
        meta.update(read_scenario(path))
    return meta


def read_scenario(path):
    """description and arm.torque_limits_n_m of a run's effective scenario.yaml."""
    with open(path) as f:
        text = f.read()
    if yaml is None:
        doc = read_scenario_fallback(text)
    else:
        try:
            doc = yaml.safe_load(text)
        except yaml.YAMLError as exc:
            raise RunError(f"{path}: not valid YAML ({exc})") from None
    if not isinstance(doc, dict):
        raise RunError(f"{path}: not a scenario (no key: value mapping at the top)")
    found = {"description": str(doc.get("description") or "")}
    arm = doc.get("arm")
    limits = arm.get("torque_limits_n_m") if isinstance(arm, dict) else None
    if limits is not None:
        if (not isinstance(limits, list) or len(limits) != 3
                or not all(isinstance(v, (int, float)) and v > 0 for v in limits)):
            raise RunError(f"{path}: arm.torque_limits_n_m must be three positive "
                           f"numbers, got {limits!r}")
        found["torque_limits_n_m"] = [float(v) for v in limits]
    return found


def read_scenario_fallback(text):
    """The two keys the figures need, for a machine without python3-yaml: the file is the
    one coop writes (block mappings, flow sequences of numbers)."""
    doc = {}
    description = re.search(r"^description:[ \t]*(.*?)[ \t]*$", text, re.M)
    if description:
        doc["description"] = description.group(1).strip("'\"")
    arm = re.search(r"^arm:\s*\n((?:[ \t]+.*\n?)*)", text, re.M)
    limits = arm and re.search(r"^\s+torque_limits_n_m:\s*\[([^\]]*)\]",
                               arm.group(1), re.M)
    if limits:
        try:
            values = [float(v) for v in limits.group(1).split(",")]
        except ValueError:
            values = limits.group(1)  # reported as malformed by read_scenario
        doc["arm"] = {"torque_limits_n_m": values}
    return doc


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


def run_title(meta):
    """The scenario's own description (it names the paper figure), else name and controller."""
    if meta["description"]:
        return meta["description"]
    return f"{meta['scenario']} ({meta['controller']})"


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


def finish(fig, axs, spans, legend=True):
    """Shade force pulses, add one legend and lay the figure out."""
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
    return fig


def mark_empty(ax, low, high, text):
    """A panel whose signal is zero throughout: a fixed range and a note, instead of
    matplotlib's autoscale to +-0.04 around nothing."""
    ax.set_ylim(low, high)
    ax.text(0.5, 0.75, text, transform=ax.transAxes, **NOTE)


def draw_object(run, spans):
    """The carried object: position against the desired trajectory, and its error."""
    cols, _, meta = run
    fig, axs = new_figure(2, 1, f"{run_title(meta)}: carried object",
                          width=8.0, row_h=1.9)
    t = cols["time_s"]
    for i, a in enumerate(AXES):
        trace(axs[0, 0], t, cols[f"object_actual_{a}_m"] * 1e3, color=f"C{i}",
              lw=2.2, alpha=0.6, zorder=2, label=f"actual ${a}$")
        trace(axs[0, 0], t, cols[f"object_desired_{a}_m"] * 1e3, color="k",
              ls="--", lw=0.9, zorder=3, label="desired" if i == 0 else None)
    axs[0, 0].set_ylabel("object position (mm)")
    error = np.linalg.norm(vec(cols, "object_actual_", "_m")
                           - vec(cols, "object_desired_", "_m"), axis=1) * 1e3
    trace(axs[1, 0], t, error, color="C3", lw=1.0, zorder=2)
    axs[1, 0].set_ylabel("|actual - desired| (mm)")
    axs[1, 0].set_ylim(bottom=0.0)
    return finish(fig, axs, spans)


def draw_external(run, spans):
    """Fig. 3: the external force components applied to the object, on one shared range
    so a zero component reads as zero."""
    cols, _, meta = run
    fig, axs = new_figure(3, 1, f"{run_title(meta)}: external force",
                          width=8.0, row_h=1.6)
    forces = vec(cols, "external_force_", "_n")
    peak = np.max(np.abs(forces))
    half_range = 1.1 * peak if peak > FORCE_EPS else EMPTY_FORCE_RANGE_N
    for i, a in enumerate(AXES):
        ax = axs[i, 0]
        trace(ax, cols["time_s"], forces[:, i], color="C3", lw=1.2)
        ax.set_ylabel(f"$F_{{e,{a}}}$ (N)")
        ax.set_ylim(-half_range, half_range)
        if not np.any(np.abs(forces[:, i]) > FORCE_EPS):
            mark_empty(ax, -half_range, half_range, "none (zero throughout)")
    return finish(fig, axs, spans, legend=False)


def draw_positions(run, spans, frame):
    """Figs. 4-7: desired/reference/actual tip positions per agent/axis.

    The three often coincide: the reference is a wide light band underneath, the actual
    tip a solid line on it and the desired trajectory a thin dashed line on top, so each
    stays visible where it lies on another.
    """
    cols, n, meta = run
    fig, axs = new_figure(n, 3, f"{run_title(meta)}: tip positions, "
                          f"{'agent' if frame == 'local' else 'world'} frame"
                          f"{'s' if frame == 'local' else ''}")
    styles = {"reference": dict(color="C1", ls="-", lw=3.2, alpha=0.45, zorder=2),
              "actual": dict(color="C0", ls="-", lw=1.1, zorder=3),
              "desired": dict(color="k", ls=(0, (4, 3)), lw=0.9, zorder=4)}
    for k in range(1, n + 1):
        for i, a in enumerate(AXES):
            for q, style in styles.items():
                trace(axs[k - 1, i], cols["time_s"],
                      cols[f"a{k}_{q}_{frame}_{a}_m"] * 1e3, label=q,
                      **style)
            axs[k - 1, i].set_ylabel(f"agent {k}: ${a}$ (mm)")
            axs[0, i].set_title(f"{a} ({frame} frame)", fontsize=10)
    return finish(fig, axs, spans)


def error_floor(errors):
    """Lower limit of a log error axis: a decade below a low percentile of the non-zero
    values, rounded down to a power of ten; None when every value is zero."""
    nonzero = np.concatenate([e[e > 0] for e in errors])
    if nonzero.size == 0:
        return None
    low = np.percentile(nonzero, ERROR_FLOOR_PERCENTILE) / 10.0
    return 10.0 ** np.floor(np.log10(low))


def draw_errors(run, spans):
    """Tracking error norms on a log scale to separate the controllers.

    The errors start at exactly zero and stay at round-off level for the first steps; the
    axis starts at error_floor so those do not set the scale (they leave through the bottom).
    """
    cols, n, meta = run
    fig, axs = new_figure(n, 1, f"{run_title(meta)}: tracking error",
                          width=8.0, row_h=1.8)
    for k in range(1, n + 1):
        ax = axs[k - 1, 0]
        act = vec(cols, f"a{k}_actual_world_", "_m")
        errors = []
        for q, style in (("reference", dict(color="C1", lw=2.0, alpha=0.7, zorder=2)),
                         ("desired", dict(color="k", lw=0.8, zorder=3))):
            err = np.linalg.norm(
                act - vec(cols, f"a{k}_{q}_world_", "_m"), axis=1) * 1e3
            errors.append(err)
            shown = np.where(err > 0, err, np.nan)  # log axis: no exact zeros
            trace(ax, cols["time_s"], shown, label=f"|actual - {q}|", **style)
        ax.set_yscale("log")
        ax.set_xlim(cols["time_s"][0], cols["time_s"][-1])  # the zero at t = 0 is not drawn
        ax.set_ylabel(f"agent {k} error (mm)")
        floor = error_floor(errors)
        if floor is None:
            mark_empty(ax, 1e-6, 1.0, "zero throughout")
        else:
            ax.set_ylim(bottom=floor)
    return finish(fig, axs, spans)


def saturation_fraction(cmd, applied):
    """Fraction of steps in which the applied torque differs from the commanded one: the
    recorder writes exact doubles, so any difference is the limit clipping it."""
    return float(np.mean(cmd != applied))


def applied_label(cols, n):
    """Legend text of the applied torque: says whether, and how much, it saturated."""
    worst = max(saturation_fraction(cols[f"a{k}_tau_cmd_{j}_n_m"],
                                    cols[f"a{k}_tau_applied_{j}_n_m"])
                for k in range(1, n + 1) for j in (1, 2, 3))
    if worst == 0.0:
        return "applied"
    return f"applied (saturated: up to {100 * worst:.2g} % of the steps of one joint)"


def draw_torques(run, spans):
    """Commanded vs applied joint torque with the limits of the run's scenario.yaml.

    The commanded torque is a wide light band under the applied one, so it shows wherever
    the two coincide and sticks out past the limit where the applied one is clipped.
    """
    cols, n, meta = run
    fig, axs = new_figure(n, 3, f"{run_title(meta)}: joint torques")
    limits = meta["torque_limits_n_m"]
    label = applied_label(cols, n)
    for k in range(1, n + 1):
        for j in range(1, 4):
            ax = axs[k - 1, j - 1]
            cmd = cols[f"a{k}_tau_cmd_{j}_n_m"]
            applied = cols[f"a{k}_tau_applied_{j}_n_m"]
            trace(ax, cols["time_s"], cmd, color="C1", lw=2.8, alpha=0.5,
                  zorder=2, label="commanded")
            trace(ax, cols["time_s"], applied, color="C0", lw=0.9, zorder=3,
                  label=label)
            if limits is not None:
                for sign in (1, -1):
                    ax.axhline(sign * limits[j - 1], color="C3", ls="--",
                               lw=0.9, zorder=1,
                               label="torque limit (scenario.yaml)" if sign > 0 else None)
            fraction = saturation_fraction(cmd, applied)
            if fraction > 0:
                ax.text(0.5, 0.9, f"saturated {100 * fraction:.2g} % of steps",
                        transform=ax.transAxes, **dict(NOTE, color="C3", fontsize=8))
            ax.set_ylabel(f"agent {k}: $\\tau_{j}$ (N·m)")
            axs[0, j - 1].set_title(f"joint {j}" + ("" if limits is None else
                                    f" (limit ±{limits[j - 1]:g} N·m)"), fontsize=10)
    return finish(fig, axs, spans)


def draw_internal(run, spans):
    """Internal (squeezing) force magnitude of every agent in one panel."""
    cols, n, meta = run
    fig, axs = new_figure(1, 1, f"{run_title(meta)}: internal forces",
                          width=8.0, row_h=3.0)
    peak = 0.0
    for k in range(1, n + 1):
        norm = np.linalg.norm(vec(cols, f"a{k}_internal_force_", "_n"), axis=1)
        peak = max(peak, float(np.max(norm)))
        trace(axs[0, 0], cols["time_s"], norm, lw=0.8, label=f"agent {k}")
    axs[0, 0].set_ylabel("internal force norm (N)")
    if peak <= FORCE_EPS:
        mark_empty(axs[0, 0], -0.05 * EMPTY_FORCE_RANGE_N, EMPTY_FORCE_RANGE_N,
                   "none (zero throughout)")
    return finish(fig, axs, spans)


def figure_makers():
    """(file stem, draw(run, spans) -> figure) of every per-run figure, in FIGURES order."""
    return (("object", draw_object), ("external_forces", draw_external),
            ("agents_local", partial(draw_positions, frame="local")),
            ("world", partial(draw_positions, frame="world")),
            ("tracking_error", draw_errors), ("torques", draw_torques),
            ("internal_force", draw_internal))


def save(fig, path, dpi):
    fig.savefig(path, dpi=dpi)
    plt.close(fig)
    print(f"wrote {path}")


def plot_run(out_dir, run, fmt="png", dpi=150):
    """Write the per-run figures (names in FIGURES) for a loaded run."""
    spans = force_intervals(run[0])
    os.makedirs(out_dir, exist_ok=True)
    for name, draw in figure_makers():
        save(draw(run, spans), os.path.join(out_dir, f"{name}.{fmt}"), dpi)


def draw_comparison(runs, labels):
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
    return finish(fig, axs, force_intervals(first))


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
        "RUN_DIR/timeseries.csv (required), RUN_DIR/scenario.yaml (optional: "
        "the description for titles, the arm's torque limits) and "
        "RUN_DIR/summary.json (optional: scenario and controller names, the "
        "titles when scenario.yaml has no description). Writes "
        + ", ".join(f"{f}.FORMAT" for f in FIGURES) + " into each RUN_DIR "
        "(into --out instead when a single run is given). With two or more "
        "runs also writes --out/comparison_world.FORMAT. "
        "Shaded time intervals mark where the external force is non-zero."))
    p.add_argument("runs", nargs="+", metavar="RUN_DIR",
                   help="simulation output folder")
    p.add_argument("--out", metavar="DIR",
                   help="one run: folder for its figures; several runs: folder "
                        "for the comparison figure (required then)")
    p.add_argument("--format", choices=FORMATS, default="png",
                   help="file format of the figures: png (raster), pdf or svg "
                        "(vector, for papers and slides) (default: %(default)s)")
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
            plot_run(args.out if single else args.runs[i], run, args.format,
                     args.dpi)
        if len(runs) > 1:
            os.makedirs(args.out, exist_ok=True)
            save(draw_comparison(runs, unique_labels(runs, args.runs)),
                 os.path.join(args.out, f"comparison_world.{args.format}"),
                 args.dpi)
    except (RunError, OSError) as exc:
        print(f"plot_run.py: error: {exc}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
