// pass.cpp: one simplification pass (pass.h).
#include "simplify/pass.h"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>

#include "common/error.h"
#include "common/parallel_for.h"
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

// Starts fetching what the apply step reads of candidate g: its results, ring and zones.
void prefetch_candidate(const kernels::PassLayout& L, long g) {
  const long e = FEAPREP_EDGES_TRIED * g;
  __builtin_prefetch(&L.n_edges[g]);
  __builtin_prefetch(&L.chosen[g]);
  __builtin_prefetch(&L.slot[e]);
  __builtin_prefetch(&L.dvol[e]);
  __builtin_prefetch(&L.zones_ok[e]);
  __builtin_prefetch(&L.ring[L.ring_begin[g]]);
  __builtin_prefetch(&L.zone_id[L.zone_begin[g]]);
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

// Candidates in a pass from which on the apply phase runs as two halves side by side. Small
// parts need it too: fandisk's first passes have 500 to 1,600 candidates, and its curved rings
// spend 5 us each in the intersection test (its first pass applied 8 -> 6 ms with halves).
constexpr long kSplitCandidates = 200;

// A scope with `share` of the room left in the volume budget and in every region.
ApplyScope make_scope(const PassState& st, double share, int pool) {
  ApplyScope sc;
  sc.lo = -share * (st.volume.budget + st.volume.change);
  sc.hi = share * (st.volume.budget - st.volume.change);
  sc.quota.resize(st.region_faces.size());
  for (size_t r = 0; r < st.region_faces.size(); ++r) sc.quota[r] = std::max(0L, st.region_faces[r] - 1);
  sc.deleted.assign(st.region_faces.size(), 0);
  sc.pool = pool;
  return sc;
}

// Books a finished scope into the pass state and the pass result.
void merge_scope(PassState* st, const ApplyScope& sc, PassResult* res) {
  st->volume.add(sc.delta);
  for (size_t r = 0; r < st->region_faces.size(); ++r) st->region_faces[r] -= sc.deleted[r];
  st->live_faces -= sc.faces_removed;
  st->live_vertices -= sc.vertices_removed;
  res->half_edge += sc.res.half_edge;
  res->general += sc.res.general;
  res->rejected_kernel += sc.res.rejected_kernel;
  res->rejected_volume += sc.res.rejected_volume;
  res->rejected_topology += sc.res.rejected_topology;
  res->rejected_intersection += sc.res.rejected_intersection;
  res->t_general += sc.res.t_general;
  res->target_reached = res->target_reached || sc.res.target_reached;
}

// The CPU tests and the apply step (paper 5.6) for the candidates `which` (indices into
// pc.list, in order), booked in `scope`. Two calls may run side by side when the rings of their
// candidates lie on different sides of a grid cell boundary: a collapse reads and writes only
// its own 1-ring and the 1-ring of its destination, and queries the grid only inside its ring's
// box (run_pass, step 4).
void apply_candidates(PassState* st, const SimplifyOptions& options, const PassCandidates& pc,
                      const kernels::ZoneTable& table, const std::vector<std::uint8_t>& flat,
                      const std::vector<long>& which, ApplyScope* scope) {
  Surface& s = *st->s;
  Mesh& m = s.mesh;
  PassResult& res = scope->res;
  std::vector<TriRef> fresh;
  std::vector<int> zone_slot;
  Mesh::FaceHandle replaced[FEAPREP_MAX_VALENCE];
  const kernels::PassLayout& L = pc.layout;
  for (size_t w = 0; w < which.size(); ++w) {
    const long ci = which[w];
    const Candidate& c = pc.list[ci];
    // A candidate's results and data sit in the layout's arrays, one cache line or more in
    // each, in row order, not in this order: fetch them for a candidate a few ahead.
    if (w + 4 < which.size()) prefetch_candidate(L, pc.list[which[w + 4]].at);
    if (options.target_faces > 0 && st->live_faces - scope->faces_removed <= options.target_faces) {
      res.target_reached = true;
      break;
    }
    // a tetrahedron is as simple as a closed surface gets
    if (st->live_vertices - scope->vertices_removed <= 4) break;
    const kernels::CandidateResult r = L.result(c.at);
    const Mesh::HalfedgeHandle* h = &pc.ring_he[c.he_begin];
    const int z0 = L.zone_begin[c.at], nz = L.zone_count(c.at);
    const int* zone_ids = &L.zone_id[z0];
    const double* rp = &L.ring[L.ring_begin[c.at]];
    const int nf = c.open ? c.n - 1 : c.n;
    for (int k = 0; k < nf; ++k) replaced[k] = m.face_handle(h[k]);

    // a flat ring re-tiles its own polygon: no intersection test needed (ring_is_flat)
    const bool is_flat = flat[ci] != 0;
    int first_refusal = 0;  // 1 volume, 2 topology, 3 intersection
    bool done = false;
    for (int e = 0; e < r.n_edges && !done; ++e) {
      if (r.zones_ok[e] == 0) continue;
      const int j = r.slot[e];
      int refusal = 0;
      if (!scope->admits(r.dvol[e])) {
        refusal = 1;
      } else if (!collapse_topology_ok(m, h[j])) {
        refusal = 2;
      } else {
        // a region keeps at least one face
        for (int k = 0; k < nf && !refusal; ++k)
          if (!fp_face_survives(c.n, c.open ? 1 : 0, j, k) &&
              scope->quota[m.property(s.region, replaced[k])] < 1)
            refusal = 2;
      }
      if (!refusal && !is_flat) {
        collapse_triangles(m, c, h, j, &fresh);
        if (new_faces_intersect(m, st->query_grid(), fresh, c.v, st->eps)) refusal = 3;
      }
      if (refusal) {
        if (!first_refusal) first_refusal = refusal;
        continue;
      }
      // zone faces: the kernel's for its choice; a lower-ranked edge is zone-tested here
      const int* slots = &L.zone_face[z0];
      if (e != r.chosen) {
        zone_slot.resize(nz);
        if (!kernels::zone_faces_for(c.n, c.open, rp, j, nz, zone_ids, &L.zone_hint[z0], table, zone_slot.data()))
          continue;
        slots = zone_slot.data();
      }
      scope->delta += r.dvol[e];
      unstick_ring(st, c, h);
      apply_collapse(st, scope, c, h, j, zone_ids, slots, nz);
      ++res.half_edge;
      done = true;
    }
    if (!done && st->general_on) {
      // Half-edge collapse stalls: before a general re-triangulation, try the ring edges the
      // kernels did not consider (they take the four sharpest), smallest |dV| first.
      struct Extra { double dv; int j; };
      Extra extra[FEAPREP_MAX_VALENCE];
      int n_extra = 0;
      const double* vp = &L.position[3 * static_cast<size_t>(c.at)];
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
        if (!scope->admits(extra[x].dv) || !collapse_topology_ok(m, h[j])) continue;
        bool region_ok = true;
        for (int k = 0; k < nf && region_ok; ++k)
          if (!fp_face_survives(c.n, c.open ? 1 : 0, j, k) && scope->quota[m.property(s.region, replaced[k])] < 1)
            region_ok = false;
        if (!region_ok) continue;
        if (!kernels::zone_faces_for(c.n, c.open, rp, j, nz, zone_ids, &L.zone_hint[z0], table, zone_slot.data()))
          continue;
        if (!is_flat) {
          collapse_triangles(m, c, h, j, &fresh);
          if (new_faces_intersect(m, st->query_grid(), fresh, c.v, st->eps)) continue;
        }
        scope->delta += extra[x].dv;
        unstick_ring(st, c, h);
        apply_collapse(st, scope, c, h, j, zone_ids, zone_slot.data(), nz);
        ++res.half_edge;
        done = true;
      }
    }
    if (done) continue;
    bool general_local_failure = false;
    if (st->general_on && !c.open && c.allowed == ((c.n >= 32) ? 0xffffffffu : (1u << c.n) - 1u)) {
      const auto tg = Clock::now();
      const GeneralOutcome g = try_general_removal(st, scope, options, c, h, zone_ids, nz);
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
}

}  // namespace

PassResult run_pass(PassState* st, const SimplifyOptions& options, kernels::Backend* backend) {
  PassResult res;
  Surface& s = *st->s;
  Mesh& m = s.mesh;

  // 1. survey, sort, independent set
  auto t0 = Clock::now();
  // The grid is rebuilt (on demand, st->query_grid) when its faces have grown (4x fewer faces:
  // edges about 2x longer) or when the copies of changed faces outnumber the live faces.
  if (!st->grid_ready || st->live_faces * 4 < st->grid.faces_at_build() ||
      st->grid.added_since_build() > 4 * st->live_faces)
    st->grid_ready = false;
  // A mesh with mostly dead slots is compacted (SimplifyOptions::compact_below).
  if (st->live_vertices < options.compact_below * static_cast<double>(m.n_vertices())) {
    compact_pass_state(st);
    res.compacted = true;
    res.t_compact = seconds_since(t0);
  }
  // only live vertices are surveyed; vertices that no removal could take last time, and whose
  // ring has not changed since, would give the same answer again: they are left out (which
  // lets their neighbours be candidates)
  st->stuck.resize(m.n_vertices(), 0);
  st->live.erase(std::remove_if(st->live.begin(), st->live.end(),
                                [&](int i) { return m.status(Mesh::VertexHandle(i)).deleted(); }),
                 st->live.end());
  VertexSurvey& survey = st->survey;
  survey_vertices(s, st->live, st->stuck, &st->dirty, options.collapse_boundary, st->threads, &survey);
  const std::vector<int> chosen = greedy_independent_set(m, survey.curvature, survey.eligible, &st->blocked, st->threads);
  res.candidates = static_cast<long>(chosen.size());
  res.t_select = seconds_since(t0);

  // 2. gather rows; index zones by face; grid for the intersection tests
  t0 = Clock::now();
  if (static_cast<long>(chosen.size()) * 64 < static_cast<long>(m.n_faces())) {
    // few candidates: index only the faces whose zones they carry, their rings
    std::vector<int> ring_faces;
    ring_faces.reserve(8 * chosen.size());
    for (int v : chosen)
      for (auto f : m.vf_range(Mesh::VertexHandle(v))) ring_faces.push_back(f.idx());
    st->zones.index_faces(ring_faces, static_cast<long>(m.n_faces()), st->threads);
  } else {
    st->zones.index_by_face(static_cast<long>(m.n_faces()), st->threads);
  }
  PassCandidates& pc = st->candidates;
  gather_candidates(s, st->zones, chosen, survey.allowed, st->threads, &st->ring_scratch, &pc);
  res.t_gather = seconds_since(t0);

  // 3. kernels
  t0 = Clock::now();
  const kernels::ZoneTable& table = st->table;
  backend->evaluate(&pc.layout, table, st->eval);
  res.t_kernels = seconds_since(t0);

  // 4. CPU tests and apply (apply_candidates). Large passes are applied as two halves of the
  // surface side by side, split across the longest axis on a grid cell boundary (flat
  // candidates first, then the others); candidates whose ring reaches across the split (a thin
  // band) follow, alone. The split does not depend on the thread count, so neither does the
  // result. Each half may use half of the room left in the volume budget and in each region.
  t0 = Clock::now();
  const long n_cand = static_cast<long>(pc.list.size());
  std::vector<std::uint8_t> flat(n_cand, 0);
  std::vector<std::array<Vec3, 2>> ring_box(n_cand);
  parallel_for(n_cand, st->threads, 1024, [&](long i) {
    const Candidate& c = pc.list[i];
    Vec3 ring_points[FEAPREP_MAX_VALENCE];
    const double* rp = &pc.layout.ring[pc.layout.ring_begin[c.at]];
    const Vec3 v = m.point(c.v);
    ring_box[i] = {v, v};
    for (int k = 0; k < c.n; ++k) {
      ring_points[k] = Vec3(rp[3 * k], rp[3 * k + 1], rp[3 * k + 2]);
      ring_box[i][0].minimize(ring_points[k]);
      ring_box[i][1].maximize(ring_points[k]);
    }
    flat[i] = ring_is_flat(v, ring_points, c.n, st->eps);
  });
  std::vector<long> band;
  if (!st->general_on && options.target_faces == 0 && n_cand >= kSplitCandidates) {
    Vec3 lo(INFINITY, INFINITY, INFINITY), hi(-INFINITY, -INFINITY, -INFINITY);
    for (const auto& b : ring_box) {
      lo.minimize(b[0]);
      hi.maximize(b[1]);
    }
    const Vec3 ext = hi - lo;
    const int axis = ext[0] >= ext[1] && ext[0] >= ext[2] ? 0 : (ext[1] >= ext[2] ? 1 : 2);
    const double margin = 1e4 * st->eps;  // far more than the float rounding of the grid's boxes
    // Applies `which` as two halves side by side, cut at their median along the axis (on a
    // cell boundary of the grid, when there is one); returns the candidates that straddle.
    auto run_halves = [&](const std::vector<long>& which) {
      std::vector<long> straddle;
      if (which.empty()) return straddle;
      std::vector<double> coord(which.size());
      for (size_t i = 0; i < which.size(); ++i) coord[i] = m.point(pc.list[which[i]].v)[axis];
      std::nth_element(coord.begin(), coord.begin() + coord.size() / 2, coord.end());
      double cut = coord[coord.size() / 2];
      if (st->grid_ready) cut = st->grid.cell_boundary(axis, cut);
      std::vector<long> side[2];
      for (long i : which) {
        if (ring_box[i][1][axis] < cut - margin) side[0].push_back(i);
        else if (ring_box[i][0][axis] > cut + margin) side[1].push_back(i);
        else straddle.push_back(i);
      }
      ApplyScope half[2] = {make_scope(*st, 0.5, 1), make_scope(*st, 0.5, 2)};
      for (size_t r = 0; r < half[0].quota.size(); ++r) {
        half[1].quota[r] = half[0].quota[r] - half[0].quota[r] / 2;
        half[0].quota[r] = half[0].quota[r] / 2;
      }
      parallel_for(2, st->threads, 1, [&](long k) {
        apply_candidates(st, options, pc, table, flat, side[k], &half[k]);
      });
      for (const ApplyScope& k : half) merge_scope(st, k, &res);
      return straddle;
    };
    // Flat candidates first: they need no grid. Then, if any other needs it, the grid is built
    // (on the surface as it now is, smaller) and the others go, cut on its cells.
    std::vector<long> flat_ones, others;
    for (long i = 0; i < n_cand; ++i) (flat[i] ? flat_ones : others).push_back(i);
    band = run_halves(flat_ones);
    if (!others.empty()) st->query_grid();
    const std::vector<long> more = run_halves(others);
    band.insert(band.end(), more.begin(), more.end());
    std::sort(band.begin(), band.end());  // candidate order
  } else {
    band.resize(n_cand);
    for (long i = 0; i < n_cand; ++i) band[i] = i;
  }
  ApplyScope whole = make_scope(*st, 1.0, 0);
  apply_candidates(st, options, pc, table, flat, band, &whole);
  merge_scope(st, whole, &res);
  res.t_apply = seconds_since(t0) - res.t_general;
  return res;
}

}  // namespace feaprep
