// pass.cpp: one simplification pass (pass.h).
#include "common/error.h"
#include "simplify/pass.h"

#include <algorithm>
#include <chrono>
#include <cmath>

#include "simplify/criteria/link_condition.h"
#include "simplify/curvature.h"

namespace feaprep {
namespace {

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

// The new triangles of the collapse of c into u_j, as TriRefs.
void collapse_triangles(const Mesh& m, const Candidate& c, const Mesh::HalfedgeHandle* h, int j,
                        std::vector<TriRef>* out) {
  out->clear();
  const int nf = c.open ? c.n - 1 : c.n;
  const Mesh::VertexHandle d = m.to_vertex_handle(h[j]);
  for (int k = 0; k < nf; ++k) {
    if (!fp_face_survives(c.n, c.open ? 1 : 0, j, k)) continue;
    const Mesh::VertexHandle a = m.to_vertex_handle(h[k]);
    const Mesh::VertexHandle b = m.to_vertex_handle(h[k + 1 == c.n ? 0 : k + 1]);
    TriRef t;
    t.v[0] = d.idx();
    t.v[1] = a.idx();
    t.v[2] = b.idx();
    t.p[0] = m.point(d);
    t.p[1] = m.point(a);
    t.p[2] = m.point(b);
    out->push_back(t);
  }
}

// The ring of c is about to change: its vertices may be removable again.
void unstick_ring(PassState* st, const Candidate& c, const Mesh::HalfedgeHandle* h) {
  const Mesh& m = st->s->mesh;
  for (int k = 0; k < c.n; ++k) {
    const int u = m.to_vertex_handle(h[k]).idx();
    st->stuck[u] = 0;
    st->dirty[u] = 1;
  }
}

}  // namespace

PassResult run_pass(PassState* st, const SimplifyOptions& options, kernels::Backend* backend) {
  PassResult res;
  Surface& s = *st->s;
  Mesh& m = s.mesh;

  // 1. survey, sort, independent set
  auto t0 = Clock::now();
  // only live vertices are surveyed; vertices that no removal could take last time, and whose
  // ring has not changed since, would give the same answer again: they are left out (which
  // lets their neighbours be candidates)
  st->stuck.resize(m.n_vertices(), 0);
  st->live.erase(std::remove_if(st->live.begin(), st->live.end(),
                                [&](int i) { return m.status(Mesh::VertexHandle(i)).deleted(); }),
                 st->live.end());
  VertexSurvey& survey = st->survey;
  survey_vertices(s, st->live, st->stuck, &st->dirty, options.collapse_boundary, st->threads, &survey);
  const std::vector<int> chosen = greedy_independent_set(m, survey.curvature, survey.eligible, &st->blocked);
  res.candidates = static_cast<long>(chosen.size());
  res.t_select = seconds_since(t0);

  // 2. gather rows; index zones by face; grid for the intersection tests
  t0 = Clock::now();
  st->zones.index_by_face(static_cast<long>(m.n_faces()));
  PassCandidates pc;
  gather_candidates(s, st->zones, chosen, survey.allowed, st->threads, &pc);
  // The grid is rebuilt (on demand, st->query_grid) when its faces have grown (4x fewer faces:
  // edges about 2x longer) or when the copies of changed faces outnumber the live faces.
  if (!st->grid_ready || st->live_faces * 4 < st->grid.faces_at_build() ||
      st->grid.added_since_build() > 4 * st->live_faces)
    st->grid_ready = false;
  res.t_gather = seconds_since(t0);

  // 3. kernels
  t0 = Clock::now();
  std::vector<kernels::RowResult> results;
  kernels::ZoneTable table;
  table.sphere = st->zones.sphere.data();
  backend->evaluate(pc.rows, table, st->eval, &results);
  res.t_kernels = seconds_since(t0);

  // 4. CPU tests and apply, in order
  t0 = Clock::now();
  std::vector<TriRef> fresh;
  std::vector<int> zone_slot;
  Mesh::FaceHandle replaced[FEAPREP_MAX_VALENCE];
  for (const Candidate& c : pc.list) {
    if (options.target_faces > 0 && st->live_faces <= options.target_faces) {
      res.target_reached = true;
      break;
    }
    if (st->live_vertices <= 4) break;  // a tetrahedron is as simple as a closed surface gets
    const kernels::CandidateRow& row = pc.rows[c.row];
    const kernels::CandidateResult& r = results[c.row].candidate[c.index];
    const Mesh::HalfedgeHandle* h = &pc.ring_he[c.he_begin];
    const int z0 = row.zone_begin[c.index], nz = row.zone_count(c.index);
    const int* zone_ids = &row.zone_id[z0];
    const int nf = c.open ? c.n - 1 : c.n;
    for (int k = 0; k < nf; ++k) replaced[k] = m.face_handle(h[k]);

    // a flat ring re-tiles its own polygon: no intersection test needed (ring_is_flat)
    Vec3 ring_points[FEAPREP_MAX_VALENCE];
    const double* rp = &row.ring[3 * static_cast<size_t>(c.n) * c.index];
    for (int k = 0; k < c.n; ++k) ring_points[k] = Vec3(rp[3 * k], rp[3 * k + 1], rp[3 * k + 2]);
    const bool flat = ring_is_flat(m.point(c.v), ring_points, c.n, st->eps);
    int first_refusal = 0;  // 1 volume, 2 topology, 3 intersection
    bool done = false;
    for (int e = 0; e < r.n_edges && !done; ++e) {
      if (r.zones_ok[e] == 0) continue;
      const int j = r.slot[e];
      int refusal = 0;
      if (!st->volume.admits(r.dvol[e])) {
        refusal = 1;
      } else if (!collapse_topology_ok(m, h[j])) {
        refusal = 2;
      } else {
        // a region keeps at least one face
        for (int k = 0; k < nf && !refusal; ++k)
          if (!fp_face_survives(c.n, c.open ? 1 : 0, j, k) &&
              st->region_faces[m.property(s.region, replaced[k])] <= 1)
            refusal = 2;
      }
      if (!refusal && !flat) {
        collapse_triangles(m, c, h, j, &fresh);
        if (new_faces_intersect(m, st->query_grid(), fresh, replaced, nf, st->eps)) refusal = 3;
      }
      if (refusal) {
        if (!first_refusal) first_refusal = refusal;
        continue;
      }
      // zone faces: the kernel's for its choice; a lower-ranked edge is zone-tested here
      const int* slots = &results[c.row].zone_face[z0];
      if (e != r.chosen) {
        zone_slot.resize(nz);
        if (!kernels::zone_faces_for(c.n, c.open, &row.ring[3 * static_cast<size_t>(c.n) * c.index], j, nz,
                                     zone_ids, &row.zone_hint[z0], table, zone_slot.data()))
          continue;
        slots = zone_slot.data();
      }
      st->volume.add(r.dvol[e]);
      unstick_ring(st, c, h);
      apply_collapse(st, c, h, j, zone_ids, slots, nz);
      ++res.half_edge;
      done = true;
    }
    if (!done && st->general_on) {
      // Half-edge collapse stalls: before a general re-triangulation, try the ring edges the
      // kernels did not consider (they take the four sharpest), smallest |dV| first.
      struct Extra { double dv; int j; };
      Extra extra[FEAPREP_MAX_VALENCE];
      int n_extra = 0;
      const double* rp = &row.ring[3 * static_cast<size_t>(c.n) * c.index];
      const double* vp = &row.position[3 * c.index];
      for (int j = 0; j < c.n; ++j) {
        if (!((c.allowed >> j) & 1u)) continue;
        bool tried = false;
        for (int e = 0; e < r.n_edges; ++e) tried = tried || r.slot[e] == j;
        double dv = 0;
        if (!tried && kernels::edge_flip_ok(c.n, c.open, vp, rp, j, st->eval, &dv)) extra[n_extra++] = {dv, j};
      }
      std::sort(extra, extra + n_extra, [](const Extra& a, const Extra& b) {
        return std::fabs(a.dv) != std::fabs(b.dv) ? std::fabs(a.dv) < std::fabs(b.dv) : a.j < b.j;
      });
      zone_slot.resize(nz);
      for (int x = 0; x < n_extra && !done; ++x) {
        const int j = extra[x].j;
        if (!st->volume.admits(extra[x].dv) || !collapse_topology_ok(m, h[j])) continue;
        bool region_ok = true;
        for (int k = 0; k < nf && region_ok; ++k)
          if (!fp_face_survives(c.n, c.open ? 1 : 0, j, k) && st->region_faces[m.property(s.region, replaced[k])] <= 1)
            region_ok = false;
        if (!region_ok) continue;
        if (!kernels::zone_faces_for(c.n, c.open, rp, j, nz, zone_ids, &row.zone_hint[z0], table, zone_slot.data()))
          continue;
        if (!flat) {
          collapse_triangles(m, c, h, j, &fresh);
          if (new_faces_intersect(m, st->query_grid(), fresh, replaced, nf, st->eps)) continue;
        }
        st->volume.add(extra[x].dv);
        unstick_ring(st, c, h);
        apply_collapse(st, c, h, j, zone_ids, zone_slot.data(), nz);
        ++res.half_edge;
        done = true;
      }
    }
    if (done) continue;
    bool general_local_failure = false;
    if (st->general_on && !c.open && c.allowed == ((c.n >= 32) ? 0xffffffffu : (1u << c.n) - 1u)) {
      const auto tg = Clock::now();
      const GeneralOutcome g = try_general_removal(st, options, c, h, zone_ids, nz);
      res.t_general += seconds_since(tg);
      if (g == GeneralOutcome::Removed) {
        ++res.general;
        continue;
      }
      general_local_failure = g == GeneralOutcome::NoTriangulation;
    } else {
      general_local_failure = !st->general_on || c.open;
    }
    // nothing in the 1-ring allows a removal: stuck until the ring changes
    if (r.chosen < 0 && first_refusal == 0 && general_local_failure) st->stuck[c.v.idx()] = 1;
    if (r.chosen < 0 && first_refusal == 0) ++res.rejected_kernel;
    else if (first_refusal == 1) ++res.rejected_volume;
    else if (first_refusal == 2) ++res.rejected_topology;
    else if (first_refusal == 3) ++res.rejected_intersection;
    else ++res.rejected_kernel;
  }
  res.t_apply = seconds_since(t0) - res.t_general;
  return res;
}

}  // namespace feaprep
