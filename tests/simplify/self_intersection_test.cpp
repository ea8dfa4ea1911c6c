// self_intersection_test: the conflict rules of criteria/self_intersection.cpp, each on two
// triangles drawn in a comment.
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <limits>
#include <random>
#include <string>

#include "kernels/collapse_math.h"
#include "simplify/criteria/link_condition.h"
#include "simplify/curvature.h"
#include "simplify/criteria/self_intersection.h"
#include "simplify/mesh_io.h"
#include "simplify/validate.h"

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

// ---- FaceGrid queries: what for_each_near reports against a scan of every face ----

using Box = std::array<Vec3, 2>;

bool overlaps(const Box& a, const Vec3& lo, const Vec3& hi) {
  for (int k = 0; k < 3; ++k)
    if (a[0][k] > hi[k] || a[1][k] < lo[k]) return false;
  return true;
}

Box box_of(const Vec3& a, const Vec3& b, const Vec3& c) {
  Box x = {a, a};
  x[0].minimize(b);
  x[0].minimize(c);
  x[1].maximize(b);
  x[1].maximize(c);
  return x;
}

// fandisk with the current box of every face (the grid's copies must follow add and retire)
struct GridCase {
  Surface s;
  std::vector<Box> box;  // per face idx
  std::vector<bool> gone;
  FaceGrid grid;
  // turns: the coordinates turned (x, y, z) -> (y, z, x) so many times, which moves the part's
  // longest axis, and so the grid's order of cells in memory (FaceGrid::build)
  // coarsen: cells that many times the mean face extent (FaceGrid::build)
  explicit GridCase(int turns = 0, int coarsen = 1) {
    TriangleSoup soup = read_soup(std::string(FEAPREP_SOURCE_DIR) + "/tests/data/parts/fandisk.obj");
    for (auto& p : soup.points)
      for (int t = 0; t < turns; ++t) p = {p[1], p[2], p[0]};
    build_surface(soup, &s);
    const Mesh& m = s.mesh;
    for (auto f : m.faces()) {
      auto it = m.cfv_begin(f);
      const Vec3 a = m.point(*it++), b = m.point(*it++), c = m.point(*it);
      box.push_back(box_of(a, b, c));
    }
    gone.assign(box.size(), false);
    grid.build(m, 2 * static_cast<long>(m.n_faces()) + 4096, 1, nullptr, coarsen);
  }
  // Queries [lo, hi]: every face whose box overlaps it is reported, no face twice (counted in
  // *twice), none that is gone or lies elsewhere.
  void check(const Vec3& lo, const Vec3& hi, long* twice) {
    std::map<int, int> seen;
    grid.for_each_near(lo, hi, [&](const BoxedFace& b) {
      ++seen[b.face];
      return false;
    });
    // the grid's boxes are in its quanta, rounded outward: a face up to a quantum (or two, the
    // query's own rounding too) beyond the query may be reported
    const double tol = 2.0 * grid.quantum() + 1e-9;
    const Vec3 slack(tol, tol, tol);
    for (size_t f = 0; f < box.size(); ++f) {
      const auto it = seen.find(static_cast<int>(f));
      const int n = it == seen.end() ? 0 : it->second;
      if (gone[f]) {
        EXPECT_EQ(n, 0) << "face " << f << " was retired";
        continue;
      }
      if (overlaps(box[f], lo, hi)) {
        EXPECT_GE(n, 1) << "face " << f << " overlaps the query but was not reported";
      }
      if (n > 0) {
        EXPECT_TRUE(overlaps(box[f], lo - slack, hi + slack)) << "face " << f << " is not near the query";
      }
      EXPECT_LE(n, 1) << "face " << f;  // integer boxes and cells: each face once
      if (n > 1) ++*twice;
    }
  }
  // `count` checks of boxes around random vertices, half-sides from 0.001 to max_half; returns
  // the faces reported in all.
  long random_queries(unsigned seed, double max_half, int count, long* twice) {
    const Mesh& m = s.mesh;
    std::mt19937 rng(seed);
    std::uniform_int_distribution<int> vertex(0, static_cast<int>(m.n_vertices()) - 1);
    std::uniform_real_distribution<double> size(0.001, max_half);
    long reported = 0;
    for (int q = 0; q < count; ++q) {
      const Vec3 c = m.point(Mesh::VertexHandle(vertex(rng)));
      const Vec3 half(size(rng), size(rng), size(rng));
      check(c - half, c + half, twice);
      grid.for_each_near(c - half, c + half, [&](const BoxedFace&) { return ++reported, false; });
    }
    return reported;
  }
};

