#!/usr/bin/python3
"""Tests of scripts/experiment_report.py on a synthetic experiment folder with known answers.

Run from the repository root:  /usr/bin/python3 -m unittest discover -s tests/scripts
or directly:                   /usr/bin/python3 tests/scripts/test_experiment_report.py
"""
import importlib.util
import json
import os
import shutil
import subprocess
import sys
import tempfile
import unittest

import numpy as np

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
SCRIPT = os.path.join(ROOT, "scripts", "experiment_report.py")

# The synthetic runs: 100 Hz (not the real 1000 Hz, so a script that assumed 1000 Hz instead
# of reading the baseline's rate would mismatch steps), 4 s, an object held still at DESIRED.
RATE_HZ, DURATION_S = 100.0, 4.0
DESIRED = np.array([0.0, 0.0, 0.06])
BASE_TIME = np.arange(int(RATE_HZ * DURATION_S)) / RATE_HZ

CELLS = (("c001-delay_mean_s=0", 0.0), ("c002-delay_mean_s=0.2", 0.2))


def load_script_module():
    spec = importlib.util.spec_from_file_location("experiment_report", SCRIPT)
    module = importlib.util.module_from_spec(spec)
    writes_bytecode, sys.dont_write_bytecode = sys.dont_write_bytecode, True
    try:  # no __pycache__ beside the script: scripts/ holds programs, not a package
        spec.loader.exec_module(module)
    finally:
        sys.dont_write_bytecode = writes_bytecode
    return module


def write_json(path, data):
    os.makedirs(os.path.dirname(path), exist_ok=True)
    with open(path, "w") as f:
        json.dump(data, f)


def write_timeseries(path, time, actual):
    """A timeseries.csv with the object columns the report reads, plus one agent column."""
    axes = "xyz"
    header = (["time_s"] + [f"object_desired_{a}_m" for a in axes]
              + [f"object_actual_{a}_m" for a in axes] + ["a1_actual_world_x_m"])
    desired = np.tile(DESIRED, (len(time), 1))
    rows = np.column_stack([time, desired, actual, actual[:, 0]])
    os.makedirs(os.path.dirname(path), exist_ok=True)
    np.savetxt(path, rows, delimiter=",", header=",".join(header), comments="", fmt="%.10g")


def baseline_actual(time):
    """The lockstep run's own error steps from 0.5 mm to 5 mm halfway (like a force pulse), so
    the raw |actual - desired| growth exceeds 2 even for a run that matches it exactly."""
    error_x = np.where(time < 2.0, 0.0005, 0.005)
    return np.tile(DESIRED, (len(time), 1)) + np.column_stack(
        [error_x, np.zeros_like(time), np.zeros_like(time)])


def realtime_track(offset_of_time):
    """A real-time run: the baseline plus an offset, with every 5th row missing and time
    stamps off by 2 ms: under half a 100 Hz step, but more than half of a 1 kHz one."""
    keep = np.arange(len(BASE_TIME)) % 5 != 4
    time = BASE_TIME[keep] + 0.002
    return time, baseline_actual(BASE_TIME[keep]) + offset_of_time(BASE_TIME[keep])


def constant_offset(vector_m):
    return lambda t: np.tile(np.asarray(vector_m), (len(t), 1))


def stepped_offset(before_m, after_m):
    """x offset `before_m` for t < 2 s and `after_m` from then on: a growing oscillation."""
    return lambda t: np.column_stack([np.where(t < 2.0, before_m, after_m),
                                      np.zeros_like(t), np.zeros_like(t)])


def histogram(bins):
    return {"first_us": 1.0, "ratio": 2.0, "bins": {str(k): v for k, v in bins.items()}}


