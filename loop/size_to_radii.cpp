// size_to_radii.cpp: the size map at the nearest boundary face (nearest_face.h), linear in
// its corner values; the curvature; the target formula.
#include "loop/size_to_radii.h"

#include <algorithm>
#include <climits>
#include <cmath>
#include <unordered_map>

#include "common/error.h"
#include "loop/nearest_face.h"

namespace feaprep {

namespace {

using V3 = std::array<double, 3>;
V3 sub(const V3& a, const V3& b) { return {a[0] - b[0], a[1] - b[1], a[2] - b[2]}; }
double dot(const V3& a, const V3& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }

}  // namespace

std::vector<double> sizes_at(const std::vector<V3>& points, const fea::TetMesh& m, const std::vector<double>& node_size) {
  FEAPREP_ASSERT(m.num_faces() > 0 && node_size.size() == m.nodes.size());
  std::vector<std::array<int, 3>> tri(m.num_faces());
  for (long f = 0; f < m.num_faces(); ++f) tri[f] = {m.face(f)[0], m.face(f)[1], m.face(f)[2]};
  const NearestFace nearest(m.nodes, tri);
  std::vector<double> out(points.size());
  for (size_t p = 0; p < points.size(); ++p) {
    const NearestFace::Hit h = nearest.query(points[p]);
    const auto& f = tri[h.face];
    out[p] = h.weights[0] * node_size[f[0]] + h.weights[1] * node_size[f[1]] + h.weights[2] * node_size[f[2]];
  }
  return out;
}

std::vector<double> smooth_curvature(const std::vector<V3>& pts, const std::vector<std::array<int, 3>>& faces,
                                     double feature_angle_deg) {
  std::vector<V3> normal(faces.size());
  std::vector<double> area2(faces.size());  // twice the area
  for (size_t f = 0; f < faces.size(); ++f) {
    const V3 &a = pts[faces[f][0]], &b = pts[faces[f][1]], &c = pts[faces[f][2]];
    const V3 u = sub(b, a), v = sub(c, a);
    V3 n{u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]};
    const double l = std::sqrt(dot(n, n));
    for (int k = 0; k < 3; ++k) n[k] = l > 0 ? n[k] / l : 0;
    normal[f] = n;
    area2[f] = l;
  }
  std::unordered_map<long long, int> first;  // edge -> first face seen
  std::vector<double> curv(pts.size(), 0);
  const double cos_feature = std::cos(feature_angle_deg * M_PI / 180);
  for (size_t f = 0; f < faces.size(); ++f)
    for (int k = 0; k < 3; ++k) {
      const int a = faces[f][k], b = faces[f][(k + 1) % 3];
      const long long key = static_cast<long long>(std::min(a, b)) * static_cast<long long>(pts.size()) + std::max(a, b);
      auto [it, fresh] = first.emplace(key, static_cast<int>(f));
      if (fresh) continue;
      const int g = it->second;
      const double c = std::clamp(dot(normal[f], normal[g]), -1.0, 1.0);
      if (c < cos_feature) continue;  // a sharp edge
      // two facets of widths w_f, w_g (their heights over the edge) that meet at angle theta
      // are chords of a circle of radius (w_f + w_g) / (2 theta): exact on a cylinder
      const V3 e = sub(pts[b], pts[a]);
      const double len = std::sqrt(dot(e, e));
      const double w = (area2[f] + area2[g]) / len;
      if (!(w > 0)) continue;
      const double k_e = 2 * std::acos(c) / w;
      curv[a] = std::max(curv[a], k_e);
      curv[b] = std::max(curv[b], k_e);
    }
  return curv;
}

std::vector<double> target_radii(const std::vector<double>& size, const std::vector<double>& curvature, double kappa,
                                 double r_min, double r_max) {
  std::vector<double> t(size.size());
  for (size_t i = 0; i < size.size(); ++i) {
    double r = kappa * size[i];
    if (!curvature.empty() && curvature[i] > 0) r = std::min(r, size[i] * size[i] * curvature[i] / 8);
    t[i] = std::clamp(r, r_min, r_max);
  }
  return t;
}

}  // namespace feaprep
