#!/usr/bin/env python3
"""rostest: a lockstep ROS race is the batch racer's race. Waits for the ROS race's results.yaml, flies
the same seed with batch_racer (same configuration files, same noise seed), and compares the outcome,
every gate time and the lap time: equal to the control period (in practice: equal)."""
import csv
import os
import subprocess
import sys
import tempfile
import time
import unittest

import rospkg
import rospy
import rostest
import yaml
from drone_racing.msg import RaceStatus
from rosgraph_msgs.msg import Log
from std_msgs.msg import Empty
from tf2_msgs.msg import TFMessage

sys.path.insert(0, os.path.join(rospkg.RosPack().get_path("drone_racing"), "scripts"))
from race_launch import prefix_file  # noqa: E402

CONTROL_PERIOD = 4.0 / 960.0


def batch_racer():
    """The batch_racer of the first catkin prefix that has one (devel or install space)."""
    exe = prefix_file("lib/drone_racing/batch_racer")
    if exe is None:
        raise RuntimeError("no lib/drone_racing/batch_racer under CMAKE_PREFIX_PATH")
    return exe


def batch_race(seed, controller="geometric", extra=()):
    """batch_racer's table row of one race (same configuration files, same noise seed as the ROS race's)."""
    with tempfile.TemporaryDirectory() as d:
        table = os.path.join(d, "batch.csv")
        subprocess.run([batch_racer(), "--seeds", "%d:%d" % (seed, seed), "--controller", controller, "--csv", table,
                        "--quiet"] + list(extra), check=True, stdout=subprocess.DEVNULL)
        with open(table) as f:
            return next(csv.DictReader(f))


def assert_same_race(test, ros, batch):
    """The ROS race's results.yaml (a dict) and the batch race's row: same outcome, gates, gate times and lap."""
    print("ROS: %s lap %s; batch: %s lap %s" % (ros["outcome"], ros.get("lap_time"), batch["outcome"],
                                                batch["lap_time"]))
    test.assertEqual(ros["outcome"], batch["outcome"])
    test.assertEqual(int(ros["gates_passed"]), int(batch["gates_passed"]))
    batch_times = [float(x) for x in batch["gate_times"].split(";") if x]
    ros_times = [float(ros["Gate%d" % i]["Time"]) for i in range(len(batch_times))]
    for i, (a, b) in enumerate(zip(ros_times, batch_times)):
        test.assertLess(abs(a - b), CONTROL_PERIOD, "gate %d: ROS %.6f s, batch %.6f s" % (i, a, b))
    if ros["outcome"] == "completed":
        test.assertLess(abs(float(ros["lap_time"]) - float(batch["lap_time"])), CONTROL_PERIOD)


class TfWatch:
    """The drone's tf (world -> uav/imu) as a referee polling tf sees it: latest stamp and position."""

    def __init__(self):
        self.stamp, self.p = -1.0, None
        self.finish, self.p_finish = None, None  # the finish (race_status finished) and the drone there
        self.sub = rospy.Subscriber("/tf", TFMessage, self.on_tf, queue_size=1000)
        self.status = rospy.Subscriber("/drone_racing/race_status", RaceStatus, self.on_status, queue_size=100)
        self.collisions, self.errors = [], []  # after the finish: /uav/collision, ERROR lines on /rosout
        self.hit = rospy.Subscriber("/uav/collision", Empty, lambda m: self.collisions.append(self.stamp), queue_size=10)
        self.log = rospy.Subscriber("/rosout_agg", Log, self.on_log, queue_size=1000)

    def on_log(self, m):
        if self.finish is not None and m.level >= Log.ERROR:
            self.errors.append("%s: %s" % (m.name, m.msg))

    def on_status(self, m):
        if m.finished and self.finish is None:
            self.finish, self.p_finish = m.header.stamp.to_sec(), self.p

    def on_tf(self, m):
        for t in m.transforms:
            if t.child_frame_id == "uav/imu" and t.header.stamp.to_sec() > self.stamp:
                self.stamp = t.header.stamp.to_sec()
                self.p = (t.transform.translation.x, t.transform.translation.y, t.transform.translation.z)


class RaceMatchesBatch(unittest.TestCase):
    def test_same_race(self):
        tf = TfWatch() if rospy.get_param("~linger", 0.0) > 0 else None
        results = rospy.get_param("~results")
        seed = int(rospy.get_param("~seed"))
        controller = rospy.get_param("~controller", "geometric")
        extra = []  # the course and profile of the ROS race, if not the defaults
        for key in ("course", "profile", "estimator"):
            if rospy.get_param("~" + key, ""):
                extra += ["--" + key, rospy.get_param("~" + key)]
        start = time.time()
        while not rospy.is_shutdown() and time.time() - start < 600 and not os.path.exists(results):
            time.sleep(0.2)
        time.sleep(0.5)
        self.assertTrue(os.path.exists(results), "the ROS race wrote no %s" % results)
        with open(results) as f:
            ros = yaml.safe_load(f)
        batch = batch_race(seed, controller, extra)
        assert_same_race(self, ros, batch)
        if rospy.get_param("~expect_completed", False):  # every gate, every lap
            self.assertEqual(ros["outcome"], "completed")
            self.assertEqual(int(ros["gates_passed"]), int(batch["gates_total"]))
            self.assertEqual(int(ros["laps_completed"]), int(ros["laps"]))
        slower = rospy.get_param("~slower_profile", "")
        if slower:  # the profile under test is faster on this seed than this one (its own mechanism ran; the races
            # are repeatable bit for bit, so five control periods are a margin)
            other = batch_race(seed, controller, ["--profile", slower])
            print("lap %s against %s with %s" % (ros.get("lap_time"), other["lap_time"], slower))
            self.assertLess(float(ros["lap_time"]), float(other["lap_time"]) - 0.02)
        if tf:  # the bridge keeps the world going after the finish (~linger): tf goes on, the drone moves
            linger = float(rospy.get_param("~linger"))
            deadline = time.time() + 10.0
            while time.time() < deadline and (tf.finish is None or tf.stamp < tf.finish + linger - 0.01):
                time.sleep(0.05)
            self.assertIsNotNone(tf.finish, "no finished race_status")
            self.assertIsNotNone(tf.p_finish, "no tf of uav/imu before the finish")
            moved = sum((a - b) ** 2 for a, b in zip(tf.p, tf.p_finish)) ** 0.5
            print("tf after the finish: %.3f s -> %.3f s of sim time, the drone moved %.2f m" %
                  (tf.finish, tf.stamp, moved))
            self.assertGreaterEqual(tf.stamp, tf.finish + linger - 0.01, "tf stopped at the finish")
            self.assertGreater(moved, 0.1, "the drone does not move in the tf after the finish")  # it brakes from ~3 m/s
            if rospy.get_param("~clean_after_finish", False):  # it brakes and hovers: nothing hit, no fail-safe
                time.sleep(1.0)
                self.assertEqual(tf.collisions, [], "a collision after the finish")
                self.assertEqual(tf.errors, [], "ERROR after the finish")
        # With a forger on the command topic (race_forged_commands.test): its commands were dropped.
        self.assertGreaterEqual(int(ros["commands"].get("foreign", 0)), int(rospy.get_param("~min_foreign_commands", 0)))


if __name__ == "__main__":
    rospy.init_node("race_matches_batch_check")
    rostest.rosrun("drone_racing", "race_matches_batch_check", RaceMatchesBatch, sys.argv)
