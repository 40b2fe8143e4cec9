#!/usr/bin/env python3
"""drone_racing.core from Debian's python3 after the workspace is sourced: race() is batch_racer's race (every CSV
field of --seeds 0:9, and the EKF and VIO races), the Python loop of core.Simulator + core.Racer flies the batch
racer's trajectory to the last bit, the same commands give the same trajectory, the sensors arrive at their
rates, the track generator's families load, and bad input raises ValueError (ConfigError naming the file).

  test_core.py [--junit FILE]"""
import csv
import os
import subprocess
import sys
import tempfile
import unittest

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.dirname(os.path.realpath(__file__))), "campaign"))
from campaign_testing import BATCH_RACER, ENV, ROOT, main  # noqa: E402

from drone_racing import core, courses, racing  # noqa: E402

# CSV columns of batch_racer and the format it writes each number with.
FIELDS = {"outcome": "s", "gates_passed": "d", "gates_total": "d", "all_gates": "d", "lap_time": "%.6f",
          "score": "%.6f", "max_speed": "%.4f", "mean_speed": "%.4f", "collision_with": "s", "end_time": "%.6f",
          "max_gate_error": "%.4f", "failure": "s", "failure_gate": "s", "failure_role": "s", "failure_side": "s",
          "failure_speed": "%.3f", "failure_tracking_error": "%.3f", "failure_gate_error": "%.3f",
          "failure_gate_seen": "d", "noise_seed": "d"}


def batch_rows(*args):
    with tempfile.TemporaryDirectory() as d:
        path = os.path.join(d, "t.csv")
        p = subprocess.run([BATCH_RACER, *args, "--jobs", "1", "--csv", path, "--quiet"], capture_output=True,
                           text=True, env=ENV, timeout=900)
        assert p.returncode in (0, 3), p.stderr
        with open(path) as f:
            return list(csv.DictReader(f))


def as_csv(report):
    out = {}
    for k, f in FIELDS.items():
        v = report[k]
        out[k] = str(v) if f == "s" else str(int(v)) if f == "d" else "nan" if v != v else f % v
    out["gate_times"] = report["gate_times_text"]
    return out


def python_race(seed, estimator="pose_differencing", max_time=0.0):
    """The race flown step by step in Python; returns the simulator, the frames' trajectory and the commands."""
    course = courses.load()
    sim = core.Simulator(course, max_time=max_time)
    frame = sim.reset(seed=seed)
    racer = core.Racer(sim.course, estimator=estimator, noise_seed=sim.noise_seed)
    traj, commands = [], []
    while not frame.finished:
        rates, thrust = racer.act(frame)
        commands.append((rates, thrust))
        frame = sim.step(rates, thrust)
        traj.append(frame.trajectory)
    racer.observe(frame)
    return sim, racer, np.concatenate(traj), commands


class Race(unittest.TestCase):
    def test_race_is_batch_racers_seeds_0_to_9(self):
        rows = batch_rows("--seeds", "0:9")
        self.assertEqual(len(rows), 10)
        for seed, row in enumerate(rows):
            got = as_csv(racing.race(seed=seed))
            want = {k: row[k] for k in got}
            self.assertEqual(got, want, f"seed {seed}")
        self.assertTrue(all(r["outcome"] == "completed" for r in rows))  # the races really flew the course

    def test_ekf_and_vio_races_are_batch_racers(self):
        for estimator in ("ekf", "vio"):
            row = batch_rows("--seeds", "2", "--estimator", estimator, "--max-time", "8")[0]
            got = as_csv(racing.race(seed=2, estimator=estimator, max_time=8.0))
            self.assertEqual(got, {k: row[k] for k in got}, estimator)
            self.assertGreater(int(row["gates_passed"]), 2)

    def test_official_draw_file(self):
        draws = os.path.join(os.environ.get("DR_ALPHAPILOT_DATA", os.path.join(ROOT, "..", "shared", "alphapilot")),
                             "official_draws", "regenerated_2019-03-16")
        files = sorted(f for f in os.listdir(draws) if f.startswith("gate_locations"))
        row = batch_rows("--gates-dir", draws)[0]
        got = as_csv(racing.race(gates=os.path.join(draws, files[0])))
        self.assertEqual(got, {k: row[k] for k in got})


class Trajectory(unittest.TestCase):
    def test_python_loop_is_the_batch_race_to_the_last_bit(self):
        course = courses.load()
        course.perturb(3)
        batch = core.batch_race(course, noise_seed=4, max_time=6.0, record=True)
        sim, racer, traj, _ = python_race(3, max_time=6.0)
        self.assertGreater(len(batch["log"]), 300)
        index = {t: i for i, t in enumerate(traj[:, 0])}
        for t, *pv in batch["log"]:  # t, position, velocity at each beacon frame of the batch race
            self.assertIn(t, index)
            np.testing.assert_array_equal(traj[index[t], 1:], np.array(pv))
        np.testing.assert_array_equal(core.race_report(sim, racer)["gate_times"], batch["gate_times"])
        self.assertGreaterEqual(sim.frame.gates_passed, 2)

    def test_same_commands_same_trajectory(self):
        sim, _, traj, commands = python_race(5, max_time=4.0)
        replay = core.Simulator(courses.load(), max_time=4.0)
        replay.reset(seed=5)
        again = np.concatenate([replay.step(r, th).trajectory for r, th in commands])
        np.testing.assert_array_equal(again, traj)
        self.assertGreater(np.linalg.norm(traj[-1, 1:4] - traj[0, 1:4]), 10.0)  # it flew, 4 s into the race
        other = core.Simulator(courses.load(), max_time=4.0)
        other.reset(seed=5, noise_seed=99)  # other noise: another trajectory
        moved = np.concatenate([other.step(r, th).trajectory for r, th in commands])
        self.assertFalse(np.array_equal(moved, traj))


