// two_level_pcg.h: conjugate gradients for P2 systems too large for a direct factorization,
// preconditioned by a two-level (p-multigrid) cycle:
//   1. smooth:   x  = Jacobi sweeps on K x = r            (damped, omega = 4 / (3 lambda_max))
//   2. coarse:   x += P K1^-1 P^T (r - K x)               (K1: the P1 stiffness on the corner
//                                                         nodes, factored once by CHOLMOD;
//                                                         P: P2 interpolation of P1, corners 1,
//                                                         mid-side nodes 1/2 + 1/2)
//   3. smooth:   the same sweeps on the new residual, so that the cycle is symmetric (CG needs an
//                SPD preconditioner).
// The P1 problem has about 1/7 of the unknowns and a much sparser factor, so memory stays a
// small multiple of K itself; the cycle removes the smooth error that Jacobi cannot, and the
// iteration count stays nearly flat as the mesh is refined.
#pragma once

#include <Eigen/Core>

#include "fea/assemble.h"
#include "fea/boundary.h"
#include "fea/linear_solve.h"
#include "fea/material.h"
#include "fea/tet_mesh.h"

namespace feaprep::fea {

// K: the P2 matrix with the Dirichlet rows and columns already identity-scaled (solve.cpp),
// d: those DOFs. Throws Error when CG does not reach options.cg_tolerance.
Eigen::VectorXd solve_two_level_pcg(const TetMesh& mesh, const Material& material, const Dirichlet& d,
                                    const SparseMatrix& K, const Eigen::VectorXd& f, const LinearSolverOptions& options,
                                    int threads, LinearSolveSummary* summary);

// y = K x for the full (both triangles) column-major K, in parallel over columns (row j of a
// symmetric K is its column j).
void symmetric_multiply(const SparseMatrix& K, const Eigen::VectorXd& x, Eigen::VectorXd* y, int threads);

}  // namespace feaprep::fea
