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
#include <bit>
#include <cmath>
#include <cstdint>

#include "common/counting_sort.h"
#include "common/parallel_for.h"
#include "kernels/collapse_math.h"
#include "simplify/curvature.h"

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

// A triangle's plane: its area-weighted normal and that normal's squared length (computed
// once per triangle, not once per pair).
struct Plane {
  Vec3 n;
  double n2;
};
inline __attribute__((always_inline)) Plane plane_of(const Vec3* t) {
  Plane pl;
  pl.n = (t[1] - t[0]) % (t[2] - t[0]);
  pl.n2 = pl.n | pl.n;
  return pl;
}

// Side of the plane of t for each point q[i]: +1 / -1 when farther than the margin (eps, or a
// tiny angle seen from t[0] for points near it), 0 when (nearly) on the plane. Compared
// squared (|n . d| / |n| > margin), so no square root.
inline __attribute__((always_inline)) int plane_side(const Vec3& t0, const Plane& pl, const Vec3& q, double eps) {
  if (!(pl.n2 > 0)) return 0;
  const Vec3 d = q - t0;
  const double dot = pl.n | d;
  const double margin2 = std::max(eps * eps, 1e-14 * (d | d));
  return dot * dot > margin2 * pl.n2 ? (dot > 0 ? 1 : -1) : 0;
}
inline __attribute__((always_inline)) void plane_sides(const Vec3& t0, const Plane& pl, const Vec3* q, int n, double eps,
                                                        int* side) {
  for (int i = 0; i < n; ++i) side[i] = plane_side(t0, pl, q[i], eps);
}
bool all_same_nonzero(const int* side, int n) {
  for (int i = 0; i < n; ++i)
    if (side[i] == 0 || side[i] != side[0]) return false;
  return true;
}
bool all_zero(const int* side, int n) {
  for (int i = 0; i < n; ++i)
    if (side[i] != 0) return false;
  return true;
}

// Is direction d (from the corner p) inside the wedge at p spanned by u and w (< 180 deg),
// boundary included (conservative)? The wedge's own normal u x w fixes the orientation.
bool in_wedge(const Vec3& u, const Vec3& w, const Vec3& d) {
  const Vec3 n = u % w;
  const double tol = 1e-12 * n.norm() * d.norm();
  return ((u % d) | n) >= -tol && ((d % w) | n) >= -tol;
}

// Coplanar triangles without shared corners: separated by more than eps along one of the
// in-plane edge normals (2D separating axis theorem)?
bool coplanar_separated(const Vec3* a, const Vec3* b, double eps) {
  const Vec3 n = (b[1] - b[0]) % (b[2] - b[0]);
  for (int t = 0; t < 2; ++t) {
    const Vec3* tri = t == 0 ? a : b;
    for (int e = 0; e < 3; ++e) {
      const Vec3 axis = n % (tri[(e + 1) % 3] - tri[e]);
      const double len = axis.norm();
      if (!(len > 0)) continue;
      double amin = INFINITY, amax = -INFINITY, bmin = INFINITY, bmax = -INFINITY;
      for (int i = 0; i < 3; ++i) {
        const double pa = (axis | a[i]) / len, pb = (axis | b[i]) / len;
        amin = std::min(amin, pa);
        amax = std::max(amax, pa);
        bmin = std::min(bmin, pb);
        bmax = std::max(bmax, pb);
      }
      if (amin > bmax + eps || bmin > amax + eps) return true;
    }
  }
  return false;
}

// Triangles (p, a1, a2) and (p, b1, b2) sharing only the corner p, not coplanar: the second
// crosses the first's plane along a segment from p to q; they meet beyond p exactly when that
// direction lies inside the first's wedge. sb: sides of b1, b2 relative to the first's plane.
bool crossing_enters_wedge(const Vec3& p, const Vec3& a1, const Vec3& a2, const Vec3& b1, const Vec3& b2,
                           const int* sb, double eps) {
  Vec3 q;
  if (sb[0] == 0 && sb[1] == 0) return true;  // coplanar is the caller's case; be safe
  if (sb[0] == 0) q = b1;
  else if (sb[1] == 0) q = b2;
  else {
    const Vec3 n = (a1 - p) % (a2 - p);
    const double d1 = n | (b1 - p), d2 = n | (b2 - p);
    q = b1 + (b2 - b1) * (d1 / (d1 - d2));
  }
  const Vec3 d = q - p;
  if (d.norm() <= eps) return true;
  return in_wedge(a1 - p, a2 - p, d);
}

// Separating axis test over the nine edge-edge directions: is there one along which the
// two triangles' projections are more than eps apart? (With the two face normals, done by
// plane_sides, these are the axes that decide intersection of two triangles.)
bool edge_axes_separate(const Vec3* a, const Vec3* b, double eps) {
  for (int i = 0; i < 3; ++i) {
    const Vec3 ea = a[(i + 1) % 3] - a[i];
    for (int j = 0; j < 3; ++j) {
      const Vec3 axis = ea % (b[(j + 1) % 3] - b[j]);
      const double len = axis.norm();
      if (!(len > 1e-12 * ea.norm() * (b[(j + 1) % 3] - b[j]).norm())) continue;  // parallel edges
      double amin = INFINITY, amax = -INFINITY, bmin = INFINITY, bmax = -INFINITY;
      for (int k = 0; k < 3; ++k) {
        const double pa = axis | a[k], pb = axis | b[k];
        amin = std::min(amin, pa);
        amax = std::max(amax, pa);
        bmin = std::min(bmin, pb);
        bmax = std::max(bmax, pb);
      }
      if (amin > bmax + eps * len || bmin > amax + eps * len) return true;
    }
  }
  return false;
}

