// bench_simplify.cpp: the error-zone simplifier against its peers (peers.h) on two fixed
// inputs, fandisk (12,946 faces) and the large bracket (1.76M faces, make_large.sh), at the
// paper's zone of 1.3% of the bounding-box diagonal.
//
// One benchmark per (part, method), each one iteration repeated (median reported):
//   <part>/ours       feaprep::simplify, CPU backend on all threads (FEAPREP_BENCH_THREADS),
//                     volume criterion out of the way (100%)
//   <part>/ours_1t    the same on 1 thread
//   <part>/ours_ocl   the same with the OpenCL backend (double) on the first OpenCL device
//                     (PoCL on this machine; FEAPREP_BENCH_DEVICE picks another); skipped with
//                     the reason when there is none. The program is built before the timed loop.
//   <part>/ocl_vs_cpu the OpenCL backend and the CPU backend on all threads in pairs, one after
//                     the other (CPU first in even rounds, OpenCL first in odd ones),
//                     FEAPREP_BENCH_PAIRS rounds (default 7) in one repetition: counters
//                     cpu_over_ocl (median over the rounds of t_cpu / t_ocl; above 1 =
//                     OpenCL faster) with its min and max, and the two medians. Each pair
//                     runs within seconds, so the machine's drift over minutes, which moves
//                     the separate medians above by several percent, cancels in the ratio.
//                     Its own wall time means nothing (it holds all the rounds).
//   <part>/vs_meshopt ours on all threads and meshopt_simplify in pairs, one after the other
//                     (ours first in even rounds), FEAPREP_BENCH_PEER_PAIRS rounds (default 41
//                     on fandisk, 5 on the large part) in one repetition: counters
//                     ours_over_meshopt (median over the rounds of t_ours / t_meshopt; issue 2's
//                     target on fandisk is at most 4) with its quartiles, min and max, the
//                     rounds at most 4 (at_most_4), and the two medians. As with ocl_vs_cpu, a
//                     pair runs within tens of milliseconds on fandisk, so the neighbours' load,
//                     which moves from minute to minute, weighs on both of its runs.
//   <part>/meshopt    meshopt_simplify
//   <part>/openmesh   OpenMesh Decimater (fandisk only: tens of seconds there)
//   <part>/vtk        vtkDecimatePro
// Timed: the simplification call only. Reading the part (once per file, cached), building
// the method's own input structure (feaprep::build_surface, OpenMesh's TriMesh,
// vtkPolyData, float arrays) and the zone check happen outside the timed loop.
//
// Counters, every method: faces_in, faces_out, vertices_out, outside_zone (original
// vertices farther than the zone from the result, CGAL AABB tree, peers.h) and
// max_zone_ratio (largest distance / zone). Ours adds passes, threads_used, max_zone_use
// (its own bookkeeping, to compare with max_zone_ratio), the phase times t_select,
// t_gather, t_kernels, t_apply, t_general, t_total (seconds), and, for a run in parts, each
// part's phases summed (t_part0, t_part1, ...: how evenly the cut shares the work) and the
// whole surface's passes after them (t_whole).
//
// Inputs: FEAPREP_FANDISK, else tests/data/parts/fandisk.obj, else ../shared/data/fandisk.obj;
// FEAPREP_LARGE_PART, else ../shared/data/bracket_large.stl (paths relative to the source
// root). A missing part is skipped with a message. FEAPREP_BENCH_REPS overrides the
// repetitions, FEAPREP_BENCH_THREADS our thread count (0 = all hardware threads).
// tests/bench/run_bench.sh builds, runs and tabulates (bench_table.py).
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "kernels/backend.h"
#include "peers.h"
#include "simplify/mesh_io.h"
#include "simplify/simplify.h"
#include "simplify/validate.h"

#ifndef FEAPREP_SOURCE_DIR
#define FEAPREP_SOURCE_DIR "."
#endif

