#!/usr/bin/python3
"""Tests of scripts/bench_realtime.py's plan and its medians, without running anything.

Run from the repository root:  /usr/bin/python3 -m unittest discover -s tests/scripts
or directly:                   /usr/bin/python3 tests/scripts/test_bench_realtime.py
"""
import importlib.util
import os
import subprocess
import sys
import unittest

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
SCRIPT = os.path.join(ROOT, "scripts", "bench_realtime.py")


def load_bench():
    spec = importlib.util.spec_from_file_location("bench_realtime", SCRIPT)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


class Args:
    """What parse_args gives, for make_plan."""
    passes = 3
    coop = "/new/coop"
    baseline = "/old/coop"
    scenarios = ["centralized", "decentralized"]
    arms = [8]
    rates = [1000.0, 2000.0]
    profiles = ["shm_best_effort"]
    loads = ["idle", "disk"]


def run(bench, pass_number, build, ok=True, in_period=99.0, cpu=100.0):
    return {"pass": pass_number, "build": build, "scenario": "centralized",
            "scenario_file": "ring_8", "rate_hz": 2000.0, "profile": "shm_best_effort",
            "load": "idle", "folder": f"/out/{build}_p{pass_number}",
            "status": "ok" if ok else "FAILED", "error": "exit code 1", "notes": [],
            "commands_in_period_pct": in_period, "safe_torque_pct": 0.0, "rms_ratio": 1.0,
            "sim_cpu_us_per_period": cpu, "cyclictest_us": {"p99": 50.0,
                                                            "p99_lower_bound": False}}


class BenchPlan(unittest.TestCase):
    def setUp(self):
        self.bench = load_bench()

    def test_every_cell_runs_each_build_back_to_back_in_every_pass(self):
        plan = self.bench.make_plan(Args())
        self.assertEqual(len(plan), 3 * 2 * 2 * 2 * 2)
        for new, old in zip(plan[0::2], plan[1::2]):
            self.assertEqual((new["build"], old["build"]), ("new", "baseline"))
            self.assertEqual(self.bench.cell_name(new).replace("new", "baseline", 1),
                             self.bench.cell_name(old))
        self.assertEqual({c["scenario_file"] for c in plan}, {"ring_8", "ring_8_decentralized"})
        self.assertEqual([c["pass"] for c in plan[::16]], [1, 2, 3])

    def test_a_cell_is_the_median_of_the_passes_that_completed(self):
        runs = [run(self.bench, 1, "new", in_period=97.0, cpu=300.0),
                run(self.bench, 2, "new", in_period=99.5, cpu=100.0),
                run(self.bench, 3, "new", ok=False),
                run(self.bench, 4, "new", in_period=98.0, cpu=200.0)]
        cells = self.bench.merge_cells(runs)
        self.assertEqual(len(cells), 1)
        cell = cells[0]
        self.assertEqual((cell["passes"], cell["passes_ok"]), (4, 3))
        self.assertEqual(cell["commands_in_period_pct"], 98.0)
        self.assertEqual(cell["sim_cpu_us_per_period"], 200.0)
        self.assertTrue(any("pass 3 FAILED" in n for n in cell["notes"]))
        self.assertEqual(cell["targets"]["commands_in_period_pct"]["verdict"], "MISS")

    def test_under_load_the_worst_agent_may_wait_out_one_simulator_step(self):
        r = run(self.bench, 1, "new")
        r.update(load="stress", sim_jitter_ratio=1.2, agent_jitter_bound_us=None)
        r["agent_jitter_bound_us"] = self.bench.agent_jitter_bound(50.0, 180.0)
        self.assertEqual(r["agent_jitter_bound_us"], 230.0)
        r["agent_jitter_p99_us"] = 229.0
        self.assertEqual(self.bench.verdicts(r)["agent_jitter_p99_us"]["verdict"], "PASS")
        r["agent_jitter_p99_us"] = 231.0
        self.assertEqual(self.bench.verdicts(r)["agent_jitter_p99_us"]["verdict"], "MISS")
        # Without the simulator's step time there is no bound, and no verdict.
        r["agent_jitter_bound_us"] = self.bench.agent_jitter_bound(50.0, None)
        self.assertIsNone(self.bench.verdicts(r)["agent_jitter_p99_us"]["verdict"])

    def test_a_missing_ring_is_named_with_the_command_that_makes_it(self):
        out = subprocess.run([sys.executable, SCRIPT, "--arms", "23"], capture_output=True,
                             text=True)
        self.assertEqual(out.returncode, 2)
        self.assertIn("no scenarios/ring_23.yaml for --arms 23", out.stderr)
        self.assertIn("scripts/make_rings.py 23", out.stderr)

    def test_a_rate_out_of_range_is_refused_by_name(self):
        out = subprocess.run([sys.executable, SCRIPT, "--rates", "1000,0"], capture_output=True,
                             text=True)
        self.assertEqual(out.returncode, 2)
        self.assertIn("rate must be in 10 .. 10000, not 0", out.stderr)

    def test_the_profiles_are_the_sets_the_profile_file_declares(self):
        sets = self.bench.profile_sets(self.bench.PROFILE_FILE)
        for name in ("shm_best_effort", "udp_loopback", "reliable", "udp_reliable"):
            self.assertIn(name, sets)
        out = subprocess.run([sys.executable, SCRIPT, "--profiles", "reliable,nope"],
                             capture_output=True, text=True)
        self.assertEqual(out.returncode, 2)
        self.assertIn("unknown profile nope", out.stderr)


if __name__ == "__main__":
    unittest.main()