// triangles_conflict with the two planes given. Inlined into its callers: fandisk's queries
// call it 205,000 times, and the calls alone were 3% of the simplification's instructions
// (tests/bench/instructions.sh: 263.9 -> 255.8 million); most pairs end after two or four
// plane sides.
inline __attribute__((always_inline)) bool conflict(const TriRef& a, const Plane& pa, const TriRef& b, const Plane& pb,
                                                    double eps) {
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
    int sa[3], sb[3];
    plane_sides(b.p[0], pb, a.p, 3, eps, sa);
    if (all_same_nonzero(sa, 3)) return false;
    plane_sides(a.p[0], pa, b.p, 3, eps, sb);
    if (all_same_nonzero(sb, 3)) return false;
    if (all_zero(sa, 3)) return !coplanar_separated(a.p, b.p, eps);
    if (edge_axes_separate(a.p, b.p, eps)) return false;
    for (int e = 0; e < 3; ++e) {
      if (segment_tri_dist2(a.p[e], a.p[(e + 1) % 3], b.p) <= eps2) return true;
      if (segment_tri_dist2(b.p[e], b.p[(e + 1) % 3], a.p) <= eps2) return true;
    }
    return false;
  }
  if (shared == 1) {
    // (most pairs end at the first or second test: the far corners of one on one side of the
    // other's plane; so the corners are named, not copied, and each side found on its own)
    static constexpr int kNext[3] = {1, 2, 0}, kPrev[3] = {2, 0, 1};
    const int i = ia[0], j = ib[0];
    const Vec3& p = a.p[i];
    const Vec3 &a1 = a.p[kNext[i]], &a2 = a.p[kPrev[i]];
    const Vec3 &b1 = b.p[kNext[j]], &b2 = b.p[kPrev[j]];
    const int sa[2] = {plane_side(b.p[0], pb, a1, eps), plane_side(b.p[0], pb, a2, eps)};
    if (all_same_nonzero(sa, 2)) return false;
    const int sb[2] = {plane_side(a.p[0], pa, b1, eps), plane_side(a.p[0], pa, b2, eps)};
    if (all_same_nonzero(sb, 2)) return false;
    if (all_zero(sa, 2) || all_zero(sb, 2)) {
      // (nearly) coplanar: a triangle lies inside its wedge at p, so they meet beyond p
      // exactly when the wedges overlap
      const Vec3 u = a1 - p, w = a2 - p, x = b1 - p, y = b2 - p;
      return in_wedge(u, w, x) || in_wedge(u, w, y) || in_wedge(x, y, u) || in_wedge(x, y, w) ||
             in_wedge(u, w, x + y);
    }
    // they cross each other's planes along segments from p: conflict when such a segment
    // runs inside the other triangle
    return crossing_enters_wedge(p, a1, a2, b1, b2, sb, eps) || crossing_enters_wedge(p, b1, b2, a1, a2, sa, eps);
  }
  if (shared == 2) {
    const double l = std::sqrt(pa.n2) * std::sqrt(pb.n2);
    if (!(l > 0)) return true;
    // consistently oriented neighbours traverse the edge oppositely; folded = normals opposite
    return (pa.n | pb.n) < -0.99999 * l;
  }
  return true;
}

}  // namespace

bool triangles_conflict(const TriRef& a, const TriRef& b, double eps) {
  return conflict(a, plane_of(a.p), b, plane_of(b.p), eps);
}


namespace {

// A triangle's box, its corners' minimum and maximum.
std::array<Vec3, 2> box_of(const Vec3& a, const Vec3& b, const Vec3& c) {
  std::array<Vec3, 2> x = {a, a};
  x[0].minimize(b);
  x[1].maximize(b);
  x[0].minimize(c);
  x[1].maximize(c);
  return x;
}

// A live face's corners, in the order of its half-edges from m.halfedge_handle(f) (the order
// FaceGrid::corners promises), and its box.
std::array<Vec3, 2> face_box(const Mesh& m, Mesh::FaceHandle f, std::array<int, 3>* corner) {
  auto he = m.halfedge_handle(f);
  Mesh::VertexHandle v[3];
  for (int k = 0; k < 3; ++k, he = m.next_halfedge_handle(he)) {
    v[k] = m.to_vertex_handle(he);
    (*corner)[k] = v[k].idx();
  }
  return box_of(m.point(v[0]), m.point(v[1]), m.point(v[2]));
}

// A live face's box in float, rounded outward: lo[3], hi[3]; and its corners.
std::array<float, 6> float_box(const Mesh& m, Mesh::FaceHandle f, std::array<int, 3>* corner) {
  const std::array<Vec3, 2> x = face_box(m, f, corner);
  std::array<float, 6> out;
  for (int k = 0; k < 3; ++k) {
    out[k] = float_round_down(x[0][k]);
    out[3 + k] = float_round_up(x[1][k]);
  }
  return out;
}

BoxedFace boxed_from(int face, const QBox& q) {
  BoxedFace b;
  b.face = face;
  for (int k = 0; k < 3; ++k) {
    b.lo[k] = static_cast<std::int16_t>(q.lo[k]);
    b.hi[k] = static_cast<std::int16_t>(q.hi[k]);
  }
  return b;
}

}  // namespace