def middleware(state_p99, state_lost, cpu, rss_kib):
    topic = {"state": {"one_way_us": {"p50": state_p99 / 2, "p99": state_p99, "max": 2 * state_p99,
                                      "count": 400},
                       "histogram": histogram({-1: 2, 3: 6, 5: 2}),
                       "latency_budget_us": 500.0, "budget_violations": 1,
                       "samples_lost": state_lost, "deadline_missed": 0},
             "command": {"one_way_us": {"p50": 20.0, "p99": 50.0, "max": 90.0, "count": 400},
                         "histogram": histogram({2: 10}),
                         "latency_budget_us": 0, "budget_violations": 0,
                         "samples_lost": 1, "deadline_missed": 2}}
    return {"topics": topic, "nodes": {"simulator": {"cpu_percent": cpu, "peak_rss_kib": rss_kib},
                                       "agent_1": {"cpu_percent": cpu / 2, "peak_rss_kib": 1024}}}


def summary(object_rms_m, object_max_m, mw=None):
    data = {
        "object": {"object_rms_vs_desired_m": object_rms_m, "object_max_vs_desired_m": object_max_m,
                   "internal_force_rms_n": 0.5, "internal_force_max_n": 1.5},
        "agents": [{"agent": 1, "max_actual_vs_reference_m": 0.001, "saturation_fraction": 0.0},
                   {"agent": 2, "max_actual_vs_reference_m": 0.003, "saturation_fraction": 0.004}],
        "runtime": {"simulator": {"safe_torque_steps": [1, 2], "commands_in_period": [390, 380],
                                  "steps": 400},
                    "agents": [{"safe_action_periods": 1}, {"safe_action_periods": 0}]},
    }
    if mw is not None:
        data["middleware"] = mw
    return data


def cell_entry(cell_id, delay_s):
    conditions = {"mode": "realtime", "transport": "", "reliability": "", "history_depth": 0,
                  "deadline_ms": 0, "sensor_rate_hz": 0, "loss_percent": 0,
                  "delay_mean_s": delay_s, "delay_amplitude_s": 0, "load": "idle", "control_rate_hz": 0,
                  "variant": ""}
    return {"id": cell_id, "scenario_file": "scenarios/centralized.yaml",
            "scenario_name": "centralized", "profile": "udp_loopback", "conditions": conditions,
            "varied": [["delay_mean_s", f"{delay_s:g}"]], "command": ["coop", "launch"]}


def write_repeat(folder, exit_code, summary_data=None, track=None):
    write_json(os.path.join(folder, "run.json"), {"exit_code": exit_code, "wall_s": 4.2})
    if summary_data is not None:
        write_json(os.path.join(folder, "summary.json"), summary_data)
    if track is not None:
        write_timeseries(os.path.join(folder, "timeseries.csv"), *track)


def build_experiment(root):
    """Two cells x two repeats; the second repeat of the delayed cell failed."""
    write_json(os.path.join(root, "experiment.json"), {
        "name": "synthetic", "description": "Known answers for the report test.",
        "file": "experiments/synthetic.yaml", "duration_s": DURATION_S, "repeats": 2,
        "cells": [cell_entry(cell_id, delay) for cell_id, delay in CELLS]})
    base = os.path.join(root, "baselines", "centralized")
    write_timeseries(os.path.join(base, "timeseries.csv"), BASE_TIME, baseline_actual(BASE_TIME))
    write_json(os.path.join(base, "summary.json"), summary(0.0005, 0.005))
    good, delayed = (os.path.join(root, "cells", cell_id) for cell_id, _ in CELLS)
    # Well carried: shifted 2 mm (x) and 4 mm (y) from the lockstep run, never growing.
    write_repeat(os.path.join(good, "rep1"), 0,
                 summary(0.001, 0.002, middleware(100.0, 2, 10.0, 2048)),
                 realtime_track(constant_offset([0.002, 0, 0])))
    write_repeat(os.path.join(good, "rep2"), 0,
                 summary(0.003, 0.004, middleware(300.0, 4, 20.0, 4096)),
                 realtime_track(constant_offset([0, 0.004, 0])))
    # Delayed: 25 mm max error, and its deviation from the lockstep run triples halfway.
    write_repeat(os.path.join(delayed, "rep1"), 0,
                 summary(0.008, 0.025, middleware(700.0, 9, 30.0, 8192)),
                 realtime_track(stepped_offset(0.001, 0.003)))
    write_repeat(os.path.join(delayed, "rep2"), 3)  # crashed: no summary.json


