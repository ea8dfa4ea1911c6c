// batch.cpp: packs the candidates into rows of equal valence (paper 5.3, positionTex and
// neighborTex): per candidate its position, its ring, its allowed-edge mask, and the error
// zones it must keep: its own zone first, then the active zones of its ring faces.
#include "simplify/curvature.h"
#include "simplify/pass.h"

namespace feaprep {

void gather_candidates(const Surface& s, const ErrorZones& zones, const std::vector<int>& chosen,
                       const std::vector<std::uint32_t>& allowed, PassCandidates* out) {
  const Mesh& m = s.mesh;
  out->list.clear();
  out->ring_he.clear();
  out->rows.clear();
  std::vector<int> row_of_valence(FEAPREP_MAX_VALENCE + 1, -1);
  Mesh::HalfedgeHandle h[FEAPREP_MAX_VALENCE];
  for (int vi : chosen) {
    Candidate c;
    c.v = Mesh::VertexHandle(vi);
    c.n = ring_halfedges(m, c.v, h, FEAPREP_MAX_VALENCE);
    c.open = m.is_boundary(h[c.n - 1]);
    c.allowed = allowed[vi];
    c.he_begin = static_cast<int>(out->ring_he.size());
    out->ring_he.insert(out->ring_he.end(), h, h + c.n);
    if (row_of_valence[c.n] < 0) {
      row_of_valence[c.n] = static_cast<int>(out->rows.size());
      out->rows.emplace_back();
      out->rows.back().valence = c.n;
      out->rows.back().zone_begin.push_back(0);
    }
    c.row = row_of_valence[c.n];
    kernels::CandidateRow& row = out->rows[c.row];
    c.index = row.size();
    row.candidate.push_back(static_cast<int>(out->list.size()));
    const auto& p = m.point(c.v);
    row.position.insert(row.position.end(), {p[0], p[1], p[2]});
    for (int k = 0; k < c.n; ++k) {
      const auto& q = m.point(m.to_vertex_handle(h[k]));
      row.ring.insert(row.ring.end(), {q[0], q[1], q[2]});
    }
    row.open.push_back(c.open ? 1 : 0);
    row.allowed.push_back(c.allowed);
    // zones: own, then those assigned to the ring faces
    auto push_zone = [&](int z) {
      const auto& ctr = zones.center[z];
      row.zones.insert(row.zones.end(), {ctr[0], ctr[1], ctr[2], zones.radius[z]});
      row.zone_id.push_back(z);
    };
    push_zone(m.property(s.original_vertex, c.v));
    const int nf = c.open ? c.n - 1 : c.n;
    for (int k = 0; k < nf; ++k) {
      const int* first = nullptr;
      const int cnt = zones.zones_on(m.face_handle(h[k]).idx(), &first);
      for (int i = 0; i < cnt; ++i) push_zone(first[i]);
    }
    row.zone_begin.push_back(static_cast<int>(row.zone_id.size()));
    out->list.push_back(c);
  }
}

}  // namespace feaprep
