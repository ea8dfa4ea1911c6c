// opencl_backend.cpp: the OpenCL backend (issue 6; paper 5.3-5.5). The kernels are in
// candidates.cl, the math they call in collapse_math.h (the same functions the CPU backend
// runs, so both give the same bits). This file: choosing a device, building the program once
// per process, running a pass on the layout's own arrays (or, batched or in float, on device
// buffers reused across passes), streaming a pass to a device with memory of its own as the
// host gathers it, the rounds of zone tests, and the results.
//
// Any OpenCL error (no platform, no device, a failed build, out of resources, during set-up
// or in the middle of a run) ends in the CPU backend with a one-line notice, never a crash.
#define CL_HPP_TARGET_OPENCL_VERSION 120
#define CL_HPP_MINIMUM_OPENCL_VERSION 120
#define CL_HPP_ENABLE_EXCEPTIONS
#include <CL/opencl.hpp>

#include <algorithm>
#include <cstdlib>
#include <cstring>
#include <map>
#include <memory>
#include <mutex>
#include <stdexcept>
#include <type_traits>
#include <utility>

#include "common/parallel_for.h"
#include "kernels/backend.h"

namespace feaprep::kernels {

extern const char* const kOpenClSource;  // opencl_source.cpp (generated)

namespace {

// Zones a candidate may carry and still be one work-item of the whole kernel (nearly every
// candidate of an early pass carries a handful). A late candidate with thousands is split into
// chunks of zones (OpenClBackend::chunk_): long enough that making its new triangles once per
// chunk (up to 32 of them) is small beside the zone tests, short enough to fill the device.
constexpr int kWholeZones = 32;
// Work-group size. A zone work-item holds up to 32 new triangles in private memory (13 KB in
// double); PoCL runs a work-group's items on one thread's stack, and a runtime-chosen size of
// several hundred overflows it.
constexpr int kGroup = 16;
// Candidates per part of the host's copies, which run side by side.
constexpr int kPartCandidates = 8192;
constexpr size_t kMaxSize = static_cast<size_t>(1) << 31;  // int offsets on the device
// Candidates per stretch of a streamed pass (a GPU's default): a first pass on the large part
// is 16 stretches, enough for the device to start early and few enough launches to cost nothing.
constexpr long kStreamCandidates = 16384;
// Passes of fewer candidates the CPU backend evaluates when the device is in host memory
// (PoCL): see the constructor.
constexpr long kHostBelowCandidates = 1000;
cl::NDRange global_for(int n) { return cl::NDRange((static_cast<size_t>(n) + kGroup - 1) / kGroup * kGroup); }

std::string cl_error_text(const cl::Error& e) { return std::string(e.what()) + " (error " + std::to_string(e.err()) + ")"; }

// Every device of every platform, in one numbering. Throws cl::Error from the ICD loader
// (CL_PLATFORM_NOT_FOUND_KHR, -1001, when no platform is installed).
std::vector<std::pair<cl::Platform, cl::Device>> all_devices() {
  // PoCL reads its settings from the environment when the platform starts. Its worker threads
  // pinned to the cores (POCL_AFFINITY=1) ran the kernels of the large part in 0.59-0.62 s
  // instead of 0.71-0.72 s (2 cores); a user's own setting is kept.
  static const bool pocl_defaults = [] { return setenv("POCL_AFFINITY", "1", 0) == 0; }();
  (void)pocl_defaults;
  std::vector<cl::Platform> platforms;
  cl::Platform::get(&platforms);
  std::vector<std::pair<cl::Platform, cl::Device>> out;
  for (const auto& p : platforms) {
    std::vector<cl::Device> devices;
    try {
      p.getDevices(CL_DEVICE_TYPE_ALL, &devices);
    } catch (const cl::Error&) {
      continue;  // CL_DEVICE_NOT_FOUND: a platform without devices
    }
    for (const auto& d : devices) out.emplace_back(p, d);
  }
  return out;
}

bool has_fp64(const cl::Device& d) {
  return d.getInfo<CL_DEVICE_EXTENSIONS>().find("cl_khr_fp64") != std::string::npos;
}

std::string trim(std::string s) {
  while (!s.empty() && (s.back() == '\0' || s.back() == ' ' || s.back() == '\n')) s.pop_back();
  return s;
}

// The program, built once per process for each device and set of options: PoCL compiles at
// run time, which must not be paid per pass, per run of the adaptive loop or per backend.
// (PoCL's own kernel cache then saves the compile across processes.)
struct Built {
  cl::Context context;
  cl::Program program;
};
Built build_program(const cl::Device& device, const std::string& options) {
  static std::mutex mutex;
  static std::map<std::pair<cl_device_id, std::string>, Built> cache;
  std::lock_guard<std::mutex> lock(mutex);
  const auto key = std::make_pair(device(), options);
  auto it = cache.find(key);
  if (it != cache.end()) return it->second;
  Built b;
  b.context = cl::Context(device);
  b.program = cl::Program(b.context, std::string(kOpenClSource));
  try {
    b.program.build({device}, options.c_str());
  } catch (const cl::Error&) {
    std::string log = trim(b.program.getBuildInfo<CL_PROGRAM_BUILD_LOG>(device));
    const auto nl = log.find('\n');
    if (nl != std::string::npos) log = log.substr(0, nl);
    throw std::runtime_error("the kernels did not build with options '" + options + "'" +
                             (log.empty() ? "" : ": " + log));
  }
  cache.emplace(key, b);
  return b;
}

// The largest buffer the backend asks a device for: the device's own limit
// (CL_DEVICE_MAX_MEM_ALLOC_SIZE), or less with FEAPREP_OPENCL_MAX_BUFFER_BYTES (for a device
// shared with other work, and for the tests of batching and of the fallback). Passes are cut
// into batches that fit; a buffer that cannot fit fails as a full device would.
size_t buffer_limit_from_env() {
  const char* e = std::getenv("FEAPREP_OPENCL_MAX_BUFFER_BYTES");
  if (!e || !*e) return SIZE_MAX;
  char* end = nullptr;
  const unsigned long long v = std::strtoull(e, &end, 10);
  return (end && *end == 0 && v > 0) ? static_cast<size_t>(v) : SIZE_MAX;
}

// A count from the environment variable `name` (a whole number >= 0), else dflt: the stretch
// length of a streamed pass (FEAPREP_OPENCL_STREAM, 0: never) and the bound below which a pass
// is evaluated on the host (FEAPREP_OPENCL_HOST_BELOW, 0: never).
long count_from_env(const char* name, long dflt) {
  const char* e = std::getenv(name);
  if (!e || !*e) return dflt;
  char* end = nullptr;
  const long v = std::strtol(e, &end, 10);
  return (end && *end == 0 && v >= 0) ? v : dflt;
}

// A device buffer that grows (by half again, up to the limit) and is otherwise reused from
// pass to pass.
struct Buffer {
  cl::Buffer buf;
  size_t bytes = 0;
  template <class T>
  void fit(const cl::Context& ctx, size_t count, size_t limit) {
    const size_t need = std::max<size_t>(1, count) * sizeof(T);
    if (need <= bytes) return;
    if (need > limit) throw cl::Error(CL_MEM_OBJECT_ALLOCATION_FAILURE, "a buffer over the device's limit");
    bytes = std::min(need + need / 2, limit);
    // host-allocatable: on a CPU device (PoCL) mapping it is free, on a GPU it is staged
    buf = cl::Buffer(ctx, CL_MEM_READ_WRITE | CL_MEM_ALLOC_HOST_PTR, bytes);
  }
};

// Maps buffers for the host to fill or read, and unmaps them all at once.
class Mapper {
 public:
  Mapper(cl::CommandQueue& q, const cl::Context& ctx, size_t limit, cl_map_flags flags)
      : q_(q), ctx_(ctx), limit_(limit), flags_(flags) {}
  ~Mapper() {
    try {
      unmap_all();
    } catch (const cl::Error&) {
    }
  }
  // Fits b to count Ts and maps them (count 0 maps one, never used). The maps are queued
  // without waiting; wait() once before the first use (one round trip instead of a dozen: a
  // small pass is dominated by them).
  template <class T>
  T* map(Buffer& b, size_t count) {
    b.fit<T>(ctx_, count, limit_);
    void* p = q_.enqueueMapBuffer(b.buf, CL_FALSE, flags_, 0, std::max<size_t>(1, count) * sizeof(T));
    mapped_.emplace_back(b.buf, p);
    return static_cast<T*>(p);
  }
  void wait() { q_.finish(); }
  void unmap_all() {
    for (auto& [buf, p] : mapped_) q_.enqueueUnmapMemObject(buf, p);
    mapped_.clear();
  }

