// mesher.cpp: TetGen in library mode. TetGen throws an int on failure and prints to stdout;
// both are contained here (see FIELD-NOTES on its codes and its -o2 node order).
#include "fea/mesher.h"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <map>
#include <sstream>
#include <unordered_map>

#ifndef TETLIBRARY
#define TETLIBRARY
#endif
#include <tetgen.h>

#include "common/error.h"
#include "fea/tet_geometry.h"
#include "fea/tetgen_fix.h"

namespace feaprep::fea {

bool MeshOptions::is_valid(std::string* why) const {
  auto bad = [&](const std::string& s) { *why = s; return false; };
  if (!(radius_edge_ratio > 1.0 && std::isfinite(radius_edge_ratio)))
    return bad("radius_edge_ratio must be > 1 (TetGen's default is 2.0)");
  if (!(min_dihedral_deg >= 0.0 && min_dihedral_deg < 70.0))
    return bad("min_dihedral_deg must be in [0, 70)");
  if (!(max_volume >= 0.0 && std::isfinite(max_volume))) return bad("max_volume must be >= 0");
  if (order != 1 && order != 2) return bad("order must be 1 or 2");
  for (size_t i = 0; i < point_size.size(); ++i)
    if (!(point_size[i] > 0 && std::isfinite(point_size[i])))
      return bad("point_size: point " + std::to_string(i) + " has a size that is not positive");
  if (!point_size.empty() && !size.points.empty()) return bad("give a background size field or point sizes, not both");
  if (!size.points.empty() || !size.tets.empty()) {
    if (size.size.size() != size.points.size())
      return bad("the size field needs one size per background point");
    if (size.tets.empty()) return bad("the size field's background mesh has no tetrahedra");
    for (size_t i = 0; i < size.size.size(); ++i)
      if (!(size.size[i] > 0 && std::isfinite(size.size[i])))
        return bad("size field: point " + std::to_string(i) + " has a size that is not positive");
    for (size_t t = 0; t < size.tets.size(); ++t)
      for (int v : size.tets[t])
        if (v < 0 || v >= static_cast<int>(size.points.size()))
          return bad("size field: tetrahedron " + std::to_string(t) + " names a point that does not exist");
  }
  return true;
}

std::string MeshOptions::switches() const {
  std::ostringstream s;
  s.precision(10);
  s << (plc ? "p" : "");
  if (quality) {
    s << "q" << radius_edge_ratio;
    if (min_dihedral_deg > 0) s << "/" << min_dihedral_deg;
  }
  if (max_volume > 0) s << "a" << max_volume;
  if (order == 2) s << "o2";
  if (!size.points.empty() || !point_size.empty()) s << "m";
  s << "z";  // zero-based indices
  if (!verbose) s << "Q";
  return s.str();
}

namespace {

// TetGen prints with printf, also when it fails ("Found two facets intersect each other...");
// while it runs, stdout goes to /dev/null: its findings reach the user as our one-line error
// (which names the faces), and --json output stays clean. Verbose (--verbose): to stderr.
class QuietStdout {
 public:
  explicit QuietStdout(bool to_stderr = false) {
    std::fflush(stdout);
    saved_ = ::dup(1);
    const int target = to_stderr ? ::dup(2) : ::open("/dev/null", O_WRONLY);
    if (target >= 0) {
      ::dup2(target, 1);
      ::close(target);
    }
  }
  ~QuietStdout() {
    std::fflush(stdout);
    if (saved_ >= 0) {
      ::dup2(saved_, 1);
      ::close(saved_);
    }
  }
  QuietStdout(const QuietStdout&) = delete;
  QuietStdout& operator=(const QuietStdout&) = delete;

