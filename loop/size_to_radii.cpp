// size_to_radii.cpp: nearest boundary node through a uniform grid (rings searched outward
// until the best distance found is inside the searched box).
#include "loop/size_to_radii.h"

#include <algorithm>
#include <cmath>
#include <unordered_map>

#include "common/error.h"

namespace feaprep {

std::vector<double> sizes_at(const std::vector<std::array<double, 3>>& points, const fea::TetMesh& m,
                             const std::vector<double>& node_size) {
  std::vector<int> nodes;
  {
    std::vector<char> seen(m.num_nodes(), 0);
    for (long f = 0; f < m.num_faces(); ++f)
      for (int a = 0; a < 3; ++a)
        if (!seen[m.face(f)[a]]) seen[m.face(f)[a]] = 1, nodes.push_back(m.face(f)[a]);
  }
  FEAPREP_ASSERT(!nodes.empty());
  std::array<double, 3> lo{1e300, 1e300, 1e300}, hi{-1e300, -1e300, -1e300};
  for (int v : nodes)
    for (int k = 0; k < 3; ++k) lo[k] = std::min(lo[k], m.nodes[v][k]), hi[k] = std::max(hi[k], m.nodes[v][k]);
  const double extent = std::max({hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2], 1e-300});
  const double cell = extent / std::max(1.0, std::cbrt(static_cast<double>(nodes.size()) / 2.0));
  auto key = [&](long i, long j, long k) { return (i * 73856093L) ^ (j * 19349663L) ^ (k * 83492791L); };
  auto index = [&](double x, int k) { return static_cast<long>(std::floor((x - lo[k]) / cell)); };
  std::unordered_map<long, std::vector<int>> grid;
  for (int v : nodes) grid[key(index(m.nodes[v][0], 0), index(m.nodes[v][1], 1), index(m.nodes[v][2], 2))].push_back(v);
  std::vector<double> out(points.size());
  for (size_t p = 0; p < points.size(); ++p) {
    const auto& x = points[p];
    const long ci = index(x[0], 0), cj = index(x[1], 1), ck = index(x[2], 2);
    double best = 1e300;
    int arg = nodes[0];
    for (long ring = 0;; ++ring) {
      for (long i = ci - ring; i <= ci + ring; ++i)
        for (long j = cj - ring; j <= cj + ring; ++j)
          for (long k = ck - ring; k <= ck + ring; ++k) {
            if (std::max({std::labs(i - ci), std::labs(j - cj), std::labs(k - ck)}) != ring) continue;
            auto it = grid.find(key(i, j, k));
            if (it == grid.end()) continue;
            for (int v : it->second) {
              const double d = std::pow(m.nodes[v][0] - x[0], 2) + std::pow(m.nodes[v][1] - x[1], 2) +
                               std::pow(m.nodes[v][2] - x[2], 2);
              if (d < best) best = d, arg = v;
            }
          }
      // every node within ring * cell of x has been seen
      if (best < 1e300 && std::sqrt(best) <= ring * cell) break;
      if (ring > 4 + static_cast<long>(extent / cell) * 2) break;
    }
    out[p] = node_size[arg];
  }
  return out;
}

std::vector<double> target_radii(const std::vector<std::array<double, 3>>& original_points, const fea::TetMesh& m,
                                 const std::vector<double>& node_size, double kappa, double r_min, double r_max) {
  std::vector<double> t = sizes_at(original_points, m, node_size);
  for (double& r : t) r = std::clamp(kappa * r, r_min, r_max);
  return t;
}

}  // namespace feaprep
