// compact_surface.cpp: the simplified surface copied into a fresh mesh of its live elements.
//
// OpenMesh's garbage_collection walks every slot of the mesh it started from and rewrites the
// handles of all survivors: on the 1.76-million-face part, with 90 faces left, it took 0.13 s,
// 4% of the whole simplification. Building a new mesh from the few live elements costs
// microseconds, keeps them in their original order (garbage_collection swaps the last live
// element into each hole) and carries the Surface's properties across.
#include <vector>

#include "common/error.h"
#include "simplify/mesh.h"

namespace feaprep {

void compact_surface(Surface* s) {
  const Mesh& old = s->mesh;
  Mesh fresh;
  // The properties are added in the order Surface's constructor used, so its handles (indices
  // into the property lists) name the same properties in the fresh mesh.
  OpenMesh::VPropHandleT<int> original_vertex;
  OpenMesh::FPropHandleT<int> original_face, region;
  fresh.add_property(original_vertex, "original_vertex");
  fresh.add_property(original_face, "original_face");
  fresh.add_property(region, "region");
  FEAPREP_ASSERT(original_vertex == s->original_vertex && original_face == s->original_face &&
                 region == s->region);

  std::vector<Mesh::VertexHandle> to_new(old.n_vertices());
  for (auto v : old.vertices()) {  // skips deleted vertices
    const auto nv = fresh.add_vertex(old.point(v));
    fresh.property(original_vertex, nv) = old.property(s->original_vertex, v);
    to_new[v.idx()] = nv;
  }
  for (auto f : old.faces()) {
    Mesh::VertexHandle corner[3];
    int k = 0;
    for (auto h : old.fh_range(f)) corner[k++] = to_new[old.to_vertex_handle(h).idx()];
    const auto nf = fresh.add_face(corner[0], corner[1], corner[2]);
    FEAPREP_ASSERT(nf.is_valid());  // the simplified surface is manifold
    fresh.property(original_face, nf) = old.property(s->original_face, f);
    fresh.property(region, nf) = old.property(s->region, f);
  }
  s->mesh = fresh;
}

}  // namespace feaprep
