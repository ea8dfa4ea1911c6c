// nearest_face.cpp: see nearest_face.h.
#include "loop/nearest_face.h"

#include <algorithm>
#include <climits>
#include <cmath>

#include "common/error.h"

namespace feaprep {

namespace {

using V3 = std::array<double, 3>;
V3 sub(const V3& a, const V3& b) { return {a[0] - b[0], a[1] - b[1], a[2] - b[2]}; }
double dot(const V3& a, const V3& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
long key(long i, long j, long k) { return (i * 73856093L) ^ (j * 19349663L) ^ (k * 83492791L); }

}  // namespace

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


NearestFace::NearestFace(const std::vector<V3>& points, const std::vector<std::array<int, 3>>& faces)
    : points_(points), faces_(faces) {
  FEAPREP_ASSERT(!faces.empty());
  lo_ = {1e300, 1e300, 1e300};
  hi_ = {-1e300, -1e300, -1e300};
  double edge_sum = 0;
  for (const auto& f : faces)
    for (int a = 0; a < 3; ++a) {
      const V3& x = points[f[a]];
      const V3 d = sub(x, points[f[(a + 1) % 3]]);
      edge_sum += std::sqrt(dot(d, d));
      for (int k = 0; k < 3; ++k) lo_[k] = std::min(lo_[k], x[k]), hi_[k] = std::max(hi_[k], x[k]);
    }
  extent_ = std::max({hi_[0] - lo_[0], hi_[1] - lo_[1], hi_[2] - lo_[2], 1e-300});
  cell_ = std::max(edge_sum / (3.0 * faces.size()), extent_ / 512);  // about one face per cell
  for (size_t f = 0; f < faces.size(); ++f) {
    std::array<long, 3> a{LONG_MAX, LONG_MAX, LONG_MAX}, b{LONG_MIN, LONG_MIN, LONG_MIN};
    for (int c = 0; c < 3; ++c)
      for (int k = 0; k < 3; ++k) {
        const long i = index(points[faces[f][c]][k], k);
        a[k] = std::min(a[k], i), b[k] = std::max(b[k], i);
      }
    for (long i = a[0]; i <= b[0]; ++i)
      for (long j = a[1]; j <= b[1]; ++j)
        for (long k = a[2]; k <= b[2]; ++k) grid_[key(i, j, k)].push_back(static_cast<long>(f));
  }
}

long NearestFace::index(double x, int k) const { return static_cast<long>(std::floor((x - lo_[k]) / cell_)); }

NearestFace::Hit NearestFace::query(const V3& x) const {
  const long c[3] = {index(x[0], 0), index(x[1], 1), index(x[2], 2)};
  // distance from x to the outside of the box of cells searched after `ring` rings
  auto inner = [&](long ring) {
    double d = 1e300;
    for (int k = 0; k < 3; ++k)
      d = std::min({d, x[k] - (lo_[k] + (c[k] - ring) * cell_), lo_[k] + (c[k] + ring + 1) * cell_ - x[k]});
    return d;
  };
  // a point far outside the box needs rings up to its distance from the box, and the box
  const double outside = std::max({lo_[0] - x[0], x[0] - hi_[0], lo_[1] - x[1], x[1] - hi_[1], lo_[2] - x[2], x[2] - hi_[2], 0.0});
  const long max_ring = 4 + static_cast<long>(std::ceil((extent_ + outside) / cell_));
  Hit best;
  best.distance2 = 1e300;
  for (long ring = 0; ring <= max_ring; ++ring) {
    for (long i = c[0] - ring; i <= c[0] + ring; ++i)
      for (long j = c[1] - ring; j <= c[1] + ring; ++j)
        for (long k = c[2] - ring; k <= c[2] + ring; ++k) {
          if (std::max({std::labs(i - c[0]), std::labs(j - c[1]), std::labs(k - c[2])}) != ring) continue;
          auto it = grid_.find(key(i, j, k));
          if (it == grid_.end()) continue;
          for (long f : it->second) {
            V3 w;
            const auto& t = faces_[f];
            const double d2 = closest_on_triangle(x, points_[t[0]], points_[t[1]], points_[t[2]], &w);
            if (d2 < best.distance2) best = {f, w, d2};
          }
        }
    if (best.face >= 0 && std::sqrt(best.distance2) <= inner(ring)) break;
  }
  return best;
}

}  // namespace feaprep