void FaceGrid::build(const Mesh& m, long max_cells, int threads, const std::uint8_t* keep, int coarsen) {
  // boxes of the live faces (in parallel, in face order); the cell is about their mean extent.
  // The buffers are kept across builds: a first build on a large part fills 100 MB, and
  // allocating and zeroing that again each time costs more than filling it.
  // the live faces in index order: a stable sort of the live slots under one key
  const long n_slots = static_cast<long>(m.n_faces());
  std::vector<int>& live = live_;
  auto is_live = [&](long f) { return (!keep || keep[f]) && !m.status(Mesh::FaceHandle(static_cast<int>(f))).deleted(); };
  if (threads <= 1) {
    // (one loop: the sort's two walks over every slot were most of a late build in a part,
    // whose mesh keeps the slots of all the faces removed so far)
    live.clear();
    for (long f = 0; f < n_slots; ++f)
      if (is_live(f)) live.push_back(static_cast<int>(f));
  } else {
    counting_sort_in_parts(
        n_slots, 1, counting_sort_parts(n_slots, threads), threads,
        [&](long f, auto&& fn) {
          if (is_live(f)) fn(0);
        },
        [&](long total) { live.resize(total); }, [&](long at, long f) { live[at] = static_cast<int>(f); },
        &live_start_, &slot_);
  }
  // boxes in float first (the grid's units come from their sizes and bounds), in quanta below
  std::vector<std::array<float, 6>>& fboxes = fboxes_;
  fboxes.resize(live.size());
  // each face's extent (its box's longest side) goes to a compact array, so that their sum,
  // the one step here that must run in order (a sum of doubles depends on its order), reads 4
  // bytes a face rather than the boxes' 24; the bounds are exact in any order, found in parts
  std::vector<float>& extent = extent_;
  extent.resize(live.size());
  // every copy made here is version 0, the current one. A dead face's record is left as it
  // was: no copy of it is made, and a face added later counts its versions on from there.
  if (static_cast<long>(face_.size()) < n_slots) {
    face_.resize(n_slots);
    track_.resize(n_slots);
  }
  const std::uint32_t this_build = ++build_;  // every track of an earlier build is void from now on
  parallel_for(static_cast<long>(live.size()), threads, 2048, [&](long i) {
    face_[live[i]].version = 0;
    const std::array<float, 6> b = float_box(m, Mesh::FaceHandle(live[i]), &face_[live[i]].corner);
    fboxes[i] = b;
    extent[i] = std::max({b[3] - b[0], b[4] - b[1], b[5] - b[2]});
  });
  faces_at_build_ = static_cast<long>(fboxes.size());
  const long n_boxes = static_cast<long>(fboxes.size());
  const int bound_parts = n_boxes < 65536 ? 1 : std::max(1, threads);
  const std::array<Vec3, 2> empty = {Vec3(INFINITY, INFINITY, INFINITY), Vec3(-INFINITY, -INFINITY, -INFINITY)};
  std::vector<std::array<Vec3, 2>> bounds(bound_parts, empty);
  parallel_for(bound_parts, threads, 1, [&](long p) {
    long b, e;
    piece_of(n_boxes, bound_parts, p, &b, &e);
    for (long i = b; i < e; ++i) {
      bounds[p][0].minimize(Vec3(fboxes[i][0], fboxes[i][1], fboxes[i][2]));
      bounds[p][1].maximize(Vec3(fboxes[i][3], fboxes[i][4], fboxes[i][5]));
    }
  });
  Vec3 lo = empty[0], hi = empty[1];
  for (const auto& b : bounds) {
    lo.minimize(b[0]);
    hi.maximize(b[1]);
  }
  if (fboxes.empty()) lo = hi = Vec3(0, 0, 0);
  double extent_sum = 0;
  for (const float e : extent) extent_sum += e;
  const Vec3 ext = hi - lo;
  double cell = fboxes.empty() ? 1.0 : extent_sum / fboxes.size();
  // enlarge the cell until the grid is small enough, and each axis fits int16 quanta
  cell = std::max(cell, 1e-12 * ext.norm());
  constexpr long kMaxQuanta = 1L << 15;  // quanta per axis: 0 .. 32767
  for (;;) {
    long total = 1, longest = 1;
    for (int c = 0; c < 3; ++c) {
      const long d = std::max(1L, static_cast<long>(ext[c] / cell) + 1);
      total *= d;
      longest = std::max(longest, d);
    }
    if (total <= max_cells && longest <= kMaxQuanta) break;
    cell *= 1.25;
  }
  origin_ = lo;
  // Cells of side `side` along each axis, and the quanta per cell: as many as int16 holds for the
  // longest axis (at most 2^10). Returns the shift (quanta per cell = 2^shift).
  auto lay_out = [&](double side, int* dim) {
    int longest = 1, shift = 0;
    for (int c = 0; c < 3; ++c) {
      dim[c] = std::max(1, static_cast<int>(ext[c] / side) + 1);
      longest = std::max(longest, dim[c]);
    }
    while (shift < 10 && (static_cast<long>(longest) << (shift + 1)) <= kMaxQuanta) ++shift;
    return shift;
  };
  lattice_ = cell;
  inv_lattice_ = 1.0 / cell;
  int lattice_dim[3];
  lattice_shift_ = lay_out(cell, lattice_dim);  // the quanta cells of this size would have
  cell *= std::max(1, coarsen);  // (fewer cells than max_cells, and fewer quanta per axis)
  cell_ = cell;
  inv_cell_ = 1.0 / cell;
  shift_ = lay_out(cell, dim_);
  // quanta from the origin, up to the last along each axis: dim << shift - 1
  quanta_.inv = inv_cell_ * (1 << shift_);
  lattice_quanta_.inv = inv_lattice_ * (1 << lattice_shift_);
  for (int c = 0; c < 3; ++c) {
    quanta_.origin[c] = lattice_quanta_.origin[c] = origin_[c];
    quanta_.qmax[c] = (dim_[c] << shift_) - 1;
    lattice_quanta_.qmax[c] = (lattice_dim[c] << lattice_shift_) - 1;
  }
  // The cells in memory: the axis with the most cells outermost, the one with the fewest
  // innermost. The slabs of a split pass (pass.cpp) cut the surface across its longest axis
  // and write the overflow heads of their cells side by side: with that axis outermost their
  // cells fill separate stretches of head_, where with it innermost every row of cells had two
  // slabs' heads in one cache line (false sharing, common/cache_line.h).
  int axis_order[3] = {0, 1, 2};
  std::stable_sort(axis_order, axis_order + 3, [&](int a, int b) { return dim_[a] < dim_[b]; });
  stride_[axis_order[0]] = 1;
  stride_[axis_order[1]] = dim_[axis_order[0]];
  stride_[axis_order[2]] = static_cast<long>(dim_[axis_order[0]]) * dim_[axis_order[1]];
  const long cells = static_cast<long>(dim_[0]) * dim_[1] * dim_[2];
  head_.assign(cells, -1);
  for (auto& pool : pools_) pool.clear();
  // the boxes in quanta (from the float boxes, rounded outward: they hold the faces)
  std::vector<BoxedFace>& boxes = boxes_;
  boxes.resize(fboxes.size());
  parallel_for(n_boxes, threads, 2048, [&](long i) {
    const auto& f = fboxes[i];
    boxes[i] = boxed_from(live[i], quantize(Vec3(f[0], f[1], f[2]), Vec3(f[3], f[4], f[5])));
  });
  // the static part: faces by cell, every cell their boxes overlap, in face order
  auto cells_of = [&](long i, auto&& fn) { for_each_cell(boxes[i], fn); };
  auto size_items = [&](long total) {
    if (total > items_capacity_) {
      items_.reset(new BoxedFace[total]);  // left uninitialised: every slot is filled
      item_version_.reset(new std::uint32_t[total]);
      items_capacity_ = total;
    }
  };
  const long n = static_cast<long>(boxes.size());
  counting_sort_in_parts(n, cells, counting_sort_parts(n, threads), threads, cells_of, size_items,
                         [&](long at, long i) {
                           items_[at] = boxes[i];
                           item_version_[at] = 0;
                           // a face's copies come one after another, in its cells' order
                           Track& t = track_[boxes[i].face];
                           int k = 0;
                           if (t.build != this_build) {
                             t.build = this_build;
                             for (int a = 0; a < 3; ++a) {
                               t.lo[a] = boxes[i].lo[a];
                               t.hi[a] = boxes[i].hi[a];
                             }
                             std::fill(t.at, t.at + kTracked, kNoCopy);
                           } else {
                             while (k < kTracked && t.at[k] != kNoCopy) ++k;
                           }
                           if (k < kTracked) t.at[k] = static_cast<std::int32_t>(at);
                         },
                         &start_, &slot_);
}