 private:
  cl::CommandQueue& q_;
  const cl::Context& ctx_;
  size_t limit_;
  cl_map_flags flags_;
  std::vector<std::pair<cl::Buffer, void*>> mapped_;
};

class OpenClBackend final : public Backend {
 public:
  OpenClBackend(const cl::Device& device, int threads, bool fp64, const std::string& extra_options)
      : cpu_(make_cpu_backend(threads)), fp64_(fp64), device_(device), extra_options_(extra_options) {
    name_ = trim(device.getInfo<CL_DEVICE_NAME>());
    threads_ = cpu_->threads_used();
    limit_ = std::min<size_t>(device.getInfo<CL_DEVICE_MAX_MEM_ALLOC_SIZE>(), buffer_limit_from_env());
    chunk_ = (device.getInfo<CL_DEVICE_TYPE>() & CL_DEVICE_TYPE_GPU) ? 64 : 256;
    // In place only where the device shares the host's memory (PoCL on the CPU): a discrete
    // GPU would allocate and fill a device copy of every wrapped array, every pass, where the
    // backend's own buffers are reused.
    unified_ = device.getInfo<CL_DEVICE_HOST_UNIFIED_MEMORY>() == CL_TRUE;
    // Streaming pays where the device has cores of its own: it runs the first stretches while
    // the host fills the next. A device in host memory (PoCL) runs on the host's own cores and
    // reads the layout in place, with no copy to hide (docs/opencl.md).
    stream_length_ = count_from_env("FEAPREP_OPENCL_STREAM", unified_ ? 0 : kStreamCandidates);
    // A device in host memory (PoCL) runs on the host's own cores: a pass of a few hundred
    // candidates is less work than its launches (fandisk's kernels took 4x the CPU's), so the
    // CPU backend evaluates it, with the same functions and results. A GPU gets every pass
    // (nothing measured there yet). FEAPREP_OPENCL_HOST_BELOW sets the bound (0: never).
    host_below_ = count_from_env("FEAPREP_OPENCL_HOST_BELOW", unified_ ? kHostBelowCandidates : 0);
    std::string options = "-cl-std=CL1.2";
    // PoCL's clang takes __builtin_prefetch (its OpenCL prefetch() does nothing); the zone
    // kernels fetch the zone table ahead with it, as the CPU backend does
    const std::string platform = cl::Platform(device.getInfo<CL_DEVICE_PLATFORM>()).getInfo<CL_PLATFORM_NAME>();
    if (platform.find("Portable Computing Language") != std::string::npos) options += " -DFEAPREP_BUILTIN_PREFETCH";
    if (!fp64_) options += " -DFEAPREP_FLOAT";
    if (!extra_options.empty()) options += " " + extra_options;
    Built b = build_program(device, options);
    ctx_ = b.context;
    queue_ = cl::CommandQueue(ctx_, device);
    whole_ = cl::Kernel(b.program, "whole");
    edges_ = cl::Kernel(b.program, "edges");
    zones_ = cl::Kernel(b.program, "zones");
    conclude_ = cl::Kernel(b.program, "conclude");
  }

