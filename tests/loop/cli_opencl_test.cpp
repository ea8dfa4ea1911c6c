// cli_opencl_test: `feaprep simplify --backend opencl|auto` and `feaprep devices` as a user runs
// them (issue 6): the OpenCL mesh is the CPU mesh byte for byte, a pass cut into batches for a
// small device too, and passes streamed to the device as the host gathers them, and every way OpenCL can be missing or fail ends in the CPU backend with a
// one-line notice, the same mesh and exit 0: no ICD at all, a device number that is not there,
// a kernel build that fails (a bad build option), a device whose memory runs out mid-run.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>

#include <nlohmann/json.hpp>

#include "support/opencl.h"
#include "support/run.h"

namespace feaprep::test {
namespace {

const std::string kFandisk = std::string(FEAPREP_SOURCE_DIR) + "/tests/data/parts/fandisk.obj";

// simplify fandisk into d/name with `args` (and `env` before the command); returns the run
RunResult simplify(const ScratchDir& d, const std::string& name, const std::string& args, const std::string& env = "") {
  return run(env + " " + quote(FEAPREP_EXE) + " simplify " + quote(kFandisk) + " " + quote(d / name) +
             " --zone 1.3% --volume-tol 100% --json " + args);
}

// The CPU backend's mesh, the reference of every case.
std::string cpu_mesh(const ScratchDir& d) {
  const RunResult r = simplify(d, "cpu.off", "--backend cpu");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.err, "");
  return slurp(d / "cpu.off");
}

// The CPU backend's mesh of the passes over the whole surface only (--parts 1), whose sizes are
// known (1,622, 1,290, 959, 683, 530 candidates, then fewer); *passes: how many there were.
std::string cpu_mesh_one_part(const ScratchDir& d, int* passes = nullptr) {
  const RunResult r = simplify(d, "cpu1.off", "--backend cpu --parts 1");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  if (passes) *passes = r.exit_code == 0 ? nlohmann::json::parse(r.out)["passes"].get<int>() : 0;
  return slurp(d / "cpu1.off");
}

TEST(CliOpenCl, DevicesListsWhatTheBackendCanUse) {
  FEAPREP_NEED_OPENCL(FEAPREP_EXE);
  const RunResult r = run(quote(FEAPREP_EXE) + " devices --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  ASSERT_FALSE(j.empty());
  EXPECT_EQ(j[0]["index"].get<int>(), 0);
  EXPECT_FALSE(j[0]["name"].get<std::string>().empty());
  EXPECT_GT(j[0]["compute_units"].get<int>(), 0);
  const RunResult text = run(quote(FEAPREP_EXE) + " devices");
  ASSERT_EQ(text.exit_code, 0);
  EXPECT_NE(text.out.find(j[0]["name"].get<std::string>()), std::string::npos) << text.out;
}

TEST(CliOpenCl, OpenClAndAutoGiveTheCpuMesh) {
  FEAPREP_NEED_OPENCL(FEAPREP_EXE);
  ScratchDir d;
  const std::string reference = cpu_mesh(d);
  for (const char* kind : {"opencl", "auto"}) {
    const RunResult r = simplify(d, "cl.off", std::string("--backend ") + kind);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_EQ(r.err, "") << "no notice expected: the device is there";
    const auto j = nlohmann::json::parse(r.out);
    EXPECT_EQ(j["backend"], "opencl");
    EXPECT_FALSE(j["device"].get<std::string>().empty());
    EXPECT_TRUE(slurp(d / "cl.off") == reference) << "--backend " << kind << " differs from cpu";
  }
}

TEST(CliOpenCl, BatchesForASmallDeviceGiveTheSameMesh) {
  FEAPREP_NEED_OPENCL(FEAPREP_EXE);
  ScratchDir d;
  const std::string reference = cpu_mesh(d);
  // the zone table (6,475 zones, 207 KB) fits; fandisk's first passes (ring data 233 KB) do not
  // and are cut into batches
  const RunResult r = simplify(d, "cl.off", "--backend opencl", "FEAPREP_OPENCL_MAX_BUFFER_BYTES=210000");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.err, "");
  EXPECT_TRUE(slurp(d / "cl.off") == reference);
}

TEST(CliOpenCl, StreamedPassesGiveTheSameMesh) {
  FEAPREP_NEED_OPENCL(FEAPREP_EXE);
  ScratchDir d;
  const std::string reference = cpu_mesh_one_part(d);
  // stretches of 400 candidates: fandisk's first passes (1,622, 1,290, 959, 683 and 530
  // candidates) are handed to the device in 5, 4, 3, 2 and 2 stretches as the host fills them,
  // through the backend's own buffers (PoCL works in place unless asked to stream)
  const RunResult r = simplify(d, "cl.off", "--backend opencl --parts 1", "FEAPREP_OPENCL_STREAM=400");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.err, "");
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["backend"], "opencl");
  EXPECT_EQ(j["passes_streamed"].get<int>(), 5);
  EXPECT_TRUE(slurp(d / "cl.off") == reference) << "streamed passes differ from cpu";
  // a pass that does not fit the device's buffers in one batch is not streamed: batches instead
  const RunResult small =
      simplify(d, "cl.off", "--backend opencl --parts 1", "FEAPREP_OPENCL_STREAM=400 FEAPREP_OPENCL_MAX_BUFFER_BYTES=210000");
  ASSERT_EQ(small.exit_code, 0) << small.err;
  EXPECT_EQ(small.err, "");
  EXPECT_LT(nlohmann::json::parse(small.out)["passes_streamed"].get<int>(), 5);
  EXPECT_TRUE(slurp(d / "cl.off") == reference) << "batches with streaming asked for differ from cpu";
  // streaming off (the default on PoCL)
  const RunResult off = simplify(d, "cl.off", "--backend opencl");
  ASSERT_EQ(off.exit_code, 0) << off.err;
  EXPECT_EQ(nlohmann::json::parse(off.out)["passes_streamed"].get<int>(), 0);
}