void FaceGrid::rename(const std::vector<int>& face_map, const std::vector<int>& vertex_map, int n_faces,
                      int threads) {
  // a version that no face reaches: a face's version counts its adds since the last build
  constexpr std::uint32_t kNeverCurrent = std::numeric_limits<std::uint32_t>::max();
  FEAPREP_ASSERT(n_faces > 0);
  auto rename = [&](BoxedFace& b, std::uint32_t& version) {
    const int to = face_map[b.face];
    b.face = to >= 0 ? to : 0;
    if (to < 0) version = kNeverCurrent;
  };
  const long n_items = start_.empty() ? 0 : start_.back();
  parallel_for(n_items, threads, 65536, [&](long i) { rename(items_[i], item_version_[i]); });
  for (auto& pool : pools_)
    parallel_for(static_cast<long>(pool.size()), threads, 16384, [&](long i) {
      NodePool::Node& nd = pool.at(static_cast<int>(i));
      for (int k = 0; k < NodePool::kSlots; ++k)
        if (nd.box[k].face >= 0) rename(nd.box[k], nd.version[k]);
    });
  std::vector<FaceRecord> renamed(n_faces);
  std::vector<Track> renamed_track(n_faces);
  const long n_old = static_cast<long>(std::min(face_map.size(), face_.size()));
  parallel_for(n_old, threads, 65536, [&](long f) {
    if (face_map[f] < 0) return;
    renamed_track[face_map[f]] = track_[f];
    FaceRecord& to = renamed[face_map[f]];
    to.version = face_[f].version;
    // a live face's corners are live vertices (a record never filled keeps -1)
    for (int k = 0; k < 3; ++k) {
      const int v = face_[f].corner[k];
      to.corner[k] = v >= 0 && v < static_cast<int>(vertex_map.size()) ? vertex_map[v] : -1;
    }
  });
  face_.swap(renamed);
  track_.swap(renamed_track);
}

