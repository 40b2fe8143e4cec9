#!/usr/bin/env python3
"""rostest: with a race running (real-time pacing), opens config/race.rviz under Xvfb via
test/integration/rviz_screenshot.sh, takes a screenshot and checks that the gates (green
outlines, orange frames) and both planned paths (cyan long horizon, yellow short horizon)
are drawn. The screenshot is kept at ~out (docs/figures/race_rviz.png is one such picture)."""
import os
import subprocess
import sys
import unittest

import rospy
import rostest


class RvizScreenshot(unittest.TestCase):
    def test_gates_and_paths_drawn(self):
        out = rospy.get_param("~out", "/tmp/drone_racing_rviz.png")
        wait = str(rospy.get_param("~wait", 60))
        script = os.path.join(os.path.dirname(os.path.abspath(__file__)), "rviz_screenshot.sh")
        p = subprocess.run([script, out, "--wait", wait], capture_output=True, text=True, timeout=240)
        sys.stdout.write(p.stdout + p.stderr)
        self.assertEqual(p.returncode, 0, "screenshot check failed (exit %d):\n%s%s" % (p.returncode, p.stdout, p.stderr))
        self.assertTrue(os.path.getsize(out) > 10000)


if __name__ == "__main__":
    rospy.init_node("rviz_check")
    rostest.rosrun("drone_racing", "rviz_check", RvizScreenshot, sys.argv)
