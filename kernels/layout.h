// layout.h: the candidates of one pass, packed for the kernels as in the paper (section 5.3):
// rows of candidates of equal valence, positions in one flat array (positionTex) and their
// 1-rings in another (neighborTex), so every work-item of a row loops the same number of
// times. Plain flat arrays of doubles: OpenCL 3-vectors take four slots, so no host struct
// mirrors them (STYLE.md). Filled by simplify/batch.cpp, read by every backend.
#pragma once

#include <cstdint>
#include <vector>

#include "kernels/collapse_math.h"

namespace feaprep::kernels {

// One row: all candidates of one valence.
struct CandidateRow {
  int valence = 0;
  std::vector<int> candidate;          // per candidate: its index in the pass's candidate list
  std::vector<double> position;        // 3 per candidate: v (positionTex)
  std::vector<double> ring;            // 3 * valence per candidate: u_0..u_{n-1} (neighborTex)
  std::vector<std::uint8_t> open;      // per candidate: 1 when v is on a surface boundary
  std::vector<std::uint32_t> allowed;  // per candidate: bit j set = collapse into u_j permitted
  std::vector<int> zone_begin;         // count + 1 offsets into zone_id
  std::vector<int> zone_id;            // the zones to keep: the candidate's own first, then the
                                       // active zones of its ring faces (ids into the ZoneTable)
  std::vector<std::int8_t> zone_hint;  // per zone: ring slot of its current face, -1 for its own

  int size() const { return static_cast<int>(candidate.size()); }
  int zone_count(int c) const { return zone_begin[c + 1] - zone_begin[c]; }
};

constexpr std::uint8_t kZonesUntested = 2;

// What the kernels conclude for one candidate (paper 5.5, concludeKernel).
struct CandidateResult {
  int n_edges = 0;                        // edges that passed the flip test, ranked
  int slot[FEAPREP_EDGES_TRIED] = {};     // their ring slots, smallest |dV| first
  double dvol[FEAPREP_EDGES_TRIED] = {};  // their signed volume variations
  // 1 when every zone hits a new face, 0 when one is lost, kZonesUntested for the edges ranked
  // after the chosen one (the kernels stop at the first edge that keeps every zone)
  std::uint8_t zones_ok[FEAPREP_EDGES_TRIED] = {};
  int chosen = -1;  // index into slot[] of the first edge with zones_ok, or -1: not removable
  int dest() const { return chosen < 0 ? -1 : slot[chosen]; }
};

// Results for one row: one CandidateResult per candidate and, for the chosen edge, the new
// face slot of every zone (parallel to CandidateRow::zones; -1 when nothing was chosen).
struct RowResult {
  std::vector<CandidateResult> candidate;
  std::vector<int> zone_face;
};

// All error zones, by id (original vertex): 4 doubles each, center x, y, z and radius. The
// table does not change during a simplification (Backend::start_run).
struct ZoneTable {
  const double* sphere = nullptr;
  long count = 0;  // zones
};

// Thresholds of the per-candidate tests.
struct EvalOptions {
  double cos_max_flip = 0.17364817766693033;  // cos(80 deg): paper 4.3's flip tolerance
  double min_area_ratio = 1e-8;  // new face area / longest edge^2 below this: a sliver, rejected
};

}  // namespace feaprep::kernels
