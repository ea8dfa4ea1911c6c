// solve.cpp: the analysis driver and the recovery of strains, stresses and reactions.
#include "fea/solve.h"

#include <algorithm>
#include <chrono>
#include <cmath>

#include <Eigen/Eigenvalues>

#include "common/error.h"
#include "common/parallel_for.h"
#include "fea/elements.h"
#include "fea/rigid_modes.h"
#include "fea/two_level_pcg.h"

namespace feaprep::fea {

double von_mises(const Tensor6& s) {
  const double a = s[0] - s[1], b = s[1] - s[2], c = s[2] - s[0];
  return std::sqrt(0.5 * (a * a + b * b + c * c) + 3 * (s[3] * s[3] + s[4] * s[4] + s[5] * s[5]));
}

std::array<double, 3> principal(const Tensor6& s) {
  Eigen::Matrix3d m;
  m << s[0], s[3], s[5], s[3], s[1], s[4], s[5], s[4], s[2];
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es;
  es.computeDirect(m, Eigen::EigenvaluesOnly);
  const Eigen::Vector3d l = es.eigenvalues();  // ascending
  return {l[2], l[1], l[0]};
}

namespace {

double seconds_since(std::chrono::steady_clock::time_point t) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
}

// Imposes u_c: f_f -= K_fc u_c, then rows and columns of constrained DOFs become identity
// (keeping K's diagonal there, so the scale of the matrix is not disturbed), f_c = K_cc u_c.
// Before that, the constrained columns are copied out: by symmetry they are the rows that
// give the reactions r_c = K_c. u - f_c.
struct ReactionRows {
  std::vector<std::vector<std::pair<int, double>>> cols;  // per constrained DOF
};

ReactionRows impose(SparseMatrix* K, Eigen::VectorXd* f, const Dirichlet& d) {
  const long n = K->rows();
  std::vector<char> fixed(n, 0);
  Eigen::VectorXd uc = Eigen::VectorXd::Zero(n);
  for (size_t j = 0; j < d.dofs.size(); ++j) {
    fixed[d.dofs[j]] = 1;
    uc[d.dofs[j]] = d.values[j];
  }
  ReactionRows rr;
  rr.cols.resize(d.dofs.size());
  for (size_t j = 0; j < d.dofs.size(); ++j) {
    const int c = d.dofs[j];
    for (SparseMatrix::InnerIterator it(*K, c); it; ++it) {
      rr.cols[j].emplace_back(static_cast<int>(it.row()), it.value());
      if (!fixed[it.row()]) (*f)[it.row()] -= it.value() * uc[c];
    }
  }
  zero_fixed_off_diagonal(K, fixed);
  for (size_t j = 0; j < d.dofs.size(); ++j) {
    const int c = d.dofs[j];
    (*f)[c] = K->coeff(c, c) * uc[c];
  }
  return rr;
}

// Strain at barycentric point L of element e.
template <int NPE>
Tensor6 strain_at(const TetMesh& m, long e, const Eigen::Matrix<double, 4, 3>& G, const Eigen::VectorXd& u,
                  const std::array<double, 4>& L) {
  const Eigen::Matrix<double, 6, 3 * NPE> B = strain_matrix<NPE>(tet_shape_gradients<NPE>(G, L));
  Eigen::Matrix<double, 3 * NPE, 1> ue;
  const int* c = m.tet(e);
  for (int a = 0; a < NPE; ++a) ue.template segment<3>(3 * a) = u.segment<3>(3 * c[a]);
  const Eigen::Matrix<double, 6, 1> eps = B * ue;
  return {eps[0], eps[1], eps[2], eps[3], eps[4], eps[5]};
}

Tensor6 stress_of(const Eigen::Matrix<double, 6, 6>& D, const Tensor6& eps) {
  const Eigen::Matrix<double, 6, 1> s = D * Eigen::Map<const Eigen::Matrix<double, 6, 1>>(eps.data());
  return {s[0], s[1], s[2], s[3], s[4], s[5]};
}

template <int NPE>
void recover(const TetMesh& m, const Material& mat, const Eigen::VectorXd& u, int threads, Solution* sol) {
  const long ne = m.num_tets(), nn = m.num_nodes();
  const Eigen::Matrix<double, 6, 6> D = mat.elasticity();
  sol->element_strain.resize(ne);
  sol->element_stress.resize(ne);
  sol->element_von_mises.resize(ne);
  sol->element_principal.resize(ne);
  sol->element_energy_density.resize(ne);
  std::vector<double> volume(ne);
  std::vector<Tensor6> at_nodes(static_cast<size_t>(ne) * NPE);
  // barycentric coordinates of the nodes: corners, then mid-sides
  std::array<std::array<double, 4>, NPE> node_L{};
  for (int a = 0; a < 4; ++a) node_L[a][a] = 1;
  if constexpr (NPE == 10)
    for (int k = 0; k < 6; ++k) node_L[4 + k][kTetEdge[k][0]] = node_L[4 + k][kTetEdge[k][1]] = 0.5;
  const TetQuadrature q = tet_quadrature(NPE == 4 ? 1 : 2);
  parallel_for(ne, threads, 512, [&](long e) {
    const int* c = m.tet(e);
    Eigen::Matrix<double, 4, 3> X, G;
    for (int i = 0; i < 4; ++i)
      for (int k = 0; k < 3; ++k) X(i, k) = m.nodes[c[i]][k];
    volume[e] = tet_gradients(X, &G);
    const Tensor6 eps = strain_at<NPE>(m, e, G, u, {0.25, 0.25, 0.25, 0.25});
    const Tensor6 sig = stress_of(D, eps);
    sol->element_strain[e] = eps;
    sol->element_stress[e] = sig;
    sol->element_von_mises[e] = von_mises(sig);
    sol->element_principal[e] = principal(sig);
    double w = 0;  // energy density: (1/V) integral of 1/2 eps^T D eps (exact: degree 2)
    for (int p = 0; p < q.n; ++p) {
      const Tensor6 ep = strain_at<NPE>(m, e, G, u, q.L[p]);
      const Tensor6 sp = stress_of(D, ep);
      double s = 0;
      for (int k = 0; k < 6; ++k) s += sp[k] * ep[k];
      w += q.w[p] * 0.5 * s;
    }
    sol->element_energy_density[e] = w;
    for (int a = 0; a < NPE; ++a) at_nodes[static_cast<size_t>(e) * NPE + a] = stress_of(D, strain_at<NPE>(m, e, G, u, node_L[a]));
  });
  sol->node_stress.assign(nn, Tensor6{});
  std::vector<double> weight(nn, 0.0);
  sol->strain_energy = 0;
  for (long e = 0; e < ne; ++e) {
    const int* c = m.tet(e);
    sol->strain_energy += sol->element_energy_density[e] * volume[e];
    for (int a = 0; a < NPE; ++a) {
      const Tensor6& s = at_nodes[static_cast<size_t>(e) * NPE + a];
      for (int k = 0; k < 6; ++k) sol->node_stress[c[a]][k] += volume[e] * s[k];
      weight[c[a]] += volume[e];
    }
  }
  sol->node_von_mises.resize(nn);
  sol->node_principal.resize(nn);
  for (long i = 0; i < nn; ++i) {
    for (double& x : sol->node_stress[i]) x /= weight[i];
    sol->node_von_mises[i] = von_mises(sol->node_stress[i]);
    sol->node_principal[i] = principal(sol->node_stress[i]);
  }
}

}  // namespace

