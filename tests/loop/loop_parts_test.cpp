// loop_parts_test.cpp: the pieces of the adaptive loop, each on its own: the radius update
// rules (dead band, growth cap, oscillation holds), the size map at the nearest boundary face
// (against a brute-force search), the surface curvature and the chord cap, the Ceres fit, and
// the state file that --resume reads.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <random>

#include "common/error.h"
#include "loop/loop_state.h"
#include "loop/quantities.h"
#include "loop/radii_fit.h"
#include "loop/radii_update.h"
#include "loop/size_to_radii.h"
#include "tests/fea/fea_parts.h"
#include "tests/support/run.h"

namespace feaprep {
namespace {

using V3 = std::array<double, 3>;

TEST(RadiiUpdate, DeadBandGrowthCapAndOscillationHolds) {
  RadiusUpdateOptions o;
  o.tol = 0.25;
  o.max_growth = 2;
  RadiusUpdateState st;
  RadiusUpdateSummary s;
  // vertex 0: inside the band; 1: grows 5x (capped at 2x); 2: shrinks to 0.5; 3: grows 1.5x
  std::vector<double> r = update_radii({1, 1, 1, 1}, {1.2, 5, 0.5, 1.5}, o, &st, &s);
  EXPECT_EQ(r, (std::vector<double>{1, 2, 0.5, 1.5}));
  EXPECT_DOUBLE_EQ(s.max_change, 1.0);
  EXPECT_DOUBLE_EQ(s.max_proposed, 4.0);
  EXPECT_EQ(s.grown, 2);
  EXPECT_EQ(s.shrunk, 1);
  EXPECT_EQ(s.reversed, 0);
  // now 2 (which shrank) wants to grow back: it oscillates, and is held where it is;
  // 3 (which grew) shrinks: it oscillates too, shrinks, and is held
  r = update_radii(r, {2, 2, 1, 0.75}, o, &st, &s);
  EXPECT_EQ(r, (std::vector<double>{2, 2, 0.5, 0.75}));  // 0 grew from the band edge
  EXPECT_EQ(s.reversed, 2);
  EXPECT_EQ(s.held, 2);
  // a held vertex never grows again but may still shrink
  r = update_radii(r, {2, 2, 4, 0.3}, o, &st, &s);
  EXPECT_DOUBLE_EQ(r[2], 0.5);
  EXPECT_DOUBLE_EQ(r[3], 0.3);
  EXPECT_EQ(s.reversed, 0);
  // nothing beyond the band: no change, which is what convergence means
  r = update_radii(r, {2.2, 2.2, 0.45, 0.28}, o, &st, &s);
  EXPECT_EQ(s.max_change, 0);
  EXPECT_EQ(s.grown + s.shrunk, 0);
}

// A boundary-only order-1 mesh of a box surface, with a node field.
fea::TetMesh boundary_mesh(const fea::TriSurface& s) {
  fea::TetMesh m;
  m.order = 1;
  m.nodes = s.points;
  for (const auto& f : s.faces) m.faces.insert(m.faces.end(), f.begin(), f.end());
  m.face_region.assign(s.faces.size(), 0);
  return m;
}

TEST(SizeToRadii, LinearFieldAtTheNearestBoundaryPointMatchesBruteForce) {
  const fea::TetMesh m = boundary_mesh(test::box_surface({4, 2, 1}, {8, 4, 2}));
  // a field linear in x, y, z: linear interpolation on any face reproduces it exactly
  std::vector<double> h(m.nodes.size());
  for (size_t i = 0; i < h.size(); ++i) h[i] = 1 + 0.5 * m.nodes[i][0] - 0.25 * m.nodes[i][1] + 2 * m.nodes[i][2];
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1, 5);
  std::vector<V3> pts;
  for (int k = 0; k < 400; ++k) pts.push_back({u(rng), u(rng) * 0.6, u(rng) * 0.4});
  const std::vector<double> got = sizes_at(pts, m, h);
  for (size_t p = 0; p < pts.size(); ++p) {
    // the nearest point of the box's surface, found the slow way: clamp, then push the
    // deepest coordinate of an inside point out to its nearest face
    V3 q = pts[p];
    const V3 hi{4, 2, 1};
    bool inside = true;
    for (int k = 0; k < 3; ++k) {
      if (q[k] < 0 || q[k] > hi[k]) inside = false;
      q[k] = std::clamp(q[k], 0.0, hi[k]);
    }
    if (inside) {
      int best = 0;
      double d = 1e300, to = 0;
      for (int k = 0; k < 3; ++k)
        for (double side : {0.0, hi[k]})
          if (std::abs(q[k] - side) < d) d = std::abs(q[k] - side), best = k, to = side;
      q[best] = to;
    }
    const double want = 1 + 0.5 * q[0] - 0.25 * q[1] + 2 * q[2];
    EXPECT_NEAR(got[p], want, 1e-9) << "point " << p;
  }
}

TEST(SizeToRadii, CurvatureOfACylinderAndNoneAtSharpEdges) {
  // a closed cylinder of radius 10 (48 segments, 6 rings): wall curvature 1/10, the flat
  // caps and the sharp rims none
  const double R = 10;
  const int n = 48, rings = 6;
  std::vector<V3> pts;
  std::vector<std::array<int, 3>> faces;
  for (int j = 0; j <= rings; ++j)
    for (int i = 0; i < n; ++i) pts.push_back({R * std::cos(2 * M_PI * i / n), R * std::sin(2 * M_PI * i / n), 2.0 * j});
  for (int j = 0; j < rings; ++j)
    for (int i = 0; i < n; ++i) {
      const int a = j * n + i, b = j * n + (i + 1) % n, c = a + n, d = b + n;
      faces.push_back({a, b, d});
      faces.push_back({a, d, c});
    }
  const int bottom = static_cast<int>(pts.size()), top = bottom + 1;
  pts.push_back({0, 0, 0});
  pts.push_back({0, 0, 2.0 * rings});
  for (int i = 0; i < n; ++i) {
    faces.push_back({bottom, (i + 1) % n, i});
    faces.push_back({top, rings * n + i, rings * n + (i + 1) % n});
  }
  const std::vector<double> c = smooth_curvature(pts, faces);
  for (int i = 0; i < n; ++i) {
    EXPECT_NEAR(c[3 * n + i], 1 / R, 0.02 / R) << "wall vertex " << i;
    EXPECT_NEAR(c[i], 1 / R, 0.02 / R) << "rim vertex " << i;  // its wall edges count, the rim does not
  }
  EXPECT_EQ(c[bottom], 0);
  EXPECT_EQ(c[top], 0);
  // the cap: min(kappa h, h^2 c / 8), then the bounds
  const std::vector<double> t = target_radii({4, 4, 4}, {0, 0.1, 0.1}, 0.15, 0.01, 0.5);
  EXPECT_DOUBLE_EQ(t[0], 0.6 > 0.5 ? 0.5 : 0.6);  // no curvature: kappa h, bounded by r_max
  EXPECT_DOUBLE_EQ(t[1], 16 * 0.1 / 8);           // 0.2 < kappa h = 0.6
  EXPECT_DOUBLE_EQ(target_radii({4}, {}, 0.15, 0.01, 5)[0], 0.6);
}

TEST(LocalVolumeChange, AFilledDentAddsItsVolumeOnTheFaceThatCoversIt) {
  // the original: a box with one top vertex pushed 0.1 down (a pyramid dent); the
  // simplified surface: the same box without the dent
  const fea::TriSurface flat = test::box_surface({4, 2, 1}, {8, 4, 2});
  fea::TriSurface dented = flat;
  int v = -1;
  for (size_t i = 0; i < flat.points.size(); ++i)
    if (flat.points[i] == V3{2, 1, 1}) v = static_cast<int>(i);
  ASSERT_GE(v, 0);
  dented.points[v][2] = 0.9;
  double ring_area = 0;  // of the faces around v, flat: the dent's projection
  for (const auto& f : flat.faces)
    if (f[0] == v || f[1] == v || f[2] == v) {
      const V3 &a = flat.points[f[0]], &b = flat.points[f[1]], &c = flat.points[f[2]];
      ring_area += 0.5 * std::abs((b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]));
    }
  const std::vector<double> dv = local_volume_change(dented.points, dented.faces, flat.points, flat.faces);
  ASSERT_EQ(dv.size(), flat.faces.size());
  double total = 0;
  for (size_t g = 0; g < dv.size(); ++g) {
    total += dv[g];
    if (dv[g] != 0) {  // only top faces at the dent
      for (int k = 0; k < 3; ++k) {
        EXPECT_EQ(flat.points[flat.faces[g][k]][2], 1.0) << "face " << g;
        EXPECT_LE(std::hypot(flat.points[flat.faces[g][k]][0] - 2, flat.points[flat.faces[g][k]][1] - 1), 1.0);
      }
    }
  }
  // the pyramid's volume, base area x depth / 3, added by the filling
  EXPECT_NEAR(total, ring_area * 0.1 / 3, 1e-12);
  // and the other way round (the original flat, the simplified dented; an approximation
  // there, the original faces straddle the dent's edges): about the same volume, removed
  const std::vector<double> back = local_volume_change(flat.points, flat.faces, dented.points, dented.faces);
  double removed = 0;
  for (double x : back) removed += x;
  EXPECT_NEAR(removed, -ring_area * 0.1 / 3, 0.1 * ring_area * 0.1 / 3);
}