// Random boxes, from smaller than a face to a quarter of the part, around random vertices.
TEST(FaceGrid, ReportsEveryOverlappingFace) {
  GridCase g;
  long twice = 0;
  const long reported = g.random_queries(7, 1.0, 300, &twice);
  EXPECT_GT(reported, 10000);  // the queries did find faces
  EXPECT_EQ(twice, 0);
}

// Cells two and three times as large: every overlapping face still reported, once; the cuts
// of cell_boundary on the same lattice as with cells of the mean extent (so that the cells'
// size decides no cut, and no result of a pass: pass.h, query_grid).
TEST(FaceGrid, CoarserCellsReportEveryOverlappingFaceAndKeepTheLattice) {
  GridCase fine;
  for (int coarsen : {2, 3}) {
    GridCase g(0, coarsen);
    EXPECT_NEAR(g.grid.cell(), coarsen * fine.grid.cell(), 1e-12 * fine.grid.cell());
    EXPECT_EQ(g.grid.lattice(), fine.grid.cell());
    long twice = 0;
    const long reported = g.random_queries(7, 1.0, 200, &twice);
    EXPECT_GT(reported, 10000) << "coarsen " << coarsen;
    EXPECT_EQ(twice, 0) << "coarsen " << coarsen;
    std::mt19937 rng(13);
    std::uniform_real_distribution<double> x(-5, 5);
    for (int i = 0; i < 200; ++i)
      for (int k = 0; k < 3; ++k) {
        const double at = x(rng);
        EXPECT_EQ(g.grid.cell_boundary(k, at), fine.grid.cell_boundary(k, at)) << "coarsen " << coarsen;
      }
  }
}

// The grid stores its cells with the axis of the most cells outermost: the same queries with
// the part's longest axis along x, y and z, so each order of the cells in memory is checked.
TEST(FaceGrid, ReportsEveryOverlappingFaceInEveryCellOrder) {
  for (int turns = 0; turns < 3; ++turns) {
    GridCase g(turns);
    long twice = 0;
    const long reported = g.random_queries(11 + turns, 0.5, 100, &twice);
    EXPECT_GT(reported, 1000) << "turns " << turns;  // the queries did find faces
    EXPECT_EQ(twice, 0) << "turns " << turns;
  }
}

// Faces and queries whose corners lie exactly on cell boundaries, where the choice of the one
// cell that reports a face is decided by rounding.
TEST(FaceGrid, BoxesOnCellBoundaries) {
  // (with coarsen 2, every other lattice position is a cell boundary, the others mid-cell)
  for (int coarsen : {1, 2}) {
    GridCase g(0, coarsen);
    const Mesh& m = g.s.mesh;
    long twice = 0;
    std::mt19937 rng(11);
    std::uniform_int_distribution<int> face(0, static_cast<int>(m.n_faces()) - 1);
    for (int i = 0; i < 400; ++i) {
      const int f = face(rng);
      const Vec3 p = m.point(Mesh::VertexHandle(face(rng) % static_cast<int>(m.n_vertices())));
      Vec3 a, b, c;
      for (int k = 0; k < 3; ++k) {
        a[k] = g.grid.cell_boundary(k, p[k]);
        b[k] = g.grid.cell_boundary(k, p[k] + 0.3);
        c[k] = k == 0 ? a[k] : b[k];
      }
      g.grid.add(Mesh::FaceHandle(f), {-1, -1, -1}, a, b, c, 0);
      g.box[f] = box_of(a, b, c);
    }
    for (int q = 0; q < 300; ++q) {
      const Vec3 p = m.point(Mesh::VertexHandle(face(rng) % static_cast<int>(m.n_vertices())));
      Vec3 lo, hi;
      for (int k = 0; k < 3; ++k) {
        lo[k] = g.grid.cell_boundary(k, p[k]);
        hi[k] = g.grid.cell_boundary(k, p[k] + 0.2 * (q % 4));
      }
      g.check(lo, hi, &twice);
    }
    EXPECT_EQ(twice, 0) << "coarsen " << coarsen;
  }
}

