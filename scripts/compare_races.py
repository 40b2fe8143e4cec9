#!/usr/bin/python3
"""Compares two batch_racer CSV tables race by race: outcome, gates passed, lap, end time and every gate time.

    scripts/compare_races.py BEFORE.csv AFTER.csv

Prints each race that differs and a count; exit status 0 when every race of BEFORE is in AFTER unchanged, else 1.
A refactor that must not change the racer is checked this way (docs/results.md "One racer, composed once")."""
import csv
import sys

FIELDS = ["outcome", "gates_passed", "lap_time", "end_time", "gate_times"]


def main(before, after):
    a = {r["race"]: r for r in csv.DictReader(open(before))}
    b = {r["race"]: r for r in csv.DictReader(open(after))}
    differ = 0
    for race, ra in a.items():
        rb = b.get(race)
        changed = ["missing"] if rb is None else [f for f in FIELDS if ra[f] != rb[f]]
        if changed:
            differ += 1
            print(race + ": " + ("missing" if rb is None else
                                 ", ".join(f"{f} {ra[f]} -> {rb[f]}" for f in changed if f != "gate_times") or
                                 "gate times"))
    print(f"{len(a)} races, {differ} differ")
    return 1 if differ else 0


if __name__ == "__main__":
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    sys.exit(main(sys.argv[1], sys.argv[2]))
