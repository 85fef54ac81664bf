#!/usr/bin/env python3
"""The UCS rule against the compression curves of curves/ (replay_all.sh).

For each curve: the UCS read by the rule at several thresholds of broken bonds
(0: the fall alone above the seating floor, the rule before 2026-12-25), the falls of 10 % or more
below a peak that the stress later exceeded (false peaks) with the fraction of
bonds broken at each, and the fraction broken at the fall that ended the test.
A second reading of the rule, written apart from src/lab/compression.cpp: the
tracker's UCS at the default (1 %) must equal the one the replay printed.

  python3 tools/bench/ucs_failure/false_peaks.py tools/bench/ucs_failure/curves
"""
import glob
import os
import sys

THRESHOLDS = [0.0, 0.0025, 0.005, 0.01, 0.02]


def load(path):
    """(header UCS, the seating floor, [(strain, stress Pa, bonds intact)])."""
    with open(path) as f:
        head = f.readline()
        f.readline()
        rows = [line.split(",") for line in f if line.strip()]
    ucs = float(head.split("UCS ")[1].split(" Pa")[0])
    floor = float(head.split("floor ")[1].split(" Pa")[0])
    return ucs, floor, [(float(a), float(b), int(c)) for a, b, c in rows]


def first_failure(curve, broken_min, drop=0.1, floor=0.0):
    """The largest stress before it falls `drop` below with broken_min of the bonds broken."""
    b0 = curve[0][2]
    largest, at, lowest = 0.0, 0.0, float("inf")
    for strain, stress, bonds in curve:
        if stress > largest:
            largest, at, lowest = stress, strain, float("inf")
        else:
            lowest = min(lowest, stress)
        if largest > floor and lowest <= (1 - drop) * largest and b0 - bonds >= broken_min * b0:
            return largest, at, (b0 - bonds) / b0
    return None


def false_peaks(curve, ucs, drop=0.1, floor=2e3):
    """Falls of `drop` below a peak under the UCS, before the failure: (peak, broken fraction)."""
    b0 = curve[0][2]
    largest, lowest, out = 0.0, float("inf"), []
    for strain, stress, bonds in curve:
        if stress > largest:
            largest, lowest = stress, float("inf")
        else:
            lowest = min(lowest, stress)
        if largest >= ucs:
            break
        if largest > floor and lowest <= (1 - drop) * largest and (not out or out[-1][0] != largest):
            out.append((largest, (b0 - bonds) / b0))
    return out


def main(folder):
    files = sorted(glob.glob(os.path.join(folder, "*.csv")))
    if not files:
        sys.exit(f"false_peaks.py: no curves in {folder}")
    by_soil, broken_false, ratio, at_failure, mismatches = {}, [], [], [], 0
    for path in files:
        printed, floor, curve = load(path)
        soil = os.path.basename(path).rsplit("_", 1)[0]
        reads = [first_failure(curve, t, floor=floor) for t in THRESHOLDS]
        by_soil.setdefault(soil, []).append([r[0] if r else float("nan") for r in reads])
        default = reads[THRESHOLDS.index(0.01)]
        if default is None or abs(default[0] - printed) > 1e-5 * printed:  # the csv has 6 digits
            mismatches += 1
            print(f"{path}: this reading {default} against the replay's {printed}")
            continue
        at_failure.append(default[2])
        for peak, broken in false_peaks(curve, default[0]):
            broken_false.append(broken)
            ratio.append(peak / default[0])
    print("soil: mean UCS [kPa] at broken-bond thresholds " + ", ".join(f"{100 * t:g} %" for t in THRESHOLDS))
    print("  (nan: a curve ends, recorded under the 1 % rule, before that many bonds broke)")
    for soil, rows in by_soil.items():
        means = [sum(r[k] for r in rows) / len(rows) / 1e3 for k in range(len(THRESHOLDS))]
        print(f"  {soil:16s} " + "  ".join(f"{m:7.1f}" for m in means))
    print(f"false peaks: {len(broken_false)}, bonds broken at their fall "
          f"{100 * min(broken_false):.2f}-{100 * max(broken_false):.2f} %, "
          f"at {min(ratio):.2f}-{max(ratio):.2f} of the UCS")
    print(f"at the failure: {100 * min(at_failure):.2f}-{100 * max(at_failure):.2f} % broken")
    if mismatches:
        sys.exit(f"false_peaks.py: {mismatches} curve(s) read differently from the replay")


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else os.path.join(os.path.dirname(__file__), "curves"))
