// cli_faults_test.cpp: faults in the middle of `feaprep run` and `feaprep solve` (issue 7).
// Each fault is made real or injected the way it can happen (loop/adaptive.cpp's hooks, a
// signal, a limit); each must give one line on stderr naming the stage, a documented exit
// code, complete iterations left on disk under their real names, no temporaries, and a
// `--resume` that continues.
#include <gtest/gtest.h>

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <thread>

#include <nlohmann/json.hpp>

#include "tests/fea/fea_parts.h"
#include "tests/support/run.h"

namespace feaprep::test {
namespace {

namespace fs = std::filesystem;

// The 10 x 1 x 1 cantilever with 10-node tets of size `size`; [loop] target 0.01, which the
// second iteration of a size-0.5 start misses (its mesh is about 40,000 tets: seconds).
void write_study(const ScratchDir& d, double size = 0.5, int max_iterations = 2) {
  write_off(box_surface({10, 1, 1}, {20, 2, 2}), d / "beam.off");
  std::ofstream(d / "study.toml") << "[model]\nsurface = \"beam.off\"\n[units]\nlength = \"mm\"\nforce = \"N\"\n"
                                     "[material]\nE = 210000.0\nnu = 0.3\n"
                                     "[[region]]\nname = \"root\"\nplane = { point = [0, 0, 0], normal = [1, 0, 0] }\n"
                                     "[[region]]\nname = \"tip\"\nplane = { point = [10, 0, 0], normal = [1, 0, 0] }\n"
                                     "[[fixed]]\nregion = \"root\"\n[[load]]\nregion = \"tip\"\nforce = [0, 0, -1]\n"
                                     "[mesh]\norder = 2\nsize = "
                                  << size << "\n[loop]\ntarget_error = 0.01\nmax_iterations = " << max_iterations << "\n";
}

std::vector<std::string> temporaries(const std::string& dir) {
  std::vector<std::string> t;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir, ec))
    if (e.path().filename().string().find(".tmp") != std::string::npos) t.push_back(e.path().filename());
  return t;
}

// The iterations report.json lists as complete; each must have its files.
size_t complete_iterations(const std::string& out) {
  if (!fs::exists(out + "/report.json")) return 0;
  const auto report = nlohmann::json::parse(slurp(out + "/report.json"));
  for (const auto& it : report["iterations"]) {
    char name[32];
    std::snprintf(name, sizeof name, "/iter_%03d_", it["iteration"].get<int>());
    for (const char* f : {"state.bin", "volume.vtu", "surface.vtp", "radii.txt"})
      EXPECT_TRUE(fs::exists(out + name + f)) << name << f << " listed complete but missing";
  }
  return report["iterations"].size();
}

// stderr holds exactly one line.
void expect_one_line(const std::string& err) {
  ASSERT_FALSE(err.empty());
  EXPECT_EQ(err.back(), '\n');
  EXPECT_EQ(err.find('\n'), err.size() - 1) << err;
}

struct Fault {
  const char* name;
  const char* env;     // the hook
  const char* stage;   // the message starts with it
  const char* reason;  // and holds this
};

void PrintTo(const Fault& f, std::ostream* os) { *os << f.name; }

class CliFault : public ::testing::TestWithParam<Fault> {};

TEST_P(CliFault, NamesTheStageKeepsIterationOneAndResumes) {
  const Fault& f = GetParam();
  ScratchDir d;
  write_study(d, 1.0, 2);
  const std::string out = d / "out";
  const std::string cmd = quote(FEAPREP_EXE) + " run " + quote(d / "study.toml") + " -o " + quote(out) + " --quiet";
  const RunResult r = run(std::string(f.env) + " " + cmd);
  EXPECT_EQ(r.exit_code, 1) << r.err;
  expect_one_line(r.err);
  EXPECT_EQ(r.err.rfind(std::string(f.stage) + ": ", 0), 0u) << r.err;
  EXPECT_NE(r.err.find("iteration 2: "), std::string::npos) << r.err;
  EXPECT_NE(r.err.find(f.reason), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("iteration 1 is complete in"), std::string::npos) << r.err;
  EXPECT_EQ(complete_iterations(out), 1u);
  EXPECT_TRUE(temporaries(out).empty());
  // the fault gone, --resume does iteration 2
  const RunResult g = run(cmd + " --resume");
  EXPECT_TRUE(g.exit_code == 0 || g.exit_code == 3) << g.err;
  EXPECT_EQ(complete_iterations(out), 2u);
}

INSTANTIATE_TEST_SUITE_P(
    Faults, CliFault,
    ::testing::Values(Fault{"IndefiniteSystem", "FEAPREP_FAULT_SOLVE=2", "solve", "not positive definite"},
                      Fault{"EstimatorNaN", "FEAPREP_FAULT_ESTIMATE_NAN=2", "estimate", "not finite (eta = nan)"},
                      // iteration 1 writes 10 files (5 of its own, 5 of the report): the 12th
                      // write is iteration 2's second
                      Fault{"DiskFull", "FEAPREP_FAULT_WRITE=12", "write", "no space left on device"},
                      Fault{"TetGen", "FEAPREP_FAULT_TETGEN=100@2", "loop", "TetGen refused"}),
    [](const auto& info) { return std::string(info.param.name); });

