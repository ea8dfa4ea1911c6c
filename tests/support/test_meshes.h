// test_meshes.h: small surfaces drawn in code for the tests, as OFF text.
#pragma once

#include <array>
#include <cmath>
#include <fstream>
#include <string>
#include <vector>

namespace feaprep::test {

struct SoupText {
  std::vector<std::array<double, 3>> v;
  std::vector<std::array<int, 3>> f;
  void write_off(const std::string& path) const {
    std::ofstream o(path);
    o.precision(17);
    o << "OFF\n" << v.size() << " " << f.size() << " 0\n";
    for (auto& p : v) o << p[0] << " " << p[1] << " " << p[2] << "\n";
    for (auto& t : f) o << "3 " << t[0] << " " << t[1] << " " << t[2] << "\n";
  }
};

// A closed box [0,a]x[0,b]x[0,c] with n x n quads per face (split into triangles), outward,
// whose top (z = c) and bottom (z = 0) are displaced by height(x, y): a "wavy slab". With a
// small c this is a thin wall whose two sides are closer than twice a zone radius.
template <class Height>
SoupText wavy_box(double a, double b, double c, int n, Height height) {
  SoupText s;
  // vertices on a (n+1)^3 lattice, surface only, indexed by a map
  std::vector<int> id((n + 1) * (n + 1) * (n + 1), -1);
  auto at = [&](int i, int j, int k) {
    int& slot = id[(k * (n + 1) + j) * (n + 1) + i];
    if (slot < 0) {
      const double x = a * i / n, y = b * j / n;
      const double h = height(x, y);
      const double z = h + c * k / n;
      slot = static_cast<int>(s.v.size());
      s.v.push_back({x, y, z});
    }
    return slot;
  };
  // quad (p0 p1 p2 p3) counter-clockwise seen from outside
  auto quad = [&](int p0, int p1, int p2, int p3) {
    s.f.push_back({p0, p1, p2});
    s.f.push_back({p0, p2, p3});
  };
  for (int u = 0; u < n; ++u)
    for (int w = 0; w < n; ++w) {
      quad(at(u, w, n), at(u + 1, w, n), at(u + 1, w + 1, n), at(u, w + 1, n));  // top, +z
      quad(at(u, w, 0), at(u, w + 1, 0), at(u + 1, w + 1, 0), at(u + 1, w, 0));  // bottom, -z
      quad(at(0, u, w), at(0, u, w + 1), at(0, u + 1, w + 1), at(0, u + 1, w));  // x = 0, -x
      quad(at(n, u, w), at(n, u + 1, w), at(n, u + 1, w + 1), at(n, u, w + 1));  // x = a, +x
      quad(at(u, 0, w), at(u + 1, 0, w), at(u + 1, 0, w + 1), at(u, 0, w + 1));  // y = 0, -y
      quad(at(u, n, w), at(u, n, w + 1), at(u + 1, n, w + 1), at(u + 1, n, w));  // y = b, +y
    }
  return s;
}

// An open square [0,1]^2 grid of n x n quads with a bump of height h in the middle, normal +z.
inline SoupText bumpy_square(int n, double h) {
  SoupText s;
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i) {
      const double x = double(i) / n, y = double(j) / n;
      const double r2 = (x - 0.5) * (x - 0.5) + (y - 0.5) * (y - 0.5);
      s.v.push_back({x, y, h * std::exp(-r2 / 0.02)});
    }
  auto id = [&](int i, int j) { return j * (n + 1) + i; };
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      s.f.push_back({id(i, j), id(i + 1, j), id(i + 1, j + 1)});
      s.f.push_back({id(i, j), id(i + 1, j + 1), id(i, j + 1)});
    }
  return s;
}

}  // namespace feaprep::test
