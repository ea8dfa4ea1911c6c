// loop_examples_test.cpp: `feaprep run` on the two bundled examples, as a user runs it. Both
// converge within their 6 iterations; eta falls to the target without going back up; the final
// radii are smaller at the stress concentrations (the bracket's fillet and bolt holes, the
// plate's hole) than far from them; the simplified part keeps those features and drops the
// details far away; the --reference analysis of the original part differs in compliance by
// less than the target error; and a run killed mid-way and resumed ends with the same files
// as an uninterrupted one.
#include <gtest/gtest.h>

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>
#include <thread>

#include <nlohmann/json.hpp>
#include <vtkNew.h>
#include <vtkCell.h>
#include <vtkPolyData.h>
#include <vtkXMLPolyDataReader.h>

#include "simplify/mesh_io.h"
#include "tests/support/run.h"

namespace feaprep::test {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using V3 = std::array<double, 3>;

const std::string kSource = FEAPREP_SOURCE_DIR;

struct Box {
  V3 lo, hi;
  bool contains(const V3& p) const {
    for (int k = 0; k < 3; ++k)
      if (p[k] < lo[k] || p[k] > hi[k]) return false;
    return true;
  }
};

double median(std::vector<double> v) {
  EXPECT_FALSE(v.empty());
  if (v.empty()) return 0;
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

// Radii of the original vertices inside `box` (radii file of an iteration, original order).
std::vector<double> radii_in(const TriangleSoup& part, const std::vector<double>& radii, const Box& box) {
  std::vector<double> out;
  for (size_t i = 0; i < part.points.size(); ++i)
    if (box.contains(part.points[i])) out.push_back(radii[i]);
  return out;
}

std::vector<double> read_radii(const std::string& path) {
  std::ifstream in(path);
  std::vector<double> r;
  std::string line;
  while (std::getline(in, line))
    if (!line.empty() && line[0] != '#') r.push_back(std::stod(line));
  return r;
}

std::vector<V3> surface_points(const std::string& vtp) {
  vtkNew<vtkXMLPolyDataReader> r;
  r->SetFileName(vtp.c_str());
  r->Update();
  std::vector<V3> out;
  vtkPolyData* p = r->GetOutput();
  for (vtkIdType i = 0; i < p->GetNumberOfPoints(); ++i) {
    double x[3];
    p->GetPoint(i, x);
    out.push_back({x[0], x[1], x[2]});
  }
  return out;
}

// OUT_DIR/iter_NNN_ : where an iteration's files start.
std::string iteration_prefix(const std::string& out_dir, int iteration) {
  char name[64];
  std::snprintf(name, sizeof name, "/iter_%03d_", iteration);
  return out_dir + name;
}

// The invariants of DESIGN.md on the loop's last simplified surface, checked independently
// with feaprep_check (CGAL): closed, manifold, outward, no self-intersection, every original
// vertex within its own radius (the iteration's radii file), the volume within tolerance.
void check_invariants(const std::string& original, const std::string& out_dir, int iteration) {
  const std::string name = iteration_prefix("", iteration);
  vtkNew<vtkXMLPolyDataReader> r;
  r->SetFileName((out_dir + name + "surface.vtp").c_str());
  r->Update();
  vtkPolyData* p = r->GetOutput();
  ASSERT_GT(p->GetNumberOfCells(), 0);
  const std::string off = out_dir + "/check_surface.off";
  {
    std::ofstream o(off);
    o.precision(17);
    o << "OFF\n" << p->GetNumberOfPoints() << " " << p->GetNumberOfCells() << " 0\n";
    for (vtkIdType i = 0; i < p->GetNumberOfPoints(); ++i) {
      double x[3];
      p->GetPoint(i, x);
      o << x[0] << " " << x[1] << " " << x[2] << "\n";
    }
    for (vtkIdType c = 0; c < p->GetNumberOfCells(); ++c) {
      vtkCell* cell = p->GetCell(c);
      o << "3 " << cell->GetPointId(0) << " " << cell->GetPointId(1) << " " << cell->GetPointId(2) << "\n";
    }
  }
  const RunResult c = run(quote(FEAPREP_CHECK) + " --original " + quote(original) + " --simplified " + quote(off) +
                          " --radii " + quote(out_dir + name + "radii.txt") + " --volume-tol 0.1% --single-precision");
  EXPECT_EQ(c.exit_code, 0) << c.out << c.err;
  const json j = json::parse(c.out);
  EXPECT_TRUE(j["ok"].get<bool>()) << c.out;
  std::printf("feaprep_check: ok %d, max distance / radius %.4f\n", j["ok"].get<bool>(),
              j["max_zone_ratio"].get<double>());
  fs::remove(off);
}

// What every converged example must show; returns the report.
json check_converged_run(const RunResult& r, const std::string& out_dir, double target) {
  EXPECT_EQ(r.exit_code, 0) << r.out << r.err;
  EXPECT_NE(r.out.find("converged at iteration"), std::string::npos) << r.out;
  const json rep = json::parse(slurp(out_dir + "/report.json"));
  EXPECT_TRUE(rep["converged"].get<bool>());
  const auto& it = rep["iterations"];
  EXPECT_GE(it.size(), 2u);
  EXPECT_LE(it.size(), 6u);
  bool reached = false;
  for (size_t k = 0; k < it.size(); ++k) {
    const double eta = it[k]["eta"];
    // eta falls to the target without going back up (10% allowed for the scatter of meshes
    // made from one size map); once reached, the target stays met (a mesh much finer than
    // needed may be coarsened, below the target); no back and forth above it
    if (!reached && k > 0) {
      EXPECT_LE(eta, 1.1 * it[k - 1]["eta"].get<double>()) << "iteration " << k + 1;
    }
    if (reached) {
      EXPECT_LE(eta, target) << "iteration " << k + 1;
    }
    EXPECT_FALSE(it[k]["eta_oscillation"].get<bool>()) << "iteration " << k + 1;
    reached = reached || eta <= target;
    // the volume constraint holds at every iteration (default 0.1%)
    EXPECT_LE(std::abs(it[k]["volume_change"].get<double>()), 0.001 + 1e-12);
    EXPECT_TRUE(fs::exists(out_dir + "/" + it[k]["surface"].get<std::string>()));
    EXPECT_TRUE(fs::exists(out_dir + "/" + it[k]["volume"].get<std::string>()));
  }
  EXPECT_LE(it.back()["eta"].get<double>(), target);
  // the Ceres summary of every fit is in the report
  EXPECT_GT(it[0]["fit"]["iterations"].get<int>(), 0);
  for (const char* f : {"convergence.csv", "convergence.svg", "surface.pvd", "volume.pvd", "reference_volume.vtu"})
    EXPECT_TRUE(fs::exists(out_dir + "/" + f)) << f;
  for (const auto& e : fs::directory_iterator(out_dir)) EXPECT_EQ(e.path().string().find(".tmp"), std::string::npos);
  // --reference: the original part with the final size map; the removed details did not
  // matter to the compliance by more than the error target
  EXPECT_TRUE(rep.contains("reference"));
  if (rep.contains("reference")) {
    const double d = rep["reference"]["compliance_difference"];
    EXPECT_LT(std::abs(d), target) << "compliance differs by " << d;
    std::printf("reference: compliance difference %+.4f, max von Mises difference %+.4f, away from the supports %+.4f\n",
                d, rep["reference"]["max_von_mises_difference"].get<double>(),
                rep["reference"]["max_von_mises_off_supports_difference"].get<double>());
  }
  for (const auto& k : it)
    std::printf("iteration %d: %ld faces, %ld DOFs, eta %.4f, %.1f s\n", k["iteration"].get<int>(),
                k["faces"].get<long>(), k["dofs"].get<long>(), k["eta"].get<double>(), k["time"]["total"].get<double>());
  return rep;
}

TEST(LoopExamples, BracketConvergesKeepsTheFilletAndDropsFarDetails) {
  ScratchDir d;
  const std::string out = d / "run";
  const RunResult r = run(quote(FEAPREP_EXE) + " run " + quote(kSource + "/examples/bracket/bracket.toml") + " -o " +
                          quote(out) + " --reference");
  const json rep = check_converged_run(r, out, 0.1);
  ASSERT_FALSE(rep["iterations"].empty());
  const int last = rep["iterations"].back()["iteration"];
  const std::string name = iteration_prefix("", last);
  check_invariants(kSource + "/examples/bracket/bracket_20k.stl", out, last);
  const TriangleSoup part = read_soup(kSource + "/examples/bracket/bracket_20k.stl");
  const std::vector<double> radii = read_radii(out + name + "radii.txt");
  ASSERT_EQ(radii.size(), part.points.size());
  // regions: the inner fillet (axis x = z = 14, radius 6, along y), the bolt holes, the arm
  // far from both (x 30..80, with the pockets, the boss and the small hole)
  const Box fillet{{8, -1, 8}, {14, 61, 14}}, holes{{-1, 8, 48}, {9, 52, 62}}, far{{30, -1, -1}, {80, 61, 9}};
  const double r_fillet = median(radii_in(part, radii, fillet)), r_holes = median(radii_in(part, radii, holes));
  const double r_far = median(radii_in(part, radii, far));
  std::printf("median radius: fillet %.3f, bolt holes %.3f, far arm %.3f\n", r_fillet, r_holes, r_far);
  EXPECT_LT(r_fillet, 0.8 * r_far);
  EXPECT_LT(r_holes, 0.8 * r_far);
  // the fillet is kept: vertices on its arc, strictly between its tangent lines
  const std::vector<V3> kept = surface_points(out + name + "surface.vtp");
  auto pocket_floor = [](const V3& p) {  // the 0.5 mm deep "HT" pockets: floor z = 7.5
    return p[0] > 50 && p[0] < 65.5 && p[1] > 40 && p[1] < 50 && p[2] < 7.9 && p[2] > 7;
  };
  const long pocket_vertices = std::count_if(part.points.begin(), part.points.end(), pocket_floor);
  ASSERT_GT(pocket_vertices, 20);
  int on_arc = 0, in_pockets = 0;
  for (const V3& p : kept) {
    const double rr = std::hypot(p[0] - 14, p[2] - 14);
    if (p[0] > 8.3 && p[0] < 13.7 && p[2] > 8.3 && p[2] < 13.7 && std::abs(rr - 6) < 0.05) ++on_arc;
    if (pocket_floor(p)) ++in_pockets;
  }
  std::printf("fillet arc vertices kept %d; pocket floor vertices kept %d of %ld\n", on_arc, in_pockets,
              pocket_vertices);
  EXPECT_GE(on_arc, 3);
  EXPECT_LE(in_pockets, pocket_vertices / 10);  // the pockets are (all but) gone
}

// A run of `study` killed (SIGKILL) in its second iteration and resumed ends with the same
// iterations and the same files as the uninterrupted run in `whole` (which may have had
// --reference: that analysis comes after the iterations and changes none of their files).
void expect_resume_equals_uninterrupted(const std::string& study, const std::string& whole, const std::string& killed) {
  // kill -9 as soon as the first iteration is complete, in the middle of the second
  const pid_t pid = spawn(quote(FEAPREP_EXE) + " run " + study + " -o " + quote(killed) + " --quiet >/dev/null 2>&1");
  ASSERT_GT(pid, 0);
  ASSERT_TRUE(wait_for_file(killed + "/iter_001_state.bin"));
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  ::kill(pid, SIGKILL);
  int status = 0;
  ::waitpid(pid, &status, 0);
  ASSERT_TRUE(WIFSIGNALED(status)) << "the run ended before it could be killed";
  // what was complete is on disk under its real name
  const json before = json::parse(slurp(killed + "/report.json"));
  ASSERT_GE(before["iterations"].size(), 1u);
  const RunResult r = run(quote(FEAPREP_EXE) + " run " + study + " -o " + quote(killed) + " --resume");
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  EXPECT_NE(r.out.find("resuming after iteration"), std::string::npos) << r.out;
  const json a = json::parse(slurp(whole + "/report.json")), b = json::parse(slurp(killed + "/report.json"));
  ASSERT_EQ(a["iterations"].size(), b["iterations"].size());
  for (size_t k = 0; k < a["iterations"].size(); ++k)
    for (const char* key : {"faces", "tets", "dofs", "eta", "compliance", "max_von_mises", "max_radius_change"})
      EXPECT_EQ(a["iterations"][k][key], b["iterations"][k][key]) << key << " at iteration " << k + 1;
  const int last = a["iterations"].back()["iteration"];
  const std::string name = iteration_prefix("", last);
  for (const char* f : {"volume.vtu", "surface.vtp", "radii.txt", "state.bin"})
    EXPECT_EQ(slurp(whole + name + f), slurp(killed + name + f)) << f << " differs";
  // a resumed run that had converged has nothing left to do, and says so
  const RunResult again = run(quote(FEAPREP_EXE) + " run " + study + " -o " + quote(killed) + " --resume");
  EXPECT_EQ(again.exit_code, 0) << again.out << again.err;
  EXPECT_NE(again.out.find("already converged"), std::string::npos) << again.out;
}

// The plate example converges and keeps its hole; and the same study killed in its second
// iteration and resumed ends with this run's files. (One test, so that CI runs the example once
// for both: each run of it is two minutes on two cores.)
TEST(LoopExamples, PlateHoleConvergesKeepsTheHoleAndResumesAfterAKill) {
  ScratchDir d;
  const std::string out = d / "run";
  const std::string study = quote(kSource + "/examples/plate_hole/plate_hole.toml");
  const RunResult r = run(quote(FEAPREP_EXE) + " run " + study + " -o " + quote(out) + " --reference");
  const json rep = check_converged_run(r, out, 0.05);
  ASSERT_FALSE(rep["iterations"].empty());
  const int last = rep["iterations"].back()["iteration"];
  const std::string name = iteration_prefix("", last);
  check_invariants(kSource + "/examples/plate_hole/plate_20k.stl", out, last);
  const TriangleSoup part = read_soup(kSource + "/examples/plate_hole/plate_20k.stl");
  const std::vector<double> radii = read_radii(out + name + "radii.txt");
  ASSERT_EQ(radii.size(), part.points.size());
  std::vector<double> at_hole, far;
  for (size_t i = 0; i < part.points.size(); ++i) {
    const V3& p = part.points[i];
    if (std::hypot(p[0], p[1]) < 10.6) at_hole.push_back(radii[i]);
    if (std::abs(p[0]) > 30 && std::abs(p[0]) < 70) far.push_back(radii[i]);
  }
  const double r_hole = median(at_hole), r_far = median(far);
  std::printf("median radius: hole %.3f, far %.3f\n", r_hole, r_far);
  EXPECT_LT(r_hole, 0.8 * r_far);
  // the hole stays round: many distinct kept vertices on its wall (radius 10)
  std::set<long> angles;
  for (const V3& p : surface_points(out + name + "surface.vtp"))
    if (std::abs(std::hypot(p[0], p[1]) - 10) < 0.01) angles.insert(std::lround(std::atan2(p[1], p[0]) * 180 / M_PI));
  std::printf("distinct angles of kept hole-wall vertices: %zu\n", angles.size());
  EXPECT_GE(angles.size(), 12u);
  expect_resume_equals_uninterrupted(study, out, d / "killed");
}

}  // namespace
}  // namespace feaprep::test