// Moved faces are found where they now are and not where they were; retired ones not at all.
TEST(FaceGrid, FollowsChangedAndRetiredFaces) {
  GridCase g;
  const Mesh& m = g.s.mesh;
  for (size_t f = 0; f < g.box.size(); f += 3) {
    if (f % 2) {
      g.grid.retire(Mesh::FaceHandle(static_cast<int>(f)));
      g.gone[f] = true;
    } else {
      // onto a vertex some way off (a collapse moves faces onto existing vertices)
      const Vec3 a = m.point(Mesh::VertexHandle(static_cast<int>((7 * f) % m.n_vertices())));
      const Vec3 b = a + Vec3(0.05, 0, 0), c = a + Vec3(0, 0.05, 0.02);
      g.grid.add(Mesh::FaceHandle(static_cast<int>(f)), {-1, -1, -1}, a, b, c, 1 + static_cast<int>(f % 2));
      g.box[f] = box_of(a, b, c);
    }
  }
  std::mt19937 rng(3);
  std::uniform_int_distribution<int> vertex(0, static_cast<int>(m.n_vertices()) - 1);
  long twice = 0;
  for (int q = 0; q < 300; ++q) {
    const Vec3 c = m.point(Mesh::VertexHandle(vertex(rng)));
    const Vec3 half(0.1, 0.15, 0.2);
    g.check(c - half, c + half, &twice);
  }
  EXPECT_EQ(twice, 0);
}

// Faces moved again and again, as the passes move them: each add() puts the new copy over the
// old one in the cells the face keeps and takes the old copies out of the cells it leaves
// (FaceGrid's tracks). The queries find every face where it is now, once, through moves that
// cross cell boundaries, retires, a rebuild in between, and pools side by side; and the moves
// leave few stale copies behind.
TEST(FaceGrid, MovesFacesInPlaceThroughManyChanges) {
  for (int coarsen : {1, 2}) {
    GridCase g(0, coarsen);
    Mesh& m = g.s.mesh;
    std::mt19937 rng(5 + coarsen);
    std::uniform_real_distribution<double> offset(-0.25, 0.25);
    long adds = 0, twice = 0;
    // (moved points stay inside the part's box, the grid's: beyond it boxes are clamped to its
    // ends, where the check's slack does not hold)
    Vec3 lo(INFINITY, INFINITY, INFINITY), hi(-INFINITY, -INFINITY, -INFINITY);
    for (auto v : m.vertices()) {
      lo.minimize(m.point(v));
      hi.maximize(m.point(v));
    }
    auto face_box = [&](Mesh::FaceHandle f) {
      auto it = m.cfv_begin(f);
      const Vec3 a = m.point(*it++), b = m.point(*it++), c = m.point(*it);
      return box_of(a, b, c);
    };
    for (int round = 0; round < 12; ++round) {
      if (round == 6) {
        // a rebuild indexes every face of the mesh again, the retired ones too (where their
        // corners have gone since)
        g.grid.build(m, 2 * static_cast<long>(m.n_faces()) + 4096, 1, nullptr, coarsen);
        g.gone.assign(g.gone.size(), false);
        for (auto f : m.faces()) g.box[f.idx()] = face_box(f);
      }
      // every 9th vertex moves by up to 0.6 cells along each axis; its faces are added again
      for (int i = round % 9; i < static_cast<int>(m.n_vertices()); i += 9) {
        const Mesh::VertexHandle v(i);
        Vec3 p = m.point(v) + Vec3(offset(rng), offset(rng), offset(rng)) * g.grid.cell();
        p.maximize(lo);
        p.minimize(hi);
        m.set_point(v, p);
        for (auto f : m.vf_range(v)) {
          if (g.gone[f.idx()]) continue;
          g.grid.add(m, f, 1 + (i / 9) % 3);
          g.box[f.idx()] = face_box(f);
          ++adds;
        }
      }
      // and a few faces go
      for (int f = round; f < static_cast<int>(m.n_faces()); f += 97)
        if (!g.gone[f]) {
          g.grid.retire(Mesh::FaceHandle(f));
          g.gone[f] = true;
        }
      std::uniform_int_distribution<int> vertex(0, static_cast<int>(m.n_vertices()) - 1);
      for (int q = 0; q < 60; ++q) {
        const Vec3 c = m.point(Mesh::VertexHandle(vertex(rng)));
        const Vec3 half = Vec3(1, 1.5, 2) * g.grid.cell();
        g.check(c - half, c + half, &twice);
      }
    }
    EXPECT_EQ(twice, 0) << "coarsen " << coarsen;
    EXPECT_GT(adds, 30000) << "coarsen " << coarsen;
    // Stale copies: those of faces beyond the tracked cells, and of the retired faces. Without
    // the tracks every add leaves all the old ones: 101,220 and 60,718 here (coarsen 1, 2).
    const FaceGrid::Census n = g.grid.census();
    long live = 0;
    for (bool gone : g.gone) live += gone ? 0 : 1;
    EXPECT_GE(n.current, live) << "coarsen " << coarsen;
    EXPECT_LT(n.stale, adds * (coarsen == 1 ? 0.5 : 0.2)) << "coarsen " << coarsen << ": " << adds << " adds";
  }
}

