// cpu_backend.cpp: the CPU reference backend. The loops here are the host-side twins of the
// __kernel wrappers: load a candidate into private arrays, call collapse_math.h, store.
#include <algorithm>
#include <stdexcept>
#include <utility>

#include "common/parallel_for.h"
#include "kernels/backend.h"

namespace feaprep::kernels {
namespace {

void load_ring(int n, const double* ring, real3* out) {
  for (int k = 0; k < n; ++k) out[k] = v_make(ring[3 * k], ring[3 * k + 1], ring[3 * k + 2]);
}

bool all_zones_hit(int n, int open, const real3* ring, int j, int n_zones, const int* zone_id,
                   const std::int8_t* zone_hint, const ZoneTable& zones, int* zone_face) {
  fp_tri tri[FEAPREP_MAX_VALENCE];
  fp_new_tris(n, open, ring, j, tri);
  for (int z = 0; z < n_zones; ++z) {
    // the zone table is far larger than the caches and a candidate's zones lie all over it:
    // fetch a few zones ahead
    if (z + 8 < n_zones) __builtin_prefetch(zones.sphere + 4 * static_cast<size_t>(zone_id[z + 8]));
    const double* s = zones.sphere + 4 * static_cast<size_t>(zone_id[z]);
    int k = fp_zone_face_tris(n, open, tri, j, v_make(s[0], s[1], s[2]), s[3], zone_hint[z]);
    if (zone_face) zone_face[z] = k;
    if (k < 0) return false;
  }
  return true;
}

}  // namespace

CandidateResult evaluate_candidate(int n, bool open_ring, std::uint32_t allowed, const double* vp,
                                   const double* ring_in, int n_zones, const int* zone_id,
                                   const std::int8_t* zone_hint, const ZoneTable& zones,
                                   const EvalOptions& options, int* zone_face) {
  real3 ring[FEAPREP_MAX_VALENCE];
  load_ring(n, ring_in, ring);
  const int open = open_ring ? 1 : 0;
  real3 v = v_make(vp[0], vp[1], vp[2]);

  // 1, 2. master values and the sharpest allowed edges (paper 5.4), from the ring's face
  // normals; their volume variations, ranked by |dV|
  real3 nrm[FEAPREP_MAX_VALENCE];
  int slots[FEAPREP_EDGES_TRIED], order[FEAPREP_EDGES_TRIED];
  real dvol[FEAPREP_EDGES_TRIED];
  const int count = fp_edges_by_volume(n, open, v, ring, allowed, nrm, slots, dvol, order);

  // 3. in that order, the flip test and the zone tests (paper 5.5); the first edge that passes
  // both wins. The edges that pass the flip test come in the same order as when only they are
  // ranked (the OpenCL kernels), and those after the winner are listed untested.
  CandidateResult r;
  for (int m = 0; m < count; ++m) {
    const int j = slots[order[m]];
    if (r.chosen < 0 && !fp_edge_flip_ok_nrm(n, open, ring, nrm, j, options.cos_max_flip, options.min_area_ratio))
      continue;
    const int e = r.n_edges++;
    r.slot[e] = j;
    r.dvol[e] = dvol[order[m]];
    if (r.chosen >= 0) {
      r.zones_ok[e] = kFlipUntested;  // the CPU tests it only if it needs this fallback
      continue;
    }
    const bool ok = all_zones_hit(n, open, ring, j, n_zones, zone_id, zone_hint, zones, zone_face);
    r.zones_ok[e] = ok ? 1 : 0;
    if (ok) r.chosen = e;
  }
  if (r.chosen < 0 && zone_face)
    for (int z = 0; z < n_zones; ++z) zone_face[z] = -1;
  return r;
}

CandidateResult confirm_in_double(int n, bool open_ring, std::uint32_t allowed, const double* vp, const double* ring_in,
                                  int n_zones, const int* zone_id, const std::int8_t* zone_hint,
                                  const ZoneTable& zones, const EvalOptions& options,
                                  const CandidateResult& device, int* zone_face) {
  real3 ring[FEAPREP_MAX_VALENCE];
  load_ring(n, ring_in, ring);
  const int open = open_ring ? 1 : 0;
  const real3 v = v_make(vp[0], vp[1], vp[2]);
  real3 nrm[FEAPREP_MAX_VALENCE];
  fp_ring_normals(n, open, v, ring, nrm);
  // the ranked edges, in the device's order, that pass the flip test in double
  CandidateResult r;
  bool chosen_holds = false;
  for (int m = 0; m < device.n_edges && m < FEAPREP_EDGES_TRIED; ++m) {
    const int j = device.slot[m];
    if (j < 0 || j >= n || !((allowed >> j) & 1u)) continue;
    if (!fp_edge_flip_ok_nrm(n, open, ring, nrm, j, options.cos_max_flip, options.min_area_ratio)) continue;
    const int e = r.n_edges++;
    r.slot[e] = j;
    r.dvol[e] = fp_edge_volume_nrm(n, open, v, ring, nrm, j);
    // (it has passed the flip test now, in double)
    r.zones_ok[e] = device.zones_ok[m] == kFlipUntested ? kZonesUntested : device.zones_ok[m];
    if (m == device.chosen) {
      r.chosen = e;
      chosen_holds = true;
    }
  }
  // the chosen edge: every zone within its radius of the new face the device gave it
  if (chosen_holds) {
    fp_tri tri[FEAPREP_MAX_VALENCE];
    const int j = r.slot[r.chosen], nf = fp_ring_faces(n, open);
    fp_new_tris(n, open, ring, j, tri);
    for (int z = 0; z < n_zones && chosen_holds; ++z) {
      const int k = zone_face[z];
      const double* s = zones.sphere + 4 * static_cast<size_t>(zone_id[z]);
      chosen_holds = k >= 0 && k < nf && fp_face_survives(n, open, j, k) &&
                     fp_point_tri_dist2(v_make(s[0], s[1], s[2]), &tri[k]) <= s[3] * s[3];
    }
  }
  if (device.chosen >= 0 && !chosen_holds)  // float was wrong here: decide in double
    return evaluate_candidate(n, open_ring, allowed, vp, ring_in, n_zones, zone_id, zone_hint, zones, options,
                              zone_face);
  if (r.chosen < 0)
    for (int z = 0; z < n_zones; ++z) zone_face[z] = -1;
  return r;
}

bool edge_flip_ok(int n, bool open_ring, const double* vp, const double* ring_in, int dest_slot,
                  const EvalOptions& options, double* dvol) {
  real3 ring[FEAPREP_MAX_VALENCE];
  load_ring(n, ring_in, ring);
  const real3 v = v_make(vp[0], vp[1], vp[2]);
  const int open = open_ring ? 1 : 0;
  real3 nrm[FEAPREP_MAX_VALENCE];
  fp_ring_normals(n, open, v, ring, nrm);
  if (!fp_edge_flip_ok_nrm(n, open, ring, nrm, dest_slot, options.cos_max_flip, options.min_area_ratio)) return false;
  *dvol = fp_edge_volume_nrm(n, open, v, ring, nrm, dest_slot);
  return true;
}

bool zone_faces_for(int n, bool open, const double* ring_in, int dest_slot, int n_zones, const int* zone_id,
                    const std::int8_t* zone_hint, const ZoneTable& zones, int* zone_face) {
  real3 ring[FEAPREP_MAX_VALENCE];
  load_ring(n, ring_in, ring);
  return all_zones_hit(n, open ? 1 : 0, ring, dest_slot, n_zones, zone_id, zone_hint, zones, zone_face);
}

namespace {

class CpuBackend final : public Backend {
 public:
  explicit CpuBackend(int threads) : threads_(resolve_threads(threads)) {}

