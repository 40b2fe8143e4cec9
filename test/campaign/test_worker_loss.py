#!/usr/bin/python3
"""A worker killed (SIGKILL) while it flies a shard loses no race: scripts/campaign.py re-runs the
shard elsewhere, the table has every race once, marks the re-run shard (attempts > 1) with the same
results as the serial batch_racer, and the summary says so.

    /usr/bin/python3 test/campaign/test_worker_loss.py [--junit FILE]
"""
import os
import signal
import subprocess
import tempfile
import time
import unittest

import psutil

import campaign_testing as ct
import campaign  # noqa: E402 (scripts/, put on sys.path by campaign_testing)

SEEDS = list(range(30))


def running_shard(campaign_pid, fresh=0.15):
    """A batch_racer of a worker of the campaign that has used less than `fresh` s of CPU (of the
    ~0.5 s of its 2 races: the kill lands well inside the shard), or None."""
    for p in psutil.Process(campaign_pid).children(recursive=True):
        try:
            if p.name() == "batch_racer" and sum(p.cpu_times()[:2]) < fresh:
                return p
        except psutil.NoSuchProcess:
            pass
    return None


class WorkerLoss(unittest.TestCase):
    def test_killed_worker_loses_no_race(self):
        with tempfile.TemporaryDirectory(prefix="test_worker_loss_") as tmp:
            out = os.path.join(tmp, "campaign.csv")
            proc = subprocess.Popen([ct.PY, os.path.join(ct.SCRIPTS, "campaign.py"), "--seeds", "0:29",
                                     "--workers", "2", "--shard-size", "2", "--out", out],
                                    stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=ct.ENV)
            try:
                racer, deadline = None, time.monotonic() + 60
                while racer is None and proc.poll() is None and time.monotonic() < deadline:
                    racer = running_shard(proc.pid)
                    time.sleep(0.02)
                self.assertIsNotNone(racer, "no shard seen running (campaign ended or never started)")
                cmd = racer.cmdline()
                worker = racer.parent()
                self.assertNotEqual(worker.pid, proc.pid, "batch_racer runs in a worker process")
                os.kill(worker.pid, signal.SIGKILL)  # the worker dies in the middle of this shard
                racer.kill()  # its orphaned batch_racer would only waste CPU
                stdout, stderr = proc.communicate(timeout=240)
            finally:
                if proc.poll() is None:
                    proc.kill()
                    proc.wait()
            self.assertIn(proc.returncode, (0, 3), stderr)
            got = campaign.read_table(out)
            lost = [int(s) for s in cmd[cmd.index("--seeds") + 1].split(",")]
            self.assertEqual(sorted(got.seed.tolist()), SEEDS, "every race once")
            rerun = got[got.seed.isin(lost)]
            self.assertTrue((rerun.attempts >= 2).all(), f"shard of seeds {lost} is not marked re-run:\n{rerun}")
            self.assertEqual(rerun.shard.nunique(), 1)
            self.assertTrue((got[~got.shard.isin(rerun.shard)].attempts == 1).all(), "only the lost shard re-ran")
            self.assertIn("re-run after a lost worker: 1 shard(s) (2 races), no race lost", stdout)
            want = ct.serial_races(os.path.join(tmp, "serial.csv"), "--seeds", ",".join(map(str, lost)))
            for col in ("outcome", "gates_passed", "gate_times", "score"):
                self.assertEqual(rerun[col].tolist(), want[col].tolist(), col)


if __name__ == "__main__":
    ct.main(__name__)
