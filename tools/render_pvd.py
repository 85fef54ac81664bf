#!/usr/bin/env pvpython
"""PNG frames of a Terron run's ParaView series: the grains and the tool, seen from the side.

Usage (ParaView's own Python, where ParaView 5.10 or later is installed):
    pvpython tools/render_pvd.py RESULT_DIR [--frames N] [--out DIR]
             [--colour speed|displacement] [--whole] [--size W H]

RESULT_DIR is a run's result folder (the series its summary.json names, else
the one vtk/*.pvd) or a .pvd itself. Writes DIR/frame_0000.png, ... (DIR
defaults to RESULT_DIR/frames): N frames spread evenly over the series (all
by default), the grains as spheres to scale coloured by speed (|velocity|,
0 to the tool's speed) or by displacement since the first frame (0 to the
working depth), the tool and the bin's floor in grey, seen along +y (x along
travel to the right, z up) in parallel projection. The grains and the tool
are cut at the tool's mid-width so that the section the soil fails in shows
(--whole: the whole bin). A movie from the frames:

    ffmpeg -framerate 10 -i DIR/frame_%04d.png -pix_fmt yuv420p \\
           -vf "pad=ceil(iw/2)*2:ceil(ih/2)*2" movie.mp4

Under plain python3 only the arguments are checked: the rendering needs
paraview.simple, which pvpython provides.
"""
import argparse
import glob
import json
import os
import sys
import xml.etree.ElementTree as ET

# Surfaces drawn besides the grains: the tool, and the base as the bin's
# floor; the end and side walls would hide the grains from the side.
TOOL, FLOOR = "tool", "base"


def parse_args(argv):
    p = argparse.ArgumentParser(
        prog="render_pvd.py",
        description="PNG frames of a Terron run's .pvd series (grains and tool), side view; "
                    "run with pvpython.")
    p.add_argument("result", help="a run's result folder, or its .pvd")
    p.add_argument("--frames", type=int, default=0, metavar="N",
                   help="frames to render, spread evenly over the series (default 0: all)")
    p.add_argument("--out", metavar="DIR",
                   help="folder for frame_NNNN.png (default: RESULT/frames)")
    p.add_argument("--colour", choices=("speed", "displacement"), default="speed",
                   help="what colours the grains (default: speed)")
    p.add_argument("--whole", action="store_true",
                   help="show the whole bin instead of cutting it at the tool's mid-width")
    p.add_argument("--size", type=int, nargs=2, default=(1600, 900), metavar=("W", "H"),
                   help="image size in pixels (default: 1600 900)")
    a = p.parse_args(argv)
    if a.frames < 0:
        p.error("--frames must be >= 0 (0: every frame)")
    if min(a.size) < 16:
        p.error("--size must be at least 16 x 16 pixels")
    return a


def read_summary(folder):
    path = os.path.join(folder, "summary.json")
    if not os.path.isfile(path):
        return {}
    with open(path) as f:
        return json.load(f)


def find_pvd(result, summary):
    """The .pvd of a result folder, or result itself when it is one; exits naming
    what is missing otherwise."""
    if result.endswith(".pvd"):
        if os.path.isfile(result):
            return result
        sys.exit(f"render_pvd: {result}: no such file")
    if not os.path.isdir(result):
        sys.exit(f"render_pvd: {result}: no such result folder")
    rel = summary.get("vtk") or ""
    if rel and os.path.isfile(os.path.join(result, rel)):
        return os.path.join(result, rel)
    found = sorted(glob.glob(os.path.join(result, "vtk", "*.pvd")) +
                   glob.glob(os.path.join(result, "*.pvd")))
    if len(found) == 1:
        return found[0]
    if not found:
        sys.exit(f"render_pvd: {result}: no .pvd series (the run had [output] vtk_every = 0?)")
    sys.exit(f"render_pvd: {result}: {len(found)} .pvd series; name one")


def series_files(pvd):
    """{part name: [file of each frame]} in time order. A frame written twice at
    one time (a pass's last step and its closing frame) counts once, the later."""
    folder = os.path.dirname(os.path.abspath(pvd))
    frames = {}
    for d in ET.parse(pvd).getroot().iter("DataSet"):
        frames.setdefault(float(d.get("timestep")), {})[d.get("name")] = \
            os.path.join(folder, d.get("file"))
    times = sorted(frames)
    parts = {}
    for name in frames[times[0]] if times else []:
        if all(name in frames[t] for t in times):
            parts[name] = [frames[t][name] for t in times]
    if "particles" not in parts:
        sys.exit(f"render_pvd: {pvd}: no particle frames")
    return times, parts


