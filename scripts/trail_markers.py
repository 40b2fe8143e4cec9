#!/usr/bin/python3
"""rviz helpers for a race: the flown trail coloured by speed and the current reference.

Subscribes  /uav/ground_truth/odometry (nav_msgs/Odometry)
            /drone_racing/reference    (drone_racing/FlatReference)
Publishes   /drone_racing/trail            (visualization_msgs/Marker LINE_STRIP, per-point colours:
                                            blue at ~speed_min, red at ~speed_max; latched, ~rate Hz wall time)
            /drone_racing/reference/marker (visualization_msgs/Marker: sphere at the reference position,
                                            ns reference id 0, and its velocity as an arrow, id 1)
Parameters  ~rate (Hz, 10), ~speed_min / ~speed_max (m/s, colour scale, 0 / 12), ~min_spacing (m between
            trail points, 0.05), ~max_points (oldest dropped, 20000), ~line_width (m, 0.3),
            ~reference_diameter (m, 0.6), ~reset_jump (m, 5).
The trail is cleared when ground-truth time jumps backwards or the position jumps by more than
~reset_jump between two messages (a new race on the same master).

    rosrun drone_racing trail_markers.py      (or scripts/trail_markers.py with a ROS master)
"""
import math
import threading
import time

import rospy
from geometry_msgs.msg import Point
from nav_msgs.msg import Odometry
from std_msgs.msg import ColorRGBA
from visualization_msgs.msg import Marker

from drone_racing.msg import FlatReference


def speed_colour(speed, vmin, vmax):
    """Blue (slow) -> red (fast), linear in speed, clamped."""
    s = 0.0 if vmax <= vmin else min(1.0, max(0.0, (speed - vmin) / (vmax - vmin)))
    return ColorRGBA(r=s, g=0.0, b=1.0 - s, a=1.0)


class TrailMarkers:
    def __init__(self):
        self.rate = self._param("~rate", 10.0, 0.1, 100.0)
        self.vmin = self._param("~speed_min", 0.0, 0.0, 100.0)
        self.vmax = self._param("~speed_max", 12.0, 0.1, 100.0)
        if self.vmax <= self.vmin:
            raise ValueError(f"~speed_max ({self.vmax}) must be > ~speed_min ({self.vmin})")
        self.spacing = self._param("~min_spacing", 0.05, 0.0, 10.0)
        self.max_points = int(self._param("~max_points", 20000, 2, 1e6))
        self.width = self._param("~line_width", 0.3, 0.001, 5.0)
        self.ref_diameter = self._param("~reference_diameter", 0.6, 0.01, 5.0)
        self.reset_jump = self._param("~reset_jump", 5.0, 0.1, 1000.0)

        self.lock = threading.Lock()
        self.points, self.colours = [], []
        self.last_stamp = None
        self.last_pos = None
        self.dirty = False
        self.trail_pub = rospy.Publisher("/drone_racing/trail", Marker, queue_size=1, latch=True)
        self.ref_pub = rospy.Publisher("/drone_racing/reference/marker", Marker, queue_size=2)
        self.last_ref_pub = 0.0
        rospy.Subscriber("/uav/ground_truth/odometry", Odometry, self.on_odometry, queue_size=200)
        rospy.Subscriber("/drone_racing/reference", FlatReference, self.on_reference, queue_size=10)

    @staticmethod
    def _param(name, default, lo, hi):
        v = float(rospy.get_param(name, default))
        if not (lo <= v <= hi):
            raise ValueError(f"parameter {rospy.resolve_name(name)} = {v} is outside [{lo}, {hi}]")
        return v

    def on_odometry(self, m):
        p, v = m.pose.pose.position, m.twist.twist.linear
        if not all(math.isfinite(x) for x in (p.x, p.y, p.z, v.x, v.y, v.z)):
            return
        stamp = m.header.stamp.to_sec()
        speed = math.sqrt(v.x * v.x + v.y * v.y + v.z * v.z)
        with self.lock:
            if self.last_stamp is not None and stamp < self.last_stamp - 1e-6:
                self.points, self.colours = [], []  # time went backwards: a new race
            self.last_stamp = stamp
            if self.last_pos is not None:
                q = self.last_pos
                if (p.x - q.x) ** 2 + (p.y - q.y) ** 2 + (p.z - q.z) ** 2 > self.reset_jump ** 2:
                    self.points, self.colours = [], []  # teleported: a new race
            self.last_pos = Point(p.x, p.y, p.z)
            if self.points:
                q = self.points[-1]
                if (p.x - q.x) ** 2 + (p.y - q.y) ** 2 + (p.z - q.z) ** 2 < self.spacing ** 2:
                    return
            self.points.append(Point(p.x, p.y, p.z))
            self.colours.append(speed_colour(speed, self.vmin, self.vmax))
            if len(self.points) > self.max_points:
                del self.points[0], self.colours[0]
            self.dirty = True

    def on_reference(self, r):
        now = time.monotonic()
        if now - self.last_ref_pub < 1.0 / self.rate:
            return
        self.last_ref_pub = now
        m = Marker()
        m.header.frame_id = "world"
        m.header.stamp = rospy.Time(0)  # newest transform; world is the fixed frame anyway
        m.ns = "reference"
        m.id = 0
        m.type = Marker.SPHERE
        m.action = Marker.ADD
        m.pose.position = r.position
        m.pose.orientation.w = 1.0
        m.scale.x = m.scale.y = m.scale.z = self.ref_diameter
        m.color = ColorRGBA(1.0, 1.0, 1.0, 0.9)
        self.ref_pub.publish(m)
        a = Marker()
        a.header = m.header
        a.ns = "reference"
        a.id = 1
        a.type = Marker.ARROW
        a.action = Marker.ADD
        a.pose.orientation.w = 1.0
        tip = Point(r.position.x + 0.2 * r.velocity.x, r.position.y + 0.2 * r.velocity.y,
                    r.position.z + 0.2 * r.velocity.z)  # 0.2 s of reference velocity
        a.points = [r.position, tip]
        a.scale.x, a.scale.y, a.scale.z = 0.08, 0.2, 0.2  # shaft, head diameters; head length
        a.color = ColorRGBA(1.0, 1.0, 1.0, 0.9)
        self.ref_pub.publish(a)

    def publish_trail(self):
        with self.lock:
            if not self.dirty or len(self.points) < 2:
                return
            m = Marker()
            m.header.frame_id = "world"
            m.header.stamp = rospy.Time(0)
            m.ns = "trail"
            m.id = 0
            m.type = Marker.LINE_STRIP
            m.action = Marker.ADD
            m.pose.orientation.w = 1.0
            m.scale.x = self.width
            m.color = ColorRGBA(1.0, 1.0, 1.0, 1.0)
            m.points = list(self.points)
            m.colors = list(self.colours)
            self.dirty = False
        self.trail_pub.publish(m)

    def spin(self):
        # Wall-clock loop: under lockstep sim time /clock may run much faster (or slower) than real time.
        period = 1.0 / self.rate
        while not rospy.is_shutdown():
            self.publish_trail()
            time.sleep(period)


def main():
    rospy.init_node("trail_markers")
    try:
        node = TrailMarkers()
    except ValueError as e:
        rospy.logfatal(f"trail_markers: {e}")
        raise SystemExit(1)
    node.spin()


if __name__ == "__main__":
    main()
