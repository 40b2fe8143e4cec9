#!/usr/bin/env python3
"""rostest (flightgoggles_standin.test): the racer launched with sim:=flightgoggles flies a full race
against a simulator that speaks FlightGoggles' interfaces only (types mav_msgs/RateThrust and
flightgoggles/IRMarkerArray, pose by tf, no ground-truth odometry, no lockstep): it completes. And the
racer's topics are typed as FlightGoggles' on the master where FlightGoggles owns them."""
import glob
import os
import resource
import sys
import time
import unittest

import rospy
import rostest
import yaml


class FlightGogglesStandIn(unittest.TestCase):
    def test_race_completes_through_flightgoggles_interfaces(self):
        results = rospy.get_param("~results")
        start = time.time()
        types, nice = {}, {}
        while not rospy.is_shutdown() and time.time() - start < 300 and not os.path.exists(results):
            if time.time() - start > 8 and not types:  # in flight (threads started late inherit the priority too)
                types = dict(rospy.get_published_topics())
                nice = {exe: self.nice_of(exe) for exe in ("controller_node", "short_horizon_planner_node",
                                                          "state_estimator_node", "gate_perception_node",
                                                          "long_horizon_planner_node", "sim_bridge_node")}
            time.sleep(0.2)
        time.sleep(0.5)
        self.assertTrue(os.path.exists(results), "the race wrote no %s" % results)
        with open(results) as f:
            res = yaml.safe_load(f)
        print("through the FlightGoggles stand-in: %s, lap %s, %s gates" % (res["outcome"], res.get("lap_time"),
                                                                         res.get("gates_passed")))
        self.assertEqual(res["outcome"], "completed")
        self.assertEqual(res["gates_passed"], 11)
        self.assertGreater(res["commands"]["accepted"], 1000)
        # The racer's odometry came from tf (FlightGoggles has no ground-truth topic), and the beacons it got
        # were FlightGoggles-typed.
        self.assertEqual(types.get("/uav/camera/left/ir_beacons"), "flightgoggles/IRMarkerArray", types)
        self.assertNotIn("/uav/ground_truth/odometry", types)
        # Realtime pacing: the control path runs at nice -10 where raising a priority is allowed (CAP_SYS_NICE:
        # root on a machine; not in a default Docker container), else at nice 0 after a warning; perception and
        # the long horizon at -5; the simulated FlightGoggles (the launch's bridge) at the control path's.
        print("nice values in flight:", nice, "CAP_SYS_NICE:", self.can_raise_priority())
        control, planning = (-10, -5) if self.can_raise_priority() else (0, 0)
        self.assertEqual(nice, {"controller_node": [control], "short_horizon_planner_node": [control],
                                "state_estimator_node": [control], "gate_perception_node": [planning],
                                "long_horizon_planner_node": [planning], "sim_bridge_node": [control]})

    @staticmethod
    def can_raise_priority():
        """Whether this process (as the racing nodes, started by the same launch) may go to nice -10:
        CAP_SYS_NICE, or an RLIMIT_NICE of at least 30 (nice floor 20 - limit)."""
        with open("/proc/self/status") as f:
            caps = next(l for l in f if l.startswith("CapEff:")).split()[1]
        soft = resource.getrlimit(resource.RLIMIT_NICE)[0]
        return bool(int(caps, 16) >> 23 & 1) or soft == resource.RLIM_INFINITY or soft >= 30

    @staticmethod
    def nice_of(exe):
        """The nice values of every thread of the processes named exe that this test's launch started (their
        ROS_MASTER_URI is this test's master: another race on the machine is not looked at)."""
        values = set()
        master = ("ROS_MASTER_URI=" + os.environ["ROS_MASTER_URI"]).encode()
        for comm in glob.glob("/proc/[0-9]*/comm"):
            try:
                if open(comm).read().strip() != exe[:15]:  # comm: the first 15 characters
                    continue
                with open(os.path.join(os.path.dirname(comm), "environ"), "rb") as f:
                    if master not in f.read().split(b"\0"):
                        continue
                for stat in glob.glob(os.path.join(os.path.dirname(comm), "task", "*", "stat")):
                    values.add(int(open(stat).read().rsplit(")", 1)[1].split()[16]))  # field 19: nice
            except (OSError, ValueError, IndexError):
                pass
        return sorted(values)


if __name__ == "__main__":
    rospy.init_node("flightgoggles_standin_check")
    rostest.rosrun("drone_racing", "flightgoggles_standin_check", FlightGogglesStandIn, sys.argv)
