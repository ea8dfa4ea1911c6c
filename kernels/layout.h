// layout.h: the candidates of one pass, packed for the kernels as in the paper (section 5.3):
// rows of candidates of equal valence, positions in one flat array (positionTex) and their
// 1-rings in another (neighborTex), so every work-item of a row loops the same number of
// times. Plain flat arrays of doubles: OpenCL 3-vectors take four slots, so no host struct
// mirrors them (STYLE.md). The arrays are the kernels' own, for the whole pass, so an OpenCL
// device can read and write them where they are (opencl_backend.cpp). Filled by
// simplify/batch.cpp, read by every backend.
#pragma once

#include <algorithm>
#include <cstdint>
#include <cstdlib>
#include <memory>
#include <new>
#include <type_traits>
#include <vector>

#include "kernels/collapse_math.h"

namespace feaprep::kernels {

// Host storage for the pass layout: aligned to 4 KiB, so that an OpenCL device may use it in
// place (CL_MEM_USE_HOST_PTR: PoCL then copies nothing, a GPU driver may pin it); grown when a
// pass needs more and otherwise kept from pass to pass. Contents are not initialised, and not
// kept when it grows: every pass sizes the arrays first, then writes what it reads. T must be an
// implicit-lifetime type (numbers, or a class with a trivial copy constructor and destructor, as
// OpenMesh's handles): aligned_alloc then creates its objects, and no constructor runs.
template <class T>
class HostArray {
  static_assert(std::is_trivially_copyable_v<T> && std::is_trivially_destructible_v<T>,
                "HostArray holds implicit-lifetime types only");
 public:
  HostArray() = default;
  HostArray(const HostArray&) = delete;
  HostArray& operator=(const HostArray&) = delete;
  void resize(size_t n) {
    if (n > capacity_ || !data_) {  // (never null: a device buffer may wrap an empty array)
      capacity_ = std::max(n, capacity_ + capacity_ / 2);
      const size_t bytes = (std::max<size_t>(1, capacity_) * sizeof(T) + kAlign - 1) / kAlign * kAlign;
      data_.reset(static_cast<T*>(std::aligned_alloc(kAlign, bytes)));
      if (!data_) throw std::bad_alloc();
    }
    size_ = n;
  }
  size_t size() const { return size_; }
  T* data() { return data_.get(); }
  const T* data() const { return data_.get(); }
  T& operator[](size_t i) { return data_.get()[i]; }
  const T& operator[](size_t i) const { return data_.get()[i]; }

