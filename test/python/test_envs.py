#!/usr/bin/env python3
"""DroneRacing-v0 (run with .venv/bin/python3, which has Gymnasium): it passes gymnasium.utils.env_checker in each
observation option, is reproducible under a seed, the vectorised environment is N single environments to the
last bit (with next-step autoreset), the reward sums to the course's length on a completed lap and takes the
collision penalty, bad actions raise ValueError, and the built-in racer driving it flies batch_racer's lap.

  test_envs.py [--junit FILE]"""
import csv
import os
import subprocess
import sys
import tempfile
import unittest
import warnings

import gymnasium
import numpy as np
from gymnasium.utils.env_checker import check_env

sys.path.insert(0, os.path.join(os.path.dirname(os.path.dirname(os.path.realpath(__file__))), "campaign"))
from campaign_testing import BATCH_RACER, ENV, main  # noqa: E402

import drone_racing.envs as envs  # noqa: E402  (registers DroneRacing-v0)


def rollout(env, actions, seed):
    obs, _ = env.reset(seed=seed)
    out = [obs]
    for a in actions:
        obs, r, te, tr, _ = env.step(a)
        out.append(np.concatenate([obs, [r, te, tr]]))
        if te or tr:
            break
    return np.array(out[1:])


class Checker(unittest.TestCase):
    def test_env_checker(self):
        for options in ({}, {"pixels": True}, {"state": "ekf"}, {"gates": "nominal", "gates_ahead": 3}):
            env = gymnasium.make("DroneRacing-v0", **options)
            with warnings.catch_warnings(record=True) as w:
                warnings.simplefilter("always")
                check_env(env.unwrapped, skip_render_check=True)
            self.assertEqual([str(x.message) for x in w], [], options)
            obs, _ = env.reset(seed=0)
            self.assertEqual(obs.shape, env.observation_space.shape)
            self.assertTrue(env.observation_space.contains(obs))
        self.assertEqual(gymnasium.make("DroneRacing-v0", pixels=True).observation_space.shape, (18 + 24 + 24,))


class Reproducible(unittest.TestCase):
    def test_seeded(self):
        actions = np.random.default_rng(0).uniform(-0.3, 0.3, (400, 4)) + [0, 0, 0, -0.2]
        a = rollout(gymnasium.make("DroneRacing-v0", pixels=True), actions, seed=5)
        b = rollout(gymnasium.make("DroneRacing-v0", pixels=True), actions, seed=5)
        c = rollout(gymnasium.make("DroneRacing-v0", pixels=True), actions, seed=6)
        self.assertGreater(len(a), 100)
        np.testing.assert_array_equal(a, b)
        self.assertFalse(np.array_equal(a[:50], c[:50]))  # another draw of the gates
        self.assertTrue(np.any(a[:, 42:66] > 0))  # beacons were seen

    def test_vector_is_single_envs(self):
        n = 4
        rng = np.random.default_rng(1)
        actions = rng.uniform(-1, 1, (1200, n, 4)) * [0.5, 0.5, 0.5, 0.5] + [0, 0, 0, -0.1]
        vec = envs.DroneRacingVectorEnv(num_envs=n)
        obs, _ = vec.reset(seed=20)
        singles = [gymnasium.make("DroneRacing-v0") for _ in range(n)]
        for i, e in enumerate(singles):
            np.testing.assert_array_equal(e.reset(seed=20 + i)[0], obs[i])
        ended = np.zeros(n, bool)  # the last step ended the run
        after = np.zeros(n, bool)  # past the autoreset: a draw of the drone's own generator
        for a in actions:
            vobs, vr, vte, vtr, _ = vec.step(a)
            for i, e in enumerate(singles):
                if ended[i]:  # next-step autoreset: a new draw, reward 0, not done
                    self.assertEqual((vr[i], vte[i], vtr[i]), (0.0, False, False))
                    self.assertFalse(np.array_equal(vobs[i], obs_end[i]))
                    ended[i], after[i] = False, True
                elif not after[i]:
                    obs, r, te, tr, _ = e.step(a[i])
                    np.testing.assert_array_equal(vobs[i], obs)
                    self.assertEqual((vr[i], vte[i], vtr[i]), (r, te, tr))
            ended |= vte | vtr
            obs_end = vobs.copy()
        self.assertGreater(np.sum(after), 0)  # some ended (and were reset) within the 1200 steps (5 s)
        made = gymnasium.make_vec("DroneRacing-v0", num_envs=3, vectorization_mode="vector_entry_point")
        self.assertIsInstance(made.unwrapped, envs.DroneRacingVectorEnv)
        self.assertEqual(made.reset(seed=0)[0].shape, (3, 42))


