#!/usr/bin/env python3
"""failure.png of a tillage result folder: does the soil fail the way the reference assumes?

Usage: plot_failure.py RESULT_DIR   (also called by plot_tillage.py after every pass)

Side views (x along travel, z up) of a slice of grains about the tool's
mid-width at a few points of the travel (columns), each grain a circle to
scale, coloured by how far it has moved since the first frame (top row), how
many of its bonds have broken since (middle row) and its speed at that moment
over the tool's (bottom row); the tool, the undisturbed surface, and the
failure plane of the wedge model (summary.json "reference"): rising
from the tip at beta and meeting the surface r = d (cot alpha + cot beta)
ahead of where the reference's blade face meets it (src/tillage/soil_wedge.hpp).
Reads the run's VTK series with numpy alone; when there is none it says so on
stderr and writes nothing, so that the other figures and the run go on.
"""
import json
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.collections import LineCollection, PatchCollection, PolyCollection  # noqa: E402
from matplotlib.patches import Circle  # noqa: E402
from plot_common import save  # noqa: E402
from vtk_series import read_particles, read_pvd, read_surface  # noqa: E402

PANELS = 4           # points of the travel shown
MM = 1e3             # axes in mm, data in m
NOT_IN_FIRST = -1.0  # displacement of a grain absent from the first frame (shown grey)


def warn(text):
    sys.stderr.write(f"plot_failure: failure.png not made: {text}\n")


def series_frames(folder, summary):
    """The (time, parts) frames of the run's series, or a reason there are none."""
    rel = summary.get("vtk") or ""
    if not rel:
        return None, "the run wrote no VTK frames ([output] vtk_every = 0)"
    path = os.path.join(folder, rel)
    if not os.path.exists(path):
        return None, f"no {rel} in the result folder"
    frames = [f for f in read_pvd(path) if "particles" in f[1]]
    if len(frames) < 2:
        return None, (f"{rel} holds {len(frames)} particle frame(s); "
                      "two are needed for a displacement")
    return frames, ""


def pick_frames(n, panels=PANELS):
    """Indices of frames evenly spread over the travel, the last included; the
    first is the reference the displacements are measured from, so not shown."""
    picks = np.unique(np.round(np.linspace(0, n - 1, panels + 1)[1:]).astype(int))
    return [int(k) for k in picks if k > 0]


def tool_tip(vertices, depth):
    """The tip the wedge starts from: the front-most of the tool's lowest points
    (the pass puts the lowest point at the working depth; a raked slab's back
    edge is lower than its cutting edge, and a tine's chisel is its lowest)."""
    z = vertices[:, 2]
    low = vertices[z <= z.min() + 0.02 * depth]
    return low[:, 0].max(), z.min()


def tool_section(vertices, polygons, y0):
    """Segments (x, z) where the plane y = y0 cuts the tool's triangles."""
    segments = []
    for poly in polygons:
        p = vertices[poly]
        s = p[:, 1] - y0
        cut = []
        for a, b in zip(range(len(p)), list(range(1, len(p))) + [0]):
            if (s[a] < 0) != (s[b] < 0):
                t = s[a] / (s[a] - s[b])
                q = p[a] + t * (p[b] - p[a])
                cut.append((q[0], q[2]))
        if len(cut) == 2:
            segments.append(cut)
    return segments


class Reference:
    """The wedge model's geometry in the bin: tip at the working depth below the
    undisturbed surface, blade face at alpha, rupture plane at beta."""

    def __init__(self, summary):
        ref, tool = summary["reference"], summary["tool"]
        self.surface = summary["bin"]["surface_z_m"]
        self.depth = tool["working_depth_m"]
        self.alpha = math.radians(tool["rake_angle_deg"])
        self.beta_deg = ref["failure_angle_deg"]
        self.r = ref["rupture_distance_m"]

    def rupture_line(self, x_tip):
        """(x, z) of the failure plane from the tip to the surface. Its surface end
        is placed with the reported r, measured (as soil_wedge.hpp defines it) from
        where the idealised blade face meets the surface, d cot alpha behind the
        tip; its slope is then beta by construction."""
        top = x_tip - self.depth / math.tan(self.alpha)
        return ([x_tip, top + self.r], [self.surface - self.depth, self.surface])

    def blade_face(self, x_tip):
        """(x, z) of the reference's blade: a plane from the tip at alpha to the surface."""
        return ([x_tip, x_tip - self.depth / math.tan(self.alpha)],
                [self.surface - self.depth, self.surface])


def periodic_dy(dy, summary):
    """dy to the nearest image across a periodic bin's width (a grain leaving one
    side enters at the other, which is no displacement of a width)."""
    if summary["bin"].get("sides") == "periodic":
        w = summary["bin"]["width_m"]
        dy = dy - w * np.round(dy / w)
    return dy