long FaceGrid::added_since_build() const {
  long n = 0;
  for (const auto& pool : pools_) n += static_cast<long>(pool.copies);
  return n;
}

FaceGrid::Census FaceGrid::census() const {
  Census n;
  auto count = [&](const BoxedFace& b, std::uint32_t v) {
    if (b.face < 0 || b.lo[0] > b.hi[0]) return;
    if (v == version(b.face)) ++n.current;
    else ++n.stale;
  };
  const long n_items = start_.empty() ? 0 : start_.back();
  for (long i = 0; i < n_items; ++i) count(items_[i], item_version_[i]);
  for (long c = 0; c < static_cast<long>(head_.size()); ++c)
    for (int r = head_[c]; r >= 0; r = node(r).next)
      for (int k = 0; k < NodePool::kSlots; ++k) count(node(r).box[k], node(r).version[k]);
  return n;
}

double FaceGrid::cell_boundary(int axis, double x) const {
  return origin_[axis] + std::round((x - origin_[axis]) * inv_lattice_) * lattice_;
}

long FaceGrid::lattice_copies(const Vec3& lo, const Vec3& hi) const {
  // quantize's rounding, in the lattice's quanta
  int a[3], b[3];
  lattice_quanta_.of(lo, a);
  lattice_quanta_.of(hi, b);
  long n = 1;
  for (int k = 0; k < 3; ++k) n *= (b[k] >> lattice_shift_) - (a[k] >> lattice_shift_) + 1;
  return n;
}

void FaceGrid::add(const Mesh& m, Mesh::FaceHandle f, int pool) {
  std::array<int, 3> corner;
  const std::array<Vec3, 2> x = face_box(m, f, &corner);
  pools_[pool].copies += lattice_copies(x[0], x[1]);
  add(boxed_from(f.idx(), quantize(x[0], x[1])), corner, pool);
}

void FaceGrid::add(Mesh::FaceHandle f, const std::array<int, 3>& corner, const Vec3& a, const Vec3& b, const Vec3& c,
                   int pool) {
  const std::array<Vec3, 2> x = box_of(a, b, c);
  pools_[pool].copies += lattice_copies(x[0], x[1]);
  add(boxed_from(f.idx(), quantize(x[0], x[1])), corner, pool);
}

void FaceGrid::add(BoxedFace b, const std::array<int, 3>& corner, int pool) {
  const int f = b.face;
  const std::uint32_t version = next_version(f);  // older copies of the face are stale from now on
  face_[f].corner = corner;
  // The cells of the old box and of the new, each range [c0, c1] along each axis; a cell's
  // index in a box's cells is its place in for_each_cell's order.
  Track& t = track_[f];
  const bool tracked = t.build == build_;
  const int sh = shift_;
  int o0[3], o1[3], n0[3], n1[3];
  for (int a = 0; a < 3; ++a) {
    o0[a] = t.lo[a] >> sh;
    o1[a] = t.hi[a] >> sh;
    n0[a] = b.lo[a] >> sh;
    n1[a] = b.hi[a] >> sh;
  }
  const int onx = o1[0] - o0[0] + 1, ony = o1[1] - o0[1] + 1;
  auto in_old = [&](int x, int y, int z) {
    return x >= o0[0] && x <= o1[0] && y >= o0[1] && y <= o1[1] && z >= o0[2] && z <= o1[2];
  };
  auto in_new = [&](int x, int y, int z) {
    return x >= n0[0] && x <= n1[0] && y >= n0[1] && y <= n1[1] && z >= n0[2] && z <= n1[2];
  };
  // The old copies: overwritten where the new box keeps their cell (below), taken out of
  // the cells it leaves (a box no query overlaps; a node's slot is free again).
  std::int32_t keep[kTracked];
  for (int k = 0, x = o0[0], y = o0[1], z = o0[2]; k < kTracked; ++k) {
    keep[k] = kNoCopy;
    if (tracked && t.at[k] != kNoCopy) {
      if (in_new(x, y, z)) keep[k] = t.at[k];
      else take_out(t.at[k]);
    }
    // the next cell in for_each_cell's order
    if (++x > o1[0]) {
      x = o0[0];
      if (++y > o1[1]) {
        y = o0[1];
        ++z;
      }
    }
  }
  for (int a = 0; a < 3; ++a) {
    t.lo[a] = b.lo[a];
    t.hi[a] = b.hi[a];
  }
  t.build = build_;
  int j = 0;  // the cell's index in the new box's cells
  for_each_cell_at(b, [&](long c, int x, int y, int z) {
    // its index in the old box's cells
    const int i = in_old(x, y, z) ? ((z - o0[2]) * ony + (y - o0[1])) * onx + (x - o0[0]) : kTracked;
    std::int32_t at;
    if (i < kTracked && keep[i] != kNoCopy) {
      std::uint32_t* v;
      copy_at(keep[i], &v) = b;
      *v = version;
      at = keep[i];
    } else {
      // into a free slot of the cell's newest node, else a new node in front (cells are written
      // by one caller at a time, whichever pool holds their nodes)
      int k = 0;
      if (head_[c] >= 0) {
        NodePool::Node& nd = node(head_[c]);
        while (k < NodePool::kSlots && nd.box[k].face >= 0) ++k;
        if (k < NodePool::kSlots) {
          nd.box[k] = b;
          nd.version[k] = version;
        }
      }
      if (head_[c] < 0 || k == NodePool::kSlots) {
        head_[c] = (pool << kPoolShift) | pools_[pool].push(b, version, head_[c]);
        k = 0;
      }
      at = node_copy(head_[c], k);
    }
    if (j < kTracked) t.at[j] = at;
    ++j;
  });
  for (; j < kTracked; ++j) t.at[j] = kNoCopy;
}

