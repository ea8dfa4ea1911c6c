#!/usr/bin/env python3
"""Reference model of `feaprep simplify IN OUT` input checking, for the bad-input suite only.

This is not feaprep. It implements the reading and validation contract that catalogue.tsv is
written against, independently of OpenMesh, so that the catalogue can be checked without the
real command line:

    tests/bad_input/reference_feaprep.py --check-catalogue   # every row, in both check orders
    FEAPREP_EXE=$PWD/tests/bad_input/reference_feaprep.py build/tests/bad_input/bad_input_test

On success it copies the surface (as ASCII STL, via a temporary name renamed at the end); it
simplifies nothing. On failure it prints one line `<stage>: <file>: [<element> <index>: ]<reason>`
to stderr and exits 1.

Contract (0-based indices, file order; STL vertices welded by exact coordinate, numbered in
order of first appearance; STL faces are facets in file order, none dropped):
  read:     cannot open, unsupported format, truncated, triangle count (binary STL)
  validate: no faces
            per vertex:  not finite
            per face:    index out of range, repeated vertex, zero-area face
            per face, its edges a->b, b->c, c->a:
                         non-manifold edge (at the 3rd face on an undirected edge),
                         inconsistent orientation (at the 2nd face using a directed edge)
            per vertex:  non-manifold vertex (more than one fan)
            closed only: oriented inward (negative enclosed volume)
"""

import math
import os
import shutil
import struct
import sys
import tempfile


class Error(Exception):
    def __init__(self, stage, file, element, index, reason):
        self.stage, self.file, self.element, self.index, self.reason = (
            stage, file, element, index, reason)
        where = f"{element} {index}: " if element else ""
        super().__init__(f"{stage}: {file}: {where}{reason}")


# ----------------------------------------------------------------------------------- reading

def read_soup(path):
    ext = os.path.splitext(path)[1].lower()
    if ext not in (".obj", ".off", ".stl", ".ply"):
        raise Error("read", path, "", -1, "unsupported format")
    try:
        with open(path, "rb") as f:
            data = f.read()
    except OSError:
        raise Error("read", path, "", -1, "cannot open")
    reader = {".obj": read_obj, ".off": read_off, ".stl": read_stl, ".ply": read_ply}[ext]
    return reader(path, data)


def tokens_of(path, text):
    out = []
    for line in text.splitlines():
        line = line.split("#", 1)[0]
        out.extend(line.split())
    return out


class Tokens:
    def __init__(self, path, toks):
        self.path, self.toks, self.pos = path, toks, 0

    def next(self):
        if self.pos >= len(self.toks):
            raise Error("read", self.path, "", -1, "truncated")
        self.pos += 1
        return self.toks[self.pos - 1]

    def number(self):
        return float(self.next())

    def integer(self):
        return int(self.next())


def fan(poly):
    return [(poly[0], poly[i], poly[i + 1]) for i in range(1, len(poly) - 1)]


def read_off(path, data):
    t = Tokens(path, tokens_of(path, data.decode("ascii")))
    if t.next() != "OFF":
        raise Error("read", path, "", -1, "not an OFF file")
    nv, nf, _ = t.integer(), t.integer(), t.integer()
    points = [(t.number(), t.number(), t.number()) for _ in range(nv)]
    faces = []
    for _ in range(nf):
        n = t.integer()
        faces += fan([t.integer() for _ in range(n)])
    return points, faces


def read_ply(path, data):
    text = data.decode("ascii")
    head, sep, body = text.partition("end_header")
    if not sep or not head.startswith("ply"):
        raise Error("read", path, "", -1, "truncated")
    elements = []
    for line in head.splitlines():
        w = line.split()
        if not w:
            continue
        if w[0] == "format" and w[1] != "ascii":
            raise Error("read", path, "", -1, "only ascii PLY in the reference")
        if w[0] == "element":
            elements.append((w[1], int(w[2]), []))
        if w[0] == "property":
            elements[-1][2].append(w[1:])
    t = Tokens(path, body.split())
    points, faces = [], []
    for name, count, props in elements:
        for _ in range(count):
            values = {}
            for p in props:
                if p[0] == "list":
                    n = t.integer()
                    values[p[3]] = [t.integer() for _ in range(n)]
                else:
                    values[p[1]] = t.number()
            if name == "vertex":
                points.append((values["x"], values["y"], values["z"]))
            elif name == "face":
                faces += fan(values.get("vertex_indices", values.get("vertex_index")))
    return points, faces


