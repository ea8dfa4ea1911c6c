// assemble.cpp: element stiffness matrices and their coloured, parallel assembly.
#include "fea/assemble.h"

#include <algorithm>
#include <array>
#include <chrono>
#include <cstdint>

#include "common/error.h"
#include "common/parallel_for.h"
#include "fea/elements.h"

namespace feaprep::fea {

namespace {

template <int NPE>
void stiffness(const TetMesh& m, const Eigen::Matrix<double, 6, 6>& D, long e,
               Eigen::Matrix<double, 3 * NPE, 3 * NPE>* Ke) {
  const int* c = m.tet(e);
  Eigen::Matrix<double, 4, 3> X;
  for (int i = 0; i < 4; ++i)
    for (int k = 0; k < 3; ++k) X(i, k) = m.nodes[c[i]][k];
  Eigen::Matrix<double, 4, 3> G;
  const double vol = tet_gradients(X, &G);
  if (!(vol > 0))
    throw Error("solve", "", "element", e, "the tetrahedron is inverted or flat (volume " + std::to_string(vol) + ")");
  const TetQuadrature q = tet_quadrature(NPE == 4 ? 1 : 2);
  Ke->setZero();
  for (int p = 0; p < q.n; ++p) {
    const Eigen::Matrix<double, 6, 3 * NPE> B = strain_matrix<NPE>(tet_shape_gradients<NPE>(G, q.L[p]));
    Ke->noalias() += (q.w[p] * vol) * (B.transpose() * D * B);
  }
}

// Node adjacency (CSR, ascending, including the node itself).
void node_adjacency(const TetMesh& m, std::vector<int>* start, std::vector<int>* adj) {
  const long n = m.num_nodes();
  const int npe = m.nodes_per_tet();
  std::vector<std::vector<int>> lists(n);
  for (long e = 0; e < m.num_tets(); ++e) {
    const int* c = m.tet(e);
    for (int a = 0; a < npe; ++a)
      for (int b = 0; b < npe; ++b) lists[c[a]].push_back(c[b]);
  }
  start->assign(n + 1, 0);
  for (long i = 0; i < n; ++i) {
    auto& l = lists[i];
    std::sort(l.begin(), l.end());
    l.erase(std::unique(l.begin(), l.end()), l.end());
    (*start)[i + 1] = (*start)[i] + static_cast<int>(l.size());
  }
  adj->resize((*start)[n]);
  for (long i = 0; i < n; ++i) std::copy(lists[i].begin(), lists[i].end(), adj->begin() + (*start)[i]);
}

template <int NPE>
void assemble(const TetMesh& m, const Material& mat, int threads, SparseMatrix* K, long* n_colors) {
  const long n = m.num_nodes();
  std::vector<int> start, adj;
  node_adjacency(m, &start, &adj);
  for (long i = 0; i < n; ++i)
    if (start[i] == start[i + 1])
      throw Error("solve", "", "node", i, "belongs to no element");

  // column 3a+d: 3 * deg(a) entries
  const long dofs = 3 * n;
  const long nnz = 3 * static_cast<long>(adj.size()) * 3;
  FEAPREP_ASSERT(nnz < (1L << 31));
  *K = SparseMatrix(dofs, dofs);
  K->resizeNonZeros(nnz);
  int* outer = K->outerIndexPtr();
  int* inner = K->innerIndexPtr();
  double* val = K->valuePtr();
  outer[0] = 0;
  for (long a = 0; a < n; ++a) {
    const int deg = start[a + 1] - start[a];
    for (int d = 0; d < 3; ++d) {
      const long col = 3 * a + d;
      outer[col + 1] = outer[col] + 3 * deg;
      for (int k = 0; k < deg; ++k)
        for (int r = 0; r < 3; ++r) inner[outer[col] + 3 * k + r] = 3 * adj[start[a] + k] + r;
    }
  }
  std::fill(val, val + nnz, 0.0);

  const Eigen::Matrix<double, 6, 6> D = mat.elasticity();
  const auto colors = color_elements(m);
  *n_colors = static_cast<long>(colors.size());
  for (const auto& elems : colors) {
    parallel_for(static_cast<long>(elems.size()), threads, 256, [&](long i) {
      const long e = elems[i];
      Eigen::Matrix<double, 3 * NPE, 3 * NPE> Ke;
      stiffness<NPE>(m, D, e, &Ke);
      const int* c = m.tet(e);
      for (int a = 0; a < NPE; ++a) {
        const int A = c[a];
        const int* row_begin = adj.data() + start[A];
        const int* row_end = adj.data() + start[A + 1];
        for (int b = 0; b < NPE; ++b) {
          const long k = std::lower_bound(row_begin, row_end, c[b]) - row_begin;
          for (int d = 0; d < 3; ++d) {
            double* col = val + outer[3 * A + d] + 3 * k;
            for (int r = 0; r < 3; ++r) col[r] += Ke(3 * b + r, 3 * a + d);
          }
        }
      }
    });
  }
}

}  // namespace

std::vector<std::vector<long>> color_elements(const TetMesh& m) {
  constexpr int kWords = 8;  // up to 512 colours; a tet mesh needs far fewer
  std::vector<std::array<uint64_t, kWords>> used(m.num_nodes());
  for (auto& u : used) u.fill(0);
  std::vector<std::vector<long>> colors;
  const int npe = m.nodes_per_tet();
  for (long e = 0; e < m.num_tets(); ++e) {
    const int* c = m.tet(e);
    std::array<uint64_t, kWords> taken{};
    for (int a = 0; a < npe; ++a)
      for (int w = 0; w < kWords; ++w) taken[w] |= used[c[a]][w];
    int color = -1;
    for (int w = 0; w < kWords && color < 0; ++w)
      if (~taken[w]) color = 64 * w + __builtin_ctzll(~taken[w]);
    FEAPREP_ASSERT(color >= 0);
    for (int a = 0; a < npe; ++a) used[c[a]][color / 64] |= uint64_t{1} << (color % 64);
    if (color >= static_cast<int>(colors.size())) colors.resize(color + 1);
    colors[color].push_back(e);
  }
  return colors;
}

void zero_fixed_off_diagonal(SparseMatrix* K, const std::vector<char>& fixed) {
  for (long c = 0; c < K->cols(); ++c)
    for (SparseMatrix::InnerIterator it(*K, c); it; ++it)
      if ((fixed[c] || fixed[it.row()]) && it.row() != c) it.valueRef() = 0;
}

Eigen::MatrixXd element_stiffness(const TetMesh& m, const Eigen::Matrix<double, 6, 6>& D, long e) {
  if (m.order == 2) {
    Eigen::Matrix<double, 30, 30> K;
    stiffness<10>(m, D, e, &K);
    return K;
  }
  Eigen::Matrix<double, 12, 12> K;
  stiffness<4>(m, D, e, &K);
  return K;
}

SparseMatrix assemble_stiffness(const TetMesh& m, const Material& mat, int threads, AssemblySummary* s) {
  const auto t0 = std::chrono::steady_clock::now();
  SparseMatrix K;
  long colors = 0;
  if (m.order == 2) assemble<10>(m, mat, resolve_threads(threads), &K, &colors);
  else assemble<4>(m, mat, resolve_threads(threads), &K, &colors);
  if (s) {
    s->dofs = K.rows();
    s->nonzeros = K.nonZeros();
    s->colors = colors;
    s->seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  }
  return K;
}

}  // namespace feaprep::fea
