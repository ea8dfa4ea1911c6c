#!/usr/bin/env python3
"""Writes the bad-input files of issue 7 into files/ (simplify) and files_mesh/ (mesh): the
reader defects fuzzing found (OBJ corners, OFF counts and comments, PLY headers, binary PLY),
duplicate faces, and the solids the volume stages refuse (open, self-intersecting). Each is
the unit tetrahedron T of catalogue.tsv, or the 10 x 1 x 1 box B, with one defect. The
outputs are committed; rerun after changing this script and commit both (deterministic).

The huge files of zeros are not written here: bad_input_test.cpp makes them at run time
(rows named zeros_<N>mb.<ext>)."""
import os
import struct

HERE = os.path.dirname(os.path.abspath(__file__))
FILES = os.path.join(HERE, "files")
MESH = os.path.join(HERE, "files_mesh")

V = [(0, 0, 0), (1, 0, 0), (0, 1, 0), (0, 0, 1)]
TET = [(0, 2, 1), (0, 1, 3), (0, 3, 2), (1, 2, 3)]


def box(lo=(0, 0, 0), size=(10, 1, 1), first=0):
    """8 corners (index x + 2y + 4z) and 12 outward triangles."""
    pts = [(lo[0] + x * size[0], lo[1] + y * size[1], lo[2] + z * size[2]) for z in (0, 1) for y in (0, 1) for x in (0, 1)]
    quads = [(0, 2, 3, 1), (4, 5, 7, 6), (0, 1, 5, 4), (2, 6, 7, 3), (0, 4, 6, 2), (1, 3, 7, 5)]
    tris = []
    for a, b, c, d in quads:
        tris += [(first + a, first + b, first + c), (first + a, first + c, first + d)]
    return pts, tris


def fmt(x):
    return ("%g" % x)


def off(path, pts, tris, head="OFF\n", counts=None):
    with open(path, "w") as f:
        f.write(head)
        f.write(counts if counts is not None else "%d %d 0\n" % (len(pts), len(tris)))
        for p in pts:
            f.write(" ".join(fmt(c) for c in p) + "\n")
        for t in tris:
            f.write("3 " + " ".join(str(i) for i in t) + "\n")


def text(path, s):
    with open(path, "w") as f:
        f.write(s)


def ply_binary(path, pts, faces, count_override=None, trailing=b"", cut=0):
    head = ("ply\nformat binary_little_endian 1.0\nelement vertex %d\nproperty float x\nproperty float y\n"
            "property float z\nelement face %d\nproperty list uchar int vertex_indices\nend_header\n"
            % (len(pts), count_override if count_override is not None else len(faces))).encode()
    body = b"".join(struct.pack("<3f", *p) for p in pts)
    body += b"".join(struct.pack("<B", len(f)) + struct.pack("<%di" % len(f), *f) for f in faces)
    data = head + body + trailing
    if cut:
        data = data[:-cut]
    with open(path, "wb") as f:
        f.write(data)


def obj(path, lines):
    text(path, "\n".join(lines) + "\n")


def main():
    os.makedirs(MESH, exist_ok=True)
    tet_v = ["v %s" % " ".join(fmt(c) for c in p) for p in V]
    tet_f = ["f %d %d %d" % tuple(i + 1 for i in t) for t in TET]

    # --- files/: simplify ---
    off(os.path.join(FILES, "duplicate_face.off"), V, TET + [TET[1]])
    off(os.path.join(FILES, "duplicate_face_reversed.off"), V, TET[:3] + [(1, 3, 2), TET[3]])
    text(os.path.join(FILES, "off_face_two_vertices.off"), "OFF\n4 4 0\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n3 0 2 1\n2 0 1\n3 0 3 2\n3 1 2 3\n")
    text(os.path.join(FILES, "off_negative_face_size.off"), "OFF\n4 4 0\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n3 0 2 1\n-1 0 1 3\n3 0 3 2\n3 1 2 3\n")
    off(os.path.join(FILES, "off_counts_on_first_line.off"), V, TET, head="OFF 4 4 0\n", counts="")
    text(os.path.join(FILES, "off_more_data_than_counts.off"), "OFF\n4 3 0\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 3\n")
    off(os.path.join(FILES, "off_comment_before_counts.off"), V, TET, head="OFF\n# exported by a scanner\n")
    with open(os.path.join(FILES, "off_binary.off"), "wb") as f:
        f.write(b"OFF BINARY\n" + struct.pack(">3i", 4, 4, 0) + b"".join(struct.pack(">3f", *p) for p in V))
    obj(os.path.join(FILES, "obj_corner_without_vertex.obj"), tet_v + tet_f[:2] + ["f /1 4 3", tet_f[3]])
    obj(os.path.join(FILES, "obj_forward_reference.obj"), tet_f[:1] + tet_v + tet_f[1:])
    obj(os.path.join(FILES, "obj_texture_index_out_of_range.obj"), tet_v + ["vt 0 0"] + tet_f[:3] + ["f 2/1 3/2 4/1"])
    obj(os.path.join(FILES, "obj_vertex_not_a_number.obj"), tet_v[:1] + ["v 1 0 zero"] + tet_v[2:] + tet_f)
    text(os.path.join(FILES, "ply_mangled_header.ply"),
         "ply\nformat ascii 1.0\nelemeend_heant veztex 4\nproperty float x\nproperty float y\nproperty float z\n"
         "element face 4\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n"
         "3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 3\n")
    text(os.path.join(FILES, "ply_no_face_element.ply"),
         "ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\nproperty float z\nend_header\n"
         "0 0 0\n1 0 0\n0 1 0\n0 0 1\n")
    text(os.path.join(FILES, "ply_vertex_count_too_large.ply"),
         "ply\nformat ascii 1.0\nelement vertex 4000000000\nproperty float x\nproperty float y\nproperty float z\n"
         "element face 4\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n"
         "3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 3\n")
    ply_binary(os.path.join(FILES, "good_tetrahedron_binary.ply"), V, TET)
    ply_binary(os.path.join(FILES, "ply_binary_truncated.ply"), V, TET, cut=7)
    ply_binary(os.path.join(FILES, "ply_binary_index_out_of_range.ply"), V, TET[:2] + [(0, 3, 9)] + TET[3:])
    ply_binary(os.path.join(FILES, "ply_binary_trailing_bytes.ply"), V, TET, trailing=b"\0" * 13)
    text(os.path.join(FILES, "stl_ascii_corner_not_a_number.stl"),
         "solid t\n" + "".join(
             "facet normal 0 0 0\nouter loop\n" + "".join("vertex %s\n" % ("1 0 O" if (k == 1 and c == 1) else " ".join(fmt(x) for x in V[c])) for c in t) + "endloop\nendfacet\n"
             for k, t in enumerate(TET)) + "endsolid t\n")

    # --- files_mesh/: mesh (closed solids only) ---
    pts, tris = box()
    off(os.path.join(MESH, "good_box.off"), pts, tris)
    p2, t2 = box(lo=(0, 3, 0), first=8)
    off(os.path.join(MESH, "good_two_boxes.off"), pts + p2, tris + t2)
    off(os.path.join(MESH, "open_box.off"), pts, tris[:-2])
    crossing = list(pts)
    crossing[7] = (10, 1, -1)  # the top far corner pushed through the bottom face
    off(os.path.join(MESH, "crossing_box.off"), crossing, tris)
    p3, t3 = box(lo=(5, 0.5, 0.5), first=8)
    off(os.path.join(MESH, "overlapping_boxes.off"), pts + p3, tris + t3)


if __name__ == "__main__":
    main()
