// self_intersection_test: the conflict rules of criteria/self_intersection.cpp, each on two
// triangles drawn in a comment.
#include <gtest/gtest.h>

#include "simplify/criteria/self_intersection.h"

namespace feaprep {
namespace {

TriRef T(int a, int b, int c, Vec3 pa, Vec3 pb, Vec3 pc) {
  TriRef t;
  t.v[0] = a;
  t.v[1] = b;
  t.v[2] = c;
  t.p[0] = pa;
  t.p[1] = pb;
  t.p[2] = pc;
  return t;
}

// Two triangles crossing like links of a chain; the same moved 1 apart.
TEST(SelfIntersection, DisjointAndCrossing) {
  const TriRef a = T(0, 1, 2, Vec3(0, 0, 0), Vec3(2, 0, 0), Vec3(0, 2, 0));
  const TriRef b = T(3, 4, 5, Vec3(0.5, 0.5, -1), Vec3(0.5, 0.5, 1), Vec3(3, 3, 0));
  EXPECT_TRUE(triangles_conflict(a, b, 1e-9));
  const TriRef c = T(3, 4, 5, Vec3(0.5, 0.5, 1), Vec3(0.5, 0.5, 2), Vec3(3, 3, 1));
  EXPECT_FALSE(triangles_conflict(a, c, 1e-9));
  // closer than eps counts as a conflict (conservative)
  EXPECT_TRUE(triangles_conflict(a, c, 1.5));
}

// Shared edge (0,1): a fold (the second triangle lies on the first) versus a hinge at 90 deg.
TEST(SelfIntersection, SharedEdgeFoldOnly) {
  const TriRef a = T(0, 1, 2, Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 1, 0));
  const TriRef fold = T(1, 0, 3, Vec3(1, 0, 0), Vec3(0, 0, 0), Vec3(0.5, 0.5, 0));
  const TriRef hinge = T(1, 0, 3, Vec3(1, 0, 0), Vec3(0, 0, 0), Vec3(0.5, 0, 1));
  const TriRef flat = T(1, 0, 3, Vec3(1, 0, 0), Vec3(0, 0, 0), Vec3(0.5, -1, 0));
  EXPECT_TRUE(triangles_conflict(a, fold, 1e-9));
  EXPECT_FALSE(triangles_conflict(a, hinge, 1e-9));
  EXPECT_FALSE(triangles_conflict(a, flat, 1e-9));
}

// Shared corner 0 at the origin: overlapping wedges in one plane, a fan neighbour, and an
// opposite edge piercing the other triangle.
TEST(SelfIntersection, SharedCorner) {
  const TriRef a = T(0, 1, 2, Vec3(0, 0, 0), Vec3(2, 0, 0), Vec3(0, 2, 0));
  const TriRef overlap = T(0, 3, 4, Vec3(0, 0, 0), Vec3(1, 0.2, 0), Vec3(0.2, 1, 0));
  const TriRef apart = T(0, 3, 4, Vec3(0, 0, 0), Vec3(-1, 0, 0), Vec3(-1, -1, 0));
  const TriRef pierce = T(0, 3, 4, Vec3(0, 0, 0), Vec3(0.5, 0.5, -1), Vec3(0.5, 0.5, 1));
  const TriRef above = T(0, 3, 4, Vec3(0, 0, 0), Vec3(1, 0, 1), Vec3(0, 1, 1));
  EXPECT_TRUE(triangles_conflict(a, overlap, 1e-9));
  EXPECT_FALSE(triangles_conflict(a, apart, 1e-9));
  EXPECT_TRUE(triangles_conflict(a, pierce, 1e-9));
  EXPECT_FALSE(triangles_conflict(a, above, 1e-9));
}

}  // namespace
}  // namespace feaprep
