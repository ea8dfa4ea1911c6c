// link_condition.cpp: see link_condition.h.
#include "simplify/criteria/link_condition.h"

namespace feaprep {

bool collapse_topology_ok(const Mesh& m, Mesh::HalfedgeHandle h) {
  // OpenMesh's is_collapse_ok tags the rings in the mesh (it writes); this read-only version
  // applies the same rules (TriConnectivity::is_collapse_ok, OpenMesh 9).
  const Mesh::HalfedgeHandle o = m.opposite_halfedge_handle(h);
  const Mesh::VertexHandle v = m.from_vertex_handle(h), d = m.to_vertex_handle(h);
  Mesh::VertexHandle vl, vr;
  if (!m.is_boundary(h)) {
    vl = m.to_vertex_handle(m.next_halfedge_handle(h));
    // the edges d-vl and vl-v must not both be boundary edges
    if (m.is_boundary(m.opposite_halfedge_handle(m.next_halfedge_handle(h))) &&
        m.is_boundary(m.opposite_halfedge_handle(m.prev_halfedge_handle(h))))
      return false;
  }
  if (!m.is_boundary(o)) {
    vr = m.to_vertex_handle(m.next_halfedge_handle(o));
    if (m.is_boundary(m.opposite_halfedge_handle(m.next_halfedge_handle(o))) &&
        m.is_boundary(m.opposite_halfedge_handle(m.prev_halfedge_handle(o))))
      return false;
  }
  if (vl.is_valid() && vl == vr) return false;
  // an edge between two boundary vertices must be a boundary edge
  if (m.is_boundary(v) && m.is_boundary(d) && !m.is_boundary(h) && !m.is_boundary(o)) return false;
  // link condition: the 1-rings of v and d share only vl and vr. (The rings are walked by their
  // outgoing half-edges, h -> opposite(prev(h)), rather than with OpenMesh's circulators: a third
  // of this test's instructions were theirs.)
  auto next_out = [&](Mesh::HalfedgeHandle g) { return m.opposite_halfedge_handle(m.prev_halfedge_handle(g)); };
  Mesh::VertexHandle ring[64];
  int n = 0;
  const Mesh::HalfedgeHandle v0 = m.halfedge_handle(v), d0 = m.halfedge_handle(d);
  Mesh::HalfedgeHandle g = v0;
  do {
    if (n == 64) return false;
    ring[n++] = m.to_vertex_handle(g);
    g = next_out(g);
  } while (g != v0);
  g = d0;
  do {
    const Mesh::VertexHandle u = m.to_vertex_handle(g);
    g = next_out(g);
    if (u == vl || u == vr) continue;
    for (int k = 0; k < n; ++k)
      if (ring[k] == u) return false;
  } while (g != d0);
  // Faces around v that survive become (d, a, b): the face across their edge (a, b) must
  // not be (b, a, d) (two faces on top of each other).
  g = v0;
  do {
    const Mesh::HalfedgeHandle he = g;
    g = next_out(g);
    if (m.is_boundary(he)) continue;
    const Mesh::HalfedgeHandle link = m.next_halfedge_handle(he);  // a -> b
    const Mesh::VertexHandle a = m.from_vertex_handle(link), b = m.to_vertex_handle(link);
    if (a == d || b == d) continue;  // the face vanishes
    const Mesh::HalfedgeHandle across = m.opposite_halfedge_handle(link);
    if (m.is_boundary(across)) continue;
    if (m.to_vertex_handle(m.next_halfedge_handle(across)) == d) return false;
  } while (g != v0);
  return true;
}

bool edge_exists(const Mesh& m, Mesh::VertexHandle a, Mesh::VertexHandle b) {
  return m.find_halfedge(a, b).is_valid();
}

}  // namespace feaprep
