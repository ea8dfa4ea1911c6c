// bad_input_test: runs `feaprep simplify IN OUT` on every file listed in catalogue.tsv and checks
// the failure contract (DESIGN.md: "a clear message naming the stage, the file and the reason, a
// non-zero exit, and no half-written output"):
//
//   bad file:  exits normally with a non-zero code; stderr is exactly one line
//              `<stage>: <path>: [<element> <index>: ]<reason>` naming the file, the expected
//              element and index (when the catalogue gives one) and the reason substring;
//              OUT's folder is empty afterwards (no OUT, no temporary left behind).
//   control:   (reason "-") exits 0 and OUT exists and is not empty.
//
// One parameterized test per catalogue row, named after the file (nan_vertex.obj ->
// Files/BadInput.Simplify/nan_vertex_obj), plus one test checking the catalogue itself.
//
// FEAPREP_EXE and BAD_INPUT_DIR come from CMake as compile definitions; the environment variable
// FEAPREP_EXE, when set, overrides the binary (e.g. reference_feaprep.py, the Python model of
// the contract the catalogue was checked with).
#include <gtest/gtest.h>

#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#ifndef FEAPREP_EXE
#error "FEAPREP_EXE must be defined (path of the feaprep binary)"
#endif
#ifndef BAD_INPUT_DIR
#error "BAD_INPUT_DIR must be defined (tests/bad_input in the source tree)"
#endif

namespace {

namespace fs = std::filesystem;

// One row of catalogue.tsv.
struct Case {
  std::string file;         // name inside files/
  std::string reason;       // substring expected in the message; "-": control, must succeed
  std::string element;      // "face", "vertex" or "-" (not checked)
  long long index = -1;     // 0-based; -1 with element "-"
  std::string description;  // the defect and why it is found first
  int line = 0;             // line in catalogue.tsv, for messages
  std::string command = "simplify";  // "simplify" (files/, catalogue.tsv) or "mesh" (files_mesh/)
  fs::path dir;             // the folder holding the file

  bool good() const { return reason == "-"; }
};

// So that a failing parameter prints as its file name rather than as bytes.
void PrintTo(const Case& c, std::ostream* os) { *os << c.file; }

fs::path bad_input_dir() { return fs::path(BAD_INPUT_DIR); }
fs::path files_dir() { return bad_input_dir() / "files"; }
fs::path catalogue_path() { return bad_input_dir() / "catalogue.tsv"; }
fs::path mesh_files_dir() { return bad_input_dir() / "files_mesh"; }
fs::path mesh_catalogue_path() { return bad_input_dir() / "catalogue_mesh.tsv"; }

// Rows named zeros_<N>mb.<ext> are made by the test (N MiB of zero bytes), not committed.
long generated_mib(const std::string& file) {
  long n = 0;
  char ext[16] = {};
  if (std::sscanf(file.c_str(), "zeros_%ldmb.%15s", &n, ext) == 2 && n > 0) return n;
  return 0;
}

std::string feaprep_exe() {
  const char* env = std::getenv("FEAPREP_EXE");
  return (env != nullptr && *env != '\0') ? std::string(env) : std::string(FEAPREP_EXE);
}

// Problems found while loading the catalogue; reported by BadInputCatalogue.Loads (the loader
// runs during test registration, where a failure cannot be reported directly).
std::vector<std::string>& catalogue_errors() {
  static std::vector<std::string> errors;
  return errors;
}

std::vector<std::string> split_tabs(const std::string& line) {
  std::vector<std::string> fields;
  std::string::size_type start = 0;
  while (true) {
    auto tab = line.find('\t', start);
    fields.push_back(line.substr(start, tab == std::string::npos ? tab : tab - start));
    if (tab == std::string::npos) return fields;
    start = tab + 1;
  }
}

std::vector<Case> load_catalogue(const fs::path& tsv, const fs::path& dir, const std::string& command) {
  std::vector<Case> cases;
  std::ifstream in(tsv);
  if (!in) {
    catalogue_errors().push_back("cannot open " + tsv.string());
    return cases;
  }
  std::string line;
  int number = 0;
  while (std::getline(in, line)) {
    ++number;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty() || line[0] == '#') continue;
    auto f = split_tabs(line);
    std::string where = tsv.filename().string() + ":" + std::to_string(number) + ": ";
    if (f.size() != 5) {
      catalogue_errors().push_back(where + "expected 5 tab-separated fields, got " +
                                   std::to_string(f.size()));
      continue;
    }
    Case c;
    c.file = f[0];
    c.reason = f[1];
    c.element = f[2];
    c.description = f[4];
    c.line = number;
    c.command = command;
    c.dir = dir;
    char* end = nullptr;
    errno = 0;
    c.index = std::strtoll(f[3].c_str(), &end, 10);
    if (f[3].empty() || *end != '\0' || errno != 0) {
      catalogue_errors().push_back(where + "index is not an integer: '" + f[3] + "'");
      continue;
    }
    cases.push_back(c);
  }
  return cases;
}

