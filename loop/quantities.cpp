// quantities.cpp: see quantities.h.
#include "loop/quantities.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include "loop/nearest_face.h"

namespace feaprep {

double max_von_mises_off_supports(const fea::TetMesh& m, const fea::Model& model, const fea::Solution& sol) {
  std::vector<char> fixed_region(m.region_names.size(), 0);
  for (const fea::Constraint& c : model.constraints) {
    const int r = m.region_index(c.region);
    if (r >= 0) fixed_region[r] = 1;
  }
  std::vector<char> supported(m.nodes.size(), 0);
  for (long f = 0; f < m.num_faces(); ++f)
    if (fixed_region[m.face_region[f]])
      for (int a = 0; a < m.nodes_per_face(); ++a) supported[m.face(f)[a]] = 1;
  std::vector<char> near(m.nodes.size(), 0);
  for (long e = 0; e < m.num_tets(); ++e) {
    const int* t = m.tet(e);
    bool touches = false;
    for (int a = 0; a < m.nodes_per_tet() && !touches; ++a) touches = supported[t[a]];
    if (touches)
      for (int a = 0; a < m.nodes_per_tet(); ++a) near[t[a]] = 1;
  }
  double peak = 0;
  for (size_t i = 0; i < m.nodes.size(); ++i)
    if (!near[i]) peak = std::max(peak, sol.node_von_mises[i]);
  return peak;
}

double displacement_at(const fea::TetMesh& m, const fea::Solution& sol, const std::array<double, 3>& x) {
  size_t best = 0;
  double d2 = 1e300;
  for (size_t i = 0; i < m.nodes.size(); ++i) {
    const double d = std::pow(m.nodes[i][0] - x[0], 2) + std::pow(m.nodes[i][1] - x[1], 2) + std::pow(m.nodes[i][2] - x[2], 2);
    if (d < d2) d2 = d, best = i;
  }
  return std::sqrt(std::pow(sol.u[3 * best], 2) + std::pow(sol.u[3 * best + 1], 2) + std::pow(sol.u[3 * best + 2], 2));
}

namespace {

using V3 = std::array<double, 3>;

V3 normal_of(const V3& a, const V3& b, const V3& c, double* twice_area) {
  const V3 u{b[0] - a[0], b[1] - a[1], b[2] - a[2]}, v{c[0] - a[0], c[1] - a[1], c[2] - a[2]};
  V3 n{u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]};
  const double l = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
  if (twice_area) *twice_area = l;
  for (double& x : n) x = l > 0 ? x / l : 0;
  return n;
}

}  // namespace

std::vector<double> local_volume_change(const std::vector<V3>& op, const std::vector<std::array<int, 3>>& of,
                                        const std::vector<V3>& sp, const std::vector<std::array<int, 3>>& sf) {
  std::vector<double> out(sf.size(), 0);
  if (sf.empty()) return out;
  std::vector<V3> snormal(sf.size());
  for (size_t g = 0; g < sf.size(); ++g) snormal[g] = normal_of(sp[sf[g][0]], sp[sf[g][1]], sp[sf[g][2]], nullptr);
  const NearestFace nearest(sp, sf);
  for (const auto& f : of) {
    double a2 = 0;
    const V3 n = normal_of(op[f[0]], op[f[1]], op[f[2]], &a2);
    V3 c;
    for (int k = 0; k < 3; ++k) c[k] = (op[f[0]][k] + op[f[1]][k] + op[f[2]][k]) / 3;
    const NearestFace::Hit h = nearest.query(c);
    const auto& t = sf[h.face];
    const V3& m = snormal[h.face];
    double d = 0, cosine = 0;
    for (int k = 0; k < 3; ++k) {
      const double q = h.weights[0] * sp[t[0]][k] + h.weights[1] * sp[t[1]][k] + h.weights[2] * sp[t[2]][k];
      d += (c[k] - q) * m[k];
      cosine += n[k] * m[k];
    }
    out[h.face] -= d * 0.5 * a2 * std::max(0.0, cosine);
  }
  return out;
}

}  // namespace feaprep