  void start_run(const ZoneTable& zones) override {
    if (fallen_back()) return;
    try {
      const size_t count = 4 * static_cast<size_t>(zones.count);
      if (fp64_) {
        sphere_.fit<double>(ctx_, count, limit_);
        if (count > 0) queue_.enqueueWriteBuffer(sphere_.buf, CL_TRUE, 0, sizeof(double) * count, zones.sphere);
      } else {
        // centers rounded to float, radii too: the host confirms every verdict in double
        std::vector<float> table(zones.sphere, zones.sphere + count);
        sphere_.fit<float>(ctx_, count, limit_);
        if (count > 0) queue_.enqueueWriteBuffer(sphere_.buf, CL_TRUE, 0, sizeof(float) * count, table.data());
      }
    } catch (const cl::Error& e) {
      fall_back("uploading the zone table: " + cl_error_text(e));
    }
  }

  void evaluate(PassLayout* layout, const ZoneTable& zones, const EvalOptions& options) override {
    on_host_ = !fallen_back() && layout->candidates() < host_below_;
    if (!fallen_back() && !on_host_) {
      // the kernels run on the device's threads (PoCL's on the same CPUs): our helpers, still
      // awake after the gather's loops, must not hold a CPU meanwhile
      rest_helpers();
      try {
        if (fp64_) run<double>(layout, zones, options);
        else run<float>(layout, zones, options);
        return;
      } catch (const cl::Error& e) {
        fall_back(cl_error_text(e));
        drain_queue();
      }
    }
    cpu_->evaluate(layout, zones, options);
  }

  // Streaming (Backend::begin_stream), in double on the backend's own buffers: a pass that
  // fits them in one batch, in more than one stretch. Each stretch is copied as it comes (the
  // copies queued, not waited for) and its `whole` work-items launched at once; the split
  // candidates follow in finish_stream, once all are there.
  long begin_stream(PassLayout* layout, const ZoneTable& zones, const EvalOptions& options) override {
    if (fallen_back() || !fp64_ || stream_length_ <= 0) return 0;
    const PassLayout& L = *layout;
    const long n = L.candidates();
    if (n <= stream_length_ || n < host_below_) return 0;  // one stretch, or on the host
    const size_t ring_total = L.ring.size(), zone_total = static_cast<size_t>(L.zones());
    split_.clear();
    item_cand_.clear();
    item_zone_.clear();
    for (long c = 0; c < n; ++c) {
      const int z0 = L.zone_begin[c], nz = L.zone_count(c);
      if (nz <= kWholeZones) continue;
      split_.push_back(static_cast<int>(c));
      for (int z = z0; z < z0 + nz; z += chunk_) {
        item_cand_.push_back(static_cast<int>(c));
        item_zone_.push_back(z);
      }
    }
    const size_t items = item_cand_.size();
    if (!fits_buffers(n, ring_total, zone_total, items, sizeof(double))) return 0;  // batches: evaluate
    try {
      b_cand_n_.fit<int>(ctx_, n, limit_);
      b_cand_open_.fit<cl_uchar>(ctx_, n, limit_);
      b_cand_allowed_.fit<cl_uint>(ctx_, n, limit_);
      b_cand_ring_.fit<int>(ctx_, n, limit_);
      b_cand_zone_.fit<int>(ctx_, n + 1, limit_);
      b_pos_.fit<double>(ctx_, 3 * n, limit_);
      b_ring_.fit<double>(ctx_, ring_total, limit_);
      b_zone_id_.fit<int>(ctx_, zone_total, limit_);
      b_zone_hint_.fit<cl_char>(ctx_, zone_total, limit_);
      b_split_.fit<int>(ctx_, split_.size(), limit_);
      b_item_cand_.fit<int>(ctx_, items, limit_);
      b_item_zone_.fit<int>(ctx_, items, limit_);
      b_n_edges_.fit<int>(ctx_, n, limit_);
      b_slot_.fit<int>(ctx_, FEAPREP_EDGES_TRIED * n, limit_);
      b_dvol_.fit<double>(ctx_, FEAPREP_EDGES_TRIED * n, limit_);
      b_zones_ok_.fit<cl_uchar>(ctx_, FEAPREP_EDGES_TRIED * n, limit_);
      b_chosen_.fit<int>(ctx_, n, limit_);
      b_zone_face_.fit<int>(ctx_, zone_total, limit_);
      b_fail_.fit<int>(ctx_, n, limit_);
      set_args(whole_, static_cast<int>(n), kWholeZones, b_cand_n_, b_cand_open_, b_cand_allowed_, b_cand_ring_,
               b_cand_zone_, b_pos_, b_ring_, options.cos_max_flip, options.min_area_ratio, b_zone_id_, b_zone_hint_,
               sphere_, b_n_edges_, b_slot_, b_dvol_, b_zones_ok_, b_chosen_, b_zone_face_);
    } catch (const cl::Error& e) {
      fall_back(cl_error_text(e));
      return 0;  // evaluate, on the CPU
    }
    stream_layout_ = layout;
    stream_zones_ = zones;
    stream_options_ = options;
    return stream_length_;
  }

