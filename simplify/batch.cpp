// batch.cpp: packs the candidates into rows of equal valence (paper 5.3, positionTex and
// neighborTex): per candidate its position, its ring, its allowed-edge mask, and the error
// zones it must keep: its own zone first, then the active zones of its ring faces.
// Two parallel sweeps around a cheap serial one: (1) each candidate's ring and zone count,
// (2) serial: rows and offsets, in candidate order, (3) each candidate fills its slots.
#include <algorithm>

#include "common/error.h"
#include "common/parallel_for.h"
#include "simplify/curvature.h"
#include "simplify/pass.h"

namespace feaprep {

void gather_candidates(const Surface& s, const ErrorZones& zones, const std::vector<int>& chosen,
                       const std::vector<std::uint32_t>& allowed, int threads,
                       kernels::HostArray<Mesh::HalfedgeHandle>* ring_scratch, PassCandidates* out,
                       GatherStream* stream) {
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
  out->list.resize(count);  // every field is set below
  out->layout.rows.clear();

  // (1) rings and zone counts; the rings go to the caller's scratch at a stride of the largest
  // valence (kept across passes, and never initialised: a first pass has a quarter of a million
  // candidates, and initialising 32 handles for each, one thread writing 33 MB of fresh pages,
  // took 28 ms of that pass's 100 ms gather on the large part)
  std::vector<int> n_zones(count, 0);
  if (ring_scratch->size() < static_cast<size_t>(count) * FEAPREP_MAX_VALENCE)
    ring_scratch->resize(static_cast<size_t>(count) * FEAPREP_MAX_VALENCE);
  Mesh::HalfedgeHandle* rings = ring_scratch->data();
  const bool prefetch = prefetch_pays(m);
  parallel_for(count, threads_1, chunk, [&](long i) {
    Candidate& c = out->list[i];
    Mesh::HalfedgeHandle* h = &rings[i * FEAPREP_MAX_VALENCE];
    if (prefetch) prefetch_ring(m, chosen, i, count);
    c.v = Mesh::VertexHandle(chosen[i]);
    c.n = ring_halfedges(m, c.v, h, FEAPREP_MAX_VALENCE);
    c.open = m.is_boundary(h[c.n - 1]);
    c.allowed = allowed[chosen[i]];
    int nz = 1;
    const int nf = c.open ? c.n - 1 : c.n;
    for (int k = 0; k < nf; ++k) nz += zones.zones_on(m.face_handle(h[k]).idx());
    n_zones[i] = nz;
  });

  // (2) rows by valence, each in candidate order, one after another in the layout; offsets
  kernels::PassLayout& L = out->layout;
  std::vector<int> row_of_valence(FEAPREP_MAX_VALENCE + 1, -1);
  long ring_total = 0, zone_total = 0;
  for (long i = 0; i < count; ++i) {
    Candidate& c = out->list[i];
    if (row_of_valence[c.n] < 0) {
      row_of_valence[c.n] = static_cast<int>(L.rows.size());
      L.rows.emplace_back();
      L.rows.back().valence = c.n;
    }
    ++L.rows[row_of_valence[c.n]].count;
    ring_total += 3 * c.n;
    zone_total += n_zones[i];
  }
  int first = 0;
  for (auto& row : L.rows) {
    row.first = first;
    first += row.count;
  }
  std::vector<long> at_layout(count);  // candidate of each layout index
  {
    std::vector<int> next(L.rows.size());
    for (size_t r = 0; r < L.rows.size(); ++r) next[r] = L.rows[r].first;
    int he_total = 0;
    for (long i = 0; i < count; ++i) {
      Candidate& c = out->list[i];
      c.at = next[row_of_valence[c.n]]++;
      at_layout[c.at] = i;
      c.he_begin = he_total;
      he_total += c.n;
    }
    out->ring_he.resize(he_total);
  }
  FEAPREP_ASSERT(ring_total < (1L << 31) && zone_total < (1L << 31));
  L.resize(count, ring_total, zone_total);
  {
    int ring_at = 0, zone_at = 0;
    for (long g = 0; g < count; ++g) {
      const long i = at_layout[g];
      L.valence[g] = out->list[i].n;
      L.ring_begin[g] = ring_at;
      L.zone_begin[g] = zone_at;
      ring_at += 3 * out->list[i].n;
      zone_at += n_zones[i];
    }
    L.zone_begin[count] = zone_at;
  }

  // (3) fill: in candidate order (the mesh read in vertex order), or, streamed, in stretches of
  // layout order handed to the device one by one (each row is in candidate order)
  const int threads_3 = count >= kParallelCandidates || zone_total >= kParallelZones ? threads : 1;
  auto fill = [&](long i) {
    const Candidate& c = out->list[i];
    const long g = c.at;
    const Mesh::HalfedgeHandle* h = &rings[i * FEAPREP_MAX_VALENCE];
    std::copy(h, h + c.n, out->ring_he.data() + c.he_begin);
    const auto& p = m.point(c.v);
    for (int d = 0; d < 3; ++d) L.position[3 * g + d] = p[d];
    double* ring = &L.ring[L.ring_begin[g]];
    for (int k = 0; k < c.n; ++k) {
      const auto& q = m.point(m.to_vertex_handle(h[k]));
      for (int d = 0; d < 3; ++d) ring[3 * k + d] = q[d];
    }
    L.open[g] = c.open ? 1 : 0;
    L.allowed[g] = c.allowed;
    int z = L.zone_begin[g];
    L.zone_id[z] = zones.of_vertex[c.v.idx()];  // its own zone
    L.zone_hint[z++] = -1;
    const int nf = c.open ? c.n - 1 : c.n;
    for (int k = 0; k < nf; ++k)
      zones.for_each_on(m.face_handle(h[k]).idx(), [&](int zone) {
        L.zone_id[z] = zone;
        L.zone_hint[z++] = static_cast<std::int8_t>(k);
      });
  };
  const long stretch = stream ? stream->begin() : 0;
  if (stretch <= 0) {
    parallel_for(count, threads_3, chunk, fill);
    return;
  }
  for (long g0 = 0; g0 < count; g0 += stretch) {
    const long g1 = std::min(count, g0 + stretch);
    parallel_for(g1 - g0, threads_3, std::max(1L, chunk / 4), [&](long k) { fill(at_layout[g0 + k]); });
    stream->filled(g0, g1);
  }
}

}  // namespace feaprep