namespace {

namespace fs = std::filesystem;
using feaprep::bench::Peer;

constexpr double kZone = 0.013;  // fraction of the bounding-box diagonal (the paper's 1.3%)

int env_int(const char* name, int fallback) {
  const char* v = std::getenv(name);
  return (v && *v) ? std::atoi(v) : fallback;
}

// The first existing path of: $env, then each candidate under the source root.
std::string find_part(const char* env, const std::vector<std::string>& candidates,
                      std::string* looked) {
  if (const char* v = std::getenv(env); v && *v) {
    *looked = std::string(v) + " (" + env + ")";
    return fs::exists(v) ? std::string(v) : std::string();
  }
  *looked = "";
  for (const auto& c : candidates) {
    const fs::path p = fs::path(FEAPREP_SOURCE_DIR) / c;
    *looked += (looked->empty() ? "" : ", ") + p.lexically_normal().string();
    if (fs::exists(p)) return p.lexically_normal().string();
  }
  return {};
}

// A part read and validated once per process: reading the 85 MB STL takes seconds and must
// stay out of every timing.
struct Part {
  std::string path;
  feaprep::TriangleSoup soup;
  feaprep::ValidationReport report;
  double zone = 0;  // absolute: kZone times the diagonal of the referenced vertices
};

const Part& load_part(const std::string& path) {
  static std::map<std::string, std::unique_ptr<Part>> cache;
  auto& slot = cache[path];
  if (!slot) {
    auto p = std::make_unique<Part>();
    p->path = path;
    p->soup = feaprep::read_soup(path);
    p->report = feaprep::validate_soup(p->soup, path);
    const double diag = feaprep::bench::bbox_diagonal(p->soup);
    p->zone = kZone * diag;
    if (std::abs(diag - p->report.bbox_diagonal) > 1e-9 * diag)
      std::fprintf(stderr,
                   "bench_simplify: %s: bounding-box diagonal %.17g (validate_soup) differs "
                   "from %.17g (peers.h); the zone check uses the latter\n",
                   path.c_str(), p->report.bbox_diagonal, diag);
    slot = std::move(p);
  }
  return *slot;
}

// The live part of a simplified surface as a soup (positions and faces only).
feaprep::TriangleSoup surface_soup(const feaprep::Surface& s) {
  feaprep::TriangleSoup out;
  const auto& m = s.mesh;
  std::vector<int> index(m.n_vertices(), -1);
  for (auto v : m.vertices()) {
    if (m.status(v).deleted()) continue;
    index[static_cast<std::size_t>(v.idx())] = static_cast<int>(out.points.size());
    const auto& p = m.point(v);
    out.points.push_back({p[0], p[1], p[2]});
  }
  for (auto f : m.faces()) {
    if (m.status(f).deleted()) continue;
    std::array<int, 3> t{};
    int k = 0;
    for (auto v : m.fv_range(f))
      if (k < 3) t[k++] = index[static_cast<std::size_t>(v.idx())];
    out.faces.push_back(t);
  }
  return out;
}

void set_zone_counters(benchmark::State& state, const Part& part,
                       const feaprep::TriangleSoup& result) {
  const auto z = feaprep::bench::count_outside_zone(part.soup, result, part.zone);
  state.counters["faces_in"] = static_cast<double>(part.soup.faces.size());
  state.counters["faces_out"] = static_cast<double>(result.faces.size());
  state.counters["vertices_out"] = static_cast<double>(result.points.size());
  state.counters["outside_zone"] = static_cast<double>(z.outside);
  state.counters["max_zone_ratio"] = z.max_ratio;
  if (z.degenerate_faces > 0)
    state.counters["degenerate_faces"] = static_cast<double>(z.degenerate_faces);
}

// Exceptions become a skipped benchmark; SkipWithError keeps a pointer in some versions,
// so the message lives here.
void skip(benchmark::State& state, const std::string& why) {
  static std::vector<std::unique_ptr<std::string>> messages;
  messages.push_back(std::make_unique<std::string>(why));
  state.SkipWithError(messages.back()->c_str());
}

// Our options: the zone of the peers, the volume criterion out of the way (100%:
// the peers have none), `threads` threads.
feaprep::SimplifyOptions our_options(int threads) {
  feaprep::SimplifyOptions o;
  o.zone = kZone;
  o.zone_relative = true;
  o.volume_tol = 1.0;
  o.threads = threads;
  return o;
}

std::vector<double> our_radii(const Part& part, const feaprep::SimplifyOptions& o) {
  return feaprep::resolve_radii(o, part.report.vertices - part.report.unreferenced_vertices,
                                part.report.bbox_diagonal);
}

// The backend of `kind` ("cpu", "opencl") on the bench's device; null, and the benchmark
// skipped with the reason, when there is none.
std::unique_ptr<feaprep::kernels::Backend> our_backend(benchmark::State& state, const std::string& kind,
                                                       int threads) {
  feaprep::kernels::BackendRequest request;
  request.kind = kind;
  request.threads = threads;
  request.device = env_int("FEAPREP_BENCH_DEVICE", -1);
  std::string notice;
  auto backend = feaprep::kernels::make_backend(request, &notice);
  if (!notice.empty()) {
    skip(state, notice);
    return nullptr;
  }
  return backend;
}

void bm_ours(benchmark::State& state, std::string path, std::string backend_kind, int threads) {
  try {
    const Part& part = load_part(path);
    const feaprep::SimplifyOptions o = our_options(threads);
    const auto radii = our_radii(part, o);
    auto backend = our_backend(state, backend_kind, o.threads);
    if (!backend) return;
    feaprep::Surface s;
    feaprep::build_surface(part.soup, &s);  // fresh per repetition: simplify works in place

    feaprep::SimplifySummary sum;
    for (auto _ : state) sum = feaprep::simplify(&s, radii, o, backend.get());
    if (!sum.backend_notice.empty()) {
      skip(state, sum.backend_notice);
      return;
    }

    set_zone_counters(state, part, surface_soup(s));
    state.counters["passes"] = sum.passes;
    state.counters["threads_used"] = sum.threads_used;
    state.counters["max_zone_use"] = sum.max_zone_use;
    state.counters["t_select"] = sum.t_select;
    state.counters["t_gather"] = sum.t_gather;
    state.counters["t_kernels"] = sum.t_kernels;
    state.counters["t_apply"] = sum.t_apply;
    state.counters["t_general"] = sum.t_general;
    state.counters["t_total"] = sum.t_total;
    state.counters["parts"] = sum.parts;
    state.counters["passes_in_parts"] = sum.passes_in_parts;
    state.counters["t_parts"] = sum.t_parts;
    // each part's phases, summed over its passes (how evenly the cut shares the work), and the
    // passes over the whole surface after the parts
    std::vector<double> t_part(sum.parts, 0.0);
    double t_whole = 0;
    for (const feaprep::PassRecord& p : sum.pass_log) {
      const double t = p.t_select + p.t_gather + p.t_kernels + p.t_apply;
      if (p.part < 0) t_whole += t;
      else if (p.part < sum.parts) t_part[p.part] += t;
    }
    for (int p = 0; p < sum.parts; ++p) state.counters["t_part" + std::to_string(p)] = t_part[p];
    state.counters["t_whole"] = t_whole;
    if (sum.faces_out != static_cast<long>(state.counters["faces_out"]))
      skip(state, "ours: summary faces_out " + std::to_string(sum.faces_out) +
                      " differs from the surface's " +
                      std::to_string(static_cast<long>(state.counters["faces_out"])));
  } catch (const std::exception& e) {
    skip(state, std::string("ours: ") + e.what());
  }
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n == 0 ? NAN : (n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]));
}

