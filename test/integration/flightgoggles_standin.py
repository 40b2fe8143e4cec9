#!/usr/bin/env python3
"""FlightGoggles stand-in (flightgoggles_standin.test): our sim_bridge runs with its typed topics moved to
/standin/...; this node re-publishes them as FlightGoggles does, under FlightGoggles' message type names
(flightgoggles/IRMarkerArray on /uav/camera/left/ir_beacons), and takes the racer's commands on
/uav/input/rateThrust as FlightGoggles' dynamics node does, typed mav_msgs/RateThrust, forwarding them to
the simulator. The racer (race.launch sim:=flightgoggles) only ever talks to FlightGoggles' types."""
import os
import signal
import sys

# A Ctrl-C ends it at once, whenever it comes (rospy's own handler is off: init_node(disable_signals=True)). It has
# nothing to flush, and a Python exit could wait on a thread rospy started (while it starts, or in rospy's shutdown
# under load) until roslaunch escalates to SIGTERM and SIGKILL (clean_ends.test under stress-ng, 1 of 4).
signal.signal(signal.SIGINT, lambda *_: os._exit(0))
# Its console is a pipe (roslaunch output="screen"): each line goes out as it is written (clean_ends.test waits for
# the stand-in's start-up line; block-buffered, it came out only at exit), and none is lost to os._exit.
sys.stdout.reconfigure(line_buffering=True)
# The stand-in is the simulator's side of the command path: it runs at the priority given as _nice:=N (the
# launch gives it the control path's), set before rospy starts a thread (threads inherit it).
for arg in sys.argv:
    if arg.startswith("_nice:="):
        try:
            os.setpriority(os.PRIO_PROCESS, 0, int(arg.split(":=", 1)[1]))
        except OSError as e:
            print("flightgoggles stand-in: %s not applied (%s): running at the priority it has" % (arg, e))

import rospy  # noqa: E402
from genpy.dynamic import generate_dynamic  # noqa: E402

from drone_racing.msg import IRMarkerArray, RateThrust  # noqa: E402


def flightgoggles_types():
    """mav_msgs/RateThrust and flightgoggles/IRMarker(Array), built at run time from FlightGoggles' layouts."""
    rate = generate_dynamic("mav_msgs/RateThrust", RateThrust._full_text)["mav_msgs/RateThrust"]
    text = IRMarkerArray._full_text.replace("IRMarker[] markers", "flightgoggles/IRMarker[] markers", 1)
    text = text.replace("MSG: drone_racing/IRMarker", "MSG: flightgoggles/IRMarker")
    markers = generate_dynamic("flightgoggles/IRMarkerArray", text)
    return rate, markers["flightgoggles/IRMarkerArray"], markers["flightgoggles/IRMarker"]


def main():
    rospy.init_node("flightgoggles", disable_signals=True)
    FgRate, FgArray, FgMarker = flightgoggles_types()
    beacons = rospy.Publisher("/uav/camera/left/ir_beacons", FgArray, queue_size=10, tcp_nodelay=True)
    to_sim = rospy.Publisher("/standin/rateThrust", RateThrust, queue_size=100, tcp_nodelay=True)

    def send(pub, m):
        try:
            pub.publish(m)
        except rospy.ROSException:  # a message that comes in while the node shuts down
            pass

    def on_beacons(m):
        out = FgArray()
        out.header = m.header
        for k in m.markers:
            f = FgMarker()
            f.landmarkID, f.markerID, f.x, f.y, f.z = k.landmarkID, k.markerID, k.x, k.y, k.z
            out.markers.append(f)
        send(beacons, out)

    started = []

    def on_command(m):
        # FlightGoggles renders from its start: the world starts (on the first command it takes) only once the
        # beacons flow through this relay to the racer, so no frame of the race's first 0.1 s is lost.
        if not started:
            if relay.get_num_connections() == 0 or beacons.get_num_connections() == 0:
                return
            started.append(True)
        c = RateThrust()
        c.header, c.angular_rates, c.thrust = m.header, m.angular_rates, m.thrust
        send(to_sim, c)

    relay = rospy.Subscriber("/standin/ir_beacons", IRMarkerArray, on_beacons, queue_size=10, tcp_nodelay=True)
    rospy.Subscriber("/uav/input/rateThrust", FgRate, on_command, queue_size=100, tcp_nodelay=True)
    rospy.loginfo("flightgoggles stand-in: %s, %s (md5 %s, %s)", FgRate._type, FgArray._type, FgRate._md5sum,
                  FgArray._md5sum)
    rospy.spin()


if __name__ == "__main__":
    main()
