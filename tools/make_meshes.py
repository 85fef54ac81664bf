#!/usr/bin/env python3
"""Generates the tool meshes in meshes/ (see meshes/PROVENANCE.md).

  blade_45.stl     binary STL: a flat blade 200 mm wide, 100 mm along its slope and 6 mm
                   thick, inclined 45 degrees to the horizontal (a closed slab, 12 triangles)
  chisel_tine.obj  ASCII OBJ: a chisel tine, a 25 mm shank 300 mm tall with a 20 mm wide
                   chisel point reaching 75 mm forward at its foot (a closed prism, 20 triangles)

Units are millimetres (scenarios load them with scale = 0.001). Travel is along +x, z is
up, y is across the tool; the cutting edge of each tool is at the origin's height (z = 0
for the blade, the chisel tip's underside at z = -15 mm). Every mesh is checked here to be
closed and outward oriented (each edge used once in each direction, positive volume), so
the CGAL check at load reports nothing to repair.

Run from the repository root: python3 tools/make_meshes.py  (writes meshes/*; no inputs).
"""
import math
import os
import struct

OUT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "meshes")


def sub(a, b):
    return tuple(x - y for x, y in zip(a, b))


def cross(a, b):
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


def dot(a, b):
    return sum(x * y for x, y in zip(a, b))


def check_closed_outward(vertices, triangles, name):
    edges = {}
    for t in triangles:
        for k in range(3):
            e = (t[k], t[(k + 1) % 3])
            edges[e] = edges.get(e, 0) + 1
    for (a, b), n in edges.items():
        assert n == 1 and edges.get((b, a)) == 1, f"{name}: edge {a}-{b} not manifold/oriented"
    volume = sum(dot(vertices[t[0]], cross(vertices[t[1]], vertices[t[2]])) for t in triangles) / 6
    assert volume > 0, f"{name}: inward orientation (volume {volume})"
    return volume


def blade():
    # Box in (a, b, c) = (across, up the slope, into the blade) mapped by x = a*ey + b*s + c*n:
    # s = up the slope (backwards and up), n = normal of the front face (forwards and up).
    # ey x s = n, so the map keeps orientation and the box's outward winding stays outward.
    c45 = math.cos(math.radians(45.0))
    ey, s, n = (0.0, 1.0, 0.0), (-c45, 0.0, c45), (c45, 0.0, c45)
    lo, hi = (-100.0, 0.0, -6.0), (100.0, 100.0, 0.0)
    vertices = []
    for i in range(8):
        a = hi[0] if i & 1 else lo[0]
        b = hi[1] if i & 2 else lo[1]
        c = hi[2] if i & 4 else lo[2]
        vertices.append(tuple(a * ey[k] + b * s[k] + c * n[k] for k in range(3)))
    triangles = [(0, 2, 3), (0, 3, 1), (4, 5, 7), (4, 7, 6), (0, 1, 5), (0, 5, 4),
                 (2, 6, 7), (2, 7, 3), (0, 4, 6), (0, 6, 2), (1, 3, 7), (1, 7, 5)]
    return vertices, triangles


def chisel_tine():
    # Side profile (x forward, z up), counter-clockwise seen from -y, extruded across y.
    profile = [(-25.0, 300.0), (-25.0, 30.0), (75.0, -15.0), (75.0, -5.0), (0.0, 60.0),
               (0.0, 300.0)]
    half_width = 10.0
    m = len(profile)
    area = 0.5 * sum(profile[k][0] * profile[(k + 1) % m][1] - profile[(k + 1) % m][0] *
                     profile[k][1] for k in range(m))
    # The profile is not convex (the point juts out below the shank's front), so the caps are
    # a fan from the reflex corner (0, 60), from which every other corner is visible.
    fan = [(4, 5, 0), (4, 0, 1), (4, 1, 2), (4, 2, 3)]

    def tri_area(t):
        (x0, z0), (x1, z1), (x2, z2) = (profile[i] for i in t)
        return 0.5 * ((x1 - x0) * (z2 - z0) - (x2 - x0) * (z1 - z0))

    assert all(tri_area(t) * area > 0 for t in fan), "cap fan folds over"
    assert abs(sum(tri_area(t) for t in fan) - area) < 1e-9, "cap fan does not cover the profile"
    vertices = [(x, -half_width, z) for x, z in profile] + [(x, half_width, z) for x, z in profile]
    triangles = []
    for a, b, c in fan:
        triangles.append((a, b, c))              # cap at y = -w
        triangles.append((m + a, m + c, m + b))  # cap at y = +w, reversed
    for k in range(m):
        j = (k + 1) % m
        triangles.append((k, m + k, m + j))
        triangles.append((k, m + j, j))
    if check_volume_sign(vertices, triangles) < 0:
        triangles = [(a, c, b) for a, b, c in triangles]
    return vertices, triangles


def check_volume_sign(vertices, triangles):
    return sum(dot(vertices[t[0]], cross(vertices[t[1]], vertices[t[2]])) for t in triangles)


def write_binary_stl(path, vertices, triangles, header):
    with open(path, "wb") as f:
        f.write(header.encode("ascii")[:80].ljust(80, b" "))
        f.write(struct.pack("<I", len(triangles)))
        for t in triangles:
            p = [vertices[i] for i in t]
            nrm = cross(sub(p[1], p[0]), sub(p[2], p[0]))
            length = math.sqrt(dot(nrm, nrm))
            f.write(struct.pack("<3f", *(x / length for x in nrm)))
            for q in p:
                f.write(struct.pack("<3f", *q))
            f.write(struct.pack("<H", 0))


def write_obj(path, vertices, triangles, comment):
    with open(path, "w") as f:
        for line in comment:
            f.write(f"# {line}\n")
        for v in vertices:
            f.write("v %.6f %.6f %.6f\n" % v)
        for t in triangles:
            f.write("f %d %d %d\n" % tuple(i + 1 for i in t))


def main():
    os.makedirs(OUT, exist_ok=True)
    v, t = blade()
    vol = check_closed_outward(v, t, "blade_45")
    write_binary_stl(os.path.join(OUT, "blade_45.stl"), v, t,
                     "terron blade_45: tools/make_meshes.py; mm; travel +x, z up")
    print(f"blade_45.stl: {len(t)} triangles, volume {vol:.1f} mm^3")
    v, t = chisel_tine()
    vol = check_closed_outward(v, t, "chisel_tine")
    write_obj(os.path.join(OUT, "chisel_tine.obj"), v, t,
              ["terron chisel_tine: generated by tools/make_meshes.py",
               "units mm; travel along +x, z up, y across; tip underside at z = -15"])
    print(f"chisel_tine.obj: {len(t)} triangles, volume {vol:.1f} mm^3")


if __name__ == "__main__":
    main()
