// tet_integrals.h: exact integrals of products of tet shape functions, from the formula for
// barycentric monomials over a tet of volume V:
//   integral of L0^a L1^b L2^c L3^d dV = 6 V a! b! c! d! / (a + b + c + d + 3)!
// Shape functions are written as sums of such monomials (P1: L_i; P2: 2 L_i^2 - L_i at the
// corners, 4 L_i L_j at the mid-sides, VTK order), so every product is integrated exactly:
// no quadrature rule of high enough degree has to be right.
#pragma once

#include <array>
#include <vector>

#include <Eigen/Core>

#include "fea/elements.h"

namespace feaprep::fea {

struct Monomial {
  double c;
  std::array<int, 4> e;
};

// The shape functions of order 1 (4) or 2 (10) as monomials in L0..L3.
inline std::vector<std::vector<Monomial>> shape_monomials(int order) {
  std::vector<std::vector<Monomial>> N;
  if (order == 1) {
    for (int i = 0; i < 4; ++i) {
      std::array<int, 4> e{};
      e[i] = 1;
      N.push_back({{1.0, e}});
    }
    return N;
  }
  for (int i = 0; i < 4; ++i) {
    std::array<int, 4> e2{}, e1{};
    e2[i] = 2;
    e1[i] = 1;
    N.push_back({{2.0, e2}, {-1.0, e1}});
  }
  for (const auto& ed : kTetEdge) {
    std::array<int, 4> e{};
    e[ed[0]] = 1;
    e[ed[1]] = 1;
    N.push_back({{4.0, e}});
  }
  return N;
}

inline double factorial(int n) {
  double f = 1;
  for (int i = 2; i <= n; ++i) f *= i;
  return f;
}

// M(i, j) = (1 / V) integral of N_i^(order_a) N_j^(order_b) over the tet.
inline Eigen::MatrixXd tet_product_integrals(int order_a, int order_b) {
  const auto A = shape_monomials(order_a), B = shape_monomials(order_b);
  Eigen::MatrixXd M = Eigen::MatrixXd::Zero(A.size(), B.size());
  for (size_t i = 0; i < A.size(); ++i)
    for (size_t j = 0; j < B.size(); ++j)
      for (const Monomial& p : A[i])
        for (const Monomial& q : B[j]) {
          int deg = 0;
          double num = 1;
          for (int k = 0; k < 4; ++k) {
            const int e = p.e[k] + q.e[k];
            num *= factorial(e);
            deg += e;
          }
          M(i, j) += p.c * q.c * 6.0 * num / factorial(deg + 3);
        }
  return M;
}

}  // namespace feaprep::fea