bool ring_is_flat(const Vec3& v, const Vec3* ring, int n, double eps) {
  Vec3 normal(0, 0, 0);
  for (int k = 0; k < n; ++k) normal += (ring[k] - v) % (ring[(k + 1) % n] - v);
  const double len = normal.norm();
  if (!(len > 0)) return false;
  normal /= len;
  for (int k = 0; k < n; ++k)
    if (std::fabs(normal | (ring[k] - v)) > eps) return false;
  return true;
}

namespace {

// A plane through o across a unit axis, with axes e1, e2 such that (e1, e2, axis) is
// right-handed: counter-clockwise in the plane is counter-clockwise around the axis.
struct Frame {
  Vec3 o, e1, e2;
  Frame(const Vec3& axis, const Vec3& origin) : o(origin) {
    const int least = std::fabs(axis[0]) <= std::fabs(axis[1]) && std::fabs(axis[0]) <= std::fabs(axis[2])
                          ? 0
                          : (std::fabs(axis[1]) <= std::fabs(axis[2]) ? 1 : 2);
    e1 = axis % Vec3(least == 0, least == 1, least == 2);
    e1.normalize();
    e2 = axis % e1;
  }
  P2 operator()(const Vec3& p) const {
    const Vec3 d = p - o;
    return P2{d | e1, d | e2};
  }
};

P2 from(const P2& a, const P2& b) { return P2{b.x - a.x, b.y - a.y}; }

// The vertex after u in the walk around it that ring_halfedges makes: h is u -> w, the next is
// the third corner of face(h).
Mesh::HalfedgeHandle next_around(const Mesh& m, Mesh::HalfedgeHandle h) {
  return m.opposite_halfedge_handle(m.prev_halfedge_handle(h));
}

// (b) and (c) at one ring vertex u in a frame of its own, across the normal of its faces after
// the removal: for a vertex whose faces do not all turn left in the ring's frame (one beyond a
// crease, say). Enough for the pairs that share the corner u. to_u: v -> u; prev, next: the ring
// vertices before and after u.
bool fan_winds_once(const Mesh& m, const std::vector<TriRef>& fresh, Mesh::HalfedgeHandle to_u, int prev, int next) {
  const Mesh::VertexHandle u = m.to_vertex_handle(to_u);
  const Vec3 pu = m.point(u);
  // the faces around u after the removal: the new ones with u, rotated to start there, and the
  // chain (u, w_i, w_i+1) from w_1 = prev to the last, next
  Vec3 tri[2 * FEAPREP_MAX_VALENCE][2];
  int nt = 0;
  for (const TriRef& t : fresh)
    for (int c = 0; c < 3; ++c)
      if (t.v[c] == u.idx()) {
        if (nt == 2 * FEAPREP_MAX_VALENCE) return false;
        tri[nt][0] = t.p[(c + 1) % 3];
        tri[nt++][1] = t.p[(c + 2) % 3];
      }
  Mesh::HalfedgeHandle g = next_around(m, m.opposite_halfedge_handle(to_u));  // u -> prev
  if (m.to_vertex_handle(g).idx() != prev) return false;
  Vec3 w = m.point(m.to_vertex_handle(g));
  for (int i = 1;; ++i) {
    if (i >= FEAPREP_MAX_VALENCE || nt == 2 * FEAPREP_MAX_VALENCE) return false;
    g = next_around(m, g);
    const Mesh::VertexHandle x = m.to_vertex_handle(g);
    tri[nt][0] = w;
    tri[nt++][1] = w = m.point(x);
    if (x.idx() == next) break;
  }
  Vec3 axis(0, 0, 0);
  for (int i = 0; i < nt; ++i) axis += (tri[i][0] - pu) % (tri[i][1] - pu);
  const double len = axis.norm();
  if (!(len > 0)) return false;
  const Frame f(axis / len, pu);
  int passes = 0;
  for (int i = 0; i < nt; ++i) {
    const P2 a = f(tri[i][0]), b = f(tri[i][1]);  // from u, projected to the origin
    if (!turns_left(a, b)) return false;
    passes += passes_x_axis(a, b);
  }
  return passes == 1;
}

}  // namespace

