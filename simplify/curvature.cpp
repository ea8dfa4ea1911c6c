// curvature.cpp: see curvature.h.
#include "simplify/curvature.h"

#include "kernels/collapse_math.h"

namespace feaprep {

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

void survey_vertices(const Surface& s, const std::vector<OpenMesh::Vec3d>& face_normal,
                     bool collapse_boundary, int threads, VertexSurvey* out) {
  const Mesh& m = s.mesh;
  const int nv = static_cast<int>(m.n_vertices());
  out->curvature.assign(nv, 0.0);
  out->allowed.assign(nv, 0u);
#pragma omp parallel for schedule(dynamic, 1024) num_threads(threads)
  for (int i = 0; i < nv; ++i) {
    const Mesh::VertexHandle v(i);
    if (m.status(v).deleted() || m.is_isolated(v)) continue;
    Mesh::HalfedgeHandle h[FEAPREP_MAX_VALENCE];
    const int n = ring_halfedges(m, v, h, FEAPREP_MAX_VALENCE);
    if (n < 3) continue;
    const bool open = m.is_boundary(h[n - 1]);
    if (open && (!collapse_boundary || n < 3)) continue;
    const int nf = open ? n - 1 : n;
    double curv = 0;
    int transitions = 0;
    std::uint32_t region_edges = 0;
    // interior ring edges (v, u_k): between f_{k-1} and f_k
    for (int k = open ? 1 : 0; k < (open ? n - 1 : n); ++k) {
      const Mesh::FaceHandle fa = m.face_handle(h[k == 0 ? n - 1 : k - 1]);
      const Mesh::FaceHandle fb = m.face_handle(h[k]);
      curv += 1.0 - (face_normal[fa.idx()] | face_normal[fb.idx()]);
      if (m.property(s.region, fa) != m.property(s.region, fb)) {
        ++transitions;
        region_edges |= 1u << k;
      }
    }
    (void)nf;
    std::uint32_t allowed = 0;
    if (open) {
      if (transitions == 0) allowed = 1u | (1u << (n - 1));  // along the surface boundary only
    } else if (transitions == 0) {
      allowed = n >= 32 ? 0xffffffffu : (1u << n) - 1u;
    } else if (transitions == 2) {
      allowed = region_edges;  // along the region boundary only
    }
    out->curvature[i] = curv;
    out->allowed[i] = allowed;
  }
}

}  // namespace feaprep
