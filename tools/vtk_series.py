"""Reading Terron's ParaView series (.pvd + .vtp) with numpy alone.

The plot scripts run where VTK and ParaView are not installed (Debian's
paraview conflicts with libvtk9-dev), so this reads what src/io/vtk_writer.cpp
writes and nothing more general: VTK XML PolyData with every array in one
<AppendedData encoding="raw"> block, each array a byte count (header_type,
UInt64 there) followed by the raw values, offsets counted from the byte after
the block's leading '_'.
"""
import os
import re
import xml.etree.ElementTree as ET

import numpy as np

# VTK's type names as numpy kinds; the byte order is added from the file.
_TYPES = {
    "Int8": "i1", "UInt8": "u1", "Int16": "i2", "UInt16": "u2",
    "Int32": "i4", "UInt32": "u4", "Int64": "i8", "UInt64": "u8",
    "Float32": "f4", "Float64": "f8",
}
_TAG = re.compile(rb"<(/?)(\w+)([^>]*?)(/?)>")
_ATTR = re.compile(rb'(\w+)="([^"]*)"')


def read_pvd(path):
    """The frames of a .pvd in time order: [(time, {part name: file path})]."""
    folder = os.path.dirname(path)
    frames = {}
    for d in ET.parse(path).getroot().iter("DataSet"):
        t = float(d.get("timestep"))
        frames.setdefault(t, {})[d.get("name")] = os.path.join(folder, d.get("file"))
    return sorted(frames.items())


def _attributes(text):
    return {k.decode(): v.decode() for k, v in _ATTR.findall(text)}


def _array_tags(header):
    """(section, name, attributes) of every DataArray, section being the element
    that holds it (PointData, Points, CellData, Polys, ...). The header is read
    with a regular expression because the file goes on in binary."""
    stack, tags = [], []
    for close, name, attrs, empty in _TAG.findall(header):
        name = name.decode()
        if name == "DataArray":
            tags.append((stack[-1] if stack else "", _attributes(attrs)))
        elif close:
            if stack and stack[-1] == name:
                stack.pop()
        elif not empty:
            stack.append(name)
    return tags


def read_vtp(path):
    """The arrays of one .vtp: {section: {name: array}}, an array of n tuples
    of k components having shape (n, k), or (n,) when k is 1."""
    with open(path, "rb") as f:
        data = f.read()
    start = data.find(b"<AppendedData")
    if start < 0:
        raise ValueError(f"{path}: no appended data (not written by Terron?)")
    header = data[:start]
    root = _attributes(re.search(rb"<VTKFile([^>]*)>", header).group(1))
    order = "<" if root.get("byte_order", "LittleEndian") == "LittleEndian" else ">"
    count_type = np.dtype(order + ("u8" if root.get("header_type") == "UInt64" else "u4"))
    base = data.index(b"_", data.index(b">", start)) + 1
    out = {}
    for section, a in _array_tags(header):
        if a.get("format") != "appended":
            raise ValueError(f"{path}: array {a.get('Name')} is not appended raw data")
        at = base + int(a["offset"])
        if at + count_type.itemsize > len(data):
            raise ValueError(f"{path}: truncated (array {a['Name']} is past the end)")
        nbytes = int(np.frombuffer(data, count_type, 1, at)[0])
        if at + count_type.itemsize + nbytes > len(data):
            raise ValueError(f"{path}: truncated (array {a['Name']} is cut short)")
        values = np.frombuffer(data, np.dtype(order + _TYPES[a["type"]]),
                               nbytes // np.dtype(_TYPES[a["type"]]).itemsize,
                               at + count_type.itemsize)
        k = int(a.get("NumberOfComponents", "1"))
        out.setdefault(section, {})[a["Name"]] = values.reshape(-1, k) if k > 1 else values
    return out


def read_particles(path):
    """A particle frame as {array name: values}, the positions as "position"."""
    arrays = read_vtp(path)
    grains = dict(arrays.get("PointData", {}))
    grains["position"] = arrays["Points"]["Points"].reshape(-1, 3)
    return grains


def read_surface(path):
    """A triangulated surface frame: (vertices (n, 3), polygons as lists of vertex indices)."""
    arrays = read_vtp(path)
    vertices = arrays["Points"]["Points"].reshape(-1, 3)
    connectivity = arrays["Polys"]["connectivity"]
    ends = arrays["Polys"]["offsets"]
    starts = np.concatenate(([0], ends[:-1]))
    return vertices, [connectivity[a:b] for a, b in zip(starts, ends)]