  void stream_filled(long g0, long g1) override {
    if (fallen_back()) return;
    const PassLayout& L = *stream_layout_;
    try {
      // non-blocking: the host writes none of these again this pass
      auto put = [&](Buffer& b, const auto* host, size_t first, size_t count) {
        using T = std::remove_cv_t<std::remove_pointer_t<decltype(host)>>;
        if (count > 0) queue_.enqueueWriteBuffer(b.buf, CL_FALSE, first * sizeof(T), count * sizeof(T), host + first);
      };
      const size_t a = g0, k = g1 - g0;
      put(b_cand_n_, L.valence.data(), a, k);
      put(b_cand_open_, L.open.data(), a, k);
      put(b_cand_allowed_, L.allowed.data(), a, k);
      put(b_cand_ring_, L.ring_begin.data(), a, k);
      put(b_cand_zone_, L.zone_begin.data(), a, k + 1);  // (the last one's end too)
      put(b_pos_, L.position.data(), 3 * a, 3 * k);
      const size_t r0 = L.ring_begin[g0], r1 = g1 < L.candidates() ? L.ring_begin[g1] : L.ring.size();
      put(b_ring_, L.ring.data(), r0, r1 - r0);
      const size_t z0 = L.zone_begin[g0], z1 = L.zone_begin[g1];
      put(b_zone_id_, L.zone_id.data(), z0, z1 - z0);
      put(b_zone_hint_, L.zone_hint.data(), z0, z1 - z0);
      // the stretch's work-items: global ids g0 .. g1-1 (those past g1 return at once)
      whole_.setArg(0, static_cast<int>(g1));
      queue_.enqueueNDRangeKernel(whole_, cl::NDRange(a), global_for(static_cast<int>(k)), cl::NDRange(kGroup));
      queue_.flush();  // start now, not at the next wait
    } catch (const cl::Error& e) {
      fall_back(cl_error_text(e));
    }
  }

  void finish_stream() override {
    PassLayout& L = *stream_layout_;
    if (!fallen_back()) {
      try {
        const long n = L.candidates();
        const size_t zone_total = static_cast<size_t>(L.zones());
        auto put = [&](Buffer& b, const std::vector<int>& host) {
          if (!host.empty()) queue_.enqueueWriteBuffer(b.buf, CL_FALSE, 0, host.size() * sizeof(int), host.data());
        };
        put(b_split_, split_);
        put(b_item_cand_, item_cand_);
        put(b_item_zone_, item_zone_);
        const PassBuffers b{b_cand_n_.buf,  b_cand_open_.buf, b_cand_allowed_.buf, b_cand_ring_.buf,
                            b_cand_zone_.buf, b_pos_.buf,     b_ring_.buf,         b_zone_id_.buf,
                            b_zone_hint_.buf, b_n_edges_.buf, b_slot_.buf,         b_dvol_.buf,
                            b_zones_ok_.buf,  b_chosen_.buf,  b_zone_face_.buf};
        launch_split<double>(b, split_.size(), item_cand_.size(), stream_options_);
        auto get = [&](Buffer& from, auto* host, size_t count) {
          using T = std::remove_pointer_t<decltype(host)>;
          if (count > 0) queue_.enqueueReadBuffer(from.buf, CL_FALSE, 0, count * sizeof(T), host);
        };
        get(b_n_edges_, L.n_edges.data(), n);
        get(b_slot_, L.slot.data(), FEAPREP_EDGES_TRIED * n);
        get(b_dvol_, L.dvol.data(), FEAPREP_EDGES_TRIED * n);
        get(b_zones_ok_, L.zones_ok.data(), FEAPREP_EDGES_TRIED * n);
        get(b_chosen_, L.chosen.data(), n);
        get(b_zone_face_, L.zone_face.data(), zone_total);
        queue_.finish();
        return;
      } catch (const cl::Error& e) {
        fall_back(cl_error_text(e));
      }
    }
    drain_queue();
    cpu_->evaluate(&L, stream_zones_, stream_options_);
  }

  std::string name() const override { return "opencl"; }
  std::string device() const override { return name_ + (fp64_ ? "" : " (float)"); }
  std::string notice() const override { return notice_; }
  int threads_used() const override { return cpu_->threads_used(); }
  bool last_on_host() const override { return on_host_; }
  // Another backend on the same device and program (built once per process), with a queue,
  // kernels and buffers of its own: a part of the surface simplified beside others
  // (simplify/parts.cpp). After a fallback, the CPU backend.
  std::unique_ptr<Backend> single_threaded() const override {
    if (fallen_back()) return make_cpu_backend(1);
    try {
      return std::make_unique<OpenClBackend>(device_, 1, fp64_, extra_options_);
    } catch (const std::exception&) {
      return nullptr;  // the parts then run one after the other on this one
    }
  }

 private:
  bool fallen_back() const { return !notice_.empty(); }
  // Do the buffers of one batch fit the device: n candidates, ring_values reals of rings,
  // `zones` zones, `items` split work-items, reals of real_bytes each?
  bool fits_buffers(size_t n, size_t ring_values, size_t zones, size_t items, size_t real_bytes) const {
    const size_t per_cand = FEAPREP_EDGES_TRIED * std::max(real_bytes, sizeof(int));
    return (n + 1) * per_cand <= limit_ && ring_values * real_bytes <= limit_ && zones * sizeof(int) <= limit_ &&
           items * sizeof(int) <= limit_ && 3 * n * real_bytes <= limit_ && ring_values < kMaxSize && zones < kMaxSize;
  }
  // After a failure: nothing queued may still write the layout's results once the CPU writes
  // them. (Errors here change nothing: the CPU backend takes over anyway.)
  void drain_queue() {
    try {
      queue_.finish();
    } catch (const cl::Error&) {
    }
  }
  void fall_back(const std::string& why) {
    notice_ = "OpenCL failed on " + name_ + " (" + why + "); the CPU backend takes over";
  }

