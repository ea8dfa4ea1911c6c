// size_to_radii.cpp: nearest boundary face through a uniform grid of face bounding boxes
// (cells searched in growing rings until the best distance found lies inside the searched
// box, so the answer is exact), then linear interpolation of the corner values at the
// closest point.
#include "loop/size_to_radii.h"

#include <algorithm>
#include <climits>
#include <cmath>
#include <unordered_map>

#include "common/error.h"

namespace feaprep {

namespace {

using V3 = std::array<double, 3>;
V3 sub(const V3& a, const V3& b) { return {a[0] - b[0], a[1] - b[1], a[2] - b[2]}; }
double dot(const V3& a, const V3& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }

// Closest point of triangle (a, b, c) to p as barycentric weights (wa, wb, wc), by Voronoi
// regions (Ericson, "Real-Time Collision Detection", 5.1.5); returns the squared distance.
double closest_on_triangle(const V3& p, const V3& a, const V3& b, const V3& c, V3* w) {
  const V3 ab = sub(b, a), ac = sub(c, a), ap = sub(p, a);
  auto dist2 = [&](double u, double v) {  // weights of b and c
    *w = {1 - u - v, u, v};
    V3 q;
    for (int k = 0; k < 3; ++k) q[k] = a[k] + u * ab[k] + v * ac[k] - p[k];
    return dot(q, q);
  };
  const double d1 = dot(ab, ap), d2 = dot(ac, ap);
  if (d1 <= 0 && d2 <= 0) return dist2(0, 0);
  const V3 bp = sub(p, b);
  const double d3 = dot(ab, bp), d4 = dot(ac, bp);
  if (d3 >= 0 && d4 <= d3) return dist2(1, 0);
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return dist2(d1 / (d1 - d3), 0);
  const V3 cp = sub(p, c);
  const double d5 = dot(ab, cp), d6 = dot(ac, cp);
  if (d6 >= 0 && d5 <= d6) return dist2(0, 1);
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return dist2(0, d2 / (d2 - d6));
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && d4 - d3 >= 0 && d5 - d6 >= 0) {
    const double t = (d4 - d3) / ((d4 - d3) + (d5 - d6));
    return dist2(1 - t, t);
  }
  const double den = 1 / (va + vb + vc);
  return dist2(vb * den, vc * den);
}

}  // namespace

std::vector<double> sizes_at(const std::vector<V3>& points, const fea::TetMesh& m, const std::vector<double>& node_size) {
  const long nf = m.num_faces();
  FEAPREP_ASSERT(nf > 0 && node_size.size() == m.nodes.size());
  V3 lo{1e300, 1e300, 1e300}, hi{-1e300, -1e300, -1e300};
  double edge_sum = 0;
  for (long f = 0; f < nf; ++f)
    for (int a = 0; a < 3; ++a) {
      const V3& x = m.nodes[m.face(f)[a]];
      const V3 d = sub(x, m.nodes[m.face(f)[(a + 1) % 3]]);
      edge_sum += std::sqrt(dot(d, d));
      for (int k = 0; k < 3; ++k) lo[k] = std::min(lo[k], x[k]), hi[k] = std::max(hi[k], x[k]);
    }
  const double extent = std::max({hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2], 1e-300});
  const double cell = std::max(edge_sum / (3.0 * nf), extent / 512);  // about one face per cell
  auto key = [](long i, long j, long k) { return (i * 73856093L) ^ (j * 19349663L) ^ (k * 83492791L); };
  auto index = [&](double x, int k) { return static_cast<long>(std::floor((x - lo[k]) / cell)); };
  std::unordered_map<long, std::vector<long>> grid;
  for (long f = 0; f < nf; ++f) {
    std::array<long, 3> a{LONG_MAX, LONG_MAX, LONG_MAX}, b{LONG_MIN, LONG_MIN, LONG_MIN};
    for (int c = 0; c < 3; ++c)
      for (int k = 0; k < 3; ++k) {
        const long i = index(m.nodes[m.face(f)[c]][k], k);
        a[k] = std::min(a[k], i), b[k] = std::max(b[k], i);
      }
    for (long i = a[0]; i <= b[0]; ++i)
      for (long j = a[1]; j <= b[1]; ++j)
        for (long k = a[2]; k <= b[2]; ++k) grid[key(i, j, k)].push_back(f);
  }
  const long max_ring = 2 + static_cast<long>(std::ceil(extent / cell)) + 2;
  std::vector<double> out(points.size());
  for (size_t p = 0; p < points.size(); ++p) {
    const V3& x = points[p];
    const long ci = index(x[0], 0), cj = index(x[1], 1), ck = index(x[2], 2);
    // distance from x to the outside of the box of cells searched after `ring` rings
    auto inner = [&](long ring) {
      double d = 1e300;
      for (int k = 0; k < 3; ++k) {
        const long c = k == 0 ? ci : k == 1 ? cj : ck;
        d = std::min({d, x[k] - (lo[k] + (c - ring) * cell), lo[k] + (c + ring + 1) * cell - x[k]});
      }
      return d;
    };
    double best = 1e300, value = 0;
    for (long ring = 0; ring <= max_ring; ++ring) {
      for (long i = ci - ring; i <= ci + ring; ++i)
        for (long j = cj - ring; j <= cj + ring; ++j)
          for (long k = ck - ring; k <= ck + ring; ++k) {
            if (std::max({std::labs(i - ci), std::labs(j - cj), std::labs(k - ck)}) != ring) continue;
            auto it = grid.find(key(i, j, k));
            if (it == grid.end()) continue;
            for (long f : it->second) {
              const int* fn = m.face(f);
              V3 w;
              const double d2 = closest_on_triangle(x, m.nodes[fn[0]], m.nodes[fn[1]], m.nodes[fn[2]], &w);
              if (d2 < best)
                best = d2, value = w[0] * node_size[fn[0]] + w[1] * node_size[fn[1]] + w[2] * node_size[fn[2]];
            }
          }
      if (best < 1e300 && std::sqrt(best) <= inner(ring)) break;
    }
    out[p] = value;
  }
  return out;
}

