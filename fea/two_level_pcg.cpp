// two_level_pcg.cpp: see two_level_pcg.h.
#include "fea/two_level_pcg.h"

#include <chrono>
#include <cmath>

#include <Eigen/CholmodSupport>

#include "common/error.h"
#include "common/parallel_for.h"
#include "fea/elements.h"

namespace feaprep::fea {

void symmetric_multiply(const SparseMatrix& K, const Eigen::VectorXd& x, Eigen::VectorXd* y, int threads) {
  y->resize(K.rows());
  const int* outer = K.outerIndexPtr();
  const int* inner = K.innerIndexPtr();
  const double* val = K.valuePtr();
  parallel_for(K.cols(), threads, 2048, [&](long j) {
    double s = 0;
    for (int p = outer[j]; p < outer[j + 1]; ++p) s += val[p] * x[inner[p]];
    (*y)[j] = s;
  });
}

namespace {

struct TwoLevel {
  TwoLevel(const SparseMatrix& k, int t) : K(k), threads(t) {}
  const SparseMatrix& K;
  int threads;
  Eigen::VectorXd inv_diag;           // 1 / K_ii
  std::vector<char> fixed;            // fine DOF constrained
  std::vector<int> c1, c2;            // per fine node: its coarse node(s); c2 = -1 at corners
  long n_coarse = 0;
  std::vector<char> coarse_fixed;     // coarse DOF constrained
  Eigen::CholmodSupernodalLLT<SparseMatrix, Eigen::Lower> coarse;
  double omega = 0.5;
  int sweeps = 2;

