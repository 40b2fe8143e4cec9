#!/usr/bin/env python3
"""The point-mass bound (point_mass_bound): a straight climb and a straight dive take the closed-form time of
full thrust along the line against gravity and drag; the AlphaPilot bound is below the racer's lap of the same
draw; the trajectory it writes, integrated here from rest with its own thrust, meets |f| <= T and passes every
gate in its opening shrunk by the collision radius (some crossings on the shrunk edge: the openings bind); a
larger radius or less thrust gives a slower bound, more thrust a faster one; every library course gets one.

  test_point_mass_bound.py [--junit FILE]"""
import csv
import math
import os
import subprocess
import sys
import tempfile
import unittest

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.dirname(os.path.realpath(__file__))), "campaign"))
from campaign_testing import BATCH_RACER, ENV, ROOT, main  # noqa: E402

import course_file  # noqa: E402  (scripts/ is on the path)

TOOL = os.path.join(os.path.dirname(BATCH_RACER), "point_mass_bound")
T_MAX, G, C = 4 * 1.91e-6 * 2200.0 ** 2 / 1.0, 9.81, 0.1  # config/vehicle/flightgoggles.yaml: 4 k w_max^2 / m, g, drag


def bound(*args):
    """The bound [s] of point_mass_bound's first row (its --csv)."""
    with tempfile.TemporaryDirectory() as d:
        table = os.path.join(d, "b.csv")
        p = subprocess.run([TOOL, *args, "--csv", table], capture_output=True, text=True, env=ENV, timeout=600)
        if p.returncode != 0:
            raise AssertionError(f"point_mass_bound {' '.join(args)}: exit {p.returncode}\n{p.stdout}{p.stderr}")
        with open(table) as f:
            return float(next(csv.DictReader(f))["bound"])


def straight(d, z_start, z_gates, gate_width=0.3):
    """A course of flat 2 m gates straight above (or below) the start: the race flies the vertical line."""
    path = os.path.join(d, "straight.yaml")
    tilt = 90 if z_gates[0] > z_start else -90
    gates = "".join(f"    G{k}: {{center: [0, 0, {z}], yaw_deg: 0, tilt_deg: {tilt}, size: [2.0, 2.0]}}\n"
                    for k, z in enumerate(z_gates))
    with open(path, "w") as f:
        f.write(f"course:\n  name: straight\n  gate_width: {gate_width}\n  start: {{position: [0, 0, {z_start}], "
                f"yaw_deg: 0}}\n  order: [{', '.join(f'G{k}' for k in range(len(z_gates)))}]\n  gates:\n{gates}")
    return path


def closed_form(length, a):
    """From rest along a line with constant thrust excess a = T -+ g and drag c v^2: v' = a - c v^2, so
    s(t) = ln(cosh(sqrt(a c) t)) / c, t(s) = acosh(exp(c s)) / sqrt(a c)."""
    return math.acosh(math.exp(C * length)) / math.sqrt(a * C)


def rk4(x, f, h, steps=50):
    def d(y):
        v = y[3:]
        return np.concatenate([v, f - np.array([0, 0, G]) - C * np.linalg.norm(v) * v])
    dt = h / steps
    for _ in range(steps):
        k1 = d(x)
        k2 = d(x + dt / 2 * k1)
        k3 = d(x + dt / 2 * k2)
        k4 = d(x + dt * k3)
        x = x + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
    return x


def opening(corners):
    """Centre, unit normal, and the two edge directions with their half lengths of a rectangle of 4 corners."""
    c = np.array(corners, dtype=float)
    m = c.mean(axis=0)
    others = sorted(range(1, 4), key=lambda k: np.linalg.norm(c[k] - c[0]))[:2]  # the adjacent corners
    edges = [(c[k] - c[0]) for k in others]
    n = np.cross(edges[0], edges[1])
    return m, n / np.linalg.norm(n), [(e / np.linalg.norm(e), np.linalg.norm(e) / 2) for e in edges]


