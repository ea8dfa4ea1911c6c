// link_condition.cpp: see link_condition.h.
#include "simplify/criteria/link_condition.h"

namespace feaprep {

bool collapse_topology_ok(Mesh& m, Mesh::HalfedgeHandle h) {
  if (!m.is_collapse_ok(h)) return false;
  const Mesh::VertexHandle v = m.from_vertex_handle(h), d = m.to_vertex_handle(h);
  // Faces around v that survive become (d, a, b): the face across their edge (a, b) must
  // not be (b, a, d).
  for (auto he : m.voh_range(v)) {
    if (m.is_boundary(he)) continue;
    const Mesh::HalfedgeHandle link = m.next_halfedge_handle(he);  // a -> b
    const Mesh::VertexHandle a = m.from_vertex_handle(link), b = m.to_vertex_handle(link);
    if (a == d || b == d) continue;  // the face vanishes
    const Mesh::HalfedgeHandle across = m.opposite_halfedge_handle(link);
    if (m.is_boundary(across)) continue;
    if (m.to_vertex_handle(m.next_halfedge_handle(across)) == d) return false;
  }
  return true;
}

bool edge_exists(const Mesh& m, Mesh::VertexHandle a, Mesh::VertexHandle b) {
  return m.find_halfedge(a, b).is_valid();
}

}  // namespace feaprep