PatchCertificate certify_ring_patch(const Mesh& m, const std::vector<TriRef>& fresh, Mesh::VertexHandle removed,
                                    int* ring, int* n_ring, std::uint32_t* clear_fans) {
  constexpr PatchCertificate kNone = PatchCertificate::none;
  *clear_fans = 0;
  Mesh::HalfedgeHandle h[FEAPREP_MAX_VALENCE];
  const int n = ring_halfedges(m, removed, h, FEAPREP_MAX_VALENCE);
  if (n < 3 || m.is_boundary(h[n - 1])) return kNone;  // an open ring: its patch has a rim
  for (int k = 0; k < n; ++k) ring[k] = m.to_vertex_handle(h[k]).idx();
  // the ring's frame: across the new faces' mean normal, through the removed vertex
  Vec3 axis(0, 0, 0);
  for (const TriRef& t : fresh) axis += (t.p[1] - t.p[0]) % (t.p[2] - t.p[0]);
  const double len = axis.norm();
  if (!(len > 0)) return kNone;
  const Frame project(axis / len, m.point(removed));
  // (a) the ring: every turn to the left (or straight on), once around
  P2 q[FEAPREP_MAX_VALENCE];
  for (int k = 0; k < n; ++k) q[k] = project(m.point(m.to_vertex_handle(h[k])));
  int turning = 0;
  bool convex = true;
  for (int k = 0; k < n && convex; ++k) {
    const P2 in = from(q[k == 0 ? n - 1 : k - 1], q[k]), out = from(q[k], q[k + 1 == n ? 0 : k + 1]);
    convex = ring_turn_ok(in, out);
    turning += passes_x_axis(in, out);
  }
  convex = convex && turning == 1;
  const bool ring_convex = convex;
  // (b) the new faces turn left; (c) counts, per ring vertex, its faces' passes. A new face
  // that does not turn left leaves every vertex to its own frame.
  int around[FEAPREP_MAX_VALENCE] = {};
  bool in_frame = true;
  auto at = [&](int id) {
    for (int k = 0; k < n; ++k)
      if (ring[k] == id) return k;
    return -1;
  };
  for (const TriRef& t : fresh) {
    int r[3];
    for (int c = 0; c < 3; ++c)
      if ((r[c] = at(t.v[c])) < 0) return kNone;  // not a re-triangulation of the ring
    for (int c = 0; c < 3; ++c) {
      const P2 &u = q[r[c]], a = from(u, q[r[(c + 1) % 3]]), b = from(u, q[r[(c + 2) % 3]]);
      if (c == 0 && !turns_left(a, b)) in_frame = false;  // (a triangle turns the same way at each corner)
      around[r[c]] += passes_x_axis(a, b);
    }
  }
  // (b), (c) the other faces around each ring vertex u_k, walked from u_k -> v: its neighbours
  // w_0 = v, w_1 = u_k-1, ..., the last u_k+1, and the faces (u_k, w_i, w_i+1) between them
  // but the first and the last (those around v)
  std::uint32_t fans = 0;
  for (int k = 0; k < n; ++k) {
    const Mesh::VertexHandle u(ring[k]);
    if (m.is_boundary(u)) return kNone;
    const int kp = k == 0 ? n - 1 : k - 1, kn = k + 1 == n ? 0 : k + 1;
    bool fan_ok = in_frame;
    Mesh::HalfedgeHandle g = next_around(m, m.opposite_halfedge_handle(h[k]));
    P2 d = from(q[k], q[kp]);  // to w_1
    for (int i = 1; fan_ok; ++i) {
      if (i >= FEAPREP_MAX_VALENCE) return kNone;
      g = next_around(m, g);
      const Mesh::VertexHandle x = m.to_vertex_handle(g);
      const bool last = x.idx() == ring[kn];
      const P2 e = last ? from(q[k], q[kn]) : from(q[k], project(m.point(x)));
      fan_ok = turns_left(d, e);
      around[k] += passes_x_axis(d, e);
      if (last) break;
      d = e;
    }
    if (fan_ok && around[k] == 1) {
      fans |= std::uint32_t{1} << k;
      continue;
    }
    // not in the ring's frame: in the vertex's own, for the pairs that share its corner only
    if (!fan_winds_once(m, fresh, h[k], ring[kp], ring[kn])) return kNone;
    convex = false;
  }
  *n_ring = n;
  // (a) and the new faces in the ring's frame: the fans that are in it too are clear
  if (ring_convex && in_frame) *clear_fans = fans;
  return convex ? PatchCertificate::whole_patch : PatchCertificate::shared_corners;
}

