#!/usr/bin/python3
"""Track generator: writes course files (config/courses format) drawn from a family and a seed.

  scripts/generate_tracks.py --family mixed --seeds 1000:1199 --out tracks/heldout_mixed
  scripts/generate_tracks.py --family all --seeds 0:99 --out tracks/train      # every family, a folder each
  scripts/generate_tracks.py --list                                            # the families and their parameters

The same (family, seed) always gives the same file (Python's Mersenne Twister, random.Random(seed)), on
any machine. Each track is checked before it is written (`check`): the start clear of every frame and the
floor, every frame clear of every other frame also after the worst perturbation, no straight leg through a
third gate, everything inside the arena; a draw that fails is drawn again from the next sub-seed (at most
200 tries, then the generator stops with the family and seed). The C++ loader (Course::loadFile) checks
each file again when it is raced.

Train / test: seeds 0-999 of every family are the tuning range (look at them, diagnose on them); seeds
1000-1999 are held out: only measured and reported (README, docs/tracks.md), never used to choose a
parameter. See docs/tracks.md.

A track is a chain of gates. Each gate i has a centre p_i, a heading psi_i (the flight direction through it)
and a size. The next gate lies at distance d along bearing psi_i + phi (phi ~ turn / 2 + noise) and height
z_i + dz; its heading is psi_i + turn. Families draw turn, d, dz, tilt and size from their own ranges
(FAMILIES below) and add their own pieces (a split-S: a gate stacked below the previous one, flown back).
"""
import argparse
import math
import os
import random
import sys

ARENA = {"x": (-45.0, 45.0), "y": (-45.0, 45.0), "z_top": 9.0}  # m: gates, frames and start inside
BAR = 0.2  # m, frame bar width outside the opening (src/core/sim/gate_frames.h)
FRAME_CLEARANCE = 0.6  # m, frame to frame after the worst perturbation (the drone's sphere is 0.15 m)
LEG_CLEARANCE = 1.2  # m, a straight leg's distance from a third gate's frame
START_CLEARANCE = 1.0  # m, start to any frame
BOUND = [1.0, 1.0, 5.0]  # dx m, dy m, yaw deg: each gate's perturbation bound (the class)

