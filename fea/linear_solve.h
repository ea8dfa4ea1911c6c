// linear_solve.h: K u = f for a symmetric positive definite K.
//   direct:    CHOLMOD's supernodal Cholesky (Eigen::CholmodSupernodalLLT), with CHOLMOD's own
//              fill-reducing ordering; exact to rounding, memory grows faster than the DOFs.
//   iterative: conjugate gradients; for P2 meshes preconditioned by a two-level cycle with a
//              P1 coarse problem (two_level_pcg.h), for P1 meshes by an incomplete Cholesky
//              factor (Eigen::IncompleteCholesky, AMD ordering). Stops at cg_tolerance.
// auto picks direct up to direct_max_dofs and iterative above.
#pragma once

#include <string>

#include <Eigen/Core>

#include "fea/assemble.h"

namespace feaprep::fea {

struct LinearSolverOptions {
  enum class Method { Auto, Direct, Iterative };
  Method method = Method::Auto;
  // Auto: the direct solver up to this many DOFs, PCG above. On the P2 cantilever here the
  // two-level PCG (two_level_pcg.h) was already faster at 100k DOFs (2.1 s against 2.8 s) with a
  // quarter of the memory, and CHOLMOD's factor grows to ~2.5 GB at 300k DOFs
  // (docs/performance.md, "Solver").
  long direct_max_dofs = 100'000;
  double cg_tolerance = 1e-10;  // relative residual |f - K u| / |f|
  int cg_max_iterations = 0;    // 0: 20000
};

struct LinearSolveSummary {
  std::string method;  // "cholmod" or "pcg"
  long dofs = 0;
  int iterations = 0;  // pcg only
  double residual = 0; // relative, |f - K u| / |f|
  double seconds = 0;
  double seconds_analyze = 0, seconds_factor = 0;  // direct: ordering + symbolic, numeric
  double factor_nonzeros = 0;                      // direct: entries of L
};

// Throws Error("solve", ...) when K is not positive definite or CG does not converge.
Eigen::VectorXd solve_linear(const SparseMatrix& K, const Eigen::VectorXd& f,
                             const LinearSolverOptions& options, LinearSolveSummary* summary);

bool parse_method(const std::string& s, LinearSolverOptions::Method* m);
std::string to_string(LinearSolverOptions::Method m);

}  // namespace feaprep::fea
