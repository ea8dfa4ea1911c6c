// counting_sort_test.cpp: the counting sort in parts gives the stable order, whatever the
// number of parts and threads.
#include "common/counting_sort.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <numeric>
#include <random>
#include <utility>

namespace feaprep {
namespace {

// Items with 0, 1 or 2 keys each (as faces spanning grid cells, or zones without a face).
struct Sorted {
  std::vector<int> start, items;
};
Sorted sort_in_parts(const std::vector<std::vector<int>>& keys, long n_keys, int parts, int threads,
                     Sorted s = {}) {  // s: reused (its old contents must not leak through)
  std::vector<std::vector<int>> scratch;
  counting_sort_in_parts(
      static_cast<long>(keys.size()), n_keys, parts, threads,
      [&](long i, auto&& fn) {
        for (int k : keys[i]) fn(k);
      },
      [&](long total) { s.items.assign(total, -1); }, [&](long at, long i) { s.items[at] = static_cast<int>(i); },
      &s.start, &scratch);
  return s;
}

// Random items with 0 to 2 keys each against a stable sort of (key, item) pairs. Many keys
// (from 262,144) take the path that places the keys in blocks side by side.
void check_against_stable_sort(long n_items, long n_keys) {
  std::mt19937 rng(7);
  std::vector<std::vector<int>> keys(n_items);
  for (auto& k : keys) {
    const int m = static_cast<int>(rng() % 3);
    for (int t = 0; t < m; ++t) k.push_back(static_cast<int>(rng() % n_keys));
  }
  // the reference: (key, item) pairs in order
  std::vector<std::pair<int, int>> pairs;
  for (size_t i = 0; i < keys.size(); ++i)
    for (int k : keys[i]) pairs.emplace_back(k, static_cast<int>(i));
  std::stable_sort(pairs.begin(), pairs.end(), [](auto& a, auto& b) { return a.first < b.first; });

  Sorted stale;  // a bigger, earlier result to reuse
  stale.start.assign(n_keys + 50, 12345);
  for (int parts : {1, 2, 3, 4})
    for (int threads : {1, 2, 3, 8}) {
      const Sorted s = sort_in_parts(keys, n_keys, parts, threads, stale);
      ASSERT_EQ(s.start.size(), static_cast<size_t>(n_keys + 1));
      ASSERT_EQ(s.items.size(), pairs.size()) << parts << " parts";
      for (size_t t = 0; t < pairs.size(); ++t) ASSERT_EQ(s.items[t], pairs[t].second) << parts << " parts";
      for (long k = 0; k < n_keys; ++k) {
        ASSERT_LE(s.start[k], s.start[k + 1]);
        for (int at = s.start[k]; at < s.start[k + 1]; ++at) ASSERT_EQ(pairs[at].first, k);
      }
      ASSERT_EQ(s.start[n_keys], static_cast<int>(pairs.size()));
    }
}

TEST(CountingSort, StableAndTheSameForAnyNumberOfParts) { check_against_stable_sort(5000, 97); }

TEST(CountingSort, ManyKeysPlacedInBlocks) { check_against_stable_sort(200000, 300007); }

TEST(CountingSort, NoItemsOrNoKeys) {
  const Sorted none = sort_in_parts({}, 4, 2, 2);
  EXPECT_EQ(none.start, std::vector<int>(5, 0));
  EXPECT_TRUE(none.items.empty());
  const Sorted keyless = sort_in_parts({{}, {}, {}}, 3, 2, 2);
  EXPECT_EQ(keyless.start, std::vector<int>(4, 0));
}

// sort_by_key_then: the order of std::sort by (key, then the rest), for items with many ties in
// the key (a few items per vertex, as the edges of a mesh by their smallest vertex), and for
// keys that no item has.
TEST(SortByKeyThen, SameOrderAsAFullSort) {
  std::mt19937 rng(5);
  for (long n_keys : {1L, 7L, 1000L}) {
    std::vector<int> rest(5000);  // a different second value for each item: no ties left
    std::iota(rest.begin(), rest.end(), 0);
    std::shuffle(rest.begin(), rest.end(), rng);
    std::vector<std::pair<int, int>> items(rest.size());  // (key, rest)
    for (size_t i = 0; i < items.size(); ++i) items[i] = {static_cast<int>(rng() % n_keys), rest[i]};
    std::vector<std::pair<int, int>> expected = items;
    std::sort(expected.begin(), expected.end());
    sort_by_key_then(&items, n_keys + 3, [](const auto& x) { return x.first; },
                     [](const auto& x, const auto& y) { return x.second < y.second; });
    EXPECT_EQ(items, expected) << n_keys << " keys";
  }
  std::vector<int> none;
  sort_by_key_then(&none, 4, [](int x) { return x; }, [](int a, int b) { return a < b; });
  EXPECT_TRUE(none.empty());
}

}  // namespace
}  // namespace feaprep
