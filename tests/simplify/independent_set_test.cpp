// independent_set_test: the greedy independent set of a pass (simplify/independent_set.cpp),
// on a surface large enough that it is built as two halves side by side. Checked against a
// plain serial greedy visit written here.
#include <gtest/gtest.h>

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <numeric>

#include "simplify/mesh_io.h"
#include "simplify/pass.h"
#include "simplify/validate.h"
#include "support/test_meshes.h"

namespace feaprep {
namespace {

// A box of 6 x 70 x 70 quads: 29,402 vertices, more than the split threshold (20,000).
void box_surface(Surface* s) {
  // a name of this process's own: CTest runs the tests of this file side by side
  const std::string path = (std::filesystem::temp_directory_path() /
                            ("feaprep_independent_set_box_" + std::to_string(::getpid()) + ".off")).string();
  test::wavy_box(10, 10, 10, 70, [](double, double) { return 0.0; }).write_off(path);
  build_surface(read_soup(path), s);
  std::filesystem::remove(path);
}

// Curvatures like a part's: most exactly 0, the rest spread, some equal (ties go by index).
std::vector<double> curvatures(const Mesh& m) {
  std::vector<double> c(m.n_vertices());
  unsigned state = 2024u;
  for (auto& x : c) {
    state = state * 1664525u + 1013904223u;
    const unsigned r = state >> 16;
    x = r % 3 == 0 ? 0.0 : (r % 7) * 0.125;
  }
  return c;
}

bool earlier(const std::vector<double>& c, int a, int b) { return c[a] != c[b] ? c[a] < c[b] : a < b; }

TEST(IndependentSet, HalvesGiveAnIndependentFlattestFirstSetCloseToTheSerialOne) {
  Surface s;
  box_surface(&s);
  const Mesh& m = s.mesh;
  ASSERT_GT(m.n_vertices(), 20000u);
  const std::vector<double> curv = curvatures(m);
  std::vector<int> eligible;
  for (auto v : m.vertices())
    if (v.idx() % 11 != 5) eligible.push_back(v.idx());  // some are locked
  std::vector<std::uint8_t> blocked;
  const std::vector<int> one = greedy_independent_set(m, curv, eligible, &blocked, 1);
  const std::vector<int> two = greedy_independent_set(m, curv, eligible, &blocked, 2);
  EXPECT_EQ(one, two);  // the split does not depend on the thread count
  EXPECT_TRUE(std::all_of(blocked.begin(), blocked.end(), [](std::uint8_t b) { return b == 0; }));

  // independent, eligible, and in the flattest-first order
  std::vector<char> taken(m.n_vertices(), 0), ok(m.n_vertices(), 0);
  for (int i : eligible) ok[i] = 1;
  for (int i : two) taken[i] = 1;
  for (size_t k = 0; k < two.size(); ++k) {
    ASSERT_TRUE(ok[two[k]]) << two[k];
    if (k > 0) {
      ASSERT_TRUE(earlier(curv, two[k - 1], two[k])) << k;
    }
    for (auto u : m.vv_range(Mesh::VertexHandle(two[k]))) ASSERT_FALSE(taken[u.idx()]) << two[k] << " " << u.idx();
  }

  // the serial greedy visit, for the size
  std::vector<int> order = eligible;
  std::sort(order.begin(), order.end(), [&](int a, int b) { return earlier(curv, a, b); });
  std::vector<char> mark(m.n_vertices(), 0);
  size_t serial = 0;
  for (int i : order) {
    if (mark[i]) continue;
    ++serial;
    mark[i] = 1;
    for (auto u : m.vv_range(Mesh::VertexHandle(i))) mark[u.idx()] = 1;
  }
  std::printf("independent set: %zu vertices (serial visit %zu) of %zu eligible\n", two.size(), serial,
              eligible.size());
  EXPECT_GE(two.size(), serial * 99 / 100);
  EXPECT_LE(two.size(), serial * 101 / 100);
}

// Below the split, the set is exactly the serial greedy visit's, in its order: the vertices
// (eligible in index order, as the passes list them) sorted flattest first by a radix sort on
// the curvatures' bits, ties by index, and taken unless a neighbour was. Curvatures over many
// magnitudes, with ties and zeros; then some below 0 too (the sort falls back to comparisons).
TEST(IndependentSet, SerialSetIsTheGreedyVisitFlattestFirst) {
  Surface s;
  box_surface(&s);
  const Mesh& m = s.mesh;
  std::vector<double> curv(m.n_vertices());
  unsigned state = 7u;
  for (auto& x : curv) {
    state = state * 1664525u + 1013904223u;
    const unsigned r = state >> 8;
    x = r % 5 == 0 ? 0.0 : std::ldexp(1.0 + (r % 97) / 97.0, static_cast<int>(r % 61) - 40);
  }
  for (int k = 0; k < 2; ++k) {
    // the second time with some curvatures below 0, which no survey gives: sorted by value still
    if (k == 1)
      for (size_t i = 0; i < curv.size(); i += 7) curv[i] = -curv[i];
    std::vector<int> eligible;
    for (auto v : m.vertices())
      if (v.idx() % 2 == 0) eligible.push_back(v.idx());  // 14,701: below the split
    std::vector<std::uint8_t> blocked;
    const std::vector<int> got = greedy_independent_set(m, curv, eligible, &blocked, 1);

    // the flat ones (exactly 0) first, in index order, then the others by (curvature, index)
    std::vector<int> order = eligible;
    const auto flat_end = std::stable_partition(order.begin(), order.end(), [&](int i) { return curv[i] == 0; });
    std::sort(flat_end, order.end(), [&](int a, int b) { return earlier(curv, a, b); });
    std::vector<char> mark(m.n_vertices(), 0);
    std::vector<int> want;
    for (int i : order) {
      if (mark[i]) continue;
      want.push_back(i);
      mark[i] = 1;
      for (auto u : m.vv_range(Mesh::VertexHandle(i))) mark[u.idx()] = 1;
    }
    ASSERT_GT(want.size(), 1000u);
    EXPECT_EQ(got, want) << (k == 0 ? "curvatures >= 0" : "some curvatures < 0");
  }
}

}  // namespace
}  // namespace feaprep