const std::vector<Case>& catalogue() {
  static const std::vector<Case> cases = load_catalogue(catalogue_path(), files_dir(), "simplify");
  return cases;
}
const std::vector<Case>& mesh_catalogue() {
  static const std::vector<Case> cases = load_catalogue(mesh_catalogue_path(), mesh_files_dir(), "mesh");
  return cases;
}
std::vector<Case> all_cases() {
  std::vector<Case> all = catalogue();
  all.insert(all.end(), mesh_catalogue().begin(), mesh_catalogue().end());
  return all;
}

// Test name from a file name: gtest allows only [A-Za-z0-9_].
std::string test_name(const std::string& file) {
  std::string name;
  for (char ch : file) {
    bool ok = (ch >= 'a' && ch <= 'z') || (ch >= 'A' && ch <= 'Z') || (ch >= '0' && ch <= '9');
    name += ok ? ch : '_';
  }
  return name.empty() ? std::string("unnamed") : name;
}

std::string shell_quote(const std::string& s) {
  std::string q = "'";
  for (char ch : s) {
    if (ch == '\'')
      q += "'\\''";
    else
      q += ch;
  }
  return q + "'";
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::vector<std::string> entries_of(const fs::path& dir) {
  std::vector<std::string> names;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir, ec)) names.push_back(e.path().filename());
  return names;
}

std::string join(const std::vector<std::string>& v) {
  std::string s;
  for (const auto& x : v) s += (s.empty() ? "" : ", ") + x;
  return s;
}

struct RunResult {
  bool exited = false;  // false: killed by a signal (a crash is never an acceptable answer)
  int code = -1;        // exit code when exited, signal number otherwise
  std::string out, err;
};

// Runs `feaprep COMMAND in out` with stdout and stderr captured in files under logs/.
RunResult run_command(const std::string& command, const fs::path& in, const fs::path& out, const fs::path& logs) {
  fs::path out_log = logs / "stdout.txt", err_log = logs / "stderr.txt";
  std::string cmd = shell_quote(feaprep_exe()) + " " + command + " " + shell_quote(in.string()) + " " +
                    shell_quote(out.string()) + " </dev/null >" + shell_quote(out_log.string()) +
                    " 2>" + shell_quote(err_log.string());
  int status = std::system(cmd.c_str());
  RunResult r;
  if (status == -1) {
    r.err = std::string("system() failed: ") + std::strerror(errno);
    return r;
  }
  if (WIFEXITED(status)) {
    r.exited = true;
    r.code = WEXITSTATUS(status);
  } else if (WIFSIGNALED(status)) {
    r.code = WTERMSIG(status);
  }
  r.out = slurp(out_log);
  r.err = slurp(err_log);
  return r;
}

class BadInput : public ::testing::TestWithParam<Case> {
 protected:
  void SetUp() override {
    std::string exe = feaprep_exe();
    ASSERT_EQ(access(exe.c_str(), X_OK), 0) << "feaprep binary not executable: " << exe;
    std::string tmpl = ::testing::TempDir() + "feaprep_bad_input_XXXXXX";
    std::vector<char> buf(tmpl.begin(), tmpl.end());
    buf.push_back('\0');
    ASSERT_NE(mkdtemp(buf.data()), nullptr) << "mkdtemp " << tmpl << ": " << std::strerror(errno);
    work_ = fs::path(buf.data());
    out_dir_ = work_ / "out";  // OUT's folder: holds nothing but what feaprep writes
    logs_ = work_ / "logs";
    fs::create_directories(out_dir_);
    fs::create_directories(logs_);
  }
  void TearDown() override {
    if (work_.empty()) return;
    if (HasFailure()) {
      std::cout << "[ kept     ] " << work_.string() << "\n";
    } else {
      std::error_code ec;
      fs::remove_all(work_, ec);
    }
  }

  fs::path work_, out_dir_, logs_;
};

