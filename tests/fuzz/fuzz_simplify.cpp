// fuzz_simplify.cpp: libFuzzer target for the simplifier on small random valid meshes.
//
// The bytes shape a closed, embedded solid and choose the options:
//   byte 0       zone radius, 0.2% .. 20% of the bounding-box diagonal
//   byte 1       volume tolerance, 0.01% .. 100% of the enclosed volume
//   byte 2       flip angle 20 .. 89 degrees; bit 7 of byte 3: no general removal
//   byte 3       bits 0-1: subdivision level 1..3 of the icosahedron (80 .. 1280 faces);
//                bit 2: per-vertex radii from the shape bytes; bit 3: a region (x >= cut)
//   byte 4       where the region cut lies
//   bytes 5..    per vertex (two bytes): how far it moves from the sphere toward the cube
//                (flat faces and sharp edges, as on CAD parts) and a radial bump of +-8%
// Every vertex stays on its ray from the centre and each face must see the centre in front
// of it (checked, else the input is skipped), so the solid is embedded by construction.
//
// Checked on every output, independently of the simplifier with CGAL: closed, 2-manifold,
// free of self-intersections, every original vertex within its radius (exact point-triangle
// distance, brute force), net volume change within the tolerance, and the output the same
// with 1 and 2 threads.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <vector>

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polygon_mesh_processing/self_intersections.h>
#include <CGAL/Surface_mesh.h>

#include "common/error.h"
#include "kernels/backend.h"
#include "simplify/mesh_io.h"
#include "simplify/regions.h"
#include "simplify/simplify.h"
#include "simplify/validate.h"

