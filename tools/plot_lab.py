#!/usr/bin/env python3
"""PNG plots of a lab-test result folder (terron run on a lab file).

Usage: plot_lab.py RESULT_DIR   (reads summary.json and the CSV curves it names)
"""
import json
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from plot_common import read, save  # noqa: E402



def main(folder):
    s = json.load(open(os.path.join(folder, "summary.json")))
    if s["test"] == "direct_shear":
        fig, (a, b) = plt.subplots(1, 2, figsize=(10, 4))
        for t in s["tests"]:
            c = read(os.path.join(folder, t["curve"]))
            label = f'{t["normal_pressure_Pa"] / 1e3:.0f} kPa'
            a.plot([x * 1e3 for x in c["displacement_m"]], [y / 1e3 for y in c["shear_stress_Pa"]], label=label)
            b.plot([x * 1e3 for x in c["displacement_m"]], [y * 1e3 for y in c["platen_rise_m"]], label=label)
        a.set_xlabel("shear displacement [mm]")
        a.set_ylabel("shear stress [kPa]")
        b.set_xlabel("shear displacement [mm]")
        b.set_ylabel("platen rise (dilatancy) [mm]")
        a.legend()
        a.set_title(s["name"])
        save(fig, folder, "shear_curves.png")
        fig, ax = plt.subplots(figsize=(5, 4))
        sig = [t["normal_stress_mean_Pa"] / 1e3 for t in s["tests"]]
        tau = [t["peak_shear_stress_Pa"] / 1e3 for t in s["tests"]]
        ax.plot(sig, tau, "o-")
        ax.set_xlabel("normal stress [kPa]")
        ax.set_ylabel("peak shear stress [kPa]")
        ax.set_xlim(left=0)
        ax.set_ylim(bottom=0)
        save(fig, folder, "envelope.png")
    else:
        c = read(os.path.join(folder, s["curve"]))
        fig, ax = plt.subplots(figsize=(5, 4))
        ax.plot([x * 100 for x in c["strain"]], [y / 1e3 for y in c["axial_stress_Pa"]])
        ax.set_xlabel("axial strain [%]")
        ax.set_ylabel("axial stress [kPa]")
        ax.set_title(f'{s["name"]}: UCS {s["ucs_Pa"] / 1e3:.1f} kPa')
        save(fig, folder, "stress_strain.png")


if __name__ == "__main__":
    main(sys.argv[1])