TEST_P(BadInput, FailsCleanly) {
  const Case& c = GetParam();
  SCOPED_TRACE(c.command + " catalogue line " + std::to_string(c.line) + ": " + c.file + ": " + c.description);
  fs::path in = c.dir / c.file;
  if (const long mib = generated_mib(c.file)) {
    fs::create_directories(work_ / "in");
    in = work_ / "in" / c.file;
    std::ofstream zeros(in, std::ios::binary);
    const std::vector<char> block(1 << 20, 0);
    for (long i = 0; i < mib; ++i) zeros.write(block.data(), static_cast<std::streamsize>(block.size()));
  }
  const fs::path out = out_dir_ / (c.command == "mesh" ? "out.vtu" : "out.stl");

  RunResult r = run_command(c.command, in, out, logs_);
  const std::string shown = "\n  stderr: [" + r.err + "]\n  stdout: [" + r.out + "]";
  ASSERT_TRUE(r.exited) << "feaprep was killed by signal " << r.code << shown;

  if (c.good()) {
    EXPECT_EQ(r.code, 0) << "a valid input must succeed" << shown;
    std::error_code ec;
    EXPECT_TRUE(fs::is_regular_file(out, ec)) << "no output written to " << out << shown;
    if (fs::is_regular_file(out, ec)) {
      EXPECT_GT(fs::file_size(out, ec), 0u) << "empty output";
    }
    return;
  }

  EXPECT_NE(r.code, 0) << "bad input must exit non-zero" << shown;
  EXPECT_NE(r.code, 126) << "exit 126/127 means the shell could not run feaprep" << shown;
  EXPECT_NE(r.code, 127) << "exit 126/127 means the shell could not run feaprep" << shown;

  // No OUT and no temporary in OUT's folder.
  EXPECT_TRUE(entries_of(out_dir_).empty())
      << "OUT's folder must be empty after a failure, holds: " << join(entries_of(out_dir_));

  // Exactly one line on stderr.
  ASSERT_FALSE(r.err.empty()) << "nothing on stderr" << shown;
  EXPECT_EQ(r.err.back(), '\n') << "stderr line not terminated" << shown;
  std::string line = r.err.back() == '\n' ? r.err.substr(0, r.err.size() - 1) : r.err;
  ASSERT_EQ(line.find('\n'), std::string::npos) << "stderr must be exactly one line" << shown;
  EXPECT_EQ(line.find("internal error"), std::string::npos) << shown;

  // `<stage>: <path>: [<element> <index>: ]<reason>`
  auto colon = line.find(": ");
  ASSERT_NE(colon, std::string::npos) << "no '<stage>: ' prefix: " << line;
  std::string stage = line.substr(0, colon);
  EXPECT_FALSE(stage.empty()) << line;
  EXPECT_EQ(stage.find(' '), std::string::npos) << "stage should be one word: " << line;

  const std::string name_colon = c.file + ": ";
  auto at = line.find(name_colon, colon + 2);
  ASSERT_NE(at, std::string::npos) << "message does not name the file '" << c.file
                                   << "' followed by ': ': " << line;
  std::string rest = line.substr(at + name_colon.size());

  if (c.element != "-") {
    std::string where = c.element + " " + std::to_string(c.index) + ": ";
    EXPECT_TRUE(rest.starts_with(where))
        << "expected '" << where << "' right after the file name: " << line;
  }
  EXPECT_NE(rest.find(c.reason), std::string::npos)
      << "expected reason '" << c.reason << "' after the file name: " << line;
}

INSTANTIATE_TEST_SUITE_P(Files, BadInput, ::testing::ValuesIn(all_cases()),
                         [](const ::testing::TestParamInfo<Case>& info) {
                           return (info.param.command == "mesh" ? "mesh_" : "") + test_name(info.param.file);
                         });
// An unreadable catalogue gives no parameters; BadInputCatalogue.Loads says why.
GTEST_ALLOW_UNINSTANTIATED_PARAMETERIZED_TEST(BadInput);

