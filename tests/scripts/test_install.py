"""`cmake --install` of a build tree, and the installed coop run from its prefix: it finds its
profiles, scenarios and figure script under <prefix>/share/coop-dds, not in the source tree.
The build folder comes in COOP_BUILD_DIR."""

import os
import shutil
import subprocess
import tempfile
import unittest


class InstalledCoop(unittest.TestCase):
    def setUp(self):
        self.build = os.environ["COOP_BUILD_DIR"]
        self.prefix = tempfile.mkdtemp(prefix="coop_install_")
        self.addCleanup(shutil.rmtree, self.prefix, True)
        subprocess.run(["cmake", "--install", self.build, "--prefix", self.prefix],
                       check=True, stdout=subprocess.DEVNULL)
        self.data = os.path.join(self.prefix, "share", "coop-dds")

    def test_the_tree_holds_the_programs_and_what_they_read(self):
        for program in ("coop", "coop_simulator", "coop_agent", "coop_recorder"):
            self.assertTrue(os.access(os.path.join(self.prefix, "bin", program), os.X_OK),
                            program)
        for path in ("profiles/coop.xml", "scenarios/centralized.yaml",
                     "scenarios/arms/phantom_omni.yaml", "experiments/loss.yaml",
                     "scripts/plot_run.py", "scripts/experiment_report.py",
                     "scripts/run_folder.py", "scripts/run_folder.json",
                     "scripts/experiment_results.py", "scripts/experiment_groups.py",
                     "scripts/experiment_plots.py", "scripts/experiment_realtime.py",
                     "scripts/experiment_tracks.py", "experiments/realtime.yaml"):
            self.assertTrue(os.path.isfile(os.path.join(self.data, path)), path)

    def test_an_installed_launch_reads_the_installed_files(self):
        out = os.path.join(self.prefix, "run")
        env = dict(os.environ)
        env.pop("COOP_DATA_DIR", None)
        env.pop("FASTRTPS_DEFAULT_PROFILES_FILE", None)
        result = subprocess.run(
            [os.path.join(self.prefix, "bin", "coop"), "launch",
             os.path.join(self.data, "scenarios", "centralized.yaml"),
             "--set", "timing.duration_s=0.2", "--domain", "231",
             "--topic-prefix", "install_test", "--plot", "--out", out],
            cwd=self.prefix, env=env, capture_output=True, text=True, timeout=120)
        self.assertEqual(result.returncode, 0, result.stdout + result.stderr)
        script = os.path.join(self.data, "scripts", "plot_run.py")
        self.assertIn(f"(figures: /usr/bin/python3 {script} {out})", result.stdout)
        for name in ("summary.json", "timeseries.csv", "object.png"):
            self.assertTrue(os.path.isfile(os.path.join(out, name)), name)


if __name__ == "__main__":
    unittest.main()