  void restrict_to(const Eigen::VectorXd& r, Eigen::VectorXd* rc) const {
    rc->setZero(3 * n_coarse);
    for (long i = 0; i < static_cast<long>(c1.size()); ++i)
      for (int k = 0; k < 3; ++k) {
        const long dof = 3 * i + k;
        if (fixed[dof]) continue;
        if (c2[i] < 0) (*rc)[3 * c1[i] + k] += r[dof];
        else {
          (*rc)[3 * c1[i] + k] += 0.5 * r[dof];
          (*rc)[3 * c2[i] + k] += 0.5 * r[dof];
        }
      }
    for (long j = 0; j < rc->size(); ++j)
      if (coarse_fixed[j]) (*rc)[j] = 0;
  }
  void prolong_add(const Eigen::VectorXd& xc, Eigen::VectorXd* x) const {
    parallel_for(static_cast<long>(c1.size()), threads, 4096, [&](long i) {
      for (int k = 0; k < 3; ++k) {
        const long dof = 3 * i + k;
        if (fixed[dof]) continue;
        (*x)[dof] += c2[i] < 0 ? xc[3 * c1[i] + k] : 0.5 * (xc[3 * c1[i] + k] + xc[3 * c2[i] + k]);
      }
    });
  }
  // x += Jacobi sweeps on K e = r - K x (from_zero: x is 0, so the first sweep needs no product)
  void smooth(const Eigen::VectorXd& r, Eigen::VectorXd* x, Eigen::VectorXd* tmp, bool from_zero) const {
    for (int s = 0; s < sweeps; ++s) {
      if (s == 0 && from_zero) {
        *x = omega * inv_diag.cwiseProduct(r);
        continue;
      }
      symmetric_multiply(K, *x, tmp, threads);
      *x += omega * inv_diag.cwiseProduct(r - *tmp);
    }
  }
  // z = M^-1 r
  void apply(const Eigen::VectorXd& r, Eigen::VectorXd* z, Eigen::VectorXd* tmp) {
    smooth(r, z, tmp, true);
    symmetric_multiply(K, *z, tmp, threads);
    Eigen::VectorXd rc;
    restrict_to(r - *tmp, &rc);
    const Eigen::VectorXd xc = coarse.solve(rc);
    prolong_add(xc, z);
    smooth(r, z, tmp, false);
  }
};

}  // namespace

Eigen::VectorXd solve_two_level_pcg(const TetMesh& m, const Material& mat, const Dirichlet& d, const SparseMatrix& K,
                                    const Eigen::VectorXd& f, const LinearSolverOptions& o, int threads,
                                    LinearSolveSummary* summary) {
  FEAPREP_ASSERT(m.order == 2);
  const auto t0 = std::chrono::steady_clock::now();
  const long n = K.rows(), nn = m.num_nodes();
  TwoLevel P(K, threads);
  P.inv_diag = K.diagonal().cwiseInverse();
  P.fixed.assign(n, 0);
  for (int dof : d.dofs) P.fixed[dof] = 1;

  // coarse nodes: the corners, numbered in order of appearance; mid-side nodes hang off two
  std::vector<int> coarse_of(nn, -1);
  P.c1.assign(nn, -1);
  P.c2.assign(nn, -1);
  TetMesh lin;
  lin.order = 1;
  lin.tets.reserve(4 * m.num_tets());
  for (long e = 0; e < m.num_tets(); ++e) {
    const int* c = m.tet(e);
    for (int a = 0; a < 4; ++a) {
      if (coarse_of[c[a]] < 0) {
        coarse_of[c[a]] = static_cast<int>(lin.nodes.size());
        lin.nodes.push_back(m.nodes[c[a]]);
      }
      lin.tets.push_back(coarse_of[c[a]]);
    }
  }
  for (long e = 0; e < m.num_tets(); ++e) {
    const int* c = m.tet(e);
    for (int a = 0; a < 4; ++a) P.c1[c[a]] = coarse_of[c[a]];
    for (int k = 0; k < 6; ++k) {
      P.c1[c[4 + k]] = coarse_of[c[kTetEdge[k][0]]];
      P.c2[c[4 + k]] = coarse_of[c[kTetEdge[k][1]]];
    }
  }
  P.n_coarse = static_cast<long>(lin.nodes.size());
  SparseMatrix Kc = assemble_stiffness(lin, mat, threads, nullptr);
  P.coarse_fixed.assign(3 * P.n_coarse, 0);
  for (int dof : d.dofs) {
    const int node = dof / 3;
    if (coarse_of[node] >= 0) P.coarse_fixed[3 * coarse_of[node] + dof % 3] = 1;
  }
  zero_fixed_off_diagonal(&Kc, P.coarse_fixed);
  P.coarse.cholmod().print = 0;
  P.coarse.compute(Kc);
  if (P.coarse.info() != Eigen::Success)
    throw Error("solve", "", "", -1, "the coarse (P1) problem of the preconditioner is not positive definite");
  Kc = SparseMatrix();

  // lambda_max of D^-1 K by power iteration, for the Jacobi damping
  Eigen::VectorXd v = Eigen::VectorXd::Ones(n), w;
  double lambda = 1;
  for (int it = 0; it < 20; ++it) {
    symmetric_multiply(K, v, &w, threads);
    w = P.inv_diag.cwiseProduct(w);
    lambda = w.norm() / v.norm();
    v = w / w.norm();
  }
  P.omega = 4.0 / (3.0 * 1.1 * lambda);

  // preconditioned conjugate gradients
  const int max_it = o.cg_max_iterations > 0 ? o.cg_max_iterations : 20000;
  Eigen::VectorXd x = Eigen::VectorXd::Zero(n), r = f, z, p, q, tmp;
  const double fn = f.norm();
  P.apply(r, &z, &tmp);
  p = z;
  double rz = r.dot(z);
  int it = 0;
  double rel = fn > 0 ? r.norm() / fn : 0;
  while (rel > o.cg_tolerance && it < max_it) {
    symmetric_multiply(K, p, &q, threads);
    const double alpha = rz / p.dot(q);
    x += alpha * p;
    r -= alpha * q;
    rel = r.norm() / fn;
    ++it;
    if (rel <= o.cg_tolerance) break;
    P.apply(r, &z, &tmp);
    const double rz_new = r.dot(z);
    p = z + (rz_new / rz) * p;
    rz = rz_new;
  }
  if (rel > o.cg_tolerance)
    throw Error("solve", "", "", -1,
                "conjugate gradients did not converge in " + std::to_string(it) + " iterations (relative residual " +
                    std::to_string(rel) + "); use the direct solver or raise cg_max_iterations");
  if (summary) {
    summary->method = "pcg";
    summary->dofs = n;
    summary->iterations = it;
    summary->residual = rel;
    summary->seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  }
  return x;
}

}  // namespace feaprep::fea