TEST(RadiiFit, FollowsTheTargetsSmoothlyWithinTheBounds) {
  // a path of 50 vertices; targets 1 on the left half, 4 on the right, one wild target
  const int n = 50;
  std::vector<double> target(n), prev(n, 2);
  std::vector<std::pair<int, int>> edges;
  for (int i = 0; i < n; ++i) target[i] = i < n / 2 ? 1 : 4;
  target[10] = 1e-3;  // a size-map artefact
  for (int i = 0; i + 1 < n; ++i) edges.push_back({i, i + 1});
  RadiusFitOptions o;
  o.r_min = 0.05;
  o.r_max = 3;
  RadiusFitSummary s;
  const std::vector<double> r = fit_radii(target, prev, edges, o, &s);
  EXPECT_GT(s.iterations, 0);
  EXPECT_LT(s.final_cost, s.initial_cost);
  for (double x : r) {
    EXPECT_GE(x, o.r_min * (1 - 1e-9));
    EXPECT_LE(x, o.r_max * (1 + 1e-9));
  }
  EXPECT_LT(r[5], 1.5);   // left: near 1 (pulled a little toward the last radii, 2)
  EXPECT_GT(r[45], 2.5);  // right: near the bound 3
  EXPECT_GT(r[10], 0.3);  // the robust loss and the smoothness keep the artefact local
  for (int i = 0; i + 1 < n; ++i) EXPECT_LT(std::abs(std::log(r[i + 1] / r[i])), 1.0) << i;
}

