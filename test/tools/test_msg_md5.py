#!/usr/bin/env python3
"""Our messages are FlightGoggles' on the wire: roscpp and rospy connect a publisher and a subscriber only
when the message md5sums agree, so drone_racing/RateThrust, IRMarker and IRMarkerArray must have the
md5sums of mav_msgs/RateThrust and flightgoggles/IRMarker(Array) (the values FlightGoggles' generated
code carries). The md5sums here are the ones genpy computed from our msg/*.msg files at build time.

  test_msg_md5.py [--junit FILE]"""
import os
import sys
import unittest

sys.path.insert(0, os.path.join(os.path.dirname(os.path.dirname(os.path.realpath(__file__))), "campaign"))
from campaign_testing import main  # noqa: E402

from drone_racing.msg import IRMarker, IRMarkerArray, RateThrust  # noqa: E402

FLIGHTGOGGLES = {  # type: md5sum of FlightGoggles' message of the same layout
    "mav_msgs/RateThrust": "119c5bf883bef42350d52ce5a7927c7c",
    "flightgoggles/IRMarker": "74186740d14e922a7e5ca083a6795f31",
    "flightgoggles/IRMarkerArray": "8091f0feface0cc0f973be1d2b5c29b5",
}


class Md5(unittest.TestCase):
    def test_same_md5sums_as_flightgoggles(self):
        ours = {"mav_msgs/RateThrust": RateThrust, "flightgoggles/IRMarker": IRMarker,
                "flightgoggles/IRMarkerArray": IRMarkerArray}
        for fg_type, cls in ours.items():
            self.assertEqual(cls._md5sum, FLIGHTGOGGLES[fg_type], "%s vs %s" % (cls._type, fg_type))

    def test_the_md5sum_depends_on_the_layout(self):
        # The check can fail: a message with one field more has another md5sum.
        import genpy.dynamic
        full = RateThrust._full_text  # the definition with those of Header and Vector3 after it
        sep = full.index("\n=====")
        same = genpy.dynamic.generate_dynamic("x/RateThrust", full)["x/RateThrust"]
        more = genpy.dynamic.generate_dynamic("x/RateThrust", full[:sep] + "\nfloat64 extra" + full[sep:])["x/RateThrust"]
        self.assertEqual(same._md5sum, FLIGHTGOGGLES["mav_msgs/RateThrust"])
        self.assertNotEqual(more._md5sum, FLIGHTGOGGLES["mav_msgs/RateThrust"])


if __name__ == "__main__":
    main(__name__)
