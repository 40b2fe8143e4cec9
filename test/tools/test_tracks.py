#!/usr/bin/env python3
"""The track generator and what flies its tracks: the same seed writes the same file; every family's
tracks pass the generator's own checks and load in the C++ loader (batch_racer); the checks refuse a
start inside a frame, two frames too close and a leg through a third gate; a split-S track has its lower
gate straight below the upper one, flown back; batch_racer --courses flies every track with every draw
(one table row each, with the course and its family), classifies a lost race, and refuses a perturbation
file beyond the bounds unless --bound-scale allows it; race_report.py prints the per-family table.

  test_tracks.py [--junit FILE]"""
import copy
import csv
import math
import os
import subprocess
import sys
import tempfile
import unittest

sys.path.insert(0, os.path.join(os.path.dirname(os.path.dirname(os.path.realpath(__file__))), "campaign"))
from campaign_testing import BATCH_RACER, ENV, ROOT, main, script  # noqa: E402

import generate_tracks as gt  # noqa: E402  (scripts/ is on the path)


def race(*args):
    return subprocess.run([BATCH_RACER, *args], capture_output=True, text=True, env=ENV, timeout=600)


def write_tracks(d, tracks):
    """(family, seed) pairs as course files in d/tracks; returns that folder."""
    folder = os.path.join(d, "tracks")
    os.makedirs(folder)
    for fam, seed in tracks:
        with open(os.path.join(folder, f"{fam}_{seed:04d}.yaml"), "w") as f:
            f.write(gt.to_yaml(gt.draw(fam, seed)))
    return folder


class Generator(unittest.TestCase):
    def test_same_seed_same_track_and_seeds_differ(self):
        a, b, c = gt.draw("mixed", 7), gt.draw("mixed", 7), gt.draw("mixed", 8)
        self.assertEqual(gt.to_yaml(a), gt.to_yaml(b))
        self.assertNotEqual(gt.to_yaml(a), gt.to_yaml(c))

    def test_every_family_passes_its_checks_and_ranges(self):
        for fam, spec in gt.FAMILIES.items():
            for seed in range(15):
                t = gt.draw(fam, seed)
                gt.check(t)  # raises on a bad track
                n = len(t["order"])
                self.assertGreaterEqual(n, spec["gates"][0], fam)
                self.assertTrue(spec["laps"][0] <= t["laps"] <= spec["laps"][1], fam)
                for g in t["gates"].values():
                    self.assertTrue(-180.0 <= g["yaw_deg"] <= 180.0)
                    self.assertTrue(spec["size"][0] - 1e-9 <= g["size"][0] <= spec["size"][1] + 1e-9, fam)
                    self.assertGreater(gt.frame_z_range(g)[0], 0.0)
                # consecutive gates apart as drawn (a split-S pair: its vertical gap)
                cs = [t["gates"][k]["center"] for k in t["order"]]
                for p, q in zip(cs, cs[1:]):
                    d = math.dist(p, q)
                    self.assertGreaterEqual(d, min(spec["dist"][0], spec.get("split_gap", (9, 9))[0]) - 1e-6, fam)

    def test_split_s_lower_gate_below_and_flown_back(self):
        found = 0
        for seed in range(20):
            t = gt.draw("split_s", seed)
            g = [t["gates"][k] for k in t["order"]]
            for a, b in zip(g, g[1:]):
                if math.hypot(a["center"][0] - b["center"][0], a["center"][1] - b["center"][1]) < 1e-6:
                    found += 1
                    gap = a["center"][2] - b["center"][2]
                    self.assertTrue(2.6 - 1e-6 <= gap <= 4.2 + 1e-6, gap)
                    self.assertTrue(1.2 - 1e-6 <= b["center"][2] <= 3.5 + 1e-6)
                    off = abs((a["yaw_deg"] + 180.0 - b["yaw_deg"] + 180.0) % 360.0 - 180.0)
                    self.assertLessEqual(off, 30.0 + 0.01)  # the reverse heading, within 30 deg
        self.assertGreaterEqual(found, 20)  # each track has one or two

    def test_checks_refuse_bad_tracks(self):
        t = gt.draw("circuit", 3)
        bad = copy.deepcopy(t)
        bad["start"]["position"] = list(bad["gates"]["G1"]["center"])
        self.assertRaisesRegex(gt.TrackError, "start", gt.check, bad)
        bad = copy.deepcopy(t)
        c = bad["gates"]["G1"]["center"]
        bad["gates"]["G2"]["center"] = [c[0] + 0.5, c[1], c[2]]
        self.assertRaisesRegex(gt.TrackError, "frames of G1 and G2", gt.check, bad)
        bad = copy.deepcopy(t)  # G3 in the middle of the leg G1 -> G2
        a, b = bad["gates"]["G1"]["center"], bad["gates"]["G2"]["center"]
        bad["gates"]["G3"]["center"] = [(a[i] + b[i]) / 2 for i in range(3)]
        self.assertRaises(gt.TrackError, gt.check, bad)
        bad = copy.deepcopy(t)
        bad["gates"]["G1"]["center"][2] = 0.6  # frame into the floor
        self.assertRaisesRegex(gt.TrackError, "floor", gt.check, bad)

    def test_command_line(self):
        with tempfile.TemporaryDirectory() as d:
            p = script("generate_tracks.py", "--family", "all", "--seeds", "0:1", "--out", d)
            self.assertEqual(p.returncode, 0, p.stderr)
            for fam in gt.FAMILIES:
                self.assertEqual(sorted(os.listdir(os.path.join(d, fam))), [f"{fam}_0000.yaml", f"{fam}_0001.yaml"])
            p = script("generate_tracks.py", "--family", "loops", "--out", d)
            self.assertNotEqual(p.returncode, 0)
            self.assertIn("unknown family 'loops'", p.stderr)
            p = script("generate_tracks.py", "--seeds", "5:2", "--out", d)
            self.assertIn("--seeds '5:2'", p.stderr)