# Each family: its draws. Ranges are uniform [lo, hi]. turn_deg: heading change at a gate (sign random
# unless `same_sign`); dist: gate to gate (m); dz: height change (m); z: gate centre heights (m); size:
# square opening (m); tilt_deg: nominal tilt about the width axis along the climb (0: upright);
# split_s: probability per gate of a split-S after it (upper gate, then one straight below flown back);
# laps: laps flown; gates: gates per lap (a split-S counts 2).
FAMILIES = {
    "circuit": dict(doc="planar circuit: one height per track, turns 0-60 deg mostly the same way",
                    gates=(7, 10), turn_deg=(0, 60), same_sign=0.85, dist=(7, 13), dz=(0, 0), z=(1.5, 4.0),
                    size=(1.8, 1.8), tilt_deg=(0, 0), split_s=0.0, laps=(1, 1)),
    "hairpin": dict(doc="hairpins: turns of 120-180 deg every other gate, the rest up to 60 deg",
                    gates=(7, 9), turn_deg=(0, 60), hairpin_deg=(120, 180), hairpin_every=2, same_sign=0.5,
                    dist=(6, 11), dz=(-0.8, 0.8), z=(1.5, 4.5), size=(1.8, 1.8), tilt_deg=(0, 0), split_s=0.0,
                    laps=(1, 1)),
    "slalom": dict(doc="slalom: gates in a row 5-9 m apart, zig-zag turns of 60-100 deg alternating sides",
                   gates=(8, 11), turn_deg=(60, 100), alternate=True, dist=(5, 9), dz=(-0.6, 0.6), z=(1.5, 3.5),
                   size=(1.6, 1.8), tilt_deg=(0, 0), split_s=0.0, laps=(1, 1)),
    "climb": dict(doc="climbs and dives: 1.5-3 m of height between gates, heights 1.5-6.5 m, turns up to 90 deg",
                  gates=(7, 9), turn_deg=(0, 90), same_sign=0.6, dist=(6, 12), dz=(1.5, 3.0), dz_alternate=True,
                  z=(1.5, 6.5), size=(1.8, 1.8), tilt_deg=(0, 0), split_s=0.0, laps=(1, 1)),
    "split_s": dict(doc="split-S: 1-2 gates each with a second gate 2.6-4.2 m straight below, flown back "
                        "(heading off the reverse up to 30 deg), the lower gate's centre 1.2-3.5 m up",
                    gates=(7, 9), turn_deg=(0, 90), same_sign=0.6, dist=(6, 13), dz=(-1.0, 1.0), z=(1.5, 6.0),
                    size=(1.8, 1.8), tilt_deg=(0, 0), split_s=1.0, split_count=(1, 2), split_gap=(2.6, 4.2),
                    split_low=(1.2, 3.5), split_yaw_deg=30, laps=(1, 1)),
    "tilted": dict(doc="tilted gates: each leaning 0-35 deg into its climb or dive (1-2.5 m between gates)",
                   gates=(7, 9), turn_deg=(0, 75), same_sign=0.6, dist=(6, 12), dz=(1.0, 2.5), dz_alternate=True,
                   z=(1.5, 6.0), size=(1.8, 1.8), tilt_deg=(0, 35), split_s=0.0, laps=(1, 1)),
    "sizes": dict(doc="gates of several sizes: square openings 1.0-2.6 m, turns up to 90 deg",
                  gates=(7, 10), turn_deg=(0, 90), same_sign=0.6, dist=(6, 12), dz=(-1.0, 1.0), z=(1.5, 5.0),
                  size=(1.0, 2.6), tilt_deg=(0, 0), split_s=0.0, laps=(1, 1)),
    "multilap": dict(doc="multi-lap: a closed loop of 4-6 gates 6-16 m apart flown 2-3 laps (every gate recurs)",
                     gates=(4, 6), loop=True, dist=(6, 16), dz=(-0.8, 0.8), z=(1.5, 4.5), size=(1.8, 1.8),
                     tilt_deg=(0, 0), split_s=0.0, laps=(2, 3)),
    "mixed": dict(doc="mixed: 7-10 gates; each leg draws its turn (a hairpin at 15 %), climb, tilt and size "
                      "from the families above; one split-S at 50 %",
                  gates=(7, 10), turn_deg=(0, 90), hairpin_deg=(120, 180), hairpin_p=0.15, same_sign=0.6,
                  dist=(6, 13), dz=(-2.0, 2.0), z=(1.5, 6.0), size=(1.4, 2.2), tilt_p=0.2, tilt_deg=(0, 30),
                  split_s=0.5, split_count=(1, 1), split_gap=(2.6, 4.2), split_low=(1.2, 3.5), split_yaw_deg=30,
                  laps=(1, 1)),
}
TRAIN = (0, 999)
HELD_OUT = (1000, 1999)


class TrackError(Exception):
    pass


# --- geometry -------------------------------------------------------------------------------------

def add(a, b):
    return [a[0] + b[0], a[1] + b[1], a[2] + b[2]]


def sub(a, b):
    return [a[0] - b[0], a[1] - b[1], a[2] - b[2]]


def scale(a, s):
    return [a[0] * s, a[1] * s, a[2] * s]


def dot(a, b):
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


def norm(a):
    return math.sqrt(dot(a, a))


def axes(g):
    """Unit width (left) and height (up) axes of a gate, as course_file._corners_from_center."""
    yaw, tilt = math.radians(g["yaw_deg"]), math.radians(g.get("tilt_deg", 0.0))
    u = [-math.sin(yaw), math.cos(yaw), 0.0]
    v = [-math.cos(yaw) * math.sin(tilt), -math.sin(yaw) * math.sin(tilt), math.cos(tilt)]
    return u, v


