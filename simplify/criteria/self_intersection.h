// self_intersection.h: would the new faces of a vertex removal cut the surface? (issue 2,
// "a self-intersection test of the new faces against nearby faces"). Nearby faces come from a
// uniform grid built once per pass; faces changed during the pass are added to per-cell
// overflow lists, so every query sees the current surface. The test is conservative: faces
// closer than a small tolerance count as intersecting, so the exact check in the tests
// (CGAL) never finds what this one let through. Thin walls closer than twice the zone radius
// are exactly where it fires.
#pragma once

#include <algorithm>
#include <array>
#include <cstdint>
#include <vector>

#include "simplify/mesh.h"

namespace feaprep {

using Vec3 = OpenMesh::Vec3d;

// A triangle by vertex ids (to recognise shared corners) and positions.
struct TriRef {
  int v[3];
  Vec3 p[3];
};

// True when triangles a and b meet anywhere other than in the corners or the edge they
// share; "meet" includes coming closer than eps (no shared corners), or folding onto each
// other within a tiny angle (shared edge or corner).
bool triangles_conflict(const TriRef& a, const TriRef& b, double eps);

// A face's bounding box in float, rounded outward, stored with the face index in the grid so
// that a query scans memory in order and touches the mesh only for faces whose box overlaps.
struct BoxedFace {
  int face;
  float lo[3], hi[3];
};

class FaceGrid {
 public:
  // Indexes every live face of m in cells of about the mean edge length (enlarged so that the
  // grid has at most about max_cells cells).
  void build(const Mesh& m, long max_cells, int threads);
  // Makes f findable at its current position (after a collapse changed it, or a new face).
  void add(const Mesh& m, Mesh::FaceHandle f);
  // Faces added since the last build (stale copies pile up; rebuild when there are many).
  long added_since_build() const { return static_cast<long>(nodes_.size()); }
  long faces_at_build() const { return faces_at_build_; }
  // Calls fn(const BoxedFace&) for the indexed faces whose (possibly stale) box overlaps
  // [lo, hi], until it returns true once per face (fn returns false when a finer box test
  // rejects that copy of the face; a newer copy with the current box may follow). The face may
  // be dead or have moved, so fn checks it.
  template <class Fn>
  void for_each_near(const Vec3& lo, const Vec3& hi, Fn&& fn);

 private:
  void cell_range(const Vec3& lo, const Vec3& hi, int* c0, int* c1) const;
  long cell_index(int x, int y, int z) const { return (static_cast<long>(z) * dim_[1] + y) * dim_[0] + x; }
  static BoxedFace boxed(const Mesh& m, Mesh::FaceHandle f);
  Vec3 origin_;
  double inv_cell_ = 1;
  int dim_[3] = {1, 1, 1};
  long faces_at_build_ = 0;
  std::vector<int> start_;                 // static CSR: faces per cell at build time
  std::vector<BoxedFace> items_;
  std::vector<int> head_;                  // overflow: first node per cell, -1 = none
  std::vector<std::pair<BoxedFace, int>> nodes_;  // overflow nodes: {face, next}
  std::vector<std::uint32_t> stamp_;       // per face: last query that saw it
  std::uint32_t query_ = 0;
};

template <class Fn>
void FaceGrid::for_each_near(const Vec3& lo, const Vec3& hi, Fn&& fn) {
  int c0[3], c1[3];
  cell_range(lo, hi, c0, c1);
  ++query_;
  if (query_ == 0) {
    std::fill(stamp_.begin(), stamp_.end(), 0u);
    query_ = 1;
  }
  auto visit = [&](const BoxedFace& b) {
    if (b.lo[0] > hi[0] || b.lo[1] > hi[1] || b.lo[2] > hi[2] || b.hi[0] < lo[0] || b.hi[1] < lo[1] ||
        b.hi[2] < lo[2])
      return;
    if (b.face >= static_cast<int>(stamp_.size())) stamp_.resize(b.face + 1024, 0u);
    if (stamp_[b.face] == query_) return;
    if (!fn(b)) return;  // the caller's box filter said no: another copy may still say yes
    stamp_[b.face] = query_;
  };
  for (int z = c0[2]; z <= c1[2]; ++z)
    for (int y = c0[1]; y <= c1[1]; ++y)
      for (int x = c0[0]; x <= c1[0]; ++x) {
        const long c = cell_index(x, y, z);
        for (int i = start_[c]; i < start_[c + 1]; ++i) visit(items_[i]);
        for (int n = head_[c]; n >= 0; n = nodes_[n].second) visit(nodes_[n].first);
      }
}

// True when v and its ring u_0..u_{n-1} lie in one plane (within eps). Then a removal whose
// new faces all keep the old orientation (the flip test) re-tiles the same planar polygon
// (or a part of it, for an open ring): the surface as a point set does not grow, so it cannot
// start to cut anything, and the intersection test can be skipped. Planar regions are most of
// a CAD part, so this is most removals.
bool ring_is_flat(const Vec3& v, const Vec3* ring, int n, double eps);

// Do the new triangles (vertex ids into m) cut any live face of m other than those in
// `replaced` (the faces they replace), or each other?
bool new_faces_intersect(const Mesh& m, FaceGrid& grid, const std::vector<TriRef>& fresh,
                         const Mesh::FaceHandle* replaced, int n_replaced, double eps);

}  // namespace feaprep