 private:
  int saved_ = -1;
};

std::string tetgen_reason(int code) {
  switch (code) {
    case 1: return "TetGen ran out of memory";
    case 2: return "TetGen reported an internal error";
    case 3: return "the surface intersects itself";
    case 4: return "the surface has a feature smaller than TetGen's tolerance (very small or sliver faces)";
    case 5: return "two facets of the surface are too close to each other";
    case 10: return "TetGen rejected the input";
    default: return "TetGen failed with code " + std::to_string(code);
  }
}

using Key = std::array<int, 3>;
Key sorted(int a, int b, int c) {
  Key k{a, b, c};
  std::sort(k.begin(), k.end());
  return k;
}
struct KeyHash {
  size_t operator()(const Key& k) const {
    return (static_cast<size_t>(k[0]) * 73856093u) ^ (static_cast<size_t>(k[1]) * 19349663u) ^
           (static_cast<size_t>(k[2]) * 83492791u);
  }
};

// Every edge must have exactly two faces, in opposite directions: a closed, oriented,
// 2-manifold surface (the only input TetGen can fill).
void check_closed(const TriSurface& s) {
  std::map<std::pair<int, int>, int> directed;  // (a, b) -> face
  const long n_pts = static_cast<long>(s.points.size());
  for (size_t f = 0; f < s.faces.size(); ++f) {
    const auto& t = s.faces[f];
    for (int k = 0; k < 3; ++k) {
      if (t[k] < 0 || t[k] >= n_pts)
        throw Error("mesh", s.source, "face", static_cast<long>(f), "names a vertex that does not exist");
      const int a = t[k], b = t[(k + 1) % 3];
      if (a == b) throw Error("mesh", s.source, "face", static_cast<long>(f), "repeats a vertex");
      if (!directed.emplace(std::make_pair(a, b), static_cast<int>(f)).second)
        throw Error("mesh", s.source, "face", static_cast<long>(f),
                    "edge (" + std::to_string(a) + ", " + std::to_string(b) +
                        ") is used twice in the same direction (non-manifold or inconsistently oriented)");
    }
  }
  for (const auto& [e, f] : directed)
    if (!directed.count({e.second, e.first}))
      throw Error("mesh", s.source, "face", f,
                  "edge (" + std::to_string(e.first) + ", " + std::to_string(e.second) +
                      ") has no neighbour face: the surface is not closed, and only a closed solid can be meshed");
}

void fill_input(const TriSurface& s, tetgenio* in) {
  in->firstnumber = 0;
  in->numberofpoints = static_cast<int>(s.points.size());
  in->pointlist = new REAL[3 * s.points.size()];
  for (size_t i = 0; i < s.points.size(); ++i)
    for (int k = 0; k < 3; ++k) in->pointlist[3 * i + k] = s.points[i][k];
  in->numberoffacets = static_cast<int>(s.faces.size());
  in->facetlist = new tetgenio::facet[s.faces.size()];
  in->facetmarkerlist = new int[s.faces.size()];
  for (size_t f = 0; f < s.faces.size(); ++f) {
    tetgenio::facet& fc = in->facetlist[f];
    tetgenio::init(&fc);
    fc.numberofpolygons = 1;
    fc.polygonlist = new tetgenio::polygon[1];
    tetgenio::init(&fc.polygonlist[0]);
    fc.polygonlist[0].numberofvertices = 3;
    fc.polygonlist[0].vertexlist = new int[3];
    for (int k = 0; k < 3; ++k) fc.polygonlist[0].vertexlist[k] = s.faces[f][k];
    const int region = s.face_region.empty() ? 0 : s.face_region[f];
    in->facetmarkerlist[f] = region + 1;
  }
}

void fill_background(const SizeField& sf, tetgenio* bg) {
  bg->firstnumber = 0;
  bg->numberofpoints = static_cast<int>(sf.points.size());
  bg->pointlist = new REAL[3 * sf.points.size()];
  bg->numberofpointmtrs = 1;
  bg->pointmtrlist = new REAL[sf.points.size()];
  for (size_t i = 0; i < sf.points.size(); ++i) {
    for (int k = 0; k < 3; ++k) bg->pointlist[3 * i + k] = sf.points[i][k];
    bg->pointmtrlist[i] = sf.size[i];
  }
  bg->numberoftetrahedra = static_cast<int>(sf.tets.size());
  bg->numberofcorners = 4;
  bg->tetrahedronlist = new int[4 * sf.tets.size()];
  for (size_t t = 0; t < sf.tets.size(); ++t)
    for (int k = 0; k < 4; ++k) bg->tetrahedronlist[4 * t + k] = sf.tets[t][k];
}

// Whether every surface point lies in a tet of the background mesh (up to a small tolerance).
// TetGen 1.5 aborts on an assertion when a point it sizes falls outside its background mesh.
bool background_covers(const SizeField& sf, const std::vector<std::array<double, 3>>& pts) {
  std::array<double, 3> lo{1e300, 1e300, 1e300}, hi{-1e300, -1e300, -1e300};
  for (const auto& p : sf.points)
    for (int k = 0; k < 3; ++k) lo[k] = std::min(lo[k], p[k]), hi[k] = std::max(hi[k], p[k]);
  const double ext = std::max({hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2], 1e-300});
  const double tol = 1e-9 * ext;
  const int n = std::max(1, static_cast<int>(std::cbrt(static_cast<double>(sf.tets.size()) / 4)));
  auto cell = [&](double x, int k) { return std::clamp(static_cast<int>((x - lo[k]) / ext * n), 0, n - 1); };
  std::vector<std::vector<int>> grid(static_cast<size_t>(n) * n * n);
  for (size_t t = 0; t < sf.tets.size(); ++t) {
    std::array<int, 3> a{n, n, n}, b{-1, -1, -1};
    for (int v : sf.tets[t])
      for (int k = 0; k < 3; ++k) a[k] = std::min(a[k], cell(sf.points[v][k], k)), b[k] = std::max(b[k], cell(sf.points[v][k], k));
    for (int i = a[0]; i <= b[0]; ++i)
      for (int j = a[1]; j <= b[1]; ++j)
        for (int k = a[2]; k <= b[2]; ++k) grid[(static_cast<size_t>(i) * n + j) * n + k].push_back(static_cast<int>(t));
  }
  for (const auto& p : pts) {
    for (int k = 0; k < 3; ++k)
      if (p[k] < lo[k] - tol || p[k] > hi[k] + tol) return false;
    bool inside = false;
    for (int t : grid[(static_cast<size_t>(cell(p[0], 0)) * n + cell(p[1], 1)) * n + cell(p[2], 2)]) {
      const auto& c = sf.tets[t];
      const double V = dot(sub(sf.points[c[1]], sf.points[c[0]]),
                           cross(sub(sf.points[c[2]], sf.points[c[0]]), sub(sf.points[c[3]], sf.points[c[0]])));
      if (V == 0) continue;
      // barycentric coordinates as volume ratios; inside when all are >= -tol
      double worst = 1;
      for (int f = 0; f < 4; ++f) {
        std::array<Point3, 4> q{sf.points[c[0]], sf.points[c[1]], sf.points[c[2]], sf.points[c[3]]};
        q[f] = p;
        const double Vf = dot(sub(q[1], q[0]), cross(sub(q[2], q[0]), sub(q[3], q[0])));
        worst = std::min(worst, Vf / V);
      }
      if (worst >= -1e-9) {
        inside = true;
        break;
      }
    }
    if (!inside) return false;
  }
  return true;
}

// After a code-3 failure: the faces named by crossing_faces(), as a message.
std::string intersecting_faces(const TriSurface& s) {
  const std::vector<int> found = crossing_faces(s);
  if (found.empty()) return "";
  std::string list;
  for (size_t k = 0; k < std::min<size_t>(found.size(), 8); ++k) list += (k ? ", " : "") + std::to_string(found[k]);
  if (found.size() > 8) list += ", ...";
  return std::to_string(found.size()) + " faces cross other faces: " + list;
}

// TetGen's -o2 mid-side order (23, 03, 01, 12, 13, 02) -> VTK's (01, 12, 20, 03, 13, 23).
constexpr int kFromTetgenO2[6] = {6, 7, 9, 5, 8, 4};
// VTK's mid-side node of edge (a, b), a < b, by corner pair.
constexpr int kEdgeNode[4][4] = {{-1, 4, 6, 7}, {4, -1, 5, 8}, {6, 5, -1, 9}, {7, 8, 9, -1}};

void read_output(const tetgenio& out, int order, TetMesh* m) {
  m->order = order;
  m->nodes.resize(out.numberofpoints);
  for (int i = 0; i < out.numberofpoints; ++i)
    for (int k = 0; k < 3; ++k) m->nodes[i][k] = out.pointlist[3 * i + k];
  const int nc = out.numberofcorners;
  FEAPREP_ASSERT(nc == (order == 2 ? 10 : 4));
  const long nt = out.numberoftetrahedra;
  m->tets.resize(nt * nc);
  for (long e = 0; e < nt; ++e) {
    const int* src = out.tetrahedronlist + e * nc;
    int* dst = m->tets.data() + e * nc;
    for (int k = 0; k < 4; ++k) dst[k] = src[k];
    if (order == 2)
      for (int k = 0; k < 6; ++k) dst[4 + k] = src[kFromTetgenO2[k]];
    // positive orientation: swap corners 1 and 2 (and the mid-side nodes that follow them)
    if (tet_signed_volume(m->nodes, dst) < 0) {
      std::swap(dst[1], dst[2]);
      if (order == 2) {
        std::swap(dst[4], dst[6]);  // 01 <-> 02
        std::swap(dst[8], dst[9]);  // 13 <-> 23
      }
    }
    if (order == 2)
      for (int a = 0; a < 4; ++a)
        for (int b = a + 1; b < 4; ++b) {
          const auto& pa = m->nodes[dst[a]];
          const auto& pb = m->nodes[dst[b]];
          const auto& pm = m->nodes[dst[kEdgeNode[a][b]]];
          double d = 0, l = 0;
          for (int k = 0; k < 3; ++k) {
            d = std::max(d, std::abs(pm[k] - 0.5 * (pa[k] + pb[k])));
            l = std::max(l, std::abs(pa[k] - pb[k]));
          }
          FEAPREP_ASSERT(d <= 1e-9 * l);  // the -o2 reordering above is right
        }
  }

  // Boundary faces: orient outward and (P2) find their mid-side nodes, from the tet they bound.
  std::unordered_map<Key, int, KeyHash> face_of;
  const int nf = out.numberoftrifaces;
  for (int f = 0; f < nf; ++f) {
    const int* t = out.trifacelist + 3 * f;
    face_of.emplace(sorted(t[0], t[1], t[2]), f);
  }
  const int npf = order == 2 ? 6 : 3;
  m->faces.assign(static_cast<size_t>(nf) * npf, -1);
  m->face_region.assign(nf, 0);
  static constexpr int kFace[4][3] = {{1, 2, 3}, {0, 3, 2}, {0, 1, 3}, {0, 2, 1}};  // outward
  for (long e = 0; e < nt; ++e) {
    const int* c = m->tets.data() + e * nc;
    for (const auto& lf : kFace) {
      auto it = face_of.find(sorted(c[lf[0]], c[lf[1]], c[lf[2]]));
      if (it == face_of.end()) continue;
      int* dst = m->faces.data() + static_cast<size_t>(it->second) * npf;
      for (int k = 0; k < 3; ++k) dst[k] = c[lf[k]];
      if (order == 2)
        for (int k = 0; k < 3; ++k) dst[3 + k] = c[kEdgeNode[lf[k]][lf[(k + 1) % 3]]];
    }
  }
  for (int f = 0; f < nf; ++f) {
    FEAPREP_ASSERT(m->faces[static_cast<size_t>(f) * npf] >= 0);  // every boundary face bounds a tet
    const int marker = out.trifacemarkerlist ? out.trifacemarkerlist[f] : 0;
    m->face_region[f] = marker > 0 ? marker - 1 : 0;
  }
}

}  // namespace

