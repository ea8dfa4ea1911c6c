// pass.h: one simplification pass (paper 4.1, figure 1):
//   survey (curvature, locks) -> sort flattest first -> greedy independent set
//   -> gather rows of equal valence -> backend kernels -> CPU tests and apply, in order.
// The independent set makes the kernel results of different candidates independent; the
// CPU part runs in the sorted order, so the result does not depend on the thread count.
#pragma once

#include <vector>

#include "common/cache_line.h"
#include "kernels/backend.h"
#include "simplify/criteria/self_intersection.h"
#include "simplify/criteria/volume_budget.h"
#include "simplify/axis_range.h"
#include "simplify/curvature.h"
#include "simplify/error_zones.h"
#include "simplify/mesh.h"
#include "simplify/simplify.h"

namespace feaprep {

struct PassResult {
  long candidates = 0;
  long half_edge = 0, general = 0;
  long rejected_kernel = 0, rejected_volume = 0, rejected_topology = 0, rejected_intersection = 0;
  double t_select = 0, t_gather = 0, t_kernels = 0, t_apply = 0, t_general = 0;
  bool compacted = false;  // the mesh was compacted at the start (its time is in t_select)
  bool streamed = false;   // the backend took the candidates stretch by stretch (begin_stream)
  bool on_host = false;    // a device backend left this pass to the CPU (Backend::last_on_host)
  double t_compact = 0;
  bool target_reached = false;
  long removed() const { return half_edge + general; }
};

// A candidate of this pass: vertex, valence, ring half-edges (h_k: v -> u_k) and where its
// data sits in the pass layout.
struct Candidate {
  Mesh::VertexHandle v;
  int n = 0;
  bool open = false;
  std::uint32_t allowed = 0;
  int he_begin = 0;  // into PassCandidates::ring_he
  int at = -1;       // its index in the pass layout (kernels::PassLayout)
};
struct PassCandidates {
  std::vector<Candidate> list;  // in processing order (flattest first)
  kernels::HostArray<Mesh::HalfedgeHandle> ring_he;  // (left unset as allocated, like the layout)
  kernels::PassLayout layout;   // their rows for the kernels, and the kernels' results
};

// What lives across passes.
struct PassState {
  Surface* s = nullptr;
  ErrorZones* zones = nullptr;     // the run's zones, and faces -> zones (shared by the parts of a split run)
  // A part of the surface on its own (parts.cpp): the stretch its candidates' rings must lie
  // in, and the faces its grid keeps (per face: it reaches into the part's stretch; null =
  // every face).
  AxisRange inside;
  const std::uint8_t* grid_faces = nullptr;
  kernels::ZoneTable table;  // zones.sphere for the backend, set once per run
  // The grid of faces for the intersection tests; built on demand (see query_grid), so that a
  // pass whose candidates are all flat never builds it, and one that starts with the flat ones
  // (curvature order) builds it after they are applied.
  FaceGrid grid;
  bool grid_ready = false;
  VolumeBudget volume;
  std::vector<long> region_faces;  // live faces per region (a region never loses its last)
  kernels::EvalOptions eval;
  double eps = 0;                  // self-intersection tolerance (model units)
  long live_faces = 0, live_vertices = 0;
  bool general_on = false;         // general removal enabled for this pass
  bool closed = false;             // the surface has no boundary (it keeps none: collapse_halfedge)
  std::vector<std::uint8_t> stuck; // per vertex: no removal possible until its ring changes
  std::vector<std::uint8_t> dirty; // per vertex: ring changed since its last survey
  std::vector<int> live;           // idx of the live vertices, ascending
  std::vector<std::uint8_t> blocked;  // scratch for the independent set
  VertexSurvey survey;             // scratch for the survey
  kernels::HostArray<Mesh::HalfedgeHandle> ring_scratch;  // scratch for gather_candidates
  // the pass's candidates, kept so that their layout's storage is reused (a first pass on a
  // large part fills some 100 MB)
  PassCandidates candidates;
  int threads = 1;

