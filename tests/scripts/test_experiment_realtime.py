#!/usr/bin/python3
"""Tests of scripts/experiment_realtime.py: cyclictest's histogram, a real-time run's figures and
the verdicts on an experiment's targets, on inputs with known answers.

Run from the repository root:  /usr/bin/python3 -m unittest discover -s tests/scripts
or directly:                   /usr/bin/python3 tests/scripts/test_experiment_realtime.py
"""
import os
import re
import sys
import tempfile
import unittest

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
sys.path.insert(0, os.path.join(ROOT, "scripts"))
sys.dont_write_bytecode = True
import experiment_realtime as rt  # noqa: E402
import experiment_results  # noqa: E402


def histogram(counts, overflows=0, max_us=None):
    """cyclictest -h output for one thread: bucket -> count."""
    lines = ["# /dev/cpu_dma_latency set to 0us"]
    lines += [f"{us:06d} {n:06d}" for us, n in sorted(counts.items())]
    lines.append(f"# Histogram Overflows: {overflows:05d}")
    if max_us is not None:
        lines.append(f"# Max Latencies: {max_us:05d}")
    return "\n".join(lines) + "\n"


def summary(agent_jitter=(40.0, 90.0), safe=(0, 3), in_period=(998, 990), rows=1000,
            sched_fifo=True):
    return {
        "steps_recorded": rows, "steps_expected": 1000,
        "object": {"object_rms_vs_desired_m": 0.0011},
        "runtime": {"simulator": {"steps": 1000, "safe_torque_steps": list(safe),
                                  "commands_in_period": list(in_period), "overruns": 2,
                                  "wake_up_jitter_us": {"p99": 60.0}, "sched_fifo": sched_fifo,
                                  "compute_us": {"p99": 150.0}},
                    "agents": [{"wake_up_jitter_us": {"p99": j}} for j in agent_jitter]},
        "middleware": {"nodes": {
            "simulator": {"cpu_us_per_period": 200.0, "wakeups_per_period": 9.0},
            "agent_1": {"cpu_us_per_period": 80.0, "wakeups_per_period": 3.0},
            "agent_2": {"cpu_us_per_period": 95.0, "wakeups_per_period": 2.5},
            "recorder": {"cpu_us_per_period": 50.0, "wakeups_per_period": 2.0}}},
    }


class Cyclictest(unittest.TestCase):
    def test_quantiles_sum_the_threads_and_the_maximum_is_the_summary_line(self):
        text = ("000010 000050 000040\n000020 000009 000000\n000030 000000 000001\n"
                "# Histogram Overflows: 00000 00000\n# Max Latencies: 00030 00025\n")
        floor = rt.parse_cyclictest(text)
        self.assertEqual(floor["count"], 100)
        self.assertEqual(floor["p50"], 10.0)
        self.assertEqual(floor["p99"], 20.0)
        self.assertFalse(floor["p99_lower_bound"])
        self.assertEqual(floor["max"], 30.0)

    def test_a_p99_among_the_overflows_is_a_lower_bound(self):
        floor = rt.parse_cyclictest(histogram({10: 90, 4999: 0}, overflows=10, max_us=7000))
        self.assertTrue(floor["p99_lower_bound"])
        self.assertEqual(floor["p99"], 5000.0)
        self.assertEqual(floor["max"], 7000.0)
        self.assertEqual(floor["count"], 100)

    def test_no_sample_is_no_floor(self):
        self.assertIsNone(rt.parse_cyclictest("# nothing measured\n"))
        self.assertIsNone(rt.read_cyclictest("/nonexistent"))


