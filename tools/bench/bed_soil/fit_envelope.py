#!/usr/bin/env python3
"""The Mohr-Coulomb envelope of one or more direct-shear lab results
(summary.json of `terron run` on a direct-shear lab file): least squares of
the peak shear stress on the peak's normal stress (both on the overlap area)
through every test of every file, with 90 % intervals (Student's t, n - 2
degrees of freedom) of the friction angle and the cohesion.

    fit_envelope.py OUT1/summary.json [OUT2/summary.json ...]
"""
import json
import math
import sys

# Two-sided 90 % quantiles of Student's t by degrees of freedom.
T90 = {1: 6.314, 2: 2.920, 3: 2.353, 4: 2.132, 5: 2.015, 6: 1.943, 7: 1.895, 8: 1.860,
       9: 1.833, 10: 1.812, 12: 1.782, 14: 1.761, 16: 1.746, 18: 1.734, 20: 1.725}


def t90(dof):
    return T90.get(dof) or T90[max(k for k in T90 if k <= dof)]


def main(files):
    x, y = [], []
    for f in files:
        for t in json.load(open(f))["tests"]:
            x.append(t["normal_stress_at_peak_Pa"])
            y.append(t["peak_shear_stress_Pa"])
    n = len(x)
    mx, my = sum(x) / n, sum(y) / n
    sxx = sum((a - mx) ** 2 for a in x)
    slope = sum((a - mx) * (b - my) for a, b in zip(x, y)) / sxx
    c = my - slope * mx
    print(f"{n} peaks from {len(files)} specimen(s)")
    for a, b in zip(x, y):
        print(f"  sigma {a / 1e3:7.1f} kPa  tau {b / 1e3:7.1f} kPa")
    phi = math.degrees(math.atan(slope))
    if n > 2:
        s2 = sum((b - c - slope * a) ** 2 for a, b in zip(x, y)) / (n - 2)
        se_slope = math.sqrt(s2 / sxx)
        se_c = math.sqrt(s2 * (1 / n + mx * mx / sxx))
        q = t90(n - 2)
        lo = math.degrees(math.atan(slope - q * se_slope))
        hi = math.degrees(math.atan(slope + q * se_slope))
        print(f"phi {phi:.1f} deg (90 %: {lo:.1f} to {hi:.1f}), "
              f"c {c / 1e3:.1f} kPa (90 %: {(c - q * se_c) / 1e3:.1f} to {(c + q * se_c) / 1e3:.1f})")
    else:
        print(f"phi {phi:.1f} deg, c {c / 1e3:.1f} kPa (no interval from 2 points)")


main(sys.argv[1:])
