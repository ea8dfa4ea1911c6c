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

// Candidates in a pass from which on the apply phase runs in slabs side by side. Small parts
// need it too: fandisk's first passes have 500 to 1,600 candidates, and its curved rings spend
// 5 us each in the intersection test (its first pass applied 8 -> 6 ms in two halves).
constexpr long kSplitCandidates = 200;
// Most slabs of a split apply (each has a grid pool of its own, 1 .. kMaxSlabs; pool 0 is the
// whole pass's).
constexpr int kMaxSlabs = 8;
static_assert(kMaxSlabs + 1 <= FaceGrid::kPools, "a grid pool for every slab");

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
    const double* vp = &L.position[3 * static_cast<size_t>(c.at)];
    for (int e = 0; e < r.n_edges && !done; ++e) {
      if (r.zones_ok[e] == 0) continue;
      const int j = r.slot[e];
      // an edge listed after the kernel's choice without its flip test (CandidateResult): an
      // edge that fails it is not one of the candidate's, as if it were not listed
      double dv_unused;
      if (r.zones_ok[e] == kernels::kFlipUntested && !kernels::edge_flip_ok(c.n, c.open, vp, rp, j, st->eval, &dv_unused))
        continue;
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

// Slabs a split apply cuts `n` candidates into: two for a few hundred, up to kMaxSlabs for tens
// of thousands (fixed by the count, never by the thread count, so the result is the same on any
// number of threads).
int slabs_for(long n) { return static_cast<int>(std::clamp<long>(n / 2000, 2, kMaxSlabs)); }

// Scopes for `n` stretches side by side: each with 1/n of the room left in the volume budget,
// the regions' face quotas shared out, and a grid pool of its own (1 .. n).
std::vector<ApplyScope> make_scopes(const PassState& st, int n) {
  std::vector<ApplyScope> sc;
  for (int k = 0; k < n; ++k) sc.push_back(make_scope(st, 1.0 / n, 1 + k));
  for (size_t r = 0; r < st.region_faces.size(); ++r) {
    const long q = sc[0].quota[r];
    for (int k = 0; k < n; ++k) sc[k].quota[r] = q / n + (k < q % n ? 1 : 0);
  }
  return sc;
}

// Applies `which` (candidate indices, in order) in slabs across `axis`, side by side, and returns
// the candidates left for the caller to apply alone.
//
// The cuts sit at quantiles of the candidates' positions (on the grid's lattice when there is a
// grid: its cell boundaries on more than one thread, so that no cell is written from two slabs;
// on one thread the slabs run one after the other, in cells that may be coarser, pass.h). A candidate whose ring box (with a margin)
// lies between two cuts belongs to that slab; the slabs run side by side, in any order, each
// candidate of a slab in candidate order. That is safe because a collapse reads and writes only
// its own 1-ring and the 1-ring of its destination, and queries the grid only inside its ring's
// box: two rings on either side of a cut share no vertex, face or cell. The candidates across
// one cut come next, at even cuts side by side, then at odd cuts (two bands at cuts two apart
// are separated by the cut between them). Candidates across two cuts are returned.
// Many slabs rather than two halves: the threads take them as they come, so a slow slab (a
// thread that lost its CPU for a while, a region of costly rings) holds no other thread up.
std::vector<long> apply_in_slabs(PassState* st, const SimplifyOptions& options, const PassCandidates& pc,
                                 const kernels::ZoneTable& table, const std::vector<std::uint8_t>& flat,
                                 const std::vector<std::array<Vec3, 2>>& ring_box, int axis,
                                 const std::vector<long>& which, PassResult* res) {
  std::vector<long> rest;
  if (which.empty()) return rest;
  const Mesh& m = st->s->mesh;
  const double margin = 1e4 * st->eps;  // far more than the float rounding of the grid's boxes
  // the cuts: quantiles of a regular sample of the positions, increasing, well apart
  const int k_slabs = slabs_for(static_cast<long>(which.size()));
  const size_t step = std::max<size_t>(1, which.size() / 4096);
  std::vector<double> sample;
  for (size_t i = 0; i < which.size(); i += step) sample.push_back(m.point(pc.list[which[i]].v)[axis]);
  std::sort(sample.begin(), sample.end());
  // A cut must not pass through a plane across the axis: a CAD part's planes hold thousands
  // of vertices at one coordinate, all of which a cut there would leave to a band. So a cut goes
  // between two sampled positions (on the grid, at the first cell boundary from there), at the
  // first such place with no sampled position within twice the margin.
  auto clear_of_samples = [&](double c) {
    const auto near = std::lower_bound(sample.begin(), sample.end(), c - 2 * margin);
    return near == sample.end() || *near > c + 2 * margin;
  };
  std::vector<double> cut;
  for (int k = 1; k < k_slabs; ++k) {
    size_t q = sample.size() * k / k_slabs;
    double c = NAN;
    for (int tries = 0; tries < 8 && std::isnan(c); ++tries) {
      const auto above = std::upper_bound(sample.begin() + q, sample.end(), sample[q]);
      if (above == sample.end()) break;
      double x = 0.5 * (sample[q] + *above);
      if (st->grid_ready) {
        x = st->grid.cell_boundary(axis, x);
        if (x <= sample[q]) x += st->grid.lattice();  // the boundary at or above the midpoint
      }
      if (clear_of_samples(x)) c = x;
      q = static_cast<size_t>(std::upper_bound(sample.begin(), sample.end(), x) - sample.begin());
      if (q >= sample.size()) break;
    }
    if (!std::isnan(c) && (cut.empty() || c > cut.back() + 4 * margin)) cut.push_back(c);
  }
  // each candidate: slab s (between cuts s-1 and s), band c (across cut c only), or the rest
  const int n_cuts = static_cast<int>(cut.size());
  std::vector<std::vector<long>> slab(n_cuts + 1), band(n_cuts);
  for (long i : which) {
    const double a = ring_box[i][0][axis] - margin, b = ring_box[i][1][axis] + margin;
    // cuts below a, and cuts below b: the cuts in [a, b] are those between
    const int below_a = static_cast<int>(std::lower_bound(cut.begin(), cut.end(), a) - cut.begin());
    const int below_b = static_cast<int>(std::upper_bound(cut.begin(), cut.end(), b) - cut.begin());
    if (below_b == below_a) slab[below_a].push_back(i);
    else if (below_b == below_a + 1) band[below_a].push_back(i);
    else rest.push_back(i);
  }
  // Runs the non-empty `lists` side by side, each in a scope of its own with an equal share.
  auto side_by_side = [&](const std::vector<const std::vector<long>*>& lists) {
    if (lists.empty()) return;
    std::vector<ApplyScope> sc = make_scopes(*st, static_cast<int>(lists.size()));
    parallel_for(static_cast<long>(lists.size()), st->threads, 1, [&](long k) {
      apply_candidates(st, options, pc, table, flat, *lists[k], &sc[k]);
    });
    for (const ApplyScope& k : sc) merge_scope(st, k, res);
  };
  std::vector<const std::vector<long>*> run;
  for (const auto& l : slab)
    if (!l.empty()) run.push_back(&l);
  side_by_side(run);
  for (int parity = 0; parity < 2; ++parity) {
    run.clear();
    for (int c = parity; c < n_cuts; c += 2)
      if (!band[c].empty()) run.push_back(&band[c]);
    side_by_side(run);
  }
  return rest;
}

}  // namespace

