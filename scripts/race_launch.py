#!/usr/bin/env python3
"""roslaunch with an exit status and loopback sockets.

  rosrun drone_racing race_launch.py [--port P] [LAUNCH_FILE | PKG FILE] [name:=value ...]

Launches race.launch of drone_racing (or the given launch file) as roslaunch does, with two
differences a racer needs:
- The exit status says what happened: 0 when every process ended with code 0, 1 when a node died
  with another code (each is named: a config error, a crash). Plain roslaunch returns 0 when a
  required node dies (its process monitor only ends the launch).
- A required node that ends ends the launch with one line ("[launch] sim_bridge-2 finished: ending the
  launch", or an ERROR with its exit code), not roslaunch's "REQUIRED process ... has died!", which it
  prints also when the node finished cleanly (the simulator bridge after a race).
- Every socket listens on loopback (docs/design.md "Network exposure"): unless ROS_IP or ROS_HOSTNAME is set,
  ROS_HOSTNAME=localhost and ROS_IP=127.0.0.1, and the bind shim libdr_loopback.so is preloaded into
  every process, so that roscpp's XML-RPC servers, which always bind all interfaces, listen on the
  ROS_IP address too. With ROS_IP set to a host's address (a two-host race) they listen on that one.
A master is started on a free port (or --port); --master URI joins a running one instead.
"""
import argparse
import glob
import os
import signal
import socket
import sys


def prefix_file(rel):
    """`rel` under the first catkin prefix (devel or install space) of CMAKE_PREFIX_PATH that has it, or None.
    (rosrun can be ambiguous here: the workspace lives inside the package folder.)"""
    for prefix in os.environ.get("CMAKE_PREFIX_PATH", "").split(os.pathsep):
        p = os.path.join(prefix, rel)
        if prefix and os.path.isfile(p):
            return p
    return None


def shim_path():
    """libdr_loopback.so from the workspace (devel or install space) this script runs from."""
    p = prefix_file(os.path.join("lib", "libdr_loopback.so"))
    if p:
        return p
    here = os.path.dirname(os.path.realpath(__file__))
    hits = glob.glob(os.path.join(here, "..", ".ws", "devel", "lib", "libdr_loopback.so"))
    return os.path.realpath(hits[0]) if hits else None


def loopback_env(env):
    """The environment of a loopback race (changed in place); returns a list of notes."""
    notes = []
    if not env.get("ROS_IP") and not env.get("ROS_HOSTNAME"):
        env["ROS_HOSTNAME"], env["ROS_IP"] = "localhost", "127.0.0.1"
    shim = shim_path()
    if shim is None:
        notes.append("libdr_loopback.so not found (build the workspace): roscpp's XML-RPC servers will "
                     "listen on all interfaces")
    elif shim not in env.get("LD_PRELOAD", "").split():
        env["LD_PRELOAD"] = (shim + " " + env.get("LD_PRELOAD", "")).strip()
    return notes


def free_port():
    s = socket.socket()
    s.bind(("127.0.0.1", 0))
    port = s.getsockname()[1]
    s.close()
    return port