  void evaluate(PassLayout* layout, const ZoneTable& zones, const EvalOptions& options) override {
    PassLayout& L = *layout;
    // one loop over the candidates of all rows, in small chunks: a late pass has few
    // candidates, each with thousands of zones, and the threads must share them
    const long count = L.candidates();
    const long chunk = std::max(1L, count / (16L * threads_));
    // Each candidate is independent (independent set) and writes only its own results, so
    // they do not depend on the thread count.
    parallel_for(count, threads_, chunk, [&](long g) {
      // a candidate's own zone (its first) sits at its vertex id, far from the last one's in
      // the zone table (candidates come flattest first): fetch it a few candidates ahead
      if (g + 4 < count) __builtin_prefetch(zones.sphere + 4 * static_cast<size_t>(L.zone_id[L.zone_begin[g + 4]]));
      const int z0 = L.zone_begin[g];
      L.set_result(g, evaluate_candidate(L.valence[g], L.open[g] != 0, L.allowed[g], &L.position[3 * g],
                                         &L.ring[L.ring_begin[g]], L.zone_count(g), &L.zone_id[z0],
                                         &L.zone_hint[z0], zones, options, &L.zone_face[z0]));
    });
  }
  std::string name() const override { return "cpu"; }
  int threads_used() const override { return threads_; }
  std::unique_ptr<Backend> single_threaded() const override { return std::make_unique<CpuBackend>(1); }

 private:
  int threads_;
};

}  // namespace

void check_request(const BackendRequest& req) {
  if (req.kind != "cpu" && req.kind != "opencl" && req.kind != "auto")
    throw std::invalid_argument("backend '" + req.kind + "': expected cpu, opencl or auto");
  if (req.precision != "auto" && req.precision != "double" && req.precision != "float")
    throw std::invalid_argument("precision '" + req.precision + "': expected auto, double or float");
}

std::unique_ptr<Backend> make_cpu_backend(int threads) {
  return std::make_unique<CpuBackend>(threads);
}

}  // namespace feaprep::kernels