// On a device in host memory (PoCL) the CPU backend evaluates the passes of under 1,000
// candidates (FEAPREP_OPENCL_HOST_BELOW; the suite's OpenCL tests set it to 0, so that every
// pass runs on the device): the same mesh, and the JSON counts those passes.
TEST(CliOpenCl, SmallPassesOnTheCpuGiveTheSameMesh) {
  FEAPREP_NEED_OPENCL(FEAPREP_EXE);
  ScratchDir d;
  int passes = 0;
  const std::string reference = cpu_mesh_one_part(d, &passes);  // 1,622, 1,290, then under 1,000
  ASSERT_GT(passes, 3);
  struct Case {
    const char* env;
    int on_host;
  };
  for (const Case& c : {Case{"env -u FEAPREP_OPENCL_HOST_BELOW", passes - 2}, Case{"FEAPREP_OPENCL_HOST_BELOW=0", 0},
                        Case{"FEAPREP_OPENCL_HOST_BELOW=1291", passes - 1}, Case{"FEAPREP_OPENCL_HOST_BELOW=99999", passes}}) {
    SCOPED_TRACE(c.env);
    const RunResult r = simplify(d, "cl.off", "--backend opencl --parts 1", c.env);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_EQ(r.err, "");
    const auto j = nlohmann::json::parse(r.out);
    EXPECT_EQ(j["backend"], "opencl");
    EXPECT_EQ(j["passes"].get<int>(), passes);
    EXPECT_EQ(j["passes_on_host"].get<int>(), c.on_host);
    EXPECT_TRUE(slurp(d / "cl.off") == reference) << "differs from cpu";
  }
  // the verbose pass table marks them
  const RunResult v = run("env -u FEAPREP_OPENCL_HOST_BELOW " + quote(FEAPREP_EXE) + " simplify " + quote(kFandisk) + " " +
                          quote(d / "v.off") + " --zone 1.3% --volume-tol 100% --backend opencl --parts 1 --verbose");
  ASSERT_EQ(v.exit_code, 0) << v.err;
  int rows = 0;
  for (size_t at = v.out.find("  h\n"); at != std::string::npos; at = v.out.find("  h\n", at + 1)) ++rows;
  EXPECT_EQ(rows, passes - 2) << v.out;
}

// A fallback: exit 0, one notice line on stderr containing `what`, and the CPU mesh.
void expect_fallback(const RunResult& r, const ScratchDir& d, const std::string& reference, const std::string& what) {
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find(what), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("CPU backend"), std::string::npos) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << "one line: " << r.err;
  EXPECT_TRUE(slurp(d / "cl.off") == reference);
}

TEST(CliOpenCl, NoIcdFallsBackToTheCpu) {
  ScratchDir d;
  const std::string reference = cpu_mesh(d);
  // the ICD loader finds its platforms in OCL_ICD_VENDORS: an empty folder, no platform
  std::filesystem::create_directory(d / "no_icds");
  const std::string env = "OCL_ICD_VENDORS=" + quote(d / "no_icds");
  for (const char* kind : {"opencl", "auto"})
    expect_fallback(simplify(d, "cl.off", std::string("--backend ") + kind, env), d, reference,
                    "no OpenCL platform");
  const RunResult list = run(env + " " + quote(FEAPREP_EXE) + " devices");
  EXPECT_EQ(list.exit_code, 0);
  EXPECT_NE(list.out.find("no OpenCL device"), std::string::npos) << list.out;
}

TEST(CliOpenCl, AMissingDeviceNumberFallsBack) {
  FEAPREP_NEED_OPENCL(FEAPREP_EXE);
  ScratchDir d;
  const std::string reference = cpu_mesh(d);
  expect_fallback(simplify(d, "cl.off", "--backend opencl --device 99"), d, reference, "no device 99");
}

TEST(CliOpenCl, AFailedKernelBuildFallsBack) {
  FEAPREP_NEED_OPENCL(FEAPREP_EXE);
  ScratchDir d;
  const std::string reference = cpu_mesh(d);
  expect_fallback(simplify(d, "cl.off", "--backend opencl", "FEAPREP_OPENCL_OPTIONS=-cl-no-such-option"), d,
                  reference, "did not build");
}

TEST(CliOpenCl, ADeviceOutOfMemoryMidRunFallsBack) {
  FEAPREP_NEED_OPENCL(FEAPREP_EXE);
  ScratchDir d;
  const std::string reference = cpu_mesh(d);
  // the backend is made, then the first buffer (the zone table) does not fit
  const RunResult r = simplify(d, "cl.off", "--backend opencl", "FEAPREP_OPENCL_MAX_BUFFER_BYTES=1000");
  expect_fallback(r, d, reference, "OpenCL failed");
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_NE(j["backend_notice"].get<std::string>().find("CPU backend takes over"), std::string::npos);
}

TEST(CliOpenCl, BadBackendOrPrecisionIsACommandLineError) {
  ScratchDir d;
  for (const char* args : {"--backend gpu", "--backend opencl --opencl-precision half"}) {
    const RunResult r = simplify(d, "cl.off", args);
    EXPECT_EQ(r.exit_code, 2) << args;
    EXPECT_FALSE(std::filesystem::exists(d / "cl.off"));
  }
}

}  // namespace
}  // namespace feaprep::test
