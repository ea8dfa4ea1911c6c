// batch.cpp: packs the candidates into rows of equal valence (paper 5.3, positionTex and
// neighborTex): per candidate its position, its ring, its allowed-edge mask, and the error
// zones it must keep: its own zone first, then the active zones of its ring faces.
// Two parallel sweeps around a cheap serial one: (1) each candidate's ring and zone count,
// (2) serial: rows and offsets, in candidate order, (3) each candidate fills its slots.
#include <algorithm>

#include "common/parallel_for.h"
#include "simplify/curvature.h"
#include "simplify/pass.h"

namespace feaprep {

void gather_candidates(const Surface& s, const ErrorZones& zones, const std::vector<int>& chosen,
                       const std::vector<std::uint32_t>& allowed, int threads,
                       std::vector<Mesh::HalfedgeHandle>* ring_scratch, PassCandidates* out) {
  const Mesh& m = s.mesh;
  const long count = static_cast<long>(chosen.size());
  // small chunks: late passes have few candidates with thousands of zones each
  const long chunk = std::max(1L, count / (16L * std::max(1, threads)));
  // Threads only where there is work for them: a thread costs tens of microseconds to start,
  // as much as gathering a few thousand small candidates (fandisk's passes gathered 4x slower
  // on 2 threads than on 1). Step (1) walks the rings (work per candidate), step (3) copies the
  // zones (work per zone).
  constexpr long kParallelCandidates = 4096, kParallelZones = 65536;
  const int threads_1 = count >= kParallelCandidates ? threads : 1;
  out->list.assign(count, Candidate());
  out->rows.clear();

  // (1) rings and zone counts; the rings go to the caller's scratch at a stride of the largest
  // valence (kept across passes: a first pass has a quarter of a million candidates, and
  // allocating and initialising 32 handles for each costs more than the rest of this step)
  std::vector<int> n_zones(count, 0);
  if (ring_scratch->size() < static_cast<size_t>(count) * FEAPREP_MAX_VALENCE)
    ring_scratch->resize(static_cast<size_t>(count) * FEAPREP_MAX_VALENCE);
  Mesh::HalfedgeHandle* rings = ring_scratch->data();
  parallel_for(count, threads_1, chunk, [&](long i) {
    Candidate& c = out->list[i];
    Mesh::HalfedgeHandle* h = &rings[i * FEAPREP_MAX_VALENCE];
    prefetch_ring(m, chosen, i, count);
    c.v = Mesh::VertexHandle(chosen[i]);
    c.n = ring_halfedges(m, c.v, h, FEAPREP_MAX_VALENCE);
    c.open = m.is_boundary(h[c.n - 1]);
    c.allowed = allowed[chosen[i]];
    int nz = 1;
    const int nf = c.open ? c.n - 1 : c.n;
    for (int k = 0; k < nf; ++k) {
      const int* first = nullptr;
      nz += zones.zones_on(m.face_handle(h[k]).idx(), &first);
    }
    n_zones[i] = nz;
  });

  // (2) rows by valence, in candidate order; offsets
  std::vector<int> row_of_valence(FEAPREP_MAX_VALENCE + 1, -1);
  std::vector<int> zone_at(count);
  out->ring_he.resize(0);
  int he_total = 0;
  for (long i = 0; i < count; ++i) {
    Candidate& c = out->list[i];
    if (row_of_valence[c.n] < 0) {
      row_of_valence[c.n] = static_cast<int>(out->rows.size());
      out->rows.emplace_back();
      out->rows.back().valence = c.n;
      out->rows.back().zone_begin.push_back(0);
    }
    c.row = row_of_valence[c.n];
    kernels::CandidateRow& row = out->rows[c.row];
    c.index = row.size();
    c.he_begin = he_total;
    he_total += c.n;
    row.candidate.push_back(static_cast<int>(i));
    zone_at[i] = row.zone_begin.back();
    row.zone_begin.push_back(zone_at[i] + n_zones[i]);
  }
  out->ring_he.resize(he_total);
  for (auto& row : out->rows) {
    const size_t k = row.candidate.size();
    row.position.resize(3 * k);
    row.ring.resize(3 * k * row.valence);
    row.open.resize(k);
    row.allowed.resize(k);
    row.zone_id.resize(row.zone_begin.back());
    row.zone_hint.resize(row.zone_begin.back());
  }

  // (3) fill
  long zone_total = 0;
  for (const auto& row : out->rows) zone_total += static_cast<long>(row.zone_id.size());
  const int threads_3 = count >= kParallelCandidates || zone_total >= kParallelZones ? threads : 1;
  parallel_for(count, threads_3, chunk, [&](long i) {
    const Candidate& c = out->list[i];
    kernels::CandidateRow& row = out->rows[c.row];
    const Mesh::HalfedgeHandle* h = &rings[i * FEAPREP_MAX_VALENCE];
    std::copy(h, h + c.n, out->ring_he.begin() + c.he_begin);
    const auto& p = m.point(c.v);
    for (int d = 0; d < 3; ++d) row.position[3 * c.index + d] = p[d];
    double* ring = &row.ring[3 * static_cast<size_t>(c.n) * c.index];
    for (int k = 0; k < c.n; ++k) {
      const auto& q = m.point(m.to_vertex_handle(h[k]));
      for (int d = 0; d < 3; ++d) ring[3 * k + d] = q[d];
    }
    row.open[c.index] = c.open ? 1 : 0;
    row.allowed[c.index] = c.allowed;
    int z = zone_at[i];
    row.zone_id[z] = c.v.idx();  // its own zone (error_zones.h: zone = vertex idx as built)
    row.zone_hint[z++] = -1;
    const int nf = c.open ? c.n - 1 : c.n;
    for (int k = 0; k < nf; ++k) {
      const int* first = nullptr;
      const int cnt = zones.zones_on(m.face_handle(h[k]).idx(), &first);
      for (int t = 0; t < cnt; ++t) {
        row.zone_id[z] = first[t];
        row.zone_hint[z++] = static_cast<std::int8_t>(k);
      }
    }
  });
}

}  // namespace feaprep
