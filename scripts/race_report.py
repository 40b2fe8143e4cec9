#!/usr/bin/python3
"""Race report: PNG figures and a markdown summary from a race bag or from batch-racer results.

Bag (roslaunch drone_racing race.launch record:=true [bag:=FILE]):
    scripts/race_report.py ~/.ros/race.bag [--out DIR] [--gates-file FILE] [--course FILE | --nominal FILE --challenge FILE]
  -> DIR/<bag>_top.png    top view: nominal gates (grey), true gates (--gates-file: gate_locations_*.yaml or
                          perturbed_gates_*.yaml, green), last gate estimates (dashed), flown path by speed
     DIR/<bag>_speed.png  ground-truth and reference speed over time
     DIR/<bag>_error.png  tracking error per axis over time (ground truth - reference, matched by stamp:
                          ground truth linearly interpolated at each reference stamp)
  and prints (markdown, in the style of the thesis's tables 8.1-8.4) max and mean absolute tracking error
  per axis, max and mean speed, and the race outcome from /drone_racing/race_status.
  Topics read: /uav/ground_truth/odometry, /drone_racing/reference (required), /drone_racing/odometry,
  /drone_racing/race_status, /drone_racing/gate_estimates (optional).

Results (batch_racer --out DIR, or one race.launch results YAML):
    scripts/race_report.py DIR_OR_YAML [--out DIR] [--per-race]
  -> DIR/results_lap_times.png  lap-time histogram of completed races
     DIR/results_outcomes.png   outcome counts
  and prints outcome counts and lap-time / score / speed statistics (markdown); --per-race adds a row per race.

Campaign (scripts/campaign.py --out FILE.csv, or batch_racer --csv FILE.csv):
    scripts/race_report.py results/campaign.csv [--out DIR] [--course FILE | --nominal FILE --challenge FILE]
  -> DIR/<csv>_lap_times.png  lap-time histogram of completed races (one per settings entry if several)
     DIR/<csv>_outcomes.png   outcome counts (grouped by settings entry if several)
     DIR/<csv>_failures.png   where the failures happen: top view of the nominal gates and the course
                              start -> gate 1 -> ... -> gate N; each race that did not complete is counted on
                              the segment it was flying when it stopped: the one leading to the gate after the
                              last gate it passed (from gate_times; gates_passed if the table has none)
  and prints outcome counts (per settings entry), lap-time statistics and the failures per segment.

Tracks (batch_racer --courses DIR --csv FILE.csv: a table of several courses, e.g. generated tracks):
    scripts/race_report.py tracks.csv [--courses DIR | --bounds FILE] [--out DIR]
  prints per family (the generator's, from each course's name) the races with every gate, the median lap, the
  median of lap / point-mass bound of the race's draw (point_mass_bound: computed for each track's file in
  --courses and each seeded draw of the table, or read from --bounds FILE, point_mass_bound's --csv), the
  failure table (what ended each lost race: collision with a split-S's upper or lower gate or another gate,
  which bar of its frame, the ground, a timeout, a skipped gate) and one line per lost race (the moment: speed,
  distance to the reference, gate estimate error, whether the gate had been seen).

--out defaults to the bag's (or results folder's, or table's) directory. Exit status 1 on unreadable input.
"""
import argparse
import glob
import math
import os
import subprocess
import sys

import numpy as np
import yaml

import course_file
from alphapilot_data import data_file

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.collections import LineCollection  # noqa: E402

OUTCOMES = {0: "running", 1: "completed", 2: "collision", 3: "timeout", 4: "interrupted", 5: "waiting"}


class InputError(Exception):
    pass


def save_top_view(fig, ax, title, path):
    """The common finish of a top-view figure (equal axes in metres, grid, legend), saved to path."""
    ax.set_aspect("equal")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.grid(alpha=0.3)
    ax.legend(loc="best", fontsize=8)
    ax.set_title(title)
    fig.savefig(path, dpi=120, bbox_inches="tight")
    plt.close(fig)
    return path


# ----------------------------------------------------------------------------------------------- gates
def load_yaml(path):
    try:
        with open(path) as f:
            return yaml.safe_load(f)
    except (OSError, yaml.YAMLError) as e:
        raise InputError(f"{path}: {e}")


def corners_of(path, name, value, key):
    c = np.asarray(value.get(key) if isinstance(value, dict) else None, dtype=float)
    if c.shape != (4, 3) or not np.all(np.isfinite(c)):
        raise InputError(f"{path}: {name}.{key} is not 4 finite [x, y, z] corners: {value!r}")
    return c


