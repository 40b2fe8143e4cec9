#!/usr/bin/env python3
"""rostest: `catkin_make install` gives a working package. From the install space (its setup.bash
sourced, the source tree out of every path), race.sh flies the default race to completion and exits 0
with the installed nodes, launch and config files; a race that does not complete (ended at 2 s of sim
time) makes it exit 1. The install space is <workspace>/install (scripts/test.sh builds it)."""
import os
import subprocess
import sys
import tempfile
import unittest

import rospy
import rostest
import yaml


def install_space():
    for prefix in os.environ.get("CMAKE_PREFIX_PATH", "").split(os.pathsep):
        if os.path.basename(prefix.rstrip("/")) == "devel":
            cand = os.path.join(os.path.dirname(prefix.rstrip("/")), "install")
            if os.path.isfile(os.path.join(cand, "setup.bash")):
                return cand
    return None


def race_from_install(*args):
    """(exit code, console, results) of lib/drone_racing/race.sh run in a clean install-space environment."""
    prefix = install_space()
    if prefix is None:
        raise AssertionError("no install space next to the devel space: run `bash scripts/build.sh install`")
    results = tempfile.mktemp(suffix=".yaml", prefix="dr_install_race_")
    env = {"HOME": os.environ.get("HOME", "/root"), "PATH": "/usr/bin:/bin:/usr/sbin:/sbin", "DR_RESULTS": results,
           "ROS_LOG_DIR": tempfile.mkdtemp(prefix="dr_install_log_")}
    if os.environ.get("DR_ALPHAPILOT_DATA"):
        env["DR_ALPHAPILOT_DATA"] = os.environ["DR_ALPHAPILOT_DATA"]
    cmd = "source %s/setup.bash && exec %s/lib/drone_racing/race.sh %s" % (prefix, prefix, " ".join(args))
    p = subprocess.run(["bash", "-c", cmd], capture_output=True, text=True, timeout=600, env=env)
    res = None
    if os.path.isfile(results):
        with open(results) as f:
            res = yaml.safe_load(f)
    return p.returncode, p.stdout + p.stderr, res, prefix


class InstallSpace(unittest.TestCase):
    def test_default_race_from_install_space(self):
        code, out, res, prefix = race_from_install()
        self.assertEqual(code, 0, out[-4000:])
        self.assertEqual(res["outcome"], "completed", out[-4000:])
        self.assertEqual(res["gates_passed"], 11)
        self.assertGreater(res["lap_time"], 15.0)
        self.assertLess(res["lap_time"], 30.0)
        # It was the installed package that flew: its launch file (and so its nodes) from the install prefix.
        self.assertIn(os.path.join(prefix, "share", "drone_racing", "launch", "race.launch"), out)

    def test_race_sh_fails_unless_completed(self):
        code, out, res, _ = race_from_install("max_sim_time:=2.0")
        self.assertEqual(code, 1, out[-4000:])
        self.assertEqual(res["outcome"], "interrupted")
        self.assertIn("the race did not complete", out)


if __name__ == "__main__":
    rospy.init_node("install_space_check")
    rostest.rosrun("drone_racing", "install_space_check", InstallSpace, sys.argv)
