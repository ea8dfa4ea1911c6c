// tet_geometry.h: small geometric helpers on the corners of a tetrahedron.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <vector>

namespace feaprep::fea {

using Point3 = std::array<double, 3>;

inline Point3 sub(const Point3& a, const Point3& b) { return {a[0] - b[0], a[1] - b[1], a[2] - b[2]}; }
inline Point3 cross(const Point3& a, const Point3& b) {
  return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}
inline double dot(const Point3& a, const Point3& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }

// Volume of the tet with corners c[0..3] (positive when c3 sees c0, c1, c2 counter-clockwise).
inline double tet_signed_volume(const std::vector<Point3>& x, const int* c) {
  return dot(sub(x[c[1]], x[c[0]]), cross(sub(x[c[2]], x[c[0]]), sub(x[c[3]], x[c[0]]))) / 6.0;
}

// Smallest and largest of the six dihedral angles, in degrees.
inline void tet_dihedral_range(const std::vector<Point3>& x, const int* c, double* lo, double* hi) {
  // face normals (outward) of the faces opposite each corner
  static constexpr int kFace[4][3] = {{1, 2, 3}, {0, 3, 2}, {0, 1, 3}, {0, 2, 1}};
  Point3 n[4];
  for (int f = 0; f < 4; ++f) {
    const Point3 v = cross(sub(x[c[kFace[f][1]]], x[c[kFace[f][0]]]), sub(x[c[kFace[f][2]]], x[c[kFace[f][0]]]));
    const double l = std::sqrt(dot(v, v));
    n[f] = {v[0] / l, v[1] / l, v[2] / l};
  }
  *lo = 180;
  *hi = 0;
  for (int a = 0; a < 4; ++a)
    for (int b = a + 1; b < 4; ++b) {
      const double ang = 180.0 - std::acos(std::clamp(dot(n[a], n[b]), -1.0, 1.0)) * 180.0 / M_PI;
      *lo = std::min(*lo, ang);
      *hi = std::max(*hi, ang);
    }
}

}  // namespace feaprep::fea
