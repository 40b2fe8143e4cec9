#!/usr/bin/env python3
"""rostest: the race's network exposure (docs/design.md "Network exposure").

- The bind shim (libdr_loopback.so) turns a bind to all interfaces into one to the ROS_IP address, and
  leaves binds alone without ROS_IP / ROS_HOSTNAME=localhost.
- A default race (scripts/race_launch.py, no network variables set) listens on loopback only: every
  listening TCP socket of every process of the race (master, roslaunch, rosout, each node's XML-RPC and
  TCPROS servers), from /proc/net/tcp{,6}.
- Two hosts: the simulator (master + sim_bridge) in one network namespace, the racer in another, joined
  by a veth pair, each with its own ROS_IP: the lockstep race completes. Needs root and `ip netns`;
  skipped with a message otherwise."""
import ctypes
import os
import signal
import socket
import subprocess
import sys
import tempfile
import time
import unittest

import rospkg
import rospy
import rostest
import yaml

ROOT = rospkg.RosPack().get_path("drone_racing")
LAUNCHER = os.path.join(ROOT, "scripts", "race_launch.py")
sys.path.insert(0, os.path.join(ROOT, "scripts"))
from race_launch import shim_path  # noqa: E402


def clean_env(**extra):
    env = {k: v for k, v in os.environ.items() if k not in ("ROS_IP", "ROS_HOSTNAME", "ROS_MASTER_URI", "LD_PRELOAD")}
    env.update(extra)
    return env


def descendants(pid):
    children = {}
    for d in os.listdir("/proc"):
        if d.isdigit():
            try:
                with open("/proc/%s/stat" % d) as f:
                    ppid = int(f.read().rsplit(")", 1)[1].split()[1])
            except (OSError, IndexError, ValueError):
                continue
            children.setdefault(ppid, []).append(int(d))
    out, todo = [], [pid]
    while todo:
        p = todo.pop()
        out.append(p)
        todo += children.get(p, [])
    return out


def listening():
    """inode -> local address 'ip:port' of every listening TCP socket of this network namespace."""
    out = {}
    for name, v6 in (("/proc/net/tcp", False), ("/proc/net/tcp6", True)):
        with open(name) as f:
            for line in f.readlines()[1:]:
                cols = line.split()
                if cols[3] != "0A":  # TCP_LISTEN
                    continue
                hexip, hexport = cols[1].split(":")
                raw = bytes.fromhex(hexip)
                if v6:  # four little-endian 32-bit words
                    raw = b"".join(raw[i:i + 4][::-1] for i in range(0, 16, 4))
                    ip = socket.inet_ntop(socket.AF_INET6, raw)
                else:
                    ip = socket.inet_ntop(socket.AF_INET, raw[::-1])
                out[cols[9]] = "%s:%d" % (ip, int(hexport, 16))
    return out


def sockets_of(pids):
    """(process name, listening address) of these processes."""
    table, seen = listening(), set()
    for pid in pids:
        try:
            with open("/proc/%d/comm" % pid) as f:
                comm = f.read().strip()
            fds = os.listdir("/proc/%d/fd" % pid)
        except OSError:
            continue
        for fd in fds:
            try:
                link = os.readlink("/proc/%d/fd/%s" % (pid, fd))
            except OSError:
                continue
            if link.startswith("socket:[") and link[8:-1] in table:
                seen.add((comm, table[link[8:-1]]))
    return seen


def is_loopback(addr):
    ip = addr.rsplit(":", 1)[0]
    return ip.startswith("127.") or ip in ("::1", "::ffff:127.0.0.1") or ip.startswith("::ffff:127.")


BIND = "import socket; s = socket.socket(); s.bind(('0.0.0.0', 0)); print(s.getsockname()[0])"