  // A run of candidates c0 .. c1-1 of the pass layout, and where its data goes in its batch.
  struct Part {
    long c0 = 0, c1 = 0;
    size_t cand = 0, ring = 0, zone = 0, split = 0, item = 0;  // offsets in the batch
    size_t n_ring = 0, n_zone = 0, n_split = 0, n_item = 0;    // its counts
  };

  // T: the device's real (double, or float for the float build). The pass is cut into parts
  // (runs of candidates, laid out side by side) and the parts into batches whose buffers fit
  // the device. On a device in host memory, a pass that is one batch in double (nearly always:
  // a first pass on the large part is one) runs in place: the device reads and writes the
  // layout's own arrays.
  template <class T>
  void run(PassLayout* layout, const ZoneTable& zones, const EvalOptions& options) {
    const PassLayout& L = *layout;
    const long count = L.candidates();
    std::vector<Part> parts;
    Part part;
    for (long g = 0; g < count; ++g) {
      const size_t n_ring = 3 * static_cast<size_t>(L.valence[g]), nz = L.zone_count(g);
      const size_t items = nz > kWholeZones ? (nz + chunk_ - 1) / chunk_ : 0;
      const bool full = part.c1 - part.c0 >= kPartCandidates || (part.n_ring + n_ring) * sizeof(T) > limit_ ||
                        (part.n_zone + nz) * sizeof(int) > limit_;
      if (part.c1 > part.c0 && full) {
        parts.push_back(part);
        part = Part{};
        part.c0 = part.c1 = g;
      }
      part.c1 = g + 1;
      part.n_ring += n_ring;
      part.n_zone += nz;
      part.n_split += items > 0;
      part.n_item += items;
    }
    if (part.c1 > part.c0) parts.push_back(part);
    // batches: consecutive parts while every buffer fits
    size_t p0 = 0;
    while (p0 < parts.size()) {
      size_t n = 0, ring = 0, zone = 0, split = 0, item = 0, p1 = p0;
      for (; p1 < parts.size(); ++p1) {
        Part& q = parts[p1];
        const size_t k = q.c1 - q.c0;
        if (!fits_buffers(n + k, ring + q.n_ring, zone + q.n_zone, item + q.n_item, sizeof(T))) break;
        q.cand = n;
        q.ring = ring;
        q.zone = zone;
        q.split = split;
        q.item = item;
        n += k;
        ring += q.n_ring;
        zone += q.n_zone;
        split += q.n_split;
        item += q.n_item;
      }
      if (p1 == p0)  // one part alone is over the limit (a candidate with too many zones)
        throw cl::Error(CL_MEM_OBJECT_ALLOCATION_FAILURE, "a candidate too large for the device's buffers");
      const bool in_place = unified_ && std::is_same_v<T, double> && p0 == 0 && p1 == parts.size();
      run_batch<T>(layout, zones, options, &parts[p0], &parts[0] + p1, n, ring, zone, split, item, in_place);
      p0 = p1;
    }
  }

  // A device buffer around a host array (CL_MEM_USE_HOST_PTR), for one batch: created after
  // the host has written the array (it is then the buffer's content) and released when the
  // batch is done, so the host never writes it while the device may hold it.
  template <class T>
  static size_t wrapped_bytes(const HostArray<T>& a) {
    return std::max<size_t>(1, a.size()) * sizeof(T);  // (an empty array still wraps one element)
  }
  template <class T>
  cl::Buffer wrap(HostArray<T>& a, cl_mem_flags access) {
    return cl::Buffer(ctx_, access | CL_MEM_USE_HOST_PTR, wrapped_bytes(a), a.data());
  }

