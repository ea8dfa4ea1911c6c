// solver_test.cpp: the linear-elastic solver on problems with known answers.
#include <gtest/gtest.h>

#include <cmath>
#include <set>

#include "common/error.h"
#include "fea/mesher.h"
#include "fea/solve.h"
#include "tests/fea/fea_parts.h"

namespace feaprep::fea {
namespace {

using test::steel;

TetMesh box_mesh(std::array<double, 3> l, std::array<int, 3> n, int order, double max_volume) {
  MeshOptions o;
  o.order = order;
  o.max_volume = max_volume;
  return mesh_surface(test::box_surface(l, n), o, nullptr);
}

// Displacement patch test: u = A x + b on every boundary node; the interior must follow the
// same linear field and the stress must be D eps(A) in every element (exact for P1 and P2).
void displacement_patch_test(int order) {
  const TetMesh m = box_mesh({1, 1, 1}, {2, 2, 2}, order, 0.01);
  const Eigen::Matrix3d A = (Eigen::Matrix3d() << 1e-3, 2e-4, -3e-4, 5e-4, -2e-3, 1e-4, -4e-4, 3e-4, 1.5e-3).finished();
  const Eigen::Vector3d b(1e-3, -2e-3, 5e-4);
  std::set<int> boundary;
  for (long f = 0; f < m.num_faces(); ++f)
    for (int a = 0; a < m.nodes_per_face(); ++a) boundary.insert(m.face(f)[a]);
  Dirichlet d;
  for (int node : boundary) {
    const Eigen::Vector3d u = A * Eigen::Vector3d(m.nodes[node][0], m.nodes[node][1], m.nodes[node][2]) + b;
    for (int k = 0; k < 3; ++k) {
      d.dofs.push_back(3 * node + k);
      d.values.push_back(u[k]);
      d.owner.push_back(0);
    }
  }
  ASSERT_LT(static_cast<long>(boundary.size()), m.num_nodes());  // there are interior nodes
  const Solution s = solve_system(m, steel(), d, Eigen::VectorXd::Zero(3 * m.num_nodes()), 1, SolveOptions{}, nullptr);
  double worst = 0;
  for (long i = 0; i < m.num_nodes(); ++i) {
    const Eigen::Vector3d u = A * Eigen::Vector3d(m.nodes[i][0], m.nodes[i][1], m.nodes[i][2]) + b;
    worst = std::max(worst, (s.u.segment<3>(3 * i) - u).cwiseAbs().maxCoeff());
  }
  EXPECT_LT(worst, 1e-10 * A.cwiseAbs().maxCoeff()) << "worst nodal error " << worst;
  const Eigen::Matrix<double, 6, 1> eps(A(0, 0), A(1, 1), A(2, 2), A(0, 1) + A(1, 0), A(1, 2) + A(2, 1), A(0, 2) + A(2, 0));
  const Eigen::Matrix<double, 6, 1> sig = steel().elasticity() * eps;
  double worst_s = 0;
  for (long e = 0; e < m.num_tets(); ++e)
    for (int k = 0; k < 6; ++k) worst_s = std::max(worst_s, std::abs(s.element_stress[e][k] - sig[k]));
  for (long i = 0; i < m.num_nodes(); ++i)
    for (int k = 0; k < 6; ++k) worst_s = std::max(worst_s, std::abs(s.node_stress[i][k] - sig[k]));
  EXPECT_LT(worst_s, 1e-10 * sig.cwiseAbs().maxCoeff()) << "worst stress error " << worst_s;
}

TEST(Solver, DisplacementPatchTestP1) { displacement_patch_test(1); }
TEST(Solver, DisplacementPatchTestP2) { displacement_patch_test(2); }

// Force patch test: tractions of a constant stress (sx, sy, sz) on the faces, roller supports
// on the three min faces. Exact: u = (sx - nu (sy + sz)) / E x, ... for P1 and P2.
void traction_patch_test(int order) {
  const TetMesh m = box_mesh({2, 1, 1.5}, {2, 1, 2}, order, 0.05);
  const double sx = 100, sy = -40, sz = 25;
  Model model;
  model.material = steel();
  model.constraints = {{"xmin", {true, false, false}, {0, 0, 0}},
                       {"ymin", {false, true, false}, {0, 0, 0}},
                       {"zmin", {false, false, true}, {0, 0, 0}}};
  model.loads = {{"xmax", Load::Kind::Traction, {sx, 0, 0}, 0},
                 {"ymax", Load::Kind::Pressure, {0, 0, 0}, -sy},  // pressure pushes in: -sy pulls
                 {"zmax", Load::Kind::Force, {0, 0, sz * 2 * 1}, 0}};
  SolveSummary sum;
  const Solution s = solve(m, model, SolveOptions{}, &sum);
  const double E = 210000, nu = 0.3;
  const Eigen::Vector3d strain((sx - nu * (sy + sz)) / E, (sy - nu * (sx + sz)) / E, (sz - nu * (sx + sy)) / E);
  double worst = 0;
  for (long i = 0; i < m.num_nodes(); ++i)
    for (int k = 0; k < 3; ++k) worst = std::max(worst, std::abs(s.u[3 * i + k] - strain[k] * m.nodes[i][k]));
  EXPECT_LT(worst, 1e-10 * strain.cwiseAbs().maxCoeff()) << worst;
  for (long e = 0; e < m.num_tets(); ++e) {
    ASSERT_NEAR(s.element_stress[e][0], sx, 1e-9 * sx);
    ASSERT_NEAR(s.element_stress[e][1], sy, 1e-9 * sx);
    ASSERT_NEAR(s.element_stress[e][2], sz, 1e-9 * sx);
  }
  // reactions: each roller face carries the load of the opposite face
  EXPECT_NEAR(s.reactions[0].force[0], -sx * 1 * 1.5, 1e-8 * sx);
  EXPECT_NEAR(s.reactions[1].force[1], -sy * 2 * 1.5, 1e-8 * sx);
  EXPECT_NEAR(s.reactions[2].force[2], -sz * 2 * 1, 1e-8 * sx);
  EXPECT_LT(sum.balance, 1e-8);
  // strain energy: 1/2 sigma : eps V
  EXPECT_NEAR(s.strain_energy, 0.5 * (sx * strain[0] + sy * strain[1] + sz * strain[2]) * 3.0, 1e-9 * s.strain_energy);
}

TEST(Solver, TractionPatchTestP1) { traction_patch_test(1); }
TEST(Solver, TractionPatchTestP2) { traction_patch_test(2); }

// Cantilever 10 x 1 x 1, clamped at x = 0, total force P = 1 in -z on the end x = 10.
// Timoshenko (Cowper k = 0.8497): P L^3/(3EI) + P L/(k G A) = 1.919333e-2 (FIELD-NOTES).
double cantilever_tip(int order, double max_volume, int divisions, SolveSummary* sum = nullptr) {
  const TetMesh m = box_mesh({10, 1, 1}, {10 * divisions, divisions, divisions}, order, max_volume);
  Model model;
  model.material = steel();
  model.constraints = {{"xmin", {true, true, true}, {0, 0, 0}}};
  model.loads = {{"xmax", Load::Kind::Force, {0, 0, -1}, 0}};
  SolveSummary local;
  const Solution s = solve(m, model, SolveOptions{}, sum ? sum : &local);
  // tip deflection: mean u_z over the end face, weighted by the consistent load weights
  // (the work-conjugate of the applied load: u_tip = work / P)
  double work = 0;
  const Eigen::VectorXd f = load_vector(m, model, nullptr);
  for (long i = 0; i < f.size(); ++i) work += f[i] * s.u[i];
  return work / 1.0;  // P = 1
}

TEST(Solver, CantileverP2WithinOnePercentOfTimoshenko) {
  const double timoshenko = 1.919333e-2;
  SolveSummary sum;
  const double tip = cantilever_tip(2, 0.02, 2, &sum);
  EXPECT_NEAR(tip, timoshenko, 0.01 * timoshenko) << "tip " << tip << " dofs " << sum.dofs;
  EXPECT_LT(sum.balance, 1e-8);
  std::printf("cantilever P2: %ld dofs, tip %.7e (%.3f%% from Timoshenko)\n", sum.dofs, tip,
              100 * (tip - timoshenko) / timoshenko);
}

// Under refinement (surface divisions d = 1, 2, 4, 8 per unit length and tets of at most
// 0.2 / d^3) the tip deflection converges; the observed order q = log2((T_d - T_2d) /
// (T_2d - T_4d)) in h needs no reference value. The clamped root has edge singularities that
// cap the rate of both elements near 2 lambda (about 1.4-2) instead of the smooth-solution
// rates 2 (P1) and 4 (P2); P2 is far more accurate for the same DOFs.
TEST(Solver, CantileverConvergesUnderRefinement) {
  std::vector<double> p1, p2;
  std::vector<long> p1_dofs, p2_dofs;
  for (int d : {1, 2, 4, 8}) {
    SolveSummary sum;
    p1.push_back(cantilever_tip(1, 0.2 / (d * d * d), d, &sum));
    p1_dofs.push_back(sum.dofs);
    if (d <= 4) {
      p2.push_back(cantilever_tip(2, 0.2 / (d * d * d), d, &sum));
      p2_dofs.push_back(sum.dofs);
    }
  }
  auto order = [](double a, double b, double c) { return std::log2((b - a) / (c - b)); };
  const double q1 = order(p1[1], p1[2], p1[3]), q2 = order(p2[0], p2[1], p2[2]);
  for (size_t i = 0; i < p1.size(); ++i) std::printf("P1 %7ld dofs  tip %.7e\n", p1_dofs[i], p1[i]);
  for (size_t i = 0; i < p2.size(); ++i) std::printf("P2 %7ld dofs  tip %.7e\n", p2_dofs[i], p2[i]);
  std::printf("observed order in h: P1 %.2f, P2 %.2f\n", q1, q2);
  for (size_t i = 1; i < p1.size(); ++i) EXPECT_GT(p1[i], p1[i - 1]);  // stiff elements converge from below
  for (size_t i = 1; i < p2.size(); ++i) EXPECT_GT(p2[i], p2[i - 1]);
  EXPECT_GT(q1, 1.2);
  EXPECT_LT(q1, 2.5);
  EXPECT_GT(q2, 1.2);
  EXPECT_LT(q2, 4.5);
  // P2 on its coarsest mesh beats P1 on a mesh with several times more DOFs
  EXPECT_LT(std::abs(p2[1] - p2[2]), std::abs(p1[3] - p2[2]));
}

// Plate with a central hole in tension (W = 8 d, L = 2 W, t = d / 2), P2: the peak of
// sigma_xx at the hole over the remote stress. Heywood's finite-width formula gives
// Kt = (2 + (1 - d/W)^3) / (1 - d/W) = 3.051 on the gross section.
double plate_kt(int m, int rings, double quality, SolveSummary* sum) {
  const double a = 1, W = 16 * a, L = 2 * W, t = 0.25 * a;
  MeshOptions o;
  o.order = 2;
  o.radius_edge_ratio = quality;
  const TetMesh mesh = mesh_surface(test::plate_with_hole(L, W, t, a, m, rings), o, nullptr);
  Model model;
  model.material = steel();
  model.constraints = {{"xmin_mid", {true, true, true}, {0, 0, 0}}, {"xmin", {true, false, false}, {0, 0, 0}}};
  model.loads = {{"xmax", Load::Kind::Traction, {1, 0, 0}, 0}};
  const Solution s = solve(mesh, model, SolveOptions{}, sum);
  double peak = 0;
  for (long i = 0; i < mesh.num_nodes(); ++i) {
    const auto& p = mesh.nodes[i];
    if (std::hypot(p[0], p[1]) < 1.01 * a) peak = std::max(peak, s.node_stress[i][0]);
  }
  return peak / 1.0;
}

TEST(Solver, PlateWithHoleKtNearHeywood) {
  SolveSummary sum;
  const double kt = plate_kt(24, 12, 1.5, &sum);
  const double heywood = 3.051;
  std::printf("plate with hole P2: %ld dofs, Kt %.4f (Heywood %.3f)\n", sum.dofs, kt, heywood);
  EXPECT_NEAR(kt, heywood, 0.03 * heywood);
  EXPECT_LT(sum.balance, 1e-8);
}

TEST(Solver, FreeRigidModesAreNamed) {
  const TetMesh m = box_mesh({1, 1, 1}, {1, 1, 1}, 1, 0);
  Model model;
  model.material = steel();
  model.constraints = {{"xmin", {true, false, false}, {0, 0, 0}}};  // only u_x on one face
  model.loads = {{"xmax", Load::Kind::Force, {1, 0, 0}, 0}};
  try {
    solve(m, model, SolveOptions{}, nullptr);
    FAIL() << "no error";
  } catch (const Error& e) {
    const std::string w = e.what();
    EXPECT_NE(w.find("3 rigid-body motion(s) free"), std::string::npos) << w;
    EXPECT_NE(w.find("translation along y"), std::string::npos) << w;
    EXPECT_NE(w.find("translation along z"), std::string::npos) << w;
    EXPECT_NE(w.find("rotation about x"), std::string::npos) << w;
  }
}

TEST(Solver, BadMaterialAndMissingRegionAreErrors) {
  const TetMesh m = box_mesh({1, 1, 1}, {1, 1, 1}, 1, 0);
  Model model;
  model.material = steel();
  model.constraints = {{"xmin", {true, true, true}, {0, 0, 0}}};
  model.loads = {{"xmax", Load::Kind::Force, {1, 0, 0}, 0}};
  for (double E : {0.0, -1.0}) {
    model.material.youngs_modulus = E;
    EXPECT_THROW(solve(m, model, SolveOptions{}, nullptr), Error);
  }
  model.material = steel();
  for (double nu : {0.5, -1.0, 0.7}) {
    model.material.poisson_ratio = nu;
    EXPECT_THROW(solve(m, model, SolveOptions{}, nullptr), Error);
  }
  model.material = steel();
  model.loads[0].region = "nowhere";
  try {
    solve(m, model, SolveOptions{}, nullptr);
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("'nowhere' is not a region"), std::string::npos) << e.what();
  }
}

TEST(Solver, IterativeMatchesDirect) {
  const TetMesh m = box_mesh({4, 1, 1}, {8, 2, 2}, 2, 0.05);
  Model model;
  model.material = steel();
  model.constraints = {{"xmin", {true, true, true}, {0, 0, 0}}};
  model.loads = {{"xmax", Load::Kind::Force, {0, -1, -1}, 0}};
  model.gravity = {0, 0, -9.81};
  model.material.density = 7.85e-9;
  SolveOptions direct, iterative;
  direct.linear.method = LinearSolverOptions::Method::Direct;
  iterative.linear.method = LinearSolverOptions::Method::Iterative;
  iterative.linear.cg_tolerance = 1e-12;
  const Solution a = solve(m, model, direct, nullptr);
  SolveSummary sum;
  const Solution b = solve(m, model, iterative, &sum);
  EXPECT_EQ(sum.linear.method, "pcg");
  EXPECT_LT((a.u - b.u).cwiseAbs().maxCoeff(), 1e-8 * a.u.cwiseAbs().maxCoeff());
}

TEST(Solver, SameResultWithOneAndTwoThreads) {
  const TetMesh m = box_mesh({4, 1, 1}, {8, 2, 2}, 2, 0.05);
  Model model;
  model.material = steel();
  model.constraints = {{"xmin", {true, true, true}, {0, 0, 0}}};
  model.loads = {{"xmax", Load::Kind::Force, {0, 0, -1}, 0}};
  SolveOptions one, two;
  one.threads = 1;
  two.threads = 2;
  const Solution a = solve(m, model, one, nullptr);
  const Solution b = solve(m, model, two, nullptr);
  EXPECT_EQ(a.u, b.u);
}

}  // namespace
}  // namespace feaprep::fea
