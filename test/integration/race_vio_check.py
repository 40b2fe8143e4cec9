#!/usr/bin/env python3
"""rostest of estimator:=vio through the ROS nodes: while the race runs, no racing node subscribes to
ground truth (/uav/ground_truth/*, tf) or to the pose sensor, and the estimator takes the beacons and the
rangefinder; /diagnostics says the filter has not diverged; the race completes every gate in order, and
it is the batch racer's VIO race of the same seed: every gate time equal to the control period."""
import csv
import os
import subprocess
import sys
import tempfile
import time
import unittest

import rosgraph
import rospkg
import rospy
import rostest
import yaml
from diagnostic_msgs.msg import DiagnosticArray

sys.path.insert(0, os.path.join(rospkg.RosPack().get_path("drone_racing"), "scripts"))
from race_launch import prefix_file  # noqa: E402

RACING = ["/state_estimator", "/gate_perception", "/long_horizon_planner", "/short_horizon_planner", "/controller"]
FORBIDDEN = ["/uav/ground_truth/odometry", "/uav/sensors/pose", "/tf", "/tf_static"]
CONTROL_PERIOD = 4.0 / 960.0


class VioRace(unittest.TestCase):
    def test_race_without_ground_truth(self):
        results = rospy.get_param("~results")
        seed = int(rospy.get_param("~seed"))
        diag = {}

        def on_diag(m):
            for s in m.status:
                if s.name == "state_estimator: odometry":
                    diag.update({kv.key: kv.value for kv in s.values})

        rospy.Subscriber("/diagnostics", DiagnosticArray, on_diag)
        master = rosgraph.Master("/race_vio_check")
        subs = {}
        start = time.time()
        while not rospy.is_shutdown() and time.time() - start < 600 and not os.path.exists(results):
            _, sub, _ = master.getSystemState()
            for topic, nodes in sub:
                for n in nodes:
                    subs.setdefault(n, set()).add(topic)
            time.sleep(0.5)
        time.sleep(0.5)
        for node in RACING:
            self.assertIn(node, subs, "racing node %s never seen on the master" % node)
            bad = sorted(subs[node] & set(FORBIDDEN + [t for t in subs[node] if t.startswith("/uav/ground_truth")]))
            self.assertEqual(bad, [], "%s subscribes to %s in estimator mode vio" % (node, bad))
        for t in ["/uav/sensors/imu", "/uav/camera/left/ir_beacons", "/uav/sensors/downward_laser_rangefinder"]:
            self.assertIn(t, subs["/state_estimator"])
        self.assertIn("/drone_racing/vio/gates", subs["/gate_perception"])
        self.assertNotIn("/uav/camera/left/ir_beacons", subs["/gate_perception"])
        self.assertEqual(diag.get("vio diverged"), "no", "diagnostics: %s" % diag)
        used = int(diag["vio markers used / rejected / ignored"].split("/")[0])
        self.assertGreater(used, 1000, "the filter used few markers: %s" % diag)

        self.assertTrue(os.path.exists(results), "the ROS race wrote no %s" % results)
        with open(results) as f:
            ros = yaml.safe_load(f)
        self.assertEqual(ros["outcome"], "completed")
        n = int(ros["gates_passed"])
        times = [float(ros["Gate%d" % i]["Time"]) for i in range(n)]
        self.assertEqual(n, 11)  # the AlphaPilot final course
        self.assertEqual(times, sorted(times))
        exe = prefix_file("lib/drone_racing/batch_racer")
        with tempfile.TemporaryDirectory() as d:
            table = os.path.join(d, "batch.csv")
            subprocess.run([exe, "--seeds", "%d:%d" % (seed, seed), "--estimator", "vio", "--csv", table, "--quiet"],
                           check=True, stdout=subprocess.DEVNULL)
            with open(table) as f:
                batch = next(csv.DictReader(f))
        print("ROS vio: %s lap %s; batch vio: %s lap %s" % (ros["outcome"], ros["lap_time"], batch["outcome"],
                                                            batch["lap_time"]))
        self.assertEqual(batch["outcome"], "completed")
        self.assertEqual(int(batch["gates_passed"]), n)
        batch_times = [float(x) for x in batch["gate_times"].split(";") if x]
        self.assertEqual(len(batch_times), n)
        for i, (a, b) in enumerate(zip(times, batch_times)):
            self.assertLessEqual(abs(a - b), CONTROL_PERIOD + 1e-6, "gate %d: ROS %.4f s, batch %.4f s" % (i, a, b))
        self.assertLessEqual(abs(float(ros["lap_time"]) - float(batch["lap_time"])), CONTROL_PERIOD + 1e-6)


if __name__ == "__main__":
    rospy.init_node("race_vio_check")
    rostest.rosrun("drone_racing", "race_vio_check", VioRace, sys.argv)