 private:
  static constexpr size_t kAlign = 4096;
  struct Free {
    void operator()(T* p) const { std::free(p); }
  };
  std::unique_ptr<T, Free> data_;
  size_t size_ = 0, capacity_ = 0;
};

// One row: the candidates of one valence, first .. first + count - 1 in the pass layout.
struct CandidateRow {
  int valence = 0;
  int first = 0, count = 0;
};

constexpr std::uint8_t kZonesUntested = 2;
constexpr std::uint8_t kFlipUntested = 3;

// What the kernels conclude for one candidate (paper 5.5, concludeKernel).
// The edges after the chosen one are the apply step's fallback, rarely read: the CPU backend and
// the OpenCL kernel `whole` list every one of them, untested (kFlipUntested: 3 in 4 of fandisk's
// flip tests were of such edges); the OpenCL path for candidates split across work-items lists
// those that pass the flip test (kZonesUntested). Either way the apply step tries the same edges
// in the same order (pass.cpp).
struct CandidateResult {
  int n_edges = 0;                        // edges listed: up to the chosen one, those that passed the flip test
  int slot[FEAPREP_EDGES_TRIED] = {};     // their ring slots, smallest |dV| first
  double dvol[FEAPREP_EDGES_TRIED] = {};  // their signed volume variations
  // 1 when every zone hits a new face, 0 when one is lost; for the edges after the chosen one
  // (the kernels stop at the first edge that keeps every zone), kZonesUntested when it passed
  // the flip test, kFlipUntested when that is not known
  std::uint8_t zones_ok[FEAPREP_EDGES_TRIED] = {};
  int chosen = -1;  // index into slot[] of the first edge with zones_ok, or -1: not removable
  int dest() const { return chosen < 0 ? -1 : slot[chosen]; }
};

// The candidates of one pass and what the kernels conclude for them, flat: the rows one after
// another, candidate g of the pass at index g of every per-candidate array (the kernels' own
// layout, so a device reads and writes these arrays in place). Filled by gather_candidates,
// the results by a backend; read by the apply step.
struct PassLayout {
  std::vector<CandidateRow> rows;
  // inputs, per candidate
  HostArray<int> valence;            // n (the kernels' cand_n)
  HostArray<int> ring_begin;         // where its ring starts in `ring` (cand_ring)
  HostArray<int> zone_begin;         // candidates + 1 offsets into zone_id (cand_zone)
  HostArray<double> position;        // 3 per candidate: v (positionTex)
  HostArray<double> ring;            // 3 * valence per candidate: u_0..u_{n-1} (neighborTex)
  HostArray<std::uint8_t> open;      // 1 when v is on a surface boundary
  HostArray<std::uint32_t> allowed;  // bit j set = collapse into u_j permitted
  HostArray<int> zone_id;            // the zones to keep: the candidate's own first, then the
                                     // active zones of its ring faces (ids into the ZoneTable)
  HostArray<std::int8_t> zone_hint;  // per zone: ring slot of its current face, -1 for its own
  // results, per candidate (CandidateResult, one array per field; FEAPREP_EDGES_TRIED per
  // candidate for slot, dvol and zones_ok) and per zone: the new face slot of each zone for
  // the chosen edge (only meaningful where chosen >= 0)
  HostArray<int> n_edges, slot, chosen;
  HostArray<double> dvol;
  HostArray<std::uint8_t> zones_ok;
  HostArray<int> zone_face;

  long candidates() const { return static_cast<long>(valence.size()); }
  long zones() const { return static_cast<long>(zone_id.size()); }
  int zone_count(long g) const { return zone_begin[g + 1] - zone_begin[g]; }
  // Sizes every array for a pass (contents undefined until written).
  void resize(long n_candidates, long ring_values, long n_zones) {
    const size_t n = static_cast<size_t>(n_candidates), e = FEAPREP_EDGES_TRIED * n;
    valence.resize(n);
    ring_begin.resize(n);
    zone_begin.resize(n + 1);
    position.resize(3 * n);
    ring.resize(static_cast<size_t>(ring_values));
    open.resize(n);
    allowed.resize(n);
    zone_id.resize(static_cast<size_t>(n_zones));
    zone_hint.resize(static_cast<size_t>(n_zones));
    n_edges.resize(n);
    slot.resize(e);
    chosen.resize(n);
    dvol.resize(e);
    zones_ok.resize(e);
    zone_face.resize(static_cast<size_t>(n_zones));
  }
  CandidateResult result(long g) const {
    CandidateResult r;
    r.n_edges = n_edges[g];
    r.chosen = chosen[g];
    for (int m = 0; m < FEAPREP_EDGES_TRIED; ++m) {
      r.slot[m] = slot[FEAPREP_EDGES_TRIED * g + m];
      r.dvol[m] = dvol[FEAPREP_EDGES_TRIED * g + m];
      r.zones_ok[m] = zones_ok[FEAPREP_EDGES_TRIED * g + m];
    }
    return r;
  }
  void set_result(long g, const CandidateResult& r) {
    n_edges[g] = r.n_edges;
    chosen[g] = r.chosen;
    for (int m = 0; m < FEAPREP_EDGES_TRIED; ++m) {
      slot[FEAPREP_EDGES_TRIED * g + m] = r.slot[m];
      dvol[FEAPREP_EDGES_TRIED * g + m] = r.dvol[m];
      zones_ok[FEAPREP_EDGES_TRIED * g + m] = r.zones_ok[m];
    }
  }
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
