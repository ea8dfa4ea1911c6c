// validate.cpp: the checks every input passes before any work starts (issue: "validate
// before work starts"), in a fixed order so the first offending element is well defined:
//   1. at least one face; 2. per vertex: finite coordinates;
//   3. per face: indices in range, three distinct vertices, non-zero area;
//   4. per undirected edge: at most two faces (else "non-manifold edge", reported at the
//      third face), used once in each direction (else "inconsistent orientation", reported
//      at the second face using the same directed edge); the smallest such face is named;
//   5. per vertex: its faces form one fan (else "non-manifold vertex");
//   6. closed surfaces: enclosed volume positive (else "oriented inward").
// Edges are found by sorting (key = min << 32 | max) rather than hashing: linear memory,
// deterministic, fast for millions of faces. The sorts go by the smallest vertex first
// (sort_by_key_then: a counting sort, then a few items per vertex), in the same order as a
// std::sort of the whole keys (on the 1.76-million-face part 1.2-1.5 s of validation was
// mostly those two sorts).
#include "simplify/validate.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <numeric>

#include "common/counting_sort.h"
#include "common/error.h"

namespace feaprep {
namespace {

struct UnionFind {
  std::vector<int> parent;
  explicit UnionFind(size_t n) : parent(n) { std::iota(parent.begin(), parent.end(), 0); }
  int find(int x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  }
  void unite(int a, int b) {
    a = find(a);
    b = find(b);
    if (a != b) parent[std::max(a, b)] = std::min(a, b);
  }
};

struct HalfEdge {
  std::uint64_t key;  // min << 32 | max of the two vertex ids
  int face;
  int corner;         // 0..2: the edge goes from corner to corner+1
  bool operator<(const HalfEdge& o) const { return key != o.key ? key < o.key : face < o.face; }
};

using P3 = std::array<double, 3>;
P3 sub(const P3& a, const P3& b) { return {a[0] - b[0], a[1] - b[1], a[2] - b[2]}; }
P3 cross(const P3& a, const P3& b) {
  return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}
double dot(const P3& a, const P3& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }

}  // namespace

ValidationReport validate_soup(const TriangleSoup& soup, const std::string& file) {
  auto fail = [&](const char* element, long long index, const std::string& reason) {
    throw Error("validate", file, element, index, reason);
  };
  ValidationReport rep;
  const long nv = static_cast<long>(soup.points.size());
  const long nf = static_cast<long>(soup.faces.size());
  rep.vertices = nv;
  rep.faces = nf;
  if (nf == 0) fail("", -1, "no faces: the file holds " + std::to_string(nv) + " vertices and no faces");

  // 2. finite coordinates, bounding box
  P3 lo{INFINITY, INFINITY, INFINITY}, hi{-INFINITY, -INFINITY, -INFINITY};
  for (long i = 0; i < nv; ++i) {
    const P3& p = soup.points[i];
    for (int c = 0; c < 3; ++c) {
      if (!std::isfinite(p[c])) fail("vertex", i, "coordinate is not finite (" + std::to_string(p[c]) + ")");
      lo[c] = std::min(lo[c], p[c]);
      hi[c] = std::max(hi[c], p[c]);
    }
  }

  // 3. per face
  std::vector<char> used(nv, 0);
  for (long f = 0; f < nf; ++f) {
    const auto& t = soup.faces[f];
    for (int c = 0; c < 3; ++c)
      if (t[c] < 0 || t[c] >= nv)
        fail("face", f, "vertex index out of range (" + std::to_string(t[c]) + ", the file has " +
                            std::to_string(nv) + " vertices)");
    if (t[0] == t[1] || t[1] == t[2] || t[0] == t[2])
      fail("face", f, "repeated vertex (" + std::to_string(t[0]) + " " + std::to_string(t[1]) + " " +
                          std::to_string(t[2]) + ")");
    const P3 e0 = sub(soup.points[t[1]], soup.points[t[0]]);
    const P3 e1 = sub(soup.points[t[2]], soup.points[t[0]]);
    const P3 e2 = sub(soup.points[t[2]], soup.points[t[1]]);
    const double emax = std::max({dot(e0, e0), dot(e1, e1), dot(e2, e2)});
    const P3 n = cross(e0, e1);
    // |n| = 2 area; "zero" means collinear to within rounding of the longest edge.
    if (!(std::sqrt(dot(n, n)) > 1e-12 * emax)) fail("face", f, "zero-area face (its vertices are collinear or coincident)");
    for (int c = 0; c < 3; ++c) used[t[c]] = 1;
  }
  for (long i = 0; i < nv; ++i) rep.unreferenced_vertices += used[i] ? 0 : 1;

  // 3b. duplicate faces (the same three vertices, in either orientation): the first face that
  // repeats an earlier one. Checked before the edges, which would call it non-manifold or
  // inconsistently oriented without saying why.
  {
    std::vector<std::pair<std::array<int, 3>, long>> keyed(nf);
    for (long f = 0; f < nf; ++f) {
      std::array<int, 3> k = soup.faces[f];
      std::sort(k.begin(), k.end());
      keyed[f] = {k, f};
    }
    sort_by_key_then(&keyed, nv, [](const auto& x) { return x.first[0]; },
                     [](const auto& x, const auto& y) { return x < y; });
    long dup = -1, twin = -1;
    for (long i = 1; i < nf; ++i)
      if (keyed[i].first == keyed[i - 1].first && (i < 2 || keyed[i - 1].first != keyed[i - 2].first))
        if (dup < 0 || keyed[i].second < dup) dup = keyed[i].second, twin = keyed[i - 1].second;
    if (dup >= 0) {
      const auto& a = soup.faces[dup];
      const auto& b = soup.faces[twin];
      // same cyclic order = same orientation
      const bool same = (a[0] == b[0] && a[1] == b[1]) || (a[0] == b[1] && a[1] == b[2]) || (a[0] == b[2] && a[1] == b[0]);
      fail("face", dup, "duplicate face: the same vertices as face " + std::to_string(twin) +
                            (same ? "" : " (reversed)"));
    }
  }

  // 4. edges
  std::vector<HalfEdge> he;
  he.reserve(3 * nf);
  for (long f = 0; f < nf; ++f)
    for (int c = 0; c < 3; ++c) {
      std::uint64_t a = soup.faces[f][c], b = soup.faces[f][(c + 1) % 3];
      he.push_back({std::min(a, b) << 32 | std::max(a, b), static_cast<int>(f), c});
    }
  sort_by_key_then(&he, nv, [](const HalfEdge& e) { return static_cast<long>(e.key >> 32); },
                   [](const HalfEdge& x, const HalfEdge& y) { return x < y; });
  long bad_face = -1;
  std::string bad_reason;
  auto note = [&](long f, const std::string& why) {
    if (bad_face < 0 || f < bad_face) {
      bad_face = f;
      bad_reason = why;
    }
  };
  UnionFind corners(3 * nf);  // corner (f, c) = 3 f + c
  for (size_t i = 0; i < he.size();) {
    size_t j = i;
    while (j < he.size() && he[j].key == he[i].key) ++j;
    const long count = static_cast<long>(j - i);
    const int a = static_cast<int>(he[i].key >> 32), b = static_cast<int>(he[i].key & 0xffffffffu);
    // (the edge's name only for a message: made for each of the large part's 2.6 million edges
    // it took about 0.2 s)
    auto edge = [&] { return "(" + std::to_string(a) + ", " + std::to_string(b) + ")"; };
    if (count == 1) {
      ++rep.boundary_edges;
    } else if (count > 2) {
      note(he[i + 2].face, "non-manifold edge " + edge() + ": shared by " + std::to_string(count) + " faces");
    } else {
      const HalfEdge& x = he[i];
      const HalfEdge& y = he[i + 1];
      const int x_from = soup.faces[x.face][x.corner], y_from = soup.faces[y.face][y.corner];
      if (x_from == y_from) {
        note(y.face, "inconsistent orientation: faces " + std::to_string(x.face) + " and " +
                         std::to_string(y.face) + " traverse edge " + edge() + " in the same direction");
      } else {
        // the faces meet at both edge ends: join their corners there (for the fan test)
        for (int v : {a, b}) {
          int cx = 0, cy = 0;
          for (int c = 0; c < 3; ++c) {
            if (soup.faces[x.face][c] == v) cx = c;
            if (soup.faces[y.face][c] == v) cy = c;
          }
          corners.unite(3 * x.face + cx, 3 * y.face + cy);
        }
      }
    }
    i = j;
  }
  if (bad_face >= 0) fail("face", bad_face, bad_reason);

  // 5. one fan per vertex: the corners of a vertex must be one connected set
  std::vector<int> fan_root(nv, -1);
  long bad_vertex = -1;
  for (long f = 0; f < nf; ++f)
    for (int c = 0; c < 3; ++c) {
      const int v = soup.faces[f][c];
      const int root = corners.find(3 * static_cast<int>(f) + c);
      if (fan_root[v] < 0) fan_root[v] = root;
      else if (fan_root[v] != root && (bad_vertex < 0 || v < bad_vertex)) bad_vertex = v;
    }
  if (bad_vertex >= 0)
    fail("vertex", bad_vertex, "non-manifold vertex: its faces form more than one fan (surfaces touch at a point)");

  // components (by shared vertices) and enclosed volume (divergence theorem)
  UnionFind comp(nv);
  double vol6 = 0;
  for (long f = 0; f < nf; ++f) {
    const auto& t = soup.faces[f];
    comp.unite(t[0], t[1]);
    comp.unite(t[1], t[2]);
    vol6 += dot(soup.points[t[0]], cross(soup.points[t[1]], soup.points[t[2]]));
  }
  for (long i = 0; i < nv; ++i)
    if (used[i] && comp.find(static_cast<int>(i)) == i) ++rep.components;
  rep.enclosed_volume = vol6 / 6;
  rep.bbox_diagonal = std::sqrt(dot(sub(hi, lo), sub(hi, lo)));

  // 6. orientation of closed surfaces
  if (rep.closed() && rep.enclosed_volume < 0)
    fail("", -1, "the closed surface is oriented inward (enclosed volume " + std::to_string(rep.enclosed_volume) +
                     " < 0): flip every face");
  return rep;
}

namespace {

// 30-bit Morton code of a point in [lo, lo + ext]: 10 bits per axis, interleaved.
std::uint32_t morton(const std::array<double, 3>& p, const P3& lo, const P3& ext) {
  auto spread = [](std::uint32_t x) {  // 10 bits -> every third bit
    x &= 0x3ff;
    x = (x | (x << 16)) & 0x030000ff;
    x = (x | (x << 8)) & 0x0300f00f;
    x = (x | (x << 4)) & 0x030c30c3;
    x = (x | (x << 2)) & 0x09249249;
    return x;
  };
  std::uint32_t code = 0;
  for (int c = 0; c < 3; ++c) {
    const double t = ext[c] > 0 ? (p[c] - lo[c]) / ext[c] : 0.0;
    code |= spread(static_cast<std::uint32_t>(std::clamp(t, 0.0, 1.0) * 1023.0)) << c;
  }
  return code;
}

// `order` sorted by the 30-bit codes of its items, stably: three counting sorts by 10 bits
// each, the lowest first (std::stable_sort's order, in linear time).
void sort_by_code(std::vector<int>* order, const std::vector<std::uint32_t>& code) {
  std::vector<int> sorted, start;
  std::vector<std::vector<int>> scratch;
  for (int shift = 0; shift < 30; shift += 10) {
    const std::vector<int>& in = *order;
    counting_sort_in_parts(
        static_cast<long>(in.size()), 1024, 1, 1, [&](long t, auto&& fn) { fn((code[in[t]] >> shift) & 1023); },
        [&](long total) { sorted.resize(total); }, [&](long at, long t) { sorted[at] = in[t]; }, &start, &scratch);
    order->swap(sorted);
  }
}

}  // namespace

void build_surface(const TriangleSoup& soup, Surface* out) {
  Mesh& m = out->mesh;
  const long nv = static_cast<long>(soup.points.size());
  const long nf = static_cast<long>(soup.faces.size());
  std::vector<int> used(nv, 0);
  for (const auto& t : soup.faces)
    for (int c = 0; c < 3; ++c) used[t[c]] = 1;
  // Vertices and faces enter the mesh in Morton (Z-curve) order of their positions: elements
  // near in space are near in memory, which every pass's ring walks profit from. Their
  // original indices are kept as properties.
  P3 lo{INFINITY, INFINITY, INFINITY}, hi{-INFINITY, -INFINITY, -INFINITY};
  for (const auto& p : soup.points)
    for (int c = 0; c < 3; ++c) {
      lo[c] = std::min(lo[c], p[c]);
      hi[c] = std::max(hi[c], p[c]);
    }
  const P3 ext = sub(hi, lo);
  std::vector<std::uint32_t> code(nv);
  std::vector<int> order;
  order.reserve(nv);
  for (long i = 0; i < nv; ++i) {
    code[i] = morton(soup.points[i], lo, ext);
    if (used[i]) order.push_back(static_cast<int>(i));
  }
  sort_by_code(&order, code);
  std::vector<Mesh::VertexHandle> vh(nv);
  m.reserve(order.size(), 3 * soup.faces.size() / 2, soup.faces.size());
  for (int i : order) {
    const auto& p = soup.points[i];
    vh[i] = m.add_vertex(Mesh::Point(p[0], p[1], p[2]));
    m.property(out->original_vertex, vh[i]) = i;
  }
  std::vector<int> face_order(nf);
  std::iota(face_order.begin(), face_order.end(), 0);
  auto first_vertex = [&](int f) {
    const auto& t = soup.faces[f];
    return std::min({vh[t[0]].idx(), vh[t[1]].idx(), vh[t[2]].idx()});
  };
  // stably by their first vertex: by that key, then by face index
  sort_by_key_then(&face_order, static_cast<long>(order.size()), first_vertex, [](int a, int b) { return a < b; });
  for (int f : face_order) {
    const auto& t = soup.faces[f];
    const Mesh::FaceHandle fh = m.add_face(vh[t[0]], vh[t[1]], vh[t[2]]);
    FEAPREP_ASSERT(fh.is_valid());  // validate_soup admits only what OpenMesh can represent
    m.property(out->original_face, fh) = f;
    m.property(out->region, fh) = 0;
  }
}

}  // namespace feaprep
