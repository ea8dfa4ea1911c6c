// apply_collapse.cpp: carries out a half-edge collapse that passed every test (paper 5.6:
// "the triangulation is updated and the assigned error zones are reassigned to new faces
// according to the results from intersect3D").
#include "simplify/pass.h"

#include <array>

namespace feaprep {

void apply_collapse(PassState* st, ApplyScope* scope, const Candidate& c, const Mesh::HalfedgeHandle* h,
                    int j, const int* zone_ids, const int* zone_slot, int n_zones) {
  Mesh& m = st->s->mesh;
  const int nf = c.open ? c.n - 1 : c.n;
  // Ring faces before the collapse: slot k keeps its handle unless it is f_{j-1} or f_j.
  Mesh::FaceHandle face[FEAPREP_MAX_VALENCE];
  for (int k = 0; k < nf; ++k) face[k] = m.face_handle(h[k]);
  if (st->grid_ready)
    for (int k = 0; k < nf; ++k) st->grid.prefetch(face[k].idx());  // (read at the end)
  for (int k = 0; k < nf; ++k)
    if (!fp_face_survives(c.n, c.open ? 1 : 0, j, k)) {
      const int r = m.property(st->s->region, face[k]);
      --scope->quota[r];
      ++scope->deleted[r];
      ++scope->faces_removed;
    }
  // every zone of the ring to its new face (the ring's faces carried no others: zone_ids holds
  // them all); kept in the faces' lists too
  {
    int ring_faces[FEAPREP_MAX_VALENCE];
    for (int k = 0; k < nf; ++k) ring_faces[k] = face[k].idx();
    std::vector<int>& to = scope->zone_to;
    to.resize(n_zones);
    for (int z = 0; z < n_zones; ++z) to[z] = ring_faces[zone_slot[z]];
    st->zones->move_ring(ring_faces, nf, zone_ids, to.data(), n_zones);
  }
  // the ring, for the grid: surviving slot k becomes (u_j, u_k, u_{k+1}), in this cyclic order
  int u[FEAPREP_MAX_VALENCE];
  Vec3 p[FEAPREP_MAX_VALENCE];
  if (st->grid_ready)
    for (int k = 0; k < c.n; ++k) {
      u[k] = m.to_vertex_handle(h[k]).idx();
      p[k] = m.point(Mesh::VertexHandle(u[k]));
    }
  collapse_halfedge(m, h[j], st->closed);
  ++scope->vertices_removed;
  if (st->grid_ready)
    for (int k = 0; k < nf; ++k) {
      if (!fp_face_survives(c.n, c.open ? 1 : 0, j, k)) {
        st->grid.retire(face[k]);
        continue;
      }
      const int k1 = k + 1 == c.n ? 0 : k + 1;
      // the grid keeps the corners starting where the face's half-edge points (FaceGrid::corners)
      const int first = m.to_vertex_handle(m.halfedge_handle(face[k])).idx();
      const std::array<int, 3> corner = first == u[j]   ? std::array<int, 3>{u[j], u[k], u[k1]}
                                        : first == u[k] ? std::array<int, 3>{u[k], u[k1], u[j]}
                                                        : std::array<int, 3>{u[k1], u[j], u[k]};
      st->grid.add(face[k], corner, p[j], p[k], p[k1], scope->pool);
    }
}

}  // namespace feaprep
