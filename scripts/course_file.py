"""Course files (config/courses/*.yaml, format in config/courses/README.md) for the Python tools: the
start, the race order over every lap and each gate's 4 corners, as the C++ core's Course::loadFile reads
them (a `flightgoggles:` course names FlightGoggles' challenge + nominal pair in the AlphaPilot data
folder). Only what the tools need; the C++ loader is the one that validates a course."""
import math
import os

import yaml

from alphapilot_data import REPO, data_file

DEFAULT = os.path.join(REPO, "config", "courses", "alphapilot_final.yaml")


class CourseError(Exception):
    pass


def _corners_from_center(g):
    c = g["center"]
    yaw = math.radians(g.get("yaw_deg", 0.0))
    tilt = math.radians(g.get("tilt_deg", 0.0))
    w, h = g["size"][0] / 2.0, g["size"][1] / 2.0
    # R = Rz(yaw) Ry(-tilt): its columns are the flight direction, width u (left) and height v (up).
    u = (-math.sin(yaw), math.cos(yaw), 0.0)
    v = (-math.cos(yaw) * math.sin(tilt), -math.sin(yaw) * math.sin(tilt), math.cos(tilt))
    return [[c[i] + a * w * u[i] + b * h * v[i] for i in range(3)] for a, b in ((1, 1), (-1, 1), (-1, -1), (1, -1))]


def load(path="", data=""):
    """(name, start [x, y, z], race order over every lap, {gate: 4 corners}, laps)."""
    path = path or DEFAULT
    try:
        with open(path) as f:
            c = (yaml.safe_load(f) or {})["course"]
    except (OSError, yaml.YAMLError, KeyError, TypeError) as e:
        raise CourseError(f"{path}: not a course file ({e})")
    laps = int(c.get("laps", 1))
    if "flightgoggles" in c:
        fg = c["flightgoggles"]
        with open(data_file(fg["challenge"], data)) as f:
            ch = yaml.safe_load(f)
        with open(data_file(fg["nominal"], data)) as f:
            nom = yaml.safe_load(f)
        gates = {k: v["nominal_location"] for k, v in nom.items() if isinstance(v, dict) and "nominal_location" in v}
        return (ch.get("challenge_name", ""), list(ch["flightgoggles_uav_dynamics"]["init_pose"][:3]),
                list(ch["gate_names"]) * laps, gates, laps)
    gates = {}
    for name, g in c["gates"].items():
        gates[name] = g["corners"] if "corners" in g else _corners_from_center(g)
    order = list(c["order"])
    unknown = [n for n in order if n not in gates]
    if unknown:
        raise CourseError(f"{path}: order lists undefined gates {unknown}")
    return c.get("name", ""), list(c["start"]["position"]), order * laps, gates, laps


def center(corners):
    return tuple(sum(k[i] for k in corners) / 4.0 for i in range(3))