def frame_segments(g):
    """The frame as 4 segments along the bars' centre lines, and the bars' half thickness (m)."""
    u, v = axes(g)
    w, h = g["size"][0] / 2.0 + BAR / 2.0, g["size"][1] / 2.0 + BAR / 2.0
    c = g["center"]
    k = [add(c, add(scale(u, a * w), scale(v, b * h))) for a, b in ((1, 1), (-1, 1), (-1, -1), (1, -1))]
    return [(k[i], k[(i + 1) % 4]) for i in range(4)], BAR / 2.0


def seg_seg(p1, q1, p2, q2):
    """Distance between segments p1q1 and p2q2 (clamped closest points)."""
    d1, d2, r = sub(q1, p1), sub(q2, p2), sub(p1, p2)
    a, e, f = dot(d1, d1), dot(d2, d2), dot(d2, r)
    c, b = dot(d1, r), dot(d1, d2)
    den = a * e - b * b
    s = min(1.0, max(0.0, (b * f - c * e) / den)) if den > 1e-12 else 0.0
    t = (b * s + f) / e if e > 1e-12 else 0.0
    if t < 0.0:
        t, s = 0.0, min(1.0, max(0.0, -c / a)) if a > 1e-12 else 0.0
    elif t > 1.0:
        t, s = 1.0, min(1.0, max(0.0, (b - c) / a)) if a > 1e-12 else 0.0
    return norm(sub(add(p1, scale(d1, s)), add(p2, scale(d2, t))))


def point_seg(p, a, b):
    return seg_seg(p, p, a, b)


def frame_distance(g1, g2):
    s1, r1 = frame_segments(g1)
    s2, r2 = frame_segments(g2)
    return min(seg_seg(a, b, c, d) for a, b in s1 for c, d in s2) - r1 - r2


def reach(g):
    """How far the worst perturbation moves any point of the frame (m): the shift plus the yaw about
    the centre acting on the frame's half diagonal."""
    half = math.hypot(g["size"][0] / 2.0 + BAR, g["size"][1] / 2.0 + BAR)
    b = g["perturbation_bound"]
    return math.hypot(b[0], b[1]) + 2.0 * half * math.sin(math.radians(b[2]) / 2.0)


def frame_z_range(g):
    _, v = axes(g)
    h = g["size"][1] / 2.0 + BAR
    w = g["size"][0] / 2.0 + BAR
    ext = abs(v[2]) * h + 0.0 * w  # the width axis is horizontal
    return g["center"][2] - ext, g["center"][2] + ext


def check(track):
    """Raises TrackError naming what is wrong: the start, a frame pair, a leg or the arena."""
    gates, order, start = track["gates"], track["order"], track["start"]
    names = list(gates)
    for n in names:
        g = gates[n]
        lo, hi = frame_z_range(g)
        if lo < 0.05:
            raise TrackError(f"gate {n}: its frame reaches {lo:.2f} m, below the floor clearance 0.05 m")
        if hi > ARENA["z_top"]:
            raise TrackError(f"gate {n}: its frame reaches {hi:.2f} m, above the arena's {ARENA['z_top']} m")
        for k, ax in ((0, "x"), (1, "y")):
            lim = ARENA[ax]
            if not lim[0] + 2.0 <= g["center"][k] <= lim[1] - 2.0:
                raise TrackError(f"gate {n}: {ax} = {g['center'][k]:.1f} m is outside the arena {lim}")
    for i, a in enumerate(names):
        for b in names[i + 1:]:
            ga, gb = gates[a], gates[b]
            za, zb = frame_z_range(ga), frame_z_range(gb)
            vertical_gap = max(zb[0] - za[1], za[0] - zb[1])  # a perturbation moves gates in x, y and yaw only
            if vertical_gap >= FRAME_CLEARANCE:
                continue
            d = frame_distance(ga, gb)
            need = FRAME_CLEARANCE + reach(ga) + reach(gb)
            if d < need:
                raise TrackError(f"frames of {a} and {b} are {d:.2f} m apart (need {need:.2f} m with the perturbation)")
    sp = start["position"]
    if sp[2] < 0.5:
        raise TrackError(f"start height {sp[2]:.2f} m is under 0.5 m")
    for n in names:
        segs, r = frame_segments(gates[n])
        d = min(point_seg(sp, a, b) for a, b in segs) - r - reach(gates[n])
        if d < START_CLEARANCE:
            raise TrackError(f"start is {d:.2f} m from gate {n}'s frame (need {START_CLEARANCE} m)")
    for k, ax in ((0, "x"), (1, "y")):
        if not ARENA[ax][0] <= sp[k] <= ARENA[ax][1]:
            raise TrackError(f"start {ax} = {sp[k]:.1f} m is outside the arena")
    seq = order * track["laps"]
    pts = [sp] + [gates[n]["center"] for n in seq]
    legs = [(pts[i], pts[i + 1], seq[i - 1] if i else None, seq[i]) for i in range(len(pts) - 1)]
    for a, b, na, nb in legs:
        for n in names:
            if n in (na, nb):
                continue
            segs, r = frame_segments(gates[n])
            g = gates[n]
            half = math.hypot(g["size"][0], g["size"][1]) / 2.0
            # The leg must miss the whole gate (frame and opening): distance to its centre and its bars.
            d_center = point_seg(g["center"], a, b)
            d_bars = min(seg_seg(a, b, c, e) for c, e in segs) - r - reach(g)
            if d_center < half + BAR + reach(g) or d_bars < LEG_CLEARANCE:
                raise TrackError(f"leg {na or 'start'} -> {nb} passes {min(d_center - half, d_bars):.2f} m "
                                 f"from gate {n}")


