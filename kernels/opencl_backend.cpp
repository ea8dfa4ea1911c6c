// opencl_backend.cpp: the OpenCL backend (issue 6; paper 5.3-5.5). The kernels are in
// candidates.cl, the math they call in collapse_math.h (the same functions the CPU backend
// runs, so both give the same bits). This file: choosing a device, building the program once
// per process, laying the rows out flat in device buffers that are reused across passes, the
// rounds of zone tests, and reading the results back into RowResults.
//
// Any OpenCL error (no platform, no device, a failed build, out of resources, during set-up
// or in the middle of a run) ends in the CPU backend with a one-line notice, never a crash.
#define CL_HPP_TARGET_OPENCL_VERSION 120
#define CL_HPP_MINIMUM_OPENCL_VERSION 120
#define CL_HPP_ENABLE_EXCEPTIONS
#include <CL/opencl.hpp>

#include <algorithm>
#include <cstdlib>
#include <map>
#include <memory>
#include <mutex>
#include <stdexcept>
#include <utility>

#include "kernels/backend.h"

namespace feaprep::kernels {

extern const char* const kOpenClSource;  // opencl_source.cpp (generated)

namespace {

// Zones per work-item of the zone kernel: a first pass's candidates carry a handful each and
// take one work-item; a late candidate's thousands are spread over many.
constexpr int kZoneChunk = 32;
constexpr int kZero = 0;
// Work-group size. A zone work-item holds up to 32 new triangles in private memory (13 KB in
// double); PoCL runs a work-group's items on one thread's stack, and a runtime-chosen size of
// several hundred overflows it.
constexpr int kGroup = 16;
cl::NDRange global_for(int n) { return cl::NDRange((static_cast<size_t>(n) + kGroup - 1) / kGroup * kGroup); }  // a source for clearing counters (must outlive non-blocking writes)

std::string cl_error_text(const cl::Error& e) { return std::string(e.what()) + " (error " + std::to_string(e.err()) + ")"; }

// Every device of every platform, in one numbering. Throws cl::Error from the ICD loader
// (CL_PLATFORM_NOT_FOUND_KHR, -1001, when no platform is installed).
std::vector<std::pair<cl::Platform, cl::Device>> all_devices() {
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

// A device buffer that grows (by half again) and is otherwise reused from pass to pass.
struct Buffer {
  cl::Buffer buf;
  size_t bytes = 0;
  template <class T>
  void fit(const cl::Context& ctx, size_t count) {
    const size_t need = std::max<size_t>(1, count) * sizeof(T);
    if (need <= bytes) return;
    bytes = need + need / 2;
    buf = cl::Buffer(ctx, CL_MEM_READ_WRITE, bytes);
  }
};

class OpenClBackend final : public Backend {
 public:
  OpenClBackend(const cl::Device& device, int threads, const std::string& extra_options)
      : device_(device), cpu_(make_cpu_backend(threads)) {
    name_ = trim(device.getInfo<CL_DEVICE_NAME>());
    const std::string options = "-cl-std=CL1.2" + (extra_options.empty() ? "" : " " + extra_options);
    Built b = build_program(device, options);
    ctx_ = b.context;
    queue_ = cl::CommandQueue(ctx_, device);
    edges_ = cl::Kernel(b.program, "edges");
    zones_ = cl::Kernel(b.program, "zones");
    conclude_ = cl::Kernel(b.program, "conclude");
  }

  void start_run(const ZoneTable& zones) override {
    if (fallen_back()) return;
    try {
      sphere_.fit<double>(ctx_, 4 * static_cast<size_t>(zones.count));
      if (zones.count > 0)
        queue_.enqueueWriteBuffer(sphere_.buf, CL_TRUE, 0, 4 * sizeof(double) * zones.count, zones.sphere);
    } catch (const cl::Error& e) {
      fall_back("uploading the zone table: " + cl_error_text(e));
    }
  }

  void evaluate(const std::vector<CandidateRow>& rows, const ZoneTable& zones, const EvalOptions& options,
                std::vector<RowResult>* results) override {
    if (!fallen_back()) {
      try {
        run(rows, options, results);
        return;
      } catch (const cl::Error& e) {
        fall_back(cl_error_text(e));
      }
    }
    cpu_->evaluate(rows, zones, options, results);
  }

  std::string name() const override { return "opencl"; }
  std::string device() const override { return name_; }
  std::string notice() const override { return notice_; }
  int threads_used() const override { return cpu_->threads_used(); }

 private:
  bool fallen_back() const { return !notice_.empty(); }
  void fall_back(const std::string& why) {
    notice_ = "OpenCL failed on " + name_ + " (" + why + "); the CPU backend takes over";
  }

  // The pass on the device: flatten, edges, rounds of zones + conclude, read back.
  void run(const std::vector<CandidateRow>& rows, const EvalOptions& options, std::vector<RowResult>* results) {
    // 1. the rows, flat: candidate i of row r is row_base[r] + c
    std::vector<int> row_base(rows.size() + 1, 0);
    for (size_t r = 0; r < rows.size(); ++r) row_base[r + 1] = row_base[r] + rows[r].size();
    const int n = row_base.back();
    results->resize(rows.size());
    if (n == 0) {
      for (size_t r = 0; r < rows.size(); ++r) (*results)[r] = RowResult{};
      return;
    }
    cand_n_.resize(n);
    cand_open_.resize(n);
    cand_allowed_.resize(n);
    cand_ring_.resize(n);
    cand_zone_.resize(n + 1);
    size_t ring_total = 0, zone_total = 0;
    for (size_t r = 0; r < rows.size(); ++r) {
      ring_total += rows[r].ring.size();
      zone_total += rows[r].zone_id.size();
    }
    pos_.resize(3 * static_cast<size_t>(n));
    ring_.resize(ring_total);
    zone_id_.resize(zone_total);
    zone_hint_.resize(zone_total);
    size_t ring_at = 0, zone_at = 0;
    for (size_t r = 0; r < rows.size(); ++r) {
      const CandidateRow& row = rows[r];
      const int b = row_base[r], k = row.size(), v = row.valence;
      for (int c = 0; c < k; ++c) {
        cand_n_[b + c] = v;
        cand_ring_[b + c] = static_cast<int>(ring_at + 3 * static_cast<size_t>(v) * c);
        cand_zone_[b + c] = static_cast<int>(zone_at) + row.zone_begin[c];
      }
      std::copy(row.open.begin(), row.open.end(), cand_open_.begin() + b);
      std::copy(row.allowed.begin(), row.allowed.end(), cand_allowed_.begin() + b);
      std::copy(row.position.begin(), row.position.end(), pos_.begin() + 3 * static_cast<size_t>(b));
      std::copy(row.ring.begin(), row.ring.end(), ring_.begin() + ring_at);
      std::copy(row.zone_id.begin(), row.zone_id.end(), zone_id_.begin() + zone_at);
      std::copy(row.zone_hint.begin(), row.zone_hint.end(), zone_hint_.begin() + zone_at);
      ring_at += row.ring.size();
      zone_at += row.zone_id.size();
    }
    cand_zone_[n] = static_cast<int>(zone_total);

    // 2. upload (the host vectors are members: they outlive the non-blocking writes)
    upload(b_cand_n_, cand_n_);
    upload(b_cand_open_, cand_open_);
    upload(b_cand_allowed_, cand_allowed_);
    upload(b_cand_ring_, cand_ring_);
    upload(b_cand_zone_, cand_zone_);
    upload(b_pos_, pos_);
    upload(b_ring_, ring_);
    upload(b_zone_id_, zone_id_);
    upload(b_zone_hint_, zone_hint_);
    b_n_edges_.fit<int>(ctx_, n);
    b_slot_.fit<int>(ctx_, FEAPREP_EDGES_TRIED * static_cast<size_t>(n));
    b_dvol_.fit<double>(ctx_, FEAPREP_EDGES_TRIED * static_cast<size_t>(n));
    b_zones_ok_.fit<cl_uchar>(ctx_, FEAPREP_EDGES_TRIED * static_cast<size_t>(n));
    b_chosen_.fit<int>(ctx_, n);
    b_fail_.fit<int>(ctx_, n);
    b_list_[0].fit<int>(ctx_, n);
    b_list_[1].fit<int>(ctx_, n);
    b_count_[0].fit<int>(ctx_, 1);
    b_count_[1].fit<int>(ctx_, 1);
    b_zone_face_.fit<int>(ctx_, zone_total);
    queue_.enqueueWriteBuffer(b_count_[0].buf, CL_FALSE, 0, sizeof(int), &kZero);

    // 3. edges: one work-item per candidate
    int a = 0;
    edges_.setArg(a++, n);
    for (Buffer* x : {&b_cand_n_, &b_cand_open_, &b_cand_allowed_, &b_cand_ring_, &b_pos_, &b_ring_})
      edges_.setArg(a++, x->buf);
    edges_.setArg(a++, options.cos_max_flip);
    edges_.setArg(a++, options.min_area_ratio);
    for (Buffer* x : {&b_n_edges_, &b_slot_, &b_dvol_, &b_zones_ok_, &b_chosen_, &b_fail_, &b_list_[0]})
      edges_.setArg(a++, x->buf);
    edges_.setArg(a++, b_count_[0].buf);
    queue_.enqueueNDRangeKernel(edges_, cl::NullRange, global_for(n), cl::NDRange(kGroup));

    // 4. rounds: the zone tests of ranked edge `round` for the listed candidates, then conclude
    int listed = 0;
    queue_.enqueueReadBuffer(b_count_[0].buf, CL_TRUE, 0, sizeof(int), &listed);
    // the rounds alternate between two lists (and their counts): conclude writes the next
    for (int round = 0; round < FEAPREP_EDGES_TRIED && listed > 0; ++round) {
      const int cur = round & 1, nxt = cur ^ 1;
      list_.resize(listed);
      queue_.enqueueReadBuffer(b_list_[cur].buf, CL_TRUE, 0, sizeof(int) * listed, list_.data());
      // the list comes in the device's order; sorted, the work-items of a chunked candidate sit
      // together and the results cannot depend on that order anyway (each candidate alone)
      std::sort(list_.begin(), list_.end());
      item_cand_.clear();
      item_zone_.clear();
      for (int i : list_)
        for (int z = cand_zone_[i]; z < cand_zone_[i + 1]; z += kZoneChunk) {
          item_cand_.push_back(i);
          item_zone_.push_back(z);
        }
      upload(b_item_cand_, item_cand_);
      upload(b_item_zone_, item_zone_);
      upload(b_list_[cur], list_);  // sorted
      const int n_items = static_cast<int>(item_cand_.size());
      a = 0;
      zones_.setArg(a++, n_items);
      zones_.setArg(a++, round);
      zones_.setArg(a++, b_item_cand_.buf);
      zones_.setArg(a++, b_item_zone_.buf);
      zones_.setArg(a++, kZoneChunk);
      for (Buffer* x : {&b_cand_n_, &b_cand_open_, &b_cand_ring_, &b_cand_zone_, &b_ring_, &b_slot_, &b_zone_id_,
                        &b_zone_hint_, &sphere_, &b_zone_face_, &b_fail_})
        zones_.setArg(a++, x->buf);
      queue_.enqueueNDRangeKernel(zones_, cl::NullRange, global_for(n_items), cl::NDRange(kGroup));
      queue_.enqueueWriteBuffer(b_count_[nxt].buf, CL_FALSE, 0, sizeof(int), &kZero);
      a = 0;
      conclude_.setArg(a++, listed);
      conclude_.setArg(a++, round);
      for (Buffer* x : {&b_list_[cur], &b_n_edges_, &b_zones_ok_, &b_chosen_, &b_fail_, &b_list_[nxt], &b_count_[nxt]})
        conclude_.setArg(a++, x->buf);
      queue_.enqueueNDRangeKernel(conclude_, cl::NullRange, global_for(listed), cl::NDRange(kGroup));
      queue_.enqueueReadBuffer(b_count_[nxt].buf, CL_TRUE, 0, sizeof(int), &listed);
    }

    // 5. read back and scatter into the rows' results (the CPU backend's layout)
    n_edges_.resize(n);
    slot_.resize(FEAPREP_EDGES_TRIED * static_cast<size_t>(n));
    dvol_.resize(slot_.size());
    zones_ok_.resize(slot_.size());
    chosen_.resize(n);
    zone_face_.resize(zone_total);
    queue_.enqueueReadBuffer(b_n_edges_.buf, CL_FALSE, 0, sizeof(int) * n, n_edges_.data());
    queue_.enqueueReadBuffer(b_slot_.buf, CL_FALSE, 0, sizeof(int) * slot_.size(), slot_.data());
    queue_.enqueueReadBuffer(b_dvol_.buf, CL_FALSE, 0, sizeof(double) * dvol_.size(), dvol_.data());
    queue_.enqueueReadBuffer(b_zones_ok_.buf, CL_FALSE, 0, zones_ok_.size(), zones_ok_.data());
    queue_.enqueueReadBuffer(b_chosen_.buf, CL_FALSE, 0, sizeof(int) * n, chosen_.data());
    queue_.enqueueReadBuffer(b_zone_face_.buf, CL_FALSE, 0, sizeof(int) * zone_total, zone_face_.data());
    queue_.finish();
    for (size_t r = 0; r < rows.size(); ++r) {
      const CandidateRow& row = rows[r];
      RowResult& out = (*results)[r];
      const int b = row_base[r], k = row.size();
      const size_t z_base = static_cast<size_t>(cand_zone_[b]);
      out.candidate.assign(k, CandidateResult{});
      out.zone_face.assign(zone_face_.begin() + z_base, zone_face_.begin() + z_base + row.zone_id.size());
      for (int c = 0; c < k; ++c) {
        const int i = b + c;
        CandidateResult& res = out.candidate[c];
        res.n_edges = n_edges_[i];
        for (int m = 0; m < FEAPREP_EDGES_TRIED; ++m) {
          res.slot[m] = slot_[FEAPREP_EDGES_TRIED * i + m];
          res.dvol[m] = dvol_[FEAPREP_EDGES_TRIED * i + m];
          res.zones_ok[m] = zones_ok_[FEAPREP_EDGES_TRIED * i + m];
        }
        res.chosen = chosen_[i];
        // as the CPU backend: no edge chosen, no zone faces
        if (res.chosen < 0)
          std::fill(out.zone_face.begin() + row.zone_begin[c], out.zone_face.begin() + row.zone_begin[c + 1], -1);
      }
    }
  }

  template <class T>
  void upload(Buffer& b, const std::vector<T>& v) {
    b.fit<T>(ctx_, v.size());
    if (!v.empty()) queue_.enqueueWriteBuffer(b.buf, CL_FALSE, 0, sizeof(T) * v.size(), v.data());
  }

  cl::Device device_;
  std::unique_ptr<Backend> cpu_;  // the fallback
  std::string name_, notice_;
  cl::Context ctx_;
  cl::CommandQueue queue_;
  cl::Kernel edges_, zones_, conclude_;
  Buffer sphere_;
  // the pass's candidates, flat (host side and device side)
  std::vector<int> cand_n_, cand_ring_, cand_zone_, zone_id_, item_cand_, item_zone_, list_;
  std::vector<cl_uchar> cand_open_;
  std::vector<cl_uint> cand_allowed_;
  std::vector<double> pos_, ring_;
  std::vector<cl_char> zone_hint_;
  Buffer b_cand_n_, b_cand_open_, b_cand_allowed_, b_cand_ring_, b_cand_zone_, b_pos_, b_ring_, b_zone_id_,
      b_zone_hint_, b_item_cand_, b_item_zone_;
  // results
  std::vector<int> n_edges_, slot_, chosen_, zone_face_;
  std::vector<double> dvol_;
  std::vector<cl_uchar> zones_ok_;
  Buffer b_n_edges_, b_slot_, b_dvol_, b_zones_ok_, b_chosen_, b_fail_, b_list_[2], b_count_[2],
      b_zone_face_;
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
  if (req.kind == "cpu") return make_cpu_backend(req.threads);
  if (req.kind != "opencl" && req.kind != "auto")
    throw std::invalid_argument("backend '" + req.kind + "': expected cpu, opencl or auto");
  auto fallback = [&](const std::string& why) {
    *notice = "OpenCL backend not available (" + why + "); using the CPU backend";
    return make_cpu_backend(req.threads);
  };
  try {
    const auto all = all_devices();
    if (all.empty()) return fallback("the OpenCL platforms have no devices");
    int pick = req.device;
    if (pick >= static_cast<int>(all.size()))
      return fallback("no device " + std::to_string(pick) + ": there are " + std::to_string(all.size()) +
                      " (feaprep devices lists them)");
    if (pick < 0) {
      pick = 0;
      for (size_t i = 0; i < all.size(); ++i)
        if ((all[i].second.getInfo<CL_DEVICE_TYPE>() & CL_DEVICE_TYPE_GPU) && has_fp64(all[i].second)) {
          pick = static_cast<int>(i);
          break;
        }
    }
    const cl::Device& d = all[pick].second;
    if (!has_fp64(d))
      return fallback(trim(d.getInfo<CL_DEVICE_NAME>()) +
                      " has no double precision (cl_khr_fp64), and the float build is not done yet");
    // FEAPREP_OPENCL_OPTIONS: extra program build options (for experiments, and for the test
    // that a failed build falls back)
    const char* extra = std::getenv("FEAPREP_OPENCL_OPTIONS");
    return std::make_unique<OpenClBackend>(d, req.threads, extra ? extra : "");
  } catch (const cl::Error& e) {
    return fallback(e.err() == -1001 ? "no OpenCL platform is installed" : cl_error_text(e));
  } catch (const std::runtime_error& e) {
    return fallback(e.what());
  }
}

}  // namespace feaprep::kernels