  // One batch: lay its parts out (or use the layout in place), queue every launch, read back.
  template <class T>
  void run_batch(PassLayout* layout, const ZoneTable& zones, const EvalOptions& options, const Part* first,
                 const Part* last, size_t n, size_t ring_total, size_t zone_total, size_t n_split, size_t n_items,
                 bool in_place) {
    PassLayout& L = *layout;
    const long n_parts = last - first;
    // 1. what is not in place: the split candidates' work lists always, and without in_place
    //    the candidates themselves, written straight into the (mapped) device buffers
    Mapper in(queue_, ctx_, limit_, CL_MAP_WRITE_INVALIDATE_REGION);
    int* split = in.map<int>(b_split_, n_split);
    int* item_cand = in.map<int>(b_item_cand_, n_items);
    int* item_zone = in.map<int>(b_item_zone_, n_items);
    int *cand_n = nullptr, *cand_ring = nullptr, *cand_zone = nullptr, *zone_id = nullptr;
    cl_uchar* cand_open = nullptr;
    cl_uint* cand_allowed = nullptr;
    cl_char* zone_hint = nullptr;
    T *pos = nullptr, *ring = nullptr;
    if (!in_place) {
      cand_n = in.map<int>(b_cand_n_, n);
      cand_open = in.map<cl_uchar>(b_cand_open_, n);
      cand_allowed = in.map<cl_uint>(b_cand_allowed_, n);
      cand_ring = in.map<int>(b_cand_ring_, n);
      cand_zone = in.map<int>(b_cand_zone_, n + 1);
      pos = in.map<T>(b_pos_, 3 * n);
      ring = in.map<T>(b_ring_, ring_total);
      zone_id = in.map<int>(b_zone_id_, zone_total);
      zone_hint = in.map<cl_char>(b_zone_hint_, zone_total);
    }
    in.wait();
    parallel_for(n_parts, threads_, 1, [&](long p) {
      const Part& part = first[p];
      const long c0 = part.c0, c1 = part.c1;
      const size_t zb = L.zone_begin[c0], rb = L.ring_begin[c0];  // the part's first zone and ring value
      size_t s_at = part.split, it_at = part.item;
      for (long c = c0; c < c1; ++c) {
        const size_t i = part.cand + (c - c0);
        const int z0 = in_place ? L.zone_begin[c] : static_cast<int>(part.zone + (L.zone_begin[c] - zb));
        const int nz = L.zone_count(c);
        if (!in_place) {
          cand_n[i] = L.valence[c];
          cand_ring[i] = static_cast<int>(part.ring + (L.ring_begin[c] - rb));
          cand_zone[i] = z0;
        }
        if (nz > kWholeZones) {
          split[s_at++] = static_cast<int>(i);
          for (int z = z0; z < z0 + nz; z += chunk_) {
            item_cand[it_at] = static_cast<int>(i);
            item_zone[it_at++] = z;
          }
        }
      }
      if (in_place) return;
      std::copy(&L.open[c0], &L.open[0] + c1, cand_open + part.cand);
      std::copy(&L.allowed[c0], &L.allowed[0] + c1, cand_allowed + part.cand);
      std::copy(&L.position[3 * c0], &L.position[0] + 3 * c1, pos + 3 * part.cand);
      std::copy(&L.ring[rb], &L.ring[0] + rb + part.n_ring, ring + part.ring);
      const size_t ze = L.zone_begin[c1];
      std::copy(&L.zone_id[zb], &L.zone_id[0] + ze, zone_id + part.zone);
      std::copy(&L.zone_hint[zb], &L.zone_hint[0] + ze, zone_hint + part.zone);
    });
    if (!in_place) cand_zone[n] = static_cast<int>(zone_total);
    in.unmap_all();
    // the buffers the kernels use: the layout's own arrays (in place), or the backend's
    cl::Buffer c_n, c_open, c_allowed, c_ring, c_zone, c_pos, c_ring_all, c_zone_id, c_zone_hint;
    cl::Buffer r_n_edges, r_slot, r_dvol, r_zones_ok, r_chosen, r_zone_face;
    b_fail_.fit<int>(ctx_, n, limit_);
    if (in_place) {
      c_n = wrap(L.valence, CL_MEM_READ_ONLY);
      c_open = wrap(L.open, CL_MEM_READ_ONLY);
      c_allowed = wrap(L.allowed, CL_MEM_READ_ONLY);
      c_ring = wrap(L.ring_begin, CL_MEM_READ_ONLY);
      c_zone = wrap(L.zone_begin, CL_MEM_READ_ONLY);
      c_pos = wrap(L.position, CL_MEM_READ_ONLY);
      c_ring_all = wrap(L.ring, CL_MEM_READ_ONLY);
      c_zone_id = wrap(L.zone_id, CL_MEM_READ_ONLY);
      c_zone_hint = wrap(L.zone_hint, CL_MEM_READ_ONLY);
      r_n_edges = wrap(L.n_edges, CL_MEM_READ_WRITE);
      r_slot = wrap(L.slot, CL_MEM_READ_WRITE);
      r_dvol = wrap(L.dvol, CL_MEM_READ_WRITE);
      r_zones_ok = wrap(L.zones_ok, CL_MEM_READ_WRITE);
      r_chosen = wrap(L.chosen, CL_MEM_READ_WRITE);
      r_zone_face = wrap(L.zone_face, CL_MEM_READ_WRITE);
    } else {
      b_n_edges_.fit<int>(ctx_, n, limit_);
      b_slot_.fit<int>(ctx_, FEAPREP_EDGES_TRIED * n, limit_);
      b_dvol_.fit<T>(ctx_, FEAPREP_EDGES_TRIED * n, limit_);
      b_zones_ok_.fit<cl_uchar>(ctx_, FEAPREP_EDGES_TRIED * n, limit_);
      b_chosen_.fit<int>(ctx_, n, limit_);
      b_zone_face_.fit<int>(ctx_, zone_total, limit_);
      c_n = b_cand_n_.buf;
      c_open = b_cand_open_.buf;
      c_allowed = b_cand_allowed_.buf;
      c_ring = b_cand_ring_.buf;
      c_zone = b_cand_zone_.buf;
      c_pos = b_pos_.buf;
      c_ring_all = b_ring_.buf;
      c_zone_id = b_zone_id_.buf;
      c_zone_hint = b_zone_hint_.buf;
      r_n_edges = b_n_edges_.buf;
      r_slot = b_slot_.buf;
      r_dvol = b_dvol_.buf;
      r_zones_ok = b_zones_ok_.buf;
      r_chosen = b_chosen_.buf;
      r_zone_face = b_zone_face_.buf;
    }

    // 2. the launches: whole candidates; the split ones in steps
    const T cos_max = static_cast<T>(options.cos_max_flip), min_area = static_cast<T>(options.min_area_ratio);
    set_args(whole_, static_cast<int>(n), kWholeZones, c_n, c_open, c_allowed, c_ring, c_zone, c_pos, c_ring_all,
             cos_max, min_area, c_zone_id, c_zone_hint, sphere_.buf, r_n_edges, r_slot, r_dvol, r_zones_ok, r_chosen,
             r_zone_face);
    launch(whole_, static_cast<int>(n));
    const PassBuffers bufs{c_n,         c_open,  c_allowed, c_ring,     c_zone,   c_pos,   c_ring_all, c_zone_id,
                           c_zone_hint, r_n_edges, r_slot,  r_dvol,     r_zones_ok, r_chosen, r_zone_face};
    launch_split<T>(bufs, n_split, n_items, options);

    // 3. the results
    if (in_place) {
      // mapped for reading, the results are in the layout's arrays (a device with its own
      // memory copies them there now; one that used them in place, PoCL, copies nothing)
      struct Out {
        cl::Buffer buf;
        void* host;
        size_t bytes;
      };
      const Out outs[] = {{r_n_edges, L.n_edges.data(), wrapped_bytes(L.n_edges)},
                          {r_slot, L.slot.data(), wrapped_bytes(L.slot)},
                          {r_dvol, L.dvol.data(), wrapped_bytes(L.dvol)},
                          {r_zones_ok, L.zones_ok.data(), wrapped_bytes(L.zones_ok)},
                          {r_chosen, L.chosen.data(), wrapped_bytes(L.chosen)},
                          {r_zone_face, L.zone_face.data(), wrapped_bytes(L.zone_face)}};
      std::vector<void*> mapped;
      for (const Out& o : outs) mapped.push_back(queue_.enqueueMapBuffer(o.buf, CL_FALSE, CL_MAP_READ, 0, o.bytes));
      queue_.finish();
      for (size_t k = 0; k < mapped.size(); ++k) {
        // the spec has a map of a CL_MEM_USE_HOST_PTR buffer return the host's own pointer
        if (mapped[k] != outs[k].host) std::memcpy(outs[k].host, mapped[k], outs[k].bytes);
        queue_.enqueueUnmapMemObject(outs[k].buf, mapped[k]);
      }
      queue_.finish();
      return;
    }
    Mapper out(queue_, ctx_, limit_, CL_MAP_READ);
    const int* n_edges = out.map<int>(b_n_edges_, n);
    const int* slot = out.map<int>(b_slot_, FEAPREP_EDGES_TRIED * n);
    const T* dvol = out.map<T>(b_dvol_, FEAPREP_EDGES_TRIED * n);
    const cl_uchar* zones_ok = out.map<cl_uchar>(b_zones_ok_, FEAPREP_EDGES_TRIED * n);
    const int* chosen = out.map<int>(b_chosen_, n);
    const int* zone_face = out.map<int>(b_zone_face_, zone_total);
    out.wait();
    parallel_for(n_parts, threads_, 1, [&](long p) {
      const Part& part = first[p];
      const size_t zb = L.zone_begin[part.c0];
      for (long c = part.c0; c < part.c1; ++c) {
        const size_t i = part.cand + (c - part.c0);
        CandidateResult res;
        res.n_edges = n_edges[i];
        for (int m = 0; m < FEAPREP_EDGES_TRIED; ++m) {
          res.slot[m] = slot[FEAPREP_EDGES_TRIED * i + m];
          res.dvol[m] = dvol[FEAPREP_EDGES_TRIED * i + m];
          res.zones_ok[m] = zones_ok[FEAPREP_EDGES_TRIED * i + m];
        }
        res.chosen = chosen[i];
        const int z0 = L.zone_begin[c], nz = L.zone_count(c);
        std::copy(zone_face + part.zone + (z0 - zb), zone_face + part.zone + (z0 - zb) + nz, &L.zone_face[0] + z0);
        if constexpr (!std::is_same_v<T, double>) {
          // the float build decides nothing alone: the host confirms in double
          res = confirm_in_double(L.valence[c], L.open[c] != 0, L.allowed[c], &L.position[3 * c],
                                  &L.ring[L.ring_begin[c]], nz, &L.zone_id[z0], &L.zone_hint[z0], zones, options, res,
                                  &L.zone_face[0] + z0);
        }
        L.set_result(c, res);
      }
    });
    out.unmap_all();
    queue_.finish();
  }