# --- drawing --------------------------------------------------------------------------------------

def rng_range(rng, r):
    return r[0] if r[0] == r[1] else rng.uniform(r[0], r[1])


def draw(family, seed):
    """One track of a family (a dict as written to the file), checked; redrawn from sub-seeds on failure."""
    spec = FAMILIES[family]
    last = None
    for attempt in range(200):
        rng = random.Random(f"{family}:{seed}:{attempt}")
        try:
            track = (draw_loop if spec.get("loop") else draw_chain)(spec, rng)
            track["name"] = f"{family}_{seed:04d}"
            track["family"] = family
            track["seed"] = seed
            check(track)
            return track
        except TrackError as e:
            last = e
    raise TrackError(f"family {family} seed {seed}: no valid track in 200 draws (last: {last})")


def gate(center, yaw, size, tilt=0.0, bound=None):
    yaw = math.atan2(math.sin(yaw), math.cos(yaw))  # (-180, 180] deg in the file
    g = {"center": [round(c, 3) for c in center], "yaw_deg": round(math.degrees(yaw), 2),
         "size": [round(size, 2), round(size, 2)], "perturbation_bound": list(bound or BOUND)}
    if abs(tilt) > 1e-9:
        g["tilt_deg"] = round(math.degrees(tilt), 2)
    return g


