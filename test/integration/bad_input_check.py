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


def run(node, *args):
    try:
        p = subprocess.run([prefix_file("lib/drone_racing/" + node)] + list(args), capture_output=True, text=True,
                           timeout=60)
    except subprocess.TimeoutExpired as e:
        return None, "still running after 60 s: %s" % (e.stdout or "")
    return p.returncode, p.stdout + p.stderr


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


if __name__ == "__main__":
    rospy.init_node("bad_input_check")
    rostest.rosrun("drone_racing", "bad_input_check", BadInput, sys.argv)
