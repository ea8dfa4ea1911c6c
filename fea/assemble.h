// assemble.h: the global stiffness matrix K = sum_e K_e, K_e = sum_q w_q V B^T D B.
//
// K is stored in full (both triangles) in Eigen's column-major compressed format with a
// node-block pattern: column 3a+d holds rows 3b..3b+2 for every node b that shares an element
// with node a, b ascending. Elements are coloured so that no two of one colour share a node;
// the colours are assembled one after another and the elements of a colour in parallel, so
// every entry receives its contributions in the same order whatever the thread count:
// the result is bit-identical with 1 or N threads.
#pragma once

#include <vector>

#include <Eigen/SparseCore>

#include "fea/material.h"
#include "fea/tet_mesh.h"

namespace feaprep::fea {

using SparseMatrix = Eigen::SparseMatrix<double, Eigen::ColMajor, int>;

struct AssemblySummary {
  long dofs = 0, nonzeros = 0, colors = 0;
  double seconds = 0;
};

// Throws Error("solve", ...) naming the element when a tetrahedron is inverted or flat.
SparseMatrix assemble_stiffness(const TetMesh& mesh, const Material& material, int threads,
                                AssemblySummary* summary);

// The 3*NPE x 3*NPE stiffness of element e (dynamic size: 12 or 30).
Eigen::MatrixXd element_stiffness(const TetMesh& mesh, const Eigen::Matrix<double, 6, 6>& D, long e);

// Zeroes the off-diagonal entries of every row and column whose DOF is fixed (fixed[dof] != 0),
// keeping the diagonal: how constrained DOFs are imposed on a full symmetric K.
void zero_fixed_off_diagonal(SparseMatrix* K, const std::vector<char>& fixed);

// Element colouring used by the assembly (exposed for tests): no two elements of one colour
// share a node.
std::vector<std::vector<long>> color_elements(const TetMesh& mesh);

}  // namespace feaprep::fea
