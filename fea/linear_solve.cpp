// linear_solve.cpp: CHOLMOD and PCG through Eigen.
#include "fea/linear_solve.h"

#include <chrono>

#include <Eigen/CholmodSupport>
#include <Eigen/IterativeLinearSolvers>

#include "common/error.h"

namespace feaprep::fea {

bool parse_method(const std::string& s, LinearSolverOptions::Method* m) {
  if (s == "auto") *m = LinearSolverOptions::Method::Auto;
  else if (s == "direct") *m = LinearSolverOptions::Method::Direct;
  else if (s == "iterative") *m = LinearSolverOptions::Method::Iterative;
  else return false;
  return true;
}

std::string to_string(LinearSolverOptions::Method m) {
  switch (m) {
    case LinearSolverOptions::Method::Direct: return "direct";
    case LinearSolverOptions::Method::Iterative: return "iterative";
    default: return "auto";
  }
}

Eigen::VectorXd solve_linear(const SparseMatrix& K, const Eigen::VectorXd& f, const LinearSolverOptions& o,
                             LinearSolveSummary* s) {
  const auto t0 = std::chrono::steady_clock::now();
  const long n = K.rows();
  bool direct = o.method == LinearSolverOptions::Method::Direct ||
                (o.method == LinearSolverOptions::Method::Auto && n <= o.direct_max_dofs);
  Eigen::VectorXd u;
  LinearSolveSummary sum;
  sum.dofs = n;
  if (direct) {
    sum.method = "cholmod";
    Eigen::CholmodSupernodalLLT<SparseMatrix, Eigen::Lower> llt;
    llt.cholmod().print = 0;  // our message below, not CHOLMOD's
    llt.analyzePattern(K);
    sum.seconds_analyze = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    llt.factorize(K);
    sum.seconds_factor = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() - sum.seconds_analyze;
    sum.factor_nonzeros = llt.cholmod().lnz;
    if (llt.info() != Eigen::Success)
      throw Error("solve", "", "", -1,
                  "the stiffness matrix is not positive definite (CHOLMOD could not factor it): "
                  "a mechanism, a piece held by too few constraints, or a degenerate element");
    u = llt.solve(f);
  } else {
    sum.method = "pcg";
    Eigen::ConjugateGradient<SparseMatrix, Eigen::Lower | Eigen::Upper,
                             Eigen::IncompleteCholesky<double, Eigen::Lower, Eigen::AMDOrdering<int>>>
        cg;
    cg.setTolerance(o.cg_tolerance);
    cg.setMaxIterations(o.cg_max_iterations > 0 ? o.cg_max_iterations : 20000);
    cg.compute(K);
    if (cg.info() != Eigen::Success)
      throw Error("solve", "", "", -1, "the incomplete Cholesky preconditioner failed (the stiffness matrix is not positive definite)");
    u = cg.solve(f);
    sum.iterations = static_cast<int>(cg.iterations());
    if (cg.info() != Eigen::Success)
      throw Error("solve", "", "", -1,
                  "conjugate gradients did not converge in " + std::to_string(cg.iterations()) +
                      " iterations (relative residual " + std::to_string(cg.error()) +
                      "); use the direct solver or raise cg_max_iterations");
  }
  const double fn = f.norm();
  sum.residual = fn > 0 ? (f - K * u).norm() / fn : (K * u).norm();
  if (!u.allFinite()) throw Error("solve", "", "", -1, "the solution is not finite (singular stiffness matrix)");
  sum.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (s) *s = sum;
  return u;
}

}  // namespace feaprep::fea