std::vector<double> smooth_curvature(const std::vector<V3>& pts, const std::vector<std::array<int, 3>>& faces,
                                     double feature_angle_deg) {
  std::vector<V3> normal(faces.size());
  std::vector<double> area2(faces.size());  // twice the area
  for (size_t f = 0; f < faces.size(); ++f) {
    const V3 &a = pts[faces[f][0]], &b = pts[faces[f][1]], &c = pts[faces[f][2]];
    const V3 u = sub(b, a), v = sub(c, a);
    V3 n{u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]};
    const double l = std::sqrt(dot(n, n));
    for (int k = 0; k < 3; ++k) n[k] = l > 0 ? n[k] / l : 0;
    normal[f] = n;
    area2[f] = l;
  }
  std::unordered_map<long long, int> first;  // edge -> first face seen
  std::vector<double> curv(pts.size(), 0);
  const double cos_feature = std::cos(feature_angle_deg * M_PI / 180);
  for (size_t f = 0; f < faces.size(); ++f)
    for (int k = 0; k < 3; ++k) {
      const int a = faces[f][k], b = faces[f][(k + 1) % 3];
      const long long key = static_cast<long long>(std::min(a, b)) * static_cast<long long>(pts.size()) + std::max(a, b);
      auto [it, fresh] = first.emplace(key, static_cast<int>(f));
      if (fresh) continue;
      const int g = it->second;
      const double c = std::clamp(dot(normal[f], normal[g]), -1.0, 1.0);
      if (c < cos_feature) continue;  // a sharp edge
      // two facets of widths w_f, w_g (their heights over the edge) that meet at angle theta
      // are chords of a circle of radius (w_f + w_g) / (2 theta): exact on a cylinder
      const V3 e = sub(pts[b], pts[a]);
      const double len = std::sqrt(dot(e, e));
      const double w = (area2[f] + area2[g]) / len;
      if (!(w > 0)) continue;
      const double k_e = 2 * std::acos(c) / w;
      curv[a] = std::max(curv[a], k_e);
      curv[b] = std::max(curv[b], k_e);
    }
  return curv;
}

std::vector<double> target_radii(const std::vector<double>& size, const std::vector<double>& curvature, double kappa,
                                 double r_min, double r_max) {
  std::vector<double> t(size.size());
  for (size_t i = 0; i < size.size(); ++i) {
    double r = kappa * size[i];
    if (!curvature.empty() && curvature[i] > 0) r = std::min(r, size[i] * size[i] * curvature[i] / 8);
    t[i] = std::clamp(r, r_min, r_max);
  }
  return t;
}

}  // namespace feaprep
