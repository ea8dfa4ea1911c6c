// compact_state.cpp: drops the deleted slots of the working mesh between passes.
//
// A pass deletes about a quarter of the live vertices and leaves their slots in OpenMesh's
// arrays, so after a few passes most slots are dead: the survey, the independent set, the
// gather and the collapses read a mesh spread over twice or four times the memory it needs
// (on the 1.76-million-face part the survey's cost per live vertex grew from 60 to 265 ns).
// Compacting gives every live element a new index in the same order and keeps the half-edge
// structure as it is (each vertex keeps its outgoing half-edge, each edge its two half-edges
// in their order), so every ring starts where it did and every order by index is the same:
// the simplification gives the same result, element for element, with or without it.
#include <vector>

#include "common/error.h"
#include "common/parallel_for.h"
#include "simplify/pass.h"

namespace feaprep {
namespace {

// New index of every slot (-1: deleted), in slot order, from the slots' statuses (OpenMesh keeps
// them in one array per element type); returns the number of live slots.
int number_live(const std::vector<OpenMesh::Attributes::StatusInfo>& status, std::vector<int>* map) {
  const long n = static_cast<long>(status.size());
  map->resize(n);
  int next = 0;
  for (long i = 0; i < n; ++i) (*map)[i] = status[i].deleted() ? -1 : next++;
  return next;
}

// Moves v[i] to v[map[i]] for every live slot, in place: map[i] <= i, and slots are visited in
// increasing order, so a slot is read before anything is written over it.
template <class T>
void move_to(std::vector<T>* v, const std::vector<int>& map, long n_new) {
  const long n = std::min(static_cast<long>(v->size()), static_cast<long>(map.size()));
  for (long i = 0; i < n; ++i)
    if (map[i] >= 0) (*v)[map[i]] = (*v)[i];
  v->resize(n_new);
}

}  // namespace

void compact_in_order(Surface* s, std::vector<int>* vertex_map, std::vector<int>* face_map, int threads) {
  Mesh& m = s->mesh;
  // The moves below copy the items and the properties named here: the points, the statuses
  // and the Surface's. A mesh with any other property would lose it. (Each element type also
  // has OpenMesh's per-element traits data, empty in MeshTraits: the fourth vertex and face
  // property, the second edge and half-edge one.)
  FEAPREP_ASSERT(m.n_vprops() == 4 && m.n_fprops() == 4 && m.n_eprops() == 2 && m.n_hprops() == 2);
  std::vector<int>& vmap = *vertex_map;
  std::vector<int>& fmap = *face_map;
  std::vector<int> emap;
  // Vertices, edges and faces are separate arrays: each step below does the three side by side
  // (their loops write nothing that another reads).
  int nv = 0, ne = 0, nf = 0;
  parallel_for(3, threads, 1, [&](long k) {
    if (k == 0) nv = number_live(m.property(m.vertex_status_pph()).data_vector(), &vmap);
    if (k == 1) ne = number_live(m.property(m.edge_status_pph()).data_vector(), &emap);
    if (k == 2) nf = number_live(m.property(m.face_status_pph()).data_vector(), &fmap);
  });
  // half-edge 2e + k of edge e becomes 2 emap[e] + k
  auto he = [&](Mesh::HalfedgeHandle h) {
    FEAPREP_ASSERT(h.is_valid() && emap[h.idx() >> 1] >= 0);
    return Mesh::HalfedgeHandle(2 * emap[h.idx() >> 1] + (h.idx() & 1));
  };
  const OpenMesh::Attributes::StatusInfo live_status;

  // 1. Items and properties move to their new slots, each array in increasing slot order (see
  // move_to). Handles inside the items are renamed as they move, except each half-edge's
  // next: renaming it sets the prev of its target, which may be a slot not yet moved (step 2).
  parallel_for(3, threads, 1, [&](long k) {
    if (k == 0) {  // edges
      for (int i = 0; i < static_cast<int>(emap.size()); ++i) {
        if (emap[i] < 0) continue;
        const Mesh::EdgeHandle from(i), to(emap[i]);
        m.edge(to) = m.edge(from);
        m.status(to) = live_status;
        for (int side = 0; side < 2; ++side) {
          const Mesh::HalfedgeHandle h(2 * emap[i] + side);
          const Mesh::VertexHandle v = m.to_vertex_handle(h);
          FEAPREP_ASSERT(vmap[v.idx()] >= 0);
          m.set_vertex_handle(h, Mesh::VertexHandle(vmap[v.idx()]));
          const Mesh::FaceHandle f = m.face_handle(h);
          if (f.is_valid()) {
            FEAPREP_ASSERT(fmap[f.idx()] >= 0);
            m.set_face_handle(h, Mesh::FaceHandle(fmap[f.idx()]));
          }
          m.status(h) = live_status;
        }
      }
    }
    if (k == 1) {  // vertices
      for (int i = 0; i < static_cast<int>(vmap.size()); ++i) {
        if (vmap[i] < 0) continue;
        const Mesh::VertexHandle from(i), to(vmap[i]);
        const Mesh::HalfedgeHandle out = m.halfedge_handle(from);
        m.set_halfedge_handle(to, out.is_valid() ? he(out) : Mesh::HalfedgeHandle());
        m.point(to) = m.point(from);
        m.property(s->original_vertex, to) = m.property(s->original_vertex, from);
        m.status(to) = live_status;
      }
    }
    if (k == 2) {  // faces
      for (int i = 0; i < static_cast<int>(fmap.size()); ++i) {
        if (fmap[i] < 0) continue;
        const Mesh::FaceHandle from(i), to(fmap[i]);
        const Mesh::HalfedgeHandle first = m.halfedge_handle(from);
        m.set_halfedge_handle(to, he(first));
        m.property(s->original_face, to) = m.property(s->original_face, from);
        m.property(s->region, to) = m.property(s->region, from);
        m.status(to) = live_status;
      }
    }
  });
  m.resize(nv, ne, nf);  // drops the slots past the live ones
  // 2. Each half-edge's next, renamed; that sets its target's prev too, and every half-edge is
  // the next of exactly one other, so every prev is set once, to its new name. In parts side by
  // side: a part reads and writes the next of its own half-edges only.
  parallel_for(2L * ne, threads, 65536, [&](long i) {
    const Mesh::HalfedgeHandle h(static_cast<int>(i));
    m.set_next_halfedge_handle(h, he(m.next_halfedge_handle(h)));
  });
}

void compact_pass_state(PassState* st) {
  std::vector<int> vmap, fmap;
  compact_in_order(st->s, &vmap, &fmap, st->threads);
  const long nv = static_cast<long>(st->s->mesh.n_vertices());
  // per vertex, and per zone its face; each array on its own, side by side
  std::vector<int>& zone_face = st->zones->face;
  const long nf = static_cast<long>(st->s->mesh.n_faces());
  // the faces' list heads cover every old slot first (a face made after them has no zones)
  if (st->zones->first.size() < fmap.size()) {
    st->zones->first.resize(fmap.size(), -1);
    st->zones->count.resize(fmap.size(), 0);
  }
  parallel_for(9, st->threads, 1, [&](long k) {
    switch (k) {
      case 0: move_to(&st->zones->of_vertex, vmap, nv); break;
      case 1: move_to(&st->stuck, vmap, nv); break;
      case 2: move_to(&st->dirty, vmap, nv); break;
      case 3: move_to(&st->survey.curvature, vmap, nv); break;
      case 4: move_to(&st->survey.allowed, vmap, nv); break;
      // (the zones' lists run through the zones, whose ids stay: only their heads move)
      case 6: move_to(&st->zones->first, fmap, nf); break;
      case 7: move_to(&st->zones->count, fmap, nf); break;
      case 5:
        st->blocked.assign(nv, 0);  // all 0 between passes
        st->live.resize(nv);
        for (int i = 0; i < nv; ++i) st->live[i] = i;
        break;
      default:
        for (int& f : zone_face)
          if (f >= 0) {
            FEAPREP_ASSERT(fmap[f] >= 0);  // zones sit on live faces
            f = fmap[f];
          }
    }
  });
  // the grid's copies name faces by index
  if (st->grid_ready) st->grid.rename(fmap, vmap, static_cast<int>(st->s->mesh.n_faces()), st->threads);
}

}  // namespace feaprep
