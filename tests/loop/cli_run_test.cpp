// cli_run_test.cpp: `feaprep run` as a user runs it: complete outputs every iteration, and a
// study whose target cannot be met stops at the iteration limit with a clear message.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include <nlohmann/json.hpp>

#include "tests/fea/fea_parts.h"
#include "tests/support/run.h"

namespace feaprep::test {
namespace {

TEST(CliRun, ImpossibleTargetStopsAtTheLimitWithCompleteOutputs) {
  ScratchDir d;
  write_off(box_surface({10, 1, 1}, {20, 2, 2}), d / "beam.off");
  std::ofstream(d / "study.toml") << R"(
[model]
surface = "beam.off"
[material]
E = 210000.0
nu = 0.3
[[region]]
name = "root"
plane = { point = [0, 0, 0], normal = [1, 0, 0] }
[[region]]
name = "tip"
plane = { point = [10, 0, 0], normal = [1, 0, 0] }
[[fixed]]
region = "root"
[[load]]
region = "tip"
force = [0, 0, -1]
[mesh]
order = 2
size = 0.5
[loop]
target_error = 0.001
max_iterations = 2
)";
  const RunResult r = run(quote(FEAPREP_EXE) + " run " + quote(d / "study.toml") + " -o " + quote(d / "out"));
  EXPECT_EQ(r.exit_code, 3) << r.out << r.err;
  EXPECT_NE(r.out.find("iteration limit (2) reached"), std::string::npos) << r.out;
  const auto report = nlohmann::json::parse(slurp(d / "out/report.json"));
  EXPECT_FALSE(report["converged"].get<bool>());
  ASSERT_EQ(report["iterations"].size(), 2u);
  for (const auto& it : report["iterations"]) {
    EXPECT_TRUE(std::filesystem::exists(d / ("out/" + it["surface"].get<std::string>())));
    EXPECT_TRUE(std::filesystem::exists(d / ("out/" + it["volume"].get<std::string>())));
    EXPECT_GT(it["dofs"].get<long>(), 0);
    EXPECT_GT(it["eta"].get<double>(), 0.001);
    // the volume constraint of the simplifier holds at every iteration (default 0.1%)
    EXPECT_LE(std::abs(it["volume_change"].get<double>()), 0.001 + 1e-12);
  }
  const std::string csv = slurp(d / "out/convergence.csv");
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 3) << csv;
  const std::string pvd = slurp(d / "out/volume.pvd");
  EXPECT_NE(pvd.find("iter_002_volume.vtu"), std::string::npos) << pvd;
  for (const auto& e : std::filesystem::directory_iterator(d / "out"))
    EXPECT_EQ(e.path().string().find(".tmp"), std::string::npos) << e.path();
}

}  // namespace
}  // namespace feaprep::test