Tensor6 stress_at(const TetMesh& m, const Material& mat, const Eigen::VectorXd& u, long e,
                  const std::array<double, 4>& L) {
  const int* c = m.tet(e);
  Eigen::Matrix<double, 4, 3> X, G;
  for (int i = 0; i < 4; ++i)
    for (int k = 0; k < 3; ++k) X(i, k) = m.nodes[c[i]][k];
  tet_gradients(X, &G);
  const Tensor6 eps = m.order == 2 ? strain_at<10>(m, e, G, u, L) : strain_at<4>(m, e, G, u, L);
  return stress_of(mat.elasticity(), eps);
}

Solution solve(const TetMesh& m, const Model& model, const SolveOptions& o, SolveSummary* summary) {
  const auto t0 = std::chrono::steady_clock::now();
  std::string why;
  if (!model.material.is_valid(&why)) throw Error("solve", model.source, "material", -1, why);
  for (double g : model.gravity)
    if (!std::isfinite(g)) throw Error("solve", model.source, "", -1, "gravity is not finite");
  if (m.num_tets() == 0) throw Error("solve", model.source, "", -1, "the mesh has no elements");
  if (model.constraints.empty())
    throw Error("solve", model.source, "", -1, "no constraints: the body is free to move (6 rigid-body motions)");
  const Dirichlet d = build_dirichlet(m, model);
  const FreeMotions free = free_rigid_modes(m, d);
  if (free.count > 0) {
    std::string list;
    for (const auto& f : free.what) list += (list.empty() ? "" : ", ") + f;
    throw Error("solve", model.source, "", -1,
                "the constraints leave " + std::to_string(free.count) +
                    " rigid-body motion(s) free, so the system is singular (hold more components in [[fixed]]): " + list);
  }
  std::vector<AppliedLoad> applied;
  const Eigen::VectorXd f = load_vector(m, model, &applied);
  const double t_setup = seconds_since(t0);
  Solution sol;
  try {
    sol = solve_system(m, model.material, d, f, static_cast<int>(model.constraints.size()), o, summary);
  } catch (const Error& e) {
    if (!e.file().empty()) throw;
    throw Error("solve", model.source, e.element(), e.index(), e.reason());
  }
  for (size_t c = 0; c < model.constraints.size(); ++c) sol.reactions[c].region = model.constraints[c].region;
  sol.applied = applied;
  if (summary) {
    summary->t_setup += t_setup;
    summary->t_total = seconds_since(t0);
  }
  return sol;
}

