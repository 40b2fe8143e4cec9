#!/usr/bin/env python3
"""batch_racer as a user runs it: --jobs N gives the same races, race for race, as --jobs 1 (only the
wall-time column differs), and every bad flag value is refused with exit 2 and a message naming the
flag and the value (the YAML path range-checks the same values). A VIO race's log, through
scripts/plot_estimate.py, has a small error inside the filter's own 3 sigma.

  test_batch_racer.py [--junit FILE]"""
import csv
import io
import os
import shutil
import subprocess
import sys
import unittest

sys.path.insert(0, os.path.join(os.path.dirname(os.path.dirname(os.path.realpath(__file__))), "campaign"))
from campaign_testing import BATCH_RACER, ENV, main  # noqa: E402

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.realpath(__file__))))


def run(*args):
    return subprocess.run([BATCH_RACER, *args], capture_output=True, text=True, env=ENV, timeout=600)


def table(jobs, path):
    p = run("--seeds", "0:7", "--max-time", "8", "--jobs", str(jobs), "--csv", path, "--quiet")
    assert p.returncode in (0, 3), p.stderr
    with open(path) as f:
        rows = list(csv.DictReader(f))
    for r in rows:
        r.pop("wall_time")
    return rows, p.stdout


class BatchRacer(unittest.TestCase):
    def test_jobs_give_the_same_races(self):
        one, out1 = table(1, "/tmp/dr_test_jobs_%d_1.csv" % os.getpid())
        two, out2 = table(2, "/tmp/dr_test_jobs_%d_2.csv" % os.getpid())
        self.assertEqual(len(one), 8)
        self.assertEqual(one, two)  # every column of every race, in race order
        # The printed per-race lines agree too, but for their wall times.
        strip = lambda s: [ln.split("(")[0] for ln in s.splitlines() if ln.startswith("[")]  # noqa: E731
        self.assertEqual(strip(out1), strip(out2))
        self.assertTrue(any(float(r["gates_passed"]) > 0 for r in one))  # the races really flew

    def test_bad_flag_values_are_refused(self):
        cases = [("--dropout", "5"), ("--mislabel", "-0.5"), ("--pixel-noise", "nan"), ("--noise-seed", "-1"),
                 ("--jobs", "0"), ("--max-time", "inf"), ("--decimation", "3x"), ("--dropout", ""),
                 ("--bound-scale", "0"), ("--known-gates", "always")]
        for flag, value in cases:
            p = run("--seeds", "0", flag, value)
            self.assertEqual(p.returncode, 2, f"{flag} {value!r}: {p.stdout} {p.stderr}")
            self.assertIn(flag, p.stderr)
            self.assertIn(f"'{value}'", p.stderr)
        p = run("--seeds", "0", "--estimator", "kalman")
        self.assertEqual(p.returncode, 2)
        self.assertIn("--estimator", p.stderr)

    def test_a_misspelt_key_is_refused_before_any_race(self):
        import tempfile
        for rel, old, new, key, near in [
                ("profiles/generalist.yaml", "  v_unseen:", "  v_unsen:", "limits.v_unsen", "limits.v_unseen"),
                ("controller.yaml", "  arm_duration:", "  arm_durration:", "limits.arm_durration",
                 "limits.arm_duration")]:
            with open(os.path.join(ROOT, "config", rel)) as f:
                text = f.read()
            self.assertIn(old, text)
            with tempfile.TemporaryDirectory() as d:
                shutil.copytree(os.path.join(ROOT, "config"), os.path.join(d, "config"))
                path = os.path.join(d, "config", rel)
                with open(path, "w") as f:
                    f.write(text.replace(old, new, 1))
                p = run("--seeds", "0:1", "--config-dir", os.path.join(d, "config"), "--csv", os.path.join(d, "t.csv"))
                self.assertEqual(p.returncode, 1, p.stdout + p.stderr)
                self.assertIn(path, p.stderr)
                self.assertIn(f"'{key}' is not a known key (did you mean '{near}'?)", p.stderr)
                self.assertNotIn("[  1/", p.stdout)  # refused before the first race

    def test_vio_log_and_estimate_plot(self):
        import tempfile
        with tempfile.TemporaryDirectory() as d:
            log = os.path.join(d, "race.csv")
            p = run("--seeds", "0", "--estimator", "vio", "--max-time", "6", "--log", log, "--quiet")
            self.assertIn(p.returncode, (0, 3), p.stderr)
            self.assertIn("NEES per degree of freedom", p.stdout)
            script = os.path.join(os.path.dirname(os.path.dirname(os.path.dirname(os.path.realpath(__file__)))),
                                  "scripts", "plot_estimate.py")
            q = subprocess.run(["/usr/bin/python3", script, log, "--out", os.path.join(d, "e.png")],
                               capture_output=True, text=True, env=ENV, timeout=120)
            self.assertEqual(q.returncode, 0, q.stderr)
            rows = [line.split("|") for line in q.stdout.splitlines() if line.startswith("| position")]
            self.assertEqual(len(rows), 1, q.stdout)
            rmse, inside = float(rows[0][2]), float(rows[0][3].strip().rstrip("%"))
            self.assertLess(rmse, 0.1)
            self.assertGreater(inside, 95.0)
            self.assertTrue(os.path.getsize(os.path.join(d, "e.png")) > 10000)
            # ground truth (pose differencing) fills no estimate columns: the script says so and fails
            self.assertIn(run("--seeds", "0", "--max-time", "2", "--log", log, "--quiet").returncode, (0, 3))
            q = subprocess.run(["/usr/bin/python3", script, log], capture_output=True, text=True, env=ENV, timeout=120,
                               cwd=d)
            self.assertNotEqual(q.returncode, 0)
            self.assertIn("no estimate samples", q.stderr)


if __name__ == "__main__":
    main(__name__)
