#!/usr/bin/python3
"""Clear errors of scripts/campaign.py and scripts/tune.py: a bad profile (batch_racer's message is
reported and the campaign stops), an unreachable scheduler (timeout, the address named), a missing
binary, a bad settings file, held-out seeds that overlap the training seeds.

    /usr/bin/python3 test/campaign/test_errors.py [--junit FILE]
"""
import os
import socket
import tempfile
import time
import unittest

import campaign_testing as ct


def closed_port():
    """A local TCP port nobody listens on (bound, then released)."""
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


class Errors(unittest.TestCase):
    def setUp(self):
        self.tmp = tempfile.TemporaryDirectory(prefix="test_campaign_errors_")
        self.dir = self.tmp.name
        self.out = os.path.join(self.dir, "campaign.csv")

    def tearDown(self):
        self.tmp.cleanup()

    def assertError(self, p, *parts):
        self.assertEqual(p.returncode, 1, f"stdout: {p.stdout}\nstderr: {p.stderr}")
        for part in parts:
            self.assertIn(part, p.stderr)

    def test_bad_profile_reports_batch_racer_and_stops(self):
        with open(os.path.join(ct.PROFILES, "fastest.yaml")) as f:
            text = f.read()
        self.assertIn("v_max: 18.0", text)
        bad = os.path.join(self.dir, "bad.yaml")
        with open(bad, "w") as f:
            f.write(text.replace("v_max: 18.0", "v_max: -3.0"))
        p = ct.script("campaign.py", "--seeds", "0:39", "--shard-size", "2", "--workers", "1", "--profile", bad,
                      "--out", self.out)
        self.assertError(p, "campaign: error: batch_racer exited with 1", bad, "limits.v_max", "-3")
        self.assertFalse(os.path.exists(self.out), "no table from a failed campaign")
        self.assertNotIn("campaign: 40/40", p.stderr, "stopped at the first failing shard")

    def test_missing_profile_file(self):
        missing = os.path.join(self.dir, "no_such_profile.yaml")
        p = ct.script("campaign.py", "--seeds", "0", "--workers", "1", "--profile", missing, "--out", self.out)
        self.assertError(p, "batch_racer exited with 1", missing, "cannot open")

    def test_unreachable_scheduler(self):
        address = f"tcp://127.0.0.1:{closed_port()}"
        t0 = time.monotonic()
        p = ct.script("campaign.py", "--seeds", "0:3", "--scheduler", address, "--connect-timeout", "2",
                      "--out", self.out, timeout=60)
        self.assertError(p, f"cannot reach the Dask scheduler at {address} within 2 s")
        self.assertLess(time.monotonic() - t0, 30, "the connect timeout holds")

    def test_missing_binary(self):
        missing = os.path.join(self.dir, "batch_racer")
        p = ct.script("campaign.py", "--seeds", "0", "--batch-racer", missing, "--out", self.out)
        self.assertError(p, f"batch_racer not found or not executable: {missing}")

    def test_bad_settings(self):
        path = os.path.join(self.dir, "settings.yaml")
        with open(path, "w") as f:
            f.write("- seeds: 0:3\n  pixel_nosie: 1\n")
        p = ct.script("campaign.py", "--settings", path, "--out", self.out)
        self.assertError(p, "settings entry 0: unknown key(s) ['pixel_nosie']")
        p = ct.script("campaign.py", "--seeds", "5:2", "--out", self.out)
        self.assertError(p, "seeds '5:2' is empty")
        p = ct.script("campaign.py", "--gates-dir", self.dir, "--out", self.out)
        self.assertError(p, f"gates_dir {self.dir} has no gate_locations_*.yaml")

    def test_tune_rejects_overlapping_holdout(self):
        p = ct.script("tune.py", "--storage", f"sqlite:///{self.dir}/s.db", "--study-name", "x", "--seeds", "0:9",
                      "--holdout-seeds", "5:20", "--trials-dir", self.dir)
        self.assertError(p, "--holdout-seeds 5:20 share 5 seed(s) with --seeds 0:9 (first: 5)")

    def test_tune_rejects_base_without_a_searched_key(self):
        base = os.path.join(self.dir, "base.yaml")
        with open(base, "w") as f:
            f.write("limits: {v_max: 12.0}\n")
        p = ct.script("tune.py", "--storage", f"sqlite:///{self.dir}/s.db", "--study-name", "x", "--base", base,
                      "--trials-dir", self.dir)
        self.assertError(p, f"base profile {base}: has no key limits.a_max")


if __name__ == "__main__":
    ct.main(__name__)
