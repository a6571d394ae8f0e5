#!/usr/bin/python3
"""Tests of scripts/plot_run.py on synthetic run folders with known answers.

Run from the repository root:  /usr/bin/python3 -m unittest discover -s tests/scripts
or directly:                   /usr/bin/python3 tests/scripts/test_plot_run.py
"""
import contextlib
import importlib.util
import io
import json
import os
import shutil
import subprocess
import sys
import tempfile
import unittest

import numpy as np

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
SCRIPT = os.path.join(ROOT, "scripts", "plot_run.py")

RATE_HZ, DURATION_S, AGENTS = 100.0, 4.0, 2
TIME = np.arange(int(RATE_HZ * DURATION_S)) / RATE_HZ
# Not the Phantom Omni's limits, so a script that used those instead of the file's would fail.
LIMITS_N_M = (0.25, 0.5, 0.125)
DESCRIPTION = "Synthetic carry, two arms (paper Fig. 99)"
PULSE_N, PULSE_S = 2.0, (1.0, 2.0)
# Tracking error: exactly zero at t = 0, round-off level for the next steps, then millimetres.
ERROR_M = np.where(TIME == 0.0, 0.0, np.where(TIME < 0.05, 1e-17, 1e-3 * (1 + np.sin(TIME))))
SATURATED_FRACTION = 0.1  # of agent 1's joint 1 steps, when the run saturates


def load_script_module():
    spec = importlib.util.spec_from_file_location("plot_run", SCRIPT)
    module = importlib.util.module_from_spec(spec)
    writes_bytecode, sys.dont_write_bytecode = sys.dont_write_bytecode, True
    try:  # no __pycache__ beside the script: scripts/ holds programs, not a package
        spec.loader.exec_module(module)
    finally:
        sys.dont_write_bytecode = writes_bytecode
    return module


PLOT = load_script_module()


def torque_columns(saturate):
    """Commanded torques at 40 % of each limit; agent 1's joint 1 over its limit for
    SATURATED_FRACTION of the steps when `saturate`, clipped in the applied column."""
    cols = {}
    for k in range(1, AGENTS + 1):
        for j, limit in enumerate(LIMITS_N_M, start=1):
            cmd = 0.4 * limit * np.sin(TIME + j)
            if saturate and (k, j) == (1, 1):
                over = np.arange(len(TIME)) < SATURATED_FRACTION * len(TIME)
                cmd = np.where(over, 1.5 * limit, cmd)
            cols[f"a{k}_tau_cmd_{j}_n_m"] = cmd
            cols[f"a{k}_tau_applied_{j}_n_m"] = np.clip(cmd, -limit, limit)
    return cols


def position_columns():
    """Desired = reference everywhere (the case where one used to hide the other); actual
    off by ERROR_M along x."""
    cols = {}
    desired = np.column_stack([0.05 * np.cos(TIME), 0.05 * np.sin(TIME), 0.1 + 0 * TIME])
    for q, offset in (("desired", 0.0), ("actual", ERROR_M)):
        for i, a in enumerate("xyz"):
            cols[f"object_{q}_{a}_m"] = desired[:, i] + (offset if a == "x" else 0.0)
    for k in range(1, AGENTS + 1):
        for frame in ("local", "world"):
            for q, offset in (("desired", 0.0), ("reference", 0.0), ("actual", ERROR_M)):
                for i, a in enumerate("xyz"):
                    cols[f"a{k}_{q}_{frame}_{a}_m"] = desired[:, i] + (offset if a == "x" else 0)
    return cols