  // The buffers of a pass the kernels read and write.
  struct PassBuffers {
    cl::Buffer c_n, c_open, c_allowed, c_ring, c_zone, c_pos, c_ring_all, c_zone_id, c_zone_hint;
    cl::Buffer r_n_edges, r_slot, r_dvol, r_zones_ok, r_chosen, r_zone_face;
  };

  // The split candidates (paper 5.5): edges ranked, then rounds of zone chunks and conclude.
  // Their work lists are in b_split_, b_item_cand_ and b_item_zone_.
  template <class T>
  void launch_split(const PassBuffers& b, size_t n_split, size_t n_items, const EvalOptions& options) {
    if (n_split == 0) return;
    const T cos_max = static_cast<T>(options.cos_max_flip), min_area = static_cast<T>(options.min_area_ratio);
    set_args(edges_, static_cast<int>(n_split), b_split_.buf, b.c_n, b.c_open, b.c_allowed, b.c_ring, b.c_pos,
             b.c_ring_all, cos_max, min_area, b.r_n_edges, b.r_slot, b.r_dvol, b.r_zones_ok, b.r_chosen, b_fail_.buf);
    launch(edges_, static_cast<int>(n_split));
    for (int round = 0; round < FEAPREP_EDGES_TRIED; ++round) {
      set_args(zones_, static_cast<int>(n_items), round, chunk_, b_item_cand_.buf, b_item_zone_.buf, b.c_n, b.c_open,
               b.c_ring, b.c_zone, b.c_ring_all, b.r_n_edges, b.r_chosen, b.r_slot, b.c_zone_id, b.c_zone_hint,
               sphere_.buf, b.r_zone_face, b_fail_.buf);
      launch(zones_, static_cast<int>(n_items));
      set_args(conclude_, static_cast<int>(n_split), round, b_split_.buf, b.r_n_edges, b.r_zones_ok, b.r_chosen,
               b_fail_.buf);
      launch(conclude_, static_cast<int>(n_split));
    }
  }

