// mesher_test.cpp: TetGen through fea::mesh_surface: volumes, regions, P2 nodes, size field,
// and the errors for surfaces TetGen cannot fill.
#include <gtest/gtest.h>

#include <cmath>
#include <set>
#include <sstream>

#include "common/error.h"
#include "fea/elements.h"
#include "fea/mesher.h"
#include "fea/tet_geometry.h"
#include "tests/fea/fea_parts.h"

namespace feaprep::fea {
namespace {

double mesh_volume(const TetMesh& m) {
  double v = 0;
  for (long e = 0; e < m.num_tets(); ++e) v += tet_signed_volume(m.nodes, m.tet(e));
  return v;
}

TEST(Mesher, BoxVolumeRegionsAndOutwardFaces) {
  const TriSurface s = test::box_surface({2, 1, 0.5}, {4, 2, 1});
  MeshOptions o;
  o.max_volume = 0.01;
  MeshSummary sum;
  const TetMesh m = mesh_surface(s, o, &sum);
  EXPECT_NEAR(mesh_volume(m), 1.0, 1e-12);
  EXPECT_NEAR(sum.volume, 1.0, 1e-12);
  EXPECT_GT(m.num_tets(), 100);  // -a0.01 on a volume of 1
  for (long e = 0; e < m.num_tets(); ++e) ASSERT_GT(tet_signed_volume(m.nodes, m.tet(e)), 0) << e;
  // every region comes back, on its own side, with the side's area, and faces point outward
  std::vector<double> area(7, 0);
  for (long f = 0; f < m.num_faces(); ++f) {
    const int* c = m.face(f);
    const int r = m.face_region[f];
    ASSERT_GE(r, 1);
    const Point3 n = cross(sub(m.nodes[c[1]], m.nodes[c[0]]), sub(m.nodes[c[2]], m.nodes[c[0]]));
    const int axis = (r - 1) / 2, side = (r - 1) % 2;
    EXPECT_GT(side ? n[axis] : -n[axis], 0) << "face " << f << " region " << r;
    area[r] += 0.5 * std::sqrt(dot(n, n));
    const double plane = side ? std::array<double, 3>{2, 1, 0.5}[axis] : 0.0;
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(m.nodes[c[k]][axis], plane, 1e-12);
  }
  EXPECT_NEAR(area[1], 0.5, 1e-12);
  EXPECT_NEAR(area[3], 1.0, 1e-12);
  EXPECT_NEAR(area[5], 2.0, 1e-12);
  EXPECT_EQ(m.region_names, s.region_names);
}

TEST(Mesher, QuadraticNodesSitMidEdge) {
  MeshOptions o;
  o.order = 2;
  o.max_volume = 0.05;
  const TetMesh m = mesh_surface(test::box_surface({1, 1, 1}, {2, 2, 2}), o, nullptr);
  ASSERT_EQ(m.nodes_per_tet(), 10);
  for (long e = 0; e < m.num_tets(); ++e)
    for (int k = 0; k < 6; ++k) {
      const auto& a = m.nodes[m.tet(e)[kTetEdge[k][0]]];
      const auto& b = m.nodes[m.tet(e)[kTetEdge[k][1]]];
      const auto& mid = m.nodes[m.tet(e)[4 + k]];
      for (int d = 0; d < 3; ++d) ASSERT_NEAR(mid[d], 0.5 * (a[d] + b[d]), 1e-12);
    }
  for (long f = 0; f < m.num_faces(); ++f)
    for (int k = 0; k < 3; ++k) {
      const auto& a = m.nodes[m.face(f)[kTriEdge[k][0]]];
      const auto& b = m.nodes[m.face(f)[kTriEdge[k][1]]];
      const auto& mid = m.nodes[m.face(f)[3 + k]];
      for (int d = 0; d < 3; ++d) ASSERT_NEAR(mid[d], 0.5 * (a[d] + b[d]), 1e-12);
    }
}

TEST(Mesher, SizeFieldRefinesWhereItIsSmall) {
  // background: one coarse mesh of the box with size 0.05 near x = 0 and 0.5 near x = 1
  const TriSurface s = test::box_surface({1, 1, 1}, {1, 1, 1});
  MeshOptions coarse;
  const TetMesh bg = mesh_surface(s, coarse, nullptr);
  MeshOptions o;
  for (long i = 0; i < bg.num_nodes(); ++i) {
    o.size.points.push_back(bg.nodes[i]);
    o.size.size.push_back(bg.nodes[i][0] < 0.5 ? 0.08 : 0.5);
  }
  for (long e = 0; e < bg.num_tets(); ++e)
    o.size.tets.push_back({bg.tet(e)[0], bg.tet(e)[1], bg.tet(e)[2], bg.tet(e)[3]});
  const TetMesh m = mesh_surface(s, o, nullptr);
  long left = 0, right = 0;
  for (const auto& p : m.nodes) (p[0] < 0.5 ? left : right)++;
  EXPECT_GT(m.num_nodes(), 100);
  EXPECT_GT(left, 2 * right) << "left " << left << " right " << right;
}

TEST(Mesher, SizeFieldThatDoesNotCoverTheSurfaceIsAClearError) {
  // TetGen 1.5 would abort on an assertion; we refuse first
  const TetMesh bg = mesh_surface(test::box_surface({1, 1, 1}, {1, 1, 1}), MeshOptions{}, nullptr);
  MeshOptions o;
  for (long i = 0; i < bg.num_nodes(); ++i) o.size.points.push_back(bg.nodes[i]), o.size.size.push_back(0.2);
  for (long e = 0; e < bg.num_tets(); ++e) o.size.tets.push_back({bg.tet(e)[0], bg.tet(e)[1], bg.tet(e)[2], bg.tet(e)[3]});
  try {
    mesh_surface(test::box_surface({1.2, 1, 1}, {1, 1, 1}), o, nullptr);
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("reaches outside the size field"), std::string::npos) << e.what();
  }
}

TEST(Mesher, OpenSurfaceIsAClearError) {
  TriSurface s = test::box_surface({1, 1, 1}, {1, 1, 1});
  s.faces.pop_back();
  s.face_region.pop_back();
  try {
    mesh_surface(s, MeshOptions{}, nullptr);
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(e.stage(), "mesh");
    EXPECT_NE(std::string(e.what()).find("not closed"), std::string::npos) << e.what();
  }
}

TEST(Mesher, SelfIntersectionNamesTheFaces) {
  // two boxes that overlap, as one surface
  TriSurface a = test::box_surface({1, 1, 1}, {1, 1, 1});
  const TriSurface b = test::box_surface({1, 1, 1}, {1, 1, 1});
  const int off = static_cast<int>(a.points.size());
  for (auto p : b.points) a.points.push_back({p[0] + 0.5, p[1] + 0.25, p[2] + 0.3});
  for (auto f : b.faces) a.faces.push_back({f[0] + off, f[1] + off, f[2] + off});
  a.face_region.insert(a.face_region.end(), b.face_region.begin(), b.face_region.end());
  try {
    mesh_surface(a, MeshOptions{}, nullptr);
    FAIL() << "no error";
  } catch (const Error& e) {
    const std::string w = e.what();
    EXPECT_NE(w.find("intersects itself"), std::string::npos) << w;
    EXPECT_NE(w.find("faces cross other faces: "), std::string::npos) << w;
    // the faces named belong to both boxes (0..11 and 12..23)
    const size_t from = w.find(": ", w.find("cross")) + 2;
    std::istringstream list(w.substr(from, w.find(" (TetGen") - from));
    bool first_box = false, second_box = false;
    for (std::string item; std::getline(list, item, ',');) {
      if (item.find("...") != std::string::npos) continue;
      const int f = std::stoi(item);
      (f < 12 ? first_box : second_box) = true;
    }
    EXPECT_TRUE(first_box && second_box) << w;
  }
}

TEST(Mesher, BadOptionsAreErrors) {
  MeshOptions o;
  o.order = 3;
  EXPECT_THROW(mesh_surface(test::box_surface({1, 1, 1}, {1, 1, 1}), o, nullptr), Error);
  o = MeshOptions{};
  o.radius_edge_ratio = 0.9;
  EXPECT_THROW(mesh_surface(test::box_surface({1, 1, 1}, {1, 1, 1}), o, nullptr), Error);
}

}  // namespace
}  // namespace feaprep::fea