def load_nominal(path):
    data = load_yaml(path)
    if not isinstance(data, dict) or not data:
        raise InputError(f"{path}: expected a map of gates")
    return {n: corners_of(path, n, v, "nominal_location") for n, v in data.items()}


def load_course(args):
    """(race order, {gate: 4x3 nominal corners}, start [x, y, z] or None): --course, else the pair."""
    if args.course:
        try:
            _, start, order, gates, _ = course_file.load(args.course, args.data)
        except (course_file.CourseError, KeyError, TypeError, OSError) as e:
            raise InputError(f"{args.course}: {e}")
        return order, {n: np.asarray(c, dtype=float) for n, c in gates.items()}, start
    challenge = load_yaml(data_file(args.challenge, args.data)) or {}
    init = (challenge.get("flightgoggles_uav_dynamics") or {}).get("init_pose")
    return list(challenge.get("gate_names", [])), load_nominal(data_file(args.nominal, args.data)), init


def load_true_gates(path, nominal):
    """gate_locations_*.yaml (Gate: {location: corners}) or perturbed_gates_*.yaml (Gate: 'dx,dy,dz')."""
    data = load_yaml(path)
    if not isinstance(data, dict) or not data:
        raise InputError(f"{path}: expected a map of gates")
    out = {}
    for n, v in data.items():
        if isinstance(v, dict):
            out[n] = corners_of(path, n, v, "location")
            continue
        try:
            d = np.array([float(x) for x in str(v).split(",")])
        except ValueError:
            d = np.array([])
        if d.shape != (3,) or not np.all(np.isfinite(d)):
            raise InputError(f"{path}: {n}: '{v}' is neither {{location: corners}} nor 'dx,dy,dz'")
        if n not in nominal:
            raise InputError(f"{path}: {n} is not in the nominal gate file")
        out[n] = nominal[n] + d
    return out


def cyclic(c):
    """Corners in outline order (some gates list them UL, UR, LL, LR)."""
    ctr = c.mean(axis=0)
    u = c[1] - c[0]
    u /= np.linalg.norm(u)
    n = np.cross(u, c[2] - c[0])
    n /= np.linalg.norm(n)
    w = np.cross(n, u)
    ang = [math.atan2((p - ctr) @ w, (p - ctr) @ u) for p in c]
    o = c[np.argsort(ang)]
    return np.vstack([o, o[:1]])


def draw_gates(ax, gates, race, style, label):
    first = True
    for n, c in gates.items():
        o = cyclic(c)
        in_race = n in race
        ax.plot(o[:, 0], o[:, 1], color=style["color"], ls=style.get("ls", "-"),
                lw=style["lw"] * (1.0 if in_race else 0.5), alpha=1.0 if in_race else 0.4,
                label=label if first else None, zorder=style.get("z", 2))
        first = False
        if in_race and style.get("names"):
            ctr = c.mean(axis=0)
            ax.annotate(f"{race.index(n) + 1}:{n}", ctr[:2], fontsize=7, color="0.3",
                        xytext=(4, 4), textcoords="offset points")


# ------------------------------------------------------------------------------------------------- bag
def read_bag(path):
    import rosbag  # Debian python3-rosbag; message classes come from the bag's own definitions

    d = {"truth": [], "ref": [], "est": [], "status": [], "gates": None}
    topics = ["/uav/ground_truth/odometry", "/drone_racing/reference", "/drone_racing/odometry",
              "/drone_racing/race_status", "/drone_racing/gate_estimates"]
    try:
        bag = rosbag.Bag(path)
    except Exception as e:  # rosbag raises ROSBagException, OSError, ...
        raise InputError(f"{path}: cannot open bag: {e}")
    with bag:
        for topic, m, t in bag.read_messages(topics=topics):
            if topic == "/uav/ground_truth/odometry" or topic == "/drone_racing/odometry":
                p, v = m.pose.pose.position, m.twist.twist.linear
                row = (m.header.stamp.to_sec(), p.x, p.y, p.z, v.x, v.y, v.z)
                d["truth" if topic.startswith("/uav") else "est"].append(row)
            elif topic == "/drone_racing/reference":
                p, v = m.position, m.velocity
                d["ref"].append((m.header.stamp.to_sec(), p.x, p.y, p.z, v.x, v.y, v.z))
            elif topic == "/drone_racing/race_status":
                d["status"].append(m)
            else:
                d["gates"] = m
    for k in ("truth", "ref", "est"):
        a = np.array(d[k], dtype=float).reshape(-1, 7)
        d[k] = a[np.argsort(a[:, 0], kind="stable")] if len(a) else a
    if len(d["truth"]) < 2:
        raise InputError(f"{path}: fewer than 2 messages on /uav/ground_truth/odometry")
    if len(d["ref"]) < 1:
        raise InputError(f"{path}: no messages on /drone_racing/reference")
    return d


