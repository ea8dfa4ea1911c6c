// invariants_test: every design invariant (DESIGN.md, "Invariants") on every part we have,
// checked with the independent CGAL checker (tests/check), not with the code under test:
//   closed, 2-manifold, outward, free of self-intersections; every original vertex within
//   its zone radius of the output; net volume change within the tolerance; TetGen (its
//   command-line program) tetrahedralizes it; the same output bytes on repeated runs and with
//   1 or 2 threads; and the OpenCL backend's mesh (double) is the CPU's, byte for byte, while
//   its float build keeps every invariant.
// Parts: the bundled ones (tests/data/parts, examples/bracket), two drawn here (a thin wavy
// wall and a part whose zones come from a radii file), and every part of ../shared/data when
// that folder exists (skipped otherwise).
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>

#include <nlohmann/json.hpp>

#include "support/opencl.h"
#include "support/run.h"
#include "support/test_meshes.h"

namespace feaprep::test {
namespace {

namespace fs = std::filesystem;

struct PartCase {
  std::string name;     // test name
  std::string path;     // input file ("" = drawn by the test, see make_input)
  std::string zone;     // --zone
  std::string volume;   // --volume-tol
  bool radii = false;   // per-vertex radii from a file instead of --zone
};
void PrintTo(const PartCase& c, std::ostream* os) { *os << c.name; }

std::string source(const std::string& rel) { return std::string(FEAPREP_SOURCE_DIR) + "/" + rel; }
std::string shared_data(const std::string& name) { return std::string(FEAPREP_SHARED_DATA) + "/" + name; }

// Drawn parts are written into the scratch folder.
std::string make_input(const PartCase& c, const ScratchDir& dir) {
  if (c.name == "thin_wavy_wall") {
    // 20 x 20 x 0.15 wall bent by a wave of amplitude 1: the two sides are 0.15 apart, far
    // closer than twice the 1.3% zone (2 * 0.37).
    const std::string p = dir / "thin_wavy_wall.off";
    wavy_box(20, 20, 0.15, 40, [](double x, double y) { return std::sin(x * 0.6) * std::cos(y * 0.4); })
        .write_off(p);
    return p;
  }
  if (c.name == "fine_wavy_slab") {
    // 60,000 vertices: the first passes have 15,000 candidates and more, which are applied in
    // seven or eight slabs side by side (pass.cpp, apply_in_slabs), with bands across the cuts
    const std::string p = dir / "fine_wavy_slab.off";
    wavy_box(20, 10, 4, 100, [](double x, double y) { return 0.4 * std::sin(x * 0.5) * std::cos(y * 0.7); })
        .write_off(p);
    return p;
  }
  if (c.name == "three_components") {
    // a fine wavy box, a second one beside it and a lone tetrahedron: every component must
    // stay a valid closed surface (the tetrahedron cannot lose a vertex)
    SoupText a = wavy_box(10, 10, 3, 20, [](double x, double y) { return 0.3 * std::sin(x) * std::cos(y); });
    const SoupText b = wavy_box(6, 6, 6, 12, [](double, double) { return 0.0; });
    auto append = [&a](const SoupText& t, double dx) {
      const int base = static_cast<int>(a.v.size());
      for (auto p : t.v) a.v.push_back({p[0] + dx, p[1], p[2]});
      for (auto f : t.f) a.f.push_back({f[0] + base, f[1] + base, f[2] + base});
    };
    append(b, 14);
    SoupText tet;
    tet.v = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
    tet.f = {{0, 2, 1}, {0, 1, 3}, {0, 3, 2}, {1, 2, 3}};
    append(tet, 25);
    const std::string p = dir / "three_components.off";
    a.write_off(p);
    return p;
  }
  return c.path;
}

// Every invariant of `out` (simplified from `in`), checked by the CGAL checker and TetGen;
// `summary` is feaprep's own JSON summary of the run, which must agree with the checker.
void expect_invariants(const std::string& in, const std::string& out, const std::string& check_zone,
                       const std::string& volume, const nlohmann::json& summary) {
  SCOPED_TRACE(out);
  const RunResult chk = run(quote(FEAPREP_CHECK) + " --original " + quote(in) + " --simplified " + quote(out) +
                            " " + check_zone + " --volume-tol " + volume + " --single-precision");
  ASSERT_NE(chk.exit_code, 2) << chk.err;
  const auto j = nlohmann::json::parse(chk.out);
  EXPECT_TRUE(j["closed"].get<bool>());
  EXPECT_TRUE(j["manifold"].get<bool>());
  EXPECT_TRUE(j["outward"].get<bool>());
  EXPECT_FALSE(j["self_intersecting"].get<bool>());
  EXPECT_EQ(j["zone_violations"].get<long>(), 0) << "worst vertex " << j["worst_vertex"] << " at "
                                                 << j["max_zone_ratio"] << " of its radius";
  EXPECT_TRUE(j["ok"].get<bool>()) << chk.out;
  // our own report agrees with the checker on the volume change and the zone use
  const double dv = summary["volume_out"].get<double>() - summary["volume_in"].get<double>();
  EXPECT_NEAR(dv, j["volume_out"].get<double>() - j["volume_in"].get<double>(),
              1e-6 * std::fabs(j["volume_in"].get<double>()));
  // ours is the distance to each zone's assigned face, an upper bound of the checker's
  // distance to the whole surface
  EXPECT_LE(j["max_zone_ratio"].get<double>(), summary["max_zone_use"].get<double>() + 1e-9);

  // TetGen, the next stage, accepts it as a piecewise linear complex (it aborts on
  // self-intersecting facets)
  if (std::string(FEAPREP_TETGEN).size() > 0) {
    const RunResult t = run(quote(FEAPREP_TETGEN) + " -pQ " + quote(out));
    EXPECT_EQ(t.exit_code, 0) << "tetgen refused the output: " << t.out << t.err;
    const fs::path ele = fs::path(out).replace_extension(".1.ele");
    EXPECT_TRUE(fs::exists(ele)) << ele;
  }
}

// The zone arguments of a case for feaprep and for the checker (a radii file is written into
// dir for the radii case).
void zone_args_for(const PartCase& c, const std::string& in, const ScratchDir& dir, std::string* zone_args,
                   std::string* check_zone) {
  *zone_args = "--zone " + c.zone;
  *check_zone = "--zone " + c.zone;
  if (!c.radii) return;
  // radii from 0.2% to 2% of the diagonal, varying along x: a per-vertex size map
  const RunResult probe = run(quote(FEAPREP_CHECK) + " --original " + quote(in) + " --simplified " + quote(in) +
                              " --zone 0");
  ASSERT_EQ(probe.exit_code, 0) << probe.err;
  const auto j = nlohmann::json::parse(probe.out);
  const double diag = j["original_diagonal"];
  const long nv = j["original_vertices"];
  std::ofstream radii(dir / "radii.txt");
  radii.precision(17);
  for (long i = 0; i < nv; ++i) radii << diag * (0.002 + 0.018 * ((i * 7919) % 1000) / 1000.0) << "\n";
  radii.close();
  *zone_args = "--radii " + quote(dir / "radii.txt");
  *check_zone = *zone_args;
}

class Invariants : public ::testing::TestWithParam<PartCase> {
 protected:
  // The case's input (drawn into dir_ when it is drawn) and its zone arguments; skips when the
  // part is not here. Callers return when IsSkipped() or HasFatalFailure().
  void prepare() {
    in_ = make_input(GetParam(), dir_);
    if (!fs::exists(in_)) GTEST_SKIP() << in_ << " is not here (../shared/data absent)";
    zone_args_for(GetParam(), in_, dir_, &zone_args_, &check_zone_);
  }
  ScratchDir dir_;
  std::string in_, zone_args_, check_zone_;
};

TEST_P(Invariants, HoldOnPart) {
  prepare();
  if (IsSkipped() || HasFatalFailure()) return;
  const PartCase& c = GetParam();
  const ScratchDir& dir = dir_;
  const std::string &in = in_, &zone_args = zone_args_, &check_zone = check_zone_;
  const std::string out = dir / "out.off";
  const std::string simplify = quote(FEAPREP_EXE) + " simplify " + quote(in) + " ";
  const RunResult r = run(simplify + quote(out) + " " + zone_args + " --volume-tol " + c.volume + " --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto summary = nlohmann::json::parse(r.out);
  EXPECT_LT(summary["faces_out"].get<long>(), summary["faces_in"].get<long>());
  EXPECT_LE(summary["max_zone_use"].get<double>(), 1.0 + 1e-9);
  // the thin wall is where the self-intersection test has work to do: it must have fired
  if (c.name == "thin_wavy_wall") {
    EXPECT_GT(summary["rejected"]["intersection"].get<long>(), 0);
  }

  expect_invariants(in, out, check_zone, c.volume, summary);

  // deterministic: the same bytes again, with 1 and with 2 threads
  for (const char* threads : {"1", "2"}) {
    const std::string again = dir / (std::string("again") + threads + ".off");
    const RunResult r2 = run(simplify + quote(again) + " " + zone_args + " --volume-tol " + c.volume +
                             " --quiet --threads " + threads);
    ASSERT_EQ(r2.exit_code, 0) << r2.err;
    EXPECT_TRUE(slurp(out) == slurp(again)) << "output differs with --threads " << threads;
  }
}

// The OpenCL backend (issue 6): in double it gives the CPU backend's mesh byte for byte, in place
// and streamed; the float build may choose differently (every verdict confirmed in double on the
// host) but keeps every invariant.
TEST_P(Invariants, HoldWithOpenClInDoubleAndFloat) {
  FEAPREP_NEED_OPENCL(FEAPREP_EXE);
  prepare();
  if (IsSkipped() || HasFatalFailure()) return;
  const PartCase& c = GetParam();
  const ScratchDir& dir = dir_;
  const std::string &in = in_, &zone_args = zone_args_, &check_zone = check_zone_;
  const std::string simplify = quote(FEAPREP_EXE) + " simplify " + quote(in) + " " + zone_args + " --volume-tol " +
                               c.volume + " --json ";
  std::map<std::string, std::string> mesh;
  // "streamed": double, on the backend's own buffers, each pass of more than 500 candidates
  // handed to the device in stretches as the host gathers it (a GPU's way; PoCL works in place)
  const char* kStreamed = "opencl --opencl-precision double streamed";
  for (const char* backend : {"cpu", "opencl --opencl-precision double", kStreamed, "opencl --opencl-precision float"}) {
    const std::string out = dir / ("out" + std::to_string(mesh.size()) + ".off");
    const bool streamed = std::string(backend) == kStreamed;
    const std::string args = streamed ? "opencl --opencl-precision double" : backend;
    const RunResult r =
        run((streamed ? "FEAPREP_OPENCL_STREAM=500 " : "") + simplify + "--backend " + args + " " + quote(out));
    ASSERT_EQ(r.exit_code, 0) << backend << ": " << r.err;
    EXPECT_EQ(r.err, "") << backend << ": no fallback notice expected";
    const auto summary = nlohmann::json::parse(r.out);
    if (std::string(backend) != "cpu") {
      EXPECT_EQ(summary["backend"], "opencl");
      EXPECT_EQ(summary["backend_notice"], "");
      // a part of 10,000 faces or more has a first pass of more than 500 candidates (in each
      // half too, when it is simplified in two first: simplify/parts.cpp)
      const int n_streamed = summary["passes_streamed"].get<int>();
      if (!streamed) {
        EXPECT_EQ(n_streamed, 0);
      } else if (summary["faces_in"].get<long>() >= 10000) {
        EXPECT_GT(n_streamed, 0);
      }
    }
    if (std::string(backend).find("float") != std::string::npos) expect_invariants(in, out, check_zone, c.volume, summary);
    mesh[backend] = slurp(out);
  }
  EXPECT_TRUE(mesh["cpu"] == mesh["opencl --opencl-precision double"]) << "OpenCL (double) differs from the CPU";
  EXPECT_TRUE(mesh["cpu"] == mesh[kStreamed]) << "OpenCL (double, streamed) differs from the CPU";
}

std::vector<PartCase> parts() {
  std::vector<PartCase> v = {
      {"fandisk_volume_off", source("tests/data/parts/fandisk.obj"), "1.3%", "100%"},
      {"fandisk", source("tests/data/parts/fandisk.obj"), "1.3%", "0.1%"},
      {"anc101", source("tests/data/parts/anc101.off"), "1.3%", "0.1%"},
      {"rocker_arm", source("tests/data/parts/rocker-arm.obj"), "1.3%", "0.1%"},
      {"bracket_20k", source("examples/bracket/bracket_20k.stl"), "1.3%", "0.1%"},
      {"bracket_20k_radii_file", source("examples/bracket/bracket_20k.stl"), "", "0.1%", true},
      {"thin_wavy_wall", "", "1.3%", "1%"},
      {"three_components", "", "1.3%", "0.1%"},
      {"fine_wavy_slab", "", "1.3%", "0.1%"},
  };
  for (const char* name : {"flange_20k", "plate_20k", "bracket_200k", "flange_200k", "plate_200k"}) {
    std::string n = name;
    v.push_back({"shared_" + n, shared_data(n + ".stl"), "1.3%", "0.1%"});
  }
  return v;
}

INSTANTIATE_TEST_SUITE_P(Parts, Invariants, ::testing::ValuesIn(parts()),
                         [](const auto& info) { return info.param.name; });

}  // namespace
}  // namespace feaprep::test
