// self_intersection.cpp: triangle-triangle conflict tests and the face grid.
//
// Conflict rules by the number of shared corners (the surface is manifold and the link
// condition has run, so two shared corners always mean a shared edge):
//   0: the triangles are closer than eps, or an edge of one crosses the other;
//   1 (corner p): the edge opposite p of either triangle comes within eps of (or crosses)
//      the other, or an edge from p lies in the other's plane inside its wedge;
//   2 (edge ab): they fold onto each other: normals opposite within ~0.25 degrees;
//   3: the same triangle twice.
#include "simplify/criteria/self_intersection.h"

#include <algorithm>
#include <cmath>

#include "kernels/collapse_math.h"

namespace feaprep {
namespace {

real3 R(const Vec3& a) { return v_make(a[0], a[1], a[2]); }

double orient(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d) {
  return ((b - a) % (c - a)) | (d - a);
}

// Squared distance between segments p1q1 and p2q2 (Ericson 5.1.9).
double segment_segment_dist2(const Vec3& p1, const Vec3& q1, const Vec3& p2, const Vec3& q2) {
  const Vec3 d1 = q1 - p1, d2 = q2 - p2, r = p1 - p2;
  const double a = d1 | d1, e = d2 | d2, f = d2 | r;
  double s = 0, t = 0;
  if (a <= 0 && e <= 0) return r | r;
  if (a <= 0) {
    t = std::clamp(f / e, 0.0, 1.0);
  } else {
    const double c = d1 | r;
    if (e <= 0) {
      s = std::clamp(-c / a, 0.0, 1.0);
    } else {
      const double b = d1 | d2, den = a * e - b * b;
      s = den > 0 ? std::clamp((b * f - c * e) / den, 0.0, 1.0) : 0.0;
      t = (b * s + f) / e;
      if (t < 0) {
        t = 0;
        s = std::clamp(-c / a, 0.0, 1.0);
      } else if (t > 1) {
        t = 1;
        s = std::clamp((b - c) / a, 0.0, 1.0);
      }
    }
  }
  const Vec3 diff = (p1 + d1 * s) - (p2 + d2 * t);
  return diff | diff;
}

double point_tri_dist2(const Vec3& p, const Vec3* t) {
  return fp_point_triangle_dist2(R(p), R(t[0]), R(t[1]), R(t[2]));
}

// Does segment pq pass through the triangle (proper crossing of its plane inside it)?
bool segment_crosses(const Vec3& p, const Vec3& q, const Vec3* t) {
  const double s1 = orient(t[0], t[1], t[2], p), s2 = orient(t[0], t[1], t[2], q);
  if ((s1 > 0 && s2 > 0) || (s1 < 0 && s2 < 0) || (s1 == 0 && s2 == 0)) return false;
  const double a = orient(p, q, t[0], t[1]), b = orient(p, q, t[1], t[2]), c = orient(p, q, t[2], t[0]);
  return (a >= 0 && b >= 0 && c >= 0) || (a <= 0 && b <= 0 && c <= 0);
}

// Squared distance from segment pq to triangle t, or 0 when it crosses.
double segment_tri_dist2(const Vec3& p, const Vec3& q, const Vec3* t) {
  if (segment_crosses(p, q, t)) return 0;
  double d = std::min(point_tri_dist2(p, t), point_tri_dist2(q, t));
  for (int e = 0; e < 3; ++e) d = std::min(d, segment_segment_dist2(p, q, t[e], t[(e + 1) % 3]));
  return d;
}

// Is the edge from corner p towards x (nearly) in the plane of triangle (p, b1, b2) and inside
// its wedge at p?
bool edge_in_wedge(const Vec3& p, const Vec3& x, const Vec3& b1, const Vec3& b2) {
  const Vec3 n = (b1 - p) % (b2 - p);
  const Vec3 d = x - p;
  const double nn = n.norm(), dn = d.norm();
  if (!(nn > 0 && dn > 0)) return true;
  if (std::fabs(n | d) > 1e-7 * nn * dn) return false;  // leaves the plane at p
  // inside the wedge: d is on the inner side of both edges p-b1 and p-b2
  return (((b1 - p) % d) | n) >= -1e-12 * nn * dn && ((d % (b2 - p)) | n) >= -1e-12 * nn * dn;
}

}  // namespace

bool triangles_conflict(const TriRef& a, const TriRef& b, double eps) {
  int shared = 0, ia[3], ib[3];
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      if (a.v[i] == b.v[j]) {
        ia[shared] = i;
        ib[shared] = j;
        ++shared;
      }
  const double eps2 = eps * eps;
  if (shared == 0) {
    for (int e = 0; e < 3; ++e) {
      if (segment_tri_dist2(a.p[e], a.p[(e + 1) % 3], b.p) <= eps2) return true;
      if (segment_tri_dist2(b.p[e], b.p[(e + 1) % 3], a.p) <= eps2) return true;
    }
    return false;
  }
  if (shared == 1) {
    const int i = ia[0], j = ib[0];
    const Vec3& p = a.p[i];
    const Vec3 &a1 = a.p[(i + 1) % 3], &a2 = a.p[(i + 2) % 3];
    const Vec3 &b1 = b.p[(j + 1) % 3], &b2 = b.p[(j + 2) % 3];
    if (segment_tri_dist2(a1, a2, b.p) <= eps2) return true;
    if (segment_tri_dist2(b1, b2, a.p) <= eps2) return true;
    return edge_in_wedge(p, a1, b1, b2) || edge_in_wedge(p, a2, b1, b2) ||
           edge_in_wedge(p, b1, a1, a2) || edge_in_wedge(p, b2, a1, a2);
  }
  if (shared == 2) {
    const Vec3 na = (a.p[1] - a.p[0]) % (a.p[2] - a.p[0]);
    const Vec3 nb = (b.p[1] - b.p[0]) % (b.p[2] - b.p[0]);
    const double l = na.norm() * nb.norm();
    if (!(l > 0)) return true;
    // consistently oriented neighbours traverse the edge oppositely; folded = normals opposite
    return (na | nb) < -0.99999 * l;
  }
  return true;
}

void FaceGrid::build(const Mesh& m, double cell, long max_cells) {
  Vec3 lo(INFINITY, INFINITY, INFINITY), hi(-INFINITY, -INFINITY, -INFINITY);
  for (auto v : m.vertices()) {
    lo.minimize(m.point(v));
    hi.maximize(m.point(v));
  }
  const Vec3 ext = hi - lo;
  // enlarge the cell until the grid is small enough
  cell = std::max(cell, 1e-12 * ext.norm());
  for (;;) {
    long total = 1;
    for (int c = 0; c < 3; ++c) total *= std::max(1L, static_cast<long>(ext[c] / cell) + 1);
    if (total <= max_cells) break;
    cell *= 1.25;
  }
  origin_ = lo;
  inv_cell_ = 1.0 / cell;
  for (int c = 0; c < 3; ++c) dim_[c] = std::max(1, static_cast<int>(ext[c] / cell) + 1);
  const long cells = static_cast<long>(dim_[0]) * dim_[1] * dim_[2];
  start_.assign(cells + 1, 0);
  head_.assign(cells, -1);
  nodes_.clear();
  stamp_.assign(m.n_faces(), 0u);
  query_ = 0;
  // counting sort of (cell, face) pairs
  auto each_cell = [&](Mesh::FaceHandle f, auto&& fn) {
    Vec3 flo(INFINITY, INFINITY, INFINITY), fhi(-INFINITY, -INFINITY, -INFINITY);
    for (auto v : m.fv_range(f)) {
      flo.minimize(m.point(v));
      fhi.maximize(m.point(v));
    }
    int c0[3], c1[3];
    cell_range(flo, fhi, c0, c1);
    for (int z = c0[2]; z <= c1[2]; ++z)
      for (int y = c0[1]; y <= c1[1]; ++y)
        for (int x = c0[0]; x <= c1[0]; ++x) fn(cell_index(x, y, z));
  };
  for (auto f : m.faces()) each_cell(f, [&](long c) { ++start_[c + 1]; });
  for (long c = 0; c < cells; ++c) start_[c + 1] += start_[c];
  items_.resize(start_[cells]);
  std::vector<int> fill(start_.begin(), start_.end() - 1);
  for (auto f : m.faces()) each_cell(f, [&](long c) { items_[fill[c]++] = f.idx(); });
}

void FaceGrid::cell_range(const Vec3& lo, const Vec3& hi, int* c0, int* c1) const {
  for (int c = 0; c < 3; ++c) {
    c0[c] = std::clamp(static_cast<int>(std::floor((lo[c] - origin_[c]) * inv_cell_)), 0, dim_[c] - 1);
    c1[c] = std::clamp(static_cast<int>(std::floor((hi[c] - origin_[c]) * inv_cell_)), 0, dim_[c] - 1);
  }
}

void FaceGrid::add(const Mesh& m, Mesh::FaceHandle f) {
  Vec3 lo(INFINITY, INFINITY, INFINITY), hi(-INFINITY, -INFINITY, -INFINITY);
  for (auto v : m.fv_range(f)) {
    lo.minimize(m.point(v));
    hi.maximize(m.point(v));
  }
  int c0[3], c1[3];
  cell_range(lo, hi, c0, c1);
  for (int z = c0[2]; z <= c1[2]; ++z)
    for (int y = c0[1]; y <= c1[1]; ++y)
      for (int x = c0[0]; x <= c1[0]; ++x) {
        const long c = cell_index(x, y, z);
        nodes_.push_back({f.idx(), head_[c]});
        head_[c] = static_cast<int>(nodes_.size()) - 1;
      }
}

bool new_faces_intersect(const Mesh& m, FaceGrid& grid, const std::vector<TriRef>& fresh,
                         const Mesh::FaceHandle* replaced, int n_replaced, double eps) {
  Vec3 lo(INFINITY, INFINITY, INFINITY), hi(-INFINITY, -INFINITY, -INFINITY);
  for (const TriRef& t : fresh)
    for (const Vec3& p : t.p) {
      lo.minimize(p);
      hi.maximize(p);
    }
  // the new faces among themselves
  for (size_t i = 0; i < fresh.size(); ++i)
    for (size_t j = i + 1; j < fresh.size(); ++j)
      if (triangles_conflict(fresh[i], fresh[j], eps)) return true;
  const Vec3 pad(eps, eps, eps);
  bool hit = false;
  grid.for_each_near(lo - pad, hi + pad, [&](int fi) {
    if (hit) return;
    const Mesh::FaceHandle f(fi);
    if (m.status(f).deleted()) return;
    for (int r = 0; r < n_replaced; ++r)
      if (replaced[r] == f) return;
    TriRef other;
    int k = 0;
    Vec3 flo(INFINITY, INFINITY, INFINITY), fhi(-INFINITY, -INFINITY, -INFINITY);
    for (auto v : m.fv_range(f)) {
      other.v[k] = v.idx();
      other.p[k] = m.point(v);
      flo.minimize(other.p[k]);
      fhi.maximize(other.p[k]);
      ++k;
    }
    for (const TriRef& t : fresh) {
      Vec3 tlo = t.p[0], thi = t.p[0];
      for (int c = 1; c < 3; ++c) {
        tlo.minimize(t.p[c]);
        thi.maximize(t.p[c]);
      }
      bool apart = false;
      for (int c = 0; c < 3; ++c)
        if (tlo[c] > fhi[c] + eps || thi[c] < flo[c] - eps) apart = true;
      if (apart) continue;
      if (triangles_conflict(t, other, eps)) {
        hit = true;
        return;
      }
    }
  });
  return hit;
}

}  // namespace feaprep