  // The grid, built now if it is not (it then reflects the surface as it is at this moment).
  // Never called while two scopes run side by side (run_pass builds it before). On one thread
  // (a part side by side with others, or a run on one thread) no two scopes ever run side by
  // side, so its cells may be coarser than the lattice the slabs are cut on (FaceGrid::build).
  FaceGrid& query_grid() {
    if (!grid_ready) {
      grid.build(s->mesh, 2 * live_faces + 4096, threads, grid_faces, threads == 1 ? kCoarsenAlone : 1);
      grid_ready = true;
    }
    return grid;
  }
  // (2 until the grid tracked its faces' copies: 3 walked more faces per query than it saved
  // on cells while stale copies filled them; since, 3 took fandisk x 0.987 of 2's time on one
  // thread and x 0.962 on two, 4 x 1.03 of 3's)
  static constexpr int kCoarsenAlone = 3;
};

// The books of one stretch of the apply phase: the whole pass, or one of the slabs of the
// surface that are applied side by side (pass.cpp, step 4). A scope admits a removal only
// within its own share of the volume budget and of each region's faces, and keeps its own
// counts and grid pool; run_pass merges them when the stretch is done.
// Scopes are written side by side, at every collapse: each on cache lines of its own
// (common/cache_line.h), its region counts too.
struct alignas(kCacheLine) ApplyScope {
  double lo = 0, hi = 0, delta = 0;  // volume change of this scope: lo <= delta <= hi
  std::vector<long, CacheLineAllocator<long>> quota;    // per region: faces this scope may still delete
  std::vector<long, CacheLineAllocator<long>> deleted;  // per region: faces it deleted
  long faces_removed = 0, vertices_removed = 0;
  int pool = 0;                      // grid pool of this scope
  std::vector<int> zone_to;          // scratch: the new face of each zone of a removal
  PassResult res;
  bool admits(double dv) const { return delta + dv >= lo && delta + dv <= hi; }
};

PassResult run_pass(PassState* st, const SimplifyOptions& options, kernels::Backend* backend);

// simplify.cpp: adds a pass's counts and times to the summary, and its line to the pass log
// (part: the part it ran on, parts.cpp; -1 the whole surface). The pass counters are the caller's.
void book_pass(const PassResult& r, long faces_after, int part, SimplifySummary* sum);

// --- pieces of a pass, each in its own file ---


// independent_set.cpp: greedy independent set over vertices sorted by (curvature, idx) among
// those with allowed != 0; no two chosen vertices are 1-ring neighbours. Returned in that
// order. Large sets are built as two halves side by side (the result does not depend on
// `threads`). eligible: vertex idx in ascending order; blocked: scratch per vertex idx, all 0
// on entry and on return.
std::vector<int> greedy_independent_set(const Mesh& m, const std::vector<double>& curvature,
                                        std::vector<int> eligible, std::vector<std::uint8_t>* blocked,
                                        int threads);

// batch.cpp: rings and zones of the chosen vertices, packed into rows of equal valence.
// ring_scratch: kept by the caller across passes (grown as needed, never shrunk).
// A device may start on the first candidates while the host fills the rest (issue 6): when
// `stream` is given, gather calls stream->begin() once the layout is sized and its offsets are
// written; a length L > 0 in return has the layout filled in stretches of L candidates (layout
// indices [g0, g1), in increasing order, covering all), each handed to stream->filled(g0, g1)
// as soon as it is written. The layout's contents are the same either way.
struct GatherStream {
  virtual ~GatherStream() = default;
  virtual long begin() = 0;
  virtual void filled(long g0, long g1) = 0;
};
void gather_candidates(const Surface& s, const ErrorZones& zones, const std::vector<int>& chosen,
                       const std::vector<std::uint32_t>& allowed, int threads,
                       kernels::HostArray<Mesh::HalfedgeHandle>* ring_scratch, PassCandidates* out,
                       GatherStream* stream = nullptr);

// apply_collapse.cpp: collapse v into u_j; reassign its zones to the faces given by
// zone_slot (ring slots); register the changed faces in the grid.
void apply_collapse(PassState* st, ApplyScope* scope, const Candidate& c, const Mesh::HalfedgeHandle* h,
                    int j, const int* zone_ids, const int* zone_slot, int n_zones);

// compact_state.cpp: compacts the mesh (compact_in_order) and renames what the state keeps per
// vertex and per face, the grid's copies included.
void compact_pass_state(PassState* st);

// general_removal.cpp: remove v (closed ring) by a re-triangulation of its hole chosen by
// dynamic programming, under the zone, flip, topology, volume and intersection tests.
// NoTriangulation: nothing in the 1-ring allows it (no valid triangulation, a zone lost);
// Refused: a global test said no (volume budget, self-intersection).
enum class GeneralOutcome { Removed, NoTriangulation, Refused };
GeneralOutcome try_general_removal(PassState* st, ApplyScope* scope, const SimplifyOptions& options,
                                   const Candidate& c, const Mesh::HalfedgeHandle* h, const int* zone_ids,
                                   int n_zones);

}  // namespace feaprep
