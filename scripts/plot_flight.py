#!/usr/bin/python3
"""Plot flights written by circle_experiment --csv: one PNG per CSV (beside it, or in --out).

Top view of reference vs flown path, position error per axis and 3-D over time,
and the commanded collective thrust.
    scripts/plot_flight.py flight.csv [more.csv ...] [--out docs/figures]
"""
import argparse
import csv
import math
import os

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def load(path):
    with open(path) as f:
        rows = list(csv.DictReader(f))
    if not rows:
        raise SystemExit(f"{path}: no data rows")
    return {k: [float(r[k]) for r in rows] for k in rows[0]}


def plot(path, out_dir):
    d = load(path)
    t = d["t"]
    err = [math.sqrt(x * x + y * y + z * z) for x, y, z in zip(d["err_x"], d["err_y"], d["err_z"])]
    fig, ax = plt.subplots(1, 3, figsize=(16, 5))
    ax[0].plot(d["ref_x"], d["ref_y"], "k--", lw=1, label="reference")
    ax[0].plot(d["x"], d["y"], "C0", lw=1, label="flown")
    ax[0].set_aspect("equal")
    ax[0].set_xlabel("x [m]")
    ax[0].set_ylabel("y [m]")
    ax[0].set_title("top view")
    ax[0].legend()
    for k, c in (("err_x", "C0"), ("err_y", "C1"), ("err_z", "C2")):
        ax[1].plot(t, d[k], c, lw=0.8, label=k[-1])
    ax[1].plot(t, err, "k", lw=1, label="|e| 3-D")
    ax[1].set_xlabel("t [s]")
    ax[1].set_ylabel("position error (flown - reference) [m]")
    ax[1].set_title("tracking error")
    ax[1].legend()
    ax[1].grid(alpha=0.3)
    speed = [math.sqrt(a * a + b * b + c * c) for a, b, c in zip(d["vx"], d["vy"], d["vz"])]
    ax[2].plot(t, d["thrust"], "C3", lw=0.8, label="thrust [N]")
    ax[2].plot(t, speed, "C0", lw=0.8, label="speed [m/s]")
    ax[2].set_xlabel("t [s]")
    ax[2].set_title("command and speed")
    ax[2].legend()
    ax[2].grid(alpha=0.3)
    name = os.path.splitext(os.path.basename(path))[0]
    fig.suptitle(name)
    fig.tight_layout()
    out = os.path.join(out_dir or os.path.dirname(os.path.abspath(path)), name + ".png")
    fig.savefig(out, dpi=90)
    plt.close(fig)
    print(out)


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("csv", nargs="+")
    p.add_argument("--out", help="directory for the PNGs (default: beside each CSV)")
    a = p.parse_args()
    if a.out:
        os.makedirs(a.out, exist_ok=True)
    for f in a.csv:
        plot(f, a.out)


if __name__ == "__main__":
    main()