bool new_faces_intersect(const Mesh& m, const FaceGrid& grid, const std::vector<TriRef>& fresh,
                         Mesh::VertexHandle removed, double eps) {
  const size_t nt = std::min<size_t>(fresh.size(), FEAPREP_MAX_VALENCE);
  Plane plane[FEAPREP_MAX_VALENCE];
  for (size_t t = 0; t < nt; ++t) plane[t] = plane_of(fresh[t].p);
  // The patch around the ring over a plane (most removals on a smooth surface): pairs that
  // share a corner need no test; when the new faces tile a convex polygon, neither do they among
  // themselves, nor any face around a ring vertex whose fan is clear (certify_ring_patch).
  // fan_bits: a filter on those vertices' ids.
  int ring[FEAPREP_MAX_VALENCE], n_ring = 0;
  std::uint32_t fans = 0;
  const PatchCertificate cert =
      nt == fresh.size() ? certify_ring_patch(m, fresh, removed, ring, &n_ring, &fans) : PatchCertificate::none;
  const bool corners_clear = cert != PatchCertificate::none, patch_clear = cert == PatchCertificate::whole_patch;
  const bool new_faces_clear = fans != 0;
  std::uint64_t fan_bits = 0;
  for (int k = 0; k < n_ring; ++k)
    if ((fans >> k) & 1) fan_bits |= std::uint64_t{1} << (ring[k] & 63);
  auto on_clear_fan = [&](int v) {
    if (!((fan_bits >> (v & 63)) & 1)) return false;
    for (int k = 0; k < n_ring; ++k)
      if (ring[k] == v) return ((fans >> k) & 1) != 0;
    return false;
  };
  auto share_corner = [](const TriRef& a, const TriRef& b) {
    bool any = false;
    for (int i = 0; i < 3; ++i) any |= (a.v[i] == b.v[0]) | (a.v[i] == b.v[1]) | (a.v[i] == b.v[2]);
    return any;
  };
  // the new faces among themselves
  if (!new_faces_clear)
    for (size_t i = 0; i < nt; ++i)
      for (size_t j = i + 1; j < nt; ++j)
        if (!(corners_clear && share_corner(fresh[i], fresh[j])) && conflict(fresh[i], plane[i], fresh[j], plane[j], eps))
          return true;
  // boxes of the new faces (padded by eps), in the grid's quanta, and of all of them
  const Vec3 pad(eps, eps, eps);
  QBoxTest qbox[FEAPREP_MAX_VALENCE];
  Vec3 lo(INFINITY, INFINITY, INFINITY), hi(-INFINITY, -INFINITY, -INFINITY);
  for (size_t t = 0; t < nt; ++t) {
    Vec3 tlo = fresh[t].p[0], thi = fresh[t].p[0];
    for (int c = 1; c < 3; ++c) {
      tlo.minimize(fresh[t].p[c]);
      thi.maximize(fresh[t].p[c]);
    }
    tlo -= pad;
    thi += pad;
    qbox[t] = QBoxTest(grid.quantize(tlo, thi));
    lo.minimize(tlo);
    hi.maximize(thi);
  }
  const int rv = removed.idx();
  // The faces left out at once: those with a corner at the removed vertex (the faces the new
  // ones replace), or at a ring vertex whose fan is clear. Up to 8 such vertices (most rings)
  // sit in two SSE2 registers, compared with the three corners at once: which faces have one
  // is unpredictable, and the loop over the ring with an early exit mispredicted.
  auto left_out_slowly = [&](const std::array<int, 3>& corner) {
    if (int(corner[0] == rv) | int(corner[1] == rv) | int(corner[2] == rv)) return true;
    return fan_bits && (on_clear_fan(corner[0]) || on_clear_fan(corner[1]) || on_clear_fan(corner[2]));
  };
#ifdef __SSE2__
  const bool few_left_out = 1 + std::popcount(fans) <= 8;
  __m128i out_lo = _mm_setzero_si128(), out_hi = out_lo;
  if (few_left_out) {
    int ids[8] = {rv, -2, -2, -2, -2, -2, -2, -2};  // (-2: no vertex)
    for (int k = 0, at = 1; k < n_ring; ++k)
      if ((fans >> k) & 1) ids[at++] = ring[k];
    out_lo = _mm_loadu_si128(reinterpret_cast<const __m128i*>(ids));
    out_hi = _mm_loadu_si128(reinterpret_cast<const __m128i*>(ids + 4));
  }
  auto left_out = [&](const std::array<int, 3>& corner) {
    if (!few_left_out) return left_out_slowly(corner);
    __m128i any = _mm_setzero_si128();
    for (int c = 0; c < 3; ++c) {
      const __m128i v = _mm_set1_epi32(corner[c]);
      any = _mm_or_si128(any, _mm_or_si128(_mm_cmpeq_epi32(out_lo, v), _mm_cmpeq_epi32(out_hi, v)));
    }
    return _mm_movemask_epi8(any) != 0;
  };
#else
  auto left_out = left_out_slowly;
#endif
  bool hit = false;
  grid.for_each_near(lo, hi, [&](const BoxedFace& bf) {
    // The face's corners as the grid keeps them with its version (a current copy: the face is
    // live and has these corners; a deleted face's copies are all stale), read before any
    // position.
    const std::array<int, 3>& corner = grid.corners(bf.face);
    if (left_out(corner)) return false;
    // The new faces whose boxes the face's copy overlaps, in quanta (a quantum more than the
    // exact boxes at most: a pair that is not near enough for a conflict takes a test more,
    // with the same answer). The face's corners are read only for those. On a whole patch no
    // face left here shares a corner with a new face (their corners are the ring's).
    // (the new faces it overlaps as bits, without a branch on each: which do is unpredictable)
    std::uint32_t near = 0;
    for (size_t t = 0; t < nt; ++t) near |= std::uint32_t{qbox[t].overlaps(bf)} << t;
    if (!near) return false;
    TriRef other;
    for (int k = 0; k < 3; ++k) {
      other.v[k] = corner[k];
      other.p[k] = m.point(Mesh::VertexHandle(corner[k]));
    }
    bool planed = false;
    Plane other_plane;
    for (; near; near &= near - 1) {
      const int t = std::countr_zero(near);
      if (corners_clear && !patch_clear && share_corner(fresh[t], other)) continue;
      if (!planed) {
        other_plane = plane_of(other.p);
        planed = true;
      }
      if (conflict(fresh[t], plane[t], other, other_plane, eps)) {
        hit = true;
        return true;  // stop the walk
      }
    }
    return false;
  });
  return hit;
}

}  // namespace feaprep
