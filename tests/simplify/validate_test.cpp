// validate_test: the validator on soups drawn here (the file-level catalogue is in
// tests/bad_input); each case names the element it must report.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "common/error.h"
#include "simplify/validate.h"

namespace feaprep {
namespace {

// The unit tetrahedron, outward: v0 origin, v1 +x, v2 +y, v3 +z.
TriangleSoup tetrahedron() {
  TriangleSoup s;
  s.points = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  s.faces = {{0, 2, 1}, {0, 1, 3}, {0, 3, 2}, {1, 2, 3}};
  return s;
}

void expect_error(const TriangleSoup& s, const std::string& element, long index, const std::string& reason) {
  try {
    validate_soup(s, "drawn.off");
    FAIL() << "no error, expected " << reason;
  } catch (const Error& e) {
    EXPECT_EQ(e.stage(), "validate");
    EXPECT_EQ(e.file(), "drawn.off");
    EXPECT_EQ(e.element(), element);
    EXPECT_EQ(e.index(), index);
    EXPECT_NE(e.reason().find(reason), std::string::npos) << e.what();
  }
}

TEST(Validate, ClosedTetrahedronPasses) {
  const ValidationReport r = validate_soup(tetrahedron(), "t.off");
  EXPECT_TRUE(r.closed());
  EXPECT_EQ(r.components, 1);
  EXPECT_NEAR(r.enclosed_volume, 1.0 / 6.0, 1e-15);
  EXPECT_NEAR(r.bbox_diagonal, std::sqrt(3.0), 1e-15);
}

TEST(Validate, OpenSurfaceIsReportedNotRejected) {
  TriangleSoup s = tetrahedron();
  s.faces.pop_back();
  const ValidationReport r = validate_soup(s, "t.off");
  EXPECT_FALSE(r.closed());
  EXPECT_EQ(r.boundary_edges, 3);
}

TEST(Validate, EachViolationNamesItsElement) {
  TriangleSoup s = tetrahedron();
  s.points[2][1] = std::nan("");
  expect_error(s, "vertex", 2, "not finite");

  s = tetrahedron();
  s.faces[3] = {1, 2, 9};
  expect_error(s, "face", 3, "index out of range");

  s = tetrahedron();
  s.faces[1] = {0, 1, 1};
  expect_error(s, "face", 1, "repeated vertex");

  s = tetrahedron();
  s.points.push_back({0.5, 0, 0});  // on edge v0-v1
  s.faces.push_back({0, 1, 4});
  expect_error(s, "face", 4, "zero-area");

  s = tetrahedron();
  s.faces[2] = {0, 2, 3};  // reversed
  expect_error(s, "face", 2, "inconsistent orientation");

  s = tetrahedron();
  for (auto& f : s.faces) std::swap(f[1], f[2]);
  expect_error(s, "", -1, "oriented inward");

  // two tetrahedra sharing the apex v3 only
  s = tetrahedron();
  s.points.push_back({0, 0, 2});
  s.points.push_back({1, 0, 2});
  s.points.push_back({0, 1, 2});
  s.faces.push_back({3, 5, 6});
  s.faces.push_back({3, 4, 5});
  s.faces.push_back({3, 6, 4});
  s.faces.push_back({4, 6, 5});
  expect_error(s, "vertex", 3, "non-manifold vertex");
}

// build_surface puts the faces in the order of their first corner in the mesh (the smallest
// new vertex id), faces with the same first corner in their file order, and keeps each face's
// corners and file index.
TEST(BuildSurface, FacesGoInTheOrderOfTheirFirstVertex) {
  TriangleSoup s;
  const int n = 12;  // a closed grid-like band: a cylinder of n x 3 vertices, capped by fans
  for (int r = 0; r < 3; ++r)
    for (int k = 0; k < n; ++k) {
      const double a = 2 * M_PI * k / n;
      s.points.push_back({std::cos(a), std::sin(a), static_cast<double>(r)});
    }
  auto v = [&](int r, int k) { return r * n + (k % n); };
  for (int r = 0; r < 2; ++r)
    for (int k = 0; k < n; ++k) {
      s.faces.push_back({v(r, k), v(r, k + 1), v(r + 1, k + 1)});
      s.faces.push_back({v(r, k), v(r + 1, k + 1), v(r + 1, k)});
    }
  for (int k = 1; k + 1 < n; ++k) {
    s.faces.push_back({v(0, 0), v(0, k + 1), v(0, k)});
    s.faces.push_back({v(2, 0), v(2, k), v(2, k + 1)});
  }
  validate_soup(s, "band.off");
  Surface surf;
  build_surface(s, &surf);
  const Mesh& m = surf.mesh;
  ASSERT_EQ(m.n_faces(), s.faces.size());
  int last_first = -1, last_file = -1;
  for (auto f : m.faces()) {
    std::vector<int> corner, original;
    for (auto u : m.fv_range(f)) {
      corner.push_back(u.idx());
      original.push_back(m.property(surf.original_vertex, u));
    }
    const int file = m.property(surf.original_face, f);
    // the same corners as in the file, in the same cyclic order
    const auto& t = s.faces[file];
    const auto at = std::find(original.begin(), original.end(), t[0]) - original.begin();
    ASSERT_LT(at, 3);
    EXPECT_EQ(original[(at + 1) % 3], t[1]);
    EXPECT_EQ(original[(at + 2) % 3], t[2]);
    const int first = *std::min_element(corner.begin(), corner.end());
    EXPECT_GE(first, last_first) << "face " << f.idx();
    if (first == last_first) {
      EXPECT_GT(file, last_file) << "face " << f.idx();
    }
    last_first = first;
    last_file = file;
  }
}

}  // namespace
}  // namespace feaprep