// The catalogue itself: well formed, covers every reason, matches files/ exactly.
TEST(BadInputCatalogue, Loads) {
  for (const auto& e : catalogue_errors()) ADD_FAILURE() << e;
  const auto& cases = catalogue();

  const std::vector<std::string> reasons = {
      "cannot open",         "unsupported format",       "no faces",
      "not finite",          "index out of range",       "repeated vertex",
      "zero-area face",      "non-manifold edge",        "inconsistent orientation",
      "non-manifold vertex", "oriented inward",          "truncated",
      "triangle count",      "duplicate face",           "fewer than three vertices",
      "goes on after",       "PLY header line 3",          "bytes after the last element"};
  std::map<std::string, int> per_reason;
  std::set<std::string> names, test_names;
  int bad = 0, good = 0;
  for (const auto& c : cases) {
    std::string where = "catalogue.tsv:" + std::to_string(c.line) + ": " + c.file + ": ";
    EXPECT_TRUE(names.insert(c.file).second) << where << "listed twice";
    EXPECT_TRUE(test_names.insert(test_name(c.file)).second) << where << "test name clash";
    EXPECT_TRUE(c.element == "-" || c.element == "face" || c.element == "vertex" || c.element == "line")
        << where << "element '" << c.element << "'";
    EXPECT_EQ(c.element == "-", c.index == -1) << where << "index goes with element";
    if (c.good()) {
      ++good;
      EXPECT_EQ(c.element, "-") << where << "a control names no element";
    } else {
      ++bad;
      ++per_reason[c.reason];
    }
    std::error_code ec;
    bool exists = fs::exists(files_dir() / c.file, ec);
    if (c.reason == "cannot open" || generated_mib(c.file))
      EXPECT_FALSE(exists) << where << "must not exist (absent or generated by the test)";
    else
      EXPECT_TRUE(exists) << where << "missing from files/";
  }
  for (const auto& r : reasons) EXPECT_GE(per_reason[r], 1) << "no file for reason '" << r << "'";
  EXPECT_GE(bad, 30);  // issue 7: at least 30 catalogued bad inputs (with the mesh catalogue, more)
  EXPECT_GE(good, 2);
  EXPECT_TRUE(names.count("good_octahedron.off")) << "control good_octahedron.off";
  EXPECT_TRUE(names.count("good_square.obj")) << "control good_square.obj";

  std::error_code ec;
  for (const auto& e : fs::directory_iterator(files_dir(), ec))
    EXPECT_TRUE(names.count(e.path().filename())) << e.path() << " is not in catalogue.tsv";
  EXPECT_FALSE(ec) << files_dir() << ": " << ec.message();
}

// The mesh catalogue: closed solids only; open, self-intersecting and overlapping ones refused.
TEST(BadInputCatalogue, MeshLoads) {
  std::set<std::string> names, reasons;
  for (const auto& c : mesh_catalogue()) {
    names.insert(c.file);
    reasons.insert(c.reason);
    EXPECT_TRUE(fs::is_regular_file(mesh_files_dir() / c.file)) << c.file;
  }
  for (const char* r : {"only a closed solid", "intersects itself"}) EXPECT_TRUE(reasons.count(r)) << r;
  for (const auto& e : fs::directory_iterator(mesh_files_dir()))
    EXPECT_TRUE(names.count(e.path().filename())) << e.path() << " is not in catalogue_mesh.tsv";
}

}  // namespace

