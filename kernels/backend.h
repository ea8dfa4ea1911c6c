// backend.h: where the per-candidate kernels run. The CPU reference backend runs the
// functions of collapse_math.h over the rows with threads; the OpenCL backend
// (opencl_backend.cpp) runs the same functions as OpenCL C (candidates.cl). Every backend
// must give the same results, bit for bit.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "kernels/layout.h"

namespace feaprep::kernels {

class Backend {
 public:
  virtual ~Backend() = default;
  // Evaluates every candidate of the pass: edge choice, flip and volume, zone tests. Reads
  // the layout's inputs and writes its results.
  virtual void evaluate(PassLayout* layout, const ZoneTable& zones, const EvalOptions& options) = 0;
  // Streaming, instead of evaluate (issue 6: the host's gathering overlapped with the
  // kernels). begin_stream is called once the pass's layout is sized and its offsets are
  // written, before its candidates are. A length L > 0 in return asks for the candidates in
  // stretches of L (layout indices [first, last), in increasing order, covering the pass),
  // each handed to stream_filled as soon as the host has written it; finish_stream then leaves
  // the results where evaluate leaves them. 0 (the default): one evaluate call instead.
  virtual long begin_stream(PassLayout* layout, const ZoneTable& zones, const EvalOptions& options) {
    (void)layout, (void)zones, (void)options;
    return 0;
  }
  virtual void stream_filled(long first, long last) { (void)first, (void)last; }
  virtual void finish_stream() {}
  // Called once per simplification before the first evaluate, with the zone table the run
  // will use throughout (a device backend uploads it once instead of once per pass).
  virtual void start_run(const ZoneTable& zones) { (void)zones; }
  // "cpu" or "opencl"; the latter also after a fallback in the middle of a run (see notice).
  virtual std::string name() const = 0;
  // The device the kernels run on ("" for the CPU backend).
  virtual std::string device() const { return ""; }
  // Set when the backend had to fall back to the CPU during a run: one line, why.
  virtual std::string notice() const { return ""; }
  virtual int threads_used() const = 0;
  // A device backend: the last evaluate ran on the host's CPU backend instead, the pass being
  // too small to be worth the device's launches (opencl_backend.cpp, FEAPREP_OPENCL_HOST_BELOW).
  virtual bool last_on_host() const { return false; }
  // A backend of the same kind on one host thread, for a part of the surface simplified beside
  // others (simplify/parts.cpp); null when the backend cannot be run side by side with itself.
  virtual std::unique_ptr<Backend> single_threaded() const { return nullptr; }
};

// threads: 0 = all hardware threads.
std::unique_ptr<Backend> make_cpu_backend(int threads);

// Which backend a command asks for (--backend, --device).
struct BackendRequest {
  std::string kind = "cpu";  // cpu | opencl | auto (OpenCL when a device is there)
  int threads = 0;           // CPU threads, 0 = all
  int device = -1;           // OpenCL device as numbered by list_opencl_devices; -1: the first
                             // GPU with double precision, else the first device
  std::string precision = "auto";  // OpenCL kernels in double, float, or auto: double where the
                                   // device has cl_khr_fp64, float otherwise
};

// Throws std::invalid_argument for a kind or precision outside those listed above.
void check_request(const BackendRequest& request);

// The backend asked for. When OpenCL is asked for (or auto) but there is no platform, no
// device, the program does not build, or double is asked of a device without it, this returns
// the CPU backend and *notice says why in one line; otherwise *notice is left empty.
std::unique_ptr<Backend> make_backend(const BackendRequest& request, std::string* notice);

// One OpenCL device, for `feaprep devices`.
struct OpenClDevice {
  int index = 0;  // the number --device takes
  std::string platform, name, version, type;
  bool fp64 = false;
  int compute_units = 0;
  unsigned long long global_memory = 0;  // bytes
};
// Every device of every platform, in the order --device numbers them. When there are none,
// *why says what is missing (no ICD loader entry, no platform, ...).
std::vector<OpenClDevice> list_opencl_devices(std::string* why);

// The full evaluation of one candidate, shared by the backends' host-side fallbacks and by
// the tests: n = valence, ring = 3n doubles, zone_id / zone_hint as in PassLayout;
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

// What a float device concluded for one candidate (device), confirmed in double: the volume
// variations recomputed, edges that fail the flip test in double dropped, and the chosen
// edge's zone faces checked (each zone within its radius of its new face). When the chosen
// edge does not hold up, the candidate is evaluated again in full, in double. zone_face holds
// the device's zone faces on entry and the confirmed ones on return. So a float build may
// choose differently from the CPU backend, but never accepts what double would refuse.
CandidateResult confirm_in_double(int n, bool open, std::uint32_t allowed, const double* v, const double* ring,
                                  int n_zones, const int* zone_id, const std::int8_t* zone_hint,
                                  const ZoneTable& zones, const EvalOptions& options,
                                  const CandidateResult& device, int* zone_face);

// Zone slots for a given destination slot (used when the CPU falls back to a lower-ranked
// edge). Returns false when some zone would be lost.
bool zone_faces_for(int n, bool open, const double* ring, int dest_slot, int n_zones, const int* zone_id,
                    const std::int8_t* zone_hint, const ZoneTable& zones, int* zone_face);

}  // namespace feaprep::kernels
