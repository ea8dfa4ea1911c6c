// fea_parts.h: drawn solids for the solver tests, as fea::TriSurface with named face regions.
#pragma once

#include <array>
#include <cmath>
#include <fstream>
#include <map>
#include <set>
#include <string>
#include <vector>

#include "fea/material.h"
#include "fea/surface.h"

namespace feaprep::test {

// The material of the solver tests: steel in N and mm.
inline fea::Material steel() {
  fea::Material m;
  m.youngs_modulus = 210000;
  m.poisson_ratio = 0.3;
  return m;
}

// Writes s as an OFF file (leaving out its last `drop` faces, to make it open).
inline void write_off(const fea::TriSurface& s, const std::string& path, size_t drop = 0) {
  std::ofstream out(path);
  out << "OFF\n" << s.points.size() << " " << s.faces.size() - drop << " 0\n";
  for (const auto& p : s.points) out << p[0] << " " << p[1] << " " << p[2] << "\n";
  for (size_t f = 0; f + drop < s.faces.size(); ++f)
    out << "3 " << s.faces[f][0] << " " << s.faces[f][1] << " " << s.faces[f][2] << "\n";
}

// The box [0,lx] x [0,ly] x [0,lz], each side cut into a grid of n[k] divisions per axis,
// outward triangles. Regions: xmin xmax ymin ymax zmin zmax (1..6).
inline fea::TriSurface box_surface(std::array<double, 3> l, std::array<int, 3> n) {
  fea::TriSurface s;
  s.region_names = {"", "xmin", "xmax", "ymin", "ymax", "zmin", "zmax"};
  s.source = "box";
  std::map<std::array<int, 3>, int> index;
  auto vertex = [&](std::array<int, 3> g) {
    auto [it, fresh] = index.emplace(g, static_cast<int>(s.points.size()));
    if (fresh) s.points.push_back({l[0] * g[0] / n[0], l[1] * g[1] / n[1], l[2] * g[2] / n[2]});
    return it->second;
  };
  for (int axis = 0; axis < 3; ++axis)
    for (int side = 0; side < 2; ++side) {
      const int u = (axis + 1) % 3, v = (axis + 2) % 3;  // (u, v, axis) right-handed
      for (int i = 0; i < n[u]; ++i)
        for (int j = 0; j < n[v]; ++j) {
          std::array<int, 3> g00{}, g10{}, g11{}, g01{};
          for (auto* g : {&g00, &g10, &g11, &g01}) (*g)[axis] = side * n[axis];
          g00[u] = i, g00[v] = j;
          g10[u] = i + 1, g10[v] = j;
          g11[u] = i + 1, g11[v] = j + 1;
          g01[u] = i, g01[v] = j + 1;
          int a = vertex(g00), b = vertex(g10), c = vertex(g11), d = vertex(g01);
          // u x v = +axis: counter-clockwise seen from +axis; the min side is flipped
          if (side == 0) std::swap(b, d);
          s.faces.push_back({a, b, c});
          s.faces.push_back({a, c, d});
          s.face_region.push_back(1 + 2 * axis + side);
          s.face_region.push_back(1 + 2 * axis + side);
        }
    }
  return s;
}

// A plate [-L/2, L/2] x [-W/2, W/2] x [0, t] with a through hole of radius a at the origin.
// The rectangle's edge gets 4m points (its corners among them), each joined radially to a
// point on the hole at the same angle through `rings` rings, graded towards the hole.
// Regions: xmin, xmax (the ends), hole, other, xmin_mid (the strip of xmin next to y = 0).
inline fea::TriSurface plate_with_hole(double L, double W, double t, double a, int m, int rings) {
  fea::TriSurface s;
  s.region_names = {"", "xmin", "xmax", "hole", "other", "xmin_mid"};
  s.source = "plate_with_hole";
  // the rectangle's edge, counter-clockwise from (L/2, 0); m1 steps on a half short side,
  // m2 on a half long side
  const int m1 = std::max(1, static_cast<int>(std::lround(m * W / (W + L)))), m2 = m - m1;
  std::vector<std::array<double, 2>> rect;
  auto segment = [&](double x0, double y0, double x1, double y1, int steps) {
    for (int i = 0; i < steps; ++i) {
      const double p = static_cast<double>(i) / steps;
      rect.push_back({x0 + p * (x1 - x0), y0 + p * (y1 - y0)});
    }
  };
  segment(L / 2, 0, L / 2, W / 2, m1);
  segment(L / 2, W / 2, -L / 2, W / 2, 2 * m2);
  segment(-L / 2, W / 2, -L / 2, -W / 2, 2 * m1);
  segment(-L / 2, -W / 2, L / 2, -W / 2, 2 * m2);
  segment(L / 2, -W / 2, L / 2, 0, m1);
  const int n = static_cast<int>(rect.size());
  auto point2 = [&](int k, int r) {
    const auto& R = rect[((k % n) + n) % n];
    const double th = std::atan2(R[1], R[0]);
    const double f = std::pow(static_cast<double>(r) / rings, 1.5);  // finer near the hole
    return std::array<double, 2>{(1 - f) * a * std::cos(th) + f * R[0], (1 - f) * a * std::sin(th) + f * R[1]};
  };
  auto id = [&](int k, int r, int layer) { return (layer * (rings + 1) + r) * n + ((k % n) + n) % n; };
  for (int layer = 0; layer < 2; ++layer)
    for (int r = 0; r <= rings; ++r)
      for (int k = 0; k < n; ++k) {
        const auto p = point2(k, r);
        s.points.push_back({p[0], p[1], layer * t});
      }
  auto add = [&](int a0, int a1, int a2, int region) {
    s.faces.push_back({a0, a1, a2});
    s.face_region.push_back(region);
  };
  for (int r = 0; r < rings; ++r)
    for (int k = 0; k < n; ++k) {
      // top, z = t (counter-clockwise seen from above: r outward, k counter-clockwise)
      const int a0 = id(k, r, 1), a1 = id(k, r + 1, 1), a2 = id(k + 1, r + 1, 1), a3 = id(k + 1, r, 1);
      add(a0, a1, a2, 4), add(a0, a2, a3, 4);
      const int b0 = id(k, r, 0), b1 = id(k, r + 1, 0), b2 = id(k + 1, r + 1, 0), b3 = id(k + 1, r, 0);
      add(b0, b2, b1, 4), add(b0, b3, b2, 4);
    }
  for (int k = 0; k < n; ++k) {
    // hole wall, normal towards the axis
    add(id(k, 0, 0), id(k, 0, 1), id(k + 1, 0, 1), 3);
    add(id(k, 0, 0), id(k + 1, 0, 1), id(k + 1, 0, 0), 3);
    // outer wall
    const auto& p = rect[k];
    const auto& q = rect[(k + 1) % n];
    int region = 4;
    if (std::abs(p[0] - L / 2) < 1e-12 && std::abs(q[0] - L / 2) < 1e-12) region = 2;
    if (std::abs(p[0] + L / 2) < 1e-12 && std::abs(q[0] + L / 2) < 1e-12)
      region = std::abs(p[1] + q[1]) <= std::abs(p[1] - q[1]) + 1e-12 ? 5 : 1;  // 5: the strip at y = 0
    add(id(k, rings, 0), id(k + 1, rings, 1), id(k, rings, 1), region);
    add(id(k, rings, 0), id(k + 1, rings, 0), id(k + 1, rings, 1), region);
  }
  return s;
}

// The boundary of a union of unit cubes (cells given by their integer corner), each cube's
// faces cut into n x n squares, two outward triangles each. Faces where two cells touch are
// left out, so the result is one closed surface (cells must not meet only along an edge).
inline fea::TriSurface cube_union_surface(const std::vector<std::array<int, 3>>& cells, int n) {
  fea::TriSurface s;
  s.source = "cube_union";
  std::set<std::array<int, 3>> filled;
  for (const auto& c : cells)
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j)
        for (int k = 0; k < n; ++k) filled.insert({c[0] * n + i, c[1] * n + j, c[2] * n + k});
  std::map<std::array<int, 3>, int> index;
  auto vertex = [&](std::array<int, 3> g) {
    auto [it, fresh] = index.emplace(g, static_cast<int>(s.points.size()));
    if (fresh) s.points.push_back({double(g[0]) / n, double(g[1]) / n, double(g[2]) / n});
    return it->second;
  };
  for (const auto& v : filled)
    for (int axis = 0; axis < 3; ++axis)
      for (int side = 0; side < 2; ++side) {
        std::array<int, 3> nb = v;
        nb[axis] += side ? 1 : -1;
        if (filled.count(nb)) continue;
        const int u = (axis + 1) % 3, w = (axis + 2) % 3;
        std::array<int, 3> g00 = v;
        g00[axis] += side;
        std::array<int, 3> g10 = g00, g11 = g00, g01 = g00;
        g10[u] += 1, g11[u] += 1, g11[w] += 1, g01[w] += 1;
        int a = vertex(g00), b = vertex(g10), c = vertex(g11), d = vertex(g01);
        if (side == 0) std::swap(b, d);  // u x w = +axis
        s.faces.push_back({a, b, c});
        s.faces.push_back({a, c, d});
        s.face_region.push_back(0);
        s.face_region.push_back(0);
      }
  return s;
}

// Tags the faces of s whose three vertices have coordinate `axis` equal to `value`.
inline void tag_plane(fea::TriSurface* s, const std::string& name, int axis, double value) {
  s->region_names.push_back(name);
  const int r = static_cast<int>(s->region_names.size()) - 1;
  for (size_t f = 0; f < s->faces.size(); ++f) {
    bool on = true;
    for (int k = 0; k < 3; ++k) on = on && std::abs(s->points[s->faces[f][k]][axis] - value) < 1e-12;
    if (on) s->face_region[f] = r;
  }
}

}  // namespace feaprep::test
