// estimator_test.cpp: the Zienkiewicz–Zhu estimate against the true error of manufactured
// solutions (a polynomial displacement of degree p + 1 with the body force it needs, held on
// the whole boundary), and the size map's basic properties.
#include <gtest/gtest.h>

#include <cmath>
#include <set>

#include "fea/estimate.h"
#include "fea/mesher.h"
#include "fea/solve.h"
#include "fea/tet_geometry.h"
#include "fea/tet_integrals.h"
#include "tests/fea/fea_parts.h"

namespace feaprep::fea {
namespace {

Material steel() {
  Material m;
  m.youngs_modulus = 210000;
  m.poisson_ratio = 0.3;
  return m;
}

// u, its gradient (du_i/dx_j) and the body force b = -div sigma = -(mu lap u + (lambda + mu)
// grad div u), for degree 2 (p = 1) or 3 (p = 2), scaled by s.
struct Manufactured {
  int degree;
  double s = 1e-3;
  Eigen::Vector3d u(const Eigen::Vector3d& x) const {
    if (degree == 2) return s * Eigen::Vector3d(x[0] * x[0] + x[1] * x[2], x[1] * x[1] + x[0] * x[2], x[2] * x[2] + x[0] * x[1]);
    return s * Eigen::Vector3d(std::pow(x[0], 3) + x[1] * x[1] * x[2], std::pow(x[1], 3) + x[2] * x[2] * x[0],
                               std::pow(x[2], 3) + x[0] * x[0] * x[1]);
  }
  Eigen::Matrix3d grad(const Eigen::Vector3d& x) const {
    Eigen::Matrix3d g;
    if (degree == 2) g << 2 * x[0], x[2], x[1], x[2], 2 * x[1], x[0], x[1], x[0], 2 * x[2];
    else
      g << 3 * x[0] * x[0], 2 * x[1] * x[2], x[1] * x[1], x[2] * x[2], 3 * x[1] * x[1], 2 * x[2] * x[0],
          2 * x[0] * x[1], x[0] * x[0], 3 * x[2] * x[2];
    return s * g;
  }
  Eigen::Vector3d body(const Eigen::Vector3d& x, const Material& m) const {
    const double E = m.youngs_modulus, nu = m.poisson_ratio;
    const double lambda = E * nu / ((1 + nu) * (1 - 2 * nu)), mu = E / (2 * (1 + nu));
    Eigen::Vector3d lap, grad_div;
    if (degree == 2) lap << 2, 2, 2, grad_div << 2, 2, 2;
    else lap << 6 * x[0] + 2 * x[2], 6 * x[1] + 2 * x[0], 6 * x[2] + 2 * x[1], grad_div << 6 * x[0], 6 * x[1], 6 * x[2];
    return -s * (mu * lap + (lambda + mu) * grad_div);
  }
  Tensor6 stress(const Eigen::Vector3d& x, const Material& m) const {
    const Eigen::Matrix3d g = grad(x);
    Eigen::Matrix<double, 6, 1> eps;
    eps << g(0, 0), g(1, 1), g(2, 2), g(0, 1) + g(1, 0), g(1, 2) + g(2, 1), g(0, 2) + g(2, 0);
    const Eigen::Matrix<double, 6, 1> sig = m.elasticity() * eps;
    return {sig[0], sig[1], sig[2], sig[3], sig[4], sig[5]};
  }
};

Eigen::Vector3d at(const TetMesh& m, int node) { return {m.nodes[node][0], m.nodes[node][1], m.nodes[node][2]}; }

struct Run {
  long dofs;
  double h, true_error, estimated, effectivity;
};

Run manufactured_run(int order, int n, EstimateOptions::Recovery recovery = EstimateOptions::Recovery::SPR) {
  MeshOptions mo;
  mo.order = order;
  mo.max_volume = 0.5 / (n * n * n);
  const TetMesh m = mesh_surface(test::box_surface({1, 1, 1}, {n, n, n}), mo, nullptr);
  const Manufactured mf{order + 1};
  const Material mat = steel();
  // the exact displacement on every boundary node
  std::set<int> boundary;
  for (long f = 0; f < m.num_faces(); ++f)
    for (int a = 0; a < m.nodes_per_face(); ++a) boundary.insert(m.face(f)[a]);
  Dirichlet d;
  for (int node : boundary) {
    const Eigen::Vector3d u = mf.u(at(m, node));
    for (int k = 0; k < 3; ++k) d.dofs.push_back(3 * node + k), d.values.push_back(u[k]), d.owner.push_back(0);
  }
  // body force, linear (or constant) inside each element: f_a = V sum_c (1/V int N_a L_c) b(x_c)
  const Eigen::MatrixXd W = tet_product_integrals(order, 1);
  Eigen::VectorXd f = Eigen::VectorXd::Zero(3 * m.num_nodes());
  double volume = 0;
  for (long e = 0; e < m.num_tets(); ++e) {
    const double V = tet_signed_volume(m.nodes, m.tet(e));
    volume += V;
    for (int a = 0; a < m.nodes_per_tet(); ++a)
      for (int c = 0; c < 4; ++c) f.segment<3>(3 * m.tet(e)[a]) += V * W(a, c) * mf.body(at(m, m.tet(e)[c]), mat);
  }
  SolveSummary sum;
  const Solution sol = solve_system(m, mat, d, f, 1, SolveOptions{}, &sum);
  std::vector<Tensor6> exact(m.num_nodes());
  for (long i = 0; i < m.num_nodes(); ++i) exact[i] = mf.stress(at(m, static_cast<int>(i)), mat);
  Run r;
  r.dofs = sum.dofs;
  r.h = std::cbrt(volume / m.num_tets());
  r.true_error = energy_error_against(m, mat, sol, exact);
  EstimateOptions eo;
  eo.recovery = recovery;
  r.estimated = estimate_error(m, mat, sol, eo, nullptr).error_norm;
  r.effectivity = r.estimated / r.true_error;
  std::printf("P%d n=%d: %7ld dofs, h %.4f, true %.4e, estimated %.4e, effectivity %.3f\n", order, n, r.dofs, r.h,
              r.true_error, r.estimated, r.effectivity);
  return r;
}

void effectivity_study(int order, std::vector<int> ns) {
  std::vector<Run> runs;
  for (int n : ns) runs.push_back(manufactured_run(order, n));
  const Run& fine = runs.back();
  EXPECT_GT(fine.effectivity, 0.8);
  EXPECT_LT(fine.effectivity, 1.2);
  EXPECT_LE(std::abs(fine.effectivity - 1), std::abs(runs.front().effectivity - 1) + 0.02);
  // the true energy error converges at the rate of the element: O(h^p) for a smooth solution
  const double rate = std::log(runs.front().true_error / fine.true_error) / std::log(runs.front().h / fine.h);
  std::printf("P%d: energy-norm error order in h %.2f (expected %d)\n", order, rate, order);
  EXPECT_NEAR(rate, order, 0.35);
}

TEST(Estimator, EffectivityP1) { effectivity_study(1, {2, 4, 8, 16}); }
TEST(Estimator, EffectivityP2) { effectivity_study(2, {2, 4, 8, 16}); }

TEST(Estimator, ExactForTheFieldsItCanRepresent) {
  // a linear displacement: the FE stress is exact, so the estimate is (nearly) zero
  MeshOptions mo;
  mo.max_volume = 0.01;
  const TetMesh m = mesh_surface(test::box_surface({1, 1, 1}, {2, 2, 2}), mo, nullptr);
  Model model;
  model.material = steel();
  model.constraints = {{"xmin", {true, false, false}, {0, 0, 0}},
                       {"ymin", {false, true, false}, {0, 0, 0}},
                       {"zmin", {false, false, true}, {0, 0, 0}}};
  model.loads = {{"xmax", Load::Kind::Traction, {100, 0, 0}, 0}};
  const Solution sol = solve(m, model, SolveOptions{}, nullptr);
  EstimateSummary s;
  const Estimate est = estimate_error(m, model.material, sol, EstimateOptions{}, &s);
  EXPECT_LT(est.eta, 1e-9);
}

}  // namespace
}  // namespace feaprep::fea