// A signal in the middle of iteration 2 (a few seconds of meshing and solving).
void stop_by_signal(int sig, int expected_code, const char* words) {
  ScratchDir d;
  write_study(d);
  const std::string out = d / "out";
  const std::string cmd = quote(FEAPREP_EXE) + " run " + quote(d / "study.toml") + " -o " + quote(out) + " --quiet";
  const pid_t pid = spawn(cmd + " 2>" + quote(d / "err"));
  ASSERT_GT(pid, 0);
  ASSERT_TRUE(wait_for_file(out + "/iter_001_state.bin"));
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  ::kill(pid, sig);
  int status = 0;
  ::waitpid(pid, &status, 0);
  ASSERT_TRUE(WIFEXITED(status)) << "the run must exit by itself, not die of the signal";
  EXPECT_EQ(WEXITSTATUS(status), expected_code);
  const std::string err = slurp(d / "err");
  expect_one_line(err);
  EXPECT_NE(err.find(words), std::string::npos) << err;
  EXPECT_NE(err.find(" during iteration 2: "), std::string::npos) << err;  // names the stage
  EXPECT_NE(err.find("--resume"), std::string::npos) << err;
  EXPECT_EQ(complete_iterations(out), 1u);
  EXPECT_TRUE(temporaries(out).empty());
  const RunResult g = run(cmd + " --resume");
  EXPECT_TRUE(g.exit_code == 0 || g.exit_code == 3) << g.err;
  EXPECT_EQ(complete_iterations(out), 2u);
}

TEST(CliStop, SigtermStopsWithTheStageNamedAndResumeContinues) { stop_by_signal(SIGTERM, 143, "terminated (SIGTERM)"); }
TEST(CliStop, SigintStopsWithTheStageNamedAndResumeContinues) { stop_by_signal(SIGINT, 130, "interrupted (SIGINT)"); }

// --max-time and --max-memory: exit 4, one line, what is listed complete is complete, and
// --resume (without the limit) continues. Where the limit strikes depends on the machine (a
// sanitizer build is slower and larger), so the test asks only that it strikes.
TEST(CliStop, MaxTimeAndMaxMemoryStopCleanly) {
  for (const char* limit : {"--max-time 2", "--max-memory 120M"}) {
    SCOPED_TRACE(limit);
    ScratchDir d;
    write_study(d);
    const std::string out = d / "out";
    const std::string cmd = quote(FEAPREP_EXE) + " run " + quote(d / "study.toml") + " -o " + quote(out) + " --quiet";
    const RunResult r = run(cmd + " " + limit);
    EXPECT_EQ(r.exit_code, 4) << r.err;
    expect_one_line(r.err);
    EXPECT_NE(r.err.find(std::string(limit).substr(0, std::string(limit).find(' '))), std::string::npos) << r.err;
    EXPECT_NE(r.err.find(" during "), std::string::npos) << r.err;
    EXPECT_TRUE(temporaries(out).empty());
    const size_t kept = complete_iterations(out);
    if (kept >= 1) {
      const RunResult g = run(cmd + " --resume");
      EXPECT_TRUE(g.exit_code == 0 || g.exit_code == 3) << g.err;
      EXPECT_EQ(complete_iterations(out), 2u);
    }
  }
  // feaprep solve stops the same way and writes nothing
  ScratchDir d;
  write_study(d, 0.15);
  const RunResult s = run(quote(FEAPREP_EXE) + " solve " + quote(d / "study.toml") + " -o " + quote(d / "r.vtu") +
                          " --max-memory 60M");
  EXPECT_EQ(s.exit_code, 4) << s.err;
  expect_one_line(s.err);
  EXPECT_NE(s.err.find("solve: stopped: --max-memory"), std::string::npos) << s.err;
  EXPECT_FALSE(fs::exists(d / "r.vtu"));
  EXPECT_TRUE(temporaries(d.path.string()).empty());
}

TEST(CliStop, BadLimitsAreCommandLineErrors) {
  ScratchDir d;
  write_study(d);
  for (const char* bad : {"--max-time abc", "--max-time -5", "--max-time 5x", "--max-memory 12Q", "--max-memory 0"}) {
    const RunResult r = run(quote(FEAPREP_EXE) + " run " + quote(d / "study.toml") + " " + bad);
    EXPECT_EQ(r.exit_code, 2) << bad << ": " << r.err;
    EXPECT_NE(r.err.find(std::string(bad).substr(0, std::string(bad).find(' '))), std::string::npos) << r.err;
  }
}

}  // namespace
}  // namespace feaprep::test