class RunFigures(unittest.TestCase):
    def metrics(self, floor_text=None, baseline_rms_mm=1.0, **kwargs):
        with tempfile.TemporaryDirectory() as folder:
            if floor_text is not None:
                with open(os.path.join(folder, rt.CYCLICTEST_FILE), "w") as f:
                    f.write(floor_text)
            return rt.realtime_metrics(summary(**kwargs), folder, baseline_rms_mm)

    def test_the_worst_agent_and_the_shares_of_the_steps(self):
        m = self.metrics()
        self.assertAlmostEqual(m["safe_torque_percent"], 0.3)
        self.assertAlmostEqual(m["overruns_percent"], 0.2)
        self.assertEqual(m["agent_jitter_p99_us"], 90.0)
        self.assertEqual(m["agent_cpu_us_per_period"], 95.0)
        self.assertEqual(m["agent_wakeups_per_period"], 3.0)
        self.assertEqual(m["sim_cpu_us_per_period"], 200.0)
        self.assertAlmostEqual(m["object_rms_ratio"], 1.1)
        self.assertNotIn("sim_jitter_x_cyclictest", m)  # no floor was measured

    def test_the_agent_bound_is_the_floor_plus_one_simulator_step(self):
        m = self.metrics(histogram({20: 100}))
        self.assertEqual(m["cyclictest_p99_us"], 20.0)
        self.assertAlmostEqual(m["sim_jitter_x_cyclictest"], 3.0)
        self.assertEqual(m["agent_jitter_bound_us"], 170.0)
        self.assertAlmostEqual(m["agent_jitter_vs_bound"], 90.0 / 170.0)

    def test_a_lower_bound_floor_gives_no_ratio(self):
        m = self.metrics(histogram({20: 50}, overflows=50))
        self.assertEqual(m["cyclictest_p99_lower_bound"], 1.0)
        self.assertNotIn("sim_jitter_x_cyclictest", m)
        self.assertNotIn("agent_jitter_vs_bound", m)

    def test_without_a_baseline_there_is_no_rms_ratio(self):
        self.assertNotIn("object_rms_ratio", self.metrics(baseline_rms_mm=None))

    def test_with_no_row_recorded_there_is_no_rms_ratio_to_pass_a_target(self):
        self.assertNotIn("object_rms_ratio", self.metrics(rows=0))

    def test_notes_name_a_node_without_sched_fifo_and_a_floor_that_failed(self):
        with tempfile.TemporaryDirectory() as folder:
            self.assertEqual(rt.realtime_notes(summary(), folder), [])
            with open(os.path.join(folder, rt.CYCLICTEST_FILE), "w") as f:
                f.write("Unable to change scheduling policy!\n")
            notes = rt.realtime_notes(summary(sched_fifo=False), folder)
        self.assertEqual(len(notes), 2)
        self.assertIn("the simulator ran without SCHED_FIFO", notes)
        self.assertIn("holds no histogram", notes[1])


class Verdicts(unittest.TestCase):
    TARGETS = [{"load": "idle", "metric": "safe_torque_percent", "op": "<=", "limit": 0.1},
               {"load": "idle", "metric": "commands_in_period_percent", "op": ">=", "limit": 99},
               {"load": "idle", "metric": "agent_jitter_vs_bound", "op": "<=", "limit": 1},
               {"load": "cpu", "metric": "safe_torque_percent", "op": "<=", "limit": 1}]

    def test_each_target_of_the_cells_load_on_its_medians(self):
        v = rt.verdicts("idle", {"safe_torque_percent": 0.1, "commands_in_period_percent": 98.9},
                        self.TARGETS)
        self.assertEqual([(x["metric"], x["verdict"]) for x in v],
                         [("safe_torque_percent", "PASS"), ("commands_in_period_percent", "MISS"),
                          ("agent_jitter_vs_bound", "n/a")])
        v = rt.verdicts("cpu", {"safe_torque_percent": 0.5}, self.TARGETS)
        self.assertEqual([(x["metric"], x["verdict"]) for x in v],
                         [("safe_torque_percent", "PASS")])
        self.assertEqual(rt.verdicts("disk", {"safe_torque_percent": 0.5}, self.TARGETS), [])

    def test_malformed_targets_are_skipped(self):
        experiment = {"targets": self.TARGETS + [{"load": "idle", "metric": "x", "op": "<"},
                                                 "nonsense"]}
        self.assertEqual(rt.targets_of(experiment), self.TARGETS)
        self.assertEqual(rt.targets_of({}), [])


class DocumentedMetrics(unittest.TestCase):
    def test_every_documented_target_metric_is_one_the_report_computes(self):
        with open(os.path.join(ROOT, "docs", "experiments.md"), encoding="utf-8") as f:
            text = f.read()
        table = text[text.index("| target metric |"):].split("\n\n")[0]
        documented = re.findall(r"^\| `([a-z0-9_]+)` \|", table, re.M)
        self.assertGreater(len(documented), 5)
        with tempfile.TemporaryDirectory() as folder:
            with open(os.path.join(folder, rt.CYCLICTEST_FILE), "w") as f:
                f.write(histogram({20: 100}))
            computed = set(rt.realtime_metrics(summary(), folder, 1.0))
        # The rest come from the summary's other blocks, and one from the lockstep track.
        computed |= set(experiment_results.summary_metrics(summary()))
        computed |= set(experiment_results.middleware_metrics(
            {"topics": {"command": {"deadline_missed": 0}}}))
        computed.add("object_vs_lockstep_rms_mm")  # track_metrics, from the two time series
        self.assertEqual(sorted(set(documented) - computed), [])


if __name__ == "__main__":
    unittest.main()