// Boxes in quanta are rounded outward: boxes that touch or overlap still overlap in quanta,
// inside the grid, beyond its ends, and on the cell boundaries where rounding decides.
TEST(FaceGrid, QuantizedBoxesKeepEveryOverlap) {
  GridCase g;
  const Mesh& m = g.s.mesh;
  std::mt19937 rng(5);
  std::uniform_int_distribution<int> vertex(0, static_cast<int>(m.n_vertices()) - 1);
  std::uniform_real_distribution<double> size(0.0, 0.3), unit(-1.0, 1.0);
  auto overlap = [](const QBox& a, const QBox& b) {
    for (int k = 0; k < 3; ++k)
      if (a.lo[k] > b.hi[k] || b.lo[k] > a.hi[k]) return false;
    return true;
  };
  int checked = 0;
  for (int i = 0; i < 20000; ++i) {
    Vec3 p = m.point(Mesh::VertexHandle(vertex(rng)));
    if (i % 3 == 1)
      for (int k = 0; k < 3; ++k) p[k] = g.grid.cell_boundary(k, p[k]);  // on a boundary
    if (i % 7 == 2) p *= 3.0;                                               // beyond the grid
    const Vec3 lo = p, hi = p + Vec3(size(rng), size(rng), size(rng));
    // a second box touching the first at one of its corners, or crossing it
    Vec3 lo2, hi2;
    if (i % 2 == 0) {
      hi2 = lo;
      lo2 = lo - Vec3(size(rng), size(rng), size(rng));
    } else {
      lo2 = hi - Vec3(size(rng), size(rng), size(rng)) * std::fabs(unit(rng));
      hi2 = hi + Vec3(size(rng), size(rng), size(rng));
      for (int k = 0; k < 3; ++k) lo2[k] = std::min(lo2[k], hi[k]);
    }
    ASSERT_TRUE(overlap(g.grid.quantize(lo, hi), g.grid.quantize(lo2, hi2))) << "box " << i;
    ++checked;
  }
  EXPECT_EQ(checked, 20000);
}