def changes_since(first, grains, summary):
    """Per grain of `grains`: displacement since `first` [m] and bonds broken since,
    matched by id (the grains are re-sorted between frames)."""
    order = np.argsort(first["id"])
    k = np.clip(np.searchsorted(first["id"], grains["id"], sorter=order), 0, len(order) - 1)
    j = order[k]
    found = first["id"][j] == grains["id"]
    d = grains["position"] - first["position"][j]
    d[:, 1] = periodic_dy(d[:, 1], summary)
    moved = np.where(found, np.linalg.norm(d, axis=1), NOT_IN_FIRST)
    broken = np.where(found, np.maximum(first["intact_bonds"][j] - grains["intact_bonds"], 0), 0)
    return moved, broken


def in_slice(grains, y0, half, summary):
    """Grains whose centre is within `half` of the plane y = y0, the farthest
    first so that the nearest are drawn on top."""
    dy = np.abs(periodic_dy(grains["position"][:, 1] - y0, summary))
    keep = np.nonzero(dy <= half)[0]
    return keep[np.argsort(-dy[keep])]


def window(ref, x_tip):
    """x and z limits of a panel: from behind the reference blade's top to past
    the rupture line's end, from below the tip to above the surface (heave)."""
    d = ref.depth
    top = x_tip - d / math.tan(ref.alpha)
    x = (top - 1.5 * d, top + ref.r + max(ref.r, 2.0 * d))
    z = (max(0.0, ref.surface - 2.5 * d), ref.surface + 1.5 * d)
    return x, z


def draw_grains(ax, grains, keep, values, view):
    circles = [Circle((x * MM, z * MM), r * MM)
               for (x, _, z), r in zip(grains["position"][keep], grains["radius"][keep])]
    c = PatchCollection(circles, cmap=view.cmap, norm=view.norm, edgecolor="k", linewidth=0.2)
    c.set_array(values[keep])
    ax.add_collection(c)
    return c


def draw_tool(ax, vertices, polygons, y0):
    """The tool's side silhouette (all of it, light) and its section at the slice (dark)."""
    ax.add_collection(PolyCollection([vertices[p][:, [0, 2]] * MM for p in polygons],
                                     facecolor="0.75", edgecolor="0.75", linewidth=0.5, zorder=3))
    seg = tool_section(vertices, polygons, y0)
    ax.add_collection(LineCollection(np.array(seg) * MM if seg else [], colors="k",
                                     linewidth=1.2, zorder=4))


def draw_reference(ax, ref, x_tip, xlim):
    ax.plot(np.array(xlim) * MM, [ref.surface * MM] * 2, color="0.3", ls=":", lw=1,
            label="undisturbed surface", zorder=5)
    bx, bz = ref.blade_face(x_tip)
    ax.plot(np.array(bx) * MM, np.array(bz) * MM, color="tab:blue", ls="--", lw=1, zorder=5,
            label=("reference's blade: a plane from the tip at rake "
                   f"{math.degrees(ref.alpha):.0f} deg"))
    rx, rz = ref.rupture_line(x_tip)
    ax.plot(np.array(rx) * MM, np.array(rz) * MM, color="red", ls="--", lw=1.8, zorder=6,
            label=(f"reference's assumed failure plane: beta {ref.beta_deg:.1f} deg from the tip, "
                   f"surface r = {ref.r * MM:.1f} mm ahead of the blade's top"))
    ax.plot([rx[1] * MM], [rz[1] * MM], "v", color="red", ms=6, zorder=6)


class View:
    """One row of panels: what colours the grains, and its scale."""

    def __init__(self, label, cmap, norm, under=None, ticks=None):
        self.label, self.norm, self.ticks = label, norm, ticks
        self.cmap = plt.get_cmap(cmap).copy()
        if under:
            self.cmap.set_under(under)


def views(ref, speed):
    """Displacement since the first frame (the soil moved so far), bonds broken
    (where it failed), and speed now (the mechanism at that instant: a wedge
    riding up its failure plane moves as a block, the soil ahead of it not)."""
    return [
        # A working depth of movement is the scale of the disturbance; grey:
        # a grain the first frame lacks.
        View("displacement since\nthe first frame [mm]", "viridis",
             matplotlib.colors.Normalize(0.0, ref.depth * MM), under="0.85"),
        View("bonds broken since\nthe first frame", "Reds",
             matplotlib.colors.BoundaryNorm(np.arange(-0.5, 5.5), 256, extend="max"),
             ticks=range(5)),
        View(f"grain speed now /\ntool speed ({speed:g} m/s)", "magma",
             matplotlib.colors.Normalize(0.0, 1.0)),
    ]


def row_values(first, grains, summary):
    """The values of views(), per grain of the frame."""
    moved, broken = changes_since(first, grains, summary)
    speed = np.linalg.norm(grains["velocity"], axis=1) / summary["tool"]["speed_m_s"]
    return [np.where(moved >= 0, moved * MM, -1.0), broken, speed]