def draw_chain(spec, rng):
    n_target = rng.randint(*spec["gates"])
    psi = rng.uniform(-math.pi, math.pi)
    p = [0.0, 0.0, rng_range(rng, spec["z"])]
    gates, order = {}, []
    turn_sign = rng.choice((-1, 1))
    n_split = rng.randint(*spec.get("split_count", (1, 1))) if rng.random() < spec["split_s"] else 0
    split_at = sorted(rng.sample(range(1, n_target - 2), n_split)) if n_split else []
    dz_sign = rng.choice((-1, 1))
    tilt = 0.0  # the next gate's: it leans into the climb or dive of the leg that reaches it
    i = 0
    while len(order) < n_target:
        size = rng_range(rng, spec["size"])
        if i in split_at:
            # The upper gate here, then one straight below flown back (heading off the reverse by up to
            # split_yaw_deg): the drone pitches up and over, or dives and turns back, between them.
            low = rng_range(rng, spec["split_low"])
            up = [p[0], p[1], low + rng_range(rng, spec["split_gap"])]
            gates[f"G{len(order) + 1}"] = gate(up, psi, size)
            order.append(f"G{len(order) + 1}")
            psi += math.pi + math.radians(rng.uniform(-spec["split_yaw_deg"], spec["split_yaw_deg"]))
            p = [p[0], p[1], low]
            gates[f"G{len(order) + 1}"] = gate(p, psi, size)
            order.append(f"G{len(order) + 1}")
        else:
            gates[f"G{len(order) + 1}"] = gate(p, psi, size, tilt)
            order.append(f"G{len(order) + 1}")
        i += 1
        # The next gate: the heading change at this one, the bearing of the leg and the height.
        if spec.get("alternate"):
            turn = math.radians(rng_range(rng, spec["turn_deg"])) * (1 if i % 2 else -1) * turn_sign
        elif (spec.get("hairpin_every") and i % spec["hairpin_every"] == 0) or rng.random() < spec.get("hairpin_p", 0.0):
            turn = math.radians(rng_range(rng, spec["hairpin_deg"])) * rng.choice((-1, 1))
        else:
            s = turn_sign if rng.random() < spec.get("same_sign", 0.5) else -turn_sign
            turn = math.radians(rng_range(rng, spec["turn_deg"])) * s
        phi = turn / 2.0 + math.radians(rng.uniform(-10, 10))
        d = rng_range(rng, spec["dist"])
        if spec.get("dz_alternate"):
            dz = rng_range(rng, spec["dz"]) * dz_sign
            if not spec["z"][0] <= p[2] + dz <= spec["z"][1]:
                dz = -dz
            if rng.random() < 0.6:
                dz_sign = -dz_sign
        else:
            dz = rng_range(rng, spec["dz"])
        if not spec["z"][0] <= p[2] + dz <= spec["z"][1]:
            dz = -dz  # reflected at the height range, not clamped (a clamp piles gates on its limits)
        nz = min(spec["z"][1], max(spec["z"][0], p[2] + dz))
        tilt = 0.0
        if spec["tilt_deg"][1] > 0 and rng.random() < spec.get("tilt_p", 1.0):
            climb = math.atan2(nz - p[2], d)
            tilt = math.copysign(min(abs(climb) * 1.2, math.radians(rng_range(rng, spec["tilt_deg"]))), climb)
        p = [p[0] + d * math.cos(psi + phi), p[1] + d * math.sin(psi + phi), nz]
        psi += turn
    return finish(spec, rng, gates, order)


def finish(spec, rng, gates, order):
    """Centre the track in the arena, put the start behind the first gate, draw laps."""
    cx = sum(g["center"][0] for g in gates.values()) / len(gates)
    cy = sum(g["center"][1] for g in gates.values()) / len(gates)
    for g in gates.values():
        g["center"][0] = round(g["center"][0] - cx, 3)
        g["center"][1] = round(g["center"][1] - cy, 3)
    g1 = gates[order[0]]
    yaw = math.radians(g1["yaw_deg"]) + math.radians(rng.uniform(-20, 20))
    back = rng.uniform(5.0, 8.0)
    sz = min(2.0, max(1.0, g1["center"][2] - 0.5))
    start = [round(g1["center"][0] - back * math.cos(yaw), 3), round(g1["center"][1] - back * math.sin(yaw), 3),
             round(sz, 2)]
    to_g1 = sub(g1["center"], start)
    return {"gates": gates, "order": order, "laps": rng.randint(*spec["laps"]),
            "start": {"position": start, "yaw_deg": round(math.degrees(math.atan2(to_g1[1], to_g1[0])), 2)}}


