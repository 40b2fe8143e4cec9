#!/usr/bin/env python3
"""rostest: AlphaPilot seed 0 through the ROS node graph (scripts/race_launch.py, its own master) with the default
profile's drag set 30 % low (0.07 against the vehicle's 0.1): the long horizon planner plans with the drag its IMU
measures (it logs 0.1000), the race completes with every gate, and it is the batch racer's race with that profile
(outcome, every gate time, lap)."""
import os
import subprocess
import sys
import tempfile
import unittest

import rospkg
import rospy
import rostest
import yaml

from race_matches_batch_check import assert_same_race, batch_race

PKG = rospkg.RosPack().get_path("drone_racing")
SEED = 0


def low_drag_profile(path):
    """generalist.yaml with limits.drag_coefficient 0.07."""
    with open(os.path.join(PKG, "config", "profiles", "generalist.yaml")) as f:
        lines = f.read().splitlines()
    out = ["  drag_coefficient: 0.07" if l.startswith("  drag_coefficient:") else l for l in lines]
    assert out != lines, "generalist.yaml has no limits.drag_coefficient line"
    with open(path, "w") as f:
        f.write("\n".join(out) + "\n")


class DragEstimate(unittest.TestCase):
    def test_the_planner_takes_the_measured_drag_and_flies_the_batch_race(self):
        env = dict(os.environ, PATH="/usr/bin:" + os.environ.get("PATH", ""))
        env.pop("ROS_MASTER_URI", None)  # race_launch.py starts its own master
        with tempfile.TemporaryDirectory() as d:
            profile, results = os.path.join(d, "drag_low.yaml"), os.path.join(d, "results.yaml")
            low_drag_profile(profile)
            p = subprocess.run(["/usr/bin/python3", os.path.join(PKG, "scripts", "race_launch.py"), "drone_racing",
                                "race.launch", "seed:=%d" % SEED, "profile:=" + profile, "results:=" + results],
                               capture_output=True, text=True, env=env, timeout=300)
            log = p.stdout + p.stderr
            self.assertTrue(os.path.exists(results), "the ROS race wrote no results (exit %d): %s" %
                            (p.returncode, log[-2000:]))
            self.assertIn("plans with the drag estimated in flight, 0.1000 1/m (configured 0.0700)", log)
            with open(results) as f:
                ros = yaml.safe_load(f)
            assert_same_race(self, ros, batch_race(SEED, extra=["--profile", profile]))
            self.assertEqual(ros["outcome"], "completed")
            self.assertEqual(int(ros["gates_passed"]), 11)
            self.assertEqual(p.returncode, 0, "a node ended with an error: %s" % log[-2000:])


if __name__ == "__main__":
    rospy.init_node("race_drag_estimate_check")
    rostest.rosrun("drone_racing", "race_drag_estimate_check", DragEstimate, sys.argv)
