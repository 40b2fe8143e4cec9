#!/usr/bin/python3
"""scripts/race_report.py on a campaign table: lap-time histogram, outcome counts and the failure map
(each race that did not complete counted on the course segment where it stopped); the results-YAML
mode still works. Uses hand-made tables, no race is flown.

    /usr/bin/python3 test/campaign/test_report.py [--junit FILE]
"""
import os
import tempfile
import unittest

import pandas as pd

import campaign_testing as ct

N = 11  # gates of the AlphaPilot final; race order Gate10, Gate21, Gate2, Gate13, Gate9, ...


def race(name, outcome, passed, collision_with="", lap=float("nan"), settings="a"):
    """A table row: `passed` = indices (race order) of the gates passed."""
    times = ";".join(f"{1.5 * (i + 1):.4f}" if i in passed else "nan" for i in range(N))
    return {"race": name, "kind": "seed", "seed": 0, "outcome": outcome, "gates_passed": len(passed),
            "gates_total": N, "all_gates": int(len(passed) == N), "lap_time": lap, "score": 0.0,
            "max_speed": 10.0, "mean_speed": 8.0, "collision_with": collision_with, "gate_times": times,
            "name": settings}


class CampaignReport(unittest.TestCase):
    def setUp(self):
        self.tmp = tempfile.TemporaryDirectory(prefix="test_report_")
        self.dir = self.tmp.name

    def tearDown(self):
        self.tmp.cleanup()

    def test_failure_map_counts_per_segment(self):
        rows = [race("s0", "completed", range(N), lap=19.5), race("s1", "completed", range(N), lap=20.5),
                race("s2", "collision", [0, 1, 2], "Gate13"),      # stopped on Gate2 -> Gate13
                race("s3", "collision", [0, 1, 2], "ground"),      # same segment
                race("s4", "collision", [], "Gate10", settings="b"),  # start -> Gate10
                race("s5", "timeout", [0, 1, 3], settings="b"),    # skipped Gate2: stopped after Gate13
                race("s6", "completed", range(N), lap=21.0, settings="b")]
        path = os.path.join(self.dir, "camp.csv")
        pd.DataFrame(rows).to_csv(path, index=False, na_rep="nan")
        out = os.path.join(self.dir, "report")
        p = ct.script("race_report.py", path, "--out", out)
        self.assertEqual(p.returncode, 0, p.stderr)
        for f in ("camp_lap_times.png", "camp_outcomes.png", "camp_failures.png"):
            self.assertGreater(os.path.getsize(os.path.join(out, f)), 5000, f)
        self.assertIn("| 0: start -> Gate10 | 1 | 1 | 0 | 0 | Gate10 (1) |", p.stdout)
        self.assertIn("| 3: Gate2 -> Gate13 | 2 | 2 | 0 | 0 | Gate13 (1), ground (1) |", p.stdout)
        self.assertIn("| 4: Gate13 -> Gate9 | 1 | 0 | 1 | 0 | - |", p.stdout)
        self.assertNotIn("Gate21 -> Gate2", p.stdout, "no failure there")
        # per settings entry: races, completed, every gate, collisions, timeouts, other, laps
        self.assertIn("| a | 4 | 2 | 2 | 2 | 0 | 0 | 19.50 | 20.00 | 20.50 |", p.stdout)
        self.assertIn("| b | 3 | 1 | 1 | 1 | 1 | 0 | 21.00 | 21.00 | 21.00 |", p.stdout)

    def test_table_without_outcomes_is_refused(self):
        path = os.path.join(self.dir, "other.csv")
        with open(path, "w") as f:
            f.write("x,y\n1,2\n")
        p = ct.script("race_report.py", path, "--out", self.dir)
        self.assertEqual(p.returncode, 1)
        self.assertIn("not a campaign or batch_racer --csv table (no column outcome, gates_passed", p.stderr)

    def test_results_yaml_mode_still_works(self):
        for k, (outcome, lap) in enumerate((("completed", 19.7), ("collision", None), ("completed", 20.1))):
            with open(os.path.join(self.dir, f"seed_{k}.yaml"), "w") as f:
                f.write(f"race: seed {k}\noutcome: {outcome}\ngates_passed: 11\nscore: 80.0\n"
                        + (f"lap_time: {lap}\n" if lap else "collision_with: Gate2\n"))
        p = ct.script("race_report.py", self.dir)
        self.assertEqual(p.returncode, 0, p.stderr)
        self.assertIn("| completed | 2 | 66.7 % |", p.stdout)
        self.assertIn("Collisions with: Gate2 (1)", p.stdout)
        self.assertTrue(os.path.exists(os.path.join(self.dir, "results_lap_times.png")))


if __name__ == "__main__":
    ct.main(__name__)
