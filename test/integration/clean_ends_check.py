#!/usr/bin/env python3
"""rostest (clean_ends.test): every way a race launch ends is clean, in every mode (lockstep and realtime,
processes and nodelets, our simulator and the FlightGoggles stand-in; realtime nodelets with the EKF). Each case launches
scripts/race_launch.py on its own master (a two-gate course, test/integration/two_gates.yaml) and fails on a
non-zero exit or on any line of FORBIDDEN in its console:
- complete: the race completes and the launch ends by itself (the simulator's exit);
- SIGINT to the launcher at its start (still importing roslaunch), before the race (the simulator is up, the
  racer still starting), during it (after the first gate) and after it (results written, exit_on_finish:=false)."""
import os
import re
import signal
import subprocess
import sys
import tempfile
import threading
import time
import unittest

import rospkg
import rospy
import rostest
import yaml

ROOT = rospkg.RosPack().get_path("drone_racing")
LAUNCHER = os.path.join(ROOT, "scripts", "race_launch.py")
COURSE = os.path.join(ROOT, "test", "integration", "two_gates.yaml")
# An abort or crash, a hang at shutdown, roslaunch's banner for a required node's end, tf2's repeated stamp,
# a dropped command, a Python traceback.
FORBIDDEN = re.compile(r"terminate called|abort|TF_REPEATED_DATA|REQUIRED process|process has died|escalating to SIG"
                       r"|dropped rate-thrust commands|Segmentation fault|\[launch\] ERROR|Traceback", re.I)
MODES = {  # name: launch file and arguments
    "ours_lockstep_processes": ["drone_racing", "race.launch"],
    "ours_lockstep_nodelets": ["drone_racing", "race.launch", "nodelets:=true"],
    "ours_realtime_processes": ["drone_racing", "race.launch", "pacing:=realtime"],
    "ours_realtime_nodelets": ["drone_racing", "race.launch", "pacing:=realtime", "nodelets:=true", "estimator:=ekf"],
    "flightgoggles_processes": [os.path.join(ROOT, "test", "integration", "flightgoggles_standin.launch")],
    "flightgoggles_nodelets": [os.path.join(ROOT, "test", "integration", "flightgoggles_standin.launch"),
                               "nodelets:=true"],
}


class Launch:
    """race_launch.py with these arguments, its console collected as it runs."""

    def __init__(self, args):
        self.results = tempfile.mktemp(suffix=".yaml", prefix="dr_clean_ends_")
        env = dict(os.environ, ROSCONSOLE_STDOUT_LINE_BUFFERED="1")  # (the console is a pipe here)
        env.pop("ROS_MASTER_URI", None)
        self.p = subprocess.Popen(["/usr/bin/python3", LAUNCHER] + args + ["course:=" + COURSE, "results:=" + self.results],
                                  stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, env=env)
        self.lines = []
        self.reader = threading.Thread(target=lambda: self.lines.extend(self.p.stdout), daemon=True)
        self.reader.start()

    def wait_for(self, pattern, timeout=60):
        deadline = time.time() + timeout
        while time.time() < deadline and self.p.poll() is None:
            if any(re.search(pattern, l) for l in list(self.lines)):
                return True
            time.sleep(0.05)
        return False

    def end(self, sigint=False, timeout=60):
        """(exit code, console): after a SIGINT to the launcher, or once it has ended by itself."""
        if sigint:
            self.p.send_signal(signal.SIGINT)
        try:
            code = self.p.wait(timeout)
        except subprocess.TimeoutExpired:
            code = "still running after %d s" % timeout
            for sig, wait in ((signal.SIGINT, 30), (signal.SIGTERM, 20)):  # roslaunch ends its nodes then
                self.p.send_signal(sig)
                try:
                    self.p.wait(wait)
                    break
                except subprocess.TimeoutExpired:
                    pass
            else:
                self.p.kill()
        self.reader.join(5)
        return code, "".join(self.lines)

    def outcome(self):
        if not os.path.exists(self.results):
            return None
        with open(self.results) as f:
            return yaml.safe_load(f).get("outcome")


class CleanEnds(unittest.TestCase):
    def assert_clean(self, case, code, out):
        lines = out.splitlines()
        at = [i for i, l in enumerate(lines) if FORBIDDEN.search(l)]
        if at:  # the first line of the message says what printed it and why (a CI summary shows only that line)
            brief = " | ".join(l.strip() for l in lines[max(0, at[0] - 3):at[0] + 16])[:2000]
            self.fail("%s: %d forbidden lines, the first with its context: %s\n--- the context:\n%s\n"
                      "--- the console's end:\n%s" % (case, len(at), brief, "\n".join(lines[max(0, at[0] - 5):at[0] + 40]),
                                                     out[-4000:]))
        self.assertEqual(code, 0, "%s: the launch exited %s\n%s" % (case, code, out[-4000:]))

    def run_mode(self, args):
        start = time.time()
        launch = Launch(args + ["exit_on_finish:=true"])  # completes and ends by itself
        code, out = launch.end(timeout=120)
        self.assert_clean("complete", code, out)
        self.assertEqual(launch.outcome(), "completed", out[-4000:])
        print("%s: complete in %.1f s" % (" ".join(args[1:]) or args[0], time.time() - start))
        for case, trigger in (("SIGINT at the start", r"\[launch\] master "),  # (the launcher still importing)
                              ("SIGINT before the race", r"\[race\] course '"),
                              ("SIGINT during the race", r"\[race\] gate 1 of"),
                              ("SIGINT after the race", r"\[race\] results written")):
            start = time.time()
            launch = Launch(args + ["exit_on_finish:=false"])
            seen = launch.wait_for(trigger)
            if "flightgoggles_standin" in args[0] and not case.endswith("the start"):  # the stand-in (a test helper, Python) past its imports: a
                seen = launch.wait_for(r"flightgoggles stand-in: ") and seen  # Ctrl-C there is Python's traceback
            if case.endswith("after the race"):
                time.sleep(1.5)  # the linger and the bridge's last messages
            code, out = launch.end(sigint=True)
            self.assertTrue(seen, "%s: no line matching %r\n%s" % (case, trigger, out[-4000:]))
            self.assert_clean(case, code, out)
            print("%s: %s, outcome %s, %.1f s" % (" ".join(args[1:]) or args[0], case, launch.outcome(),
                                                  time.time() - start))


for _name, _args in MODES.items():
    setattr(CleanEnds, "test_" + _name, lambda self, a=_args: self.run_mode(a))

if __name__ == "__main__":
    rospy.init_node("clean_ends_check")
    rostest.rosrun("drone_racing", "clean_ends_check", CleanEnds, sys.argv)
