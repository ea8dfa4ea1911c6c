// batch_test: the pass layout that gather_candidates fills (simplify/batch.cpp,
// kernels/layout.h), checked field by field against the mesh it was gathered from, and the CPU
// backend's results on it against evaluate_candidate called candidate by candidate; and the
// same layout when the gather hands it over in stretches (a device streaming it, issue 6).
#include <gtest/gtest.h>

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <numeric>

#include "kernels/collapse_math.h"
#include "simplify/mesh_io.h"
#include "simplify/pass.h"
#include "simplify/validate.h"
#include "support/test_meshes.h"

namespace feaprep {
namespace {

bool page_aligned(const void* p) { return reinterpret_cast<std::uintptr_t>(p) % 4096 == 0; }

// A pass to gather: a bumpy box, zones on it, candidates.
struct GatherCase {
  Surface s;
  ErrorZones zones;
  std::vector<int> chosen;
  std::vector<std::uint32_t> allowed;
};
// zones: one per vertex, every `every`-th one active on a face of its vertex; candidates: a
// greedy independent set, every edge allowed
void make_case(int every, GatherCase* c) {
  // a name of this process's own: CTest runs the tests of this file side by side
  const std::string path = (std::filesystem::temp_directory_path() /
                            ("feaprep_batch_box_" + std::to_string(::getpid()) + ".off")).string();
  // bumps give the rings several valences, so the layout has several rows
  test::wavy_box(10, 8, 6, 12, [](double x, double y) { return 0.05 * std::sin(3 * x) * std::cos(2 * y); })
      .write_off(path);
  build_surface(read_soup(path), &c->s);
  std::filesystem::remove(path);
  const Mesh& m = c->s.mesh;
  c->zones.init(c->s, std::vector<double>(m.n_vertices(), 0.2), 1);
  for (auto v : m.vertices())
    if (v.idx() % every == 0) c->zones.face[v.idx()] = m.face_handle(m.halfedge_handle(v)).idx();
  c->zones.index_faces(static_cast<long>(m.n_faces()));
  std::vector<double> curvature(m.n_vertices(), 0.0);
  std::vector<int> eligible(m.n_vertices());
  std::iota(eligible.begin(), eligible.end(), 0);
  std::vector<std::uint8_t> blocked;
  c->chosen = greedy_independent_set(m, curvature, eligible, &blocked, 1);
  c->allowed.assign(m.n_vertices(), 0xffffffffu);
}

TEST(Batch, GatherLaysOutEveryCandidateOnceRowByRowWithItsRingAndZones) {
  GatherCase gc;
  make_case(3, &gc);
  const Surface& s = gc.s;
  const Mesh& m = s.mesh;
  const ErrorZones& zones = gc.zones;
  const std::vector<int>& chosen = gc.chosen;
  const std::vector<std::uint32_t>& allowed = gc.allowed;
  ASSERT_GT(chosen.size(), 100u);

  for (int threads : {1, 2}) {
    kernels::HostArray<Mesh::HalfedgeHandle> scratch;
    PassCandidates pc;
    gather_candidates(s, zones, chosen, allowed, threads, &scratch, &pc);
    const kernels::PassLayout& L = pc.layout;
    ASSERT_EQ(L.candidates(), static_cast<long>(chosen.size()));
    ASSERT_GT(L.rows.size(), 1u);
    // rows: one valence each, one after another, covering every candidate
    int next = 0;
    for (const auto& row : L.rows) {
      EXPECT_EQ(row.first, next);
      for (int g = row.first; g < row.first + row.count; ++g) EXPECT_EQ(L.valence[g], row.valence);
      next += row.count;
    }
    EXPECT_EQ(next, L.candidates());
    // every candidate at one place; its data there is the mesh's
    std::vector<int> seen(L.candidates(), 0);
    long ring_total = 0;
    for (size_t i = 0; i < pc.list.size(); ++i) {
      const Candidate& c = pc.list[i];
      ASSERT_GE(c.at, 0);
      ASSERT_LT(c.at, L.candidates());
      ++seen[c.at];
      EXPECT_EQ(c.v.idx(), chosen[i]);
      EXPECT_EQ(L.valence[c.at], c.n);
      for (int d = 0; d < 3; ++d) EXPECT_EQ(L.position[3 * c.at + d], m.point(c.v)[d]);
      const Mesh::HalfedgeHandle* h = &pc.ring_he[c.he_begin];
      for (int k = 0; k < c.n; ++k)
        for (int d = 0; d < 3; ++d)
          EXPECT_EQ(L.ring[L.ring_begin[c.at] + 3 * k + d], m.point(m.to_vertex_handle(h[k]))[d]);
      ring_total += 3 * c.n;
      // zones: its own first, then the active zones of its ring faces, with their ring slots
      const int z0 = L.zone_begin[c.at];
      EXPECT_EQ(L.zone_id[z0], c.v.idx());
      EXPECT_EQ(L.zone_hint[z0], -1);
      int z = z0 + 1;
      for (int k = 0; k < c.n; ++k) {
        const int f = m.face_handle(h[k]).idx();
        for (auto v : m.vertices())
          if (v.idx() % 3 == 0 && zones.face[v.idx()] == f) {
            ASSERT_LT(z, L.zone_begin[c.at + 1]);
            EXPECT_EQ(L.zone_id[z], v.idx());
            EXPECT_EQ(L.zone_hint[z], k);
            ++z;
          }
      }
      EXPECT_EQ(z, L.zone_begin[c.at + 1]);
    }
    for (int x : seen) EXPECT_EQ(x, 1);
    EXPECT_EQ(static_cast<long>(L.ring.size()), ring_total);
    EXPECT_EQ(L.zone_begin[L.candidates()], L.zones());
    // the arrays a device may use in place are page-aligned
    EXPECT_TRUE(page_aligned(L.ring.data()));
    EXPECT_TRUE(page_aligned(L.zone_id.data()));
    EXPECT_TRUE(page_aligned(L.zone_face.data()));

    // the CPU backend's results are evaluate_candidate's, candidate by candidate
    auto backend = kernels::make_cpu_backend(threads);
    kernels::ZoneTable table{zones.sphere.data(), static_cast<long>(zones.face.size())};
    kernels::EvalOptions options;
    backend->evaluate(&pc.layout, table, options);
    long chosen_count = 0;
    for (long g = 0; g < L.candidates(); ++g) {
      const int z0 = L.zone_begin[g], nz = L.zone_count(g);
      std::vector<int> zone_face(nz);
      const kernels::CandidateResult want = kernels::evaluate_candidate(
          L.valence[g], L.open[g] != 0, L.allowed[g], &L.position[3 * g], &L.ring[L.ring_begin[g]], nz,
          &L.zone_id[z0], &L.zone_hint[z0], table, options, zone_face.data());
      const kernels::CandidateResult got = L.result(g);
      ASSERT_EQ(got.n_edges, want.n_edges);
      ASSERT_EQ(got.chosen, want.chosen);
      for (int e = 0; e < want.n_edges; ++e) {
        EXPECT_EQ(got.slot[e], want.slot[e]);
        EXPECT_EQ(got.dvol[e], want.dvol[e]);
        EXPECT_EQ(got.zones_ok[e], want.zones_ok[e]);
      }
      if (want.chosen >= 0) {
        ++chosen_count;
        for (int z = 0; z < nz; ++z) EXPECT_EQ(L.zone_face[z0 + z], zone_face[z]);
      }
    }
    EXPECT_GT(chosen_count, 0);
  }
}

// The CPU backend lists the edges after its choice without their flip test
// (kernels::kFlipUntested); the OpenCL kernels list only those that pass it, as the flip test
// ranked every edge before (candidates.cl, rank_candidate). Each candidate of a gathered pass,
// under a flip tolerance tight enough that many edges fail it: the same edges up to the choice,
// and after it the untested ones that pass the flip test are the OpenCL form's, in its order.
TEST(Batch, TheEdgesListedUntestedAreThoseThatPassTheFlipTestInOrder) {
  GatherCase gc;
  make_case(3, &gc);
  kernels::HostArray<Mesh::HalfedgeHandle> scratch;
  PassCandidates pc;
  gather_candidates(gc.s, gc.zones, gc.chosen, gc.allowed, 1, &scratch, &pc);
  const kernels::PassLayout& L = pc.layout;
  kernels::ZoneTable table{gc.zones.sphere.data(), static_cast<long>(gc.zones.face.size())};
  kernels::EvalOptions options;
  options.cos_max_flip = std::cos(4 * M_PI / 180);  // many bumps turn a face by more
  long untested = 0, dropped = 0;
  for (long g = 0; g < L.candidates(); ++g) {
    const int n = L.valence[g], open = L.open[g], z0 = L.zone_begin[g], nz = L.zone_count(g);
    const double* vp = &L.position[3 * g];
    const double* rp = &L.ring[L.ring_begin[g]];
    std::vector<int> zone_face(nz);
    const kernels::CandidateResult lazy = kernels::evaluate_candidate(
        n, open != 0, L.allowed[g], vp, rp, nz, &L.zone_id[z0], &L.zone_hint[z0], table, options, zone_face.data());
    // the OpenCL form: the edges that pass the flip test, ranked by |dV|
    real3 v = v_make(vp[0], vp[1], vp[2]), ring[FEAPREP_MAX_VALENCE], nrm[FEAPREP_MAX_VALENCE];
    for (int k = 0; k < n; ++k) ring[k] = v_make(rp[3 * k], rp[3 * k + 1], rp[3 * k + 2]);
    fp_ring_normals(n, open, v, ring, nrm);
    real master[FEAPREP_MAX_VALENCE];
    fp_master_values_nrm(n, open, nrm, master);
    int slots[FEAPREP_EDGES_TRIED], flip[FEAPREP_EDGES_TRIED], order[FEAPREP_EDGES_TRIED];
    real dvol[FEAPREP_EDGES_TRIED];
    const int count = fp_pick_edges(n, master, L.allowed[g], slots);
    for (int e = 0; e < count; ++e) {
      dvol[e] = fp_edge_volume_nrm(n, open, v, ring, nrm, slots[e]);
      flip[e] = fp_edge_flip_ok_nrm(n, open, ring, nrm, slots[e], options.cos_max_flip, options.min_area_ratio);
    }
    const int ranked = fp_rank_edges(count, dvol, flip, order);
    // the lazy list with its untested edges flip-tested, as the apply step does (pass.cpp)
    std::vector<int> got;
    for (int e = 0; e < lazy.n_edges; ++e) {
      if (lazy.zones_ok[e] == kernels::kFlipUntested) {
        ASSERT_GT(e, lazy.chosen) << "candidate " << g;
        ASSERT_GE(lazy.chosen, 0) << "candidate " << g;
        ++untested;
        double dv = 0;
        if (!kernels::edge_flip_ok(n, open != 0, vp, rp, lazy.slot[e], options, &dv)) {
          ++dropped;
          continue;
        }
        EXPECT_EQ(dv, lazy.dvol[e]);
      }
      got.push_back(lazy.slot[e]);
    }
    std::vector<int> want;
    for (int m = 0; m < ranked; ++m) want.push_back(slots[order[m]]);
    EXPECT_EQ(got, want) << "candidate " << g;
  }
  EXPECT_GT(untested, 100);
  EXPECT_GT(dropped, 10);  // the tolerance made some untested edges fail
}

// A recording stream: asks for stretches of `length` and, at each handover, checks that the
// stretch is written (against a reference gather) and that the next one is not yet.
struct Recorder final : GatherStream {
  long length = 0;
  const kernels::PassLayout* layout = nullptr;
  const kernels::PassLayout* reference = nullptr;
  std::vector<std::pair<long, long>> stretches;
  long begin() override { return length; }
  void filled(long g0, long g1) override {
    stretches.emplace_back(g0, g1);
    for (long g = g0; g < g1; ++g)
      for (int d = 0; d < 3; ++d) EXPECT_EQ(layout->position[3 * g + d], reference->position[3 * g + d]) << g;
    if (g1 < layout->candidates()) {
      EXPECT_TRUE(std::isnan(layout->position[3 * g1])) << "the stretch at " << g1 << " written early";
    }
  }
};

TEST(Batch, AStreamedGatherHandsOverEachStretchOnceWrittenAndLaysOutTheSame) {
  GatherCase gc;
  make_case(2, &gc);
  const Surface& s = gc.s;
  const ErrorZones& zones = gc.zones;
  const std::vector<int>& chosen = gc.chosen;
  const std::vector<std::uint32_t>& allowed = gc.allowed;
  const long count = static_cast<long>(chosen.size());
  ASSERT_GT(count, 100);

  kernels::HostArray<Mesh::HalfedgeHandle> scratch;
  PassCandidates ref;
  gather_candidates(s, zones, chosen, allowed, 1, &scratch, &ref);
  const kernels::PassLayout& R = ref.layout;
  for (int threads : {1, 2}) {
    for (long length : {37L, 0L}) {
      PassCandidates pc;
      gather_candidates(s, zones, chosen, allowed, threads, &scratch, &pc);  // sizes the arrays
      kernels::PassLayout& L = pc.layout;
      std::fill(L.position.data(), L.position.data() + L.position.size(), NAN);  // not yet written
      Recorder rec;
      rec.length = length;
      rec.layout = &L;
      rec.reference = &R;
      gather_candidates(s, zones, chosen, allowed, threads, &scratch, &pc, &rec);
      // stretches of `length`, in order, covering every candidate once; none when 0 is asked
      if (length == 0) {
        EXPECT_TRUE(rec.stretches.empty());
      } else {
        ASSERT_EQ(static_cast<long>(rec.stretches.size()), (count + length - 1) / length);
        long next = 0;
        for (const auto& [g0, g1] : rec.stretches) {
          EXPECT_EQ(g0, next);
          EXPECT_EQ(g1, std::min(count, g0 + length));
          next = g1;
        }
        EXPECT_EQ(next, count);
      }
      // the same layout as the plain gather's, field by field
      ASSERT_EQ(L.candidates(), R.candidates());
      ASSERT_EQ(L.zones(), R.zones());
      ASSERT_EQ(L.ring.size(), R.ring.size());
      for (long g = 0; g < count; ++g) {
        EXPECT_EQ(L.valence[g], R.valence[g]);
        EXPECT_EQ(L.ring_begin[g], R.ring_begin[g]);
        EXPECT_EQ(L.zone_begin[g], R.zone_begin[g]);
        EXPECT_EQ(L.open[g], R.open[g]);
        EXPECT_EQ(L.allowed[g], R.allowed[g]);
        for (int d = 0; d < 3; ++d) EXPECT_EQ(L.position[3 * g + d], R.position[3 * g + d]);
      }
      for (size_t k = 0; k < R.ring.size(); ++k) EXPECT_EQ(L.ring[k], R.ring[k]);
      for (long z = 0; z < R.zones(); ++z) {
        EXPECT_EQ(L.zone_id[z], R.zone_id[z]);
        EXPECT_EQ(L.zone_hint[z], R.zone_hint[z]);
      }
      for (long i = 0; i < count; ++i) {
        EXPECT_EQ(pc.list[i].at, ref.list[i].at);
        for (int k = 0; k < pc.list[i].n; ++k)
          EXPECT_EQ(pc.ring_he[pc.list[i].he_begin + k], ref.ring_he[ref.list[i].he_begin + k]);
      }
    }
  }
}

TEST(Batch, ResultRoundTripsThroughTheLayoutsArrays) {
  kernels::PassLayout L;
  L.resize(3, 27, 5);
  kernels::CandidateResult r;
  r.n_edges = 3;
  r.chosen = 1;
  for (int m = 0; m < FEAPREP_EDGES_TRIED; ++m) {
    r.slot[m] = 7 - m;
    r.dvol[m] = -0.25 * m;
    r.zones_ok[m] = static_cast<std::uint8_t>(m % 3);
  }
  L.set_result(2, r);
  L.set_result(0, kernels::CandidateResult{});
  const kernels::CandidateResult back = L.result(2);
  EXPECT_EQ(back.n_edges, 3);
  EXPECT_EQ(back.chosen, 1);
  EXPECT_EQ(back.dest(), 6);
  for (int m = 0; m < FEAPREP_EDGES_TRIED; ++m) {
    EXPECT_EQ(back.slot[m], 7 - m);
    EXPECT_EQ(back.dvol[m], -0.25 * m);
    EXPECT_EQ(back.zones_ok[m], m % 3);
  }
  EXPECT_EQ(L.result(0).chosen, -1);
  // growing keeps the alignment; an empty array is still a valid pointer (a device may wrap it)
  L.resize(1000, 100000, 0);
  EXPECT_TRUE(page_aligned(L.ring.data()));
  EXPECT_NE(L.zone_id.data(), nullptr);
}

}  // namespace
}  // namespace feaprep
