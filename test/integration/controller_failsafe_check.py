#!/usr/bin/env python3
"""rostest for the controller node's fail-safes, alone: no reference yet -> it holds the first
position (finite command, thrust near m g after arming); a NaN or stale reference -> it holds the
point where the drone is (level, thrust m g); a NaN state -> dead-reckoned level hover; the state
silent while /clock goes on -> the watchdog answers every tick (level hover, then a descent: thrust
below m g), says so in an ERROR naming /drone_racing/odometry and on /diagnostics; never NaN."""
import math
import sys
import time
import unittest

import rospy
import rostest
from drone_racing.msg import FlatReference, RateThrust
from nav_msgs.msg import Odometry
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from rosgraph_msgs.msg import Clock, Log

HOVER = 9.81


class ControllerFailsafe(unittest.TestCase):
    def setUp(self):
        self.cmds = []
        self.clock = rospy.Publisher("/clock", Clock, queue_size=10, latch=True)
        self.odom = rospy.Publisher("/drone_racing/odometry", Odometry, queue_size=10, latch=False)
        self.ref = rospy.Publisher("/drone_racing/reference", FlatReference, queue_size=10)
        rospy.Subscriber("/uav/input/rateThrust", RateThrust, self.cmds.append)
        start = time.time()
        while (self.odom.get_num_connections() == 0 or self.ref.get_num_connections() == 0) and time.time() - start < 30:
            time.sleep(0.05)

    def send_state(self, t, x=0.0, nan=False):
        c = Clock()
        c.clock = rospy.Time.from_sec(t)
        self.clock.publish(c)
        m = Odometry()
        m.header.stamp = rospy.Time.from_sec(t)
        m.header.frame_id = "world"
        m.pose.pose.position.x = float("nan") if nan else x
        m.pose.pose.position.z = 2.0
        m.pose.pose.orientation.w = 1.0
        n = len(self.cmds)
        self.odom.publish(m)
        return n

    def send_ref(self, t, x=0.0, nan=False):
        r = FlatReference()
        r.header.stamp = rospy.Time.from_sec(t)
        r.position.x = float("nan") if nan else x
        r.position.z = 2.0
        self.ref.publish(r)

    def wait_cmd(self, n):
        start = time.time()
        while len(self.cmds) <= n and time.time() - start < 5:
            time.sleep(0.01)
        self.assertGreater(len(self.cmds), n, "no command")
        c = self.cmds[-1]
        vals = [c.angular_rates.x, c.angular_rates.y, c.angular_rates.z, c.thrust.z]
        self.assertTrue(all(math.isfinite(v) for v in vals), "NaN in command %s" % vals)
        return c

    def assert_hover(self, c):
        self.assertAlmostEqual(c.thrust.z, HOVER, delta=1e-3)
        for r in (c.angular_rates.x, c.angular_rates.y, c.angular_rates.z):
            self.assertAlmostEqual(r, 0.0, delta=1e-6)

    def fly(self, t0, t1):
        """States every 10 ms from t0 to t1 (each answered). The sim clock must not run more than the
        timeout (50 ms) ahead of the last state while the test sleeps, or the controller's clock watchdog
        rightly answers the clock with a blind hover first (which is what test_state_watchdog checks)."""
        c, k = None, 0
        while t0 + 0.01 * k <= t1 + 1e-9:
            c = self.wait_cmd(self.send_state(t0 + 0.01 * k))
            k += 1
        return c

    def test_failsafes(self):
        # No reference yet: hold the first position; after arm_duration the thrust is ~m g.
        c = self.fly(1.0, 1.99)
        self.assertAlmostEqual(c.thrust.z, HOVER, delta=0.2)
        # A good reference at the state's stamp: normal tracking of a 1 m offset (tilts towards +x).
        t = 2.0
        self.send_ref(t, x=1.0)
        time.sleep(0.1)
        c = self.wait_cmd(self.send_state(t))
        self.assertGreater(c.angular_rates.y, 0.0)  # pitch rate towards +x (body y, nose down)
        # NaN reference -> level hover.
        t = 2.01
        self.send_ref(t, nan=True)
        time.sleep(0.1)
        self.assert_hover(self.wait_cmd(self.send_state(t)))
        # NaN state -> level hover.
        t = 2.02
        self.send_ref(t, x=0.0)
        time.sleep(0.1)
        self.assert_hover(self.wait_cmd(self.send_state(t, nan=True)))
        # Stale reference (0.2 s old, timeout 0.05 s) -> level hover once the next state arrives,
        # although the drone is 1 m off the reference (tracking would tilt it).
        n = self.send_state(2.22, x=-1.0)
        self.send_state(2.23, x=-1.0)
        self.assert_hover(self.wait_cmd(n))

    def test_state_watchdog(self):
        logs, diags = [], []
        rospy.Subscriber("/rosout", Log, logs.append)
        rospy.Subscriber("/diagnostics", DiagnosticArray, diags.append)
        t0 = 20.0
        self.send_ref(t0 + 0.05)  # a reference ahead of the states: each is served at once
        time.sleep(0.1)
        for k in range(6):
            self.wait_cmd(self.send_state(t0 + 0.01 * k))
        last = t0 + 0.05
        n = len(self.cmds)
        t = last
        while t < last + 2.5:  # the estimator is silent; the clock goes on at 100 Hz
            t += 0.01
            c = Clock()
            c.clock = rospy.Time.from_sec(t)
            self.clock.publish(c)
            time.sleep(0.01)
        time.sleep(0.3)
        blind = [c for c in self.cmds[n:] if c.header.stamp.to_sec() > last + 0.05]
        self.assertGreater(len(blind), 100, "the watchdog does not answer the ticks")
        for c in blind:
            self.assertTrue(all(math.isfinite(v) for v in (c.thrust.z, c.angular_rates.x, c.angular_rates.y)))
        hover = [c for c in blind if c.header.stamp.to_sec() < last + 0.9]
        descent = [c for c in blind if c.header.stamp.to_sec() > last + 1.1]
        self.assertTrue(all(abs(c.thrust.z - HOVER) < 0.05 for c in hover), "level hover first")
        self.assertTrue(any(c.thrust.z < HOVER - 0.5 for c in descent), "then a descent")
        errors = [m.msg for m in logs if m.level == Log.ERROR and "/drone_racing/odometry" in m.msg]
        self.assertTrue(errors, "no ERROR naming the silent input")
        watch = [s for a in diags for s in a.status if s.name == "controller: watchdog"]
        self.assertTrue(any(s.level == DiagnosticStatus.ERROR and "odometry" in s.message for s in watch))

    def test_gains_change_at_run_time(self):
        # dynamic_reconfigure: a smaller position gain gives a smaller tilt rate for the same 2 cm error
        # (small enough that the rate limit does not clip it).
        import dynamic_reconfigure.client
        client = dynamic_reconfigure.client.Client("controller", timeout=30)

        def pitch_rate(t):
            self.send_ref(t, x=0.02)
            time.sleep(0.1)
            return self.wait_cmd(self.send_state(t)).angular_rates.y

        self.fly(10.0, 10.99)  # past arming
        base = pitch_rate(11.0)
        client.update_configuration({"kp_xy": 5.0})
        soft = pitch_rate(11.01)
        client.update_configuration({"kp_xy": 20.0})
        again = pitch_rate(11.02)
        self.assertGreater(base, 0.0)
        self.assertLess(base, 9.0)  # not clipped by the 10 rad/s rate limit
        self.assertLess(soft, 0.5 * base)
        self.assertAlmostEqual(again, base, delta=0.05 * base)


if __name__ == "__main__":
    rospy.init_node("controller_failsafe_check")
    rostest.rosrun("drone_racing", "controller_failsafe_check", ControllerFailsafe, sys.argv)
