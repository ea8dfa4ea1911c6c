// collapse_halfedge.cpp: the half-edge collapse itself, on OpenMesh's array kernel.
//
// The same changes to the connectivity as OpenMesh's PolyConnectivity::collapse (the test
// CollapseHalfedge.MatchesOpenMesh compares every array after thousands of collapses), written
// against the kernel's inline accessors: OpenMesh's own version lives in its shared library,
// where each handle access is a call through the PLT and each circulator checks its handles;
// the collapse was 15% of the simplification's time.
//
// Collapsing h = (v -> d) moves every half-edge of v to d, removes the edge and v, and then
// removes the two faces that became loops of two half-edges (the faces (v, d, l) and
// (d, v, r) on either side of h), keeping their outer edges.
#include "common/error.h"
#include "simplify/mesh.h"

namespace feaprep {
namespace {

using HH = Mesh::HalfedgeHandle;

// d's outgoing half-edge is a boundary one when d is on a boundary (OpenMesh's invariant,
// which its boundary tests rely on). On a manifold vertex there is at most one; on a closed
// surface there is none, and the walk around d (cache misses on its ring) is skipped.
void adjust_outgoing(Mesh& m, Mesh::VertexHandle d) {
  const HH start = m.halfedge_handle(d);
  if (!start.is_valid()) return;
  HH g = start;
  do {
    if (!m.face_handle(g).is_valid()) {
      m.set_halfedge_handle(d, g);
      return;
    }
    g = m.next_halfedge_handle(m.opposite_halfedge_handle(g));
  } while (g != start);
}

// Removes the edge h and its from-vertex (PolyConnectivity::collapse_edge).
void collapse_edge(Mesh& m, HH h, bool closed) {
  const HH hn = m.next_halfedge_handle(h), hp = m.prev_halfedge_handle(h);
  const HH o = m.opposite_halfedge_handle(h);
  const HH on = m.next_halfedge_handle(o), op = m.prev_halfedge_handle(o);
  const Mesh::FaceHandle fh = m.face_handle(h), fo = m.face_handle(o);
  const Mesh::VertexHandle d = m.to_vertex_handle(h), v = m.to_vertex_handle(o);
  // every half-edge into v now ends at d (h's opposite o among them, deleted below)
  const HH start = m.halfedge_handle(v);
  HH g = start;
  do {
    const HH in = m.opposite_halfedge_handle(g);
    m.set_vertex_handle(in, d);
    g = m.next_halfedge_handle(in);
  } while (g != start);
  m.set_next_halfedge_handle(hp, hn);  // also sets the prev links
  m.set_next_halfedge_handle(op, on);
  if (fh.is_valid()) m.set_halfedge_handle(fh, hn);
  if (fo.is_valid()) m.set_halfedge_handle(fo, on);
  if (m.halfedge_handle(d) == o) m.set_halfedge_handle(d, hn);
  if (!closed) adjust_outgoing(m, d);
  m.set_isolated(v);
  m.status(m.edge_handle(h)).set_deleted(true);
  m.status(v).set_deleted(true);
  m.status(h).set_deleted(true);
  m.status(o).set_deleted(true);
}

// Removes the face of the two-half-edge loop h0 -> h1 -> h0 and the edge of h0, keeping h1's
// edge (PolyConnectivity::collapse_loop).
void collapse_loop(Mesh& m, HH h0, bool closed) {
  const HH h1 = m.next_halfedge_handle(h0);
  const HH o0 = m.opposite_halfedge_handle(h0), o1 = m.opposite_halfedge_handle(h1);
  const Mesh::VertexHandle v0 = m.to_vertex_handle(h0), v1 = m.to_vertex_handle(h1);
  const Mesh::FaceHandle fh = m.face_handle(h0), fo = m.face_handle(o0);
  FEAPREP_ASSERT(m.next_halfedge_handle(h1) == h0 && h1 != o0);
  m.set_next_halfedge_handle(h1, m.next_halfedge_handle(o0));
  m.set_next_halfedge_handle(m.prev_halfedge_handle(o0), h1);
  m.set_face_handle(h1, fo);
  m.set_halfedge_handle(v0, h1);
  if (!closed) adjust_outgoing(m, v0);
  m.set_halfedge_handle(v1, o1);
  if (!closed) adjust_outgoing(m, v1);
  if (fo.is_valid() && m.halfedge_handle(fo) == o0) m.set_halfedge_handle(fo, h1);
  if (fh.is_valid()) {
    m.set_halfedge_handle(fh, Mesh::InvalidHalfedgeHandle);
    m.status(fh).set_deleted(true);
  }
  m.status(m.edge_handle(h0)).set_deleted(true);
  m.status(h0).set_deleted(true);
  m.status(o0).set_deleted(true);
}

}  // namespace

void collapse_halfedge(Mesh& m, Mesh::HalfedgeHandle h, bool closed) {
  const HH h1 = m.next_halfedge_handle(h);
  const HH o1 = m.next_halfedge_handle(m.opposite_halfedge_handle(h));
  collapse_edge(m, h, closed);
  if (m.next_halfedge_handle(m.next_halfedge_handle(h1)) == h1) collapse_loop(m, m.next_halfedge_handle(h1), closed);
  if (m.next_halfedge_handle(m.next_halfedge_handle(o1)) == o1) collapse_loop(m, o1, closed);
}

}  // namespace feaprep