class Racing(unittest.TestCase):
    def test_courses_folder_one_row_per_track_and_draw_and_the_report(self):
        with tempfile.TemporaryDirectory() as d:
            tracks = write_tracks(d, (("split_s", 2), ("slalom", 4), ("multilap", 1)))
            table = os.path.join(d, "t.csv")
            p = race("--courses", tracks, "--seeds", "0:1", "--csv", table, "--quiet")
            self.assertIn(p.returncode, (0, 3), p.stderr)
            with open(table) as f:
                rows = list(csv.DictReader(f))
            self.assertEqual([(r["course"], r["seed"]) for r in rows],
                             [(c, s) for c in ("multilap_0001", "slalom_0004", "split_s_0002") for s in ("0", "1")])
            self.assertEqual({r["family"] for r in rows}, {"multilap", "slalom", "split_s"})
            for r in rows:  # a race with every gate has no failure class, a lost one has one
                self.assertEqual(r["failure"] == "", r["all_gates"] == "1" and r["outcome"] == "completed", r)
            self.assertIn("family split_s", p.stdout)
            self.assertGreaterEqual(sum(r["all_gates"] == "1" for r in rows), 5)  # these fly
            q = script("race_report.py", table, "--courses", tracks)
            self.assertEqual(q.returncode, 0, q.stderr)
            self.assertIn("| split_s | 1 | 2 |", q.stdout)
            self.assertIn("point-mass bound", q.stdout)

    def test_campaign_courses_is_the_batch_racers_table(self):
        import campaign
        with tempfile.TemporaryDirectory() as d:
            tracks = write_tracks(d, (("circuit", 5), ("hairpin", 6), ("tilted", 7)))
            out = os.path.join(d, "c.csv")
            p = script("campaign.py", "--courses", tracks, "--seeds", "0:1", "--out", out, "--workers", "2",
                       "--shard-size", "2", "--no-progress", "--batch-racer", BATCH_RACER, timeout=600)
            self.assertEqual(p.returncode, 0, p.stdout + p.stderr)
            camp = campaign.read_table(out)
            self.assertEqual(camp.shard.nunique(), 3)  # whole tracks in a shard: 2 races each
            table = os.path.join(d, "b.csv")
            self.assertIn(race("--courses", tracks, "--seeds", "0:1", "--csv", table, "--quiet").returncode, (0, 3))
            batch = campaign.read_table(table)
            cols = [c for c in batch.columns if c != "wall_time"]
            self.assertEqual(camp[cols].astype(str).values.tolist(), batch[cols].astype(str).values.tolist())

    def test_a_lost_race_is_classified(self):
        # 0.6 s of race clock ends the race before the first gate (5-8 m away, from rest); the frame bars hit
        # and split-S roles are tested on the core (test_race_failure.cpp).
        with tempfile.TemporaryDirectory() as d:
            path = os.path.join(d, "split_s_0002.yaml")
            with open(path, "w") as f:
                f.write(gt.to_yaml(gt.draw("split_s", 2)))
            table = os.path.join(d, "t.csv")
            p = race("--course", path, "--seeds", "0", "--csv", table, "--quiet", "--max-time", "0.6")
            self.assertEqual(p.returncode, 3, p.stdout + p.stderr)
            with open(table) as f:
                r = next(csv.DictReader(f))
            self.assertEqual((r["outcome"], r["failure"], r["failure_gate"], r["failure_gate_seen"]),
                             ("interrupted", "interrupted", "G1", "1"))
            self.assertGreater(float(r["failure_speed"]), 1.0)
            self.assertIn("interrupted before G1", p.stdout)

    def test_bad_courses_arguments_are_refused(self):
        with tempfile.TemporaryDirectory() as d:
            p = race("--courses", os.path.join(d, "nowhere"))
            self.assertEqual(p.returncode, 2)
            self.assertIn("is not a folder", p.stderr)
            p = race("--courses", d)  # empty
            self.assertEqual(p.returncode, 2)
            self.assertIn("no course files", p.stderr)
            p = race("--courses", d, "--course", os.path.join(ROOT, "config", "courses", "slalom.yaml"))
            self.assertEqual(p.returncode, 2)
            self.assertIn("exclude each other", p.stderr)
            with open(os.path.join(d, "broken_0001.yaml"), "w") as f:
                f.write(gt.to_yaml(gt.draw("circuit", 1)).replace("size: [1.8, 1.8]", "size: [0.1, 1.8]", 1))
            p = race("--courses", d, "--seeds", "0")
            self.assertEqual(p.returncode, 1)
            self.assertIn("broken_0001.yaml", p.stderr)
            self.assertIn("size", p.stderr)

    def test_bound_scale_applies_to_perturbation_files(self):
        # A FlightGoggles-style perturbation file drawn within 1.5x the AlphaPilot bounds: an official draw with
        # Gate10 moved 1.3 m in x (its bound 1.0 m).
        data = os.environ.get("DR_ALPHAPILOT_DATA", os.path.join(os.path.dirname(ROOT), "shared", "alphapilot"))
        if not os.path.isdir(data):
            self.skipTest(f"no AlphaPilot data at {data}")
        with tempfile.TemporaryDirectory() as d:
            with open(os.path.join(data, "official_draws", "original_2019-02", "perturbed_gates_0.yaml")) as f:
                lines = [ln if not ln.startswith("Gate10:") else "Gate10: 1.3,0.0,0.0\n" for ln in f]
            with open(os.path.join(d, "perturbed_gates_0.yaml"), "w") as f:
                f.writelines(lines)
            p = race("--gates-dir", d, "--max-time", "1", "--quiet", "--data", data)
            self.assertEqual(p.returncode, 1, p.stdout)
            self.assertIn("exceeds the gate's bound", p.stderr)
            p = race("--gates-dir", d, "--max-time", "1", "--quiet", "--data", data, "--bound-scale", "1.5")
            self.assertIn(p.returncode, (0, 3), p.stderr)
            self.assertNotIn("exceeds", p.stderr)


if __name__ == "__main__":
    main(__name__)