// TetGen's -d mode lists every face that takes part in an intersection (not the pairs); map
// them back to the input's face numbers.
std::vector<int> crossing_faces(const TriSurface& s) {
  tetgenio in, out;
  fill_input(s, &in);
  char sw[] = "pdzQ";
  try {
    QuietStdout quiet_stdout;
    tetrahedralize(sw, &in, &out);
  } catch (int) {
    return {};
  }
  std::unordered_map<Key, int, KeyHash> index;
  for (size_t f = 0; f < s.faces.size(); ++f)
    index.emplace(sorted(s.faces[f][0], s.faces[f][1], s.faces[f][2]), static_cast<int>(f));
  std::vector<int> found;
  for (int f = 0; f < out.numberoftrifaces; ++f) {
    const int* t = out.trifacelist + 3 * f;
    auto it = index.find(sorted(t[0], t[1], t[2]));
    if (it != index.end()) found.push_back(it->second);
  }
  std::sort(found.begin(), found.end());
  found.erase(std::unique(found.begin(), found.end()), found.end());
  return found;
}


TetMesh mesh_surface(const TriSurface& s, const MeshOptions& o, MeshSummary* summary) {
  const auto t0 = std::chrono::steady_clock::now();
  std::string why;
  if (!o.is_valid(&why)) throw Error("mesh", s.source, "", -1, "invalid option: " + why);
  if (s.faces.empty()) throw Error("mesh", s.source, "", -1, "the surface has no faces");
  if (!s.face_region.empty() && s.face_region.size() != s.faces.size())
    throw Error("mesh", s.source, "", -1, "face_region must have one entry per face");
  for (const auto& p : s.points)
    for (double x : p)
      if (!std::isfinite(x)) throw Error("mesh", s.source, "", -1, "a coordinate is not finite");
  if (o.plc) check_closed(s);

  FEAPREP_ASSERT(tetgen_double_free_fixed());
  tetgenio in, out, bg;
  fill_input(s, &in);
  if (!o.point_size.empty()) {
    if (o.point_size.size() != s.points.size())
      throw Error("mesh", s.source, "", -1, "point_size needs one size per surface point");
    in.numberofpointmtrs = 1;
    in.pointmtrlist = new REAL[s.points.size()];
    for (size_t i = 0; i < s.points.size(); ++i) in.pointmtrlist[i] = o.point_size[i];
  }
  const bool sized = !o.size.points.empty();
  if (sized && !background_covers(o.size, s.points))
    throw Error("mesh", s.source, "", -1,
                "the surface reaches outside the size field's background mesh (TetGen 1.5 cannot size such "
                "points); use a size field computed on this surface");
  if (sized) fill_background(o.size, &bg);
  std::string sw = o.switches();
  try {
    QuietStdout quiet_stdout(o.verbose);
    tetrahedralize(sw.data(), &in, &out, nullptr, sized ? &bg : nullptr);
  } catch (int code) {
    std::string reason = tetgen_reason(code);
    if (code == 3) {
      const std::string which = intersecting_faces(s);
      if (!which.empty()) reason += ": " + which;
    }
    throw Error("mesh", s.source, "", -1, reason + " (TetGen switches -" + sw + ")");
  }
  if (out.numberoftetrahedra <= 0)
    throw Error("mesh", s.source, "", -1, "TetGen produced no tetrahedra (switches -" + sw + ")");

  TetMesh m;
  read_output(out, o.order, &m);
  m.region_names = s.region_names;

  if (summary) {
    *summary = MeshSummary{};
    summary->surface_points = static_cast<long>(s.points.size());
    summary->surface_faces = static_cast<long>(s.faces.size());
    summary->nodes = m.num_nodes();
    summary->tets = m.num_tets();
    summary->boundary_faces = m.num_faces();
    summary->min_dihedral_deg = 180;
    for (long e = 0; e < m.num_tets(); ++e) {
      summary->volume += tet_signed_volume(m.nodes, m.tet(e));
      double lo, hi;
      tet_dihedral_range(m.nodes, m.tet(e), &lo, &hi);
      summary->min_dihedral_deg = std::min(summary->min_dihedral_deg, lo);
      summary->max_dihedral_deg = std::max(summary->max_dihedral_deg, hi);
    }
    summary->switches = sw;
    summary->seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  }
  return m;
}

std::vector<long> boundary_faces_per_region(const TetMesh& m) {
  std::vector<long> n(std::max<size_t>(m.region_names.size(), 1), 0);
  for (int r : m.face_region) {
    if (r >= static_cast<int>(n.size())) n.resize(r + 1, 0);
    ++n[r];
  }
  return n;
}

}  // namespace feaprep::fea
