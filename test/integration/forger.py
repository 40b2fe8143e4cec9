#!/usr/bin/env python3
"""A forged commander for race_forged_commands.test: publishes thrust 0 (and a forged lockstep
estimator odometry) at 500 Hz on the racing topics, each stamped with the current sim time, as
another node on the machine could. The lockstep race must not notice."""
import rospy
from drone_racing.msg import RateThrust
from nav_msgs.msg import Odometry
from rosgraph_msgs.msg import Clock

now = {"t": rospy.Time(0)}


def main():
    rospy.init_node("forger")
    cmd = rospy.Publisher("/uav/input/rateThrust", RateThrust, queue_size=10)
    odom = rospy.Publisher("/drone_racing/odometry", Odometry, queue_size=10)
    rospy.Subscriber("/clock", Clock, lambda m: now.update(t=m.clock))
    rate = rospy.Rate(500, reset=True)
    while not rospy.is_shutdown():
        c = RateThrust()
        c.header.stamp = now["t"]
        c.thrust.z = 0.0
        cmd.publish(c)
        o = Odometry()
        o.header.stamp = now["t"]
        o.header.frame_id = "world"
        o.pose.pose.position.z = -5.0
        o.pose.pose.orientation.w = 1.0
        odom.publish(o)
        try:
            rate.sleep()
        except rospy.ROSInterruptException:
            break


if __name__ == "__main__":
    main()
