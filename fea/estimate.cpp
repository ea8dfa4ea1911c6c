// estimate.cpp: SPR recovery, element errors, eta and the size map (see estimate.h).
#include "fea/estimate.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <queue>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>

#include "common/error.h"
#include "fea/elements.h"
#include "fea/tet_geometry.h"
#include "fea/tet_integrals.h"

namespace feaprep::fea {

bool EstimateOptions::is_valid(std::string* why) const {
  if (!(target_error > 0 && target_error < 1)) return *why = "target_error must be in (0, 1)", false;
  if (!(h_min >= 0 && h_max >= 0 && std::isfinite(h_min) && std::isfinite(h_max)))
    return *why = "h_min and h_max must be >= 0", false;
  if (h_max > 0 && h_min > h_max) return *why = "h_min must not exceed h_max", false;
  if (!(grading > 1 && std::isfinite(grading))) return *why = "grading must be > 1", false;
  return true;
}

namespace {

// Barycentric coordinates of the nodes of a tet: corners, then mid-sides (VTK order).
std::array<double, 4> node_L(int a) {
  std::array<double, 4> L{};
  if (a < 4) L[a] = 1;
  else L[kTetEdge[a - 4][0]] = L[kTetEdge[a - 4][1]] = 0.5;
  return L;
}

Eigen::Vector3d point_at(const TetMesh& m, long e, const std::array<double, 4>& L) {
  Eigen::Vector3d x = Eigen::Vector3d::Zero();
  for (int i = 0; i < 4; ++i)
    x += L[i] * Eigen::Vector3d(m.nodes[m.tet(e)[i]][0], m.nodes[m.tet(e)[i]][1], m.nodes[m.tet(e)[i]][2]);
  return x;
}

// The polynomial basis of degree p at local coordinates y.
Eigen::VectorXd basis(int p, const Eigen::Vector3d& y) {
  Eigen::VectorXd b(p == 1 ? 4 : 10);
  b.head<4>() << 1, y[0], y[1], y[2];
  if (p == 2) b.tail<6>() << y[0] * y[0], y[1] * y[1], y[2] * y[2], y[0] * y[1], y[1] * y[2], y[0] * y[2];
  return b;
}

// ||e||_K^2 = V sum_ab M_ab Delta_a^T C^-1 Delta_b, Delta at the element's nodes.
double element_error2(const Eigen::MatrixXd& M, const Eigen::Matrix<double, 6, 6>& Cinv, double V,
                      const std::vector<Eigen::Matrix<double, 6, 1>>& delta) {
  double s = 0;
  for (int a = 0; a < M.rows(); ++a)
    for (int b = 0; b < M.cols(); ++b) s += M(a, b) * delta[a].dot(Cinv * delta[b]);
  return V * s;
}

}  // namespace

double energy_error_against(const TetMesh& m, const Material& mat, const Solution& sol,
                            const std::vector<Tensor6>& exact) {
  const Eigen::MatrixXd M = tet_product_integrals(m.order, m.order);
  const Eigen::Matrix<double, 6, 6> Cinv = mat.elasticity().inverse();
  const int npe = m.nodes_per_tet();
  double total = 0;
  std::vector<Eigen::Matrix<double, 6, 1>> delta(npe);
  for (long e = 0; e < m.num_tets(); ++e) {
    for (int a = 0; a < npe; ++a) {
      const Tensor6 sh = stress_at(m, mat, sol.u, e, node_L(a));
      for (int k = 0; k < 6; ++k) delta[a][k] = exact[m.tet(e)[a]][k] - sh[k];
    }
    total += element_error2(M, Cinv, tet_signed_volume(m.nodes, m.tet(e)), delta);
  }
  return std::sqrt(total);
}

Estimate estimate_error(const TetMesh& m, const Material& mat, const Solution& sol, const EstimateOptions& o,
                        EstimateSummary* summary) {
  const auto t0 = std::chrono::steady_clock::now();
  std::string why;
  if (!o.is_valid(&why)) throw Error("estimate", "", "", -1, "invalid option: " + why);
  if (sol.u.size() != 3 * m.num_nodes() || static_cast<long>(sol.node_stress.size()) != m.num_nodes())
    throw Error("estimate", "", "", -1, "the solution does not belong to this mesh");
  const int p = m.order, npe = m.nodes_per_tet();
  const long ne = m.num_tets(), nn = m.num_nodes();
  EstimateSummary sum;
  Estimate est;

  // FE stress at the sampling points of each element
  const TetQuadrature q = tet_quadrature(p == 1 ? 1 : 2);
  std::vector<std::vector<Tensor6>> samples(ne, std::vector<Tensor6>(q.n));
  for (long e = 0; e < ne; ++e)
    for (int s = 0; s < q.n; ++s) samples[e][s] = stress_at(m, mat, sol.u, e, q.L[s]);

  // 1. recovery
  est.recovered_stress = sol.node_stress;
  if (o.recovery == EstimateOptions::Recovery::SPR) {
    std::vector<std::vector<long>> around(nn);  // elements around each corner node
    for (long e = 0; e < ne; ++e)
      for (int a = 0; a < 4; ++a) around[m.tet(e)[a]].push_back(e);
    // fits of interior patches are preferred; those of boundary patches (thin, one-sided) only
    // fill nodes that no interior patch reaches
    std::vector<char> on_boundary(nn, 0);
    for (long f = 0; f < m.num_faces(); ++f)
      for (int a = 0; a < m.nodes_per_face(); ++a) on_boundary[m.face(f)[a]] = 1;
    std::vector<Tensor6> acc(nn, Tensor6{}), acc_b(nn, Tensor6{});
    std::vector<int> count(nn, 0), count_b(nn, 0);
    const int terms = p == 1 ? 4 : 10;
    for (long v = 0; v < nn; ++v) {
      if (around[v].empty()) continue;  // a mid-side node
      ++sum.patches;
      const Eigen::Vector3d xv(m.nodes[v][0], m.nodes[v][1], m.nodes[v][2]);
      double h = 0;
      for (long e : around[v])
        for (int a = 0; a < 4; ++a) h = std::max(h, (point_at(m, e, node_L(a)) - xv).norm());
      Eigen::MatrixXd A = Eigen::MatrixXd::Zero(terms, terms);
      Eigen::Matrix<double, Eigen::Dynamic, 6> B = Eigen::Matrix<double, Eigen::Dynamic, 6>::Zero(terms, 6);
      long points = 0;
      for (long e : around[v])
        for (int s = 0; s < q.n; ++s) {
          const Eigen::VectorXd P = basis(p, (point_at(m, e, q.L[s]) - xv) / h);
          A += P * P.transpose();
          for (int k = 0; k < 6; ++k) B.col(k) += P * samples[e][s][k];
          ++points;
        }
      // enough points, and not all on a plane or a line: the normal matrix is well conditioned
      bool ok = points >= terms + terms / 2;
      if (ok) {
        Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(A, Eigen::EigenvaluesOnly);
        ok = es.eigenvalues()[0] > 1e-10 * es.eigenvalues()[terms - 1];
      }
      if (!ok) {
        ++sum.patches_skipped;
        continue;
      }
      const Eigen::Matrix<double, Eigen::Dynamic, 6> coef = A.ldlt().solve(B);
      for (long e : around[v])
        for (int a = 0; a < npe; ++a) {
          const int node = m.tet(e)[a];
          const Eigen::VectorXd P = basis(p, (point_at(m, e, node_L(a)) - xv) / h);
          auto& A_ = on_boundary[v] ? acc_b : acc;
          for (int k = 0; k < 6; ++k) A_[node][k] += P.dot(coef.col(k));
          ++(on_boundary[v] ? count_b : count)[node];
        }
    }
    for (long i = 0; i < nn; ++i) {
      if (count[i] > 0)
        for (int k = 0; k < 6; ++k) est.recovered_stress[i][k] = acc[i][k] / count[i];
      else if (count_b[i] > 0)
        for (int k = 0; k < 6; ++k) est.recovered_stress[i][k] = acc_b[i][k] / count_b[i];
      else
        ++sum.nodes_averaged;
    }
  }

  // 2. element errors
  const Eigen::MatrixXd M = tet_product_integrals(p, p);
  const Eigen::Matrix<double, 6, 6> Cinv = mat.elasticity().inverse();
  est.element_error.resize(ne);
  est.error_density.resize(ne);
  est.element_size.resize(ne);
  std::vector<double> volume(ne);
  double error2 = 0;
  std::vector<Eigen::Matrix<double, 6, 1>> delta(npe);
  for (long e = 0; e < ne; ++e) {
    for (int a = 0; a < npe; ++a) {
      const Tensor6 sh = stress_at(m, mat, sol.u, e, node_L(a));
      for (int k = 0; k < 6; ++k) delta[a][k] = est.recovered_stress[m.tet(e)[a]][k] - sh[k];
    }
    volume[e] = tet_signed_volume(m.nodes, m.tet(e));
    const double e2 = element_error2(M, Cinv, volume[e], delta);
    est.element_error[e] = std::sqrt(std::max(e2, 0.0));
    est.error_density[e] = e2 / volume[e];
    est.element_size[e] = std::cbrt(6.0 * std::sqrt(2.0) * volume[e]);
    error2 += e2;
  }
  // 3. eta
  const double u2 = 2.0 * sol.strain_energy;
  est.error_norm = std::sqrt(error2);
  est.energy_norm = std::sqrt(u2);
  est.eta = (u2 + error2) > 0 ? std::sqrt(error2 / (u2 + error2)) : 0;

  // 4. size map
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(1e300), hi = -lo;
  for (const auto& x : m.nodes) {
    const Eigen::Vector3d y(x[0], x[1], x[2]);
    lo = lo.cwiseMin(y);
    hi = hi.cwiseMax(y);
  }
  const double diag = (hi - lo).norm();
  const double h_min = o.h_min > 0 ? o.h_min : 1e-3 * diag;
  const double h_max = o.h_max > 0 ? o.h_max : 0.25 * diag;
  const double d = 3, expo = 2 * p + d;
  const double E2 = o.target_error * o.target_error / (1 - o.target_error * o.target_error) * u2;
  double S = 0;
  std::vector<double> C(ne);
  for (long e = 0; e < ne; ++e) {
    C[e] = est.element_error[e] * est.element_error[e] / std::pow(est.element_size[e], expo);
    S += std::pow(est.element_size[e], d) * std::pow(C[e], d / expo);
  }
  est.element_target.resize(ne);
  const double scale = S > 0 ? std::pow(E2 / S, 1.0 / (2 * p)) : h_max;
  for (long e = 0; e < ne; ++e)
    est.element_target[e] = C[e] > 0 ? scale * std::pow(C[e], -1.0 / expo) : h_max;

  // node sizes (corners), limits, grading
  std::vector<double> hsum(nn, 0);
  std::vector<int> hcount(nn, 0);
  for (long e = 0; e < ne; ++e)
    for (int a = 0; a < 4; ++a) {
      hsum[m.tet(e)[a]] += est.element_target[e];
      ++hcount[m.tet(e)[a]];
    }
  est.target_size.assign(nn, 0);
  for (long i = 0; i < nn; ++i)
    if (hcount[i]) est.target_size[i] = std::clamp(hsum[i] / hcount[i], h_min, h_max);
  // grading: h_j <= g h_i along every edge; smallest sizes first (Dijkstra on log h)
  std::vector<std::vector<int>> nbr(nn);
  for (long e = 0; e < ne; ++e)
    for (const auto& ed : kTetEdge) {
      nbr[m.tet(e)[ed[0]]].push_back(m.tet(e)[ed[1]]);
      nbr[m.tet(e)[ed[1]]].push_back(m.tet(e)[ed[0]]);
    }
  using Item = std::pair<double, int>;
  std::priority_queue<Item, std::vector<Item>, std::greater<Item>> heap;
  for (long i = 0; i < nn; ++i)
    if (hcount[i]) heap.push({est.target_size[i], static_cast<int>(i)});
  while (!heap.empty()) {
    const auto [h, i] = heap.top();
    heap.pop();
    if (h > est.target_size[i]) continue;  // stale
    for (int j : nbr[i])
      if (est.target_size[j] > o.grading * h) {
        est.target_size[j] = o.grading * h;
        heap.push({est.target_size[j], j});
      }
  }
  std::vector<double> corner_sizes;
  for (long i = 0; i < nn; ++i)
    if (hcount[i]) corner_sizes.push_back(est.target_size[i]);
  if (p == 2)
    for (long e = 0; e < ne; ++e)
      for (int k = 0; k < 6; ++k)
        est.target_size[m.tet(e)[4 + k]] =
            0.5 * (est.target_size[m.tet(e)[kTetEdge[k][0]]] + est.target_size[m.tet(e)[kTetEdge[k][1]]]);

  sum.eta = est.eta;
  sum.error_norm = est.error_norm;
  sum.energy_norm = est.energy_norm;
  std::sort(corner_sizes.begin(), corner_sizes.end());
  if (!corner_sizes.empty()) {
    sum.size_min = corner_sizes.front();
    sum.size_max = corner_sizes.back();
    sum.size_median = corner_sizes[corner_sizes.size() / 2];
  }
  for (long e = 0; e < ne; ++e) {
    double h = 0;
    for (int a = 0; a < 4; ++a) h += est.target_size[m.tet(e)[a]] / 4;
    sum.predicted_elements += std::pow(est.element_size[e] / h, 3);
  }
  sum.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (summary) *summary = sum;
  return est;
}

}  // namespace feaprep::fea
