// independent_set.cpp: the greedy independent set of paper 4.1 and Example 2: visit the
// vertices flattest first; take one unless a 1-ring neighbour was taken, then block its ring.
#include <algorithm>
#include <numeric>

#include "simplify/pass.h"

namespace feaprep {

std::vector<int> greedy_independent_set(const Mesh& m, const std::vector<double>& curvature,
                                        std::vector<int> order, std::vector<std::uint8_t>* blocked) {
  // (curvature, index): a total order, so the set is the same on every run. Most vertices of
  // a CAD part are flat (curvature exactly 0) and already in index order: only the others
  // need sorting.
  const auto flat_end = std::stable_partition(order.begin(), order.end(), [&](int i) { return curvature[i] == 0; });
  std::sort(flat_end, order.end(), [&](int a, int b) {
    return curvature[a] != curvature[b] ? curvature[a] < curvature[b] : a < b;
  });
  std::vector<std::uint8_t>& mark = *blocked;
  mark.resize(m.n_vertices(), 0);
  std::vector<int> chosen, touched;
  for (int i : order) {
    if (mark[i]) continue;
    chosen.push_back(i);
    mark[i] = 1;
    touched.push_back(i);
    for (auto u : m.vv_range(Mesh::VertexHandle(i))) {
      if (!mark[u.idx()]) touched.push_back(u.idx());
      mark[u.idx()] = 1;
    }
  }
  for (int i : touched) mark[i] = 0;
  return chosen;
}

}  // namespace feaprep