// Ends far outside the grid, infinite or NaN are clamped to its quanta, not converted out of
// an int's range: below the grid (and NaN) to the first quantum, above it to the last, and
// every point of the surface lies between.
TEST(FaceGrid, QuantaClampedAtTheGridsEnds) {
  GridCase g;
  const Mesh& m = g.s.mesh;
  const double inf = std::numeric_limits<double>::infinity(), nan = std::numeric_limits<double>::quiet_NaN();
  const QBox far = g.grid.quantize(Vec3(-1e300, -inf, nan), Vec3(1e300, inf, 1e300));
  const QBox top = g.grid.quantize(Vec3(inf, inf, inf), Vec3(inf, inf, inf));
  for (int k = 0; k < 3; ++k) {
    EXPECT_EQ(far.lo[k], 0) << "axis " << k;
    EXPECT_EQ(far.hi[k], top.hi[k]) << "axis " << k;
    EXPECT_GT(top.hi[k], 0) << "axis " << k;
    EXPECT_LT(top.hi[k], 32768) << "axis " << k;
  }
  int inside = 0;
  for (const auto v : m.vertices()) {
    const QBox q = g.grid.quantize(m.point(v), m.point(v));
    for (int k = 0; k < 3; ++k) {
      ASSERT_GE(q.lo[k], 0);
      ASSERT_LE(q.hi[k], top.hi[k]);
    }
    ++inside;
  }
  EXPECT_EQ(inside, static_cast<int>(m.n_vertices()));
}

// The walk stops as soon as the callback says so.
TEST(FaceGrid, StopsWhenAsked) {
  GridCase g;
  int calls = 0;
  g.grid.for_each_near(Vec3(-1e9, -1e9, -1e9), Vec3(1e9, 1e9, 1e9), [&](const BoxedFace&) { return ++calls, true; });
  EXPECT_EQ(calls, 1);
}

// The corners the grid keeps with each face (new_faces_intersect reads them instead of the
// mesh) are the mesh's, in its order, after collapses re-add the faces around them and after
// the mesh is compacted and renumbered.
TEST(FaceGrid, KeepsEveryFacesCornersThroughCollapsesAndCompaction) {
  GridCase g;
  Mesh& m = g.s.mesh;
  auto expect_mesh_corners = [&](const char* when) {
    long checked = 0;
    for (auto f : m.faces()) {
      auto he = m.halfedge_handle(f);
      for (int k = 0; k < 3; ++k, he = m.next_halfedge_handle(he))
        ASSERT_EQ(g.grid.corners(f.idx())[k], m.to_vertex_handle(he).idx()) << when << ", face " << f.idx();
      ++checked;
    }
    EXPECT_GT(checked, 1000) << when;
  };
  expect_mesh_corners("after the build");
  // collapse every 7th vertex that may go into its first neighbour, as the passes do
  long collapsed = 0;
  for (int i = 0; i < static_cast<int>(m.n_vertices()); i += 7) {
    const Mesh::VertexHandle v(i);
    if (m.status(v).deleted()) continue;
    const Mesh::HalfedgeHandle h = m.halfedge_handle(v);
    if (!collapse_topology_ok(m, h)) continue;
    std::vector<Mesh::FaceHandle> around(m.vf_begin(v), m.vf_end(v));
    collapse_halfedge(m, h, true);
    for (auto f : around) {
      if (m.status(f).deleted()) g.grid.retire(f);
      else g.grid.add(m, f, 1);
    }
    ++collapsed;
  }
  EXPECT_GT(collapsed, 500);
  expect_mesh_corners("after the collapses");
  std::vector<int> vertex_map, face_map;
  compact_in_order(&g.s, &vertex_map, &face_map);
  g.grid.rename(face_map, vertex_map, static_cast<int>(m.n_faces()), 1);
  expect_mesh_corners("after compaction");
}

// ---- certify_ring_patch's plane geometry ----

P2 dir(double angle) { return P2{std::cos(angle), std::sin(angle)}; }

