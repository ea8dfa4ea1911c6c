// cli_run_test.cpp: `feaprep run` as a user runs it: complete outputs every iteration, and a
// study whose target cannot be met stops at the iteration limit with a clear message.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include <nlohmann/json.hpp>

#include "tests/fea/fea_parts.h"
#include "tests/support/opencl.h"
#include "tests/support/run.h"

namespace feaprep::test {
namespace {

// A 10 x 1 x 1 cantilever study; `loop` is its [loop] table.
void write_beam_study(const ScratchDir& d, const std::string& loop) {
  write_off(box_surface({10, 1, 1}, {20, 2, 2}), d / "beam.off");
  std::ofstream(d / "study.toml") << R"(
[model]
surface = "beam.off"
[units]
length = "mm"
force = "N"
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
)" << loop;
}

TEST(CliRun, ImpossibleTargetStopsAtTheLimitWithCompleteOutputs) {
  ScratchDir d;
  // (max_elements only keeps the second mesh small: the default let it grow eightfold, which
  // took most of this test's half minute)
  write_beam_study(d, "[loop]\ntarget_error = 0.001\nmax_iterations = 2\nmax_elements = 20000\n");
  const RunResult r = run(quote(FEAPREP_EXE) + " run " + quote(d / "study.toml") + " -o " + quote(d / "out"));
  EXPECT_EQ(r.exit_code, 3) << r.out << r.err;
  EXPECT_NE(r.out.find("iteration limit (2) reached"), std::string::npos) << r.out;
  // not a terminal: plain lines, one per finished stage, no live-line control characters
  EXPECT_EQ(r.out.find('\r'), std::string::npos);
  EXPECT_EQ(r.out.find('\033'), std::string::npos);
  EXPECT_NE(r.out.find("iteration 1: solved"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("iteration 2: meshed"), std::string::npos) << r.out;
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

// An impossible target no longer grows the mesh without bound: the size map is capped at
// [loop] max_elements (the run that found this, 3 iterations at target 0.001 with only the
// 8x growth limit, was killed by the kernel for memory).
TEST(CliRun, AnImpossibleTargetCannotGrowTheMeshBeyondMaxElements) {
  ScratchDir d;
  write_beam_study(d, "[loop]\ntarget_error = 0.001\nmax_iterations = 3\nmax_elements = 5000\n");
  const RunResult r = run(quote(FEAPREP_EXE) + " run " + quote(d / "study.toml") + " -o " + quote(d / "out"));
  EXPECT_EQ(r.exit_code, 3) << r.out << r.err;
  const auto report = nlohmann::json::parse(slurp(d / "out/report.json"));
  ASSERT_EQ(report["iterations"].size(), 3u);
  for (const auto& it : report["iterations"]) {
    EXPECT_TRUE(it["size_map_capped"].get<bool>());
    // TetGen may make many more elements than the map asks for (it spread the beam's root
    // sizes to 57,660 tets for a map of 5,000); the loop meshes again with larger sizes
    EXPECT_LE(it["tets"].get<long>(), 5000 * 3 / 2) << it.dump();
  }
}

// A priori radii per region, and a quantity of interest that must settle too.
TEST(CliRun, RegionZonesSetTheFirstRadiiAndTheQuantityOfInterestMustSettle) {
  ScratchDir d;
  write_beam_study(d, "[loop]\ntarget_error = 0.2\nmax_iterations = 2\nzone = 0.05\n"
                      "region_zones = { root = 0.01 }\nqoi = \"compliance\"\nqoi_tol = 1e-12\n");
  const RunResult r = run(quote(FEAPREP_EXE) + " run " + quote(d / "study.toml") + " -o " + quote(d / "out"));
  EXPECT_EQ(r.exit_code, 3) << r.out << r.err;  // the compliance never settles to 1e-12
  EXPECT_NE(r.out.find("compliance changed by"), std::string::npos) << r.out;
  const auto report = nlohmann::json::parse(slurp(d / "out/report.json"));
  for (const auto& it : report["iterations"]) EXPECT_EQ(it["qoi"].get<double>(), it["compliance"].get<double>());
  // the first radii: 0.01 on the vertices of the root face x = 0, 0.05 elsewhere
  std::ifstream radii(d / "out/iter_001_radii.txt");
  const fea::TriSurface beam = box_surface({10, 1, 1}, {20, 2, 2});
  std::string line;
  size_t i = 0;
  int small = 0;
  while (std::getline(radii, line)) {
    if (line.empty() || line[0] == '#') continue;
    ASSERT_LT(i, beam.points.size());
    const double want = beam.points[i][0] == 0 ? 0.01 : 0.05;
    EXPECT_DOUBLE_EQ(std::stod(line), want) << "vertex " << i;
    small += want == 0.01;
    ++i;
  }
  EXPECT_EQ(i, beam.points.size());
  EXPECT_GT(small, 0);
}

// The loop with the simplifier's kernels on OpenCL (double): every iteration the same as with
// the CPU backend (same surfaces, so the same meshes and answers).
TEST(CliRun, TheOpenClBackendGivesTheSameIterations) {
  FEAPREP_NEED_OPENCL(FEAPREP_EXE);
  ScratchDir d;
  write_beam_study(d, "[loop]\ntarget_error = 0.2\nmax_iterations = 2\nzone = 0.05\n");
  std::string report[2];
  int i = 0;
  for (const char* backend : {"cpu", "opencl"}) {
    const std::string out = d / backend;
    const RunResult r = run(quote(FEAPREP_EXE) + " run " + quote(d / "study.toml") + " -o " + quote(out) +
                            " --quiet --backend " + backend);
    ASSERT_TRUE(r.exit_code == 0 || r.exit_code == 3) << r.out << r.err;
    EXPECT_EQ(r.err, "") << backend;
    EXPECT_TRUE(slurp(out + "/iter_001_surface.vtp").size() > 0);
    EXPECT_TRUE(slurp(d / "cpu/iter_001_surface.vtp") == slurp(out + "/iter_001_surface.vtp")) << backend;
    auto j = nlohmann::json::parse(slurp(out + "/report.json"));
    for (auto& it : j["iterations"]) {  // wall times differ
      it.erase("time");
      it["fit"].erase("seconds");
    }
    report[i++] = j["iterations"].dump();
  }
  EXPECT_EQ(report[0], report[1]);
}

// TetGen refusing a simplified surface: the loop shrinks the radii and simplifies again, and
// reports it; when every retry fails, the error names the iteration and TetGen, exit 1, and
// the iterations completed before stay on disk.
TEST(CliRun, TetGenRefusalsAreRetriedAndReported) {
  ScratchDir d;
  write_beam_study(d, "[loop]\ntarget_error = 0.2\nmax_iterations = 2\n");
  const std::string cmd = quote(FEAPREP_EXE) + " run " + quote(d / "study.toml") + " -o " + quote(d / "out");
  const RunResult r = run("FEAPREP_FAULT_TETGEN=2 " + cmd);
  EXPECT_TRUE(r.exit_code == 0 || r.exit_code == 3) << r.out << r.err;
  EXPECT_NE(r.out.find("TetGen refused the simplified surface"), std::string::npos) << r.out;
  const auto report = nlohmann::json::parse(slurp(d / "out/report.json"));
  ASSERT_GE(report["iterations"].size(), 1u);
  EXPECT_EQ(report["iterations"][0]["tetgen_retries"].get<int>(), 2);

  // TetGen naming faces: only the radii around them shrink (halved), the rest stay
  ScratchDir n;
  write_beam_study(n, "[loop]\ntarget_error = 0.2\nmax_iterations = 1\nzone = 0.05\n");
  const RunResult named = run("FEAPREP_FAULT_TETGEN=1 FEAPREP_FAULT_TETGEN_NAMES=1 " + quote(FEAPREP_EXE) + " run " +
                              quote(n / "study.toml") + " -o " + quote(n / "out"));
  EXPECT_TRUE(named.exit_code == 0 || named.exit_code == 3) << named.out << named.err;
  EXPECT_NE(named.out.find("shrinking the radii around 2 faces it names"), std::string::npos) << named.out;
  const auto rn = nlohmann::json::parse(slurp(n / "out/report.json"));
  const long shrunk = rn["iterations"][0]["tetgen_local_shrinks"].get<long>();
  std::ifstream radii(n / "out/iter_001_radii.txt");
  std::string line;
  long halved = 0, kept = 0;
  while (std::getline(radii, line)) {
    if (line.empty() || line[0] == '#') continue;
    const double r = std::stod(line);
    if (std::abs(r - 0.025) < 1e-12) ++halved;
    else if (std::abs(r - 0.05) < 1e-12) ++kept;
    else ADD_FAILURE() << "radius " << r;
  }
  EXPECT_GT(shrunk, 0);
  EXPECT_EQ(halved, shrunk);
  EXPECT_GT(kept, 10 * halved);  // local: most radii untouched

  ScratchDir e;
  write_beam_study(e, "[loop]\ntarget_error = 0.001\nmax_iterations = 2\nmax_elements = 20000\n");  // small, as above
  const std::string run_e = quote(FEAPREP_EXE) + " run " + quote(e / "study.toml") + " -o " + quote(e / "out");
  // iteration 1 meshes; in iteration 2 every attempt fails (the first and 3 retries)
  const RunResult f = run("FEAPREP_FAULT_TETGEN=100@2 " + run_e);
  EXPECT_EQ(f.exit_code, 1) << f.out << f.err;
  EXPECT_NE(f.err.find("iteration 2: TetGen refused the simplified surface 4 times"), std::string::npos) << f.err;
  const auto partial = nlohmann::json::parse(slurp(e / "out/report.json"));
  EXPECT_EQ(partial["iterations"].size(), 1u);  // iteration 1 is complete and kept
  EXPECT_TRUE(std::filesystem::exists(e / "out/iter_001_volume.vtu"));
  // the fault gone, --resume finishes the study
  const RunResult g = run(run_e + " --resume");
  EXPECT_EQ(g.exit_code, 3) << g.out << g.err;  // the target 0.001 is out of reach
  EXPECT_EQ(nlohmann::json::parse(slurp(e / "out/report.json"))["iterations"].size(), 2u);
}

}  // namespace
}  // namespace feaprep::test
