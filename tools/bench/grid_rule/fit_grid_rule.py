#!/usr/bin/env python3
"""The two relations of src/calibrate/grid_from_target.hpp, fitted again.

envelopes.csv holds one bonded direct-shear envelope per row: the sweep cases
of three calibrations at phi_mu 0.1 deg (24 mm box, 1.0-1.5 mm grains settled
at phi_mu 0.1 deg, contacts of 53.9 MPa, 30/50/70/90 kPa, one specimen per
envelope), each a least-squares line through its four peaks (the sweep's
`sweep.shear` entries of calibration.json), and the clay's nine, which were
run at contacts of 89.9 MPa and are left out of the fit (--with-clay adds them).

    python3 tools/bench/grid_rule/fit_grid_rule.py [--with-clay]

prints phi = a + b t / c_mu and c = k1 c_mu + k2 t (through the origin) with
their residual sd, and the ratio range the rows cover.
"""
import csv
import os
import sys


def least_squares(columns, y):
    """Normal equations of y = sum(x_i b_i) for a handful of columns (no numpy here)."""
    n = len(columns)
    a = [[sum(p * q for p, q in zip(columns[i], columns[j])) for j in range(n)] for i in range(n)]
    b = [sum(p * q for p, q in zip(columns[i], y)) for i in range(n)]
    for i in range(n):
        pivot = max(range(i, n), key=lambda k: abs(a[k][i]))
        a[i], a[pivot], b[i], b[pivot] = a[pivot], a[i], b[pivot], b[i]
        for k in range(n):
            if k != i:
                f = a[k][i] / a[i][i]
                a[k] = [u - f * v for u, v in zip(a[k], a[i])]
                b[k] -= f * b[i]
    coef = [b[i] / a[i][i] for i in range(n)]
    fitted = [sum(c * col[r] for c, col in zip(coef, columns)) for r in range(len(y))]
    sd = (sum((u - v) ** 2 for u, v in zip(y, fitted)) / (len(y) - n)) ** 0.5
    return coef, sd


def main():
    here = os.path.dirname(os.path.abspath(__file__))
    with open(os.path.join(here, "envelopes.csv")) as f:
        rows = [r for r in csv.DictReader(f)]
    if "--with-clay" not in sys.argv:
        rows = [r for r in rows if r["calibration"] != "clay"]
    c_mu = [float(r["micro_cohesion_Pa"]) for r in rows]
    t = [float(r["tensile_strength_Pa"]) for r in rows]
    phi = [float(r["friction_angle_deg"]) for r in rows]
    c = [float(r["cohesion_Pa"]) for r in rows]
    ratio = [b / a for a, b in zip(c_mu, t)]
    (a, b), sd_phi = least_squares([[1.0] * len(rows), ratio], phi)
    (k1, k2), sd_c = least_squares([c_mu, t], c)
    print(f"{len(rows)} envelopes; t / c_mu {min(ratio):.2f}-{max(ratio):.2f}")
    print(f"phi = {a:.2f} {b:+.2f} t / c_mu   (residual sd {sd_phi:.2f} deg)")
    print(f"c   = {k1:.4f} c_mu {k2:+.4f} t   (residual sd {sd_c / 1e3:.1f} kPa)")


if __name__ == "__main__":
    main()
