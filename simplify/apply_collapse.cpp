// apply_collapse.cpp: carries out a half-edge collapse that passed every test (paper 5.6:
// "the triangulation is updated and the assigned error zones are reassigned to new faces
// according to the results from intersect3D").
#include "simplify/pass.h"

namespace feaprep {

void apply_collapse(PassState* st, ApplyScope* scope, const Candidate& c, const Mesh::HalfedgeHandle* h,
                    int j, const int* zone_ids, const int* zone_slot, int n_zones) {
  Mesh& m = st->s->mesh;
  const int nf = c.open ? c.n - 1 : c.n;
  // Ring faces before the collapse: slot k keeps its handle unless it is f_{j-1} or f_j.
  Mesh::FaceHandle face[FEAPREP_MAX_VALENCE];
  for (int k = 0; k < nf; ++k) face[k] = m.face_handle(h[k]);
  for (int k = 0; k < nf; ++k)
    if (!fp_face_survives(c.n, c.open ? 1 : 0, j, k)) {
      const int r = m.property(st->s->region, face[k]);
      --scope->quota[r];
      ++scope->deleted[r];
      ++scope->faces_removed;
    }
  for (int z = 0; z < n_zones; ++z) st->zones.face[zone_ids[z]] = face[zone_slot[z]].idx();
  collapse_halfedge(m, h[j], st->closed);
  ++scope->vertices_removed;
  // the grid: surviving slot k is now (u_j, u_k, u_{k+1}), with its corners as the mesh orders
  // them (read back from the ring just written: in cache)
  if (st->grid_ready)
    for (int k = 0; k < nf; ++k) {
      if (fp_face_survives(c.n, c.open ? 1 : 0, j, k))
        st->grid.add(m, face[k], scope->pool);
      else
        st->grid.retire(face[k]);
    }
}

}  // namespace feaprep
