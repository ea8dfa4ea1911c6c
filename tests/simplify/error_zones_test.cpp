// error_zones_test: the faces' lists of zones (simplify/error_zones.h) against the zones' own
// faces: made from them, moved ring by ring as a removal moves them, renamed with the mesh when
// it is compacted, and a lost zone caught by the check that simplify() runs at its end.
#include <gtest/gtest.h>

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <set>
#include <vector>

#include "simplify/mesh_io.h"
#include "simplify/pass.h"
#include "simplify/validate.h"
#include "support/test_meshes.h"

namespace feaprep {
namespace {

void load_box(Surface* s) {
  // a name of this process's own: CTest runs the tests of this file side by side
  const std::string path = (std::filesystem::temp_directory_path() /
                            ("feaprep_zones_box_" + std::to_string(::getpid()) + ".off")).string();
  test::wavy_box(10, 8, 6, 10, [](double x, double y) { return 0.05 * std::sin(3 * x) * std::cos(2 * y); })
      .write_off(path);
  build_surface(read_soup(path), s);
  std::filesystem::remove(path);
}

std::vector<int> zones_on(const ErrorZones& zones, int f) {
  std::vector<int> out;
  zones.for_each_on(f, [&](int z) { out.push_back(z); });
  return out;
}

// Every zone of the mesh's vertices with idx % every == 0 active on a face of its vertex.
void activate_some(const Mesh& m, int every, ErrorZones* zones) {
  for (auto v : m.vertices())
    if (v.idx() % every == 0 && !m.status(v).deleted())
      zones->face[v.idx()] = m.face_handle(m.halfedge_handle(v)).idx();
  zones->index_faces(static_cast<long>(m.n_faces()));
}

// The box and its zones, those of every `every`-th vertex active.
void box_with_zones(int every, Surface* s, ErrorZones* zones) {
  load_box(s);
  zones->init(*s, std::vector<double>(s->mesh.n_vertices(), 0.2), 1);
  activate_some(s->mesh, every, zones);
}

TEST(ErrorZones, ListsMadeFromTheZonesFacesHoldEachZoneOnceInIncreasingOrder) {
  Surface s;
  load_box(&s);
  const Mesh& m = s.mesh;
  ErrorZones zones;
  zones.init(s, std::vector<double>(m.n_vertices(), 0.2), 1);
  EXPECT_TRUE(zones.lists_match_faces());  // nothing active, nothing listed
  activate_some(m, 3, &zones);
  EXPECT_TRUE(zones.lists_match_faces());
  long listed = 0, active = 0;
  for (int f = 0; f < static_cast<int>(m.n_faces()); ++f) {
    const std::vector<int> on = zones_on(zones, f);
    EXPECT_TRUE(std::is_sorted(on.begin(), on.end())) << "face " << f;
    EXPECT_EQ(static_cast<int>(on.size()), zones.zones_on(f));
    for (int z : on) EXPECT_EQ(zones.face[z], f);
    listed += static_cast<long>(on.size());
  }
  for (int f : zones.face) active += f >= 0;
  EXPECT_GT(active, 100);
  EXPECT_EQ(listed, active);
}

TEST(ErrorZones, ARingMoveTakesTheClearedFacesZonesWhereverTheyAreSent) {
  Surface s;
  ErrorZones zones;
  box_with_zones(2, &s, &zones);
  // two faces with zones, and a third one beyond them
  std::vector<int> with;
  for (int f = 0; f < static_cast<int>(s.mesh.n_faces()) && with.size() < 2; ++f)
    if (zones.zones_on(f) > 0) with.push_back(f);
  ASSERT_EQ(with.size(), 2u);
  const int third = with[1] + 1;
  // their zones and an inactive one, sent round the three faces in turn
  std::vector<int> ids = zones_on(zones, with[0]), more = zones_on(zones, with[1]);
  ids.insert(ids.end(), more.begin(), more.end());
  int inactive = 0;
  while (zones.face[inactive] >= 0) ++inactive;
  ids.push_back(inactive);
  const int targets[3] = {third, with[0], with[1]};
  std::vector<int> to(ids.size());
  for (size_t i = 0; i < ids.size(); ++i) to[i] = targets[i % 3];
  const int had_third = zones.zones_on(third);
  zones.move_ring(with.data(), 2, ids.data(), to.data(), static_cast<int>(ids.size()));
  EXPECT_TRUE(zones.lists_match_faces());
  for (size_t i = 0; i < ids.size(); ++i) {
    EXPECT_EQ(zones.face[ids[i]], to[i]);
    const std::vector<int> on = zones_on(zones, to[i]);
    EXPECT_EQ(std::count(on.begin(), on.end(), ids[i]), 1) << "zone " << ids[i];
  }
  long sent[3] = {0, 0, 0};
  for (size_t i = 0; i < ids.size(); ++i) ++sent[i % 3];
  EXPECT_EQ(zones.zones_on(third), had_third + sent[0]);
  EXPECT_EQ(zones.zones_on(with[0]), sent[1]);
  EXPECT_EQ(zones.zones_on(with[1]), sent[2]);
  // a face beyond the lists' end (as general removal makes them) grows them
  const int beyond = static_cast<int>(zones.first.size()) + 10;
  const int one = ids[0];
  const int from_face = zones.face[one];
  std::vector<int> rest = zones_on(zones, from_face);
  std::vector<int> rest_to(rest.size(), from_face);
  for (size_t i = 0; i < rest.size(); ++i)
    if (rest[i] == one) rest_to[i] = beyond;
  zones.move_ring(&from_face, 1, rest.data(), rest_to.data(), static_cast<int>(rest.size()));
  EXPECT_TRUE(zones.lists_match_faces());
  EXPECT_EQ(zones_on(zones, beyond), std::vector<int>{one});
}

TEST(ErrorZones, TheCheckFindsAZoneLeftOffOrListedTwice) {
  Surface s;
  ErrorZones zones;
  box_with_zones(2, &s, &zones);
  int f = 0;
  while (zones.zones_on(f) < 2) ++f;
  const std::vector<int> on = zones_on(zones, f);
  {
    // a removal that forgets one zone of a face it clears: that zone is listed nowhere
    ErrorZones lost = zones;
    std::vector<int> ids(on.begin() + 1, on.end()), to(ids.size(), f);
    lost.move_ring(&f, 1, ids.data(), to.data(), static_cast<int>(ids.size()));
    EXPECT_FALSE(lost.lists_match_faces());
  }
  {
    // a zone moved without clearing the face it was on: still in that face's list
    ErrorZones twice = zones;
    int other = f + 1;
    while (twice.zones_on(other) > 0) ++other;
    const int z = on[0];
    twice.move_ring(nullptr, 0, &z, &other, 1);
    EXPECT_FALSE(twice.lists_match_faces());
  }
}

TEST(ErrorZones, CompactingThePassStateKeepsEveryZoneOnItsFaceAndInItsList) {
  Surface s;
  load_box(&s);
  Mesh& m = s.mesh;
  // deleted slots all over the mesh
  int collapsed = 0;
  for (auto h : m.halfedges()) {
    if (collapsed >= 60) break;
    if (h.idx() % 7 != 0 || m.status(h).deleted() || !m.is_collapse_ok(h)) continue;
    m.collapse(h);
    ++collapsed;
  }
  ASSERT_EQ(collapsed, 60);
  ErrorZones zones;
  zones.init(s, std::vector<double>(m.n_vertices(), 0.2), 1);
  activate_some(m, 2, &zones);
  // each active zone's face by its corners' original vertices (they survive the renaming)
  auto corners = [&](int f) {
    std::set<long> c;
    for (auto v : m.fv_range(Mesh::FaceHandle(f))) c.insert(m.property(s.original_vertex, v));
    return c;
  };
  std::vector<std::set<long>> before(zones.face.size());
  long active = 0;
  for (size_t z = 0; z < zones.face.size(); ++z)
    if (zones.face[z] >= 0) {
      before[z] = corners(zones.face[z]);
      ++active;
    }
  ASSERT_GT(active, 50);
  PassState st;
  st.s = &s;
  st.zones = &zones;
  st.threads = 2;
  st.stuck.assign(m.n_vertices(), 0);
  st.dirty.assign(m.n_vertices(), 1);
  st.survey.curvature.assign(m.n_vertices(), 0.0);
  st.survey.allowed.assign(m.n_vertices(), 0u);
  const size_t faces_before = m.n_faces();
  compact_pass_state(&st);
  ASSERT_LT(m.n_faces(), faces_before);
  EXPECT_TRUE(zones.lists_match_faces());
  EXPECT_EQ(zones.first.size(), m.n_faces());
  for (size_t z = 0; z < zones.face.size(); ++z) {
    if (zones.face[z] < 0) continue;
    EXPECT_EQ(corners(zones.face[z]), before[z]) << "zone " << z;
  }
}

}  // namespace
}  // namespace feaprep