Solution solve_system(const TetMesh& m, const Material& material, const Dirichlet& d, const Eigen::VectorXd& f_ext,
                      int n_owners, const SolveOptions& o, SolveSummary* summary) {
  const auto t0 = std::chrono::steady_clock::now();
  const int threads = resolve_threads(o.threads);
  SolveSummary s;
  s.nodes = m.num_nodes();
  s.elements = m.num_tets();
  s.dofs = 3 * m.num_nodes();
  s.order = m.order;
  s.constrained_dofs = static_cast<long>(d.dofs.size());
  Solution sol;

  auto t = std::chrono::steady_clock::now();
  SparseMatrix K = assemble_stiffness(m, material, threads, &s.assembly);
  Eigen::VectorXd f = f_ext;
  const ReactionRows rr = impose(&K, &f, d);
  if (o.fault_indefinite) K.coeffRef(0, 0) = -1e3 * std::abs(K.coeff(0, 0)) - 1;
  s.t_assemble = seconds_since(t);

  t = std::chrono::steady_clock::now();
  const long n = K.rows();
  const bool direct = o.linear.method == LinearSolverOptions::Method::Direct ||
                      (o.linear.method == LinearSolverOptions::Method::Auto && n <= o.linear.direct_max_dofs);
  if (!direct && m.order == 2) {
    sol.u = solve_two_level_pcg(m, material, d, K, f, o.linear, threads, &s.linear);
  } else {
    LinearSolverOptions lo = o.linear;
    lo.method = direct ? LinearSolverOptions::Method::Direct : LinearSolverOptions::Method::Iterative;
    sol.u = solve_linear(K, f, lo, &s.linear);
  }
  for (size_t j = 0; j < d.dofs.size(); ++j) sol.u[d.dofs[j]] = d.values[j];
  s.t_solve = seconds_since(t);
  K = SparseMatrix();

  t = std::chrono::steady_clock::now();
  // reactions: r_c = (K u)_c - f_c, summed per owner
  sol.reactions.resize(n_owners);
  for (size_t j = 0; j < d.dofs.size(); ++j) {
    double r = -f_ext[d.dofs[j]];
    for (const auto& [row, v] : rr.cols[j]) r += v * sol.u[row];
    sol.reactions[d.owner[j]].force[d.dofs[j] % 3] += r;
  }
  if (m.order == 2) recover<10>(m, material, sol.u, threads, &sol);
  else recover<4>(m, material, sol.u, threads, &sol);
  s.t_recover = seconds_since(t);

  s.strain_energy = sol.strain_energy;
  for (long i = 0; i < m.num_nodes(); ++i) s.max_displacement = std::max(s.max_displacement, sol.u.segment<3>(3 * i).norm());
  for (double v : sol.node_von_mises) s.max_von_mises = std::max(s.max_von_mises, v);
  for (long i = 0; i < f_ext.size(); ++i) s.applied_total[i % 3] += f_ext[i];
  for (const auto& r : sol.reactions)
    for (int k = 0; k < 3; ++k) s.reaction_total[k] += r.force[k];
  double na = 0, nr = 0, nb = 0;
  for (int k = 0; k < 3; ++k) {
    na += s.applied_total[k] * s.applied_total[k];
    nr += s.reaction_total[k] * s.reaction_total[k];
    const double b = s.applied_total[k] + s.reaction_total[k];
    nb += b * b;
  }
  const double scale = std::sqrt(std::max(na, nr));
  s.balance = scale > 0 ? std::sqrt(nb) / scale : 0;
  s.t_total = seconds_since(t0);
  if (summary) *summary = s;
  return sol;
}

}  // namespace feaprep::fea