// Conjugate gradients (as on parts from RadiusFitOptions::iterative_from vertices on) reach the
// radii of the factorization: a 60 x 60 grid of vertices, targets varying across it, a few wild.
TEST(RadiiFit, ConjugateGradientsGiveTheFactorizationsRadii) {
  const int w = 60, n = w * w;
  std::vector<double> target(n), prev(n, 1.5);
  std::vector<std::pair<int, int>> edges;
  for (int y = 0; y < w; ++y)
    for (int x = 0; x < w; ++x) {
      const int i = y * w + x;
      target[i] = 0.4 + 2 * (0.5 + 0.5 * std::sin(x / 7.0) * std::cos(y / 5.0));
      if (i % 397 == 0) target[i] *= 30;
      if (x + 1 < w) edges.push_back({i, i + 1});
      if (y + 1 < w) edges.push_back({i, i + w});
    }
  RadiusFitOptions o;
  o.r_min = 0.05;
  o.r_max = 5;
  RadiusFitSummary direct, cg;
  const std::vector<double> a = fit_radii(target, prev, edges, o, &direct);
  o.iterative_from = 0;
  const std::vector<double> b = fit_radii(target, prev, edges, o, &cg);
  EXPECT_FALSE(direct.iterative);
  EXPECT_TRUE(cg.iterative);
  EXPECT_NEAR(cg.final_cost, direct.final_cost, 1e-6 * direct.final_cost);
  double worst = 0;
  for (int i = 0; i < n; ++i) worst = std::max(worst, std::abs(b[i] - a[i]) / a[i]);
  EXPECT_LT(worst, 1e-2);
}

TEST(LoopState, RoundTripsExactlyAndRefusesDamagedFiles) {
  test::ScratchDir d;
  LoopState st;
  st.iterations_done = 3;
  st.fingerprint = 0x1234567890abcdefull;
  st.radii = {0.1, 0.25, 1.0 / 3};
  st.update.last_direction = {-1, 0, 1};
  st.update.held = {1, 0, 0};
  const fea::TetMesh m = boundary_mesh(test::box_surface({1, 1, 1}, {1, 1, 1}));
  std::vector<double> h(m.nodes.size());
  for (size_t i = 0; i < h.size(); ++i) h[i] = 0.1 + i * 1e-3;
  st.sizes.push_back(boundary_sizes(m, h, 1.5));
  save_state(d / "s.bin", st);
  const LoopState back = load_state(d / "s.bin");
  EXPECT_EQ(back.iterations_done, 3);
  EXPECT_EQ(back.fingerprint, st.fingerprint);
  EXPECT_EQ(back.radii, st.radii);
  EXPECT_EQ(back.update.last_direction, st.update.last_direction);
  EXPECT_EQ(back.update.held, st.update.held);
  ASSERT_EQ(back.sizes.size(), 1u);
  EXPECT_EQ(back.sizes[0].size, st.sizes[0].size);
  EXPECT_EQ(back.sizes[0].boundary.nodes, st.sizes[0].boundary.nodes);
  EXPECT_EQ(back.sizes[0].boundary.faces, st.sizes[0].boundary.faces);
  EXPECT_DOUBLE_EQ(st.sizes[0].size[0], 1.5 * h[m.faces[0]]);
  // truncated: a clear error naming the file
  const std::string bytes = test::slurp(d / "s.bin");
  std::ofstream(d / "cut.bin", std::ios::binary) << bytes.substr(0, bytes.size() - 9);
  try {
    load_state(d / "cut.bin");
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("cut.bin"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("truncated"), std::string::npos) << e.what();
  }
  std::ofstream(d / "other.bin") << "hello";
  EXPECT_THROW(load_state(d / "other.bin"), Error);
  EXPECT_THROW(load_state(d / "missing.bin"), Error);
  // the fingerprint follows the files' content
  std::ofstream(d / "a.txt") << "study 1";
  const uint64_t f1 = fingerprint_files({d / "a.txt"});
  std::ofstream(d / "a.txt") << "study 2";
  EXPECT_NE(f1, fingerprint_files({d / "a.txt"}));
}

}  // namespace
}  // namespace feaprep
