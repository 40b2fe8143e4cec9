#!/usr/bin/python3
"""scripts/campaign.py on a LocalCluster of 2 workers flies the same races as the serial
`batch_racer --jobs 1 --csv`, race for race (outcome, gates, lap, gate times, score).

    /usr/bin/python3 test/campaign/test_runner.py [--junit FILE]
"""
import os
import socket
import subprocess
import tempfile
import unittest

import pandas as pd
import yaml

import campaign_testing as ct
import campaign  # noqa: E402 (scripts/, put on sys.path by campaign_testing)

SAME = ["race", "kind", "seed", "noise_seed", "outcome", "gates_passed", "gates_total", "all_gates", "lap_time",
        "score", "max_speed", "gate_times", "collision_with", "pixel_noise", "dropout", "profile"]
# The AlphaPilot data as the tools find it ($DR_ALPHAPILOT_DATA, else ../shared/alphapilot): the image mounts it at /data.
DRAWS = os.path.join(os.environ.get("DR_ALPHAPILOT_DATA") or os.path.join(os.path.dirname(ct.ROOT), "shared", "alphapilot"),
                     "official_draws", "regenerated_2019-03-16")


class RunnerEqualsSerial(unittest.TestCase):
    def setUp(self):
        self.tmp = tempfile.TemporaryDirectory(prefix="test_campaign_")
        self.dir = self.tmp.name

    def tearDown(self):
        self.tmp.cleanup()

    def assertSameRaces(self, got, want):
        self.assertEqual(len(got), len(want))
        g = got[SAME].reset_index(drop=True)
        w = want[SAME].reset_index(drop=True)
        for col in SAME:  # NaN == NaN here (a lap of a race that did not complete)
            same = (g[col] == w[col]) | (g[col].isna() & w[col].isna())
            self.assertTrue(same.all(), f"column {col} differs:\n{pd.concat([g[col], w[col]], axis=1)[~same]}")

    def test_twenty_seeds_on_two_workers(self):
        out = os.path.join(self.dir, "campaign.csv")
        p = ct.script("campaign.py", "--seeds", "0:19", "--workers", "2", "--shard-size", "3", "--out", out)
        self.assertIn(p.returncode, (0, 3), p.stderr)
        got = campaign.read_table(out)
        want = ct.serial_races(os.path.join(self.dir, "serial.csv"), "--seeds", "0:19")
        self.assertSameRaces(got, want)
        self.assertEqual(p.returncode, 0 if (want.outcome == "completed").all() else 3)
        self.assertEqual(sorted(got.shard.unique()), list(range(7)))  # 20 races in shards of 3
        self.assertEqual(got.groupby("shard").size().tolist(), [3] * 6 + [2])
        self.assertTrue((got.attempts == 1).all())
        self.assertEqual(got.worker.nunique(), 2, "both workers flew shards")
        self.assertIn("campaign: 20/20 races", p.stderr)
        self.assertIn("summary: 20 races:", p.stdout)
        self.assertIn("races per minute", p.stdout)

    def test_settings_file_with_draws_and_noise(self):
        gates = os.path.join(self.dir, "draws")
        os.mkdir(gates)
        for k in (0, 1, 2, 3):
            name = f"gate_locations_{k}.yaml"
            os.symlink(os.path.join(DRAWS, name), os.path.join(gates, name))
        profile = os.path.join(ct.PROFILES, "thesis_best.yaml")
        settings = [{"name": "draws", "gates_dir": gates},
                    {"name": "noisy", "seeds": "3,5,8", "pixel_noise": 1.0, "dropout": 0.1, "profile": profile}]
        path = os.path.join(self.dir, "settings.yaml")
        with open(path, "w") as f:
            yaml.safe_dump(settings, f)
        out = os.path.join(self.dir, "campaign.csv")
        p = ct.script("campaign.py", "--settings", path, "--workers", "2", "--shard-size", "3", "--out", out)
        self.assertIn(p.returncode, (0, 3), p.stderr)
        got = campaign.read_table(out)
        self.assertEqual(got.name.tolist(), ["draws"] * 4 + ["noisy"] * 3)
        self.assertEqual(got.settings.tolist(), [0] * 4 + [1] * 3)
        self.assertEqual(got.gates_dir.iloc[0], gates)
        self.assertEqual(got.file.iloc[0], os.path.join(gates, "gate_locations_0.yaml"), "real file, not a link")
        self.assertSameRaces(got[got.settings == 0],
                             ct.serial_races(os.path.join(self.dir, "a.csv"), "--gates-dir", gates))
        self.assertSameRaces(got[got.settings == 1],
                             ct.serial_races(os.path.join(self.dir, "b.csv"), "--seeds", "3,5,8", "--pixel-noise",
                                             "1", "--dropout", "0.1", "--profile", profile))
        self.assertIn("settings 1 (noisy): 3 races", p.stdout)


class RemoteScheduler(unittest.TestCase):
    """run_campaign(scheduler=...) on a dask-scheduler and a dask-worker started as on a cluster host
    (in /, so the workers cannot import scripts/campaign.py: its code travels with the tasks)."""

    def test_dask_worker_cluster(self):
        with socket.socket() as s:
            s.bind(("127.0.0.1", 0))
            port = s.getsockname()[1]
        address = f"tcp://127.0.0.1:{port}"
        procs = [subprocess.Popen(["/usr/bin/dask-scheduler", "--host", "127.0.0.1", "--port", str(port),
                                   "--no-dashboard"], cwd="/", env=ct.ENV, stdout=subprocess.DEVNULL,
                                  stderr=subprocess.DEVNULL)]
        try:
            procs.append(subprocess.Popen(["/usr/bin/dask-worker", address, "--nworkers", "2", "--nthreads", "1",
                                           "--no-dashboard"], cwd="/", env=ct.ENV, stdout=subprocess.DEVNULL,
                                          stderr=subprocess.DEVNULL))
            with tempfile.TemporaryDirectory(prefix="test_campaign_") as tmp, \
                    campaign.connect(address, timeout=30) as client:
                client.wait_for_workers(2, timeout=60)  # both, so that both get shards
                got = campaign.run_campaign([{"seeds": "0:5"}], client, shard_size=2, progress=False)
                RunnerEqualsSerial.assertSameRaces(self, got, ct.serial_races(os.path.join(tmp, "s.csv"),
                                                                              "--seeds", "0:5"))
            self.assertEqual(got.worker.nunique(), 2)
        finally:
            for p in reversed(procs):
                p.terminate()
                try:
                    p.wait(timeout=20)
                except subprocess.TimeoutExpired:
                    p.kill()
                    p.wait()


if __name__ == "__main__":
    ct.main(__name__)
