// compact_state_test: compacting the working mesh between passes (compact_state.cpp) keeps
// every live element, in its order, with the half-edge structure as it was; and a
// simplification gives the same result whether it compacts at every pass or never.
#include <gtest/gtest.h>

#include <array>
#include <string>
#include <vector>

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
};

void load(const std::string& path, Loaded* out) {
  const TriangleSoup soup = read_soup(path);
  out->rep = validate_soup(soup, path);
  build_surface(soup, &out->s);
}

// Collapses `want` half-edges spread over the mesh with OpenMesh's own collapse (boundary ones
// too when the mesh is open), leaving deleted slots everywhere.
void punch_holes(Mesh* m, int want) {
  int collapsed = 0;
  for (int round = 0; round < 4 && collapsed < want; ++round)
    for (auto h : m->halfedges()) {
      if (collapsed >= want) break;
      if (h.idx() % 5 != round || m->status(h).deleted() || !m->is_collapse_ok(h)) continue;
      m->collapse(h);
      ++collapsed;
    }
  ASSERT_EQ(collapsed, want);
}

// Every live element of `before` against its new slot in `after`: the same properties, and
// every handle inside it the renamed handle of what it named before; the new slots in the old
// order, and nothing deleted left.
void expect_same_structure(const Surface& sb, const Surface& sa, const std::vector<int>& vmap,
                           const std::vector<int>& fmap) {
  const Mesh& b = sb.mesh;
  const Mesh& a = sa.mesh;
  int nv = 0, nf = 0;
  for (int i = 0; i < static_cast<int>(b.n_vertices()); ++i) {
    const Mesh::VertexHandle v(i);
    if (b.status(v).deleted()) {
      EXPECT_EQ(vmap[i], -1);
      continue;
    }
    ASSERT_EQ(vmap[i], nv++) << "vertex " << i;  // in order, no gaps
  }
  for (int i = 0; i < static_cast<int>(b.n_faces()); ++i) {
    if (b.status(Mesh::FaceHandle(i)).deleted()) {
      EXPECT_EQ(fmap[i], -1);
      continue;
    }
    ASSERT_EQ(fmap[i], nf++) << "face " << i;
  }
  ASSERT_EQ(static_cast<int>(a.n_vertices()), nv);
  ASSERT_EQ(static_cast<int>(a.n_faces()), nf);
  // half-edges: an edge's two in their order, so its live edges numbered in order give them
  std::vector<int> hmap(b.n_halfedges(), -1);
  int ne = 0;
  for (int e = 0; e < static_cast<int>(b.n_edges()); ++e)
    if (!b.status(Mesh::EdgeHandle(e)).deleted()) {
      hmap[2 * e] = 2 * ne;
      hmap[2 * e + 1] = 2 * ne + 1;
      ++ne;
    }
  ASSERT_EQ(static_cast<int>(a.n_edges()), ne);
  auto hv = [&](Mesh::HalfedgeHandle h) { return h.is_valid() ? hmap[h.idx()] : -2; };
  for (auto h : b.halfedges()) {  // live ones
    const Mesh::HalfedgeHandle g(hmap[h.idx()]);
    ASSERT_GE(g.idx(), 0) << "half-edge " << h.idx();
    EXPECT_EQ(a.next_halfedge_handle(g).idx(), hv(b.next_halfedge_handle(h))) << "half-edge " << h.idx();
    EXPECT_EQ(a.prev_halfedge_handle(g).idx(), hv(b.prev_halfedge_handle(h))) << "half-edge " << h.idx();
    EXPECT_EQ(a.to_vertex_handle(g).idx(), vmap[b.to_vertex_handle(h).idx()]) << "half-edge " << h.idx();
    const Mesh::FaceHandle f = b.face_handle(h);
    EXPECT_EQ(a.face_handle(g).idx(), f.is_valid() ? fmap[f.idx()] : -1) << "half-edge " << h.idx();
    EXPECT_FALSE(a.status(g).deleted());
  }
  for (auto v : b.vertices()) {
    const Mesh::VertexHandle w(vmap[v.idx()]);
    EXPECT_EQ(a.halfedge_handle(w).idx(), hv(b.halfedge_handle(v))) << "vertex " << v.idx();
    EXPECT_EQ(a.point(w), b.point(v));
    EXPECT_EQ(a.property(sa.original_vertex, w), b.property(sb.original_vertex, v));
    EXPECT_FALSE(a.status(w).deleted());
  }
  for (auto f : b.faces()) {
    const Mesh::FaceHandle g(fmap[f.idx()]);
    EXPECT_EQ(a.halfedge_handle(g).idx(), hv(b.halfedge_handle(f))) << "face " << f.idx();
    EXPECT_EQ(a.property(sa.original_face, g), b.property(sb.original_face, f));
    EXPECT_EQ(a.property(sa.region, g), b.property(sb.region, f));
    EXPECT_FALSE(a.status(g).deleted());
  }
}

void compact_and_check(const std::string& path, int holes) {
  Loaded l, copy;
  load(path, &l);
  load(path, &copy);
  Mesh& m = l.s.mesh;
  for (auto f : m.faces()) m.property(l.s.region, f) = f.idx() % 3;  // some regions to carry
  punch_holes(&m, holes);
  copy.s.mesh = m;  // the state before, to compare with
  std::vector<int> vmap, fmap;
  compact_in_order(&l.s, &vmap, &fmap);
  expect_same_structure(copy.s, l.s, vmap, fmap);
  // and the compacted mesh works: OpenMesh walks and collapses it
  for (auto v : l.s.mesh.vertices()) EXPECT_TRUE(l.s.mesh.is_manifold(v));
  int more = 0;
  for (auto h : l.s.mesh.halfedges())
    if (more < 100 && !l.s.mesh.status(h).deleted() && l.s.mesh.is_collapse_ok(h)) {
      l.s.mesh.collapse(h);
      ++more;
    }
  EXPECT_EQ(more, 100);
}