void bm_paired(benchmark::State& state, std::string path, int threads) {
  try {
    const Part& part = load_part(path);
    const feaprep::SimplifyOptions o = our_options(threads);
    const auto radii = our_radii(part, o);
    std::unique_ptr<feaprep::kernels::Backend> backend[2];  // 0 CPU, 1 OpenCL
    for (int k = 0; k < 2; ++k)
      if (!(backend[k] = our_backend(state, k == 0 ? "cpu" : "opencl", o.threads))) return;
    const int rounds = std::max(1, env_int("FEAPREP_BENCH_PAIRS", 7));
    std::vector<double> t[2], ratio;
    feaprep::TriangleSoup out[2];
    for (auto _ : state) {
      for (int r = 0; r < rounds; ++r) {
        for (int i = 0; i < 2; ++i) {
          const int k = (r % 2 == 0) ? i : 1 - i;
          feaprep::Surface s;
          feaprep::build_surface(part.soup, &s);
          const feaprep::SimplifySummary sum = feaprep::simplify(&s, radii, o, backend[k].get());
          if (!sum.backend_notice.empty()) {
            skip(state, sum.backend_notice);
            return;
          }
          t[k].push_back(sum.t_total);
          if (r == 0) out[k] = surface_soup(s);
        }
        ratio.push_back(t[0].back() / t[1].back());
      }
    }
    if (out[0].points != out[1].points || out[0].faces != out[1].faces) {
      skip(state, "ocl_vs_cpu: the two backends gave different meshes");
      return;
    }
    state.counters["faces_out"] = static_cast<double>(out[0].faces.size());
    state.counters["rounds"] = rounds;
    state.counters["cpu_over_ocl"] = median(ratio);
    state.counters["cpu_over_ocl_min"] = *std::min_element(ratio.begin(), ratio.end());
    state.counters["cpu_over_ocl_max"] = *std::max_element(ratio.begin(), ratio.end());
    state.counters["t_cpu"] = median(t[0]);
    state.counters["t_ocl"] = median(t[1]);
  } catch (const std::exception& e) {
    skip(state, std::string("ocl_vs_cpu: ") + e.what());
  }
}

