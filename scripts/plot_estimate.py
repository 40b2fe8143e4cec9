#!/usr/bin/env python3
"""The state estimate against the truth along one race, from a batch_racer --log CSV of an ekf or vio race:
truth - estimate of position, velocity and attitude per axis with the estimator's own +-3 sigma.

    batch_racer --seeds 0 --estimator vio --log /tmp/race.csv
    /usr/bin/python3 scripts/plot_estimate.py /tmp/race.csv [--out docs/figures/vio_estimate.png]
Prints the RMSE of each block and the share of samples inside +-3 sigma (about 99.7 % if consistent)."""
import argparse
import csv
import math
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

BLOCKS = [("p", "position [m]", 1.0), ("v", "velocity [m/s]", 1.0), ("r", "attitude [deg]", 180.0 / math.pi)]


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("csv")
    ap.add_argument("--out", default="estimate.png")
    a = ap.parse_args()
    try:
        with open(a.csv) as f:
            rows = list(csv.DictReader(f))
    except OSError as e:
        sys.exit("plot_estimate: %s" % e)
    if not rows or "e_px" not in rows[0]:
        sys.exit("plot_estimate: %s has no estimate columns (a batch_racer --log of this version?)" % a.csv)
    rows = [r for r in rows if not math.isnan(float(r["e_px"]))]
    if not rows:
        sys.exit("plot_estimate: %s has no estimate samples: pose_differencing has none; fly --estimator ekf or vio"
                 % a.csv)
    t = [float(r["t"]) for r in rows]
    fig, axes = plt.subplots(3, 1, figsize=(10, 9), sharex=True)
    print("| block | RMSE | inside +-3 sigma |")
    print("|---|---|---|")
    for ax, (b, label, scale) in zip(axes, BLOCKS):
        sq, inside, n = 0.0, 0, 0
        for axis, color in zip("xyz", ("tab:red", "tab:green", "tab:blue")):
            e = [float(r["e_" + b + axis]) * scale for r in rows]
            s = [float(r["s_" + b + axis]) * scale for r in rows]
            ax.plot(t, e, color=color, lw=1.0, label=axis)
            ax.fill_between(t, [-3 * x for x in s], [3 * x for x in s], color=color, alpha=0.12)
            sq += sum(x * x for x in e)
            inside += sum(1 for x, y in zip(e, s) if abs(x) <= 3 * y)
            n += len(e)
        rmse = math.sqrt(sq / (n / 3))
        print("| %s | %.4f | %.1f %% |" % (label, rmse, 100.0 * inside / n))
        ax.set_ylabel("truth - estimate\n" + label)
        ax.grid(alpha=0.3)
        ax.legend(ncol=3, fontsize=8, loc="upper right")
    axes[-1].set_xlabel("t [s] (shaded: the estimator's +-3 sigma)")
    axes[0].set_title("state estimate against the truth (%s)" % a.csv)
    fig.tight_layout()
    fig.savefig(a.out, dpi=110)
    print("figure:", a.out)


if __name__ == "__main__":
    main()