// Counted passes of the +x axis are the winding number of directions that turn left step by
// step: once or twice around, from any start, with directions exactly on the axes too.
TEST(RingPatch, PassesOfTheXAxisCountTheWindings) {
  for (int turns = 1; turns <= 3; ++turns)
    for (int steps : {4, 6, 7}) {  // 4 and 6 put directions on the +x and -x axes
      const int n = steps * turns;
      for (double start : {0.0, 0.3, -M_PI / 2, M_PI}) {
        // each direction computed once, as the certificate uses each edge for both its faces
        std::vector<P2> d;
        for (int i = 0; i < n; ++i) d.push_back(dir(start + 2 * M_PI * i / steps));
        int passes = 0;
        for (int i = 0; i < n; ++i) {
          ASSERT_TRUE(turns_left(d[i], d[(i + 1) % n]));
          passes += passes_x_axis(d[i], d[(i + 1) % n]);
        }
        EXPECT_EQ(passes, turns) << steps << " steps from " << start;
      }
    }
  // exactly on the axis: (1, 0) itself counts as on or above
  EXPECT_EQ(passes_x_axis(P2{1, -1}, P2{1, 0}), 1);
  EXPECT_EQ(passes_x_axis(P2{1, 0}, P2{1, 1}), 0);
}

// Left turns with a clear angle only: not straight on, not back, not to the right, and not a
// sliver thinner than kLeft.
TEST(RingPatch, TurnsLeftOnlyAtAClearAngle) {
  EXPECT_TRUE(turns_left(P2{1, 0}, P2{0, 1}));
  EXPECT_TRUE(turns_left(P2{1, 0}, P2{-1, 1e-3}));
  EXPECT_FALSE(turns_left(P2{1, 0}, P2{0, -1}));
  EXPECT_FALSE(turns_left(P2{1, 0}, P2{2, 0}));
  EXPECT_FALSE(turns_left(P2{1, 0}, P2{-1, 0}));
  EXPECT_FALSE(turns_left(P2{1, 0}, P2{1, 1e-7}));
  EXPECT_FALSE(turns_left(P2{1, 0}, P2{-1, 1e-7}));
}

// The ring's turns: convex polygons pass, with straight-on vertices; a dent fails unless it is
// within kStraight; a star that goes twice around turns left everywhere, and its passes say 2.
TEST(RingPatch, RingTurnsKeepThePolygonConvex) {
  auto turns = [](const std::vector<P2>& ring, bool* ok) {
    const size_t n = ring.size();
    int passes = 0;
    *ok = true;
    for (size_t k = 0; k < n; ++k) {
      const P2 &a = ring[(k + n - 1) % n], &b = ring[k], &c = ring[(k + 1) % n];
      const P2 in{b.x - a.x, b.y - a.y}, out{c.x - b.x, c.y - b.y};
      *ok = *ok && ring_turn_ok(in, out);
      passes += passes_x_axis(in, out);
    }
    return passes;
  };
  bool ok = false;
  EXPECT_EQ(turns({{1, 0}, {0.5, 0.9}, {-0.5, 0.9}, {-1, 0}, {-0.5, -0.9}, {0.5, -0.9}}, &ok), 1);
  EXPECT_TRUE(ok);  // a hexagon
  EXPECT_EQ(turns({{1, 0}, {1, 1}, {0, 1}, {-1, 1}, {-1, 0}, {-1, -1}, {0, -1}, {1, -1}}, &ok), 1);
  EXPECT_TRUE(ok);  // a square with a vertex half-way along each side
  turns({{1, -1}, {1 - 1e-9, 0}, {1, 1}, {-1, 1}, {-1, -1}}, &ok);
  EXPECT_FALSE(ok);  // a dent of 1e-9
  EXPECT_EQ(turns({{1, -1}, {1 - 1e-14, 0}, {1, 1}, {-1, 1}, {-1, -1}}, &ok), 1);
  EXPECT_TRUE(ok);  // a dent of 1e-14: straight on
  turns({{1, 1}, {0, 1 - 1e-14}, {-1, 1}, {-1, -1}, {1, -1}}, &ok);
  EXPECT_FALSE(ok);  // the same dent where its edges cross the x axis: refused
  turns({{2, 0}, {0, 2}, {-2, 0}, {-2, -2}, {0, -0.5}, {2, -2}}, &ok);
  EXPECT_FALSE(ok);  // a notch
  std::vector<P2> star;
  for (int k = 0; k < 5; ++k) star.push_back(dir(2 * M_PI * 2 * k / 5));
  EXPECT_EQ(turns(star, &ok), 2);
  EXPECT_TRUE(ok);  // every turn is to the left: only the count tells it goes round twice
}

