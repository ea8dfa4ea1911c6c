// curvature.cpp: see curvature.h.
#include "simplify/curvature.h"

#include <algorithm>

#include "common/parallel_for.h"
#include "kernels/collapse_math.h"

namespace feaprep {

// A region outline counts as straight at a vertex where it turns by less than about 1.4e-5
// radians (cos = 1 - 1e-10: straight up to rounding, as along a CAD edge); only there may the
// vertex slide along it. (With a 1 degree allowance the slivers cut off at every slide
// already changed a region's area by 1e-4 on the bracket.)
constexpr double kStraightOutline = 1 - 1e-10;

int ring_halfedges(const Mesh& m, Mesh::VertexHandle v, Mesh::HalfedgeHandle* out, int max) {
  Mesh::HalfedgeHandle start = m.halfedge_handle(v);
  if (m.is_boundary(start)) {
    // start is v -> u_{n-1} (no face); its predecessor u_0 -> v is a boundary half-edge too,
    // whose opposite v -> u_0 is h_0.
    start = m.opposite_halfedge_handle(m.prev_halfedge_handle(start));
  }
  int n = 0;
  Mesh::HalfedgeHandle h = start;
  do {
    if (n >= max) return -1;
    out[n++] = h;
    if (m.is_boundary(h)) break;  // reached v -> u_{n-1}
    h = m.opposite_halfedge_handle(m.prev_halfedge_handle(h));
  } while (h != start);
  return n;
}

void prefetch_ring(const Mesh& m, const std::vector<int>& order, long t, long end) {
  const long count = std::min(end, static_cast<long>(order.size()));
  if (t + 8 < count) {
    const Mesh::HalfedgeHandle h = m.halfedge_handle(Mesh::VertexHandle(order[t + 8]));
    if (h.is_valid()) __builtin_prefetch(&m.halfedge(h));
  }
  if (t + 4 < count) {
    const Mesh::HalfedgeHandle h = m.halfedge_handle(Mesh::VertexHandle(order[t + 4]));
    if (h.is_valid()) {
      __builtin_prefetch(&m.halfedge(m.opposite_halfedge_handle(m.prev_halfedge_handle(h))));
      __builtin_prefetch(&m.point(m.to_vertex_handle(h)));
    }
  }
}

void survey_vertices(const Surface& s, const std::vector<int>& vertices, const std::vector<std::uint8_t>& stuck,
                     std::vector<std::uint8_t>* dirty, bool collapse_boundary, int threads, VertexSurvey* out,
                     const AxisRange& inside) {
  const Mesh& m = s.mesh;
  out->curvature.resize(m.n_vertices(), 0.0);
  out->allowed.resize(m.n_vertices(), 0u);
  dirty->resize(m.n_vertices(), 1);
  std::vector<int> todo;
  for (int i : vertices)
    if ((*dirty)[i] && !stuck[i]) todo.push_back(i);
  const int count = static_cast<int>(todo.size());
  // (a surface of one region has no region boundary to look for: most parts)
  const bool regions = s.region_names.size() > 1;
  const bool prefetch = prefetch_pays(m);
  parallel_for(count, threads, 1024, [&](long t) {
    const int i = todo[t];
    if (prefetch) prefetch_ring(m, todo, t, count);
    (*dirty)[i] = 0;
    out->allowed[i] = 0;
    const Mesh::VertexHandle v(i);
    if (m.is_isolated(v)) return;
    Mesh::HalfedgeHandle h[FEAPREP_MAX_VALENCE];
    const int n = ring_halfedges(m, v, h, FEAPREP_MAX_VALENCE);
    if (n < 3) return;
    const bool open = m.is_boundary(h[n - 1]);
    if (open && !collapse_boundary) return;
    // unit normals of the ring faces, f_k = (v, u_k, u_{k+1})
    const OpenMesh::Vec3d pv = m.point(v);
    OpenMesh::Vec3d u[FEAPREP_MAX_VALENCE], nrm[FEAPREP_MAX_VALENCE];
    for (int k = 0; k < n; ++k) u[k] = m.point(m.to_vertex_handle(h[k]));
    if (inside.bounded()) {
      bool in = inside.holds(pv[inside.axis]);
      for (int k = 0; k < n && in; ++k) in = inside.holds(u[k][inside.axis]);
      if (!in) return;
    }
    const int nf = open ? n - 1 : n;
    for (int k = 0; k < nf; ++k) {
      nrm[k] = (u[k] - pv) % (u[k + 1 == n ? 0 : k + 1] - pv);
      const double l = nrm[k].norm();
      if (l > 0) nrm[k] /= l;
    }
    double curv = 0;
    int transitions = 0;
    std::uint32_t region_edges = 0;
    // interior ring edges (v, u_k): between f_{k-1} and f_k
    for (int k = open ? 1 : 0; k < (open ? n - 1 : n); ++k) {
      const int km = k == 0 ? n - 1 : k - 1;
      curv += std::max(0.0, 1.0 - (nrm[km] | nrm[k]));  // >= 0 despite rounding
      if (regions && m.property(s.region, m.face_handle(h[km])) != m.property(s.region, m.face_handle(h[k]))) {
        ++transitions;
        region_edges |= 1u << k;
      }
    }
    std::uint32_t allowed = 0;
    if (open) {
      if (transitions == 0) allowed = 1u | (1u << (n - 1));  // along the surface boundary only
    } else if (transitions == 0) {
      allowed = n >= 32 ? 0xffffffffu : (1u << n) - 1u;
    } else if (transitions == 2) {
      // along the region boundary only, and only where it runs straight through v: at a
      // corner (or a bend) of the outline either collapse would cut the region's outline,
      // changing its area and the loads and supports put on it
      int e[2], ne = 0;
      for (int k = 0; k < n && ne < 2; ++k)
        if (region_edges & (1u << k)) e[ne++] = k;
      const OpenMesh::Vec3d d0 = u[e[0]] - pv, d1 = u[e[1]] - pv;
      if ((d0 | d1) <= -kStraightOutline * d0.norm() * d1.norm()) allowed = region_edges;
    }
    out->curvature[i] = curv;
    out->allowed[i] = allowed;
  });
  out->eligible.clear();
  for (int i : vertices)
    if (out->allowed[i] && !stuck[i]) out->eligible.push_back(i);
}

}  // namespace feaprep