def read_obj(path, data):
    points, faces = [], []
    for line in data.decode("ascii").splitlines():
        w = line.split("#", 1)[0].split()
        if not w:
            continue
        if w[0] == "v":
            points.append(tuple(float(x) for x in w[1:4]))
        elif w[0] == "f":
            idx = []
            for x in w[1:]:
                i = int(x.split("/")[0])
                idx.append(i - 1 if i > 0 else len(points) + i)
            faces += fan(idx)
    return points, faces


def read_stl(path, data):
    if data.lstrip().lower().startswith(b"solid"):
        return read_stl_ascii(path, data)
    if len(data) < 84:
        raise Error("read", path, "", -1, "truncated")
    n = struct.unpack_from("<I", data, 80)[0]
    expected = 84 + 50 * n
    if len(data) > expected or (len(data) - 84) % 50 == 0 and len(data) != expected:
        raise Error("read", path, "", -1,
                    f"triangle count {n} in the header, file holds {(len(data) - 84) / 50:g}")
    if len(data) < expected:
        raise Error("read", path, "", -1, "truncated")
    corners = []
    for i in range(n):
        vals = struct.unpack_from("<12f", data, 84 + 50 * i)
        corners.append([vals[3:6], vals[6:9], vals[9:12]])
    return weld(corners)


def read_stl_ascii(path, data):
    w = data.decode("ascii").split()
    corners, cur = [], []
    for i, tok in enumerate(w):
        if tok == "vertex":
            cur.append(tuple(float(x) for x in w[i + 1:i + 4]))
            if len(cur) == 3:
                corners.append(cur)
                cur = []
    return weld(corners)


def weld(facets):
    """Exact-coordinate weld (bit pattern of float32), numbered by first appearance."""
    index, points, faces = {}, [], []
    for facet in facets:
        f = []
        for p in facet:
            key = struct.pack("<3f", *p)
            if key not in index:
                index[key] = len(points)
                points.append(struct.unpack("<3f", key))
            f.append(index[key])
        faces.append(tuple(f))
    return points, faces


# -------------------------------------------------------------------------------- validation

def sub(a, b):
    return [a[i] - b[i] for i in range(3)]


def cross(u, w):
    return [u[1] * w[2] - u[2] * w[1], u[2] * w[0] - u[0] * w[2], u[0] * w[1] - u[1] * w[0]]


def norm(u):
    return math.sqrt(sum(x * x for x in u))


