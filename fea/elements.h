// elements.h: the P1 (4-node) and P2 (10-node) tetrahedra and the 3- and 6-node triangles
// on their faces, with the quadrature rules that integrate what the solver needs exactly.
//
// Barycentric coordinates L0..L3 (L0 = 1 - L1 - L2 - L3). Shape functions:
//   P1: N_i = L_i
//   P2: N_i = L_i (2 L_i - 1) at the corners, N_ij = 4 L_i L_j at the mid-side node of edge ij
// Straight-sided elements have a constant Jacobian, so grad L_i is constant per element and
// the P2 strain is linear: B^T D B is quadratic and the 4-point rule integrates it exactly.
#pragma once

#include <array>

#include <Eigen/Core>
#include <Eigen/LU>

namespace feaprep::fea {

// Corner pairs of the VTK mid-side nodes 4..9 of a tet and 3..5 of a triangle.
inline constexpr int kTetEdge[6][2] = {{0, 1}, {1, 2}, {2, 0}, {0, 3}, {1, 3}, {2, 3}};
inline constexpr int kTriEdge[3][2] = {{0, 1}, {1, 2}, {2, 0}};

struct TetQuadrature {
  int n;
  std::array<std::array<double, 4>, 4> L;  // barycentric coordinates of each point
  std::array<double, 4> w;                 // weights; they sum to 1 (multiply by the volume)
};

// degree 1: the centroid. degree 2: the 4-point rule (a = 0.5854101966249685).
inline TetQuadrature tet_quadrature(int degree) {
  if (degree <= 1) return {1, {{{0.25, 0.25, 0.25, 0.25}}}, {1.0}};
  const double a = 0.5854101966249685, b = 0.1381966011250105;
  return {4, {{{a, b, b, b}, {b, a, b, b}, {b, b, a, b}, {b, b, b, a}}}, {0.25, 0.25, 0.25, 0.25}};
}

// Shape function values at barycentric point L (NPE = 4 or 10).
template <int NPE>
Eigen::Matrix<double, NPE, 1> tet_shape(const std::array<double, 4>& L) {
  Eigen::Matrix<double, NPE, 1> N;
  if constexpr (NPE == 4) {
    for (int i = 0; i < 4; ++i) N[i] = L[i];
  } else {
    for (int i = 0; i < 4; ++i) N[i] = L[i] * (2 * L[i] - 1);
    for (int k = 0; k < 6; ++k) N[4 + k] = 4 * L[kTetEdge[k][0]] * L[kTetEdge[k][1]];
  }
  return N;
}

// Cartesian gradients of the shape functions at L, given G = grad L (4 x 3, rows = L_i).
template <int NPE>
Eigen::Matrix<double, NPE, 3> tet_shape_gradients(const Eigen::Matrix<double, 4, 3>& G,
                                                  const std::array<double, 4>& L) {
  Eigen::Matrix<double, NPE, 3> dN;
  if constexpr (NPE == 4) {
    dN = G;
  } else {
    for (int i = 0; i < 4; ++i) dN.row(i) = (4 * L[i] - 1) * G.row(i);
    for (int k = 0; k < 6; ++k) {
      const int i = kTetEdge[k][0], j = kTetEdge[k][1];
      dN.row(4 + k) = 4 * (L[i] * G.row(j) + L[j] * G.row(i));
    }
  }
  return dN;
}

// grad L (4 x 3) and the volume of the tet with corners X (rows). Volume < 0 means inverted.
inline double tet_gradients(const Eigen::Matrix<double, 4, 3>& X, Eigen::Matrix<double, 4, 3>* G) {
  Eigen::Matrix3d J;  // columns x1 - x0, x2 - x0, x3 - x0
  for (int k = 0; k < 3; ++k) J.col(k) = (X.row(k + 1) - X.row(0)).transpose();
  const double det = J.determinant();
  const Eigen::Matrix3d Jinv = J.inverse();  // rows: grad L1, grad L2, grad L3
  G->row(1) = Jinv.row(0);
  G->row(2) = Jinv.row(1);
  G->row(3) = Jinv.row(2);
  G->row(0) = -(Jinv.row(0) + Jinv.row(1) + Jinv.row(2));
  return det / 6.0;
}

// Strain-displacement matrix (Voigt xx, yy, zz, xy, yz, xz; engineering shear).
template <int NPE>
Eigen::Matrix<double, 6, 3 * NPE> strain_matrix(const Eigen::Matrix<double, NPE, 3>& dN) {
  Eigen::Matrix<double, 6, 3 * NPE> B = Eigen::Matrix<double, 6, 3 * NPE>::Zero();
  for (int a = 0; a < NPE; ++a) {
    const double x = dN(a, 0), y = dN(a, 1), z = dN(a, 2);
    B(0, 3 * a) = x;
    B(1, 3 * a + 1) = y;
    B(2, 3 * a + 2) = z;
    B(3, 3 * a) = y, B(3, 3 * a + 1) = x;
    B(4, 3 * a + 1) = z, B(4, 3 * a + 2) = y;
    B(5, 3 * a) = z, B(5, 3 * a + 2) = x;
  }
  return B;
}

// Consistent nodal weights of a flat triangle for a constant density: w_a = integral of N_a
// over the face divided by its area. T3: 1/3 each. T6: 0 at the corners, 1/3 at mid-sides
// (integrals of L_i(2L_i-1) and 4 L_i L_j over a triangle: 0 and A/3).
inline std::array<double, 6> triangle_load_weights(int order) {
  if (order == 2) return {0, 0, 0, 1.0 / 3, 1.0 / 3, 1.0 / 3};
  return {1.0 / 3, 1.0 / 3, 1.0 / 3, 0, 0, 0};
}

// The same for a tet and a constant body force: P1 1/4 each; P2 -1/20 at corners, 1/5 at
// mid-sides (integrals of L_i(2L_i-1) and 4 L_i L_j over a tet, divided by its volume).
inline std::array<double, 10> tet_load_weights(int order) {
  if (order == 2) return {-0.05, -0.05, -0.05, -0.05, 0.2, 0.2, 0.2, 0.2, 0.2, 0.2};
  return {0.25, 0.25, 0.25, 0.25, 0, 0, 0, 0, 0, 0};
}

}  // namespace feaprep::fea
