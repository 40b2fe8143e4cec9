#!/usr/bin/env python3
"""rostest for simulator + estimator + perception (+ controller), no planners: a scripted
reference flies from the start towards Gate10 at 3 m/s and stops 8 m before it. The gate
estimates of the race gates seen well must converge to their true (perturbed) centres,
read from the gate-locations file the simulator flies, within 0.3 m."""
import os
import sys
import time
import unittest

import numpy as np
import rospkg
import rospy
import rostest
import yaml
from drone_racing.msg import FlatReference, GateEstimateArray
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from nav_msgs.msg import Odometry

sys.path.insert(0, os.path.join(rospkg.RosPack().get_path("drone_racing"), "scripts"))
from alphapilot_data import data_file  # noqa: E402

START = np.array([18.0, -23.0, 5.3])
SPEED, DIST = 3.0, 18.0  # m/s, m along +y (Gate10's centre is ~27 m ahead)


def reference(t):
    """Position and velocity: rest, then a smooth ramp to SPEED, then stop after DIST m."""
    # position s(t) along +y: cosine velocity ramps of 2 s at both ends
    ramp, cruise_t = 2.0, (DIST - SPEED * 2.0) / SPEED
    t0 = 1.0  # hover first (arming)
    if t < t0:
        return 0.0, 0.0
    u = t - t0
    if u < ramp:
        v = SPEED * 0.5 * (1 - np.cos(np.pi * u / ramp))
        s = SPEED * 0.5 * (u - ramp / np.pi * np.sin(np.pi * u / ramp))
        return s, v
    s1 = SPEED * ramp / 2
    if u < ramp + cruise_t:
        return s1 + SPEED * (u - ramp), SPEED
    u2 = u - ramp - cruise_t
    s2 = s1 + SPEED * cruise_t
    if u2 < ramp:
        v = SPEED * 0.5 * (1 + np.cos(np.pi * u2 / ramp))
        s = s2 + SPEED * 0.5 * (u2 + ramp / np.pi * np.sin(np.pi * u2 / ramp))
        return s, v
    return s2 + SPEED * ramp / 2, 0.0


class PerceptionFlight(unittest.TestCase):
    def test_gate_estimates_converge(self):
        gates_file = data_file(rospy.get_param("~gates_file"))
        with open(gates_file) as f:
            truth = {k: np.mean(np.array(v["location"], dtype=float), axis=0) for k, v in yaml.safe_load(f).items()}
        est = {}
        pos = {}
        pub = rospy.Publisher("/drone_racing/reference", FlatReference, queue_size=100, tcp_nodelay=True)

        def on_odom(m):
            t = m.header.stamp.to_sec()
            pos["p"] = np.array([m.pose.pose.position.x, m.pose.pose.position.y, m.pose.pose.position.z])
            pos["t"] = t
            s, v = reference(t)
            r = FlatReference()
            r.header.stamp = m.header.stamp
            r.header.frame_id = "world"
            r.position.x, r.position.y, r.position.z = START[0], START[1] + s, START[2]
            r.velocity.y = v
            r.yaw = np.pi / 2
            pub.publish(r)

        def on_gates(m):
            for g in m.gates:
                est[g.name] = (np.array([g.center.x, g.center.y, g.center.z]), g.accepted, g.rejected)

        rospy.Subscriber("/drone_racing/odometry", Odometry, on_odom, tcp_nodelay=True, queue_size=100)
        rospy.Subscriber("/drone_racing/gate_estimates", GateEstimateArray, on_gates)
        diag = []
        rospy.Subscriber("/diagnostics", DiagnosticArray,
                         lambda m: diag.extend((st.name, st.level) for st in m.status))
        start = time.time()
        while not rospy.is_shutdown() and time.time() - start < 240 and pos.get("t", 0.0) < 14.0:
            time.sleep(0.05)
        self.assertGreaterEqual(pos.get("t", 0.0), 14.0, "the flight did not reach t = 14 s")
        p = pos["p"]
        self.assertLess(np.linalg.norm(p - (START + [0, DIST, 0])), 0.5, "did not fly the scripted path: %s" % p)
        checked = []
        for name, (c, acc, rej) in est.items():
            d = np.linalg.norm(truth[name] - p)
            if acc >= 30 and d < 15.0:
                err = np.linalg.norm(c - truth[name])
                print("%s: %d accepted, %d rejected, %.1f m away, error %.3f m" % (name, acc, rej, d, err))
                self.assertLess(err, 0.3, name)
                checked.append(name)
        self.assertIn("Gate10", checked)
        self.assertIn(("state_estimator: odometry", DiagnosticStatus.OK), diag)  # the estimator reports it is healthy  # perturbed by 0.59 m in this draw: the nominal map fails the bound


if __name__ == "__main__":
    rospy.init_node("perception_flight_check")
    rostest.rosrun("drone_racing", "perception_flight_check", PerceptionFlight, sys.argv)
