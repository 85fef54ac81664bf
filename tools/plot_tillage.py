#!/usr/bin/env python3
"""PNG plots of a tillage result folder (terron run on a tillage file).

Usage: plot_tillage.py RESULT_DIR   (reads summary.json, forces.csv, furrow.csv,
profile.csv)
Writes forces.png (draft, vertical, side force against distance, with the
analytical draft and the steady-state window), furrow.png, profile.png (where
on the tool the steady draft acts: by height above the cutting edge), speed.png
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


def profile_figure(folder, s):
    """profile.png: the steady draft and vertical force per bin of height above the edge."""
    path = os.path.join(folder, "profile.csv")
    p = read(path) if os.path.exists(path) else {}  # folders of older runs have none
    if not p:
        return
    top = [v * 1e3 for v in p["height_to_m"]]
    bottom = [max(v * 1e3, 0.0) for v in p["height_from_m"]]
    mid = [(a + b) / 2 for a, b in zip(bottom, top)]
    fig, ax = plt.subplots(figsize=(5.5, 5))
    ax.barh(mid, p["draft_N"], height=[b - a for a, b in zip(bottom, top)], alpha=0.7,
            label="draft (DEM, steady window)")
    ax.plot(p["vertical_N"], mid, "o-", ms=3, label="vertical, up (DEM)")
    depth = s["tool"]["working_depth_m"] * 1e3
    ax.axhline(depth, color="k", ls=":", label=f"soil surface ({depth:g} mm above the edge)")
    share = s["dem"].get("draft_profile", {}).get("draft_within_one_grain_diameter_of_edge_share")
    ax.set_xlabel("force on the tool per bin [N]")
    ax.set_ylabel("height above the cutting edge [mm]")
    if share is not None:
        ax.set_title(f"{s['till']}: {100 * share:.0f} % of the draft within one grain "
                     f"diameter of the edge", fontsize=9)
    ax.legend(fontsize=8)
    save(fig, folder, "profile.png")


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
    profile_figure(folder, s)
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
