// independent_set.cpp: the greedy independent set of paper 4.1 and Example 2: visit the
// vertices flattest first; take one unless a 1-ring neighbour was taken, then block its ring.
#include <algorithm>
#include <numeric>

#include "simplify/pass.h"

namespace feaprep {

std::vector<int> greedy_independent_set(const Mesh& m, const std::vector<double>& curvature,
                                        const std::vector<std::uint32_t>& allowed) {
  std::vector<int> order;
  order.reserve(allowed.size());
  for (int i = 0; i < static_cast<int>(allowed.size()); ++i)
    if (allowed[i]) order.push_back(i);
  // (curvature, index): a total order, so the set is the same on every run
  std::sort(order.begin(), order.end(), [&](int a, int b) {
    return curvature[a] != curvature[b] ? curvature[a] < curvature[b] : a < b;
  });
  std::vector<char> blocked(allowed.size(), 0);
  std::vector<int> chosen;
  for (int i : order) {
    if (blocked[i]) continue;
    chosen.push_back(i);
    blocked[i] = 1;
    for (auto u : m.vv_range(Mesh::VertexHandle(i))) blocked[u.idx()] = 1;
  }
  return chosen;
}

}  // namespace feaprep