def write_run(folder, saturate=False, internal_force=True, limits=LIMITS_N_M):
    """A run folder as coop writes it: timeseries.csv, scenario.yaml, summary.json."""
    cols = {"time_s": TIME}
    cols.update(position_columns())
    pulse = np.where((TIME >= PULSE_S[0]) & (TIME < PULSE_S[1]), PULSE_N, 0.0)
    cols.update({"external_force_x_n": pulse, "external_force_y_n": 0 * TIME,
                 "external_force_z_n": 0 * TIME})
    cols.update(torque_columns(saturate))
    for k in range(1, AGENTS + 1):
        for a in "xyz":
            cols[f"a{k}_internal_force_{a}_n"] = (0.3 * pulse if internal_force else 0 * TIME)
    os.makedirs(folder, exist_ok=True)
    names = list(cols)
    np.savetxt(os.path.join(folder, "timeseries.csv"), np.column_stack([cols[c] for c in names]),
               delimiter=",", header=",".join(names), comments="", fmt="%.17g")
    limits_text = ", ".join(str(v) for v in limits)
    with open(os.path.join(folder, "scenario.yaml"), "w") as f:
        f.write(f"name: synthetic\ndescription: {DESCRIPTION}\ncontroller: admittance_ntsm\n"
                f"arm:\n  l1_m: 0.135\n  coulomb_n_m: [0.02, 0.02, 0.002]\n"
                f"  torque_limits_n_m: [{limits_text}]\n"
                f"timing:\n  control_rate_hz: {RATE_HZ:g}\n  duration_s: {DURATION_S:g}\n")
    with open(os.path.join(folder, "summary.json"), "w") as f:
        json.dump({"scenario": "synthetic", "controller": "admittance-NTSM"}, f)
    return folder


def all_texts(fig):
    """Every piece of text a figure shows: title, panel notes, axis titles, legend."""
    texts = [t.get_text() for t in fig.texts]
    for ax in fig.axes:
        texts += [t.get_text() for t in ax.texts] + [ax.get_title()]
    for legend in fig.legends:
        texts += [t.get_text() for t in legend.get_texts()]
    return texts


def horizontal_lines(ax):
    """y values of the axhline lines of a panel (x data spans the axes: [0, 1])."""
    return sorted(line.get_ydata()[0] for line in ax.get_lines()
                  if list(line.get_xdata()) == [0, 1])


class PlotRunTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.root = tempfile.mkdtemp(prefix="test_plot_run_")
        cls.plain = PLOT.load_run(write_run(os.path.join(cls.root, "plain")))
        cls.saturated = PLOT.load_run(write_run(os.path.join(cls.root, "saturated"),
                                                saturate=True, internal_force=False))

    @classmethod
    def tearDownClass(cls):
        shutil.rmtree(cls.root)

    def draw(self, maker, run):
        fig = maker(run, PLOT.force_intervals(run[0]))
        self.addCleanup(PLOT.plt.close, fig)
        return fig

    def test_log_error_axis_starts_above_round_off_and_below_the_real_errors(self):
        fig = self.draw(PLOT.draw_errors, self.plain)
        real_error_mm = 1e3 * ERROR_M[TIME >= 0.05]
        for ax in fig.axes:
            self.assertEqual(ax.get_yscale(), "log")
            low, high = ax.get_ylim()
            self.assertGreater(low, 1e-10)
            self.assertLess(low, real_error_mm.min())
            self.assertGreater(high, real_error_mm.max())

    def test_torque_limit_lines_are_the_scenario_files_limits(self):
        fig = self.draw(PLOT.draw_torques, self.plain)
        panels = np.array(fig.axes).reshape(AGENTS, 3)
        for row in panels:
            for ax, limit in zip(row, LIMITS_N_M):
                np.testing.assert_allclose(horizontal_lines(ax), [-limit, limit])

    def test_run_without_saturation_says_nothing_of_saturation(self):
        fig = self.draw(PLOT.draw_torques, self.plain)
        self.assertFalse([t for t in all_texts(fig) if "saturat" in t.lower()])

    def test_saturated_run_says_where_and_how_much(self):
        fig = self.draw(PLOT.draw_torques, self.saturated)
        legend = [t.get_text() for t in fig.legends[0].get_texts()]
        percent = f"{100 * SATURATED_FRACTION:g} %"
        self.assertTrue([t for t in legend if "saturated" in t and percent in t], legend)
        notes = [[t.get_text() for t in ax.texts] for ax in fig.axes]
        self.assertIn(percent, " ".join(notes[0]))  # agent 1, joint 1
        self.assertFalse(any(notes[1:]), notes)  # no other joint saturated

    def test_commanded_torque_stays_visible_under_the_applied_one(self):
        fig = self.draw(PLOT.draw_torques, self.plain)
        lines = {line.get_label(): line for line in fig.axes[0].get_lines()}
        commanded, applied = lines["commanded"], lines["applied"]
        self.assertGreaterEqual(commanded.get_linewidth(), 2 * applied.get_linewidth())
        self.assertLess(commanded.get_zorder(), applied.get_zorder())

    def test_desired_and_reference_both_visible_where_they_coincide(self):
        fig = self.draw(lambda run, spans: PLOT.draw_positions(run, spans, frame="world"),
                        self.plain)
        lines = {line.get_label(): line for line in fig.axes[0].get_lines()}
        reference, desired = lines["reference"], lines["desired"]
        self.assertGreaterEqual(reference.get_linewidth(), 2 * desired.get_linewidth())
        self.assertGreater(desired.get_zorder(), reference.get_zorder())
        self.assertNotIn(desired.get_linestyle(), ("-", "solid"))  # gaps show what lies under

    def test_zero_force_panels_get_the_force_range_and_say_none(self):
        fig = self.draw(PLOT.draw_external, self.plain)
        x_panel, y_panel, z_panel = fig.axes
        for ax in (y_panel, z_panel):
            self.assertEqual(ax.get_ylim(), x_panel.get_ylim())
            self.assertIn("none", " ".join(t.get_text() for t in ax.texts))
        self.assertFalse(x_panel.texts)
        self.assertGreater(x_panel.get_ylim()[1], PULSE_N)

    def test_zero_internal_force_gets_a_fixed_range_and_says_none(self):
        fig = self.draw(PLOT.draw_internal, self.saturated)
        self.assertGreaterEqual(fig.axes[0].get_ylim()[1], PLOT.EMPTY_FORCE_RANGE_N)
        self.assertIn("none", " ".join(t.get_text() for t in fig.axes[0].texts))

    def test_titles_use_the_scenario_description(self):
        for _, maker in PLOT.figure_makers():
            fig = self.draw(maker, self.plain)
            self.assertTrue(fig.texts[0].get_text().startswith(DESCRIPTION))

    def test_fallback_reader_matches_yaml(self):
        with open(os.path.join(self.root, "plain", "scenario.yaml")) as f:
            text = f.read()
        doc = PLOT.read_scenario_fallback(text)
        self.assertEqual(doc["description"], DESCRIPTION)
        self.assertEqual(doc["arm"]["torque_limits_n_m"], list(LIMITS_N_M))

    def run_script(self, *args):
        return subprocess.run([sys.executable, SCRIPT, *args], capture_output=True, text=True)

    def test_svg_format_writes_svg_files(self):
        out = os.path.join(self.root, "svg_out")
        result = self.run_script(os.path.join(self.root, "plain"), "--out", out,
                                 "--format", "svg")
        self.assertEqual(result.returncode, 0, result.stderr)
        self.assertEqual(sorted(os.listdir(out)), sorted(f"{f}.svg" for f in PLOT.FIGURES))
        with open(os.path.join(out, "torques.svg")) as f:
            self.assertIn("<svg", f.read(2000))

    def test_several_runs_draw_each_run_and_their_comparison(self):
        runs = [write_run(os.path.join(self.root, "many", name)) for name in ("a", "b")]
        out = os.path.join(self.root, "many", "compare")
        result = self.run_script(*runs, "--out", out)
        self.assertEqual(result.returncode, 0, result.stderr)
        for run in runs:
            for name in PLOT.FIGURES:
                self.assertTrue(os.path.isfile(os.path.join(run, f"{name}.png")), (run, name))
        self.assertEqual(os.listdir(out), ["comparison_world.png"])

    def test_bad_torque_limits_name_file_field_and_value(self):
        run = write_run(os.path.join(self.root, "bad"), limits=(0.3, -1.0, 0.2))
        result = self.run_script(run)
        self.assertEqual(result.returncode, 2)
        self.assertIn(os.path.join(run, "scenario.yaml"), result.stderr)
        self.assertIn("arm.torque_limits_n_m", result.stderr)
        self.assertIn("-1.0", result.stderr)

    def test_unknown_format_is_a_usage_error(self):
        result = self.run_script(os.path.join(self.root, "plain"), "--format", "jpeg")
        self.assertEqual(result.returncode, 2)
        self.assertIn("--format", result.stderr)


if __name__ == "__main__":
    unittest.main()