PassResult run_pass(PassState* st, const SimplifyOptions& options, kernels::Backend* backend) {
  PassResult res;
  Surface& s = *st->s;
  Mesh& m = s.mesh;

  // 1. survey, sort, independent set
  auto t0 = Clock::now();
  // The grid is rebuilt (on demand, st->query_grid) when its faces have grown (4x fewer faces:
  // edges about 2x longer) or when the copies of changed faces outnumber the live faces 4 to 1
  // (copies in cells of the lattice's size, whatever the cells' size: FaceGrid::build).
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
  survey_vertices(s, st->live, st->stuck, &st->dirty, options.collapse_boundary, st->threads, &survey, st->inside);
  const std::vector<int> chosen = greedy_independent_set(m, survey.curvature, survey.eligible, &st->blocked, st->threads);
  res.candidates = static_cast<long>(chosen.size());
  res.t_select = seconds_since(t0);

  // 2. gather rows (the zones of the ring faces from their lists: ErrorZones::move_ring keeps
  // them); the grid for the intersection tests is built when the apply step first needs it
  t0 = Clock::now();
  PassCandidates& pc = st->candidates;
  const kernels::ZoneTable& table = st->table;
  // A backend may take the candidates stretch by stretch as they are written, and start on
  // them meanwhile (Backend::begin_stream); the gather's time then includes handing them over,
  // and the kernels' time is the wait for the rest.
  struct ToBackend final : GatherStream {
    ToBackend(kernels::Backend* b, kernels::PassLayout* l, const kernels::ZoneTable& t, const kernels::EvalOptions& e)
        : backend(b), layout(l), table(t), eval(e) {}
    kernels::Backend* backend;
    kernels::PassLayout* layout;
    const kernels::ZoneTable& table;
    const kernels::EvalOptions& eval;
    long stretch = 0;
    long begin() override { return stretch = backend->begin_stream(layout, table, eval); }
    void filled(long g0, long g1) override { backend->stream_filled(g0, g1); }
  } to_backend(backend, &pc.layout, table, st->eval);
  gather_candidates(s, *st->zones, chosen, survey.allowed, st->threads, &st->ring_scratch, &pc, &to_backend);
  res.t_gather = seconds_since(t0);

  // 3. kernels
  t0 = Clock::now();
  res.streamed = to_backend.stretch > 0;
  if (res.streamed) backend->finish_stream();
  else backend->evaluate(&pc.layout, table, st->eval);
  res.on_host = !res.streamed && backend->last_on_host();
  res.t_kernels = seconds_since(t0);

  // 4. CPU tests and apply (apply_candidates). Large passes are applied in slabs of the surface
  // side by side, cut across the longest axis on grid cell boundaries (flat candidates first,
  // then the others; apply_in_slabs); candidates whose ring reaches across a cut (a thin band)
  // follow. The cuts do not depend on the thread count, so neither does the result. Each of n
  // slabs may use 1/n of the room left in the volume budget and in each region.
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
    const int axis = longest_axis(ext[0], ext[1], ext[2]);
    // Flat candidates first: they need no grid. Then, if any other needs it, the grid is built
    // (on the surface as it now is, smaller) and the others go, cut on its cells.
    std::vector<long> flat_ones, others;
    for (long i = 0; i < n_cand; ++i) (flat[i] ? flat_ones : others).push_back(i);
    band = apply_in_slabs(st, options, pc, table, flat, ring_box, axis, flat_ones, &res);
    if (!others.empty()) st->query_grid();
    const std::vector<long> more = apply_in_slabs(st, options, pc, table, flat, ring_box, axis, others, &res);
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
