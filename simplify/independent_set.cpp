// independent_set.cpp: the greedy independent set of paper 4.1 and Example 2: visit the
// vertices flattest first; take one unless a 1-ring neighbour was taken, then block its ring.
//
// Large sets are built as two halves side by side: the eligible vertices below and above the
// median index (the mesh is in Morton order, so the halves are two regions of the part). Each
// half runs the greedy visit on its own vertices only and blocks only its own; where two taken
// vertices meet across the split, the one the serial visit would reach first stays.
// The split depends on the vertices only, never on the thread count, so neither does the set.
#include <algorithm>
#include <bit>
#include <cstdint>

#include "common/cache_line.h"
#include "common/parallel_for.h"
#include "simplify/curvature.h"
#include "simplify/pass.h"

namespace feaprep {
namespace {

// Eligible vertices from which on the set is built as two halves.
constexpr size_t kSplitVertices = 20000;

// mark values: 0 free, 1 blocked (a neighbour was taken), 2 taken
constexpr std::uint8_t kBlocked = 1, kTaken = 2;

// Flattest first: (curvature, index) is a total order, so the set is the same on every run.
bool flatter(const std::vector<double>& curvature, int a, int b) {
  return curvature[a] != curvature[b] ? curvature[a] < curvature[b] : a < b;
}

// Most vertices of a CAD part are flat (curvature exactly 0) and already in index order: only
// the others need sorting.
// The others by a radix sort on their curvature's bits, least significant byte first: for
// doubles >= 0 (a curvature is a sum of terms >= 0) the bits as an unsigned integer order as
// the values do, and each pass is stable, so vertices of equal curvature stay in index order,
// as `flatter` has them. Comparisons would branch unpredictably at every step (std::sort took
// 1.7% of fandisk's time). Bytes that all keys share are skipped.
void sort_flattest_first(const std::vector<double>& curvature, std::vector<int>::iterator begin,
                         std::vector<int>::iterator end) {
  const auto flat_end = std::stable_partition(begin, end, [&](int i) { return curvature[i] == 0; });
  // (a few, or not in index order, or a key the bits do not order: never from the passes)
  auto by_comparisons = [&] { std::sort(flat_end, end, [&](int a, int b) { return flatter(curvature, a, b); }); };
  const size_t n = static_cast<size_t>(end - flat_end);
  if (n < 64 || !std::is_sorted(flat_end, end)) return by_comparisons();
  struct Item {
    std::uint64_t key;
    int v;
  };
  std::vector<Item> a(n), b(n);
  std::uint64_t all_and = ~std::uint64_t{0}, all_or = 0;
  bool ordered = true;  // every key >= 0 (a negative or a NaN would break the bits' order)
  for (size_t i = 0; i < n; ++i) {
    const int v = flat_end[static_cast<long>(i)];
    a[i] = {std::bit_cast<std::uint64_t>(curvature[v]), v};
    all_and &= a[i].key;
    all_or |= a[i].key;
    ordered &= curvature[v] >= 0;
  }
  if (!ordered) return by_comparisons();
  for (int shift = 0; shift < 64; shift += 8) {
    if ((((all_and ^ all_or) >> shift) & 0xff) == 0) continue;  // the same byte in every key
    size_t count[257] = {};
    for (const Item& it : a) ++count[((it.key >> shift) & 0xff) + 1];
    for (int d = 0; d < 256; ++d) count[d + 1] += count[d];
    for (const Item& it : a) b[count[(it.key >> shift) & 0xff]++] = it;
    a.swap(b);
  }
  for (size_t i = 0; i < n; ++i) flat_end[static_cast<long>(i)] = a[i].v;
}

// The greedy visit over `order`, blocking only vertices in [lo, hi); taken vertices with a
// neighbour outside go to `border` too. touched: every mark set, for the reset.
void greedy(const Mesh& m, const std::vector<int>& order, size_t begin, size_t end, int lo, int hi,
            std::vector<std::uint8_t>* mark, std::vector<int>* taken, std::vector<int>* border,
            std::vector<int>* touched) {
  std::vector<std::uint8_t>& mk = *mark;
  const bool prefetch = prefetch_pays(m);
  for (size_t t = begin; t < end; ++t) {
    const int i = order[t];
    if (prefetch) prefetch_ring(m, order, static_cast<long>(t), static_cast<long>(end));
    if (mk[i]) continue;
    taken->push_back(i);
    mk[i] = kTaken;
    touched->push_back(i);
    bool crosses = false;
    // its ring, walked by its outgoing half-edges (not OpenMesh's circulator: fewer steps)
    const Mesh::HalfedgeHandle h0 = m.halfedge_handle(Mesh::VertexHandle(i));
    Mesh::HalfedgeHandle h = h0;
    do {
      const int k = m.to_vertex_handle(h).idx();
      h = m.opposite_halfedge_handle(m.prev_halfedge_handle(h));
      if (k < lo || k >= hi) {
        crosses = true;
        continue;
      }
      if (!mk[k]) {
        mk[k] = kBlocked;
        touched->push_back(k);
      }
    } while (h != h0);
    if (crosses) border->push_back(i);
  }
}

}  // namespace

std::vector<int> greedy_independent_set(const Mesh& m, const std::vector<double>& curvature,
                                        std::vector<int> order, std::vector<std::uint8_t>* blocked, int threads) {
  std::vector<std::uint8_t>& mark = *blocked;
  mark.resize(m.n_vertices(), 0);
  const int n_all = static_cast<int>(m.n_vertices());
  std::vector<int> chosen;
  if (order.size() < kSplitVertices) {
    sort_flattest_first(curvature, order.begin(), order.end());
    std::vector<int> border, touched;
    greedy(m, order, 0, order.size(), 0, n_all, &mark, &chosen, &border, &touched);
    for (int i : touched) mark[i] = 0;
    return chosen;
  }
  // two halves of the eligible vertices (ascending index), split at the median index
  const size_t h = order.size() / 2;
  const int split = order[h];
  // each half's lists on cache lines of their own: a half pushes to them at every vertex, and
  // the two halves' vector ends in one line made each wait for the other (common/cache_line.h)
  struct alignas(kCacheLine) Lists {
    std::vector<int> taken, border, touched;
  } half[2];
  parallel_for(2, threads, 1, [&](long k) {
    const size_t b = k == 0 ? 0 : h, e = k == 0 ? h : order.size();
    sort_flattest_first(curvature, order.begin() + b, order.begin() + e);
    Lists& l = half[k];
    greedy(m, order, b, e, k == 0 ? 0 : split, k == 0 ? split : n_all, &mark, &l.taken, &l.border, &l.touched);
  });
  // Where two taken vertices meet across the split, the one the serial visit would have
  // reached first (flatter, then lower index) stays: the border vertices are settled in that
  // order, each dropped when a neighbour across the split that comes earlier stays taken.
  auto earlier = [&](int a, int b) { return flatter(curvature, a, b); };
  std::vector<int> settle(half[0].border);
  settle.insert(settle.end(), half[1].border.begin(), half[1].border.end());
  std::sort(settle.begin(), settle.end(), earlier);
  for (int i : settle)
    for (auto u : m.vv_range(Mesh::VertexHandle(i)))
      if ((u.idx() < split) != (i < split) && mark[u.idx()] == kTaken && earlier(u.idx(), i)) {
        mark[i] = kBlocked;
        break;
      }
  std::vector<int> kept[2];
  for (int k = 0; k < 2; ++k)
    for (int i : half[k].taken)
      if (mark[i] == kTaken) kept[k].push_back(i);
  // both halves are flattest first: merge them into that order
  chosen.resize(kept[0].size() + kept[1].size());
  std::merge(kept[0].begin(), kept[0].end(), kept[1].begin(), kept[1].end(), chosen.begin(), earlier);
  for (const Lists& l : half)
    for (int i : l.touched) mark[i] = 0;
  return chosen;
}

}  // namespace feaprep