// The q-quantile of v (0 <= q <= 1), linear between order statistics.
double quantile(std::vector<double> v, double q) {
  if (v.empty()) return NAN;
  std::sort(v.begin(), v.end());
  const double at = q * static_cast<double>(v.size() - 1);
  const size_t i = static_cast<size_t>(at);
  return i + 1 < v.size() ? v[i] + (at - static_cast<double>(i)) * (v[i + 1] - v[i]) : v[i];
}

void bm_vs_peer(benchmark::State& state, std::string path, int threads, int default_rounds,
                std::function<std::unique_ptr<Peer>()> make) {
  try {
    const Part& part = load_part(path);
    const feaprep::SimplifyOptions o = our_options(threads);
    const auto radii = our_radii(part, o);
    auto backend = our_backend(state, "cpu", o.threads);
    if (!backend) return;
    auto peer = make();
    const int rounds = std::max(1, env_int("FEAPREP_BENCH_PEER_PAIRS", default_rounds));
    std::vector<double> t_ours, t_peer, ratio;
    long faces = 0;
    for (auto _ : state) {
      for (int r = 0; r < rounds; ++r) {
        for (int i = 0; i < 2; ++i) {
          if ((i == 0) == (r % 2 == 0)) {  // ours
            feaprep::Surface s;
            feaprep::build_surface(part.soup, &s);
            const feaprep::SimplifySummary sum = feaprep::simplify(&s, radii, o, backend.get());
            t_ours.push_back(sum.t_total);
            faces = sum.faces_out;
          } else {
            peer->prepare(part.soup);
            const auto t0 = std::chrono::steady_clock::now();
            peer->run(part.zone);
            t_peer.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
          }
        }
        ratio.push_back(t_ours.back() / t_peer.back());
      }
    }
    state.counters["faces_out"] = static_cast<double>(faces);
    state.counters["peer_faces_out"] = static_cast<double>(peer->faces_out());
    state.counters["rounds"] = rounds;
    state.counters["ours_over_meshopt"] = median(ratio);
    state.counters["ours_over_meshopt_q1"] = quantile(ratio, 0.25);
    state.counters["ours_over_meshopt_q3"] = quantile(ratio, 0.75);
    state.counters["ours_over_meshopt_min"] = *std::min_element(ratio.begin(), ratio.end());
    state.counters["ours_over_meshopt_max"] = *std::max_element(ratio.begin(), ratio.end());
    state.counters["at_most_4"] = static_cast<double>(std::count_if(ratio.begin(), ratio.end(), [](double x) { return x <= 4; }));
    state.counters["t_ours"] = median(t_ours);
    state.counters["t_meshopt"] = median(t_peer);
  } catch (const std::exception& e) {
    skip(state, std::string("vs_meshopt: ") + e.what());
  }
}

void bm_peer(benchmark::State& state, std::string path,
             std::function<std::unique_ptr<Peer>()> make) {
  try {
    const Part& part = load_part(path);
    auto peer = make();
    peer->prepare(part.soup);
    for (auto _ : state) peer->run(part.zone);
    set_zone_counters(state, part, peer->result());
    if (peer->reported_error() >= 0)
      state.counters["reported_error_ratio"] = peer->reported_error() / part.zone;
  } catch (const std::exception& e) {
    skip(state, e.what());
  }
}