class Sensors(unittest.TestCase):
    def test_rates_and_types(self):
        sim = core.Simulator(courses.load())
        frame = sim.reset(seed=0)
        racer = core.Racer(sim.course)
        frames = []
        for _ in range(240):  # one second
            frame = sim.step(*racer.act(frame))
            frames.append(frame)
        self.assertTrue(all(f.steps == 4 for f in frames))
        imu = np.concatenate([f.imu for f in frames])
        self.assertGreater(len(imu), 800)  # 960 Hz once armed (about 0.1 s in)
        np.testing.assert_allclose(np.diff(imu[:, 0]), 1 / 960, rtol=1e-6)
        self.assertTrue(5.0 < np.median(np.linalg.norm(imu[:, 1:4], axis=1)) < 40.0)  # specific force: thrust / mass
        beacons = [f.markers for f in frames if f.markers is not None]
        self.assertIn(len(beacons), (59, 60))  # 60 Hz, each arriving the camera latency after its render
        self.assertTrue(any(len(b["ids"]) >= 4 for b in beacons))
        self.assertEqual(beacons[-1]["pixels"].dtype, np.float32)
        ranges = [f.range for f in frames if f.range is not None]
        self.assertEqual(len(ranges), 60)
        self.assertTrue(0.0 < ranges[-1] < 20.0)
        self.assertEqual(frames[-1].gates_passed, 0)
        self.assertTrue(np.isnan(frames[-1].lap_time))
        self.assertEqual(frames[-1].outcome, "running")


class Courses(unittest.TestCase):
    def test_generated_track_is_the_generators_file(self):
        with tempfile.TemporaryDirectory() as d:
            p = subprocess.run(["/usr/bin/python3", os.path.join(ROOT, "scripts", "generate_tracks.py"), "--family",
                                "split_s", "--seeds", "7", "--out", d], capture_output=True, text=True, env=ENV)
            self.assertEqual(p.returncode, 0, p.stderr)
            from_file = core.Course.load(os.path.join(d, "split_s_0007.yaml"))
        made = courses.generate("split_s", 7)
        self.assertEqual(made.name, "split_s_0007")
        np.testing.assert_array_equal(made.race_gates(), from_file.race_gates())
        self.assertIn("slalom", courses.families())
        with self.assertRaises(ValueError):
            courses.generate("spiral", 1)

    def test_perturbation_is_seeded(self):
        a, b = courses.load(), courses.load()
        a.perturb(11)
        b.perturb(11)
        np.testing.assert_array_equal(a.race_gates(), b.race_gates())
        b.perturb(12)
        self.assertFalse(np.array_equal(a.race_gates(), b.race_gates()))
        self.assertLess(np.abs(a.race_gates() - a.race_gates(nominal=True)).max(), 5.0)


class BadInput(unittest.TestCase):
    def test_clear_exceptions(self):
        with self.assertRaises(core.ConfigError) as e:
            core.Course.load("/no/such/course.yaml")
        self.assertIn("/no/such/course.yaml", str(e.exception))
        self.assertTrue(issubclass(core.ConfigError, ValueError))
        with tempfile.NamedTemporaryFile("w", suffix=".yaml") as f:
            f.write("course:\n  name: x\n  laps: 0\n")
            f.flush()
            with self.assertRaises(ValueError) as e:
                core.Course.load(f.name)
            self.assertIn(f.name, str(e.exception))
        sim = core.Simulator(courses.load())
        sim.reset(seed=0)
        for rates, thrust in (([np.nan, 0, 0], 10.0), ([0, 0], 10.0), ([[0, 0, 0]] * 2, 10.0), ("abc", 10.0),
                              ([0, 0, 0], -1.0), ([0, 0, 0], float("inf"))):
            with self.assertRaises(ValueError, msg=repr((rates, thrust))):
                sim.step(rates, thrust)
        self.assertEqual(sim.step([0, 0, 0], 10.0).steps, 4)  # still usable
        with self.assertRaises(ValueError):
            core.Racer(sim.course, controller="pid")
        with self.assertRaises(ValueError):
            sim.reset(seed=-1)
        with self.assertRaises(ValueError):
            core.Racer(sim.course).act(sim.step([0, 0, 0], 10.0))  # a racer starts on a run's first frame
        racer = core.Racer(sim.course)
        racer.act(sim.reset(seed=0))
        racer.act(sim.step([0, 0, 0], 10.0))
        with self.assertRaises(ValueError):
            racer.act(sim.reset(seed=0))  # a new run needs a new racer


if __name__ == "__main__":
    main(__name__)