namespace {

using K = CGAL::Exact_predicates_inexact_constructions_kernel;
using P3 = std::array<double, 3>;

// Icosahedron subdivided `level` times, vertices on the unit sphere.
feaprep::TriangleSoup icosphere(int level) {
  const double t = (1 + std::sqrt(5.0)) / 2;
  feaprep::TriangleSoup s;
  s.points = {{-1, t, 0}, {1, t, 0}, {-1, -t, 0}, {1, -t, 0}, {0, -1, t}, {0, 1, t},
              {0, -1, -t}, {0, 1, -t}, {t, 0, -1}, {t, 0, 1}, {-t, 0, -1}, {-t, 0, 1}};
  s.faces = {{0, 11, 5}, {0, 5, 1}, {0, 1, 7}, {0, 7, 10}, {0, 10, 11}, {1, 5, 9}, {5, 11, 4},
             {11, 10, 2}, {10, 7, 6}, {7, 1, 8}, {3, 9, 4}, {3, 4, 2}, {3, 2, 6}, {3, 6, 8},
             {3, 8, 9}, {4, 9, 5}, {2, 4, 11}, {6, 2, 10}, {8, 6, 7}, {9, 8, 1}};
  auto unit = [](P3 p) {
    const double l = std::sqrt(p[0] * p[0] + p[1] * p[1] + p[2] * p[2]);
    return P3{p[0] / l, p[1] / l, p[2] / l};
  };
  for (auto& p : s.points) p = unit(p);
  for (int l = 0; l < level; ++l) {
    std::map<std::pair<int, int>, int> mid;
    auto midpoint = [&](int a, int b) {
      const auto key = std::minmax(a, b);
      auto it = mid.find(key);
      if (it != mid.end()) return it->second;
      const P3 &pa = s.points[a], &pb = s.points[b];
      s.points.push_back(unit({pa[0] + pb[0], pa[1] + pb[1], pa[2] + pb[2]}));
      return mid[key] = static_cast<int>(s.points.size()) - 1;
    };
    std::vector<std::array<int, 3>> next;
    for (const auto& f : s.faces) {
      const int a = midpoint(f[0], f[1]), b = midpoint(f[1], f[2]), c = midpoint(f[2], f[0]);
      next.push_back({f[0], a, c});
      next.push_back({f[1], b, a});
      next.push_back({f[2], c, b});
      next.push_back({a, b, c});
    }
    s.faces = std::move(next);
  }
  return s;
}

double dot(const P3& a, const P3& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
P3 sub(const P3& a, const P3& b) { return {a[0] - b[0], a[1] - b[1], a[2] - b[2]}; }
P3 cross(const P3& a, const P3& b) {
  return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}

// The live faces of s as a soup (original vertex positions are not needed: positions are
// those of the surviving vertices, which never move).
feaprep::TriangleSoup soup_of(const feaprep::Surface& s) {
  feaprep::TriangleSoup out;
  for (auto v : s.mesh.vertices()) {
    const auto p = s.mesh.point(v);
    out.points.push_back({p[0], p[1], p[2]});
  }
  for (auto f : s.mesh.faces()) {
    std::array<int, 3> t{};
    int k = 0;
    for (auto v : s.mesh.fv_range(f)) t[k++] = v.idx();
    out.faces.push_back(t);
  }
  return out;
}

double volume(const feaprep::TriangleSoup& s) {
  double v = 0;
  for (const auto& f : s.faces) v += dot(s.points[f[0]], cross(s.points[f[1]], s.points[f[2]])) / 6;
  return v;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 5) return 0;
  feaprep::SimplifyOptions o;
  o.zone = 0.002 + 0.198 * data[0] / 255.0;
  o.volume_tol = std::pow(10.0, -4 + 4 * data[1] / 255.0);
  o.max_flip_angle_deg = 20 + 69 * data[2] / 255.0;
  o.general_removal = !(data[3] & 0x80);
  const int level = 1 + (data[3] & 3) % 3;
  const bool per_vertex = data[3] & 4, with_region = data[3] & 8;

  feaprep::TriangleSoup soup = icosphere(level);
  const std::size_t nv = soup.points.size();
  std::vector<double> shape(2 * nv, 0.5);
  for (std::size_t i = 0; i < 2 * nv && 5 + i < size; ++i) shape[i] = data[5 + i] / 255.0;
  for (std::size_t i = 0; i < nv; ++i) {
    P3& p = soup.points[i];
    const double to_cube = 1 / std::max({std::fabs(p[0]), std::fabs(p[1]), std::fabs(p[2])});
    const double w = std::clamp(2 * shape[2 * i] - 0.5, 0.0, 1.0);  // a quarter stays round, a quarter on the cube
    const double r = ((1 - w) + w * to_cube) * (1 + 0.16 * (shape[2 * i + 1] - 0.5));
    for (double& c : p) c *= r;
  }
  // embedded by construction only if every face sees the centre strictly in front of it
  for (const auto& f : soup.faces) {
    const P3 n = cross(sub(soup.points[f[1]], soup.points[f[0]]), sub(soup.points[f[2]], soup.points[f[0]]));
    if (!(dot(n, soup.points[f[0]]) > 1e-3 * std::sqrt(dot(n, n)))) return 0;
  }

  const feaprep::ValidationReport rep = feaprep::validate_soup(soup, "fuzz");  // must pass: valid by construction
  FEAPREP_ASSERT(rep.closed() && rep.components == 1);
  std::vector<double> radii = feaprep::resolve_radii(o, rep.vertices, rep.bbox_diagonal);
  if (per_vertex)
    for (std::size_t i = 0; i < nv; ++i) radii[i] *= 0.25 + 1.5 * shape[(2 * i + 1) % shape.size()];

  std::vector<feaprep::RegionSelector> regions;
  if (with_region) {
    feaprep::RegionSelector cut;
    cut.name = "cut";
    cut.kind = feaprep::RegionSelector::Kind::Box;
    cut.p = {-1.2 + 1.8 * data[4] / 255.0, -2, -2};
    cut.q = {2, 2, 2};
    regions.push_back(cut);
  }

  feaprep::TriangleSoup result[2];
  feaprep::SimplifySummary sum;
  for (int threads = 1; threads <= 2; ++threads) {
    feaprep::Surface s;
    feaprep::build_surface(soup, &s);
    if (!regions.empty()) {
      try {
        feaprep::tag_regions(&s, regions, rep.bbox_diagonal);
      } catch (const feaprep::Error&) {
        return 0;  // the box took no face: a clear error, nothing to simplify
      }
    }
    o.threads = threads;
    auto backend = feaprep::kernels::make_cpu_backend(threads);
    sum = feaprep::simplify(&s, radii, o, backend.get());
    result[threads - 1] = soup_of(s);
  }
  const feaprep::TriangleSoup& out = result[0];
  FEAPREP_ASSERT(out.points == result[1].points && out.faces == result[1].faces);

  // closed, manifold, outward: the validator (it also rejects zero-area faces)
  const feaprep::ValidationReport after = feaprep::validate_soup(out, "fuzz output");
  FEAPREP_ASSERT(after.closed() && after.components == 1);
  // volume within the tolerance (the budget is relative to the input's enclosed volume)
  FEAPREP_ASSERT(std::fabs(volume(out) - volume(soup)) <= o.volume_tol * volume(soup) * (1 + 1e-9) + 1e-12);

  // CGAL: no self-intersection, every original vertex within its zone
  CGAL::Surface_mesh<K::Point_3> cm;
  std::vector<CGAL::Surface_mesh<K::Point_3>::Vertex_index> vi;
  for (const auto& p : out.points) vi.push_back(cm.add_vertex(K::Point_3(p[0], p[1], p[2])));
  std::vector<K::Triangle_3> tris;
  for (const auto& f : out.faces) {
    FEAPREP_ASSERT(cm.add_face(vi[f[0]], vi[f[1]], vi[f[2]]) != CGAL::Surface_mesh<K::Point_3>::null_face());
    tris.emplace_back(cm.point(vi[f[0]]), cm.point(vi[f[1]]), cm.point(vi[f[2]]));
  }
  FEAPREP_ASSERT(CGAL::is_closed(cm));
  FEAPREP_ASSERT(!CGAL::Polygon_mesh_processing::does_self_intersect(cm));
  for (std::size_t i = 0; i < nv; ++i) {
    const K::Point_3 q(soup.points[i][0], soup.points[i][1], soup.points[i][2]);
    double best = INFINITY;
    for (const auto& t : tris) best = std::min(best, CGAL::to_double(CGAL::squared_distance(q, t)));
    FEAPREP_ASSERT(std::sqrt(best) <= radii[i] * (1 + 1e-9));
  }
  FEAPREP_ASSERT(sum.faces_out == static_cast<long>(out.faces.size()));
  if (std::getenv("FEAPREP_FUZZ_VERBOSE")) std::fprintf(stderr, "simplify: %s\n", sum.brief().c_str());
  return 0;
}