def tracking_error(truth, ref):
    """Ground truth linearly interpolated at each reference stamp inside the truth's span."""
    t = truth[:, 0]
    keep = (ref[:, 0] >= t[0]) & (ref[:, 0] <= t[-1])
    r = ref[keep]
    if len(r) == 0:
        raise InputError("no reference stamp falls inside the ground-truth time span")
    tp = np.column_stack([np.interp(r[:, 0], t, truth[:, k]) for k in (1, 2, 3)])
    return r[:, 0], tp - r[:, 1:4]


def markdown_table(header, rows):
    out = ["| " + " | ".join(header) + " |", "|" + "|".join("---" for _ in header) + "|"]
    out += ["| " + " | ".join(str(c) for c in row) + " |" for row in rows]
    return "\n".join(out)


def bag_report(args):
    d = read_bag(args.input)
    truth, ref = d["truth"], d["ref"]
    # Report over the racing part: from the first reference to the last (finish), ground truth included.
    t_start, t_end = ref[0, 0], ref[-1, 0]
    if d["status"]:
        fin = [s for s in d["status"] if s.finished and s.header.stamp.to_sec() > 0]
        if fin:
            t_end = min(t_end, fin[0].header.stamp.to_sec())
    race = (truth[:, 0] >= t_start) & (truth[:, 0] <= t_end)
    if race.sum() < 2:
        race = np.ones(len(truth), dtype=bool)
    tr = truth[race]
    speed = np.linalg.norm(tr[:, 4:7], axis=1)
    t_err, err = tracking_error(truth, ref[(ref[:, 0] >= t_start) & (ref[:, 0] <= t_end)])
    t0 = t_start

    base = os.path.splitext(os.path.basename(args.input))[0]
    out_dir = args.out or os.path.dirname(os.path.abspath(args.input))
    os.makedirs(out_dir, exist_ok=True)
    race_names, nominal, _ = load_course(args)
    true_gates = load_true_gates(args.gates_file, nominal) if args.gates_file else None
    files = []

    # top view
    fig, ax = plt.subplots(figsize=(9, 11))
    draw_gates(ax, nominal, race_names, {"color": "0.55", "lw": 2.0, "names": true_gates is None}, "nominal gates")
    if true_gates:
        draw_gates(ax, true_gates, race_names, {"color": "tab:green", "lw": 2.5, "names": True, "z": 3},
                   "true gates")
    if d["gates"] is not None and d["gates"].gates:
        est = {g.name: np.array([[c.x, c.y, c.z] for c in g.corners]) for g in d["gates"].gates
               if len(g.corners) == 4}
        draw_gates(ax, est, race_names, {"color": "tab:orange", "lw": 1.5, "ls": "--", "z": 4},
                   "gate estimates (last)")
    ax.plot(ref[:, 1], ref[:, 2], color="k", lw=0.6, ls=":", label="reference", zorder=5)
    pts = tr[:, 1:3].reshape(-1, 1, 2)
    lc = LineCollection(np.concatenate([pts[:-1], pts[1:]], axis=1), cmap="coolwarm", zorder=6)
    lc.set_array(speed[:-1])
    lc.set_linewidth(2.0)
    ax.add_collection(lc)
    fig.colorbar(lc, ax=ax, shrink=0.6, label="speed [m/s]")
    ax.plot(tr[0, 1], tr[0, 2], "k^", ms=8, label="start", zorder=7)
    files.append(save_top_view(fig, ax, f"{base}: top view", os.path.join(out_dir, f"{base}_top.png")))

    # speed
    fig, ax = plt.subplots(figsize=(10, 4))
    ax.plot(tr[:, 0] - t0, speed, "C0", lw=1, label="ground truth")
    rr = ref[(ref[:, 0] >= t_start) & (ref[:, 0] <= t_end)]
    ax.plot(rr[:, 0] - t0, np.linalg.norm(rr[:, 4:7], axis=1), "k--", lw=0.8, label="reference")
    ax.set_xlabel("t - first reference [s]")
    ax.set_ylabel("speed [m/s]")
    ax.grid(alpha=0.3)
    ax.legend()
    ax.set_title(f"{base}: speed")
    files.append(os.path.join(out_dir, f"{base}_speed.png"))
    fig.savefig(files[-1], dpi=120, bbox_inches="tight")
    plt.close(fig)

    # tracking error
    fig, ax = plt.subplots(figsize=(10, 4))
    for k, (axis, c) in enumerate(zip("xyz", ("C0", "C1", "C2"))):
        ax.plot(t_err - t0, err[:, k], c, lw=0.8, label=axis)
    ax.plot(t_err - t0, np.linalg.norm(err, axis=1), "k", lw=1, label="|e| 3-D")
    ax.set_xlabel("t - first reference [s]")
    ax.set_ylabel("ground truth - reference [m]")
    ax.grid(alpha=0.3)
    ax.legend()
    ax.set_title(f"{base}: tracking error")
    files.append(os.path.join(out_dir, f"{base}_error.png"))
    fig.savefig(files[-1], dpi=120, bbox_inches="tight")
    plt.close(fig)

    # summary
    a = np.abs(err)
    n3 = np.linalg.norm(err, axis=1)
    print(f"## Race report: {args.input}\n")
    if d["status"]:
        s = d["status"][-1]
        lap = f"{s.lap_time:.3f} s" if OUTCOMES.get(s.outcome) == "completed" else "-"
        print(f"Outcome **{OUTCOMES.get(s.outcome, s.outcome)}**, {s.gates_passed} of {s.gates_total} gates, "
              f"lap time {lap}, score {s.score:.3f}, race time {s.race_time:.3f} s.\n")
    print(f"{len(t_err)} reference samples over {t_err[-1] - t_err[0]:.2f} s, ground truth at "
          f"{(len(truth) - 1) / max(truth[-1, 0] - truth[0, 0], 1e-9):.0f} Hz.\n")
    print("Tracking error (ground truth - reference):\n")
    print(markdown_table(["", "x", "y", "z", "3-D"], [
        ["max abs error [m]"] + [f"{a[:, k].max():.3f}" for k in range(3)] + [f"{n3.max():.3f}"],
        ["mean abs error [m]"] + [f"{a[:, k].mean():.3f}" for k in range(3)] + [f"{n3.mean():.3f}"],
    ]))
    print("\nSpeed (ground truth):\n")
    print(markdown_table(["max speed [m/s]", "mean speed [m/s]"], [[f"{speed.max():.2f}", f"{speed.mean():.2f}"]]))
    if len(d["est"]):
        te, ee = tracking_error(truth, d["est"])
        ne = np.linalg.norm(ee, axis=1)
        print(f"\nEstimator (/drone_racing/odometry - ground truth): max {ne.max():.3f} m, mean {ne.mean():.3f} m.")
    print("\nFigures: " + ", ".join(files))
    return 0