TEST(CompactInOrder, KeepsEveryLiveElementAndTheHalfEdgeStructureOnAClosedPart) {
  compact_and_check(part("tests/data/parts/fandisk.obj"), 3000);
}

TEST(CompactInOrder, KeepsBoundaryHalfEdgesOnAnOpenSurface) {
  test::ScratchDir d;
  test::bumpy_square(30, 0.1).write_off(d / "sq.off");
  compact_and_check(d / "sq.off", 600);
}

// A simplification compacting before every pass (compact_below = 1) against one that never
// does: the same surface, vertex for vertex and face for face, and the same summary.
struct Outcome {
  SimplifySummary sum;
  std::vector<std::array<double, 4>> vertices;  // point and original id
  std::vector<std::array<int, 5>> faces;        // corners, original face, region
};
Outcome simplify_with(const std::string& path, const SimplifyOptions& base, double compact_below, int threads,
                      const std::vector<std::string>& regions = {}) {
  Loaded l;
  load(path, &l);
  if (!regions.empty()) {
    std::vector<RegionSelector> sel;
    for (const auto& r : regions) sel.push_back(parse_region(r));
    tag_regions(&l.s, sel, l.rep.bbox_diagonal);
  }
  SimplifyOptions o = base;
  o.compact_below = compact_below;
  o.threads = threads;
  const std::vector<double> radii = resolve_radii(o, l.rep.vertices, l.rep.bbox_diagonal);
  auto backend = kernels::make_cpu_backend(o.threads);
  Outcome out;
  out.sum = simplify(&l.s, radii, o, backend.get());
  const Mesh& m = l.s.mesh;
  for (auto v : m.vertices())
    out.vertices.push_back({m.point(v)[0], m.point(v)[1], m.point(v)[2],
                            static_cast<double>(m.property(l.s.original_vertex, v))});
  for (auto f : m.faces()) {
    std::array<int, 5> r{};
    int k = 0;
    for (auto v : m.fv_range(f)) r[k++] = v.idx();
    r[3] = m.property(l.s.original_face, f);
    r[4] = m.property(l.s.region, f);
    out.faces.push_back(r);
  }
  return out;
}

void expect_same_outcome(const Outcome& a, const Outcome& b) {
  EXPECT_EQ(a.vertices, b.vertices);
  EXPECT_EQ(a.faces, b.faces);
  EXPECT_EQ(a.sum.passes, b.sum.passes);
  EXPECT_EQ(a.sum.half_edge_removals, b.sum.half_edge_removals);
  EXPECT_EQ(a.sum.general_removals, b.sum.general_removals);
  EXPECT_EQ(a.sum.rejected_kernel, b.sum.rejected_kernel);
  EXPECT_EQ(a.sum.rejected_topology, b.sum.rejected_topology);
  EXPECT_EQ(a.sum.rejected_intersection, b.sum.rejected_intersection);
  EXPECT_EQ(a.sum.volume_out, b.sum.volume_out);
  EXPECT_EQ(a.sum.max_zone_use, b.sum.max_zone_use);
}

void compare_compacting(const std::string& path, const SimplifyOptions& o, const std::vector<std::string>& regions = {}) {
  const Outcome never = simplify_with(path, o, 0.0, 2, regions);
  EXPECT_EQ(never.sum.compactions, 0);
  for (int threads : {1, 2}) {
    const Outcome always = simplify_with(path, o, 1.0, threads, regions);
    EXPECT_GE(always.sum.compactions, always.sum.passes - 2) << "threads " << threads;
    expect_same_outcome(never, always);
  }
}

TEST(CompactBetweenPasses, ChangesNothingOnFandisk) {
  SimplifyOptions o;
  o.volume_tol = 1;
  compare_compacting(part("tests/data/parts/fandisk.obj"), o);
}

// anc101 at the default volume tolerance: general removal (which makes new faces) after the
// half-edge passes stall
TEST(CompactBetweenPasses, ChangesNothingWithGeneralRemoval) {
  SimplifyOptions o;
  const Outcome never = simplify_with(part("tests/data/parts/anc101.off"), o, 0.0, 2);
  ASSERT_GT(never.sum.general_removals, 0);
  compare_compacting(part("tests/data/parts/anc101.off"), o);
}

TEST(CompactBetweenPasses, ChangesNothingWithRegions) {
  SimplifyOptions o;
  compare_compacting(part("examples/bracket/bracket_20k.stl"), o,
                     {"fixed=plane:0,0,0,1,0,0", "load=box:90,-1,7.9,99,61,8.1", "bolt=cylinder:4,15,55,1,0,0,4.6"});
}

TEST(CompactBetweenPasses, ChangesNothingOnAnOpenSurface) {
  test::ScratchDir d;
  test::bumpy_square(30, 0.1).write_off(d / "sq.off");
  SimplifyOptions o;
  o.zone = 0.01;
  o.volume_tol = 1;
  o.collapse_boundary = true;
  compare_compacting(d / "sq.off", o);
}

TEST(CompactBetweenPasses, TheShareIsChecked) {
  SimplifyOptions o;
  std::string why;
  o.compact_below = 1.5;
  EXPECT_FALSE(o.is_valid(&why));
  EXPECT_NE(why.find("compact_below"), std::string::npos);
  o.compact_below = -0.1;
  EXPECT_FALSE(o.is_valid(&why));
}

}  // namespace
}  // namespace feaprep