def draw_loop(spec, rng):
    """A closed loop: gates on a randomly stretched ellipse, flown round (the last leg returns to the first)."""
    n = rng.randint(*spec["gates"])
    a, b = rng.uniform(9.0, 16.0), rng.uniform(7.0, 12.0)
    direction = rng.choice((-1, 1))
    gates, order = {}, []
    z0 = rng_range(rng, spec["z"])
    t0 = rng.uniform(0, 2 * math.pi)
    for k in range(n):
        t = t0 + direction * 2 * math.pi * (k + rng.uniform(-0.15, 0.15)) / n
        c = [a * math.cos(t), b * math.sin(t), min(spec["z"][1], max(spec["z"][0], z0 + rng_range(rng, spec["dz"])))]
        tangent = [-a * math.sin(t) * direction, b * math.cos(t) * direction]
        yaw = math.atan2(tangent[1], tangent[0]) + math.radians(rng.uniform(-10, 10))
        name = f"G{k + 1}"
        gates[name] = gate(c, yaw, rng_range(rng, spec["size"]))
        order.append(name)
    for k in range(n):  # the loop closes: the last gate to the first is a leg too
        d = math.dist(gates[order[k]]["center"], gates[order[(k + 1) % n]]["center"])
        if not spec["dist"][0] <= d <= spec["dist"][1]:
            raise TrackError(f"loop gates {order[k]} and {order[(k + 1) % n]} are {d:.1f} m apart")
    return finish(spec, rng, gates, order)


def to_yaml(track):
    lines = [f"# Generated by scripts/generate_tracks.py --family {track['family']} --seeds {track['seed']} "
             f"({FAMILIES[track['family']]['doc']}).",
             "course:", f"  name: {track['name']}", f"  laps: {track['laps']}", "  timeout: 120.0",
             "  gate_width: 0.3",
             "  start: {position: [%s], yaw_deg: %s}" % (", ".join(str(v) for v in track["start"]["position"]),
                                                         track["start"]["yaw_deg"]),
             "  order: [%s]" % ", ".join(track["order"]), "  gates:"]
    for n, g in track["gates"].items():
        extra = f", tilt_deg: {g['tilt_deg']}" if "tilt_deg" in g else ""
        lines.append(f"    {n}: {{center: [{', '.join(str(v) for v in g['center'])}], yaw_deg: {g['yaw_deg']}{extra}, "
                     f"size: [{g['size'][0]}, {g['size'][1]}], "
                     f"perturbation_bound: [{', '.join(str(v) for v in g['perturbation_bound'])}]}}")
    return "\n".join(lines) + "\n"


def parse_seeds(s):
    try:
        if ":" in s:
            a, b = (int(v) for v in s.split(":"))
            if b < a or a < 0:
                raise ValueError
            return list(range(a, b + 1))
        return [int(v) for v in s.split(",")]
    except ValueError:
        raise SystemExit(f"generate_tracks: --seeds '{s}' is not A:B or a,b,c of seeds >= 0")


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--family", default="mixed", help="a family, or 'all' (one sub-folder each): " + ", ".join(FAMILIES))
    ap.add_argument("--seeds", default="0:9", help="A:B or a,b,c (train 0-999, held out 1000-1999)")
    ap.add_argument("--out", help="folder to write <family>_<seed>.yaml into")
    ap.add_argument("--list", action="store_true", help="print the families and their parameters")
    args = ap.parse_args()
    if args.list:
        for f, s in FAMILIES.items():
            print(f"{f}: {s['doc']}")
            print("   " + ", ".join(f"{k}={v}" for k, v in s.items() if k != "doc"))
        return 0
    families = list(FAMILIES) if args.family == "all" else [args.family]
    for f in families:
        if f not in FAMILIES:
            raise SystemExit(f"generate_tracks: unknown family '{f}' (one of {', '.join(FAMILIES)}, all)")
    if not args.out:
        raise SystemExit("generate_tracks: --out FOLDER is needed")
    seeds = parse_seeds(args.seeds)
    for f in families:
        out = os.path.join(args.out, f) if args.family == "all" else args.out
        os.makedirs(out, exist_ok=True)
        for k, s in enumerate(seeds):
            try:
                t = draw(f, s)
            except TrackError as e:
                raise SystemExit(f"generate_tracks: {e}")
            with open(os.path.join(out, f"{t['name']}.yaml"), "w") as fh:
                fh.write(to_yaml(t))
            if len(seeds) > 20 and (k + 1) % max(1, len(seeds) // 5) == 0:
                print(f"generate_tracks: {f}: {k + 1}/{len(seeds)} tracks", file=sys.stderr)
        print(f"generate_tracks: {len(seeds)} {f} tracks (seeds {seeds[0]}..{seeds[-1]}) in {out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