# --------------------------------------------------------------------------------------------- results
def results_report(args):
    if os.path.isdir(args.input):
        paths = sorted(glob.glob(os.path.join(args.input, "*.yaml")))
        out_dir = args.out or args.input
    else:
        paths = [args.input]
        out_dir = args.out or os.path.dirname(os.path.abspath(args.input))
    races = []
    for p in paths:
        r = load_yaml(p)
        if not isinstance(r, dict) or ("outcome" not in r and "Result" not in r):
            print(f"race_report: skipping {p}: not a results YAML (no outcome/Result key)", file=sys.stderr)
            continue
        outcome = str(r.get("outcome") or {"Challenge Completed": "completed", "Timed out": "timeout",
                                           "Collision": "collision", "Interrupted": "interrupted"}
                      .get(r.get("Result"), str(r.get("Result")).lower()))
        lap = r.get("lap_time")
        lap = float(lap) if lap is not None and outcome == "completed" else float("nan")
        races.append({"file": os.path.basename(p), "race": r.get("race", os.path.splitext(os.path.basename(p))[0]),
                      "outcome": outcome, "lap": lap, "score": float(r.get("score", float("nan"))),
                      "max_speed": float(r.get("max_speed", float("nan"))),
                      "mean_speed": float(r.get("mean_speed", float("nan"))),
                      "gates": int(r.get("gates_passed", 0)), "collision_with": r.get("collision_with", "")})
    if not races:
        raise InputError(f"{args.input}: no results YAMLs")
    os.makedirs(out_dir, exist_ok=True)
    laps = np.array([r["lap"] for r in races if r["outcome"] == "completed"])
    counts = {}
    for r in races:
        counts[r["outcome"]] = counts.get(r["outcome"], 0) + 1
    files = []

    fig, ax = plt.subplots(figsize=(7, 4))
    if len(laps):
        ax.hist(laps, bins=max(5, min(30, len(laps) // 3)), color="C0", edgecolor="k")
        ax.axvline(np.median(laps), color="k", ls="--", lw=1, label=f"median {np.median(laps):.2f} s")
        ax.legend()
    else:
        ax.text(0.5, 0.5, "no completed race", ha="center", va="center", transform=ax.transAxes)
    ax.set_xlabel("lap time [s]")
    ax.set_ylabel("races")
    ax.set_title(f"lap times: {len(laps)} of {len(races)} races completed")
    files.append(os.path.join(out_dir, "results_lap_times.png"))
    fig.savefig(files[-1], dpi=120, bbox_inches="tight")
    plt.close(fig)

    fig, ax = plt.subplots(figsize=(6, 4))
    names = sorted(counts, key=lambda k: (k != "completed", k))
    colours = {"completed": "tab:green", "collision": "tab:red", "timeout": "tab:orange"}
    bars = ax.bar(names, [counts[k] for k in names], color=[colours.get(k, "tab:gray") for k in names])
    ax.bar_label(bars)
    ax.set_ylabel("races")
    ax.set_title(f"outcomes of {len(races)} races")
    files.append(os.path.join(out_dir, "results_outcomes.png"))
    fig.savefig(files[-1], dpi=120, bbox_inches="tight")
    plt.close(fig)

    def stats(x):
        x = np.asarray([v for v in x if math.isfinite(v)])
        return ["-"] * 4 if len(x) == 0 else [f"{x.min():.2f}", f"{np.median(x):.2f}", f"{x.mean():.2f}", f"{x.max():.2f}"]

    print(f"## Results: {args.input} ({len(races)} races)\n")
    print(markdown_table(["outcome", "races", "share"],
                         [[k, counts[k], f"{100.0 * counts[k] / len(races):.1f} %"] for k in names]))
    print()
    print(markdown_table(["", "min", "median", "mean", "max"], [
        ["lap time [s] (completed)"] + stats(laps),
        ["score"] + stats([r["score"] for r in races]),
        ["max speed [m/s]"] + stats([r["max_speed"] for r in races]),
        ["mean speed [m/s]"] + stats([r["mean_speed"] for r in races]),
    ]))
    coll = {}
    for r in races:
        if r["outcome"] == "collision" and r["collision_with"]:
            coll[r["collision_with"]] = coll.get(r["collision_with"], 0) + 1
    if coll:
        print("\nCollisions with: " + ", ".join(f"{k} ({v})" for k, v in sorted(coll.items(), key=lambda kv: -kv[1])))
    if args.per_race:
        print()
        print(markdown_table(["race", "outcome", "gates", "lap time [s]", "score", "max speed [m/s]"], [
            [r["race"], r["outcome"], r["gates"], "-" if not math.isfinite(r["lap"]) else f"{r['lap']:.3f}",
             f"{r['score']:.3f}", f"{r['max_speed']:.2f}"] for r in races]))
    print("\nFigures: " + ", ".join(files))
    return 0


# -------------------------------------------------------------------------------------------- campaign
def stop_segment(row):
    """Segment a race was on when it stopped: k = index of the gate after the last one passed (0: start ->
    gate 1, number of gates: after the last gate)."""
    times = str(row.get("gate_times", "") or "")
    if times:
        passed = [i for i, t in enumerate(times.split(";")) if t.strip().lower() != "nan"]
        return passed[-1] + 1 if passed else 0
    return int(row["gates_passed"])


def failure_name(row):
    """A lost race's failure class: 'collision split-S lower bottom', 'collision other left', 'ground', ..."""
    kind = str(row.get("failure", "") or "")
    if kind in ("", "nan"):
        return ""
    if kind == "collision":
        role = str(row.get("failure_role", "") or "")
        role = "split-S " + role if role not in ("", "nan") else "gate"
        return f"collision {role} {row.get('failure_side', '')} bar"
    return kind


POINT_MASS_BOUND = [os.path.join(os.path.dirname(os.path.realpath(__file__)), "point_mass_bound"),  # install space
                    os.path.join(course_file.REPO, ".ws", "devel", "lib", "drone_racing", "point_mass_bound")]


def draw_key(course, kind, seed, file):
    """A race's track and draw, as batch_racer's and point_mass_bound's tables name them (a draw's file by its folder
    and name: the two sets of official draws share file names)."""
    file = "" if not isinstance(file, str) else os.path.join(*os.path.normpath(file).split(os.sep)[-2:])
    return str(course), str(kind), int(seed) if kind == "seed" else 0, file


def point_mass_bounds(args, df):
    """{draw_key: point-mass bound [s]}: from --bounds (point_mass_bound --csv), else computed by point_mass_bound
    for the table's courses (files in --courses) and seeded draws; {} without either."""
    import pandas as pd
    path = args.bounds
    if not path and args.courses:
        tool = next((t for t in POINT_MASS_BOUND if os.access(t, os.X_OK)), None)
        if tool is None:
            raise InputError("point_mass_bound is not built (scripts/build.sh); or give --bounds FILE")
        seeds = sorted({int(s) for k, s in zip(df["kind"], df["seed"]) if k == "seed"})
        if not seeds:
            raise InputError("--courses computes bounds for seeded draws only; give --bounds FILE")
        path = os.path.join(args.out or os.path.dirname(os.path.abspath(args.input)), "point_mass_bounds.csv")
        print(f"(point-mass bounds of {df['course'].nunique()} tracks x {len(seeds)} draws -> {path})\n", flush=True)
        r = subprocess.run([tool, "--courses", args.courses, "--seeds", ",".join(map(str, seeds)), "--csv", path,
                            "--quiet", "--data", args.data], capture_output=True, text=True)
        if r.returncode not in (0, 3):
            raise InputError(f"point_mass_bound failed: {r.stderr.strip()}")
    if not path:
        return {}
    try:
        b = pd.read_csv(path, keep_default_na=False)
        converged = pd.to_numeric(b["converged"], errors="coerce").fillna(0) > 0  # a row cut short: none
        return {draw_key(r.course, r.kind, r.seed, r.file): float(r.bound) for r, ok in zip(b.itertuples(), converged) if ok}
    except (OSError, KeyError, ValueError, pd.errors.ParserError) as e:
        raise InputError(f"{path}: not a point_mass_bound --csv table ({e})")


def tracks_report(args, df):
    df = df.copy()
    df["family"] = df["family"].astype(str)
    bound = point_mass_bounds(args, df)
    every = (df.outcome == "completed") & (df.all_gates == 1)
    keys = [draw_key(r.course, r.kind, r.seed, r.file) for r in df.itertuples()]
    df["ratio"] = [r.lap_time / bound[k] if k in bound and e else float("nan")
                   for r, k, e in zip(df.itertuples(), keys, every)]
    df["failure_class"] = [failure_name(r) for _, r in df.iterrows()]
    print(f"## Tracks: {args.input} ({len(df)} races, {df['course'].nunique()} tracks)\n")
    rows = []
    for fam, part in df.groupby("family", sort=True):
        ok = every[part.index]
        laps = part.lap_time[ok]
        rows.append([fam, part["course"].nunique(), len(part), f"{int(ok.sum())} ({100.0 * ok.mean():.1f} %)",
                     f"{laps.median():.2f}" if len(laps) else "-",
                     f"{part.ratio.median():.3f}" if part.ratio.notna().any() else "-"])
    print(markdown_table(["family", "tracks", "races", "every gate", "median lap [s]", "median lap / point-mass bound"],
                         rows))
    lost = df[~every]
    if len(lost):
        classes = sorted(lost.failure_class.unique())
        print("\nWhat ended the races lost (per family):\n")
        table = [[fam] + [int((part.failure_class == c).sum()) for c in classes]
                 for fam, part in lost.groupby("family", sort=True)]
        print(markdown_table(["family"] + classes, table))
        print("\nEach lost race:\n")
        table = []
        for _, r in lost.iterrows():
            table.append([r["race"], r["failure_class"], r.get("failure_gate", ""), f"{r.get('failure_speed', float('nan')):.1f}",
                          f"{r.get('failure_tracking_error', float('nan')):.2f}",
                          f"{r.get('failure_gate_error', float('nan')):.2f}",
                          "yes" if int(r.get("failure_gate_seen", 0) or 0) else "no"])
        print(markdown_table(["race", "what", "gate", "speed [m/s]", "off the reference [m]", "gate estimate error [m]",
                              "gate seen"], table))
    return 0


def campaign_report(args):
    from campaign import CampaignError, counts, read_table  # pandas only in this mode
    try:
        df = read_table(args.input)
    except CampaignError as e:
        raise InputError(str(e))
    if "course" in df.columns and (df["course"].nunique() > 1 or args.bounds):
        return tracks_report(args, df)
    missing = [c for c in ("outcome", "gates_passed", "gates_total", "all_gates", "lap_time") if c not in df.columns]
    if missing:
        raise InputError(f"{args.input}: not a campaign or batch_racer --csv table (no column {', '.join(missing)})")
    if df.empty:
        raise InputError(f"{args.input}: no races")
    out_dir = args.out or os.path.dirname(os.path.abspath(args.input))
    os.makedirs(out_dir, exist_ok=True)
    base = os.path.splitext(os.path.basename(args.input))[0]
    race_names, nominal, init = load_course(args)
    where = args.course or args.challenge
    unknown = [n for n in race_names if n not in nominal]
    if not race_names or unknown:
        raise InputError(f"{where}: gate_names {race_names} empty or not all in the nominal gates ({unknown})")
    totals = sorted(df.gates_total.unique())
    if totals != [len(race_names)]:
        raise InputError(f"{args.input}: races of {totals} gates, but the course lists {len(race_names)}")
    if "name" not in df.columns:
        df["name"] = ""
    groups = list(dict.fromkeys(df["name"]))  # settings entries in table order
    files = []

    # lap-time histogram
    fig, ax = plt.subplots(figsize=(7, 4))
    done = df[df.outcome == "completed"]
    laps = done.lap_time.dropna()
    if len(laps):
        bins = np.linspace(laps.min(), laps.max() + 1e-6, max(5, min(30, len(laps) // 3)) + 1)
        for k, g in enumerate(groups):
            x = done.lap_time[done["name"] == g].dropna()
            label = f"{g}: median {x.median():.2f} s" if len(groups) > 1 and len(x) else None
            ax.hist(x, bins=bins, color=f"C{k}", edgecolor="k", alpha=0.6 if len(groups) > 1 else 1.0,
                    histtype="stepfilled" if len(groups) > 1 else "bar", label=label)
        if len(groups) == 1:
            ax.axvline(laps.median(), color="k", ls="--", lw=1, label=f"median {laps.median():.2f} s")
        ax.legend(fontsize=8)
    else:
        ax.text(0.5, 0.5, "no completed race", ha="center", va="center", transform=ax.transAxes)
    ax.set_xlabel("lap time [s]")
    ax.set_ylabel("races")
    ax.set_title(f"lap times: {len(done)} of {len(df)} races completed")
    files.append(os.path.join(out_dir, f"{base}_lap_times.png"))
    fig.savefig(files[-1], dpi=120, bbox_inches="tight")
    plt.close(fig)

    # outcome counts
    names = sorted(df.outcome.unique(), key=lambda k: (k != "completed", k))
    colours = {"completed": "tab:green", "collision": "tab:red", "timeout": "tab:orange"}
    fig, ax = plt.subplots(figsize=(max(6, 1.5 * len(names) * len(groups)), 4))
    width = 0.8 / len(groups)
    for k, g in enumerate(groups):
        part = df[df["name"] == g]
        x = np.arange(len(names)) + (k - (len(groups) - 1) / 2) * width
        bars = ax.bar(x, [int((part.outcome == o).sum()) for o in names], width,
                      color=[colours.get(o, "tab:gray") for o in names] if len(groups) == 1 else f"C{k}",
                      label=str(g) if len(groups) > 1 else None, edgecolor="k")
        ax.bar_label(bars)
    ax.set_xticks(np.arange(len(names)), names)
    if len(groups) > 1:
        ax.legend(fontsize=8)
    ax.set_ylabel("races")
    ax.set_title(f"outcomes of {len(df)} races")
    files.append(os.path.join(out_dir, f"{base}_outcomes.png"))
    fig.savefig(files[-1], dpi=120, bbox_inches="tight")
    plt.close(fig)

    # failure map: per course segment, the races that stopped on it
    n = len(race_names)
    centres = [nominal[g].mean(axis=0)[:2] for g in race_names]
    points = [np.asarray(init[:2], dtype=float)] if init else [centres[0]]
    points += centres
    failed = df[df.outcome != "completed"]
    seg = {}  # segment -> rows
    for _, row in failed.iterrows():
        seg.setdefault(stop_segment(row), []).append(row)
    fig, ax = plt.subplots(figsize=(9, 11))
    draw_gates(ax, nominal, race_names, {"color": "0.55", "lw": 2.0, "names": True}, "nominal gates")
    path = np.array(points)
    ax.plot(path[:, 0], path[:, 1], color="0.7", lw=1, ls="--", zorder=1, label="course (gate centres)")
    ax.plot(path[0, 0], path[0, 1], "k^", ms=8, label="start", zorder=7)
    most = max([len(v) for v in seg.values()] + [1])
    cmap = plt.get_cmap("Reds")
    for k, rows in sorted(seg.items()):
        a, b = (path[k], path[k + 1]) if k < n else (path[n], path[n])
        colour = cmap(0.35 + 0.65 * len(rows) / most)
        ax.plot([a[0], b[0]], [a[1], b[1]], color=colour, lw=2 + 8 * len(rows) / most, solid_capstyle="round",
                zorder=5)
        ax.annotate(str(len(rows)), (a + b) / 2, fontsize=10, fontweight="bold", ha="center", va="center",
                    color="k", zorder=8, bbox={"boxstyle": "round", "fc": "w", "ec": colour})
    files.append(save_top_view(fig, ax, f"{base}: {len(failed)} of {len(df)} races did not complete; count per segment "
                               "where they stopped", os.path.join(out_dir, f"{base}_failures.png")))

    def lap(v):
        return "-" if not math.isfinite(v) else f"{v:.2f}"

    print(f"## Campaign: {args.input} ({len(df)} races)\n")
    rows = []
    for g in groups if len(groups) > 1 else [None]:
        c = counts(df if g is None else df[df["name"] == g])
        rows.append(([] if g is None else [g]) + [c["races"], c["completed"], c["all_gates"], c["collisions"],
                                                  c["timeouts"], c["other"], lap(c["lap_min"]),
                                                  lap(c["lap_median"]), lap(c["lap_max"])])
    print(markdown_table(([] if len(groups) == 1 else ["settings"]) +
                         ["races", "completed", "every gate", "collisions", "timeouts", "other",
                          "lap min [s]", "lap median [s]", "lap max [s]"], rows))
    if len(failed):
        print("\nWhere the races that did not complete stopped (segment flown when the race ended):\n")
        table = []
        for k, rs in sorted(seg.items()):
            frm = "start" if k == 0 else race_names[k - 1]
            to = race_names[k] if k < n else "(after the last gate)"
            out = [r["outcome"] for r in rs]
            hits = {}
            for r in rs:
                if r.get("collision_with"):
                    hits[r["collision_with"]] = hits.get(r["collision_with"], 0) + 1
            table.append([f"{k}: {frm} -> {to}", len(rs), out.count("collision"), out.count("timeout"),
                          len(rs) - out.count("collision") - out.count("timeout"),
                          ", ".join(f"{h} ({c})" for h, c in sorted(hits.items(), key=lambda kv: -kv[1])) or "-"])
        print(markdown_table(["segment", "failures", "collisions", "timeouts", "other", "hit"], table))
    print("\nFigures: " + ", ".join(files))
    return 0


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0], epilog=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("input", help="race bag, batch_racer --out folder, one results YAML, or a campaign CSV")
    ap.add_argument("--out", help="folder for the PNGs (default: beside the input)")
    ap.add_argument("--gates-file", help="true gates: gate_locations_*.yaml or perturbed_gates_*.yaml (bag mode)")
    ap.add_argument("--course", default="", help="course file (config/courses/); default: the --challenge/--nominal pair")
    ap.add_argument("--nominal", default="nominal_gate_locations.yaml",
                    help="nominal gate file (bag and campaign modes; relative: inside the AlphaPilot data folder)")
    ap.add_argument("--challenge", default="challenge_final.yaml",
                    help="challenge file with gate_names (bag and campaign modes; relative: inside the AlphaPilot "
                         "data folder)")
    ap.add_argument("--data", default="", help="AlphaPilot data folder (default: $DR_ALPHAPILOT_DATA or ../shared/alphapilot)")
    ap.add_argument("--per-race", action="store_true", help="results mode: one table row per race")
    ap.add_argument("--courses", default="", help="tracks mode: the folder of the table's course files (their "
                                                  "point-mass bounds are computed, a few seconds a track and draw)")
    ap.add_argument("--bounds", default="", help="tracks mode: point_mass_bound --csv of the table's tracks and draws "
                                                 "(instead of computing them)")
    args = ap.parse_args(argv)
    try:
        if not os.path.exists(args.input):
            raise InputError(f"{args.input}: no such file or folder")
        if os.path.isfile(args.input) and args.input.endswith(".bag"):
            return bag_report(args)
        if os.path.isfile(args.input) and args.input.endswith(".csv"):
            return campaign_report(args)
        return results_report(args)
    except InputError as e:
        print(f"race_report: {e}", file=sys.stderr)
        return 1


if __name__ == "__main__":
    sys.exit(main())
