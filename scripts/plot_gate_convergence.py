#!/usr/bin/env python3
"""Gate-estimate convergence along the course from a batch_racer --log CSV: the error of each
race gate's estimate (|estimated - true centre|) over the race.

    batch_racer --seeds 0 --log /tmp/race.csv [--pixel-noise 1 --dropout 0.1]
    /usr/bin/python3 scripts/plot_gate_convergence.py /tmp/race.csv [--out docs/figures/gate_convergence.png]
Prints, per gate: the initial (nominal) error, the time from which the error stays below 0.3 m and
0.1 m, and the final error."""
import argparse
import csv
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("csv")
    ap.add_argument("--out", default="gate_convergence.png")
    a = ap.parse_args()
    try:
        with open(a.csv) as f:
            rows = list(csv.DictReader(f))
    except OSError as e:
        sys.exit("plot_gate_convergence: %s" % e)
    if not rows:
        sys.exit("plot_gate_convergence: %s has no samples" % a.csv)
    gates = [k[4:] for k in rows[0] if k.startswith("err_")]
    t = [float(r["t"]) for r in rows]
    fig, ax = plt.subplots(figsize=(10, 4.5))
    def settled(e, bound):  # first time from which the error stays below bound
        for i in range(len(e) - 1, -1, -1):
            if e[i] >= bound:
                return "%.2f s" % t[i + 1] if i + 1 < len(e) else "never"
        return "%.2f s" % t[0]

    print("| gate | initial error [m] | < 0.3 m from | < 0.1 m from | final [m] |")
    print("|---|---|---|---|---|")
    for g in gates:
        e = [float(r["err_" + g]) for r in rows]
        ax.plot(t, e, label=g, lw=1.2)
        print("| %s | %.3f | %s | %s | %.3f |" % (g, e[0], settled(e, 0.3), settled(e, 0.1), e[-1]))
    ax.set_xlabel("t [s]")
    ax.set_ylabel("|estimate - true centre| [m]")
    ax.set_title("gate estimates along the course (%s)" % a.csv)
    ax.grid(alpha=0.3)
    ax.legend(ncol=4, fontsize=8)
    fig.tight_layout()
    fig.savefig(a.out, dpi=110)
    print("figure:", a.out)


if __name__ == "__main__":
    main()
