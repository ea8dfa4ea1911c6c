// curvature.h: the per-pass vertex survey: discrete curvature (to sort candidates flattest
// first, paper 4.1) and whether a vertex may be removed at all (valence, surface boundary,
// region boundary). Both come from one walk around each vertex's 1-ring.
#pragma once

#include <cstdint>
#include <vector>

#include "simplify/axis_range.h"
#include "simplify/mesh.h"

namespace feaprep {

// Outgoing half-edges of v in counter-clockwise order, h_k: v -> u_k, with face(h_k) the ring
// face f_k = (v, u_k, u_{k+1}). For a boundary vertex h_0's opposite is a boundary half-edge
// and the last one, v -> u_{n-1}, has no face. Returns the valence, or -1 when it exceeds max.
int ring_halfedges(const Mesh& m, Mesh::VertexHandle v, Mesh::HalfedgeHandle* out, int max);

// A walk around every vertex of a list waits on the mesh's memory at every half-edge: called
// at position t, this fetches the first half-edges and a point of the vertices 4 and 8 places
// ahead, so that their walks find them in the cache (select on bracket_200k, 1 thread: -10%).
// It reads order[t+4] and order[t+8] only below end (another thread may own the rest).
void prefetch_ring(const Mesh& m, const std::vector<int>& order, long t, long end);
// Whether prefetch_ring pays on m: a mesh of fewer vertices (some 100 bytes each of points,
// half-edges and faces) stays in the caches, where the prefetches' address arithmetic is all
// they add (fandisk: 1.8 of 208 million instructions).
inline bool prefetch_pays(const Mesh& m) { return m.n_vertices() >= 65536; }

struct VertexSurvey {
  std::vector<double> curvature;      // per vertex idx (written for surveyed vertices only)
  std::vector<std::uint32_t> allowed; // per vertex idx: bit k = collapse into u_k allowed; 0 = locked
  std::vector<int> eligible;          // the surveyed vertices with allowed != 0, ascending
};

// Surveys the given live vertices (ascending idx) whose ring changed since their last survey
// (dirty; cleared here): the survey of a vertex depends on its 1-ring only, so the others keep
// their values. eligible: the live vertices with allowed != 0 that are not stuck.
// Curvature of v: sum over its ring edges of (1 - cos theta_e), theta_e the angle between the
// normals of the edge's two faces: 0 on a plane, about 1 per right-angle edge. A vertex is
// locked (allowed = 0) when of valence < 3 or > FEAPREP_MAX_VALENCE, on a surface boundary
// without collapse_boundary (with it, it may move only along the boundary), at a meeting of
// more than two regions or of a surface boundary and a region boundary. On a boundary between
// two regions it may only collapse along that boundary.
// With `inside` bounded, a vertex whose ring does not lie strictly inside it is locked too (a
// part of the surface simplified on its own, simplify/parts.cpp).
void survey_vertices(const Surface& s, const std::vector<int>& vertices, const std::vector<std::uint8_t>& stuck,
                     std::vector<std::uint8_t>* dirty, bool collapse_boundary, int threads, VertexSurvey* out,
                     const AxisRange& inside = {});

}  // namespace feaprep
