// ccx_crosscheck_test.cpp: our solver against CalculiX (Debian calculix-ccx), an independent
// FE code, on the same mesh, constraints and loads: the deck comes from fea::write_ccx_deck,
// ccx solves it, and every nodal displacement must agree to 1e-6 of the largest (ccx prints
// 7 significant digits). Pressure and gravity are integrated by ccx itself (*DLOAD).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "fea/ccx_deck.h"
#include "fea/mesher.h"
#include "fea/solve.h"
#include "tests/fea/fea_parts.h"

namespace feaprep::fea {
namespace {

namespace fs = std::filesystem;

// Reads the "displacements (vx,vy,vz)" block of a ccx .dat file: node -> (ux, uy, uz).
std::vector<std::array<double, 3>> read_ccx_displacements(const std::string& path, long nodes) {
  std::ifstream in(path);
  std::vector<std::array<double, 3>> u(nodes, {NAN, NAN, NAN});
  std::string line;
  bool in_block = false;
  while (std::getline(in, line)) {
    if (line.find("displacements") != std::string::npos) {
      in_block = true;
      continue;
    }
    if (!in_block) continue;
    std::istringstream ls(line);
    long id;
    double x, y, z;
    if (ls >> id >> x >> y >> z) {
      if (id >= 1 && id <= nodes) u[id - 1] = {x, y, z};
    } else if (!line.empty() && line.find_first_not_of(' ') != std::string::npos) {
      in_block = false;
    }
  }
  return u;
}

void cross_check(const TetMesh& m, const Model& model, const std::string& name) {
  if (std::string(FEAPREP_CCX).empty()) GTEST_SKIP() << "ccx (Debian calculix-ccx) not installed";
  const fs::path dir = fs::temp_directory_path() / ("feaprep_ccx_" + name + "_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  write_ccx_deck(m, model, (dir / "job.inp").string());
  const std::string cmd = "cd '" + dir.string() + "' && OMP_NUM_THREADS=2 '" FEAPREP_CCX "' -i job > ccx.log 2>&1";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << "ccx failed, see " << dir / "ccx.log";
  const auto ccx = read_ccx_displacements((dir / "job.dat").string(), m.num_nodes());
  SolveSummary sum;
  const Solution s = solve(m, model, SolveOptions{}, &sum);
  double umax = 0, diff = 0;
  for (long i = 0; i < m.num_nodes(); ++i)
    for (int k = 0; k < 3; ++k) {
      ASSERT_TRUE(std::isfinite(ccx[i][k])) << "ccx gave no displacement for node " << i + 1;
      umax = std::max(umax, std::abs(s.u[3 * i + k]));
      diff = std::max(diff, std::abs(s.u[3 * i + k] - ccx[i][k]));
    }
  std::printf("%s: %ld dofs, max |u| %.6e, max |u - u_ccx| / max |u| = %.2e\n", name.c_str(), sum.dofs, umax,
              diff / umax);
  EXPECT_LT(diff, 1e-6 * umax);
  fs::remove_all(dir);
}

Model cantilever_model() {
  Model model;
  model.source = "cantilever";
  model.material.youngs_modulus = 210000;
  model.material.poisson_ratio = 0.3;
  model.constraints = {{"xmin", {true, true, true}, {0, 0, 0}}};
  model.loads = {{"xmax", Load::Kind::Force, {0, 0, -1}, 0}};
  return model;
}

TetMesh mesh_of(const TriSurface& s, int order, double max_volume) {
  MeshOptions o;
  o.order = order;
  o.max_volume = max_volume;
  return mesh_surface(s, o, nullptr);
}

TEST(CalculiX, CantileverP1) {
  cross_check(mesh_of(test::box_surface({10, 1, 1}, {20, 2, 2}), 1, 0.005), cantilever_model(), "cantilever_c3d4");
}

TEST(CalculiX, CantileverP2) {
  cross_check(mesh_of(test::box_surface({10, 1, 1}, {20, 2, 2}), 2, 0.02), cantilever_model(), "cantilever_c3d10");
}

// Pressure, gravity, a prescribed displacement and a roller, all at once.
TEST(CalculiX, MixedLoadsP2) {
  Model model = cantilever_model();
  model.material.density = 1e-4;  // heavy, so that gravity matters
  model.gravity = {0, -9810, 0};
  model.constraints.push_back({"xmax", {true, false, false}, {-1e-4, 0, 0}});
  model.constraints.push_back({"ymin", {false, false, true}, {0, 0, 0}});
  model.loads = {{"zmax", Load::Kind::Pressure, {0, 0, 0}, 2.0}, {"ymax", Load::Kind::Traction, {0.5, 0, 0.3}, 0}};
  cross_check(mesh_of(test::box_surface({4, 1, 1}, {8, 2, 2}), 2, 0.02), model, "mixed_c3d10");
}

TEST(CalculiX, PlateWithHoleP2) {
  Model model;
  model.source = "plate";
  model.material.youngs_modulus = 70000;
  model.material.poisson_ratio = 0.33;
  model.constraints = {{"xmin_mid", {true, true, true}, {0, 0, 0}}, {"xmin", {true, false, false}, {0, 0, 0}}};
  model.loads = {{"xmax", Load::Kind::Traction, {1, 0, 0}, 0}, {"hole", Load::Kind::Pressure, {0, 0, 0}, 0.5}};
  cross_check(mesh_of(test::plate_with_hole(32, 16, 1, 1, 8, 4), 2, 0), model, "plate_c3d10");
}

}  // namespace
}  // namespace feaprep::fea
