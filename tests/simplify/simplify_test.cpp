// simplify_test: the driver's options and the guarantees that need the library's own view
// (regions, open boundaries, stopping rules). The CGAL-checked invariants on whole parts are in
// invariants_test.cpp.
#include <gtest/gtest.h>

#include <filesystem>
#include <algorithm>
#include <array>
#include <map>
#include <set>

#include "common/error.h"
#include "simplify/mesh_io.h"
#include "simplify/regions.h"
#include "simplify/simplify.h"
#include "simplify/validate.h"
#include "support/run.h"
#include "support/test_meshes.h"

namespace feaprep {
namespace {

std::string part(const std::string& rel) { return std::string(FEAPREP_SOURCE_DIR) + "/" + rel; }

struct Loaded {
  Surface s;
  ValidationReport rep;
  std::vector<double> radii;
};

void load(const std::string& path, const SimplifyOptions& o, Loaded* out) {
  const TriangleSoup soup = read_soup(path);
  out->rep = validate_soup(soup, path);
  build_surface(soup, &out->s);
  out->radii = resolve_radii(o, out->rep.vertices, out->rep.bbox_diagonal);
}

SimplifySummary run_simplify(Loaded* l, const SimplifyOptions& o) {
  auto backend = kernels::make_cpu_backend(o.threads);
  return simplify(&l->s, l->radii, o, backend.get());
}

// Original ids of the vertices on the boundary of each region (faces of r and not-r around it).
std::map<int, std::set<int>> region_boundary(const Surface& s) {
  std::map<int, std::set<int>> out;
  for (auto v : s.mesh.vertices()) {
    std::set<int> regions;
    for (auto f : s.mesh.vf_range(v)) regions.insert(s.mesh.property(s.region, f));
    if (regions.size() > 1)
      for (int r : regions) out[r].insert(s.mesh.property(s.original_vertex, v));
  }
  return out;
}

// Area of each region's faces.
std::map<int, double> region_area(const Surface& s) {
  std::map<int, double> out;
  for (auto f : s.mesh.faces()) {
    OpenMesh::Vec3d p[3];
    int k = 0;
    for (auto v : s.mesh.fv_range(f)) p[k++] = s.mesh.point(v);
    out[s.mesh.property(s.region, f)] += 0.5 * ((p[1] - p[0]) % (p[2] - p[0])).norm();
  }
  return out;
}

// Original ids of the vertices touching each region.
std::map<int, std::set<int>> region_vertices(const Surface& s) {
  std::map<int, std::set<int>> out;
  for (auto f : s.mesh.faces())
    for (auto v : s.mesh.fv_range(f)) out[s.mesh.property(s.region, f)].insert(s.mesh.property(s.original_vertex, v));
  return out;
}

TEST(Simplify, ATetrahedronCannotBeSimplified) {
  test::ScratchDir d;
  test::SoupText t;
  t.v = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  t.f = {{0, 2, 1}, {0, 1, 3}, {0, 3, 2}, {1, 2, 3}};
  t.write_off(d / "t.off");
  SimplifyOptions o;
  o.zone = 10;  // zones far larger than the part
  o.zone_relative = false;
  o.volume_tol = 1;
  Loaded l;
  load(d / "t.off", o, &l);
  const SimplifySummary s = run_simplify(&l, o);
  EXPECT_EQ(s.faces_out, 4);
  EXPECT_EQ(s.termination, Termination::NothingRemovable);
}

// Regions on every part that has natural ones (shared/data/README.md suggests the boundary
// conditions): they must all survive, their boundaries made of original boundary vertices,
// their faces of vertices that were in the region.
struct RegionCase {
  std::string name, path;
  std::vector<std::string> regions;
};
void PrintTo(const RegionCase& c, std::ostream* os) { *os << c.name; }

class RegionsSurvive : public ::testing::TestWithParam<RegionCase> {};

TEST_P(RegionsSurvive, OnPart) {
  const RegionCase& rc = GetParam();
  if (!std::filesystem::exists(rc.path)) GTEST_SKIP() << rc.path << " is not here";
  SimplifyOptions o;
  Loaded l;
  load(rc.path, o, &l);
  std::vector<RegionSelector> sel;
  for (const auto& r : rc.regions) sel.push_back(parse_region(r));
  const std::vector<long> counts = tag_regions(&l.s, sel, l.rep.bbox_diagonal);
  for (size_t r = 1; r < counts.size(); ++r) EXPECT_GT(counts[r], 0);
  const auto boundary_in = region_boundary(l.s);
  const auto vertices_in = region_vertices(l.s);
  const auto area_in = region_area(l.s);
  const SimplifySummary sum = run_simplify(&l, o);
  const auto area_out = region_area(l.s);
  EXPECT_LT(sum.faces_out, sum.faces_in / 5);
  const auto boundary_out = region_boundary(l.s);
  const auto vertices_out = region_vertices(l.s);
  for (int r = 1; r <= static_cast<int>(sel.size()); ++r) {
    ASSERT_TRUE(vertices_out.count(r)) << "region " << l.s.region_names[r] << " vanished";
    if (boundary_out.count(r)) {
      for (int v : boundary_out.at(r)) {
        EXPECT_TRUE(boundary_in.at(r).count(v)) << "region " << r << " vertex " << v;
      }
    }
    for (int v : vertices_out.at(r)) EXPECT_TRUE(vertices_in.at(r).count(v)) << "region " << r << " vertex " << v;
    // a flat region keeps its outline, so its area: collapses along it happen only where it
    // runs straight (a cut corner would change the load or support put on it)
    const std::string& spec = rc.regions[r - 1];
    if (spec.find("=plane:") != std::string::npos || spec.find("=box:") != std::string::npos) {
      EXPECT_NEAR(area_out.at(r), area_in.at(r), 1e-6 * area_in.at(r)) << "region " << l.s.region_names[r];
    }
  }
}

std::string shared_part(const std::string& name) { return std::string(FEAPREP_SHARED_DATA) + "/" + name; }

INSTANTIATE_TEST_SUITE_P(
    Parts, RegionsSurvive,
    ::testing::Values(
        // the wall's back face, the load strip on the arm, one bolt hole
        RegionCase{"bracket_20k", part("examples/bracket/bracket_20k.stl"),
                   {"fixed=plane:0,0,0,1,0,0", "load=box:90,-1,7.9,99,61,8.1", "bolt=cylinder:4,15,55,1,0,0,4.6"}},
        RegionCase{"fandisk", part("tests/data/parts/fandisk.obj"),
                   {"fixed=plane:0,0,0,0,0,1", "load=plane:4.8279,0,0,1,0,0,0.001"}},
        RegionCase{"shared_bracket_200k", shared_part("bracket_200k.stl"),
                   {"fixed=plane:0,0,0,1,0,0", "load=box:90,-1,7.9,99,61,8.1"}},
        RegionCase{"shared_flange_20k", shared_part("flange_20k.stl"),
                   {"fixed=plane:0,0,0,0,0,1", "load=plane:0,0,45,0,0,1"}},
        RegionCase{"shared_plate_20k", shared_part("plate_20k.stl"),
                   {"fixed=plane:-100,0,0,1,0,0", "load=plane:100,0,0,1,0,0"}}),
    [](const auto& info) { return info.param.name; });

TEST(Simplify, RegionSelectorsAreChecked) {
  EXPECT_THROW(parse_region("x=plane:0,0,0"), Error);
  EXPECT_THROW(parse_region("x=blob:1,2,3"), Error);
  EXPECT_THROW(parse_region("noequals"), Error);
  EXPECT_THROW(parse_region("x=sphere:0,0,0,-1"), Error);
  SimplifyOptions o;
  Loaded l;
  load(part("tests/data/parts/fandisk.obj"), o, &l);
  // a sphere far away from the part selects nothing: an error naming the region
  try {
    tag_regions(&l.s, {parse_region("nowhere=sphere:100,100,100,1")}, l.rep.bbox_diagonal);
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("nowhere"), std::string::npos);
  }
}

// Open surface: a bumpy square. Without --collapse-boundary every boundary vertex stays;
// with it, boundary vertices go, but only along the boundary (what is left lies on the
// square's outline, corners included).
TEST(Simplify, OpenBoundaryStaysOrMovesAlongItself) {
  test::ScratchDir d;
  test::bumpy_square(30, 0.1).write_off(d / "sq.off");
  SimplifyOptions o;
  o.zone = 0.01;
  o.volume_tol = 1;
  auto boundary = [](const Surface& s) {
    std::set<std::pair<double, double>> b;
    for (auto v : s.mesh.vertices())
      if (s.mesh.is_boundary(v)) b.insert({s.mesh.point(v)[0], s.mesh.point(v)[1]});
    return b;
  };
  Loaded keep;
  load(d / "sq.off", o, &keep);
  const auto b_in = boundary(keep.s);
  EXPECT_EQ(b_in.size(), 120u);
  const SimplifySummary s1 = run_simplify(&keep, o);
  EXPECT_LT(s1.faces_out, s1.faces_in);
  EXPECT_EQ(boundary(keep.s), b_in);
  EXPECT_LE(s1.max_zone_use, 1.0);

  o.collapse_boundary = true;
  Loaded go;
  load(d / "sq.off", o, &go);
  const SimplifySummary s2 = run_simplify(&go, o);
  const auto b_out = boundary(go.s);
  EXPECT_LT(b_out.size(), b_in.size());
  for (const auto& p : b_out) EXPECT_TRUE(b_in.count(p));
  for (const auto& corner : std::vector<std::pair<double, double>>{{0, 0}, {1, 0}, {0, 1}, {1, 1}})
    EXPECT_TRUE(b_out.count(corner));
  EXPECT_LT(s2.faces_out, s1.faces_out);
  EXPECT_LE(s2.max_zone_use, 1.0);
}

TEST(Simplify, TargetFacesAndPassLimitStopEarly) {
  SimplifyOptions o;
  o.volume_tol = 1;
  o.target_faces = 3000;
  Loaded a;
  load(part("tests/data/parts/fandisk.obj"), o, &a);
  const SimplifySummary s = run_simplify(&a, o);
  EXPECT_EQ(s.termination, Termination::TargetReached);
  EXPECT_LE(s.faces_out, 3000);
  EXPECT_GT(s.faces_out, 2900);

  o.target_faces = 0;
  o.max_passes = 2;
  Loaded b;
  load(part("tests/data/parts/fandisk.obj"), o, &b);
  const SimplifySummary t = run_simplify(&b, o);
  EXPECT_EQ(t.termination, Termination::PassLimit);
  EXPECT_EQ(t.passes, 2);
}

// anc101 (a machined part) at the default 0.1% volume tolerance: half-edge collapse stalls
// early there, and general removal takes it further.
TEST(Simplify, GeneralRemovalRemovesMore) {
  SimplifyOptions o;
  Loaded with, without;
  load(part("tests/data/parts/anc101.off"), o, &with);
  const SimplifySummary a = run_simplify(&with, o);
  o.general_removal = false;
  load(part("tests/data/parts/anc101.off"), o, &without);
  const SimplifySummary b = run_simplify(&without, o);
  EXPECT_GT(a.general_removals, 0);
  EXPECT_EQ(b.general_removals, 0);
  EXPECT_LT(a.faces_out, b.faces_out);
  EXPECT_LE(a.max_zone_use, 1.0);
}

TEST(Simplify, VolumeBudgetHolds) {
  SimplifyOptions o;
  o.volume_tol = 1e-5;
  Loaded l;
  load(part("examples/bracket/bracket_20k.stl"), o, &l);
  const SimplifySummary s = run_simplify(&l, o);
  EXPECT_LE(std::fabs(s.volume_change), s.volume_budget);
  EXPECT_NEAR(s.volume_budget, 1e-5 * l.rep.enclosed_volume, 1e-9 * l.rep.enclosed_volume);
  EXPECT_GT(s.rejected_volume, 0);
}

TEST(Simplify, InvalidOptionsNameTheField) {
  std::string why;
  SimplifyOptions o;
  o.zone = -1;
  EXPECT_FALSE(o.is_valid(&why));
  EXPECT_NE(why.find("zone"), std::string::npos);
  o = SimplifyOptions{};
  o.max_flip_angle_deg = 190;
  EXPECT_FALSE(o.is_valid(&why));
  EXPECT_NE(why.find("max_flip_angle_deg"), std::string::npos);
  o = SimplifyOptions{};
  o.radii = {1, 2};
  EXPECT_THROW(resolve_radii(o, 3, 1.0), Error);
  o.radii = {1, -2, 3};
  EXPECT_THROW(resolve_radii(o, 3, 1.0), Error);
}

// The parts side by side (simplify/parts.cpp): on fandisk (12,946 faces) the two halves run
// first and the whole surface after; the mesh is the same on 1 and 2 threads, every zone holds,
// the counts add up (each removal takes one vertex and two faces of a closed surface), and
// --parts 1 (no parts) is a run of its own, within the same guarantees.
TEST(Simplify, PartsSideBySideThenTheWhole) {
  SimplifyOptions o;
  o.volume_tol = 1.0;
  std::vector<std::vector<std::array<int, 3>>> meshes;
  for (int threads : {1, 2}) {
    o.threads = threads;
    Loaded l;
    load(part("tests/data/parts/fandisk.obj"), o, &l);
    const SimplifySummary s = run_simplify(&l, o);
    EXPECT_EQ(s.parts, 2);
    EXPECT_GT(s.passes_in_parts, 2);
    EXPECT_GT(s.passes, 0);  // the vertices near the cut are left to the whole surface
    EXPECT_LE(s.max_zone_use, 1.0);
    EXPECT_LE(s.faces_out, 120);
    EXPECT_EQ(s.half_edge_removals + s.general_removals, s.vertices_in - s.vertices_out);
    EXPECT_EQ(s.faces_in - s.faces_out, 2 * (s.vertices_in - s.vertices_out));
    long in_parts = 0;
    for (const PassRecord& p : s.pass_log) in_parts += p.part >= 0;
    EXPECT_EQ(in_parts, s.passes_in_parts);
    EXPECT_EQ(static_cast<long>(s.pass_log.size()), s.passes_in_parts + s.passes);
    std::vector<std::array<int, 3>> faces;
    for (auto f : l.s.mesh.faces()) {
      std::array<int, 3> t;
      int k = 0;
      for (auto v : l.s.mesh.fv_range(f)) t[k++] = l.s.mesh.property(l.s.original_vertex, v);
      faces.push_back(t);
    }
    meshes.push_back(faces);
  }
  EXPECT_EQ(meshes[0], meshes[1]) << "the parts' result depends on the thread count";

  o.parts = 1;
  Loaded whole;
  load(part("tests/data/parts/fandisk.obj"), o, &whole);
  const SimplifySummary w = run_simplify(&whole, o);
  EXPECT_EQ(w.parts, 0);
  EXPECT_EQ(w.passes_in_parts, 0);
  EXPECT_LE(w.max_zone_use, 1.0);

  // outside the sizes, or with a pass limit or a target, the surface is simplified as a whole
  o.parts = 2;
  o.parts_max_faces = 10000;
  Loaded big;
  load(part("tests/data/parts/fandisk.obj"), o, &big);
  EXPECT_EQ(run_simplify(&big, o).parts, 0);
  o.parts_max_faces = SimplifyOptions{}.parts_max_faces;
  o.max_passes = 3;
  Loaded limited;
  load(part("tests/data/parts/fandisk.obj"), o, &limited);
  EXPECT_EQ(run_simplify(&limited, o).parts, 0);

  std::string why;
  o = SimplifyOptions{};
  o.parts = 0;
  EXPECT_FALSE(o.is_valid(&why));
  EXPECT_NE(why.find("parts"), std::string::npos);
  o = SimplifyOptions{};
  o.parts_min_faces = 10;
  o.parts_max_faces = 5;
  EXPECT_FALSE(o.is_valid(&why));
  EXPECT_NE(why.find("parts_max_faces"), std::string::npos);
}

// collapse_halfedge against OpenMesh's Mesh::collapse: the same collapses on two copies leave
// every connectivity array and status flag the same, on a closed part and on an open one
// (boundary vertices and boundary half-edges collapsed too).
void expect_same_connectivity(const Mesh& a, const Mesh& b) {
  ASSERT_EQ(a.n_halfedges(), b.n_halfedges());
  for (auto h : a.all_halfedges()) {
    const Mesh::HalfedgeHandle g(h.idx());
    ASSERT_EQ(a.next_halfedge_handle(h), b.next_halfedge_handle(g)) << "half-edge " << h.idx();
    ASSERT_EQ(a.prev_halfedge_handle(h), b.prev_halfedge_handle(g)) << "half-edge " << h.idx();
    ASSERT_EQ(a.to_vertex_handle(h), b.to_vertex_handle(g)) << "half-edge " << h.idx();
    ASSERT_EQ(a.face_handle(h), b.face_handle(g)) << "half-edge " << h.idx();
    ASSERT_EQ(a.status(h).deleted(), b.status(g).deleted()) << "half-edge " << h.idx();
  }
  for (auto e : a.all_edges()) ASSERT_EQ(a.status(e).deleted(), b.status(Mesh::EdgeHandle(e.idx())).deleted());
  for (auto v : a.all_vertices()) {
    const Mesh::VertexHandle w(v.idx());
    ASSERT_EQ(a.halfedge_handle(v), b.halfedge_handle(w)) << "vertex " << v.idx();
    ASSERT_EQ(a.status(v).deleted(), b.status(w).deleted()) << "vertex " << v.idx();
  }
  for (auto f : a.all_faces()) {
    const Mesh::FaceHandle g(f.idx());
    ASSERT_EQ(a.halfedge_handle(f), b.halfedge_handle(g)) << "face " << f.idx();
    ASSERT_EQ(a.status(f).deleted(), b.status(g).deleted()) << "face " << f.idx();
  }
}

void collapse_both_ways(const std::string& path, bool boundary_too, int want) {
  SimplifyOptions o;
  Loaded ours, theirs;
  load(path, o, &ours);
  load(path, o, &theirs);
  Mesh& a = ours.s.mesh;
  Mesh& b = theirs.s.mesh;
  int collapsed = 0, on_boundary = 0;
  for (int round = 0; round < 4; ++round)
    for (auto h : b.halfedges()) {
      if (collapsed >= want) break;
      if (h.idx() % 5 != round || b.status(h).deleted() || !b.is_collapse_ok(h)) continue;
      const bool at_boundary = b.is_boundary(b.from_vertex_handle(h));
      if (at_boundary && !boundary_too) continue;
      on_boundary += at_boundary;
      b.collapse(h);
      collapse_halfedge(a, Mesh::HalfedgeHandle(h.idx()), !boundary_too);  // fandisk is closed
      ++collapsed;
    }
  ASSERT_EQ(collapsed, want);
  if (boundary_too) {
    EXPECT_GT(on_boundary, 10);
  }
  expect_same_connectivity(a, b);
}

TEST(CollapseHalfedge, MatchesOpenMeshOnAClosedPart) {
  collapse_both_ways(part("tests/data/parts/fandisk.obj"), false, 3000);
}

TEST(CollapseHalfedge, MatchesOpenMeshOnAnOpenSurface) {
  test::ScratchDir d;
  test::bumpy_square(30, 0.1).write_off(d / "sq.off");
  collapse_both_ways(d / "sq.off", true, 600);
}

// compact_surface against OpenMesh's garbage_collection on a surface with holes in its arrays:
// the same faces (by original vertex ids) with the same original face and region, and the
// survivors in their old order.
TEST(Simplify, CompactSurfaceKeepsTheLiveElementsAndTheirProperties) {
  SimplifyOptions o;
  Loaded l;
  load(part("tests/data/parts/fandisk.obj"), o, &l);
  Mesh& m = l.s.mesh;
  for (auto f : m.faces()) m.property(l.s.region, f) = f.idx() % 3;  // some regions to carry
  int collapsed = 0;
  for (auto h : m.halfedges()) {
    if (collapsed >= 500) break;
    if (h.idx() % 7 == 0 && !m.status(h).deleted() && m.is_collapse_ok(h)) {
      m.collapse(h);
      ++collapsed;
    }
  }
  ASSERT_EQ(collapsed, 500);
  Surface gc;  // the reference: a full copy, garbage-collected by OpenMesh
  gc.mesh = m;
  gc.region_names = l.s.region_names;
  gc.mesh.garbage_collection();
  std::vector<int> live_before;
  for (auto v : m.vertices()) live_before.push_back(m.property(l.s.original_vertex, v));

  compact_surface(&l.s);
  const Mesh& c = l.s.mesh;
  ASSERT_EQ(c.n_vertices(), gc.mesh.n_vertices());
  ASSERT_EQ(c.n_faces(), gc.mesh.n_faces());
  EXPECT_EQ(c.n_edges(), gc.mesh.n_edges());
  std::vector<int> live_after;
  for (auto v : c.vertices()) {
    EXPECT_FALSE(c.status(v).deleted());
    live_after.push_back(c.property(l.s.original_vertex, v));
  }
  EXPECT_EQ(live_after, live_before);  // order kept
  auto faces = [](const Surface& s) {
    std::map<std::array<int, 3>, std::pair<int, int>> out;
    for (auto f : s.mesh.faces()) {
      std::array<int, 3> id;
      int k = 0;
      for (auto v : s.mesh.fv_range(f)) id[k++] = s.mesh.property(s.original_vertex, v);
      std::rotate(id.begin(), std::min_element(id.begin(), id.end()), id.end());  // orientation kept
      out[id] = {s.mesh.property(s.original_face, f), s.mesh.property(s.region, f)};
    }
    return out;
  };
  EXPECT_EQ(faces(l.s), faces(gc));
  // and the compacted mesh is a working one: a closed manifold with consistent orientation
  for (auto e : c.edges()) EXPECT_FALSE(c.is_boundary(e));
  for (auto v : c.vertices()) EXPECT_TRUE(c.is_manifold(v));
}

}  // namespace
}  // namespace feaprep
