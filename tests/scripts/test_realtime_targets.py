#!/usr/bin/python3
"""Tests of scripts/realtime_targets.py on synthetic run folders with known answers.

Run from the repository root:  /usr/bin/python3 -m unittest discover -s tests/scripts
"""
import json
import os
import subprocess
import tempfile
import unittest

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
SCRIPT = os.path.join(ROOT, "scripts", "realtime_targets.py")
STEPS = 10000


def write(path, doc):
    with open(path, "w") as f:
        json.dump(doc, f)


class RealTimeTargets(unittest.TestCase):
    def setUp(self):
        self.dir = tempfile.TemporaryDirectory()
        d = self.dir.name
        self.run, self.ref, self.sched = (os.path.join(d, n) for n in ("run", "ref", "sched"))
        for folder in (self.run, self.ref, self.sched):
            os.mkdir(folder)
        write(os.path.join(self.ref, "summary.json"), {"object": {"object_rms_vs_desired_m": 0.004}})
        self.summary(0.0041)
        self.simulator(in_period=[9990, 9950, 9995], safe=[0, 10, 2])
        write(os.path.join(self.run, "stats_agent_1.json"), {"priority": 70})
        self.threads("simulator", ["80 1", "0 0"])
        self.threads("agent_1", ["70 1"])
        self.threads("recorder", ["20 1"])

    def tearDown(self):
        self.dir.cleanup()

    def summary(self, rms_m):
        write(os.path.join(self.run, "summary.json"),
              {"object": {"object_rms_vs_desired_m": rms_m}, "steps_recorded": 9990,
               "steps_expected": STEPS, "steps": STEPS, "duration_s": STEPS / 1000.0, "recorder_scheduling": {"priority": 20}})

    def simulator(self, in_period, safe):
        write(os.path.join(self.run, "stats_simulator.json"),
              {"steps": STEPS, "commands_in_period": in_period, "safe_torque_steps": safe,
               "priority": 80})

    def threads(self, service, lines):
        with open(os.path.join(self.sched, "c_" + service), "w") as f:
            f.write("\n".join([service] + lines) + "\n")

    def check(self, *flags):
        r = subprocess.run(["/usr/bin/python3", SCRIPT, *flags, self.run, self.ref, self.sched],
                           stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
        return r.returncode, r.stdout

    def test_a_run_within_every_target_passes_and_names_its_figures(self):
        code, out = self.check()
        self.assertEqual(code, 0, out)
        # The worst agent: 9950 of 10000 in period, 10 steps on the safe torque.
        self.assertIn("commands in period 99.50 %", out)
        self.assertIn("safe torque 0.10 %", out)
        self.assertIn("ratio 1.025", out)
        self.assertIn("agent_1 70, recorder 20, simulator 80", out)
        self.assertIn("nodes lost 0", out)
        self.assertNotIn("MISSED", out)

    def test_each_missed_target_is_named(self):
        self.summary(0.0043)  # 1.075 of the reference's
        self.simulator(in_period=[9890, 9990, 9990], safe=[11, 0, 0])
        code, out = self.check()
        self.assertEqual(code, 1, out)
        self.assertIn("commands in period 98.900 % < 99 %", out)
        self.assertIn("safe torque 0.110 % > 0.1 %", out)
        self.assertIn("object RMS 1.075 of the reference's > 1.05", out)

    def test_timing_reported_prints_the_timing_and_judges_losses_and_priorities(self):
        self.simulator(in_period=[9890, 9990, 9990], safe=[11, 0, 0])
        code, out = self.check("--timing-reported")
        self.assertEqual(code, 0, out)
        self.assertIn("safe torque 0.11 %", out)
        self.assertIn("(timing reported, not judged)", out)
        write(os.path.join(self.run, "stats_agent_1.json"),
              {"priority": 70, "agent": 1, "agents_lost": [{"agent": 3}]})
        code, out = self.check("--timing-reported")
        self.assertEqual(code, 1, out)
        self.assertIn("nodes lost: agent 1 lost agent 3", out)
        self.assertNotIn("safe torque 0.110 % > 0.1 %", out)

    def test_a_node_without_sched_fifo_at_its_priority_misses(self):
        self.threads("agent_1", ["0 0", "70 0"])  # priority set, policy SCHED_OTHER
        code, out = self.check()
        self.assertEqual(code, 1, out)
        self.assertIn("agent_1 has no SCHED_FIFO thread at priority 70", out)

    def test_a_node_counted_lost_misses_and_is_named(self):
        write(os.path.join(self.run, "stats_agent_1.json"),
              {"priority": 70, "agent": 1, "agents_lost": [{"agent": 3}]})
        code, out = self.check()
        self.assertEqual(code, 1, out)
        self.assertIn("nodes lost: agent 1 lost agent 3", out)
        self.assertIn("nodes lost 1", out)

    def test_a_loss_is_told_with_its_steps(self):
        write(os.path.join(self.run, "stats_agent_1.json"),
              {"priority": 70, "agent": 1, "agents_lost": [
                  {"agent": 3, "sign": "silent", "lost_at_step": 40, "back_at_step": 55},
                  {"agent": 2, "sign": "unmatched", "lost_at_step": 70, "back_at_step": -1}]})
        code, out = self.check()
        self.assertEqual(code, 1, out)
        self.assertIn("agent 1 lost agent 3 (silent at step 40, back at 55)", out)
        self.assertIn("agent 1 lost agent 2 (unmatched at step 70, not back)", out)

    def test_a_moments_silence_is_timing_reported_and_judged_with_the_timing(self):
        # Silent from step 40 to 55 and from 900 to 1000 at 1 kHz: a stall, heard again.
        write(os.path.join(self.run, "stats_agent_1.json"),
              {"priority": 70, "agent": 1, "agents_lost": [
                  {"agent": 3, "sign": "silent", "lost_at_step": 40, "back_at_step": 55,
                   "last_lost_at_step": 900, "last_back_at_step": 1000, "lost_at_end": False}]})
        code, out = self.check("--timing-reported")
        self.assertEqual(code, 0, out)
        self.assertIn("silent for a moment (a stall, reported): agent 1 lost agent 3", out)
        code, out = self.check()
        self.assertEqual(code, 1, out)
        self.assertIn("nodes lost: agent 1 lost agent 3", out)

    def test_a_long_or_unended_silence_is_a_loss_also_with_timing_reported(self):
        long_silence = {"agent": 3, "sign": "silent", "lost_at_step": 40, "back_at_step": 540,
                        "last_lost_at_step": 40, "last_back_at_step": 540, "lost_at_end": False}
        unended = {"agent": 2, "sign": "silent", "lost_at_step": 40, "back_at_step": 55,
                   "last_lost_at_step": 900, "last_back_at_step": 55, "lost_at_end": True}
        for loss in (long_silence, unended):
            write(os.path.join(self.run, "stats_agent_1.json"),
                  {"priority": 70, "agent": 1, "agents_lost": [loss]})
            code, out = self.check("--timing-reported")
            self.assertEqual(code, 1, out)
            self.assertIn("nodes lost: agent 1 lost agent %d" % loss["agent"], out)
            self.assertNotIn("a stall", out)

    def test_an_unreadable_run_folder_is_named(self):
        os.remove(os.path.join(self.run, "stats_simulator.json"))
        code, out = self.check()
        self.assertEqual(code, 2, out)
        self.assertIn("stats_simulator.json", out)


if __name__ == "__main__":
    unittest.main()
