#!/usr/bin/python3
"""The run folder's declared format (scripts/run_folder.json) as scripts/run_folder.py reads it,
and against what the C++ writer puts in a folder: `coop run` of this build (COOP_BUILD_DIR)
writes the very columns the declaration names, and summary.json its version.

Run from the repository root:  COOP_BUILD_DIR=build /usr/bin/python3 tests/scripts/test_run_folder.py
"""
import importlib.util
import json
import os
import shutil
import subprocess
import sys
import tempfile
import unittest

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


def load_module():
    spec = importlib.util.spec_from_file_location(
        "run_folder", os.path.join(ROOT, "scripts", "run_folder.py"))
    module = importlib.util.module_from_spec(spec)
    writes_bytecode, sys.dont_write_bytecode = sys.dont_write_bytecode, True
    try:  # no __pycache__ beside the scripts
        spec.loader.exec_module(module)
    finally:
        sys.dont_write_bytecode = writes_bytecode
    return module


RF = load_module()


class DeclaredColumns(unittest.TestCase):
    def test_three_arms_have_the_object_then_each_arm_in_turn(self):
        names = RF.timeseries_columns(3)
        self.assertEqual(len(names), 10 + 3 * 31)
        self.assertEqual(names[:4], ["time_s", "object_desired_x_m", "object_desired_y_m",
                                     "object_desired_z_m"])
        self.assertEqual(names[10:13], ["a1_desired_local_x_m", "a1_desired_local_y_m",
                                        "a1_desired_local_z_m"])
        self.assertIn("a2_tau_applied_3_n_m", names)
        self.assertEqual(names[-1], "a3_safe_torque")
        self.assertEqual(len(set(names)), len(names), "a name declared twice")

    def test_a_version_1_folder_has_no_safe_torque_column(self):
        names = RF.timeseries_columns(2, version=1)
        self.assertEqual(len(names), 10 + 2 * 30)
        self.assertFalse([n for n in names if n.endswith("safe_torque")])

    def test_the_joint_count_sets_the_torque_columns(self):
        names = RF.timeseries_columns(1, joints=6)
        self.assertIn("a1_tau_cmd_6_n_m", names)
        self.assertNotIn("a1_tau_cmd_7_n_m", names)


class Readers(unittest.TestCase):
    def setUp(self):
        self.folder = tempfile.mkdtemp(prefix="coop_run_folder_")
        self.addCleanup(shutil.rmtree, self.folder, True)

    def write(self, name, text):
        with open(os.path.join(self.folder, name), "w") as f:
            f.write(text)
        return os.path.join(self.folder, name)

    def test_a_summary_of_a_newer_format_is_refused_by_name(self):
        self.write("summary.json", json.dumps({RF.VERSION_KEY: RF.VERSION + 1}))
        with self.assertRaises(RF.RunFolderError) as caught:
            RF.read_summary(self.folder)
        self.assertIn("summary.json", str(caught.exception))
        self.assertIn(f"up to version {RF.VERSION}", str(caught.exception))

    def test_a_summary_without_a_version_is_read_as_version_1(self):
        self.write("summary.json", json.dumps({"scenario": "old"}))
        self.assertEqual(RF.read_summary(self.folder)["scenario"], "old")

    def test_a_bad_row_is_named_by_its_line_and_column(self):
        path = self.write("timeseries.csv", "time_s,object_desired_x_m\n0,1\n0.001,oops\n")
        with self.assertRaises(RF.RunFolderError) as caught:
            RF.read_columns(path, ["time_s", "object_desired_x_m"])
        self.assertIn("line 3", str(caught.exception))
        self.assertIn("'object_desired_x_m'", str(caught.exception))

    def test_a_missing_column_is_named(self):
        path = self.write("timeseries.csv", "time_s\n0\n")
        with self.assertRaises(RF.RunFolderError) as caught:
            RF.read_columns(path, ["time_s", "object_actual_x_m"])
        self.assertIn("missing column 'object_actual_x_m'", str(caught.exception))


@unittest.skipUnless(os.environ.get("COOP_BUILD_DIR"), "needs COOP_BUILD_DIR (a build tree)")
class WhatTheWriterWrites(unittest.TestCase):
    def test_coop_run_writes_the_declared_columns_and_version(self):
        out = tempfile.mkdtemp(prefix="coop_run_folder_run_")
        self.addCleanup(shutil.rmtree, out, True)
        coop = os.path.join(os.environ["COOP_BUILD_DIR"], "src", "programs", "coop")
        subprocess.run([coop, "run", os.path.join(ROOT, "scenarios", "four_arms.yaml"),
                        "--set", "timing.duration_s=0.01", "--out", out],
                       check=True, capture_output=True, timeout=120)
        self.assertEqual(RF.read_header(os.path.join(out, RF.TIMESERIES)),
                         RF.timeseries_columns(4))
        summary = RF.read_summary(out)
        self.assertEqual(summary[RF.VERSION_KEY], RF.VERSION)
        for key in RF.DECLARATION["summary"]["required_keys"]:
            self.assertIn(key, summary)


if __name__ == "__main__":
    unittest.main()