void add(const std::string& name, int reps, std::function<void(benchmark::State&)> fn) {
  benchmark::RegisterBenchmark(name.c_str(), [fn](benchmark::State& st) { fn(st); })
      ->Iterations(1)
      ->Repetitions(env_int("FEAPREP_BENCH_REPS", reps))
      ->ReportAggregatesOnly(true)
      ->UseRealTime()
      ->Unit(benchmark::kMillisecond);
}

// A benchmark that runs its own rounds in one repetition (the paired ones).
void add_once(const std::string& name, std::function<void(benchmark::State&)> fn) {
  benchmark::RegisterBenchmark(name.c_str(), [fn](benchmark::State& st) { fn(st); })
      ->Iterations(1)
      ->Repetitions(1)
      ->UseRealTime()
      ->Unit(benchmark::kMillisecond);
}

void register_part(const std::string& label, const std::string& path, bool with_openmesh,
                   int reps, int slow_reps, int peer_pairs) {
  const int threads = env_int("FEAPREP_BENCH_THREADS", 0);
  add(label + "/ours", reps, [path, threads](benchmark::State& st) { bm_ours(st, path, "cpu", threads); });
  add(label + "/ours_1t", reps, [path](benchmark::State& st) { bm_ours(st, path, "cpu", 1); });
  add(label + "/ours_ocl", reps, [path, threads](benchmark::State& st) { bm_ours(st, path, "opencl", threads); });
  add_once(label + "/ocl_vs_cpu", [path, threads](benchmark::State& st) { bm_paired(st, path, threads); });
  add_once(label + "/vs_meshopt", [path, threads, peer_pairs](benchmark::State& st) {
    bm_vs_peer(st, path, threads, peer_pairs, feaprep::bench::make_meshopt_peer);
  });
  add(label + "/meshopt", reps, [path](benchmark::State& st) {
    bm_peer(st, path, feaprep::bench::make_meshopt_peer);
  });
  if (with_openmesh)
    add(label + "/openmesh", slow_reps, [path](benchmark::State& st) {
      bm_peer(st, path, feaprep::bench::make_openmesh_peer);
    });
  add(label + "/vtk", slow_reps, [path](benchmark::State& st) {
    bm_peer(st, path, feaprep::bench::make_vtk_peer);
  });
}

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;

  std::string looked;
  const std::string fandisk = find_part(
      "FEAPREP_FANDISK", {"tests/data/parts/fandisk.obj", "../shared/data/fandisk.obj"}, &looked);
  if (fandisk.empty())
    std::fprintf(stderr, "bench_simplify: fandisk not found (looked at %s): skipped\n",
                 looked.c_str());
  const std::string large =
      find_part("FEAPREP_LARGE_PART", {"../shared/data/bracket_large.stl"}, &looked);
  if (large.empty())
    std::fprintf(stderr,
                 "bench_simplify: large part not found (looked at %s): skipped. Make it with "
                 "../shared/data/make_large.sh OUT.stl (gmsh, about 3 min) and set "
                 "FEAPREP_LARGE_PART=OUT.stl, or use tests/bench/run_bench.sh\n",
                 looked.c_str());

  benchmark::AddCustomContext("zone", "1.3% of the bounding-box diagonal");
  benchmark::AddCustomContext("fandisk", fandisk.empty() ? "absent" : fandisk);
  benchmark::AddCustomContext("large", large.empty() ? "absent" : large);
  std::string why, devices;
  for (const auto& d : feaprep::kernels::list_opencl_devices(&why))
    devices += (devices.empty() ? "" : "; ") + std::to_string(d.index) + ": " + d.name + " (" + d.platform + ")";
  benchmark::AddCustomContext("opencl_devices", devices.empty() ? "none: " + why : devices);
  benchmark::AddCustomContext("ours_threads",
                              std::to_string(env_int("FEAPREP_BENCH_THREADS", 0)) + " (0 = all)");

  // Fast methods 5 repetitions, the slow ones (OpenMesh ~20-30 s, vtk ~13-19 s on the large
  // part) 3.
  // Pairs against meshoptimizer: 41 on fandisk (about 1.5 s), 5 on the large part (about 30 s).
  if (!fandisk.empty()) register_part("fandisk", fandisk, /*with_openmesh=*/true, 5, 3, 41);
  if (!large.empty()) register_part("large", large, /*with_openmesh=*/false, 3, 3, 5);

  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