// ---- certify_ring_patch: a pair it clears never fails the pair test ----

// Every collapse of every vertex of fandisk (as read, and with its vertices shaken so that many
// collapses fold the surface): for each pair of a new face and a face it would meet that the
// certificate clears, triangles_conflict must find no conflict. The shaken part shows that the
// pair test does find conflicts there, and that the certificate clears none of them.
struct PatchCounts {
  long certified[3] = {0, 0, 0};  // by PatchCertificate
  long partial = 0;               // shared_corners with some fans clear
  long cleared = 0;               // pairs cleared (and checked)
  long conflicts = 0;             // pairs that conflict (none of them cleared)
};

PatchCounts check_patches(const Mesh& m, double eps) {
  PatchCounts c;
  for (auto v : m.vertices()) {
    Mesh::HalfedgeHandle h[FEAPREP_MAX_VALENCE];
    const int n = ring_halfedges(m, v, h, FEAPREP_MAX_VALENCE);
    if (n < 3 || m.is_boundary(v)) continue;
    // the faces around the ring vertices that stay (not around v)
    std::vector<TriRef> kept;
    std::vector<int> seen;
    for (int k = 0; k < n; ++k)
      for (auto f : m.vf_range(m.to_vertex_handle(h[k]))) {
        if (std::find(seen.begin(), seen.end(), f.idx()) != seen.end()) continue;
        seen.push_back(f.idx());
        TriRef t;
        int i = 0;
        bool around_v = false;
        for (auto x : m.fv_range(f)) {
          t.v[i] = x.idx();
          t.p[i++] = m.point(x);
          around_v |= x == v;
        }
        if (!around_v) kept.push_back(t);
      }
    for (int j = 0; j < n; ++j) {
      if (!collapse_topology_ok(m, h[j])) continue;
      std::vector<TriRef> fresh;
      const Mesh::VertexHandle d = m.to_vertex_handle(h[j]);
      for (int k = 0; k < n; ++k) {
        if (!fp_face_survives(n, 0, j, k)) continue;
        const Mesh::VertexHandle a = m.to_vertex_handle(h[k]), b = m.to_vertex_handle(h[(k + 1) % n]);
        fresh.push_back(T(d.idx(), a.idx(), b.idx(), m.point(d), m.point(a), m.point(b)));
      }
      int ring[FEAPREP_MAX_VALENCE], n_ring = 0;
      std::uint32_t fans = 0;
      const PatchCertificate cert = certify_ring_patch(m, fresh, v, ring, &n_ring, &fans);
      ++c.certified[static_cast<int>(cert)];
      if (cert == PatchCertificate::whole_patch) {
        EXPECT_EQ(fans, n_ring >= 32 ? ~0u : (1u << n_ring) - 1u);
      }
      if (fans != 0 && cert == PatchCertificate::shared_corners) ++c.partial;
      // a kept face with a corner at a ring vertex whose fan is clear
      auto on_clear_fan = [&](const TriRef& t) {
        for (int x = 0; x < 3; ++x)
          for (int k = 0; k < n_ring; ++k)
            if (t.v[x] == ring[k] && ((fans >> k) & 1)) return true;
        return false;
      };
      auto shares = [](const TriRef& a, const TriRef& b) {
        for (int x = 0; x < 3; ++x)
          for (int y = 0; y < 3; ++y)
            if (a.v[x] == b.v[y]) return true;
        return false;
      };
      // b is a new face too, or a kept one
      auto check = [&](const TriRef& a, const TriRef& b, bool b_new) {
        const bool cleared = cert == PatchCertificate::whole_patch ||
                             (cert == PatchCertificate::shared_corners && shares(a, b)) ||
                             (fans != 0 && (b_new || on_clear_fan(b)));
        const bool conflict = triangles_conflict(a, b, eps);
        c.conflicts += conflict;
        if (!cleared) return;
        ++c.cleared;
        EXPECT_FALSE(conflict) << "vertex " << v.idx() << " into " << d.idx() << ": faces (" << a.v[0] << " " << a.v[1]
                               << " " << a.v[2] << ") and (" << b.v[0] << " " << b.v[1] << " " << b.v[2]
                               << ") cleared, certificate " << static_cast<int>(cert);
      };
      for (size_t a = 0; a < fresh.size(); ++a) {
        for (size_t b = a + 1; b < fresh.size(); ++b) check(fresh[a], fresh[b], true);
        for (const TriRef& k : kept) check(fresh[a], k, false);
      }
    }
  }
  return c;
}

