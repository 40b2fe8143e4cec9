#!/usr/bin/env python3
"""rostest: one generated track of each family (config/courses/generated/, scripts/generate_tracks.py, train
seeds) flown through the ROS node graph, lockstep, each in its own launch (scripts/race_launch.py, its own
master, as scripts/race.sh runs a race): each completes with every gate and is the batch racer's race on the
same track and draw (outcome, every gate time, lap)."""
import glob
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
SEED = 1


class GeneratedTracks(unittest.TestCase):
    def test_each_family_in_ros_is_the_batch_race(self):
        tracks = sorted(glob.glob(os.path.join(PKG, "config", "courses", "generated", "*.yaml")))
        self.assertGreaterEqual(len(tracks), 9)
        env = dict(os.environ, PATH="/usr/bin:" + os.environ.get("PATH", ""))
        env.pop("ROS_MASTER_URI", None)  # race_launch.py starts its own master
        for track in tracks:
            name = os.path.splitext(os.path.basename(track))[0]
            with self.subTest(track=name), tempfile.TemporaryDirectory() as d:
                results = os.path.join(d, "results.yaml")
                p = subprocess.run(["/usr/bin/python3", os.path.join(PKG, "scripts", "race_launch.py"), "drone_racing",
                                    "race.launch", "course:=" + track, "seed:=%d" % SEED, "results:=" + results],
                                   capture_output=True, text=True, env=env, timeout=300)
                self.assertTrue(os.path.exists(results), "%s: the ROS race wrote no results (exit %d): %s" %
                                (name, p.returncode, p.stdout[-2000:] + p.stderr[-2000:]))
                with open(results) as f:
                    ros = yaml.safe_load(f)
                print("%s:" % name, end=" ")
                assert_same_race(self, ros, batch_race(SEED, extra=["--course", track]))
                self.assertEqual(ros["outcome"], "completed", name)
                self.assertEqual(int(ros["laps_completed"]), int(ros["laps"]), name)
                self.assertEqual(p.returncode, 0, "%s: a node ended with an error: %s" % (name, p.stderr[-2000:]))


if __name__ == "__main__":
    rospy.init_node("race_generated_tracks_check")
    rostest.rosrun("drone_racing", "race_generated_tracks_check", GeneratedTracks, sys.argv)
