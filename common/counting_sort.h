// counting_sort.h: a stable counting sort of items by small integer keys, in parts side by
// side. Used for the per-pass indexes (zones by face, faces by grid cell), which are rebuilt
// often over millions of items, and for the sorts of validation (sort_by_key_then, below).
//
// Item i in [0, n) has the keys that keys_of(i, fn) passes to fn (none, one or several, each in
// [0, n_keys)). The result is CSR: the items of key k are written at positions
// start[k] .. start[k+1]-1 by place(position, i), in increasing i, after size_output(total)
// was called once with their number. The items are cut into
// `parts` runs of consecutive items; each part counts its keys, the places of a key go to the
// parts in order, and each part fills its own: the result is the same for any number of parts.
// next: scratch the caller may keep across calls (parts arrays of n_keys counters).
#pragma once

#include <algorithm>
#include <vector>

#include "common/parallel_for.h"

namespace feaprep {

// Parts for n items on `threads` threads: one below 8,192 items (splitting costs more than it
// saves there), else one per thread, at most four.
inline int counting_sort_parts(long n, int threads) { return n < 8192 ? 1 : std::clamp(threads, 1, 4); }

// Piece i of [0, n) cut into `pieces` runs of consecutive indices: [*b, *e).
inline void piece_of(long n, long pieces, long i, long* b, long* e) {
  *b = n * i / pieces;
  *e = n * (i + 1) / pieces;
}

template <class KeysOf, class SizeOutput, class Place>
void counting_sort_in_parts(long n, long n_keys, int parts, int threads, KeysOf&& keys_of, SizeOutput&& size_output,
                            Place&& place, std::vector<int>* start, std::vector<std::vector<int>>* next) {
  auto range = [&](long p, long* b, long* e) { piece_of(n, parts, p, b, e); };
  next->resize(parts);
  parallel_for(parts, threads, 1, [&](long p) {
    long b, e;
    range(p, &b, &e);
    std::vector<int>& count = (*next)[p];
    count.assign(n_keys, 0);
    for (long i = b; i < e; ++i) keys_of(i, [&](long k) { ++count[k]; });
  });
  // The places: key after key, and within a key part after part. With many keys this runs in
  // blocks of keys side by side: each block's total first, then the blocks' offsets in order,
  // then each block's keys from its offset (the same integers as one run through all keys).
  start->resize(n_keys + 1);
  const long blocks = n_keys < 262144 ? 1 : std::clamp<long>(threads, 1, 8);
  std::vector<long> offset(blocks + 1, 0);
  auto block_keys = [&](long blk, long* kb, long* ke) { piece_of(n_keys, blocks, blk, kb, ke); };
  parallel_for(blocks, threads, 1, [&](long blk) {
    long kb, ke, total = 0;
    block_keys(blk, &kb, &ke);
    for (const auto& count : *next)
      for (long k = kb; k < ke; ++k) total += count[k];
    offset[blk + 1] = total;
  });
  for (long blk = 0; blk < blocks; ++blk) offset[blk + 1] += offset[blk];
  parallel_for(blocks, threads, 1, [&](long blk) {
    long kb, ke;
    block_keys(blk, &kb, &ke);
    int run = static_cast<int>(offset[blk]);
    for (long k = kb; k < ke; ++k) {
      (*start)[k] = run;
      for (int p = 0; p < parts; ++p) {
        const int c = (*next)[p][k];
        (*next)[p][k] = run;
        run += c;
      }
    }
  });
  const int run = static_cast<int>(offset[blocks]);
  (*start)[n_keys] = run;
  size_output(run);
  parallel_for(parts, threads, 1, [&](long p) {
    long b, e;
    range(p, &b, &e);
    std::vector<int>& at = (*next)[p];
    for (long i = b; i < e; ++i) keys_of(i, [&](long k) { place(static_cast<long>(at[k]++), i); });
  });
}

// Sorts items by key(item) in [0, n_keys), and by `less` among items of one key: the counting
// sort above by the key (one part), then std::sort within each key's run. When less orders every
// pair of items of one key, the result is that of std::sort by (key, less). Made for keys that
// are vertex ids with a few items each (the edges or faces of a mesh by their smallest vertex):
// linear in the items, where std::sort of the 5.3 million half-edges of a 1.76-million-face part
// takes most of a second.
template <class T, class Key, class Less>
void sort_by_key_then(std::vector<T>* items, long n_keys, Key&& key, Less&& less) {
  const std::vector<T>& in = *items;
  std::vector<T> out;
  std::vector<int> start;
  std::vector<std::vector<int>> scratch;
  counting_sort_in_parts(
      static_cast<long>(in.size()), n_keys, 1, 1, [&](long i, auto&& fn) { fn(key(in[i])); },
      [&](long total) { out.resize(total); }, [&](long at, long i) { out[at] = in[i]; }, &start, &scratch);
  for (long k = 0; k < n_keys; ++k)
    if (start[k + 1] - start[k] > 1) std::sort(out.begin() + start[k], out.begin() + start[k + 1], less);
  items->swap(out);
}

}  // namespace feaprep