def validate(points, faces, path, separate_passes=False):
    """separate_passes: run each face check over all faces before the next, and all
    non-manifold edges before any orientation check (the other reading of the order)."""
    def fail(element, index, reason):
        raise Error("validate", path, element, index, reason)

    if not faces:
        fail("", -1, "no faces")
    for i, p in enumerate(points):
        if not all(math.isfinite(x) for x in p):
            fail("vertex", i, "not finite")

    def out_of_range(f):
        return any(v < 0 or v >= len(points) for v in f)

    def repeated(f):
        return len(set(f)) < 3

    def zero_area(f):
        a, b, c = (points[v] for v in f)
        u, w = sub(b, a), sub(c, a)
        return norm(cross(u, w)) <= 1e-12 * norm(u) * norm(w)

    checks = [(out_of_range, "index out of range"), (repeated, "repeated vertex"),
              (zero_area, "zero-area face")]
    if separate_passes:
        for check, reason in checks:
            for i, f in enumerate(faces):
                if check(f):
                    fail("face", i, reason)
    else:
        for i, f in enumerate(faces):
            for check, reason in checks:
                if check(f):
                    fail("face", i, reason)

    def edges(f):
        return [(f[0], f[1]), (f[1], f[2]), (f[2], f[0])]

    undirected, directed = {}, {}
    for i, f in enumerate(faces):
        for a, b in edges(f):
            undirected.setdefault((min(a, b), max(a, b)), []).append(i)
            directed.setdefault((a, b), []).append(i)
    if separate_passes:
        bad = [fs[2] for fs in undirected.values() if len(fs) >= 3]
        if bad:
            fail("face", min(bad), "non-manifold edge")
        bad = [fs[1] for fs in directed.values() if len(fs) >= 2]
        if bad:
            fail("face", min(bad), "inconsistent orientation")
    else:
        seen_u, seen_d = {}, set()
        for i, f in enumerate(faces):
            for a, b in edges(f):
                k = (min(a, b), max(a, b))
                seen_u[k] = seen_u.get(k, 0) + 1
                if seen_u[k] == 3:
                    fail("face", i, "non-manifold edge")
                if (a, b) in seen_d:
                    fail("face", i, "inconsistent orientation")
                seen_d.add((a, b))

    # Fans: faces around v, joined when they share an edge (v, w).
    around = {}
    for i, f in enumerate(faces):
        for v in f:
            around.setdefault(v, []).append(i)
    for v in sorted(around):
        fs = around[v]
        parent = {i: i for i in fs}

        def find(i):
            while parent[i] != i:
                i = parent[i]
            return i
        for i in fs:
            for j in fs:
                if i < j and len(set(faces[i]) & set(faces[j])) >= 2:
                    parent[find(i)] = find(j)
        if len({find(i) for i in fs}) > 1:
            fail("vertex", v, "non-manifold vertex")

    closed = all(len(fs) == 2 for fs in undirected.values())
    volume = sum(
        sum(x * y for x, y in zip(points[f[0]], cross(points[f[1]], points[f[2]]))) / 6.0
        for f in faces)
    if closed and volume < 0:
        fail("", -1, f"oriented inward (enclosed volume {volume:g})")
    return closed, volume


# ------------------------------------------------------------------------------------ output

def write_ascii_stl(points, faces, out):
    folder = os.path.dirname(os.path.abspath(out))
    fd, tmp = tempfile.mkstemp(dir=folder, suffix=".tmp")
    with os.fdopen(fd, "w") as f:
        f.write("solid reference\n")
        for tri in faces:
            f.write(" facet normal 0 0 0\n  outer loop\n")
            for v in tri:
                f.write("   vertex %.9g %.9g %.9g\n" % points[v])
            f.write("  endloop\n endfacet\n")
        f.write("endsolid reference\n")
    os.replace(tmp, out)


def simplify(inp, out, separate_passes=False):
    points, faces = read_soup(inp)
    closed, volume = validate(points, faces, inp, separate_passes)
    return points, faces, closed, volume


def check_catalogue():
    here = os.path.dirname(os.path.abspath(__file__))
    ok = True
    with open(os.path.join(here, "catalogue.tsv")) as f:
        rows = [l.rstrip("\n").split("\t") for l in f if l.strip() and not l.startswith("#")]
    for row in rows:
        name, reason, element, index = row[0], row[1], row[2], int(row[3])
        path = os.path.join(here, "files", name)
        got = []
        for separate in (False, True):
            try:
                simplify(path, None, separate)
                got.append(("-", "-", -1))
            except Error as e:
                got.append((e.reason, e.element or "-", e.index))
        want_ok = reason == "-"
        row_ok = all(g == got[0] for g in got)  # both readings of the check order agree
        for g in got:
            good = (g[0] == "-") if want_ok else (
                reason in g[0] and (element == "-" or (g[1] == element and g[2] == index)))
            row_ok = row_ok and good
        ok = ok and row_ok
        status = "ok  " if row_ok else "FAIL"
        print(f"{status} {name:40s} want {reason!r} {element} {index}   got {got}")
    return ok


def main(argv):
    if argv[1:] == ["--check-catalogue"]:
        return 0 if check_catalogue() else 1
    if len(argv) != 4 or argv[1] != "simplify":
        print("usage: reference_feaprep.py simplify IN OUT | --check-catalogue", file=sys.stderr)
        return 2
    try:
        points, faces, closed, volume = simplify(argv[2], argv[3])
        write_ascii_stl(points, faces, argv[3])
    except Error as e:
        print(e, file=sys.stderr)
        return 1
    print(f"{len(points)} vertices, {len(faces)} faces, closed={closed}, volume={volume:g}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