class ClosedForm(unittest.TestCase):
    def test_straight_climb_and_dive(self):
        with tempfile.TemporaryDirectory() as d:
            # Climb 12 m through two gates; the lap ends gate_width before the last plane.
            t = bound("--course", straight(d, 1.0, [6.0, 13.0]))
            self.assertAlmostEqual(t, closed_form(13.0 - 1.0 - 0.3, T_MAX - G), delta=2e-4)
            # Dive 15 m: gravity helps.
            t = bound("--course", straight(d, 17.0, [2.0], gate_width=0.01))
            self.assertAlmostEqual(t, closed_form(15.0 - 0.01, T_MAX + G), delta=2e-4)
            # Less thrust: the same law with its own T.
            t = bound("--course", straight(d, 1.0, [11.0], gate_width=0.01), "--thrust", "20")
            self.assertAlmostEqual(t, closed_form(10.0 - 0.01, 20.0 - G), delta=2e-4)


class AlphaPilot(unittest.TestCase):
    def test_below_the_racers_lap_of_the_same_draw(self):
        with tempfile.TemporaryDirectory() as d:
            table = os.path.join(d, "t.csv")
            p = subprocess.run([BATCH_RACER, "--seeds", "0:0", "--jobs", "1", "--csv", table, "--quiet"],
                               capture_output=True, text=True, env=ENV, timeout=600)
            self.assertEqual(p.returncode, 0, p.stderr)
            with open(table) as f:
                lap = float(next(csv.DictReader(f))["lap_time"])
        b = bound("--seeds", "0:0")
        self.assertLess(b, lap)
        self.assertGreater(b, 0.7 * lap)  # a bound that still says something

    def test_the_trajectory_is_flyable_and_crosses_the_shrunk_openings(self):
        name, start, order, gates, _ = course_file.load()
        for radius in (0.15, 0.5):
            with tempfile.TemporaryDirectory() as d:
                path = os.path.join(d, "traj.csv")
                lap = bound("--radius", str(radius), "--trajectory", path)
                with open(path) as f:
                    rows = list(csv.DictReader(f))
            self.assertAlmostEqual(float(rows[-1]["t"]), lap, delta=1e-3)
            x = np.array([float(rows[0][k]) for k in ("x", "y", "z", "vx", "vy", "vz")])
            np.testing.assert_allclose(x, list(start) + [0, 0, 0], atol=1e-9)
            passed, on_edge = [], 0
            for r0, r1 in zip(rows, rows[1:]):
                f = np.array([float(r0[k]) for k in ("fx", "fy", "fz")])
                self.assertLessEqual(np.linalg.norm(f), T_MAX * (1 + 1e-9))
                x = rk4(x, f, float(r1["t"]) - float(r0["t"]))
                if r1["gate"]:
                    passed.append(r1["gate"])
                    m, n, axes = opening(gates[r1["gate"]])
                    last = len(passed) == len(order)
                    # on the gate's plane (the last one 0.3 m before it, where the referee counts it)
                    self.assertAlmostEqual(abs(np.dot(x[:3] - m, n)), 0.3 if last else 0.0, delta=1e-3, msg=r1["gate"])
                    for e, half in axes:
                        self.assertLessEqual(abs(np.dot(x[:3] - m, e)), half - radius + 1e-3, r1["gate"])
                        on_edge += abs(np.dot(x[:3] - m, e)) > half - radius - 1e-3
            self.assertEqual(passed, order)
            self.assertGreaterEqual(on_edge, 3)  # the opening is what limits: crossings on its edge
            if radius == 0.15:
                lap_015 = lap
        self.assertGreater(lap, lap_015)  # a smaller opening: slower

    def test_more_thrust_less_time_and_bad_thrust_refused(self):
        t34, t3698, t40 = bound("--thrust", "34"), bound(), bound("--thrust", "40")
        self.assertGreater(t34, t3698)
        self.assertGreater(t3698, t40)
        r = subprocess.run([TOOL, "--thrust", "5"], capture_output=True, text=True, env=ENV)
        self.assertEqual(r.returncode, 2)
        self.assertIn("--thrust", r.stderr)


class Library(unittest.TestCase):
    def test_every_library_course_has_a_bound(self):
        for name in ("figure_eight", "split_s", "slalom"):
            t = bound("--course", os.path.join(ROOT, "config", "courses", f"{name}.yaml"))
            self.assertGreater(t, 1.0, name)


if __name__ == "__main__":
    main(__name__)
