#!/usr/bin/env python3
"""rostest: record:=true in lockstep gives a complete bag. A race (the default one, ended at
~max_sim_time) is recorded by race_recorder; the bag must hold every message the simulator published
on each recorded topic (its count in results.yaml `published:`), a /clock and a /tf for every simulator
step with no gap, one command and one reference for every control period, and an estimator odometry
for every ground-truth sample."""
import os
import subprocess
import sys
import tempfile
import unittest

import rosbag
import rospkg
import rospy
import rostest
import yaml

ROOT = rospkg.RosPack().get_path("drone_racing")
DT = 1.0 / 960.0
PERIOD = 4 * DT


class Bag(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        tmp = tempfile.mkdtemp(prefix="dr_bag_")
        cls.bag_path, results = os.path.join(tmp, "race.bag"), os.path.join(tmp, "results.yaml")
        env = {k: v for k, v in os.environ.items() if k != "ROS_MASTER_URI"}
        p = subprocess.run(["/usr/bin/python3", os.path.join(ROOT, "scripts", "race_launch.py"), "drone_racing",
                            "race.launch", "record:=true", "bag:=" + cls.bag_path, "results:=" + results,
                            "max_sim_time:=%s" % rospy.get_param("~max_sim_time", 8.0)],
                           capture_output=True, text=True, timeout=600, env=env)
        cls.console = p.stdout + p.stderr
        with open(results) as f:
            cls.results = yaml.safe_load(f)
        cls.stamps = {}
        with rosbag.Bag(cls.bag_path) as bag:
            for topic, msg, t in bag.read_messages():
                s = msg.clock.to_sec() if topic == "/clock" else (
                    msg.transforms[0].header.stamp.to_sec() if topic.startswith("/tf") else
                    msg.header.stamp.to_sec() if hasattr(msg, "header") else t.to_sec())
                cls.stamps.setdefault(topic, []).append(s)

    def test_every_published_message_is_in_the_bag(self):
        published = self.results["published"]
        recorded = ["/clock", "/tf", "/uav/ground_truth/odometry", "/uav/sensors/imu", "/uav/camera/left/ir_beacons",
                    "/drone_racing/race_status"]
        for topic in recorded:
            self.assertGreater(published[topic], 0, topic)
            self.assertEqual(len(self.stamps.get(topic, [])), published[topic], "%s: bag vs published" % topic)

    def test_no_gap_in_clock_and_tf(self):
        sim_time = self.results["sim_time"] if "sim_time" in self.results else None
        for topic in ("/clock", "/tf", "/uav/ground_truth/odometry"):
            s = self.stamps[topic]
            self.assertAlmostEqual(s[0], 0.0, delta=1e-9, msg=topic)
            steps = [b - a for a, b in zip(s, s[1:])]
            self.assertLess(max(steps), 1.5 * DT, "%s: a gap of %.4f s" % (topic, max(steps)))
            self.assertGreater(min(steps), 0.5 * DT, "%s: a repeat" % topic)
            self.assertGreater(s[-1], 5.0, topic)
            if sim_time:
                self.assertAlmostEqual(s[-1], sim_time, delta=DT)

    def test_one_command_and_reference_per_control_period(self):
        end = self.stamps["/clock"][-1]
        periods = {round(k * PERIOD, 6) for k in range(int(end / PERIOD + 1e-9) + 1)}
        for topic in ("/uav/input/rateThrust", "/drone_racing/reference"):
            got = {round(t, 6) for t in self.stamps[topic]}
            missing = sorted(periods - got)
            self.assertEqual(missing, [], "%s: no message for %d periods, first %s" % (topic, len(missing), missing[:5]))
            self.assertGreaterEqual(len(self.stamps[topic]), len(periods))

    def test_odometry_for_every_truth_sample(self):
        truth = {round(t, 6) for t in self.stamps["/uav/ground_truth/odometry"]}
        odom = {round(t, 6) for t in self.stamps["/drone_racing/odometry"]}
        missing = sorted(truth - odom)
        self.assertEqual(missing, [], "odometry missing at %d truth samples, first %s" % (len(missing), missing[:5]))


if __name__ == "__main__":
    rospy.init_node("bag_check")
    rostest.rosrun("drone_racing", "bag_check", Bag, sys.argv)