  // Kernel arguments in order: Buffers by their cl::Buffer, scalars as they are.
  static void set_arg(cl::Kernel& k, int at, const Buffer& b) { k.setArg(at, b.buf); }
  static void set_arg(cl::Kernel& k, int at, const cl::Buffer& b) { k.setArg(at, b); }
  template <class T>
  static void set_arg(cl::Kernel& k, int at, const T& x) { k.setArg(at, x); }
  template <class... A>
  static void set_args(cl::Kernel& k, const A&... args) {
    int at = 0;
    (set_arg(k, at++, args), ...);
  }
  void launch(cl::Kernel& k, int items) {
    queue_.enqueueNDRangeKernel(k, cl::NullRange, global_for(items), cl::NDRange(kGroup));
  }

  std::unique_ptr<Backend> cpu_;  // the fallback
  std::string name_, notice_;
  bool fp64_ = true;  // double build; false: the float build, confirmed on the host
  cl::Device device_;
  std::string extra_options_;
  int chunk_ = 256;  // zones per work-item of a split candidate
  bool unified_ = false;  // the device works in host memory (CL_DEVICE_HOST_UNIFIED_MEMORY)
  int threads_ = 1;  // host threads for laying out and reading back
  size_t limit_ = SIZE_MAX;  // largest buffer (buffer_limit_from_env)
  long stream_length_ = 0;    // candidates per stretch of a streamed pass (0: never)
  long host_below_ = 0;       // passes of fewer candidates are evaluated by cpu_
  bool on_host_ = false;      // the last evaluate was one of those
  // the pass being streamed, and its split candidates' work lists
  PassLayout* stream_layout_ = nullptr;
  ZoneTable stream_zones_;
  EvalOptions stream_options_;
  std::vector<int> split_, item_cand_, item_zone_;
  cl::Context ctx_;
  cl::CommandQueue queue_;
  cl::Kernel whole_, edges_, zones_, conclude_;
  Buffer sphere_;
  // the pass's candidates, flat, in device buffers reused from pass to pass
  Buffer b_cand_n_, b_cand_open_, b_cand_allowed_, b_cand_ring_, b_cand_zone_, b_pos_, b_ring_, b_zone_id_,
      b_zone_hint_, b_split_, b_item_cand_, b_item_zone_;
  // results
  Buffer b_n_edges_, b_slot_, b_dvol_, b_zones_ok_, b_chosen_, b_fail_, b_zone_face_;
};

std::string device_type(cl_device_type t) {
  if (t & CL_DEVICE_TYPE_GPU) return "GPU";
  if (t & CL_DEVICE_TYPE_CPU) return "CPU";
  if (t & CL_DEVICE_TYPE_ACCELERATOR) return "accelerator";
  return "other";
}

}  // namespace

std::vector<OpenClDevice> list_opencl_devices(std::string* why) {
  std::vector<OpenClDevice> out;
  try {
    const auto all = all_devices();
    for (size_t i = 0; i < all.size(); ++i) {
      const cl::Device& d = all[i].second;
      OpenClDevice x;
      x.index = static_cast<int>(i);
      x.platform = trim(all[i].first.getInfo<CL_PLATFORM_NAME>());
      x.name = trim(d.getInfo<CL_DEVICE_NAME>());
      x.version = trim(d.getInfo<CL_DEVICE_VERSION>());
      x.type = device_type(d.getInfo<CL_DEVICE_TYPE>());
      x.fp64 = has_fp64(d);
      x.compute_units = static_cast<int>(d.getInfo<CL_DEVICE_MAX_COMPUTE_UNITS>());
      x.global_memory = d.getInfo<CL_DEVICE_GLOBAL_MEM_SIZE>();
      out.push_back(x);
    }
    if (out.empty() && why) *why = "the OpenCL platforms have no devices";
  } catch (const cl::Error& e) {
    if (why)
      *why = e.err() == -1001 ? "no OpenCL platform is installed (no ICD entry; Debian: pocl-opencl-icd)"
                              : "listing OpenCL devices failed: " + cl_error_text(e);
  }
  return out;
}

std::unique_ptr<Backend> make_backend(const BackendRequest& req, std::string* notice) {
  notice->clear();
  check_request(req);
  if (req.kind == "cpu") return make_cpu_backend(req.threads);
  auto fallback = [&](const std::string& why) {
    *notice = "OpenCL backend not available (" + why + "); using the CPU backend";
    return make_cpu_backend(req.threads);
  };
  try {
    const auto all = all_devices();
    if (all.empty()) return fallback("the OpenCL platforms have no devices");
    int pick = req.device;
    if (pick >= static_cast<int>(all.size()))
      return fallback("no device " + std::to_string(pick) + ": the devices are numbered 0 to " +
                      std::to_string(all.size() - 1) + " (feaprep devices lists them)");
    if (pick < 0) {
      pick = 0;
      for (size_t i = 0; i < all.size(); ++i)
        if ((all[i].second.getInfo<CL_DEVICE_TYPE>() & CL_DEVICE_TYPE_GPU) && has_fp64(all[i].second)) {
          pick = static_cast<int>(i);
          break;
        }
    }
    const cl::Device& d = all[pick].second;
    bool fp64 = has_fp64(d);
    if (req.precision == "double" && !fp64)
      return fallback(trim(d.getInfo<CL_DEVICE_NAME>()) + " has no double precision (cl_khr_fp64)");
    if (req.precision == "float") fp64 = false;
    // FEAPREP_OPENCL_OPTIONS: extra program build options (for experiments, and for the test
    // that a failed build falls back)
    const char* extra = std::getenv("FEAPREP_OPENCL_OPTIONS");
    return std::make_unique<OpenClBackend>(d, req.threads, fp64, extra ? extra : "");
  } catch (const cl::Error& e) {
    return fallback(e.err() == -1001 ? "no OpenCL platform is installed" : cl_error_text(e));
  } catch (const std::runtime_error& e) {
    return fallback(e.what());
  }
}

}  // namespace feaprep::kernels