class Network(unittest.TestCase):
    def test_shim_binds_the_ros_ip_address(self):
        shim = shim_path()
        self.assertIsNotNone(shim, "libdr_loopback.so not built")

        def bound(**env):
            return subprocess.run(["/usr/bin/python3", "-c", BIND], env=clean_env(**env), capture_output=True,
                                  text=True, check=True).stdout.strip()

        self.assertEqual(bound(ROS_IP="127.0.0.1"), "0.0.0.0")  # without the shim: all interfaces
        self.assertEqual(bound(LD_PRELOAD=shim, ROS_IP="127.0.0.1"), "127.0.0.1")
        self.assertEqual(bound(LD_PRELOAD=shim, ROS_HOSTNAME="localhost"), "127.0.0.1")
        self.assertEqual(bound(LD_PRELOAD=shim), "0.0.0.0")  # no network identity chosen: unchanged

    def test_default_race_listens_on_loopback_only(self):
        results = tempfile.mktemp(suffix=".yaml", prefix="dr_network_")
        p = subprocess.Popen(["/usr/bin/python3", LAUNCHER, "drone_racing", "race.launch", "results:=" + results,
                              "pacing:=realtime", "max_sim_time:=4.0"], env=clean_env(),
                             stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        seen = set()
        start = time.time()
        while p.poll() is None and time.time() - start < 120:
            seen |= sockets_of(descendants(p.pid))
            time.sleep(0.1)
        if p.poll() is None:
            p.kill()
        p.wait()
        report = "\n".join("%s %s" % s for s in sorted(seen))
        print(report)
        # master, roslaunch, rosout (XML-RPC + TCPROS) and each of the 6 nodes' XML-RPC + TCPROS servers
        processes = {c for c, _ in seen}
        for name in ("rosmaster", "rosout", "sim_bridge_node", "controller_node", "state_estimator",
                     "gate_perception", "long_horizon_", "short_horizon_"):
            self.assertTrue(any(c.startswith(name) for c in processes), "no socket of %s seen:\n%s" % (name, report))
        self.assertGreaterEqual(len(seen), 16, report)
        exposed = [s for s in seen if not is_loopback(s[1])]
        self.assertEqual(exposed, [], "listening beyond loopback:\n" + report)

    def test_two_hosts_in_network_namespaces(self):
        if os.geteuid() != 0:
            self.skipTest("needs root (ip netns): the two-host race is not run")
        tag = "%d" % (os.getpid() % 10000)
        ns_sim, ns_racer = "dr_sim_" + tag, "dr_racer_" + tag
        veth_sim, veth_racer = "drs" + tag, "drr" + tag
        ip_sim, ip_racer = "10.213.%d.1" % (os.getpid() % 250), "10.213.%d.2" % (os.getpid() % 250)
        setup = [["ip", "netns", "add", ns_sim], ["ip", "netns", "add", ns_racer],
                 ["ip", "link", "add", veth_sim, "type", "veth", "peer", "name", veth_racer],
                 ["ip", "link", "set", veth_sim, "netns", ns_sim], ["ip", "link", "set", veth_racer, "netns", ns_racer],
                 ["ip", "-n", ns_sim, "addr", "add", ip_sim + "/24", "dev", veth_sim],
                 ["ip", "-n", ns_racer, "addr", "add", ip_racer + "/24", "dev", veth_racer],
                 ["ip", "-n", ns_sim, "link", "set", veth_sim, "up"], ["ip", "-n", ns_racer, "link", "set", veth_racer, "up"],
                 ["ip", "-n", ns_sim, "link", "set", "lo", "up"], ["ip", "-n", ns_racer, "link", "set", "lo", "up"]]
        # `ip netns add` makes /run/netns a mount point; leave the machine as it was (a bind mount left
        # behind keeps a chroot, e.g. fresh_check's, from being removed).
        had_mount = os.path.ismount("/run/netns")
        had_dir = os.path.isdir("/run/netns")
        try:
            for cmd in setup:
                r = subprocess.run(cmd, capture_output=True, text=True)
                if r.returncode != 0:
                    self.skipTest("network namespaces unavailable here (%s: %s): the two-host race is not run"
                                  % (" ".join(cmd), r.stderr.strip()))
            self.two_host_race(ns_sim, ns_racer, ip_sim, ip_racer)
        finally:
            for ns in (ns_sim, ns_racer):
                subprocess.run(["ip", "netns", "del", ns], capture_output=True)
            if not had_mount and os.path.isdir("/run/netns") and not os.listdir("/run/netns"):
                ctypes.CDLL(None, use_errno=True).umount(b"/run/netns")
                if not had_dir:
                    os.rmdir("/run/netns")

    def two_host_race(self, ns_sim, ns_racer, ip_sim, ip_racer):
        port = 11411
        results = tempfile.mktemp(suffix=".yaml", prefix="dr_two_hosts_")
        log_sim, log_racer = tempfile.TemporaryFile("w+"), tempfile.TemporaryFile("w+")
        # Host A: master + simulator, advertising its own address; host B: the racing nodes.
        sim = subprocess.Popen(["ip", "netns", "exec", ns_sim, "/usr/bin/python3", LAUNCHER, "--port", str(port),
                                "drone_racing", "race.launch", "racer:=false", "results:=" + results],
                               env=clean_env(ROS_IP=ip_sim), stdout=log_sim, stderr=subprocess.STDOUT)
        master = "http://%s:%d" % (ip_sim, port)
        wait = ("import time, xmlrpc.client\nfor _ in range(300):\n    try:\n"
                "        xmlrpc.client.ServerProxy('%s').getSystemState('/w'); break\n"
                "    except OSError: time.sleep(0.1)\n" % master)
        subprocess.run(["ip", "netns", "exec", ns_racer, "/usr/bin/python3", "-c", wait], timeout=60)
        racer = subprocess.Popen(["ip", "netns", "exec", ns_racer, "/usr/bin/python3", LAUNCHER, "--master", master,
                                  "drone_racing", "race.launch", "sim:=none"],
                                 env=clean_env(ROS_IP=ip_racer), stdout=log_racer, stderr=subprocess.STDOUT,
                                 start_new_session=True)
        try:
            sim.wait(timeout=300)
        finally:
            if sim.poll() is None:
                sim.kill()
            os.killpg(racer.pid, signal.SIGINT)
            try:
                racer.wait(timeout=20)
            except subprocess.TimeoutExpired:
                os.killpg(racer.pid, signal.SIGKILL)
        log_sim.seek(0)
        log_racer.seek(0)
        logs = "--- simulator host:\n%s\n--- racer host:\n%s" % (log_sim.read()[-3000:], log_racer.read()[-3000:])
        self.assertTrue(os.path.isfile(results), logs)
        with open(results) as f:
            res = yaml.safe_load(f)
        self.assertEqual(res["outcome"], "completed", logs)
        self.assertEqual(res["gates_passed"], 11)
        self.assertEqual(res["lost_nodes"], [])
        print("two hosts: completed, lap %.4f s" % res["lap_time"])


if __name__ == "__main__":
    rospy.init_node("network_check")
    rostest.rosrun("drone_racing", "network_check", Network, sys.argv)