def frame_indices(total, wanted):
    """wanted indices spread evenly over 0 .. total-1, the first and the last included."""
    if wanted <= 0 or wanted >= total:
        return list(range(total))
    if wanted == 1:
        return [total - 1]
    return sorted({round(k * (total - 1) / (wanted - 1)) for k in range(wanted)})


def load_paraview():
    """paraview.simple, imported only here so that the argument checks run under
    plain python3; without it, says which program runs this script."""
    try:
        import paraview.simple as pv
    except ImportError:
        sys.exit("render_pvd: paraview.simple cannot be imported: run this script with pvpython, "
                 "ParaView's Python (pvpython tools/render_pvd.py RESULT_DIR), not python3; "
                 "pvpython comes with ParaView (Debian/Ubuntu: apt install paraview)")
    return pv


def reader(pv, files):
    """One part's frames as a file series: ParaView numbers its steps 0, 1, ...,
    the same for every part, so the parts stay in step."""
    return pv.XMLPolyDataReader(FileName=files)


# Runs inside ParaView's Programmable Filter: the first frame's positions,
# matched by id (grains are re-sorted between frames), read from FIRST.
DISPLACEMENT_SCRIPT = """
import numpy as np
from vtkmodules.vtkIOXML import vtkXMLPolyDataReader
from vtkmodules.numpy_interface import dataset_adapter as dsa
r = vtkXMLPolyDataReader()
r.SetFileName({first!r})
r.Update()
first = dsa.WrapDataObject(r.GetOutput())
ids0, x0 = np.asarray(first.PointData["id"]), np.asarray(first.Points)
ids, x = np.asarray(inputs[0].PointData["id"]), np.asarray(inputs[0].Points)
order = np.argsort(ids0)
j = order[np.clip(np.searchsorted(ids0, ids, sorter=order), 0, len(ids0) - 1)]
d = x - x0[j]
if {period!r} > 0:
    d[:, 1] -= {period!r} * np.round(d[:, 1] / {period!r})
output.VTKObject.ShallowCopy(inputs[0].VTKObject)
output.PointData.append(np.where(ids0[j] == ids, np.linalg.norm(d, axis=1), 0.0), "displacement")
"""


def displacement(pv, particles, first_file, summary):
    f = pv.ProgrammableFilter(Input=particles)
    # Across a periodic bin's width a grain that wraps round has not moved a width.
    b = summary.get("bin", {})
    period = b.get("width_m", 0.0) if b.get("sides") == "periodic" else 0.0
    f.Script = DISPLACEMENT_SCRIPT.format(first=first_file, period=period)
    return f


def cut(pv, source, y):
    """The part of source beyond the plane y (seen from -y: the section at y)."""
    c = pv.Clip(Input=source, ClipType="Plane")
    c.ClipType.Origin = [0.0, y, 0.0]
    c.ClipType.Normal = [0.0, 1.0, 0.0]
    c.Invert = 0  # keep the side the normal points to
    return c


def grain_glyphs(pv, source):
    """Spheres to scale: the glyph source has diameter 1, scaled by 2 r."""
    g = pv.Glyph(Input=source, GlyphType="Sphere")
    g.ScaleArray = ["POINTS", "radius"]
    g.ScaleFactor = 2.0
    g.OrientationArray = ["POINTS", "No orientation array"]
    g.GlyphMode = "All Points"
    g.GlyphType.ThetaResolution = 12
    g.GlyphType.PhiResolution = 8
    return g


def bounds(source, time):
    source.UpdatePipeline(time)
    return source.GetDataInformation().GetBounds()


def side_camera(view, box, size):
    """Looking along +y at the box, x to the right, z up, parallel projection
    (sizes read the same at every depth), with a margin."""
    x0, x1, y0, y1, z0, z1 = box
    cx, cy, cz = 0.5 * (x0 + x1), 0.5 * (y0 + y1), 0.5 * (z0 + z1)
    view.CameraPosition = [cx, cy - 10.0 * max(x1 - x0, z1 - z0), cz]
    view.CameraFocalPoint = [cx, cy, cz]
    view.CameraViewUp = [0.0, 0.0, 1.0]
    view.CameraParallelProjection = 1
    view.CameraParallelScale = 0.55 * max(z1 - z0, (x1 - x0) * size[1] / size[0])