def panel(ax, summary, ref, parts, values, view):
    """One side view: the slice at the tool's mid-width, the tool, the reference."""
    vertices, polygons = parts["tool"]
    # Nudged off the plane of any vertex (the sweep's nose lies on y = 0), so
    # that every cut triangle gives one clean segment.
    y0 = 0.5 * (vertices[:, 1].min() + vertices[:, 1].max()) + 1e-9
    x_tip, _ = tool_tip(vertices, ref.depth)
    grains = parts["grains"]
    keep = in_slice(grains, y0, summary["soil"]["radius_max_m"], summary)
    mappable = draw_grains(ax, grains, keep, values, view)
    draw_tool(ax, vertices, polygons, y0)
    xlim, zlim = window(ref, x_tip)
    draw_reference(ax, ref, x_tip, xlim)
    ax.set_xlim(xlim[0] * MM, xlim[1] * MM)
    ax.set_ylim(zlim[0] * MM, zlim[1] * MM)
    ax.set_aspect("equal")
    return mappable


def layout(ref, columns, rows):
    """A figure sized so that equal-aspect panels fill it, with a narrow column
    for the colour bars and room below for the legend."""
    (x0, x1), (z0, z1) = window(ref, 0.0)
    w = 3.6
    h = w * (z1 - z0) / (x1 - x0)
    fig = plt.figure(figsize=(w * columns + 1.6, h * rows + 1.5))
    grid = fig.add_gridspec(rows, columns + 1, width_ratios=[1] * columns + [0.06],
                            left=0.06, right=0.9, bottom=1.0 / (h * rows + 1.5),
                            top=1 - 0.5 / (h * rows + 1.5), wspace=0.08, hspace=0.12)
    return fig, grid


def figure(folder, summary, frames):
    """failure.png: a row per view, a column per point of the travel."""
    ref = Reference(summary)
    first = read_particles(frames[0][1]["particles"])
    x_start = tool_tip(read_surface(frames[0][1]["tool"])[0], ref.depth)[0]
    picks = pick_frames(len(frames))
    rows = views(ref, summary["tool"]["speed_m_s"])
    fig, grid = layout(ref, len(picks), len(rows))
    for col, k in enumerate(picks):
        parts = {"tool": read_surface(frames[k][1]["tool"]),
                 "grains": read_particles(frames[k][1]["particles"])}
        travel = tool_tip(parts["tool"][0], ref.depth)[0] - x_start
        values_by_row = row_values(first, parts["grains"], summary)
        for row, (view, values) in enumerate(zip(rows, values_by_row)):
            ax = fig.add_subplot(grid[row, col])
            mappable = panel(ax, summary, ref, parts, values, view)
            if row == 0:
                ax.set_title(f"tool travel {travel * MM:.0f} mm", fontsize=9)
            if row == len(rows) - 1:
                ax.set_xlabel("x along travel [mm]")
            else:
                ax.tick_params(labelbottom=False)
            if col == 0:
                ax.set_ylabel("z [mm]")
            else:
                ax.tick_params(labelleft=False)
            if col == len(picks) - 1:
                bar = fig.colorbar(mappable, cax=fig.add_subplot(grid[row, -1]), ticks=view.ticks,
                                   extend="max" if view.ticks is None else "neither")
                bar.set_label(view.label, fontsize=8)
    handles, labels = fig.axes[0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="lower center", ncol=2, fontsize=8, frameon=False)
    tool = summary["tool"]
    fig.suptitle(f"{summary['till']}: {tool['kind']} rake {tool['rake_angle_deg']:g} deg, depth "
                 f"{tool['working_depth_m'] * MM:g} mm; side view of the grains within "
                 f"{summary['soil']['radius_max_m'] * MM:g} mm of the tool's mid-width, to scale",
                 fontsize=10)
    # The layout is made above: tight_layout would ignore the figure's legend.
    save(fig, folder, "failure.png", tight=False)


def main(folder):
    """Makes failure.png, or says on stderr why not and returns: the run's other
    figures and its result must not depend on this one."""
    try:
        with open(os.path.join(folder, "summary.json")) as f:
            summary = json.load(f)
        frames, why = series_frames(folder, summary)
        if frames is None:
            warn(why)
            return
        if any("tool" not in parts for _, parts in frames):
            warn("a frame of the series has no tool surface")
            return
        figure(folder, summary, frames)
    # Anything (a truncated frame, an old summary.json lacking a key) is a
    # missing picture, not a failed run; a full disk still stops the run, as
    # save() exits with WRITE_FAILED, which this does not catch.
    except Exception as e:  # noqa: BLE001
        warn(f"{type(e).__name__}: {e}")


if __name__ == "__main__":
    main(sys.argv[1])
