#!/usr/bin/env python3
"""rostest for the simulator bridge alone: flies a scripted rate + thrust sequence
(arm and climb, a short open-loop forward flight, level off) and checks the sensor
streams (rates; the rangefinder in FlightGoggles' negative convention) and the results file. Commands answer each ground-truth step so that the
lockstep pacing has the command for every control period."""
import math
import os
import sys
import time
import unittest

import rospy
import rostest
import yaml
from drone_racing.msg import IRMarkerArray, RaceStatus, RateThrust
from nav_msgs.msg import Odometry
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import Imu, Range


def scripted(t):
    """(roll, pitch, yaw rates in rad/s, thrust in N) at sim time t."""
    if t < 1.0:
        return (0.0, 0.0, 0.0, 11.0)   # arm (>= 9.9 N after 0.1 s) and climb
    if t < 1.2:
        return (0.0, 1.0, 0.0, 10.0)   # pitch nose down (body y rate > 0 tips x forward-down)
    if t < 1.4:
        return (0.0, -1.0, 0.0, 10.0)  # back to level: net tilt ~0, some forward speed
    return (0.0, 0.0, 0.0, 9.81)


class ScriptedFlight(unittest.TestCase):
    def setUp(self):
        self.counts = {"imu": 0, "beacons": 0, "range": 0, "clock": 0}
        self.first = {}
        self.last = {}
        self.clock_back = 0
        self.last_clock = -1.0
        self.status = None
        self.max_z = -1e9
        self.pub = rospy.Publisher("/uav/input/rateThrust", RateThrust, queue_size=100, tcp_nodelay=True)
        rospy.Subscriber("/uav/sensors/imu", Imu, lambda m: self.count("imu", m.header.stamp.to_sec()))
        rospy.Subscriber("/uav/camera/left/ir_beacons", IRMarkerArray,
                         lambda m: self.count("beacons", m.header.stamp.to_sec()))
        self.ranges = []
        rospy.Subscriber("/uav/sensors/downward_laser_rangefinder", Range,
                         lambda m: (self.count("range", m.header.stamp.to_sec()), self.ranges.append(m.range)))
        rospy.Subscriber("/clock", Clock, self.on_clock)
        rospy.Subscriber("/drone_racing/race_status", RaceStatus, self.on_status)
        rospy.Subscriber("/uav/ground_truth/odometry", Odometry, self.on_truth, tcp_nodelay=True)

    def count(self, key, t):
        self.counts[key] += 1
        self.first.setdefault(key, t)
        self.last[key] = t

    def on_clock(self, m):
        t = m.clock.to_sec()
        if t < self.last_clock:
            self.clock_back += 1
        self.last_clock = t
        self.counts["clock"] += 1

    def on_status(self, m):
        self.status = m

    def on_truth(self, m):
        t = m.header.stamp.to_sec()
        self.max_z = max(self.max_z, m.pose.pose.position.z)
        wx, wy, wz, thrust = scripted(t)
        c = RateThrust()
        c.header.stamp = m.header.stamp
        c.angular_rates.x, c.angular_rates.y, c.angular_rates.z = wx, wy, wz
        c.thrust.z = thrust
        self.pub.publish(c)

    def test_scripted_flight(self):
        results = rospy.get_param("~results")
        wall_limit = rospy.get_param("~wall_limit", 120.0)
        start = time.time()
        while not rospy.is_shutdown() and time.time() - start < wall_limit:
            if self.status is not None and self.status.finished and os.path.exists(results):
                break
            time.sleep(0.05)
        self.assertTrue(os.path.exists(results), "no results file at %s" % results)
        with open(results) as f:
            r = yaml.safe_load(f)
        self.assertEqual(r["outcome"], "interrupted")  # ended by max_sim_time, no collision
        span = self.last["imu"] - self.first["imu"]
        self.assertGreater(span, 2.0)
        imu_rate = (self.counts["imu"] - 1) / span
        self.assertAlmostEqual(imu_rate, 960.0, delta=960.0 * 0.02)
        cam_rate = (self.counts["beacons"] - 1) / (self.last["beacons"] - self.first["beacons"])
        self.assertAlmostEqual(cam_rate, 60.0, delta=60.0 * 0.03)
        rng_rate = (self.counts["range"] - 1) / (self.last["range"] - self.first["range"])
        self.assertAlmostEqual(rng_rate, 60.0, delta=60.0 * 0.03)
        self.assertGreater(self.counts["clock"], 1000)  # /clock every step; a slow subscriber may drop some
        self.assertEqual(self.clock_back, 0)
        self.assertTrue(self.status.armed)
        self.assertGreater(self.max_z, 5.3 + 0.3)  # it climbed from the 5.3 m start
        # FlightGoggles' rangefinder convention: -(distance + noise), -21 m when nothing is within 20 m.
        self.assertTrue(all(-21.0 <= r <= 0.0 for r in self.ranges), (min(self.ranges), max(self.ranges)))
        self.assertLess(min(self.ranges), -5.0)  # the ground, 5.3 m and more below


if __name__ == "__main__":
    rospy.init_node("scripted_flight_check")
    rostest.rosrun("drone_racing", "scripted_flight_check", ScriptedFlight, sys.argv)
