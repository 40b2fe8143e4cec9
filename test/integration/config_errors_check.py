#!/usr/bin/env python3
"""rostest: a broken setting of the full race launch reaches the console (file, key, value) and the
launch exits non-zero (scripts/race_launch.py; plain roslaunch returns 0 when a required node dies).
Each case launches race.launch on its own master and port. (race.sh's exit status: install_space.test.)"""
import os
import subprocess
import sys
import tempfile
import unittest

import rospkg
import rospy
import rostest
import yaml

ROOT = rospkg.RosPack().get_path("drone_racing")
LAUNCHER = os.path.join(ROOT, "scripts", "race_launch.py")
sys.path.insert(0, os.path.join(ROOT, "scripts"))
from alphapilot_data import data_file  # noqa: E402


def launch(*args, timeout=120):
    """(exit code, console) of a race launch with these arguments."""
    results = tempfile.mktemp(suffix=".yaml", prefix="dr_config_errors_")
    env = dict(os.environ)
    env.pop("ROS_MASTER_URI", None)
    try:
        p = subprocess.run(["/usr/bin/python3", LAUNCHER, "drone_racing", "race.launch", "results:=" + results]
                           + list(args), capture_output=True, text=True, timeout=timeout, env=env)
    except subprocess.TimeoutExpired as e:
        return None, "still running after %d s: %s" % (timeout, e.stdout)
    return p.returncode, p.stdout + p.stderr


class ConfigErrors(unittest.TestCase):
    def setUp(self):
        self.tmp = tempfile.mkdtemp(prefix="dr_config_errors_")

    def write(self, name, text):
        path = os.path.join(self.tmp, name)
        with open(path, "w") as f:
            f.write(text)
        return path

    def assert_fails_naming(self, code, out, *words):
        self.assertIsNotNone(code, out)
        self.assertNotEqual(code, 0, "the launch exited 0:\n" + out[-3000:])
        for w in words:
            self.assertIn(w, out, "the console does not name %r:\n%s" % (w, out[-3000:]))
        self.assertIn("[launch] ERROR: process", out)  # the launcher names the node that died

    def broken_copy(self, rel, old, new):
        """A copy of the package's file `rel` with `old` replaced by `new` (once)."""
        with open(os.path.join(ROOT, rel)) as f:
            text = f.read()
        self.assertIn(old, text)
        return self.write(os.path.basename(rel), text.replace(old, new, 1))

    def test_negative_mass(self):
        path = self.broken_copy("config/vehicle/flightgoggles.yaml", "  mass: 1.0 ", "  mass: -1.0 ")
        code, out = launch("vehicle:=" + path)
        self.assert_fails_naming(code, out, path, "vehicle.mass", "-1")

    def test_three_corner_gate(self):
        with open(data_file("testvectors/gate_locations_0.yaml")) as f:
            gates = yaml.safe_load(f)
        gates["Gate13"]["location"] = gates["Gate13"]["location"][:3]
        path = self.write("gates.yaml", yaml.safe_dump(gates))
        code, out = launch("gates:=locations", "gates_file:=" + path)
        self.assert_fails_naming(code, out, path, "Gate13", "3")

    def test_unknown_pacing(self):
        code, out = launch("pacing:=fast")
        self.assert_fails_naming(code, out, "pacing", "fast")

    def test_bad_scheduling(self):
        # A nice outside [-20, 19] and a negative real-time factor refuse to start, naming key and value.
        code, out = launch("control_nice:=-30")
        self.assert_fails_naming(code, out, "~nice", "-30")
        code, out = launch("real_time_factor:=-1")
        self.assert_fails_naming(code, out, "~real_time_factor", "-1")
        # The race's rules (sim/race_session.h) refuse a linger beyond 10 s.
        code, out = launch("linger:=20")
        self.assert_fails_naming(code, out, "linger", "20")

    def test_broken_profile(self):
        path = self.broken_copy("config/profiles/fastest.yaml", "  v_max: 18.0 ", "  v_max: -18.0 ")
        code, out = launch("profile:=" + path)
        self.assert_fails_naming(code, out, path, "v_max", "-18")

    def test_misspelt_keys(self):
        # A key no loader knows stops the node that reads the file, naming the file, the key and the nearest one.
        for arg, rel, old, new, key, near in [
                ("profile", "config/profiles/generalist.yaml", "  v_unseen:", "  v_unsen:", "limits.v_unsen",
                 "limits.v_unseen"),
                ("controller_config", "config/controller.yaml", "  arm_duration:", "  arm_durration:",
                 "limits.arm_durration", "limits.arm_duration"),
                ("vehicle", "config/vehicle/flightgoggles.yaml", "  latency:", "  latncy:", "camera.latncy",
                 "camera.latency")]:
            path = self.broken_copy(rel, old, new)
            code, out = launch(arg + ":=" + path)
            self.assert_fails_naming(code, out, path, "'%s' is not a known key (did you mean '%s'?)" % (key, near))

    def test_unknown_plugin(self):
        # A controller plugin type nobody declares: the controller refuses to start, naming the parameter,
        # the type and the declared ones.
        code, out = launch("controller_plugin:=no_such_pkg/NoController")
        self.assert_fails_naming(code, out, "/controller/plugin", "no_such_pkg/NoController",
                                 "drone_racing/GeometricController")


if __name__ == "__main__":
    rospy.init_node("config_errors_check")
    rostest.rosrun("drone_racing", "config_errors_check", ConfigErrors, sys.argv)
