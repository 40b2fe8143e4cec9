#!/usr/bin/env python3
"""rostest: nodes refuse to start on bad input and say why. The master holds a course whose
Gate10 nominal_location is malformed; each node is started as a subprocess and must exit 1
with a message naming the parameter (or the file and key of a bad config)."""
import os
import subprocess
import sys
import tempfile
import unittest

import rospkg
import rospy
import rostest

ROOT = rospkg.RosPack().get_path("drone_racing")
sys.path.insert(0, os.path.join(ROOT, "scripts"))
from race_launch import prefix_file  # noqa: E402


START_POSE = "/uav/flightgoggles_uav_dynamics/init_pose"


def run(node, *args, timeout=60):
    try:
        p = subprocess.run([prefix_file("lib/drone_racing/" + node)] + list(args), capture_output=True, text=True,
                           timeout=timeout)
    except subprocess.TimeoutExpired as e:
        out = e.stdout.decode() if isinstance(e.stdout, bytes) else (e.stdout or "")
        err = e.stderr.decode() if isinstance(e.stderr, bytes) else (e.stderr or "")
        return None, out + err
    return p.returncode, p.stdout + p.stderr


def estimator(mode, timeout=60):
    return run("state_estimator_node", "_mode:=" + mode, "_config:=%s/config/estimator.yaml" % ROOT,
               "_vehicle:=%s/config/vehicle/flightgoggles.yaml" % ROOT, timeout=timeout)


class BadInput(unittest.TestCase):
    def test_malformed_gate_param_stops_the_planner(self):
        code, out = run("long_horizon_planner_node", "_profile:=%s/config/profiles/thesis_normal.yaml" % ROOT)
        self.assertEqual(code, 1, out)
        self.assertIn("/uav/Gate10/nominal_location", out)

    def test_malformed_gate_param_stops_perception(self):
        code, out = run("gate_perception_node", "_config:=%s/config/perception.yaml" % ROOT,
                        "_vehicle:=%s/config/vehicle/flightgoggles.yaml" % ROOT)
        self.assertEqual(code, 1, out)
        self.assertIn("/uav/Gate10/nominal_location", out)

    def test_out_of_range_gain_stops_the_controller(self):
        with open("%s/config/controller.yaml" % ROOT) as f:
            text = f.read().replace("kp: [20.0, 20.0, 20.0]", "kp: [20.0, -3.0, 20.0]", 1)  # small_angle section
        bad = tempfile.NamedTemporaryFile("w", suffix="_controller.yaml", delete=False)
        bad.write(text)
        bad.close()
        code, out = run("controller_node", "_controller:=small_angle", "_config:=" + bad.name,
                        "_vehicle:=%s/config/vehicle/flightgoggles.yaml" % ROOT)
        self.assertEqual(code, 1, out)
        self.assertIn(bad.name, out)
        self.assertIn("kp", out)

    def test_malformed_start_pose_stops_the_estimators(self):
        # EKF and VIO start at the simulator's start pose: a pose of 6 numbers, or a zero quaternion, refuses.
        for pose in ([0.0, 0.0, 1.0, 0.0, 0.0, 1.0], [0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0]):
            rospy.set_param(START_POSE, pose)
            for mode in ("ekf", "vio"):
                if mode == "vio":  # VIO reads the whole gate map: a valid one, so that the pose is what refuses
                    rospy.set_param("/uav/Gate10/nominal_location", [[18.15, 3.63, 7.23], [16.35, 3.63, 7.23],
                                                                     [18.15, 3.63, 5.38], [16.35, 3.63, 5.38]])
                code, out = estimator(mode)
                rospy.set_param("/uav/Gate10/nominal_location", [[18.15, 3.63, 7.23], [16.35, 3.63]])
                self.assertEqual(code, 1, "%s %s:\n%s" % (mode, pose, out))
                self.assertIn(START_POSE, out, mode)
        rospy.delete_param(START_POSE)

    def test_missing_start_pose_ekf_starts_at_its_first_pose(self):
        # A pose source without the simulator's rosparams (motion capture): the EKF waits for the start pose,
        # warns and runs on (no exit) from its first pose.
        if rospy.has_param(START_POSE):
            rospy.delete_param(START_POSE)
        code, out = estimator("ekf", timeout=45)
        self.assertIsNone(code, "the node exited %s:\n%s" % (code, out))
        self.assertIn("the EKF starts at the first pose instead", out)
        self.assertIn(START_POSE, out)


if __name__ == "__main__":
    rospy.init_node("bad_input_check")
    rostest.rosrun("drone_racing", "bad_input_check", BadInput, sys.argv)
