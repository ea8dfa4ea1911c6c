#!/usr/bin/env python3
"""Writes the binary STL files of the bad-input suite into files/ (next to this script).

The outputs are committed; rerun this script after changing it and commit both. Output is
deterministic (no timestamps), so a rerun leaves git clean when nothing changed.

Every file is the same unit tetrahedron with at most one defect (see catalogue.tsv):

    v0 = (0,0,0)  v1 = (1,0,0)  v2 = (0,1,0)  v3 = (0,0,1)

    outward faces (counter-clockwise seen from outside):
      (0,2,1) normal -z   (0,1,3) normal -y   (0,3,2) normal -x   (1,2,3) normal +(1,1,1)

Binary STL: 80-byte header (never starting with "solid", so no reader can take it for ASCII),
uint32 little-endian triangle count, then per triangle 12 float32 (normal, 3 corners) and a
uint16 attribute, 50 bytes each. Expected size = 84 + 50 * count.
"""

import math
import os
import struct

HERE = os.path.dirname(os.path.abspath(__file__))
OUT = os.path.join(HERE, "files")

V = [(0.0, 0.0, 0.0), (1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0)]
TET = [(0, 2, 1), (0, 1, 3), (0, 3, 2), (1, 2, 3)]


def normal(a, b, c):
    """Unit normal of the winding a->b->c; (0,0,0) when degenerate or not finite."""
    u = [b[i] - a[i] for i in range(3)]
    w = [c[i] - a[i] for i in range(3)]
    n = (u[1] * w[2] - u[2] * w[1], u[2] * w[0] - u[0] * w[2], u[0] * w[1] - u[1] * w[0])
    length = math.sqrt(sum(x * x for x in n))
    if not math.isfinite(length) or length == 0.0:
        return (0.0, 0.0, 0.0)
    return tuple(x / length for x in n)


def triangle_bytes(a, b, c):
    return struct.pack("<12fH", *normal(a, b, c), *a, *b, *c, 0)


def write(name, triangles, count=None, cut=None):
    """triangles: list of corner triples. count: header count (default len(triangles)).
    cut: keep only this many bytes of the file (truncation)."""
    header = ("feaprep bad_input binary STL: " + name).encode("ascii")
    assert len(header) <= 80 and not header.lower().startswith(b"solid")
    data = header.ljust(80, b"\0")
    data += struct.pack("<I", len(triangles) if count is None else count)
    for t in triangles:
        data += triangle_bytes(*t)
    if cut is not None:
        data = data[:cut]
    with open(os.path.join(OUT, name), "wb") as f:
        f.write(data)
    return len(data)


def corners(vertices, faces):
    return [tuple(vertices[i] for i in f) for f in faces]


def main():
    os.makedirs(OUT, exist_ok=True)

    # Control: the valid tetrahedron. 4 triangles, 284 bytes.
    write("good_tetrahedron_binary.stl", corners(V, TET))

    # not finite: v1 = (1, 0, NaN). The NaN is in z and v1's (x, y) = (1, 0) is shared by no
    # other vertex, so even a tolerance-based weld (OpenMesh's CmpVec, which compares x, then
    # y, then z) never has to order the NaN against a number. Facet 0 is (2,3,1) (a rotation of
    # (1,2,3)): first appearance numbers v2 -> 0, v3 -> 1, v1 -> 2, v0 -> 3; so "vertex 2".
    v = list(V)
    v[1] = (1.0, 0.0, float("nan"))
    write("nan_vertex_binary.stl", corners(v, [(2, 3, 1), (0, 2, 1), (0, 1, 3), (0, 3, 2)]))

    # zero-area face: v4 = (0.5,0,0), the midpoint of edge v0-v1. Face (0,1,3) is split into
    # (0,4,3), (4,1,3) and the T-junction is closed by the sliver (0,1,4): exactly collinear
    # (cross product exactly 0 in float32). Closed, consistently oriented, volume +1/6.
    # Facet order: (0,2,1) (0,3,2) (1,2,3) (0,4,3) (0,1,4) (4,1,3): "face 4".
    v = list(V) + [(0.5, 0.0, 0.0)]
    write("zero_area_face_binary.stl",
          corners(v, [(0, 2, 1), (0, 3, 2), (1, 2, 3), (0, 4, 3), (0, 1, 4), (4, 1, 3)]))

    # inconsistent orientation: facet 1 flipped, (0,1,3) -> (0,3,1). Its edges in order:
    # 0->3 (first use), 3->1 (first use), 1->0 (already used by facet 0 = (0,2,1)): "face 1".
    write("inconsistent_orientation_binary.stl",
          corners(V, [(0, 2, 1), (0, 3, 1), (0, 3, 2), (1, 2, 3)]))

    # oriented inward: every facet flipped. Closed and consistent, volume -1/6.
    write("oriented_inward_binary.stl", corners(V, [tuple(reversed(f)) for f in TET]))

    # truncated: header says 4 triangles (84 + 200 = 284 bytes expected), the file stops 20
    # bytes into triangle 3: 84 + 3*50 + 20 = 254 bytes, shorter than declared and not a whole
    # number of triangles.
    n = write("truncated_binary.stl", corners(V, TET), cut=84 + 3 * 50 + 20)
    assert n == 254

    # triangle count: 4 complete triangles (284 bytes) but the header says 2 (134 bytes
    # expected). The file is longer than declared, so it is not truncated; a reader that
    # trusted the header would silently read an open two-triangle surface.
    n = write("triangle_count_binary.stl", corners(V, TET), count=2)
    assert n == 284


if __name__ == "__main__":
    main()
