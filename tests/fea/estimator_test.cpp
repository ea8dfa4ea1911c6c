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

using test::steel;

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

namespace feaprep::fea {
namespace {

// The L-shaped bracket: cubes (0,0,0), (1,0,0), (0,0,1); the re-entrant edge runs along y at
// x = z = 1. Clamped on top of the vertical arm (z = 2), pulled down at the end of the
// horizontal arm (x = 2).
TriSurface l_bracket() {
  TriSurface s = test::cube_union_surface({{0, 0, 0}, {1, 0, 0}, {0, 0, 1}}, 1);
  test::tag_plane(&s, "top", 2, 2.0);
  test::tag_plane(&s, "end", 0, 2.0);
  return s;
}

Model l_bracket_model() {
  Model m;
  m.material = steel();
  m.constraints = {{"top", {true, true, true}, {0, 0, 0}}};
  m.loads = {{"end", Load::Kind::Force, {0, 0, -100}, 0}};
  return m;
}

SizeField size_field_of(const TetMesh& m, const Estimate& est) {
  SizeField sf;
  std::vector<int> id(m.num_nodes(), -1);
  for (long e = 0; e < m.num_tets(); ++e) {
    std::array<int, 4> t{};
    for (int a = 0; a < 4; ++a) {
      const int v = m.tet(e)[a];
      if (id[v] < 0) {
        id[v] = static_cast<int>(sf.points.size());
        sf.points.push_back(m.nodes[v]);
        sf.size.push_back(est.target_size[v]);
      }
      t[a] = id[v];
    }
    sf.tets.push_back(t);
  }
  return sf;
}

struct Point {
  long dofs;
  double eta;
};

// eta of the uniform sequence, interpolated in log-log at `dofs`
double uniform_eta_at(const std::vector<Point>& u, long dofs) {
  for (size_t i = 1; i < u.size(); ++i)
    if (dofs <= u[i].dofs || i + 1 == u.size()) {
      const double t = std::log(double(dofs) / u[i - 1].dofs) / std::log(double(u[i].dofs) / u[i - 1].dofs);
      return std::exp(std::log(u[i - 1].eta) + t * (std::log(u[i].eta) - std::log(u[i - 1].eta)));
    }
  return u.back().eta;
}

TEST(Estimator, AdaptedMeshesBeatUniformRefinementOnTheLBracket) {
  const TriSurface surface = l_bracket();
  const Model model = l_bracket_model();
  std::vector<Point> uniform, adapted;
  for (double a : {0.02, 0.0025, 0.0003125}) {
    MeshOptions o;
    o.order = 2;
    o.max_volume = a;
    const TetMesh m = mesh_surface(surface, o, nullptr);
    SolveSummary s;
    const Solution sol = solve(m, model, SolveOptions{}, &s);
    const Estimate est = estimate_error(m, model.material, sol, EstimateOptions{}, nullptr);
    uniform.push_back({s.dofs, est.eta});
    std::printf("uniform  %7ld dofs  eta %.4f\n", s.dofs, est.eta);
  }
  // start from the coarsest uniform mesh; each step asks for half the current error
  MeshOptions o;
  o.order = 2;
  o.max_volume = 0.02;
  TetMesh m = mesh_surface(surface, o, nullptr);
  for (int step = 0; step < 4; ++step) {
    SolveSummary s;
    const Solution sol = solve(m, model, SolveOptions{}, &s);
    EstimateOptions eo;
    EstimateSummary es;
    Estimate est = estimate_error(m, model.material, sol, eo, &es);
    if (step > 0) {
      adapted.push_back({s.dofs, est.eta});
      std::printf("adapted  %7ld dofs  eta %.4f  (uniform at these dofs: %.4f)\n", s.dofs, est.eta,
                  uniform_eta_at(uniform, s.dofs));
    }
    if (step == 3) break;
    eo.target_error = 0.5 * est.eta;
    est = estimate_error(m, model.material, sol, eo, &es);
    if (step == 0) {
      // the size field is smallest along the re-entrant edge (x = z = 1)
      long smallest = 0;
      for (long i = 0; i < m.num_nodes(); ++i)
        if (est.target_size[i] > 0 && est.target_size[i] < est.target_size[smallest]) smallest = i;
      const auto& p = m.nodes[smallest];
      EXPECT_LT(std::hypot(p[0] - 1, p[2] - 1), 0.15) << "smallest size at " << p[0] << " " << p[1] << " " << p[2];
    }
    MeshOptions next;
    next.order = 2;
    next.size = size_field_of(m, est);
    m = mesh_surface(surface, next, nullptr);
  }
  ASSERT_EQ(adapted.size(), 3u);
  for (const Point& p : adapted) EXPECT_LT(p.eta, uniform_eta_at(uniform, p.dofs)) << p.dofs << " dofs";
}

}  // namespace
}  // namespace feaprep::fea

namespace feaprep::fea {
namespace {

// TetGen follows a size field: h(x) = 0.04 + 0.2 x on the unit cube (linear, so the
// background mesh interpolates it exactly). Edge length over h at the edge's midpoint.
TEST(Estimator, MeshesFollowTheSizeField) {
  const TriSurface s = test::box_surface({1, 1, 1}, {1, 1, 1});
  const TetMesh bg = mesh_surface(s, MeshOptions{}, nullptr);
  auto h = [](const std::array<double, 3>& x) { return 0.04 + 0.2 * x[0]; };
  MeshOptions o;
  for (long i = 0; i < bg.num_nodes(); ++i) o.size.points.push_back(bg.nodes[i]), o.size.size.push_back(h(bg.nodes[i]));
  for (long e = 0; e < bg.num_tets(); ++e) o.size.tets.push_back({bg.tet(e)[0], bg.tet(e)[1], bg.tet(e)[2], bg.tet(e)[3]});
  const TetMesh m = mesh_surface(s, o, nullptr);
  std::vector<double> ratio;
  std::set<std::pair<int, int>> seen;
  for (long e = 0; e < m.num_tets(); ++e)
    for (const auto& ed : kTetEdge) {
      int a = m.tet(e)[ed[0]], b = m.tet(e)[ed[1]];
      if (a > b) std::swap(a, b);
      if (!seen.insert({a, b}).second) continue;
      const auto& p = m.nodes[a];
      const auto& q = m.nodes[b];
      const std::array<double, 3> mid{0.5 * (p[0] + q[0]), 0.5 * (p[1] + q[1]), 0.5 * (p[2] + q[2])};
      ratio.push_back(std::sqrt(std::pow(p[0] - q[0], 2) + std::pow(p[1] - q[1], 2) + std::pow(p[2] - q[2], 2)) / h(mid));
    }
  std::sort(ratio.begin(), ratio.end());
  const double median = ratio[ratio.size() / 2];
  long within = 0;
  for (double r : ratio) within += (r >= 0.5 && r <= 2.0);
  const double share = double(within) / ratio.size();
  std::printf("%zu edges: length / target: median %.3f, 5%% %.3f, 95%% %.3f, %.1f%% within [1/2, 2]\n", ratio.size(),
              median, ratio[ratio.size() / 20], ratio[ratio.size() * 19 / 20], 100 * share);
  EXPECT_GT(median, 0.5);
  EXPECT_LT(median, 2.0);
  EXPECT_GT(share, 0.95);
}

}  // namespace
}  // namespace feaprep::fea