// ---------------------------------------------------------------------------------------
// Bad study files: `feaprep solve STUDY` on every row of studies.tsv (make_studies.py),
// run in a scratch copy of studies/ so that nothing lands in the source tree.
//
//   bad study: exit code 1 (docs/bad-input.md); stderr is one line naming the study file,
//              "line N: " when the row gives a line, the key or table, and the reason;
//              the folder holds nothing new afterwards (no result, no temporary).
//   control:   exits 0 and writes its [output] file.
namespace {

struct StudyCase {
  std::string file, reason, key, description;
  long long line = -1;
  int row = 0;
  bool good() const { return reason == "-"; }
};
void PrintTo(const StudyCase& c, std::ostream* os) { *os << c.file; }

fs::path studies_dir() { return bad_input_dir() / "studies"; }

std::vector<StudyCase> load_studies() {
  std::vector<StudyCase> cases;
  std::ifstream in(bad_input_dir() / "studies.tsv");
  if (!in) {
    catalogue_errors().push_back("cannot open studies.tsv");
    return cases;
  }
  std::string line;
  int number = 0;
  while (std::getline(in, line)) {
    ++number;
    if (line.empty() || line[0] == '#') continue;
    const auto f = split_tabs(line);
    if (f.size() != 5) {
      catalogue_errors().push_back("studies.tsv:" + std::to_string(number) + ": expected 5 fields");
      continue;
    }
    StudyCase c{f[0], f[1], f[2], f[4], std::strtoll(f[3].c_str(), nullptr, 10), number};
    cases.push_back(c);
  }
  return cases;
}

const std::vector<StudyCase>& studies() {
  static const std::vector<StudyCase> cases = load_studies();
  return cases;
}

class StudyFixture : public ::testing::TestWithParam<StudyCase> {
 protected:
  void SetUp() override {
    std::string tmpl = ::testing::TempDir() + "feaprep_bad_study_XXXXXX";
    std::vector<char> buf(tmpl.begin(), tmpl.end());
    buf.push_back('\0');
    ASSERT_NE(mkdtemp(buf.data()), nullptr);
    work_ = fs::path(buf.data());
    fs::create_directories(work_ / "logs");
    fs::create_directories(work_ / "study");
    for (const auto& e : fs::directory_iterator(studies_dir())) fs::copy(e.path(), work_ / "study" / e.path().filename());
  }
  void TearDown() override {
    if (HasFailure()) {
      std::cout << "[ kept     ] " << work_.string() << "\n";
    } else {
      std::error_code ec;
      fs::remove_all(work_, ec);
    }
  }
  fs::path work_;
};

TEST_P(StudyFixture, Solve) {
  const StudyCase& c = GetParam();
  SCOPED_TRACE("studies.tsv:" + std::to_string(c.row) + ": " + c.file + ": " + c.description);
  const fs::path dir = work_ / "study";
  const std::vector<std::string> before = entries_of(dir);
  const std::string cmd = "cd " + shell_quote(dir.string()) + " && " + shell_quote(feaprep_exe()) + " solve " +
                          shell_quote(c.file) + " </dev/null >" + shell_quote((work_ / "logs/out.txt").string()) +
                          " 2>" + shell_quote((work_ / "logs/err.txt").string());
  const int status = std::system(cmd.c_str());
  ASSERT_TRUE(WIFEXITED(status)) << "feaprep was killed";
  const int code = WEXITSTATUS(status);
  const std::string err = slurp(work_ / "logs/err.txt");
  const std::string shown = "\n  stderr: [" + err + "]";
  if (c.good()) {
    EXPECT_EQ(code, 0) << shown;
    EXPECT_TRUE(fs::is_regular_file(dir / "beam_result.vtu")) << shown;
    return;
  }
  EXPECT_EQ(code, 1) << "a bad study exits 1" << shown;
  std::vector<std::string> after = entries_of(dir);
  std::sort(after.begin(), after.end());
  std::vector<std::string> expected = before;
  std::sort(expected.begin(), expected.end());
  EXPECT_EQ(after, expected) << "the study's folder must hold nothing new";
  ASSERT_FALSE(err.empty()) << shown;
  const std::string line = err.substr(0, err.size() - 1);
  EXPECT_EQ(line.find('\n'), std::string::npos) << "stderr must be one line" << shown;
  EXPECT_NE(line.find(c.file + ": "), std::string::npos) << "must name the study file" << shown;
  if (c.line >= 0) {
    EXPECT_NE(line.find(": line " + std::to_string(c.line) + ": "), std::string::npos) << "line" << shown;
  }
  if (c.key != "-") {
    EXPECT_NE(line.find(c.key), std::string::npos) << "must name '" << c.key << "'" << shown;
  }
  EXPECT_NE(line.find(c.reason), std::string::npos) << "reason '" << c.reason << "'" << shown;
}

INSTANTIATE_TEST_SUITE_P(Studies, StudyFixture, ::testing::ValuesIn(studies()),
                         [](const ::testing::TestParamInfo<StudyCase>& info) { return test_name(info.param.file); });
GTEST_ALLOW_UNINSTANTIATED_PARAMETERIZED_TEST(StudyFixture);

// The study catalogue: at least 15 bad studies, the kinds issue 7 names among them, and
// every file of studies/ listed.
TEST(BadStudyCatalogue, CoversTheKinds) {
  std::set<std::string> names;
  int bad = 0;
  for (const auto& c : studies()) {
    names.insert(c.file);
    bad += !c.good();
    EXPECT_TRUE(fs::is_regular_file(studies_dir() / c.file)) << c.file;
  }
  EXPECT_GE(bad, 15);
  for (const char* kind : {"unknown_key.toml", "wrong_type_number.toml", "missing_region.toml",
                           "region_selects_nothing.toml", "load_on_fixed_region.toml", "units_missing.toml"})
    EXPECT_TRUE(names.count(kind)) << kind;
  for (const auto& e : fs::directory_iterator(studies_dir()))
    if (e.path().extension() == ".toml") {
      EXPECT_TRUE(names.count(e.path().filename())) << e.path() << " not in studies.tsv";
    }
}

}  // namespace
