// link_condition_test: collapse_topology_ok (simplify/criteria/link_condition.cpp) against
// OpenMesh's own is_collapse_ok and a plain statement of its extra rule, on every half-edge of
// a closed part, an open surface, and a mesh with collapses already made in it.
#include <gtest/gtest.h>

#include <unistd.h>

#include <filesystem>
#include <set>
#include <string>

#include "simplify/criteria/link_condition.h"
#include "simplify/mesh_io.h"
#include "simplify/validate.h"
#include "support/test_meshes.h"

namespace feaprep {
namespace {

// The rule collapse_topology_ok adds to OpenMesh's: no face that survives, (v, a, b) becoming
// (d, a, b), may land on the face across its edge (a, b), which would be (b, a, d).
bool folds_onto_a_neighbour(const Mesh& m, Mesh::HalfedgeHandle h) {
  const Mesh::VertexHandle v = m.from_vertex_handle(h), d = m.to_vertex_handle(h);
  for (auto he : m.voh_range(v)) {
    if (m.is_boundary(he)) continue;
    const auto link = m.next_halfedge_handle(he);
    const auto a = m.from_vertex_handle(link), b = m.to_vertex_handle(link);
    if (a == d || b == d) continue;
    const auto across = m.opposite_halfedge_handle(link);
    if (!m.is_boundary(across) && m.to_vertex_handle(m.next_halfedge_handle(across)) == d) return true;
  }
  return false;
}

// Every half-edge: allowed exactly when OpenMesh allows it and it folds nothing.
void expect_same_verdicts(Mesh* m, const std::string& what) {
  long allowed = 0, refused = 0;
  for (auto h : m->halfedges()) {
    if (m->status(h).deleted()) continue;
    const bool ours = collapse_topology_ok(*m, h);
    const bool openmesh = m->is_collapse_ok(h) && !folds_onto_a_neighbour(*m, h);
    EXPECT_EQ(ours, openmesh) << what << ": half-edge " << h.idx();
    (ours ? allowed : refused) += 1;
  }
  EXPECT_GT(allowed, 0) << what;
  EXPECT_GT(refused, 0) << what;
}

void load(const std::string& path, Surface* s) { build_surface(read_soup(path), s); }

TEST(LinkCondition, SameVerdictsAsOpenMeshOnAClosedPart) {
  Surface s;
  load(std::string(FEAPREP_SOURCE_DIR) + "/tests/data/parts/fandisk.obj", &s);
  expect_same_verdicts(&s.mesh, "fandisk");
}

TEST(LinkCondition, SameVerdictsAsOpenMeshOnAnOpenSurfaceAndAfterCollapses) {
  const std::string path = (std::filesystem::temp_directory_path() /
                            ("feaprep_link_square_" + std::to_string(::getpid()) + ".off")).string();
  test::bumpy_square(12, 0.1).write_off(path);
  Surface s;
  load(path, &s);
  std::filesystem::remove(path);
  Mesh& m = s.mesh;
  expect_same_verdicts(&m, "open square");
  // collapses all over it (boundary ones too), where valences and links get tight
  int collapsed = 0;
  for (auto h : m.halfedges()) {
    if (collapsed >= 60) break;
    if (h.idx() % 3 != 0 || m.status(h).deleted() || !collapse_topology_ok(m, h)) continue;
    m.collapse(h);
    ++collapsed;
  }
  ASSERT_EQ(collapsed, 60);
  expect_same_verdicts(&m, "open square after 60 collapses");
}

}  // namespace
}  // namespace feaprep