class Reward(unittest.TestCase):
    def test_progress_sums_to_the_course_and_the_racer_flies_batch_racers_lap(self):
        with tempfile.TemporaryDirectory() as d:
            path = os.path.join(d, "t.csv")
            p = subprocess.run([BATCH_RACER, "--seeds", "0", "--csv", path, "--quiet"], capture_output=True,
                               text=True, env=ENV, timeout=600)
            self.assertEqual(p.returncode, 0, p.stderr)
            with open(path) as f:
                row = next(csv.DictReader(f))
        env = gymnasium.make("DroneRacing-v0", keep_frames=True)
        obs, info = env.reset(seed=0)
        policy = envs.RacerPolicy(env)
        total, steps = 0.0, 0
        while True:
            obs, r, te, tr, info = env.step(policy(obs, info))
            total += r
            steps += 1
            if te or tr:
                break
        self.assertTrue(te and not tr)
        self.assertEqual(info["outcome"], "completed")
        self.assertEqual(info["gates_passed"], 11)
        # The batch racer's lap and gate times, to a physics step or two: a normalised action gives a few of the racer's
        # commands within an ulp of theirs (an affine map onto [0, max thrust] cannot reach every thrust exactly;
        # core.Simulator, which takes rates and thrust themselves, is the bit-exact path: test_core.py).
        step = 1.0 / 960.0
        self.assertLessEqual(abs(info["lap_time"] - float(row["lap_time"])), 2.5 * step)
        report = envs.core.race_report(env.unwrapped._core.simulator(0), policy.racer)
        for got, want in zip(report["gate_times_text"].split(";"), row["gate_times"].split(";")):
            self.assertLessEqual(abs(float(got) - float(want)), 2.5 * step, (report["gate_times_text"], row["gate_times"]))
        course = env.unwrapped.course
        points = np.vstack([course.start_position, course.race_gates().mean(axis=1)])
        self.assertAlmostEqual(total, np.linalg.norm(np.diff(points, axis=0), axis=1).sum(), places=6)

    def test_collision_ends_with_the_penalty(self):
        env = gymnasium.make("DroneRacing-v0", collision_penalty=25.0)
        env.reset(seed=0)
        for _ in range(2000):
            obs, r, te, tr, info = env.step(np.array([1.0, 0.0, 0.0, 0.0]))  # full roll rate: into the ground
            if te or tr:
                break
        self.assertTrue(te)
        self.assertEqual(info["outcome"], "collision")
        self.assertLess(r, -20.0)


class BadActions(unittest.TestCase):
    def test_value_errors(self):
        env = gymnasium.make("DroneRacing-v0")
        env.reset(seed=0)
        for a in ([np.nan, 0, 0, 0], [0, 0, 0], np.zeros((2, 4)), [0, 0, np.inf, 0], "fast", None):
            with self.assertRaises(ValueError, msg=repr(a)):
                env.step(a)
        env.step(np.zeros(4))  # still usable
        vec = envs.DroneRacingVectorEnv(num_envs=3)
        vec.reset(seed=0)
        for a in (np.zeros((2, 4)), np.zeros(4), np.full((3, 4), np.nan)):
            with self.assertRaises(ValueError, msg=repr(a)):
                vec.step(a)
        with self.assertRaises(ValueError) as e:
            gymnasium.make("DroneRacing-v0", course="/no/such/course.yaml")
        self.assertIn("/no/such/course.yaml", str(e.exception))
        with self.assertRaises(ValueError):
            gymnasium.make("DroneRacing-v0", state="vio")
        with self.assertRaises(ValueError):
            env.reset(options={"speed": 3})


if __name__ == "__main__":
    main(__name__)
