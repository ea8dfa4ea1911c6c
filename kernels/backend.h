// backend.h: where the per-candidate kernels run. The CPU reference backend runs the
// functions of collapse_math.h over the rows with OpenMP; the OpenCL backend (a later issue)
// runs the same functions as OpenCL C. Every backend must give the same results.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "kernels/layout.h"

namespace feaprep::kernels {

class Backend {
 public:
  virtual ~Backend() = default;
  // Evaluates every candidate of every row: edge choice, flip and volume, zone tests.
  virtual void evaluate(const std::vector<CandidateRow>& rows, const ZoneTable& zones,
                        const EvalOptions& options, std::vector<RowResult>* results) = 0;
  virtual std::string name() const = 0;
  virtual int threads_used() const = 0;
};

// threads: 0 = all hardware threads.
std::unique_ptr<Backend> make_cpu_backend(int threads);

// The full evaluation of one candidate, shared by the backends' host-side fallbacks and by
// the tests: n = valence, ring = 3n doubles, zone_id / zone_hint as in CandidateRow;
// zone_face receives the new face slot of each zone for the chosen edge.
CandidateResult evaluate_candidate(int n, bool open, std::uint32_t allowed, const double* v,
                                   const double* ring, int n_zones, const int* zone_id,
                                   const std::int8_t* zone_hint, const ZoneTable& zones,
                                   const EvalOptions& options, int* zone_face);

// One edge outside the kernels' four: the flip test, and when it passes the volume variation
// (*dvol). Used once half-edge collapse stalls, to try every ring edge before a general
// re-triangulation.
bool edge_flip_ok(int n, bool open, const double* v, const double* ring, int dest_slot,
                  const EvalOptions& options, double* dvol);

// Zone slots for a given destination slot (used when the CPU falls back to a lower-ranked
// edge). Returns false when some zone would be lost.
bool zone_faces_for(int n, bool open, const double* ring, int dest_slot, int n_zones, const int* zone_id,
                    const std::int8_t* zone_hint, const ZoneTable& zones, int* zone_face);

}  // namespace feaprep::kernels