def main(argv):
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--port", type=int, default=0, help="port of the master started here (default: a free one)")
    parser.add_argument("--master", default="", help="join the running master at this URI instead "
                        "(the racer's host of a two-host race)")
    parser.add_argument("rest", nargs="*", help="[LAUNCH_FILE | PKG FILE] [name:=value ...]")
    opts = parser.parse_args(argv)
    files = [a for a in opts.rest if ":=" not in a]
    args = [a for a in opts.rest if ":=" in a]
    if not files:
        files = ["drone_racing", "race.launch"]

    # A Ctrl-C is noted, never raised: a KeyboardInterrupt out of a signal handler prints a traceback from whatever
    # import ran, or is swallowed by a bare `except:` in one and leaves the launch running. Before roslaunch starts
    # anything it ends the launch at the check below; while roslaunch starts (parent.start()) it waits for the start's
    # end, so that no process (the master: Python) is interrupted inside its own start-up; after it, roslaunch's
    # handler ends the launch (and calls the one set here).
    interrupted = []
    signal.signal(signal.SIGINT, lambda sig, frame: interrupted.append(sig))
    for note in loopback_env(os.environ):
        print("[launch] WARNING: " + note, file=sys.stderr)
    if opts.master:
        port = None
        os.environ["ROS_MASTER_URI"] = opts.master
    else:
        port = opts.port or free_port()
        os.environ["ROS_MASTER_URI"] = "http://%s:%d" % (os.environ.get("ROS_HOSTNAME") or os.environ["ROS_IP"], port)
    print("[launch] master %s, ROS_IP=%s ROS_HOSTNAME=%s" % (os.environ["ROS_MASTER_URI"], os.environ.get("ROS_IP", ""),
                                                             os.environ.get("ROS_HOSTNAME", "")), file=sys.stderr)

    import roslaunch
    import roslaunch.parent
    import roslaunch.pmon
    import roslaunch.rlutil
    from roslaunch.core import RLException

    if interrupted:
        print("[launch] interrupted before the launch", file=sys.stderr)
        return 0
    roslaunch.pmon._init_signal_handlers()  # roslaunch's handlers (else set by its first process), chained to ours
    roslaunch_sigint = signal.getsignal(signal.SIGINT)
    starting = [True]
    signal.signal(signal.SIGINT, lambda sig, frame: interrupted.append(sig) if starting else roslaunch_sigint(sig, frame))
    try:
        launch_file = roslaunch.rlutil.resolve_launch_arguments(files)[0]
    except RLException as e:
        print("[launch] %s" % e, file=sys.stderr)
        return 2

    print("[launch] %s %s" % (launch_file, " ".join(args)), file=sys.stderr)
    died = []
    ends = set()  # the required nodes' process names without roslaunch's counter

    class Deaths(roslaunch.pmon.ProcessListener):
        def __init__(self, pm):
            self.pm = pm

        def process_died(self, name, exit_code):
            if exit_code not in (0, None):
                died.append((name, exit_code))
            if name.rsplit("-", 1)[0] in ends:
                if exit_code == 0:
                    print("[launch] %s finished: ending the launch" % name, file=sys.stderr)
                else:
                    print("[launch] ERROR: required process %s died (exit code %s): ending the launch" % (name, exit_code),
                          file=sys.stderr)
                self.pm.shutdown()

    class Parent(roslaunch.parent.ROSLaunchParent):
        # A required node ends the launch here, not in roslaunch's process monitor: that one prints
        # "REQUIRED process [...] has died!" also when the node finished cleanly (the bridge after a race).
        def _load_config(self):
            super()._load_config()
            for n in self.config.nodes:
                if n.required:
                    n.required = False
                    ends.add((n.namespace + n.name).lstrip("/"))  # (a node's namespace ends with "/")

        # ROSLaunchParent adds its process_listeners only after every node is started: a node that fails
        # at once (a bad parameter) died unheard while the others were starting, and the launch exited 0
        # (seen once in a loaded CI run). The listener goes on the process monitor as soon as it exists.
        def _start_pm(self):
            super()._start_pm()
            self.pm.add_process_listener(Deaths(self.pm))

    uuid = roslaunch.rlutil.get_or_generate_uuid(None, False)
    roslaunch.configure_logging(uuid)
    parent = Parent(uuid, [(launch_file, args)], port=port)
    status = 0
    try:
        try:
            parent.start()
        finally:
            starting.clear()
        if not interrupted:  # (else parent.shutdown() below ends what started)
            parent.spin()
    except RLException as e:
        # Also when a required node died while the others were still being started ("cannot add process ... after
        # process monitor has been shut down"): a death is reported below.
        if not interrupted:
            print("[launch] %s" % e, file=sys.stderr)
            status = 2
    finally:
        parent.shutdown()
    for name, code in died:
        print("[launch] ERROR: process %s exited with code %s" % (name, code), file=sys.stderr)
    return 1 if died else status


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
