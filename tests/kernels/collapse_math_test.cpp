// collapse_math_test: the per-candidate math on tiny rings drawn below, exact answers.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "kernels/backend.h"
#include "kernels/collapse_math.h"

namespace {

real3 P(double x, double y, double z) { return v_make(x, y, z); }

//  A flat hexagon around v = (0,0,0) in the plane z = 0, counter-clockwise seen from +z:
//        u2   u1
//      u3   v   u0
//        u4   u5
void hexagon(real3* ring) {
  for (int k = 0; k < 6; ++k) ring[k] = P(std::cos(k * M_PI / 3), std::sin(k * M_PI / 3), 0);
}

TEST(CollapseMath, FlatRingHasNoSharpEdgeAndNoVolumeChange) {
  real3 ring[6];
  hexagon(ring);
  real master[6];
  fp_master_values(6, 0, P(0, 0, 0), ring, master);
  for (int k = 0; k < 6; ++k) EXPECT_DOUBLE_EQ(master[k], 1.0);  // cos 0 = 1, normals equal
  for (int j = 0; j < 6; ++j) {
    EXPECT_NEAR(fp_edge_volume(6, 0, P(0, 0, 0), ring, j), 0.0, 1e-15);
    EXPECT_TRUE(fp_edge_flip_ok(6, 0, P(0, 0, 0), ring, j, std::cos(80 * M_PI / 180), 1e-8));
  }
}

//  A square pyramid: v = (0,0,h) above the ring u0 (1,0,0), u1 (0,1,0), u2 (-1,0,0), u3 (0,-1,0).
//  Collapsing v into any corner flattens it: the solid loses the pyramid, volume (1/3) * 2 * h.
TEST(CollapseMath, PyramidCollapseRemovesThePyramidVolume) {
  const double h = 0.25;
  real3 ring[4] = {P(1, 0, 0), P(0, 1, 0), P(-1, 0, 0), P(0, -1, 0)};
  for (int j = 0; j < 4; ++j) EXPECT_NEAR(fp_edge_volume(4, 0, P(0, 0, h), ring, j), -2.0 * h / 3.0, 1e-15);
  // a dent (v below the ring) adds the volume back
  EXPECT_NEAR(fp_edge_volume(4, 0, P(0, 0, -h), ring, 0), 2.0 * h / 3.0, 1e-15);
}

//  Master values: a ring folded along the line u0-v-u3 (a sharp 90 degree edge there).
TEST(CollapseMath, SharpEdgesComeFirst) {
  real3 ring[6];
  hexagon(ring);
  // lift the far side (u1, u2 positive y) to make edges (v,u0) and (v,u3) a crease
  ring[1].z = ring[1].y;
  ring[2].z = ring[2].y;
  real master[6];
  fp_master_values(6, 0, P(0, 0, 0), ring, master);
  int slots[FEAPREP_EDGES_TRIED];
  const int n = fp_pick_edges(6, master, 0x3fu, slots);
  EXPECT_EQ(n, 4);
  // the crease edges 0 and 3 have the lowest master values
  EXPECT_EQ(std::min(slots[0], slots[1]), 0);
  EXPECT_EQ(std::max(slots[0], slots[1]), 3);
  // exact ties keep the lower slot first
  const real tied[5] = {0.5, 0.2, 0.2, 0.9, 0.1};
  EXPECT_EQ(fp_pick_edges(5, tied, 0x1fu, slots), 4);
  EXPECT_EQ(slots[0], 4);
  EXPECT_EQ(slots[1], 1);
  EXPECT_EQ(slots[2], 2);
  EXPECT_EQ(slots[3], 0);
  // only allowed edges are picked
  EXPECT_EQ(fp_pick_edges(6, master, 0x4u, slots), 1);
  EXPECT_EQ(slots[0], 2);
}

//  Flip test: a non-convex ring with a reflex corner u2 close to v.
//      u3 (-1,1)        u1 (1,1)      Collapsing v into u4 keeps every face turned up;
//              u2 (0,0.2)             collapsing into u0 turns (u0, u2, u3) upside down
//                 v (0,0)   u0 (1,0)   (the angle between old and new normal is 180 deg).
//            u4 (0,-1)
TEST(CollapseMath, FlipTestRejectsAFold) {
  real3 ring[5] = {P(1, 0, 0), P(1, 1, 0), P(0, 0.2, 0), P(-1, 1, 0), P(0, -1, 0)};
  const double c80 = std::cos(80 * M_PI / 180);
  EXPECT_TRUE(fp_edge_flip_ok(5, 0, P(0, 0, 0), ring, 4, c80, 1e-8));
  EXPECT_FALSE(fp_edge_flip_ok(5, 0, P(0, 0, 0), ring, 0, c80, 1e-8));
  // a sliver: u2 = (-1, 2) lies on the line through u0 and u1, so collapsing into u0 would
  // make the zero-area face (u0, u1, u2): rejected by the area guard
  real3 flat[4] = {P(1, 0, 0), P(0, 1, 0), P(-1, 2, 0), P(0, -1, 0)};
  EXPECT_FALSE(fp_edge_flip_ok(4, 0, P(0, 0, 0), flat, 0, c80, 1e-8));
}

TEST(CollapseMath, PointTriangleDistanceByRegion) {
  const real3 a = P(0, 0, 0), b = P(1, 0, 0), c = P(0, 1, 0);
  EXPECT_DOUBLE_EQ(fp_point_triangle_dist2(P(0.25, 0.25, 2), a, b, c), 4.0);  // face
  EXPECT_DOUBLE_EQ(fp_point_triangle_dist2(P(-1, -1, 0), a, b, c), 2.0);      // vertex a
  EXPECT_DOUBLE_EQ(fp_point_triangle_dist2(P(0.5, -2, 0), a, b, c), 4.0);     // edge ab
  EXPECT_DOUBLE_EQ(fp_point_triangle_dist2(P(1, 1, 0), a, b, c), 0.5);        // edge bc
  EXPECT_DOUBLE_EQ(fp_point_triangle_dist2(P(3, 0, 0), a, b, c), 4.0);        // vertex b
}

// The fast ball-triangle predicate gives the answer of the exact distance, on random
// triangles and balls (a fixed seed; a handful of shapes: thin, large, tiny).
TEST(CollapseMath, BallMeetsTriangleAgreesWithTheDistance) {
  unsigned state = 12345u;
  auto uniform = [&]() {
    state = state * 1664525u + 1013904223u;
    return (state >> 8) / 16777216.0 * 2.0 - 1.0;
  };
  int agree = 0, total = 0, hits = 0;
  for (int i = 0; i < 20000; ++i) {
    const double scale = i % 3 == 0 ? 0.01 : 1.0;
    const real3 a = P(uniform(), uniform(), uniform()), b = P(uniform(), uniform(), uniform() * scale);
    const real3 t = P(uniform() * scale, uniform(), uniform());
    const real3 c = P(uniform() * 1.5, uniform() * 1.5, uniform() * 1.5);
    const double r = 0.05 + 0.5 * (uniform() + 1);
    const double d2 = fp_point_triangle_dist2(c, a, b, t);
    if (std::fabs(d2 - r * r) < 1e-9) continue;  // too close to call in floating point
    const bool exact = d2 <= r * r;
    hits += exact;
    agree += fp_ball_meets_triangle(c, r, a, b, t) == exact;
    ++total;
  }
  EXPECT_EQ(agree, total);
  EXPECT_GT(hits, total / 10);
  EXPECT_LT(hits, total - total / 10);
}

TEST(CollapseMath, ZoneFaceFindsTheNearestSurvivingFace) {
  real3 ring[6];
  hexagon(ring);
  // the zone of v itself (radius 0.1) lies on the plane: some new face contains v
  const int k = fp_zone_face(6, 0, ring, 0, P(0, 0, 0), 0.1, -1);
  EXPECT_GE(k, 1);
  EXPECT_LE(k, 4);                                              // f_5 and f_0 vanish
  EXPECT_EQ(fp_zone_face(6, 0, ring, 0, P(0, 0, 1), 0.5, -1), -1);  // a zone 1 above: lost
  EXPECT_GE(fp_zone_face(6, 0, ring, 0, P(0, 0, 1), 1.0, -1), 1);   // touching counts
  // a zone on f_2 stays on (the new) f_2 when that still meets it, although f_3 is nearer
  const real3 c = P(-0.1, 0.55, 0.01);
  EXPECT_EQ(fp_zone_face(6, 0, ring, 0, c, 0.5, 2), 2);
  // ... and when its face vanishes (f_0 and f_5 go with the collapse into u_0), it moves to the
  // face next to that one around v if that still meets it within FEAPREP_ZONE_KEEP r: f_1 for
  // f_0, although f_2 is nearer (0.074 off f_1's edge u_0 u_2, 0.01 above f_2)
  EXPECT_EQ(fp_zone_face(6, 0, ring, 0, c, 0.5, -1), 2);
  EXPECT_EQ(fp_zone_face(6, 0, ring, 0, c, 0.5, 0), 1);
  // ... or to the nearest if not: f_4, next to f_5, is the lower half of the hexagon
  EXPECT_EQ(fp_zone_face(6, 0, ring, 0, c, 0.5, 5), 2);
  // the face next to a vanished one wraps around the ring: collapsing into u_1 removes f_1 and
  // f_0, and f_0's zone goes to f_5 (0.05 beyond its edge u_1 u_5), not to the nearer f_4
  const real3 past = P(0.45, -0.2, 0.01);
  EXPECT_EQ(fp_zone_face(6, 0, ring, 1, past, 0.5, -1), 4);
  EXPECT_EQ(fp_zone_face(6, 0, ring, 1, past, 0.5, 0), 5);
  // ... or when its face passes farther than FEAPREP_ZONE_KEEP r from the center: 0.2 below
  // the edge u_0 u_3 that the new f_2 and f_3 share, inside f_3
  const real3 low = P(-0.3, -0.2, 0);
  EXPECT_EQ(fp_zone_face(6, 0, ring, 0, low, 0.5, 2), 2);   // 0.2 <= 0.7 * 0.5: stays
  EXPECT_EQ(fp_zone_face(6, 0, ring, 0, low, 0.25, 2), 3);  // 0.2 > 0.7 * 0.25: the nearest
}

//  The whole candidate: a pyramid whose apex is higher than its zone radius cannot go; a
//  flat one can, and its zone lands on a surviving face.
TEST(CollapseMath, EvaluateCandidateAppliesTheZoneTest) {
  const double ring[12] = {1, 0, 0, 0, 1, 0, -1, 0, 0, 0, -1, 0};
  const double tall[3] = {0, 0, 0.5}, low[3] = {0, 0, 0.05};
  // zone table: zone 0 at the tall apex, zone 1 at the low one, radius 0.2
  const double table_data[8] = {0, 0, 0.5, 0.2, 0, 0, 0.05, 0.2};
  feaprep::kernels::ZoneTable table;
  table.sphere = table_data;
  const int tall_id = 0, low_id = 1;
  const std::int8_t own = -1;
  feaprep::kernels::EvalOptions opt;
  int zone_face = 7;
  auto r = feaprep::kernels::evaluate_candidate(4, false, 0xfu, tall, ring, 1, &tall_id, &own, table, opt, &zone_face);
  EXPECT_EQ(r.dest(), -1);
  EXPECT_EQ(zone_face, -1);
  r = feaprep::kernels::evaluate_candidate(4, false, 0xfu, low, ring, 1, &low_id, &own, table, opt, &zone_face);
  ASSERT_GE(r.dest(), 0);
  EXPECT_NEAR(r.dvol[r.chosen], -2.0 * 0.05 / 3.0, 1e-15);
  EXPECT_TRUE(fp_face_survives(4, 0, r.dest(), zone_face));
}

// The float build's host check (confirm_in_double): a device verdict that holds in double is
// kept (volume variations recomputed in double); one whose zone face does not hold, or whose
// edge fails the flip test in double, is replaced by the full double evaluation.
TEST(CollapseMath, ConfirmInDoubleKeepsWhatHoldsAndRedoesWhatDoesNot) {
  const double ring[12] = {1, 0, 0, 0, 1, 0, -1, 0, 0, 0, -1, 0};
  const double low[3] = {0, 0, 0.05}, tall[3] = {0, 0, 0.5};
  const double table_data[8] = {0, 0, 0.05, 0.2, 0, 0, 0.5, 0.2};
  feaprep::kernels::ZoneTable table;
  table.sphere = table_data;
  table.count = 2;
  const int low_id = 0, tall_id = 1;
  const std::int8_t own = -1;
  feaprep::kernels::EvalOptions opt;
  int reference_face = -1;
  const auto reference =
      feaprep::kernels::evaluate_candidate(4, false, 0xfu, low, ring, 1, &low_id, &own, table, opt, &reference_face);
  ASSERT_GE(reference.chosen, 0);

  // a device answer as a float build gives it: the right verdict, a rounded volume variation
  auto device = reference;
  for (int m = 0; m < device.n_edges; ++m) device.dvol[m] = static_cast<float>(device.dvol[m]) * (1 + 1e-6);
  int face = reference_face;
  auto confirmed = feaprep::kernels::confirm_in_double(4, false, 0xfu, low, ring, 1, &low_id, &own, table, opt,
                                                       device, &face);
  EXPECT_EQ(confirmed.dest(), reference.dest());
  EXPECT_EQ(face, reference_face);
  for (int m = 0; m < confirmed.n_edges; ++m) EXPECT_EQ(confirmed.dvol[m], reference.dvol[m]) << "edge " << m;

  // a wrong zone face (the one that vanishes with the collapse): evaluated again in double
  face = reference.dest();
  confirmed = feaprep::kernels::confirm_in_double(4, false, 0xfu, low, ring, 1, &low_id, &own, table, opt, device,
                                                  &face);
  EXPECT_EQ(confirmed.dest(), reference.dest());
  EXPECT_EQ(face, reference_face);

  // the tall apex's zone (0.5 above the plane, radius 0.2) is lost by every collapse: a device
  // that claims otherwise is overruled
  int tall_face = -1;
  const auto tall_ref =
      feaprep::kernels::evaluate_candidate(4, false, 0xfu, tall, ring, 1, &tall_id, &own, table, opt, &tall_face);
  ASSERT_EQ(tall_ref.chosen, -1);
  ASSERT_GT(tall_ref.n_edges, 0);
  auto wrong = tall_ref;
  wrong.chosen = 0;
  wrong.zones_ok[0] = 1;
  tall_face = (tall_ref.slot[0] + 2) % 4;  // a surviving face, but 0.5 from the zone's center
  confirmed = feaprep::kernels::confirm_in_double(4, false, 0xfu, tall, ring, 1, &tall_id, &own, table, opt, wrong,
                                                  &tall_face);
  EXPECT_EQ(confirmed.chosen, -1);
  EXPECT_EQ(tall_face, -1);
}

TEST(CollapseMath, OpenRingCollapsesOnlyAlongTheBoundary) {
  // half a hexagon: v on the boundary, ring u0..u3 from boundary to boundary
  const double ring[12] = {1, 0, 0, 0.5, 0.8, 0, -0.5, 0.8, 0, -1, 0, 0};
  const double v[3] = {0, 0, 0}, zone[4] = {0, 0, 0, 0.01};
  feaprep::kernels::ZoneTable table;
  table.sphere = zone;
  const int id = 0;
  const std::int8_t own = -1;
  feaprep::kernels::EvalOptions opt;
  int zf = -1;
  const auto r = feaprep::kernels::evaluate_candidate(4, true, 1u | 8u, v, ring, 1, &id, &own, table, opt, &zf);
  ASSERT_GE(r.dest(), 0);
  EXPECT_TRUE(r.dest() == 0 || r.dest() == 3);
  EXPECT_NEAR(r.dvol[r.chosen], 0.0, 1e-15);
}

}  // namespace
