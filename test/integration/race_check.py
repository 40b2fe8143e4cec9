#!/usr/bin/env python3
"""rostest for the full race: waits for the simulator's finish event and checks the
results file: every gate passed in order, no collision, lap time under a bound."""
import os
import sys
import time
import unittest

import rospy
import rostest
import yaml
from drone_racing.msg import RaceStatus


class FullRace(unittest.TestCase):
    def test_race_completes(self):
        results = rospy.get_param("~results")
        max_lap = rospy.get_param("~max_lap_time")
        wall_limit = rospy.get_param("~wall_limit", 600.0)
        status = {}
        rospy.Subscriber("/drone_racing/race_status", RaceStatus, lambda m: status.update(last=m))
        start = time.time()
        while not rospy.is_shutdown() and time.time() - start < wall_limit:
            m = status.get("last")
            if m is not None and m.finished and os.path.exists(results):
                break
            time.sleep(0.1)
        self.assertTrue(os.path.exists(results), "no results file %s after %.0f s wall" % (results, wall_limit))
        time.sleep(0.2)
        with open(results) as f:
            r = yaml.safe_load(f)
        self.assertEqual(r["outcome"], "completed", "race outcome %s" % r.get("outcome"))
        self.assertEqual(r["gates_passed"], 11)
        times = [r["Gate%d" % i]["Time"] for i in range(11)]
        for i in range(11):
            self.assertEqual(r["Gate%d" % i]["Success"], "True")
        self.assertEqual(times, sorted(times), "gates passed out of order")
        self.assertLess(r["lap_time"], max_lap)
        self.assertGreater(r["lap_time"], 5.0)  # a physical lap of ~225 m cannot be shorter


if __name__ == "__main__":
    rospy.init_node("race_check")
    rostest.rosrun("drone_racing", "race_check", FullRace, sys.argv)