def colour_grains(pv, view, shown, field, summary, last):
    """One colour scale for every frame: 0 to the tool's speed, or to the working
    depth, from summary.json; without it, the range in the last frame (the
    first has no displacement)."""
    tool = summary.get("tool", {})
    if field == "speed":
        pv.ColorBy(shown, ("POINTS", "velocity", "Magnitude"))
        lut, top = pv.GetColorTransferFunction("velocity"), tool.get("speed_m_s")
        title = "speed [m/s]"
    else:
        pv.ColorBy(shown, ("POINTS", "displacement"))
        lut, top = pv.GetColorTransferFunction("displacement"), tool.get("working_depth_m")
        title = "displacement since the first frame [m]"
    lut.ApplyPreset("Viridis (matplotlib)", True)
    lut.AutomaticRescaleRangeMode = "Never"  # the same scale in every frame
    if top:
        lut.RescaleTransferFunction(0.0, float(top))
    else:
        view.ViewTime = last
        shown.RescaleTransferFunctionToDataRange(False, True)
    shown.SetScalarBarVisibility(view, True)
    bar = pv.GetScalarBar(lut, view)
    bar.Title, bar.ComponentTitle = title, ""


def result_folder(result):
    """The run's result folder: result itself, or for a .pvd the folder holding
    summary.json (the .pvd's own, or its parent's, the series being in vtk/)."""
    if not result.endswith(".pvd"):
        return result
    here = os.path.dirname(os.path.abspath(result))
    up = os.path.dirname(here)
    return up if not os.path.isfile(os.path.join(here, "summary.json")) and \
        os.path.isfile(os.path.join(up, "summary.json")) else here


def white_background(view):
    view.Background = [1.0, 1.0, 1.0]
    try:
        # ParaView 5.10 on ignores Background unless told not to use its palette.
        view.UseColorPaletteForBackground = 0
    except AttributeError:
        pass


def render(args):
    folder = result_folder(args.result)
    summary = read_summary(folder)
    pvd = find_pvd(args.result, summary)
    times, files = series_files(pvd)
    out = args.out or os.path.join(folder, "frames")
    pv = load_paraview()
    os.makedirs(out, exist_ok=True)
    grains = reader(pv, files["particles"])
    tool = reader(pv, files[TOOL]) if TOOL in files else None
    box = bounds(grains, 0)  # the bin, from the first frame
    if not args.whole:
        # The tool's mid-width: a blade is centred across the bin, a tine anywhere.
        tb = bounds(tool, 0) if tool else box
        mid = 0.5 * (tb[2] + tb[3])
        grains, tool = cut(pv, grains, mid), (cut(pv, tool, mid) if tool else None)
    if args.colour == "displacement":
        grains = displacement(pv, grains, files["particles"][0], summary)
    view = pv.CreateView("RenderView")
    view.ViewSize = list(args.size)
    white_background(view)
    view.OrientationAxesVisibility = 1
    shown = pv.Show(grain_glyphs(pv, grains), view)
    colour_grains(pv, view, shown, args.colour, summary, len(times) - 1)
    floor = reader(pv, files[FLOOR]) if FLOOR in files else None
    for source, grey in ((tool, 0.45), (floor, 0.85)):
        if source is not None:
            s = pv.Show(source, view)
            pv.ColorBy(s, None)
            s.DiffuseColor = s.AmbientColor = [grey] * 3
    side_camera(view, box, args.size)
    picks = frame_indices(len(times), args.frames)
    for n, k in enumerate(picks):
        view.ViewTime = k
        pv.SaveScreenshot(os.path.join(out, f"frame_{n:04d}.png"), view,
                          ImageResolution=list(args.size))
    print(f"render_pvd: {len(picks)} of {len(times)} frames in {out}; a movie: "
          f"ffmpeg -framerate 10 -i {os.path.join(out, 'frame_%04d.png')} -pix_fmt yuv420p "
          f"-vf \"pad=ceil(iw/2)*2:ceil(ih/2)*2\" movie.mp4")


if __name__ == "__main__":
    render(parse_args(sys.argv[1:]))