TEST(RingPatch, ClearedPairsNeverConflictOnFandisk) {
  GridCase g;
  const PatchCounts c = check_patches(g.s.mesh, 1e-9);
  EXPECT_GT(c.certified[static_cast<int>(PatchCertificate::whole_patch)], 1000);
  EXPECT_GT(c.certified[static_cast<int>(PatchCertificate::shared_corners)], 1000);
  EXPECT_GT(c.certified[static_cast<int>(PatchCertificate::none)], 100);
  EXPECT_GT(c.partial, 1000);
  EXPECT_GT(c.cleared, 100000);
}

TEST(RingPatch, ClearsNoConflictOnAShakenFandisk) {
  GridCase g;
  Mesh& m = g.s.mesh;
  std::mt19937 rng(17);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  std::vector<Vec3> moved(m.n_vertices());
  for (auto v : m.vertices()) {
    double edge = 0;
    int count = 0;
    for (auto u : m.vv_range(v)) edge += (m.point(u) - m.point(v)).norm(), ++count;
    moved[v.idx()] = m.point(v) + Vec3(unit(rng), unit(rng), unit(rng)) * (0.4 * edge / std::max(1, count));
  }
  for (auto v : m.vertices()) m.set_point(v, moved[v.idx()]);
  const PatchCounts c = check_patches(m, 1e-9);
  EXPECT_GT(c.conflicts, 1000);  // the shaking made collapses that fold
  EXPECT_GT(c.certified[static_cast<int>(PatchCertificate::whole_patch)], 100);
  EXPECT_GT(c.certified[static_cast<int>(PatchCertificate::shared_corners)], 100);
  EXPECT_GT(c.partial, 100);
  EXPECT_GT(c.cleared, 10000);
}

}  // namespace

// The same on fandisk folded by a smooth field (six plane waves of 5 mean edge lengths and an
// edge's amplitude): folds a few rings across, where a ring's patch may meet faces two rings
// away, rather than the shaking's at every vertex.
TEST(RingPatch, ClearsNoConflictOnAFoldedFandisk) {
  GridCase g;
  Mesh& m = g.s.mesh;
  double edge = 0;
  long count = 0;
  for (auto e : m.edges()) edge += m.calc_edge_length(e), ++count;
  edge /= std::max(1L, count);
  const double lambda = 5 * edge, amp = edge;
  std::mt19937 rng(23);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  struct Wave { Vec3 k, dir; double phase; };
  std::vector<Wave> waves;
  for (int w = 0; w < 6; ++w) {
    Vec3 k(unit(rng), unit(rng), unit(rng)), d(unit(rng), unit(rng), unit(rng));
    k *= 2 * M_PI / (lambda * k.norm());
    d /= d.norm();
    waves.push_back({k, d, M_PI * unit(rng)});
  }
  std::vector<Vec3> moved(m.n_vertices());
  for (auto v : m.vertices()) {
    Vec3 p = m.point(v), dp(0, 0, 0);
    for (const Wave& w : waves) dp += w.dir * (amp * std::sin((w.k | p) + w.phase));
    moved[v.idx()] = p + dp;
  }
  for (auto v : m.vertices()) m.set_point(v, moved[v.idx()]);
  const PatchCounts c = check_patches(m, 1e-9);
  EXPECT_GT(c.conflicts, 10000);  // the folds made collapses that fold
  for (const long n : c.certified) EXPECT_GT(n, 1000);
  EXPECT_GT(c.partial, 1000);
  EXPECT_GT(c.cleared, 100000);
}

}  // namespace feaprep
