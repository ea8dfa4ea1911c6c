// rigid_modes.cpp: connected pieces by union-find, then the 6 x 6 eigenproblem per piece.
#include "fea/rigid_modes.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numeric>

#include <Eigen/Eigenvalues>

namespace feaprep::fea {

namespace {

int find(std::vector<int>& parent, int i) {
  while (parent[i] != i) i = parent[i] = parent[parent[i]];
  return i;
}

}  // namespace

FreeMotions free_rigid_modes(const TetMesh& m, const Dirichlet& d) {
  const int n = static_cast<int>(m.num_nodes());
  std::vector<int> parent(n);
  std::iota(parent.begin(), parent.end(), 0);
  for (long e = 0; e < m.num_tets(); ++e) {
    const int* c = m.tet(e);
    for (int a = 1; a < m.nodes_per_tet(); ++a) {
      const int ra = find(parent, c[0]), rb = find(parent, c[a]);
      if (ra != rb) parent[std::max(ra, rb)] = std::min(ra, rb);
    }
  }
  // pieces, numbered by their smallest node
  std::vector<int> piece(n, -1), first_node;
  for (int i = 0; i < n; ++i) {
    const int r = find(parent, i);
    if (piece[r] < 0) {
      piece[r] = static_cast<int>(first_node.size());
      first_node.push_back(i);
    }
    piece[i] = piece[r];
  }
  const size_t np = first_node.size();
  std::vector<Eigen::Vector3d> lo(np, Eigen::Vector3d::Constant(1e300)), hi(np, Eigen::Vector3d::Constant(-1e300));
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector3d x(m.nodes[i][0], m.nodes[i][1], m.nodes[i][2]);
    lo[piece[i]] = lo[piece[i]].cwiseMin(x);
    hi[piece[i]] = hi[piece[i]].cwiseMax(x);
  }
  std::vector<Eigen::Matrix<double, 6, 6>> G(np, Eigen::Matrix<double, 6, 6>::Zero());
  for (size_t j = 0; j < d.dofs.size(); ++j) {
    const int node = d.dofs[j] / 3, k = d.dofs[j] % 3;
    const int p = piece[node];
    const Eigen::Vector3d c = 0.5 * (lo[p] + hi[p]);
    const double L = std::max((hi[p] - lo[p]).maxCoeff(), 1e-300);
    const Eigen::Vector3d x = (Eigen::Vector3d(m.nodes[node][0], m.nodes[node][1], m.nodes[node][2]) - c) / L;
    Eigen::Matrix<double, 6, 1> row = Eigen::Matrix<double, 6, 1>::Zero();
    row[k] = 1;                                            // translation along k
    for (int a = 0; a < 3; ++a) row[3 + a] = Eigen::Vector3d::Unit(a).cross(x)[k];  // rotation about a
    G[p] += row * row.transpose();
  }
  static const char* kAxis[3] = {"x", "y", "z"};
  FreeMotions free;
  for (size_t p = 0; p < np; ++p) {
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 6, 6>> es(G[p]);
    const double scale = std::max(G[p].trace(), 1.0);
    int n_free = 0;
    for (int i = 0; i < 6; ++i) n_free += es.eigenvalues()[i] <= 1e-10 * scale;
    if (n_free == 6 && np > 1) {
      // a body with no support at all: say where it is rather than list its six motions
      char where[200];
      std::snprintf(where, sizeof where, "piece %zu (x %g..%g, y %g..%g, z %g..%g) is not held at all", p + 1, lo[p][0],
                    hi[p][0], lo[p][1], hi[p][1], lo[p][2], hi[p][2]);
      free.count += 6;
      free.what.push_back(where);
      continue;
    }
    for (int i = 0; i < 6; ++i) {
      if (es.eigenvalues()[i] > 1e-10 * scale) continue;
      const Eigen::Matrix<double, 6, 1> v = es.eigenvectors().col(i);
      int axis;
      std::string what;
      if (v.tail<3>().norm() > 0.5) {
        v.tail<3>().cwiseAbs().maxCoeff(&axis);
        what = std::string("rotation about ") + kAxis[axis];
      } else {
        v.head<3>().cwiseAbs().maxCoeff(&axis);
        what = std::string("translation along ") + kAxis[axis];
      }
      if (np > 1) what = "piece " + std::to_string(p + 1) + " (node " + std::to_string(first_node[p]) + "): " + what;
      ++free.count;
      free.what.push_back(what);
    }
  }
  return free;
}

}  // namespace feaprep::fea