def run_script(*args):
    return subprocess.run([sys.executable, SCRIPT, *args], capture_output=True, text=True,
                          timeout=120)


class ReportOnSyntheticExperiment(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.root = tempfile.mkdtemp(prefix="experiment_report_test_")
        build_experiment(cls.root)
        cls.done = run_script(cls.root)
        with open(os.path.join(cls.root, "report.json")) as f:
            cls.report = json.load(f)
        cls.cells = {cell["id"]: cell for cell in cls.report["cells"]}

    @classmethod
    def tearDownClass(cls):
        shutil.rmtree(cls.root, ignore_errors=True)

    def metric(self, cell_index, key):
        return self.cells[CELLS[cell_index][0]]["metrics"][key]

    def test_exits_zero_and_prints_the_report_path(self):
        self.assertEqual(self.done.returncode, 0, self.done.stderr)
        self.assertEqual(self.done.stdout.strip(), os.path.join(self.root, "report.md"))

    def test_medians_and_ranges_over_the_repeats(self):
        self.assertEqual(self.metric(0, "object_rms_mm"),
                         {"median": 2.0, "min": 1.0, "max": 3.0, "n": 2})
        self.assertAlmostEqual(self.metric(0, "object_max_mm")["median"], 3.0)
        self.assertAlmostEqual(self.metric(0, "worst_x_minus_xr_mm")["median"], 3.0)
        self.assertAlmostEqual(self.metric(0, "saturation_percent")["median"], 0.4)
        self.assertEqual(self.metric(0, "safe_torque_steps")["median"], 3)
        self.assertAlmostEqual(self.metric(0, "commands_in_period_percent")["median"], 95.0)

    def test_middleware_figures(self):
        self.assertAlmostEqual(self.metric(0, "topic.state.p99_us")["median"], 200.0)
        self.assertAlmostEqual(self.metric(0, "topic.command.deadline_missed")["median"], 2)
        # Totals over the topic kinds: (2 + 1) and (4 + 1) samples lost.
        self.assertEqual(self.metric(0, "samples_lost"),
                         {"median": 4.0, "min": 3.0, "max": 5.0, "n": 2})
        self.assertAlmostEqual(self.metric(0, "node.simulator.cpu_percent")["median"], 15.0)
        self.assertAlmostEqual(self.metric(0, "node.simulator.peak_rss_kib")["median"], 3072.0)

    def test_deviation_from_lockstep_matches_the_known_offsets(self):
        # 2 mm and 4 mm constant offsets, despite dropped rows and jittered time stamps.
        rms = self.metric(0, "object_vs_lockstep_rms_mm")
        self.assertAlmostEqual(rms["min"], 2.0, places=6)
        self.assertAlmostEqual(rms["max"], 4.0, places=6)
        self.assertAlmostEqual(rms["median"], 3.0, places=6)
        self.assertAlmostEqual(self.metric(0, "object_vs_lockstep_max_mm")["max"], 4.0, places=6)
        self.assertAlmostEqual(self.metric(1, "object_vs_lockstep_max_mm")["median"], 3.0, places=6)

    def test_oscillation_growth(self):
        # Raw: |actual - desired| = 0.5 + 2 mm, then 5 + 2 mm; the lockstep run alone grows too.
        first_repeat = self.cells[CELLS[0][0]]["repeats"][0]["metrics"]
        self.assertAlmostEqual(first_repeat["oscillation_growth"], 7.0 / 2.5, places=6)
        # Relative to the lockstep run: 2 mm throughout, and 1 mm then 3 mm.
        for cell_index, expected in ((0, 1.0), (1, 3.0)):
            growth = self.metric(cell_index, "oscillation_growth_vs_lockstep")["median"]
            self.assertAlmostEqual(growth, expected, places=6)

    def test_carrying_well(self):
        self.assertIs(self.cells[CELLS[0][0]]["carries_well"], True)
        self.assertIs(self.cells[CELLS[1][0]]["carries_well"], False)

    def test_failed_repeat_is_counted_and_excluded(self):
        counts = self.report["counts"]
        self.assertEqual((counts["repeats_ok"], counts["repeats_failed"]), (3, 1))
        self.assertEqual((counts["cells_done"], counts["cells_partial"]), (1, 1))
        delayed = self.cells[CELLS[1][0]]
        self.assertEqual(delayed["status"], "partial")
        self.assertIn("exit code 3", delayed["repeats"][1]["reason"])
        self.assertEqual(delayed["metrics"]["object_max_mm"]["n"], 1)
        self.assertAlmostEqual(delayed["metrics"]["object_max_mm"]["median"], 25.0)

    def test_delay_margin_edge(self):
        (margin,) = self.report["delay_margin"]
        self.assertEqual((margin["last_good_s"], margin["first_bad_s"]), (0.0, 0.2))
        with open(os.path.join(self.root, "report.md")) as f:
            self.assertIn("the edge lies between 0 s and 0.2 s", f.read())

    def test_plots_drawn_are_the_ones_the_data_allow(self):
        self.assertEqual(sorted(self.report["plots"]), ["error_vs_delay.png", "latency_cdf.png"])
        for name in self.report["plots"]:
            path = os.path.join(self.root, name)
            self.assertTrue(os.path.getsize(path) > 1000, path)
            with open(path, "rb") as f:
                self.assertEqual(f.read(8), b"\x89PNG\r\n\x1a\n")
        self.assertFalse(os.path.exists(os.path.join(self.root, "error_vs_loss.png")))

    def test_report_md_embeds_the_plots_and_the_table(self):
        with open(os.path.join(self.root, "report.md")) as f:
            text = f.read()
        self.assertIn("![Latency CDF](latency_cdf.png)", text)
        self.assertIn("| delay_mean_s |", text)
        self.assertIn("2 [1–3]", text)  # object rms mm of the first cell
        self.assertIn("rep2: exit code 3", text)

    def test_rerun_gives_the_same_report(self):
        again = run_script(self.root)
        self.assertEqual(again.returncode, 0, again.stderr)
        with open(os.path.join(self.root, "report.json")) as f:
            self.assertEqual(json.load(f), self.report)


class MalformedFolders(unittest.TestCase):
    def setUp(self):
        self.root = tempfile.mkdtemp(prefix="experiment_report_bad_")

    def tearDown(self):
        shutil.rmtree(self.root, ignore_errors=True)

    def assert_usage_error(self, done, path):
        self.assertEqual(done.returncode, 2, done.stderr)
        self.assertTrue(done.stderr.startswith(f"experiment_report.py: error: {path}: "),
                        done.stderr)
        self.assertNotIn("Traceback", done.stderr)

    def test_invalid_experiment_json(self):
        path = os.path.join(self.root, "experiment.json")
        with open(path, "w") as f:
            f.write("{ not json")
        self.assert_usage_error(run_script(self.root), path)

    def test_missing_experiment_json(self):
        self.assert_usage_error(run_script(self.root), os.path.join(self.root, "experiment.json"))

    def test_missing_folder(self):
        missing = os.path.join(self.root, "nowhere")
        self.assert_usage_error(run_script(missing), missing)

    def test_cell_id_leaving_the_folder(self):
        path = os.path.join(self.root, "experiment.json")
        write_json(path, {"repeats": 1, "cells": [{"id": "../escape", "conditions": {}}]})
        self.assert_usage_error(run_script(self.root), path)


class Pieces(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.report = load_script_module()

    def test_histogram_bin_minus_one_ends_at_first_us(self):
        edges = self.report.histogram_upper_edges(histogram({-1: 2, 0: 3, 3: 5}))
        self.assertEqual(edges, {1.0: 2, 2.0: 3, 16.0: 5})

    def test_aggregate_takes_the_median_of_successful_repeats_only(self):
        repeats = []
        for number, value in enumerate((1.0, 10.0, 2.0, 99.0), start=1):
            result = self.report.RepeatResult(number, "unused")
            result.ok, result.metrics = number != 4, {"object_rms_mm": value}
            repeats.append(result)
        self.assertEqual(self.report.aggregate(repeats)["object_rms_mm"],
                         {"median": 2.0, "min": 1.0, "max": 10.0, "n": 3})

    def test_a_cell_with_few_recorded_rows_is_not_judged(self):
        well = {"object_max_mm": {"median": 5.0}, "oscillation_growth": {"median": 1.0},
                "saturation_percent": {"median": 0.0}}
        self.assertIs(self.report.carries_well(dict(well, rows_recorded_percent={"median": 95.0})),
                      True)
        self.assertIsNone(self.report.carries_well(dict(well,
                                                        rows_recorded_percent={"median": 0.01})))
        self.assertAlmostEqual(self.report.rows_recorded_percent(
            {"steps_recorded": 1, "steps_expected": 15000}), 100.0 / 15000)

    def test_handshake_topics_stay_out_of_the_totals(self):
        mw = middleware(state_p99=100.0, state_lost=4, cpu=10.0, rss_kib=1024)
        mw["topics"]["ready"] = dict(mw["topics"]["state"], samples_lost=1000)
        metrics = self.report.middleware_metrics(mw)
        self.assertEqual(metrics["samples_lost"], 4 + 1)  # state and command, not ready
        self.assertEqual(metrics["topic.ready.samples_lost"], 1000)

    def test_margin_that_recovers_says_so(self):
        margin = self.report.describe_margin([(0.0, True), (0.1, False), (0.2, True)])
        self.assertEqual((margin["last_good_s"], margin["first_bad_s"]), (0.0, 0.1))
        self.assertIn("carries well again at 0.2 s", margin["text"])

    def test_a_log_axis_only_for_values_spanning_a_decade(self):
        self.assertFalse(self.report.wants_log_axis([3.89, 3.91], [3.90, 4.13]))
        self.assertTrue(self.report.wants_log_axis([0.03, 0.1], [0.12, 0.51]))
        self.assertFalse(self.report.wants_log_axis([0.0, 0.2], [0.1, 5.0]), "zero has no log")
        self.assertFalse(self.report.wants_log_axis([], []))

    def test_margin_without_failure(self):
        margin = self.report.describe_margin([(0.0, True), (0.3, True)])
        self.assertIsNone(margin["first_bad_s"])
        self.assertIn("up to the largest delay tried (0.3 s)", margin["text"])



class Legends(unittest.TestCase):
    """A legend names a condition's value as a reader says it, not as key=value."""

    def setUp(self):
        self.report = load_script_module()

    def test_words_stand_alone_and_numbers_carry_their_unit(self):
        legend = self.report.condition_legend
        self.assertEqual(legend("variant", "chain"), "chain")
        self.assertEqual(legend("transport", "udp_loopback"), "udp_loopback")
        self.assertEqual(legend("loss_percent", 5), "5 % loss")
        self.assertEqual(legend("delay_mean_s", 0.02), "delay 20 ms")
        self.assertEqual(legend("sensor_rate_hz", 250.0), "sensor 250 Hz")
        self.assertEqual(legend("some_new_key", 3), "some new key 3")

if __name__ == "__main__":
    unittest.main()
