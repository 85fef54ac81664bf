#!/usr/bin/env python3
"""PNG plots of a tillage result folder (terron run on a tillage file).

Usage: plot_tillage.py RESULT_DIR   (reads summary.json, forces.csv, furrow.csv)
Writes forces.png (draft, vertical, side force against distance, with the
analytical draft and the steady-state window), furrow.png, speed.png
(DEM and analytical draft against speed) when the run had a speed study, and
failure.png (plot_failure.py: side views of the soil round the tool from the
VTK frames, with the wedge model's failure plane) when the run wrote frames.
"""
import json
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import plot_failure  # noqa: E402
from plot_common import read, save  # noqa: E402


def main(folder):
    s = json.load(open(os.path.join(folder, "summary.json")))
    f = read(os.path.join(folder, "forces.csv"))
    fig, ax = plt.subplots(figsize=(8, 4.5))
    d = [x * 1e3 for x in f["distance_m"]]
    ax.plot(d, f["draft_N"], label="draft (DEM)")
    ax.plot(d, f["vertical_N"], label="vertical, up (DEM)", alpha=0.7)
    ax.plot(d, f["side_N"], label="side (DEM)", alpha=0.5)
    ref = s["reference"]["draft_N"]
    ax.axhline(ref, color="k", ls="--", label=f"draft, {s['reference']['model']}: {ref:.0f} N")
    w = s["dem"]["window_m"]
    ax.axvspan(w[0] * 1e3, w[1] * 1e3, color="gray", alpha=0.15,
               label=f"steady window: mean {s['dem']['draft_mean_N']:.0f} N")
    ax.set_xlabel("travel [mm]")
    ax.set_ylabel("force on the tool [N]")
    ax.set_title(f"{s['till']}: {s['tool']['kind']} rake {s['tool']['rake_angle_deg']:g} deg, "
                 f"depth {s['tool']['working_depth_m'] * 1e3:g} mm, {s['tool']['speed_m_s']:g} m/s")
    ax.legend(fontsize=8)
    save(fig, folder, "forces.png")
    u = read(os.path.join(folder, "furrow.csv"))
    if u:
        fig, ax = plt.subplots(figsize=(6, 3.5))
        y = [v * 1e3 for v in u["y_m"]]
        ax.plot(y, [v * 1e3 for v in u["surface_before_m"]], "o-", label="before")
        ax.plot(y, [v * 1e3 for v in u["surface_after_m"]], "s-", label="after the pass")
        ax.set_xlabel("across the bin y [mm]")
        ax.set_ylabel("soil surface [mm]")
        ax.legend(fontsize=8)
        save(fig, folder, "furrow.png")
    study = s.get("speed_study")
    if study:
        fig, ax = plt.subplots(figsize=(6, 4))
        v = [q["speed_m_s"] for q in study]
        ax.errorbar(v, [q["draft_mean_N"] for q in study], yerr=[q["draft_std_N"] for q in study],
                    fmt="o-", capsize=3, label="DEM (mean +- std over the window)")
        rv = [q["speed_m_s"] for q in s["reference_by_speed"]]
        ax.plot(rv, [q["draft_N"] for q in s["reference_by_speed"]], "k--",
                label=s["reference"]["model"])
        ax.set_xlabel("travel speed [m/s]")
        ax.set_ylabel("draft [N]")
        ax.legend(fontsize=8)
        save(fig, folder, "speed.png")
    # Last, and soft: without frames it says why on stderr and the run goes on.
    plot_failure.main(folder)


if __name__ == "__main__":
    main(sys.argv[1])
